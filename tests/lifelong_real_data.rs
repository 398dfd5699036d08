//! Learning from sentences on the paper's 29 real CONTINGENCY demonstrations: no
//! hand-written sketch, only the sentences and the feature vectors, one demonstration at
//! a time. Reads `../shared/data/synapse-contingency/` (skipped with a message when
//! absent) and records the lifelong-learning curve and the final program in
//! `tests/golden/sketch/lifelong.txt` (regenerate: `UPDATE_GOLDEN=1 cargo test --test
//! lifelong_real_data`).

use std::path::{Path, PathBuf};

use synapse::demos::{import_ssr, load, Demo};
use synapse::learn::{evaluate_demos, LearnOptions, NoScenes};
use synapse::lifelong::Lifelong;
use synapse::load::compile_str;
use synapse::nl::RuleParser;

#[path = "support/golden.rs"]
mod golden;

fn data_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/synapse-contingency");
    if dir.join("ssr").is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: the paper's data is not at {}", dir.display());
        None
    }
}

fn demos(dir: &Path) -> Vec<Demo> {
    let file = import_ssr(&dir.join("ssr")).expect("the SSR files import");
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("demos.toml");
    std::fs::write(&path, toml::to_string(&file).unwrap()).unwrap();
    load(&path, &["safe".to_string(), "unsafe".to_string()]).expect("the imported file loads")
}

/// The domain of the SSR files' `hitl_llm_state`, as a `.syn` domain block.
fn start_program(dir: &Path) -> String {
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("ssr/001.json")).unwrap()).unwrap();
    let domain = &json["hitl_llm_state"]["domain"];
    let names = |key: &str| -> String {
        domain[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "domain {{\n    objects  {}\n    terrains {}\n}}\n",
        names("objects"),
        names("terrains")
    )
}

#[test]
fn the_29_sentences_build_and_learn_a_program() {
    let Some(dir) = data_dir() else { return };
    let demos = demos(&dir);
    assert_eq!(demos.len(), 29);
    let labels = vec!["safe".to_string(), "unsafe".to_string()];
    let options = LearnOptions::default();
    let run = Lifelong {
        compile: &|t: &str| compile_str("contingency.syn", t),
        parser: &RuleParser,
        library: &[],
        labels: &labels,
        preference: "is_safe",
        scenes: &NoScenes,
        options: &options,
        source: "synapse-contingency/ssr",
    }
    .run(&start_program(&dir), &demos)
    .expect("the run completes");

    let paper = compile_str(
        "contingency.syn",
        include_str!("../examples/contingency.syn"),
    );
    let paper_right = evaluate_demos(&paper.checked.program, 0, &demos, &NoScenes)
        .unwrap()
        .iter()
        .filter(|o| o.satisfied())
        .count();
    assert_eq!(paper_right, 24);

    let mut out = String::from(
        "# Learning from sentences on the 29 CONTINGENCY demonstrations, one at a time.\n\
         # Regenerate: UPDATE_GOLDEN=1 cargo test --test lifelong_real_data\n\n\
         # step demo  accuracy-on-all-29  solver-fit-on-seen  sketch change\n",
    );
    for (i, step) in run.steps.iter().enumerate() {
        let acc = step
            .correct
            .map_or("-".to_string(), |c| format!("{c}/{}", step.total));
        let fit = step
            .fit
            .map_or("-".to_string(), |f| format!("{f}/{}", i + 1));
        out.push_str(&format!(
            "{:>4} {}  {:>5}  {:>5}  {}\n",
            i + 1,
            step.demo,
            acc,
            fit,
            step.change
        ));
    }
    let last = run.steps.last().and_then(|s| s.correct).unwrap_or(0);
    out.push_str(&format!(
        "\n# final: {last}/29 correct (the solver's exact values: {}/29); the paper's final program: {paper_right}/29\n\n{}",
        run.steps.last().and_then(|s| s.fit).unwrap_or(0),
        run.program
    ));
    golden::assert_golden("tests/golden/sketch/lifelong.txt", &out);
    assert!(
        last >= paper_right,
        "from the sentences alone the final program should do at least as well as the paper's ({last} vs {paper_right})"
    );
    // The final program must check on its own.
    let final_program = compile_str("final.syn", &run.program);
    assert!(!final_program.has_errors());
    // No "far from" threshold is 0 m: that would make its condition say nothing.
    for line in run.program.lines() {
        for (i, _) in line.match_indices("is_far_away_from(") {
            let args = &line[i..];
            let hole = args
                .split_once(", ?")
                .and_then(|(_, rest)| rest.split(')').next())
                .unwrap_or_default();
            let h = final_program.checked.program.holes.by_name(hole).unwrap();
            let value = h.learned.as_ref().unwrap().value;
            assert!(value > 0.0, "?{hole} = {value}: a vacuous \"far from\"");
        }
    }
}
