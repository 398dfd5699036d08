//! Golden tests for diagnostics: every `tests/cases/check/NAME.syn` is checked and its
//! rendered diagnostics compared with `NAME.stderr` beside it (and, for the JSON form,
//! `NAME.json` when present). Regenerate with `UPDATE_GOLDEN=1 cargo test --test check_golden`.

use std::path::{Path, PathBuf};

use synapse::diagnostics::{render_json, render_terminal};
use synapse::load::{compile, FsResolver, ModuleText};

#[path = "support/golden.rs"]
mod golden;

fn cases() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cases/check");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/cases/check exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "syn"))
        .collect();
    files.sort();
    files
}

fn compare_or_update(path: &Path, actual: &str, failures: &mut Vec<String>) {
    if let Err(difference) = golden::compare_or_update(path, actual) {
        failures.push(difference);
    }
}

#[test]
fn diagnostics_match_golden_files() {
    let mut failures = Vec::new();
    let all = cases();
    assert!(
        all.len() >= 20,
        "expected the golden cases, found {}",
        all.len()
    );
    for case in all {
        let name = format!(
            "tests/cases/check/{}",
            case.file_name().unwrap().to_string_lossy()
        );
        let text = std::fs::read_to_string(&case).unwrap();
        let compiled = compile(
            ModuleText {
                name: name.clone(),
                text,
                // Relative, so that messages naming the directory do not depend on
                // where the repository is checked out.
                dir: Some(PathBuf::from("tests/cases/check")),
                key: name.clone(),
            },
            &FsResolver::default(),
        );
        let rendered = render_terminal(&compiled.sources, &compiled.diagnostics, false);
        compare_or_update(&case.with_extension("stderr"), &rendered, &mut failures);
        let json_path = case.with_extension("json");
        if json_path.exists() || case.file_stem().is_some_and(|s| s == "unknown_class") {
            let json = render_json(&compiled.sources, &compiled.diagnostics) + "\n";
            compare_or_update(&json_path, &json, &mut failures);
        }
        let stem = case.file_stem().unwrap().to_string_lossy().to_string();
        if stem == "clean" {
            assert!(
                compiled.diagnostics.is_empty(),
                "clean.syn has diagnostics: {rendered}"
            );
        } else {
            assert!(!compiled.diagnostics.is_empty(), "{stem} reports nothing");
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    golden_files_cover_the_front_end_codes();
}

/// Every front-end code appears in some golden file, so a renamed or silently dropped
/// diagnostic is noticed. (Called after the golden files are written, not in parallel.)
fn golden_files_cover_the_front_end_codes() {
    let mut all = String::new();
    for case in cases() {
        all.push_str(&std::fs::read_to_string(case.with_extension("stderr")).unwrap_or_default());
    }
    for code in synapse::diagnostics::codes::ALL {
        let front_end = code.id[1..3]
            .parse::<u32>()
            .map(|n| n <= 5)
            .unwrap_or(false);
        // Not shown by a one-file golden case: E0211 is the CLI's (tests/hostile_writes.rs),
        // E0213 needs a chain of 65 files (tests/hostile_limits.rs).
        let elsewhere = ["E0100", "W0503", "E0210", "E0211", "E0213"];
        if front_end && !elsewhere.contains(&code.id) {
            assert!(
                all.contains(&format!("[{}/{}]", code.id, code.name)),
                "no golden case shows {} ({})",
                code.id,
                code.name
            );
        }
    }
}

/// The README's table of codes shows every code with its name.
#[test]
fn readme_lists_every_code() {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    for code in synapse::diagnostics::codes::ALL {
        assert!(
            readme.contains(&format!("| {} | {} |", code.id, code.name)),
            "README.md's table of codes lacks {} ({})",
            code.id,
            code.name
        );
    }
}
