//! `explain --demos` on many demonstrations (issue 14, item 8), through the binary: every
//! conflicting set it reports really is one (learning from it leaves a demonstration
//! unsatisfied) and is minimal (learning from it without any one member satisfies them
//! all), and its time limit is honoured and said.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

const OBJECTS: [&str; 10] = [
    "barricade",
    "board",
    "bush",
    "car",
    "entrance",
    "person",
    "pole",
    "staircase",
    "tree",
    "wall",
];
const TERRAINS: [&str; 6] = ["sidewalk", "grass", "speedway", "tiles", "bricks", "road"];

/// xorshift: the same demonstrations on every run.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` feature-vector demonstrations, each as the TOML text of one `[[demo]]`, by id.
/// Labelled by a rule of their own and flipped one time in ten, so many conflict.
fn demos(n: usize, seed: u64) -> BTreeMap<String, String> {
    let mut rng = Rng(seed);
    let mut out = BTreeMap::new();
    for i in 0..n {
        let terrain = TERRAINS[(rng.unit() * 6.0) as usize % 6];
        let in_the_way = rng.unit() < 0.2;
        let slope = rng.unit() * 6.0;
        let mut features = String::new();
        let mut near = false;
        for o in OBJECTS {
            let key = if matches!(o, "entrance" | "staircase") {
                "frontal_distance"
            } else {
                "distance_to"
            };
            if rng.unit() < 0.4 {
                features.push_str(&format!("\"{key}({o})\" = \"absent\"\n"));
            } else {
                let d = rng.unit() * 12.0;
                near |= matches!(o, "person" | "car" | "pole") && d < 2.0;
                features.push_str(&format!("\"{key}({o})\" = {d}\n"));
            }
        }
        let good = matches!(terrain, "sidewalk" | "tiles") && !in_the_way && !near && slope < 3.0;
        let label = if good != (rng.unit() < 0.1) {
            "safe"
        } else {
            "unsafe"
        };
        let id = format!("{i:04}");
        out.insert(
            id.clone(),
            format!(
                "[[demo]]\nid = \"{id}\"\nlabel = \"{label}\"\n\n[demo.features]\n{features}\
                 in_the_way = {in_the_way}\nslope = {slope}\nterrain = \"{terrain}\"\n\n"
            ),
        );
    }
    out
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
    let all = demos(150, 0x2545_f491_4f6c_dd1d);
    let ids: Vec<&String> = all.keys().collect();
    let file = write(tmp.path(), "all.toml", &all, &ids);
    let out = exits(
        synapse()
            .current_dir(root())
            .args([
                "explain",
                "examples/contingency.syn",
                "--format",
                "json",
                "--demos",
            ])
            .arg(&file),
        0,
    );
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

#[test]
fn the_time_limit_stops_the_search_and_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let all = demos(150, 0x2545_f491_4f6c_dd1d);
    let ids: Vec<&String> = all.keys().collect();
    let file = write(tmp.path(), "all.toml", &all, &ids);
    let out = exits(
        synapse()
            .current_dir(root())
            .args([
                "explain",
                "examples/contingency.syn",
                "--time-limit",
                "0.000001",
                "--demos",
            ])
            .arg(&file),
        0,
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("stopped the search for conflicting sets"),
        "{text}"
    );
    let out = exits(
        synapse()
            .current_dir(root())
            .args([
                "explain",
                "examples/contingency.syn",
                "--time-limit",
                "0.000001",
                "--format",
                "json",
                "--demos",
            ])
            .arg(&file),
        0,
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["demos"]["conflicts_complete"], false, "{v}");
    assert!(v["demos"]["missed"][0]["conflict"].is_null(), "{v}");
    // A limit that is not a time is a usage error, as for learn.
    exits(
        synapse()
            .current_dir(root())
            .args([
                "explain",
                "examples/contingency.syn",
                "--time-limit",
                "inf",
                "--demos",
            ])
            .arg(&file),
        2,
    );
}
