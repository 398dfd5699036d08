//! `explain --demos` on many demonstrations (issue 14, item 8), through the binary: every
//! conflicting set it reports really is one (learning from it leaves a demonstration
//! unsatisfied) and is minimal (learning from it without any one member satisfies them
//! all), and its time limit is honoured and said.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};

#[path = "support/noisy_demos.rs"]
mod noisy_demos;
use noisy_demos::noisy_demos as demos;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn write(dir: &Path, name: &str, demos: &BTreeMap<String, String>, ids: &[&String]) -> PathBuf {
    let path = dir.join(name);
    let text: String = ids.iter().map(|id| demos[*id].as_str()).collect();
    std::fs::write(&path, text).unwrap();
    path
}

/// How many demonstrations learning the sketch from `file` leaves unsatisfied.
fn unsatisfied_after_learning(file: &Path) -> u64 {
    let out = exits(
        synapse()
            .current_dir(root())
            .args([
                "learn",
                "examples/contingency_sketch.syn",
                "--format",
                "json",
                "--demos",
            ])
            .arg(file),
        0,
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let total = v["demonstrations"]["total"]
        .as_u64()
        .or_else(|| v["total"].as_u64());
    let satisfied = v["demonstrations"]["satisfied"]
        .as_u64()
        .or_else(|| v["satisfied"].as_u64());
    match (total, satisfied) {
        (Some(t), Some(s)) => t - s,
        _ => panic!("no demonstration counts in learn's JSON: {v}"),
    }
}

#[test]
fn reported_conflicts_are_conflicts_and_minimal() {
    let tmp = tempfile::tempdir().unwrap();
    let (all, file) = all_demos(tmp.path());
    let out = explain_demos(&["--format", "json"], &file, 0);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let report = &v["demos"];
    assert_eq!(report["conflicts_complete"], true, "{report}");
    let conflicts: Vec<Vec<String>> = serde_json::from_value(report["conflicts"].clone()).unwrap();
    let with_several: Vec<&Vec<String>> = conflicts.iter().filter(|c| c.len() > 1).collect();
    assert!(
        with_several.len() >= 3,
        "expected conflicting sets among 150 noisy demonstrations: {conflicts:?}"
    );
    for (k, set) in with_several.iter().take(3).enumerate() {
        let members: Vec<&String> = set.iter().collect();
        let whole = write(tmp.path(), &format!("c{k}.toml"), &all, &members);
        assert!(
            unsatisfied_after_learning(&whole) > 0,
            "{set:?} is reported as conflicting, but learning satisfies it"
        );
        for drop in 0..members.len() {
            let mut fewer = members.clone();
            fewer.remove(drop);
            let part = write(tmp.path(), &format!("c{k}-{drop}.toml"), &all, &fewer);
            assert_eq!(
                unsatisfied_after_learning(&part),
                0,
                "{set:?} is not minimal: without {} it still conflicts",
                members[drop]
            );
        }
    }
}

/// `synapse explain examples/contingency.syn ARGS… --demos FILE`, expecting exit `code`.
fn explain_demos(args: &[&str], file: &Path, code: i32) -> std::process::Output {
    exits(
        synapse()
            .current_dir(root())
            .args(["explain", "examples/contingency.syn"])
            .args(args)
            .arg("--demos")
            .arg(file),
        code,
    )
}

/// The 150 noisy demonstrations, written to a file in `dir`.
fn all_demos(dir: &Path) -> (BTreeMap<String, String>, PathBuf) {
    let all = demos(150, 0x2545_f491_4f6c_dd1d);
    let ids: Vec<&String> = all.keys().collect();
    let file = write(dir, "all.toml", &all, &ids);
    (all, file)
}

#[test]
fn the_time_limit_stops_the_search_and_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, file) = all_demos(tmp.path());
    let out = explain_demos(&["--time-limit", "0.000001"], &file, 0);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("stopped the search for conflicting sets"),
        "{text}"
    );
    let out = explain_demos(&["--time-limit", "0.000001", "--format", "json"], &file, 0);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["demos"]["conflicts_complete"], false, "{v}");
    assert!(v["demos"]["missed"][0]["conflict"].is_null(), "{v}");
    // A limit that is not a time is a usage error, as for learn.
    explain_demos(&["--time-limit", "inf"], &file, 2);
}
