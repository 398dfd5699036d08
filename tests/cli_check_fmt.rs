//! CLI tests of `synapse check` and `synapse fmt`: they run the real binary.

use std::path::Path;

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};

/// Every `.syn` file under `examples/`, at any depth.
fn examples() -> Vec<String> {
    fn walk(dir: &Path, out: &mut Vec<String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "syn") {
                out.push(path.display().to_string());
            }
        }
    }
    let mut v = Vec::new();
    walk(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("examples"),
        &mut v,
    );
    v.sort();
    v
}

#[test]
fn every_example_and_the_stdlib_check_clean() {
    let files = examples();
    assert!(files.len() >= 6, "examples missing: {files:?}");
    for required in ["contingency", "dropoff", "parking"] {
        assert!(files
            .iter()
            .any(|f| f.contains(required) && f.contains("sketch")));
        assert!(files
            .iter()
            .any(|f| f.contains(required) && !f.contains("sketch")));
    }
    let out = exits(
        synapse()
            .arg("check")
            .args(&files)
            .args(["stdlib/prelude.syn", "stdlib/parking.syn"]),
        0,
    );
    // Clean means no warnings either.
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
}

#[test]
fn every_example_is_formatted() {
    let out = synapse()
        .arg("fmt")
        .arg("--check")
        .args(examples())
        .args(["stdlib/prelude.syn", "stdlib/parking.syn"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "not canonical: {}",
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn broken_program_exits_1_with_located_coded_errors() {
    let out = exits(
        synapse().args(["check", "tests/cases/check/unknown_class.syn"]),
        1,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("error[E0202/unknown-class]"), "{stderr}");
    assert!(stderr.contains("unknown_class.syn:7:21"), "{stderr}");
    assert!(stderr.contains("did you mean `sidewalk`?"), "{stderr}");
}

#[test]
fn warnings_alone_exit_0() {
    let out = exits(
        synapse().args(["check", "tests/cases/check/missing_otherwise.syn"]),
        0,
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("W0501"));
}

#[test]
fn json_diagnostics_have_the_documented_fields() {
    let out = synapse()
        .args([
            "check",
            "--format",
            "json",
            "tests/cases/check/hole_type_conflict.syn",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    let d = &v.as_array().expect("an array")[0];
    for field in [
        "code", "severity", "message", "file", "line", "column", "span", "labels", "hint",
    ] {
        assert!(d.get(field).is_some(), "missing {field} in {d}");
    }
    assert_eq!(d["code"], "E0303");
    assert_eq!(d["severity"], "error");
    assert_eq!(d["line"], 7);
    assert_eq!(d["labels"].as_array().unwrap().len(), 2);
}

#[test]
fn missing_file_is_an_io_error_exit_2() {
    let out = exits(synapse().args(["check", "no/such/file.syn"]), 2);
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read"));
}

#[test]
fn usage_error_exits_2() {
    let out = synapse().args(["check"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = synapse().args(["frobnicate"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn invalid_utf8_is_a_diagnostic_not_a_crash() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.syn");
    std::fs::write(&path, b"concept a = true\n\xff\xfe oops").unwrap();
    let out = synapse().arg("check").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("E0100"));
    let out = synapse().arg("fmt").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    // The file is left exactly as it was.
    assert_eq!(
        std::fs::read(&path).unwrap(),
        b"concept a = true\n\xff\xfe oops"
    );
}

#[test]
fn fmt_rewrites_in_place_and_check_reports_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.syn");
    let messy = "domain{objects car terrains road}\npreference p->{ok,no}{ok when distance_to(car)>?d // keep\nno otherwise}\n";
    std::fs::write(&path, messy).unwrap();
    exits(synapse().args(["fmt", "--check"]).arg(&path), 1);
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        messy,
        "--check must not write"
    );
    let out = synapse().arg("fmt").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let formatted = std::fs::read_to_string(&path).unwrap();
    assert!(
        formatted.contains("    ok when distance_to(car) > ?d  // keep"),
        "{formatted}"
    );
    let out = synapse()
        .args(["fmt", "--check"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "formatting is idempotent");
    let out = synapse().arg("check").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
}

#[test]
fn fmt_refuses_files_with_syntax_errors_and_keeps_them() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.syn");
    std::fs::write(&path, "concept = (").unwrap();
    let out = synapse().arg("fmt").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "concept = (");
}

#[test]
fn the_command_line_definition_is_consistent() {
    // clap checks argument definitions lazily; this finds a mismatch before a user does.
    use clap::CommandFactory;
    synapse::cli::Cli::command().debug_assert();
    for sub in [
        "check",
        "fmt",
        "run",
        "learn",
        "eval",
        "explain",
        "import-ssr",
        "lsp",
        "sketch",
    ] {
        let out = synapse().args([sub, "--help"]).output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{sub} --help");
    }
}
