//! Golden files (included with `#[path]`): a test's output is compared with the file, or,
//! under `UPDATE_GOLDEN=1`, written to it for review in the diff.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// A path under the crate, e.g. `tests/golden/nl/contingency.txt`.
pub fn in_crate(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)
}

/// `Err` describing the difference when `actual` is not the file's text; with
/// `UPDATE_GOLDEN` set, writes `actual` to the file instead.
pub fn compare_or_update(path: &Path, actual: &str) -> Result<(), String> {
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(path, actual).expect("golden file writable");
        return Ok(());
    }
    let expected = std::fs::read_to_string(path).unwrap_or_default();
    if expected == actual {
        Ok(())
    } else {
        Err(format!(
            "{} differs (UPDATE_GOLDEN=1 to accept, then review the diff):\n--- expected\n{expected}\n--- actual\n{actual}",
            path.display()
        ))
    }
}

/// Fails the test when `actual` differs from the golden file at `relative`.
#[track_caller]
pub fn assert_golden(relative: &str, actual: &str) {
    if let Err(difference) = compare_or_update(&in_crate(relative), actual) {
        panic!("{difference}");
    }
}
