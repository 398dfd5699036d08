//! The paper's 29 real CONTINGENCY demonstrations under its final sketch (key "29" of
//! `seqn_lfps_sketches.json`), built directly as a MaxSMT problem from the feature vectors:
//! one soft constraint per demonstration. Reads `../shared/data` and skips when absent.

use std::time::{Duration, Instant};

use synapse::solve::{solve, Backend, Limits};

#[path = "support/contingency_ssr.rs"]
mod contingency_ssr;
use contingency_ssr::{data_dir, problem};

/// The paper's filled program at key "29" of `seqn_filled_lfps_sketches.json`.
const PAPER: [f64; 12] = [
    2.152957, 0.0, 25.123699, 0.188634, 0.0, 0.0, 1.525404, 5.404481, 3.171441, 2.513285, 0.0,
    0.40165,
];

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
