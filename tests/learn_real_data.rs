//! Learning on the paper's 29 real CONTINGENCY demonstrations (read from
//! `../shared/data/synapse-contingency/ssr/`; skipped with a message when absent).

use std::path::{Path, PathBuf};

use synapse::demos::{import_ssr, load, Demo};
use synapse::learn::{evaluate_demos, learn, LearnOptions, NoScenes};
use synapse::load::compile_str;

fn ssr_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/synapse-contingency/ssr");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: the paper's data is not at {}", dir.display());
        None
    }
}

fn demos(dir: &Path) -> Vec<Demo> {
    let file = import_ssr(dir).expect("the SSR files import");
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("demos.toml");
    std::fs::write(&path, toml::to_string(&file).unwrap()).unwrap();
    load(&path, &["safe".to_string(), "unsafe".to_string()]).expect("the imported file loads")
}

#[test]
fn the_papers_program_labels_24_of_29() {
    let Some(dir) = ssr_dir() else { return };
    let demos = demos(&dir);
    assert_eq!(demos.len(), 29);
    let c = compile_str(
        "contingency.syn",
        include_str!("../examples/contingency.syn"),
    );
    assert!(!c.has_errors());
    let outcomes = evaluate_demos(&c.checked.program, 0, &demos, &NoScenes).unwrap();
    let right = outcomes.iter().filter(|o| o.satisfied()).count();
    assert_eq!(
        right, 24,
        "the paper's own parameters label 24 of 29 correctly"
    );
}

#[test]
fn learning_the_sketch_reaches_the_optimum_28_of_29() {
    let Some(dir) = ssr_dir() else { return };
    let demos = demos(&dir);
    let c = compile_str(
        "contingency_sketch.syn",
        include_str!("../examples/contingency_sketch.syn"),
    );
    assert!(!c.has_errors());
    let result = learn(
        &c.checked.program,
        0,
        &demos,
        &NoScenes,
        &LearnOptions::default(),
    )
    .unwrap();
    assert!(result.solution.optimal);
    assert_eq!(result.satisfied_demos(), 28, "{:?}", result.demos);
    for hole in &result.holes {
        assert!(hole.interval.contains(hole.value), "{hole:?}");
    }
}

/// Leave-one-out through the whole pipeline: learn the sketch from 28 demonstrations,
/// write the values back, and ask whether the program gets the 29th right. Some of the 29
/// contradict the others (007 is safe 1.65 m from a car that others say is too close at
/// 3.17 m), and no values predict them; the solver alone, without the other
/// demonstrations as evidence (tests/solve_real.rs), gets 21.
#[test]
fn leave_one_out_through_learn() {
    let Some(dir) = ssr_dir() else { return };
    let demos = demos(&dir);
    let sketch = compile_str(
        "contingency_sketch.syn",
        include_str!("../examples/contingency_sketch.syn"),
    );
    assert!(!sketch.has_errors());
    let mut right = Vec::new();
    for held in 0..demos.len() {
        let mut train = demos.clone();
        let test = train.remove(held);
        let result = learn(
            &sketch.checked.program,
            0,
            &train,
            &NoScenes,
            &LearnOptions::default(),
        )
        .unwrap();
        let text =
            synapse::writeback::write_back(&sketch, &result.new_values(), "loo", "loo").unwrap();
        let learned = compile_str("learned.syn", &text);
        assert!(!learned.has_errors(), "{text}");
        let outcome = evaluate_demos(
            &learned.checked.program,
            0,
            std::slice::from_ref(&test),
            &NoScenes,
        )
        .unwrap();
        if outcome[0].satisfied() {
            right.push(test.id.clone());
        }
    }
    println!("leave-one-out through learn: {} of 29", right.len());
    assert!(right.len() >= 22, "{} of 29: {right:?}", right.len());
}
