//! Which label a label word names.
//!
//! Takes the preference's label set and answers, for a label word in a sentence (an exact
//! label name, or a generic positive/negative word such as "good" or "dangerous") and its
//! negation, which label it argues for. A two-label set is split into a positive and a
//! negative side when one label is recognisably negative (`unsafe`, `no_dropoff`, `bad`);
//! then "not safe" means `unsafe` and "okay" means `safe`. With any two labels "not X"
//! means the other one; with more labels only exact, unnegated names resolve.

use super::synonyms::{NEGATIVE_WORDS, POSITIVE_WORDS};

/// A word that names a label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LabelWord {
    /// The label with this index in the vocabulary.
    Exact(usize),
    /// A generic word for the good side ("good", "fine").
    Positive,
    /// A generic word for the bad side ("bad", "dangerous").
    Negative,
}

#[derive(Debug, Clone)]
pub struct LabelSet {
    pub names: Vec<String>,
    pub positive: Option<usize>,
    pub negative: Option<usize>,
}

impl LabelSet {
    pub fn new(names: &[String]) -> Self {
        let mut positive = None;
        let mut negative = None;
        if names.len() == 2 {
            let neg: Vec<bool> = names.iter().map(|n| looks_negative(n, names)).collect();
            match (neg[0], neg[1]) {
                (false, true) => (positive, negative) = (Some(0), Some(1)),
                (true, false) => (positive, negative) = (Some(1), Some(0)),
                _ => {
                    // Neither or both look negative: fall back to the word lists.
                    let pos: Vec<bool> = names.iter().map(|n| looks_positive(n)).collect();
                    match (pos[0], pos[1]) {
                        (true, false) => (positive, negative) = (Some(0), Some(1)),
                        (false, true) => (positive, negative) = (Some(1), Some(0)),
                        _ => {}
                    }
                }
            }
        }
        LabelSet {
            names: names.to_vec(),
            positive,
            negative,
        }
    }

    /// The index of the label that `word`, negated or not, argues for.
    pub fn resolve(&self, word: LabelWord, negated: bool) -> Option<usize> {
        match (word, negated) {
            (LabelWord::Exact(i), false) => Some(i),
            (LabelWord::Exact(i), true) => self.other(i),
            (LabelWord::Positive, false) | (LabelWord::Negative, true) => self.positive,
            (LabelWord::Negative, false) | (LabelWord::Positive, true) => self.negative,
        }
    }

    fn other(&self, i: usize) -> Option<usize> {
        if self.names.len() == 2 && i < 2 {
            Some(1 - i)
        } else {
            None
        }
    }
}

fn looks_negative(name: &str, all: &[String]) -> bool {
    let lower = name.to_lowercase();
    if NEGATIVE_WORDS.contains(&lower.as_str()) {
        return true;
    }
    for prefix in ["no_", "not_", "non_", "non", "un", "in", "dis"] {
        if let Some(rest) = lower.strip_prefix(prefix) {
            let rest = rest.trim_start_matches('_');
            // A prefix only negates when what follows is itself a label or a positive word:
            // `unsafe` against `safe`, but not `inclined`.
            if all.iter().any(|other| other.to_lowercase() == rest)
                || POSITIVE_WORDS.contains(&rest)
            {
                return true;
            }
        }
    }
    false
}

fn looks_positive(name: &str) -> bool {
    POSITIVE_WORDS.contains(&name.to_lowercase().as_str())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(a: &str, b: &str) -> LabelSet {
        LabelSet::new(&[a.to_string(), b.to_string()])
    }

    #[test]
    fn sides_of_common_label_pairs() {
        let s = set("safe", "unsafe");
        assert_eq!((s.positive, s.negative), (Some(0), Some(1)));
        let s = set("no_dropoff", "dropoff");
        assert_eq!((s.positive, s.negative), (Some(1), Some(0)));
        let s = set("good", "bad");
        assert_eq!((s.positive, s.negative), (Some(0), Some(1)));
        let s = set("left", "right");
        assert_eq!((s.positive, s.negative), (None, None));
        assert_eq!(s.resolve(LabelWord::Exact(0), true), Some(1));
        assert_eq!(s.resolve(LabelWord::Positive, false), None);
    }
}
