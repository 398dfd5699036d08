//! `synapse perceive` through the real binary: exit codes and messages.
//!
//! Exit codes: 0 a scene was written; 1 the config, a model or the image content is
//! wrong; 2 a file or the ONNX Runtime library is missing (usage or environment).

mod perceive_support;

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use synapse::scene::Scene;
use tempfile::TempDir;

use perceive_support::*;

struct Case {
    dir: TempDir,
}

impl Case {
    fn new(config_body: &str) -> Case {
        let dir = TempDir::new().unwrap();
        test_image()
            .save_with_format(dir.path().join("photo.png"), image::ImageFormat::Png)
            .unwrap();
        std::fs::write(dir.path().join("perception.toml"), config_body).unwrap();
        Case { dir }
    }

    fn path(&self, p: &str) -> PathBuf {
        self.dir.path().join(p)
    }

    fn cmd(&self, lib: Option<&Path>) -> Command {
        let mut c = Command::cargo_bin("synapse").unwrap();
        c.current_dir(self.dir.path())
            .args([
                "perceive",
                "photo.png",
                "--models",
                "perception.toml",
                "-o",
                "scene",
            ])
            .env("NO_COLOR", "1");
        match lib {
            Some(l) => c.env(ORT_ENV, l),
            None => c.env_remove(ORT_ENV),
        };
        c
    }
}

fn segmentation_body() -> String {
    format!(
        "[[model]]\nkind = \"segmentation\"\nfile = \"{}\"\ninput = {{ width = 48, height = 32 }}\nterrains = {{ 0 = \"road\", 1 = \"grass\" }}\nobjects = {{ 2 = \"wall\" }}\n",
        model("seg.onnx")
    )
}

fn stderr_of(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn writes_a_scene_the_loader_accepts() {
    let Some(lib) = ort_library() else { return };
    let case = Case::new(&segmentation_body());
    let out = case
        .cmd(Some(&lib))
        .args(["--camera-height", "1.4", "--pitch", "12"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("terrains: road, grass"), "{stdout}");
    assert!(stdout.contains("seg (segmentation):"), "{stdout}");
    assert!(
        stdout.contains("default camera values used for: focal length"),
        "{stdout}"
    );
    let scene = Scene::load(&case.path("scene"), None).unwrap();
    assert_eq!(scene.camera().pose.height, 1.4);
    assert_eq!(scene.camera().pose.pitch_deg, 12.0);
    assert!(scene.has_class("wall"));
}

#[test]
fn json_summary() {
    let Some(lib) = ort_library() else { return };
    let case = Case::new(&segmentation_body());
    let out = case
        .cmd(Some(&lib))
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["terrains"], serde_json::json!(["road", "grass"]));
    assert_eq!(v["timings"][0]["kind"], "segmentation");
}

#[test]
fn missing_library_says_how_to_install_it() {
    let case = Case::new(&segmentation_body());
    let out = case.cmd(None).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = stderr_of(&out);
    assert!(err.contains("E0804"), "{err}");
    assert!(err.contains("pip install onnxruntime==1.31.1"), "{err}");
    assert!(err.contains("ORT_DYLIB_PATH"), "{err}");

    let out = case
        .cmd(Some(Path::new("/nonexistent/libonnxruntime.so.1.31.1")))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = stderr_of(&out);
    assert!(
        err.contains("/nonexistent/libonnxruntime.so.1.31.1"),
        "{err}"
    );
    assert!(err.contains("does not exist"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_file_that_is_not_a_library() {
    let case = Case::new(&segmentation_body());
    let fake = case.path("libonnxruntime.so");
    std::fs::write(&fake, "not an ELF file").unwrap();
    let out = case.cmd(Some(&fake)).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = stderr_of(&out);
    assert!(
        err.contains("cannot load the ONNX Runtime library"),
        "{err}"
    );
    assert!(err.contains("pip install onnxruntime==1.31.1"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn library_from_the_config() {
    let Some(lib) = ort_library() else { return };
    let case = Case::new(&config_text(&lib, &segmentation_body()));
    let out = case.cmd(None).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
}

#[test]
fn input_errors_exit_1_and_missing_files_exit_2() {
    let Some(lib) = ort_library() else { return };
    // Not a model: exit 1.
    let case = Case::new(&segmentation_body().replace(&model("seg.onnx"), "photo.png"));
    let out = case.cmd(Some(&lib)).output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr_of(&out));
    assert!(stderr_of(&out).contains("is not an ONNX model"));
    // A bad config: exit 1.
    let case = Case::new("[[model]]\nkind = \"depth\"\n");
    let out = case.cmd(Some(&lib)).output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr_of(&out));
    assert!(stderr_of(&out).contains("file"), "{}", stderr_of(&out));
    // A model that does not exist: exit 2.
    let case = Case::new(&segmentation_body().replace(&model("seg.onnx"), "gone.onnx"));
    let out = case.cmd(Some(&lib)).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr_of(&out));
    assert!(stderr_of(&out).contains("gone.onnx"));
    // No image: exit 2; an image that is not one: exit 1.
    let case = Case::new(&segmentation_body());
    std::fs::remove_file(case.path("photo.png")).unwrap();
    let out = case.cmd(Some(&lib)).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr_of(&out));
    std::fs::write(case.path("photo.png"), "text").unwrap();
    let out = case.cmd(Some(&lib)).output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr_of(&out));
    assert!(stderr_of(&out).contains("cannot decode the image"));
    // A missing config: exit 2.
    std::fs::remove_file(case.path("perception.toml")).unwrap();
    let out = case.cmd(Some(&lib)).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr_of(&out));
}

#[test]
fn missing_required_flags_is_a_usage_error() {
    let out = Command::cargo_bin("synapse")
        .unwrap()
        .args(["perceive", "photo.png"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr_of(&out).contains("--models"));
}

#[test]
fn perceive_then_run() {
    let Some(lib) = ort_library() else { return };
    let body = format!(
        "[camera]\nheight = 1.2\npitch_deg = 20\nhfov_deg = 70\n\n{}\n[[model]]\nkind = \"detection\"\nfile = \"{}\"\ninput = {{ width = 64, height = 64 }}\n[model.classes.person]\nid = 0\nscore_threshold = 0.2\n",
        segmentation_body(),
        model("det.onnx")
    );
    let case = Case::new(&body);
    let out = case.cmd(Some(&lib)).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
    std::fs::write(
        case.path("stop.syn"),
        "domain {\n    objects  person, wall\n    terrains road, grass\n}\npreference stop -> {good, bad} {\n    good when is_on(road) and is_far_away_from(person, 0.2 m)\n    bad  otherwise\n}\n",
    )
    .unwrap();
    let out = Command::cargo_bin("synapse")
        .unwrap()
        .current_dir(case.dir.path())
        .args(["run", "stop.syn", "--scene", "scene", "-o", "labels.png"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
    // Label k is stored as k + 1: good = 1, bad = 2.
    let labels = image::open(case.path("labels.png")).unwrap().to_luma8();
    assert_eq!(labels.dimensions(), (96, 64));
    assert_eq!(
        labels.get_pixel(10, 40).0[0],
        1,
        "road away from the person"
    );
    assert_eq!(labels.get_pixel(30, 50).0[0], 2, "inside the person's box");
    assert_eq!(labels.get_pixel(60, 50).0[0], 2, "grass");
}
