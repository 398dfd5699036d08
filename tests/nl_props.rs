//! Property tests: the offline parser never panics, on arbitrary text or on word soup made
//! of the words it knows, and what it reports stays well-formed.

use proptest::prelude::*;
use synapse::nl::literal_syntax::{parse_cnf, parse_literal};
use synapse::nl::{contingency_vocabulary, validate_answer, ExplanationParser, RuleParser};

const WORDS: &[&str] = &[
    "it", "is", "not", "safe", "unsafe", "far", "from", "close", "to", "the", "bushes", "on",
    "sidewalk", "even", "though", "neither", "nor", "or", "and", ",", ".", "in", "the", "way",
    "front", "of", "entrance", "no", "person", "nearby", "too", "just", "enough", "shade", "curb",
    "next", "flat", "steep", "because", "as", "but", "thus", "'s", "isn't", "so", "people", "a",
    "bit", "pole", "grass", "tiles", "either", "?", "!", "of", "merger",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn never_panics_on_arbitrary_text(s in "\\PC{0,200}") {
        let v = contingency_vocabulary();
        let _ = RuleParser.parse(&s, &v, None);
    }

    #[test]
    fn literal_syntax_never_panics(s in "\\PC{0,120}") {
        let v = contingency_vocabulary();
        let _ = parse_literal(&s, &v);
        let _ = parse_cnf(&s, &v);
        let _ = validate_answer(&s, &v, None);
    }

    #[test]
    fn word_soup_parses_to_valid_literals(ws in proptest::collection::vec(0..WORDS.len(), 0..40)) {
        let v = contingency_vocabulary();
        let sentence: Vec<&str> = ws.iter().map(|&i| WORDS[i]).collect();
        let sentence = sentence.join(" ");
        let p = RuleParser.parse(&sentence, &v, None).unwrap();
        if let Some(label) = &p.label {
            prop_assert!(v.labels.contains(label));
        }
        for clause in &p.cnf {
            prop_assert!(!clause.is_empty());
            for lit in clause {
                // Every literal the parser makes is one the vocabulary admits.
                let back = parse_literal(&lit.to_string(), &v);
                prop_assert_eq!(back.as_ref(), Ok(lit));
            }
        }
        for u in p.unknown.iter().chain(&p.unknown_predicates) {
            prop_assert!(!u.trim().is_empty());
        }
    }
}
