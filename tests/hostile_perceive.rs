//! `synapse perceive` on hostile input (issue 14, items 6 and 7): a thread count no machine
//! has and a photo whose header claims more pixels than a scene may have are refused with
//! a clear error before any model is loaded. Through the real binary; no ONNX Runtime is
//! needed, because both are refused first.

use std::path::Path;

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};
#[path = "support/png.rs"]
mod png;
use png::png_claiming;

/// A config whose model need not exist: it is opened only after the checks under test.
fn config(runtime: &str) -> String {
    format!(
        "{runtime}\n[[model]]\nkind = \"segmentation\"\nfile = \"seg.onnx\"\nterrains = {{ 0 = \"road\" }}\n"
    )
}

fn perceive(dir: &Path, photo: &[u8], config_text: &str) -> String {
    std::fs::write(dir.join("photo.png"), photo).unwrap();
    std::fs::write(dir.join("perception.toml"), config_text).unwrap();
    let out = exits(
        synapse().current_dir(dir).env("NO_COLOR", "1").args([
            "perceive",
            "photo.png",
            "--models",
            "perception.toml",
            "-o",
            "scene",
        ]),
        1,
    );
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!dir.join("scene").exists(), "nothing is written");
    stderr
}

#[test]
fn thread_counts_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let photo = png_claiming(4, 4);
    for threads in [0, 257, 100_000] {
        let err = perceive(
            dir.path(),
            &photo,
            &config(&format!("[runtime]\nthreads = {threads}")),
        );
        assert!(
            err.contains(&format!("`runtime.threads` is {threads}"))
                && err.contains("between 1 and 256")
                && err.contains("perception.toml"),
            "{err}"
        );
    }
}

#[test]
fn a_photo_claiming_too_many_pixels_is_not_decoded() {
    let dir = tempfile::tempdir().unwrap();
    let err = perceive(dir.path(), &png_claiming(23_000, 23_000), &config(""));
    assert!(
        err.contains("E0804")
            && err.contains("photo.png")
            && err.contains("23000×23000")
            && err.contains("not decoded"),
        "{err}"
    );
}
