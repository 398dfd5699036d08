//! Sketch update on sentences the parser was not written for: a DROPOFF preference built
//! from nothing but its domain, one sentence at a time. Each sentence's parse, the change
//! it made and the final program are recorded in `tests/golden/sketch/dropoff.txt`
//! (regenerate: `UPDATE_GOLDEN=1 cargo test --test sketch_golden`).

use synapse::load::compile_str;
use synapse::nl::{ExplanationParser, RuleParser};
use synapse::sketch::{labels_of, update_sketch, vocabulary, SketchRequest};

#[path = "support/golden.rs"]
mod golden;

const START: &str = "//! DROPOFF, from sentences only.\n\ndomain {\n    objects  barricade, board, bush, car, entrance, person, pole, staircase, tree, wall\n    terrains sidewalk, grass, speedway, tiles, bricks, road\n}\n";

const SENTENCES: &[(&str, &str)] = &[
    (
        "good",
        "A good spot: it's on the tiles and not in front of any entrance.",
    ),
    (
        "good",
        "Good, since it is on the sidewalk, away from people and out of the way.",
    ),
    (
        "bad",
        "Bad because it's right in front of the staircase, although it is on the sidewalk.",
    ),
    (
        "bad",
        "This is a bad place as it is too near the car, even though on a sidewalk.",
    ),
    ("bad", "Bad: it is on the grass."),
    (
        "good",
        "Good as it is on the sidewalk and far from the bushes, and not in the way.",
    ),
    ("bad", "Bad, it is on tiles but in front of the entrance."),
    (
        "bad",
        "Not good since it is too steep, even though it is on the sidewalk.",
    ),
    (
        "good",
        "Fine to stop here: it is on the bricks, and far from the cars or the poles.",
    ),
    (
        "bad",
        "Bad because even though it is on the bricks and far from cars, it is close to the wall.",
    ),
];

#[test]
fn dropoff_sentences_build_a_sketch() {
    let labels = vec!["good".to_string(), "bad".to_string()];
    let mut text = START.to_string();
    let mut out = String::from(
        "# DROPOFF from sentences only (labels good/bad), one sentence at a time.\n\
         # Regenerate: UPDATE_GOLDEN=1 cargo test --test sketch_golden\n\n",
    );
    for (i, (label, sentence)) in SENTENCES.iter().enumerate() {
        let compiled = compile_str("dropoff.syn", &text);
        assert!(!compiled.has_errors(), "{:?}", compiled.diagnostics);
        let program = &compiled.checked.program;
        let current = if program.preferences.is_empty() {
            labels.clone()
        } else {
            labels_of(program, 0)
        };
        let vocab = vocabulary(program, &[], &current);
        let parse = RuleParser.parse(sentence, &vocab, Some(label)).unwrap();
        let request = SketchRequest {
            parse: &parse,
            preference: None,
            new_preference: Some(("is_dropoff", &labels)),
        };
        let update = update_sketch(&compiled, &[], &request, &|t| compile_str("dropoff.syn", t))
            .unwrap_or_else(|d| panic!("sentence {}: {}", i + 1, d.message));
        out.push_str(&format!(
            "{:>2} [{label}] {sentence}\n   cnf:     {}\n   context: {}\n   unknown: {:?}\n   change:  {}\n\n",
            i + 1,
            parse.cnf_text(),
            parse.context,
            parse.unknown,
            update.change
        ));
        text = update.text;
    }
    out.push_str(&text);
    assert!(!compile_str("dropoff.syn", &text).has_errors());
    golden::assert_golden("tests/golden/sketch/dropoff.txt", &out);
}
