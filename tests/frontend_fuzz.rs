//! Property tests: the front end never panics or overflows its stack, whatever it is
//! given, and the formatter is idempotent and keeps programs meaning the same.

use proptest::prelude::*;
use synapse::format::format;
use synapse::load::compile_str;
use synapse::syntax::parse_file;

const CONTINGENCY: &str = include_str!("../examples/contingency.syn");
const FRAGMENTS: &[&str] = &[
    "concept",
    "preference",
    "domain",
    "objects",
    "terrains",
    "learned",
    "from",
    "optimal",
    "when",
    "otherwise",
    "and",
    "or",
    "not",
    "if",
    "then",
    "else",
    "in",
    "import",
    "builtin",
    "(",
    ")",
    "{",
    "}",
    ",",
    ":",
    "->",
    "|",
    "..",
    "<",
    "<=",
    ">",
    ">=",
    "==",
    "!=",
    "=",
    "+",
    "-",
    "*",
    "/",
    "?",
    "?d",
    "2.5",
    "m",
    "deg",
    "cm",
    "inf",
    "\"s\"",
    "x",
    "person",
    "sidewalk",
    "is_on",
    "distance_to",
    "safe",
    "unsafe",
    "// c\n",
    "/// d\n",
    "\n",
    " ",
    "&&",
    "≤",
    "é",
    "\u{0}",
];

fn mutate(base: &str, cuts: &[(usize, usize, usize)]) -> String {
    let mut s: Vec<char> = base.chars().collect();
    for &(pos, len, frag) in cuts {
        if s.is_empty() {
            break;
        }
        let p = pos % s.len();
        let end = (p + len % 8).min(s.len());
        let insert: Vec<char> = FRAGMENTS[frag % FRAGMENTS.len()].chars().collect();
        s.splice(p..end, insert);
    }
    s.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        let compiled = compile_str("fuzz.syn", &text);
        let _ = synapse::diagnostics::render_terminal(&compiled.sources, &compiled.diagnostics, false);
        let parsed = parse_file(0, &text);
        let _ = format(&parsed, &text);
    }

    #[test]
    fn token_soup_never_panics(parts in proptest::collection::vec(0..FRAGMENTS.len(), 0..80)) {
        let text: String = parts.iter().map(|i| FRAGMENTS[*i]).collect::<Vec<_>>().join(" ");
        let compiled = compile_str("soup.syn", &text);
        let _ = synapse::diagnostics::render_json(&compiled.sources, &compiled.diagnostics);
    }

    #[test]
    fn mutated_programs_never_panic_and_format_idempotently(
        cuts in proptest::collection::vec((0usize..10_000, 0usize..8, 0usize..100), 1..6)
    ) {
        let text = mutate(CONTINGENCY, &cuts);
        let compiled = compile_str("mutant.syn", &text);
        let _ = synapse::diagnostics::render_terminal(&compiled.sources, &compiled.diagnostics, false);
        let parsed = parse_file(0, &text);
        if let Some(once) = format(&parsed, &text) {
            let reparsed = parse_file(0, &once);
            let twice = format(&reparsed, &once);
            prop_assert_eq!(Some(once.clone()), twice, "formatting is not idempotent");
            // Formatting never changes what a program means.
            let before = compile_str("a.syn", &text);
            let after = compile_str("a.syn", &once);
            prop_assert_eq!(before.has_errors(), after.has_errors());
            prop_assert_eq!(&before.checked.program.preferences.len(), &after.checked.program.preferences.len());
            let comments_before = parsed.comments.len();
            prop_assert_eq!(comments_before, reparsed.comments.len(), "a comment was lost");
        }
    }
}

#[test]
fn hostile_inputs_get_diagnostics_not_crashes() {
    let deep_parens = format!(
        "concept a = {}true{}",
        "(".repeat(100_000),
        ")".repeat(100_000)
    );
    let deep_not = format!("concept a = {}true", "not ".repeat(100_000));
    let long_and = format!("concept a = {}", vec!["true"; 100_000].join(" and "));
    let long_sum = format!("concept a = 1{} > 2", " + 1".repeat(100_000));
    let unclosed = "preference p -> {a} {".repeat(10_000);
    for text in [deep_parens, deep_not, long_and, long_sum, unclosed] {
        let compiled = compile_str("hostile.syn", &text);
        let _ =
            synapse::diagnostics::render_terminal(&compiled.sources, &compiled.diagnostics, false);
    }
    let huge = CONTINGENCY.repeat(300);
    let compiled = compile_str("huge.syn", &huge);
    assert!(compiled.has_errors(), "duplicate definitions are reported");
}
