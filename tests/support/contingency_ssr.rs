//! The paper's 29 real CONTINGENCY demonstrations under its final sketch (key "29" of
//! `seqn_lfps_sketches.json`) as a MaxSMT problem built straight from the feature vectors,
//! one soft constraint per demonstration. Shared by `tests/solve_real.rs` and
//! `benches/solve.rs` (each includes it with `#[path]`); reads `../shared/data`.

use std::path::PathBuf;

use serde_json::Value;
use synapse::solve::{Cmp, Formula, HoleSpec, Problem, Soft};

/// Rule 1 (terrain 0, in_the_way 0): `feature > ?` for each of these, then `slope < ?`.
pub const RULE1: [&str; 9] = [
    "distance_to_person",
    "distance_to_pole",
    "frontal_distance_entrance",
    "distance_to_bush",
    "distance_to_barricade",
    "distance_to_tree",
    "distance_to_board",
    "frontal_distance_staircase",
    "distance_to_car",
];
/// Rule 2 (terrain 3): `feature > ?` for each.
pub const RULE2: [&str; 2] = ["frontal_distance_entrance", "distance_to_wall"];
/// Hole 9 is rule 1's slope bound; holes 10 and 11 are rule 2's.
pub const SLOPE: usize = 9;

pub fn data_dir() -> Option<PathBuf> {
    let dir =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/synapse-contingency/ssr");
    if dir.is_dir() {
        Some(dir)
    } else {
        println!(
            "skipping: {} not found (the paper's data is not here)",
            dir.display()
        );
        None
    }
}

fn feature(f: &Value, name: &str) -> f64 {
    let v = f[name].as_f64().unwrap();
    // 1111.0 is the paper's "no such object detected".
    if v == 1111.0 {
        f64::INFINITY
    } else {
        v
    }
}

/// The condition under which the sketch returns SAFE, residualised on one feature vector.
pub fn safe_condition(f: &Value) -> Formula {
    let terrain = f["terrain"].as_f64().unwrap();
    let mut rule1 = vec![
        Formula::Const(terrain == 0.0),
        Formula::Const(f["in_the_way"].as_f64().unwrap() == 0.0),
    ];
    for (h, name) in RULE1.iter().enumerate() {
        // feature > ?h  ⇔  ?h < feature
        rule1.push(Formula::threshold(h, Cmp::Lt, feature(f, name)));
    }
    rule1.push(Formula::threshold(SLOPE, Cmp::Gt, feature(f, "slope")));
    let mut rule2 = vec![Formula::Const(terrain == 3.0)];
    for (i, name) in RULE2.iter().enumerate() {
        rule2.push(Formula::threshold(SLOPE + 1 + i, Cmp::Lt, feature(f, name)));
    }
    Formula::Or(vec![Formula::And(rule1), Formula::And(rule2)])
}

pub fn problem(dir: &PathBuf) -> Problem {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 29);
    let soft = files
        .iter()
        .enumerate()
        .map(|(tag, path)| {
            let demo: Value =
                serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
            let safe = safe_condition(&demo["ldips_features"]);
            let formula = match demo["label"].as_str().unwrap() {
                "SAFE" => safe,
                _ => safe.not(),
            };
            Soft {
                formula,
                weight: 1,
                tag,
            }
        })
        .collect();
    let mut holes: Vec<HoleSpec> = (0..12)
        .map(|h| HoleSpec::bounded(format!("h{h}"), 0.0, f64::INFINITY))
        .collect();
    holes[SLOPE].hi = 90.0;
    Problem {
        holes,
        soft,
        hard: vec![],
    }
}
