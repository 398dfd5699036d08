//! Shared by the `perceive_*` tests: finding ONNX Runtime, the test models, configs.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use image::{Rgb, RgbImage};

pub const ORT_ENV: &str = "ORT_DYLIB_PATH";

/// The ONNX Runtime library: `ORT_DYLIB_PATH`, else the installed `onnxruntime` wheel's.
/// `None` (and a printed reason) when neither exists: the caller skips.
pub fn ort_library() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os(ORT_ENV).filter(|p| !p.is_empty()) {
        let p = PathBuf::from(p);
        if p.is_file() {
            return Some(p);
        }
        eprintln!("skipping: {ORT_ENV}={} does not exist", p.display());
        return None;
    }
    let out = Command::new("python3")
        .args([
            "-c",
            "import glob,os,onnxruntime as o;print(sorted(glob.glob(os.path.join(os.path.dirname(o.__file__),'capi','libonnxruntime.so*')))[0])",
        ])
        .output()
        .ok()?;
    let path = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    if out.status.success() && path.is_file() {
        Some(path)
    } else {
        eprintln!(
            "skipping: ONNX Runtime not found (pip install onnxruntime==1.31.1, or set {ORT_ENV})"
        );
        None
    }
}

pub fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models")
}

pub fn model(name: &str) -> String {
    models_dir().join(name).display().to_string()
}

/// `[runtime]` naming the library, then `body`.
pub fn config_text(lib: &Path, body: &str) -> String {
    format!(
        "[runtime]\nlibrary = {:?}\n\n{body}",
        lib.display().to_string()
    )
}

pub const RED: Rgb<u8> = Rgb([200, 30, 30]);
pub const GREEN: Rgb<u8> = Rgb([30, 200, 30]);
pub const BLUE: Rgb<u8> = Rgb([20, 20, 220]);
pub const BLACK: Rgb<u8> = Rgb([10, 10, 10]);

/// A 96×64 picture: blue sky (rows 0..32), red road (left) and green grass (right)
/// below, and a black block at columns 80..96, rows 48..64.
pub fn test_image() -> RgbImage {
    RgbImage::from_fn(96, 64, |x, y| {
        if y < 32 {
            BLUE
        } else if x >= 80 && y >= 48 {
            BLACK
        } else if x < 48 {
            RED
        } else {
            GREEN
        }
    })
}
