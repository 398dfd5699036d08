//! The paper's 29 real CONTINGENCY demonstrations under its final sketch (key "29" of
//! `seqn_lfps_sketches.json`), built directly as a MaxSMT problem from the feature vectors:
//! one soft constraint per demonstration. Reads `../shared/data` and skips when absent.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use serde_json::Value;
use synapse::solve::{solve, Backend, Cmp, Formula, HoleSpec, Limits, Problem, Soft};

/// Rule 1 (terrain 0, in_the_way 0): `feature > ?` for each of these, then `slope < ?`.
const RULE1: [&str; 9] = [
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
const RULE2: [&str; 2] = ["frontal_distance_entrance", "distance_to_wall"];
/// Hole 9 is rule 1's slope bound; holes 10 and 11 are rule 2's.
const SLOPE: usize = 9;

/// The paper's filled program at key "29" of `seqn_filled_lfps_sketches.json`.
const PAPER: [f64; 12] = [
    2.152957, 0.0, 25.123699, 0.188634, 0.0, 0.0, 1.525404, 5.404481, 3.171441, 2.513285, 0.0,
    0.40165,
];

fn data_dir() -> Option<PathBuf> {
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
fn safe_condition(f: &Value) -> Formula {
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

fn problem(dir: &PathBuf) -> Problem {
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

#[test]
fn the_paper_parameters_label_24_of_29() {
    let Some(dir) = data_dir() else { return };
    let p = problem(&dir);
    assert_eq!(p.evaluate(&PAPER).0, 24);
}

#[test]
fn both_backends_reach_28_of_29() {
    let Some(dir) = data_dir() else { return };
    let p = problem(&dir);
    let limits = Limits {
        time: Duration::from_secs(60),
        memory_mb: 2048,
    };
    let started = Instant::now();
    let exact = solve(&p, Backend::Exact, &limits).unwrap();
    println!(
        "exact: {}/{} in {:?} ({} nodes)",
        exact.satisfied_weight,
        exact.total_weight,
        started.elapsed(),
        exact.stats.nodes
    );
    let started = Instant::now();
    let z3 = solve(&p, Backend::Z3, &limits).unwrap();
    println!(
        "z3: {}/{} in {:?}",
        z3.satisfied_weight,
        z3.total_weight,
        started.elapsed()
    );
    for s in [&exact, &z3] {
        assert!(s.optimal);
        assert_eq!(s.satisfied_weight, 28);
        assert_eq!(s.total_weight, 29);
        assert_eq!(p.evaluate(&s.values).0, 28);
        for (v, iv) in s.values.iter().zip(&s.intervals) {
            assert!(iv.contains(*v));
        }
    }
    assert_eq!(z3.stats.z3_objective, Some(28));
    for (h, (v, iv)) in exact.values.iter().zip(&exact.intervals).enumerate() {
        println!("  h{h} = {v:.4} in {iv:?}");
    }
}

/// Leave-one-out: learn on 28 demonstrations, predict the held-out one, for each of the
/// 29. Plain z3 MaxSMT with thresholds at data points gets 18 of 29 (issue 4).
#[test]
fn leave_one_out() {
    let Some(dir) = data_dir() else { return };
    let p = problem(&dir);
    let limits = Limits {
        time: Duration::from_secs(60),
        memory_mb: 2048,
    };
    let mut correct = 0;
    for held in 0..p.soft.len() {
        let mut train = p.clone();
        let test = train.soft.remove(held);
        let s = solve(&train, Backend::Exact, &limits).unwrap();
        assert!(s.optimal);
        if test.formula.eval(&s.values) {
            correct += 1;
        }
    }
    println!("leave-one-out: {correct} of 29 held-out demonstrations predicted correctly");
    assert!(
        correct > 18,
        "leave-one-out {correct} of 29 is no better than plain z3"
    );
}
