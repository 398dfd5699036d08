//! Golden test: the offline parser's reading of the paper's 29 CONTINGENCY explanations.
//!
//! Reads `../shared/data/synapse-contingency/` (skipping with a message when absent) and
//! compares the rendering with `tests/golden/nl/contingency.txt`. Regenerate with
//! `UPDATE_GOLDEN=1 cargo test --test nl_golden`.

use std::path::{Path, PathBuf};

use synapse::nl::{contingency_vocabulary, ExplanationParser, RuleParser};

#[path = "support/golden.rs"]
mod golden;

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/synapse-contingency")
}

/// The demonstration's label, lowercased, from `ssr/NNN.json`.
fn demo_label(dir: &Path, n: usize) -> String {
    let text = std::fs::read_to_string(dir.join(format!("ssr/{n:03}.json"))).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json["label"].as_str().unwrap().to_lowercase()
}

fn render(dir: &Path) -> String {
    let sentences = std::fs::read_to_string(dir.join("nl_feedback.txt")).unwrap();
    let vocab = contingency_vocabulary();
    let mut out = String::from(
        "# The offline parser's reading of the 29 CONTINGENCY explanations.\n\
         # Regenerate: UPDATE_GOLDEN=1 cargo test --test nl_golden\n",
    );
    for (i, sentence) in sentences
        .lines()
        .filter(|l| !l.trim().is_empty())
        .enumerate()
    {
        let n = i + 1;
        let parse = RuleParser.parse(sentence, &vocab, None).unwrap();
        let label = parse.label.clone().unwrap_or_else(|| "(none)".to_string());
        let demo = demo_label(dir, n);
        out.push_str(&format!("\n{n:03} {sentence}\n"));
        out.push_str(&format!("    label:   {label} (demonstration: {demo})\n"));
        out.push_str("    cnf:\n");
        for clause in &parse.cnf {
            let lits: Vec<String> = clause.iter().map(ToString::to_string).collect();
            out.push_str(&format!("      {}\n", lits.join(" or ")));
        }
        out.push_str(&format!("    unknown: {:?}\n", parse.unknown));
        if !parse.unknown_predicates.is_empty() {
            out.push_str(&format!(
                "    unknown predicates: {:?}\n",
                parse.unknown_predicates
            ));
        }
    }
    out
}

#[test]
fn contingency_sentences_match_golden() {
    let dir = data_dir();
    if !dir.join("nl_feedback.txt").exists() {
        println!(
            "skipping: {} not found (the paper's data is absent)",
            dir.display()
        );
        return;
    }
    let actual = render(&dir);
    golden::assert_golden("tests/golden/nl/contingency.txt", &actual);
}

#[test]
fn every_sentence_argues_for_its_demonstrations_label() {
    let dir = data_dir();
    if !dir.join("nl_feedback.txt").exists() {
        println!(
            "skipping: {} not found (the paper's data is absent)",
            dir.display()
        );
        return;
    }
    let sentences = std::fs::read_to_string(dir.join("nl_feedback.txt")).unwrap();
    let vocab = contingency_vocabulary();
    for (i, sentence) in sentences
        .lines()
        .filter(|l| !l.trim().is_empty())
        .enumerate()
    {
        let parse = RuleParser.parse(sentence, &vocab, None).unwrap();
        assert_eq!(
            parse.label.as_deref(),
            Some(demo_label(&dir, i + 1).as_str()),
            "{sentence}"
        );
    }
}
