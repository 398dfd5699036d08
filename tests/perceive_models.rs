//! The committed test models are exactly what `tests/models/make_models.py` produces.

use std::path::Path;
use std::process::Command;

#[test]
fn script_regenerates_byte_identical_models() {
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models");
    let has_onnx = Command::new("python3")
        .args(["-c", "import onnx, numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_onnx {
        eprintln!("skipping: python3 with the onnx and numpy packages is not available");
        return;
    }
    let out = tempfile::TempDir::new().unwrap();
    let status = Command::new("python3")
        .arg(models.join("make_models.py"))
        .arg(out.path())
        .status()
        .unwrap();
    assert!(status.success());
    let mut made: Vec<_> = std::fs::read_dir(out.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    made.sort();
    assert_eq!(made.len(), 5, "{made:?}");
    for name in made {
        let fresh = std::fs::read(out.path().join(&name)).unwrap();
        let committed = std::fs::read(models.join(&name))
            .unwrap_or_else(|_| panic!("{name:?} is made by the script but not committed"));
        assert!(
            fresh == committed,
            "{name:?} differs from the script's output: run python3 tests/models/make_models.py and commit"
        );
        assert!(committed.len() < 8192, "{name:?} is not tiny");
    }
}
