//! The lexicon: phrases of a sentence and what they mean, derived from a [`Vocabulary`].
//!
//! Takes a vocabulary and produces a map from normalised phrases (space-separated tokens) to
//! [`Entry`] values. Concept phrases come from the concept's name (`is_far_away_from` →
//! "far away from", "far from", "far"), from the built-in phrase [`Group`]s whose head word
//! occurs in the name or, failing that, in the doc comment, and from the opposite group when
//! the library has no concept of its own for it ("near" → `not is_far_away_from` in a
//! library without `is_close_to`). Class phrases are the names, their regular plurals and the
//! built-in synonyms; label phrases are the label names and, for a two-sided label set, the
//! generic positive and negative words.
//!
//! Invariant: every phrase maps to exactly one entry; when two sources propose the same
//! phrase the more specific one wins (exact names over derived forms over synonyms), and
//! ties go to the earlier concept, so the lexicon is deterministic.

use std::collections::HashMap;

use super::labels::{LabelSet, LabelWord};
use super::synonyms::{
    Group, BOUNDARIES, CLASS_SYNONYMS, FUNCTION_WORDS, GROUPS, HEDGES, NEGATIONS, NEGATIVE_WORDS,
    POSITIVE_WORDS, PREPOSITIONS,
};
use super::types::{ParamKind, Vocabulary};

/// What a phrase means.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Entry {
    Label(LabelWord),
    /// A phrase expressing concept `concept` (an index into the vocabulary), possibly
    /// negated ("flat" → not inclined).
    Trigger {
        concept: usize,
        negated: bool,
    },
    /// A class of the domain.
    Class {
        name: String,
        terrain: bool,
    },
    Neg,
    Nor,
    Or,
    And,
    Comma,
    Stop,
    /// A clause boundary; `concessive` for "even though" and its kin.
    Boundary {
        concessive: bool,
    },
    Hedge,
    Func,
}

// Priorities for phrase conflicts, higher wins.
const P_LABEL: u8 = 90;
const P_CLASS: u8 = 85;
const P_STRUCT: u8 = 80;
const P_NAME: u8 = 70;
const P_NAME_VARIANT: u8 = 65;
const P_PLURAL: u8 = 60;
const P_GROUP: u8 = 50;
const P_DOC_GROUP: u8 = 48;
const P_CLASS_SYNONYM: u8 = 45;
const P_OPPOSITE: u8 = 42;
const P_LABEL_SYNONYM: u8 = 40;
const P_HEDGE: u8 = 30;
const P_FUNC: u8 = 20;

#[derive(Debug, Clone)]
pub struct Lexicon {
    phrases: HashMap<String, (Entry, u8)>,
    max_len: usize,
    pub labels: LabelSet,
    /// The concept a bare terrain mention means ("is a sidewalk" → `is_on(sidewalk)`): the
    /// first concept whose only parameter is a terrain.
    pub terrain_concept: Option<usize>,
}

impl Lexicon {
    pub fn new(vocab: &Vocabulary) -> Self {
        let mut lex = Lexicon {
            phrases: HashMap::new(),
            max_len: 1,
            labels: LabelSet::new(&vocab.labels),
            terrain_concept: vocab
                .concepts
                .iter()
                .position(|c| c.params == [ParamKind::Terrain]),
        };
        lex.add_structure();
        lex.add_labels(vocab);
        lex.add_classes(vocab);
        lex.add_concepts(vocab);
        lex
    }

    /// The longest phrase starting at `tokens[0]`, with its length in tokens.
    pub fn longest_match(&self, tokens: &[String]) -> Option<(usize, &Entry)> {
        let top = self.max_len.min(tokens.len());
        for len in (1..=top).rev() {
            let key = tokens[..len].join(" ");
            if let Some((entry, _)) = self.phrases.get(&key) {
                return Some((len, entry));
            }
        }
        None
    }

    /// The content entry a misspelt word most likely means: the only one-word class,
    /// predicate or label phrase within one edit ("sidwalk", "pedestrains"). Words shorter
    /// than five letters are never corrected, since short words are too close to each other.
    pub fn correct_typo(&self, word: &str) -> Option<(&str, &Entry)> {
        if word.chars().count() < 5 || !word.chars().all(char::is_alphabetic) {
            return None;
        }
        let mut found: Option<(&str, &Entry)> = None;
        for (phrase, (entry, _)) in &self.phrases {
            let content = matches!(
                entry,
                Entry::Class { .. } | Entry::Trigger { .. } | Entry::Label(_)
            );
            if !content || phrase.contains(' ') || phrase.chars().count() < 5 {
                continue;
            }
            if strsim::osa_distance(word, phrase) == 1 {
                match found {
                    // Two candidates that mean different things: too ambiguous to correct.
                    Some((_, other)) if other != entry => return None,
                    Some(_) => {}
                    None => found = Some((phrase.as_str(), entry)),
                }
            }
        }
        found
    }

    /// The concept (and polarity) that "near" names: how "no people" and "there is a car"
    /// are read.
    pub fn proximity(&self) -> Option<(usize, bool)> {
        match self.phrases.get("near") {
            Some((Entry::Trigger { concept, negated }, _)) => Some((*concept, *negated)),
            _ => None,
        }
    }

    fn insert(&mut self, phrase: &str, entry: Entry, priority: u8) {
        let key = phrase
            .split_whitespace()
            .map(str::to_lowercase)
            .collect::<Vec<_>>();
        if key.is_empty() {
            return;
        }
        self.max_len = self.max_len.max(key.len());
        let key = key.join(" ");
        match self.phrases.get(&key) {
            Some((_, old)) if *old >= priority => {}
            _ => {
                self.phrases.insert(key, (entry, priority));
            }
        }
    }

    fn add_structure(&mut self) {
        for w in NEGATIONS {
            self.insert(w, Entry::Neg, P_STRUCT);
        }
        self.insert("nor", Entry::Nor, P_STRUCT);
        self.insert("or", Entry::Or, P_STRUCT);
        self.insert("and", Entry::And, P_STRUCT);
        self.insert("as well as", Entry::And, P_STRUCT);
        self.insert(super::normalize::COMMA, Entry::Comma, P_STRUCT);
        self.insert(super::normalize::STOP, Entry::Stop, P_STRUCT);
        for (w, concessive) in BOUNDARIES {
            self.insert(
                w,
                Entry::Boundary {
                    concessive: *concessive,
                },
                P_STRUCT,
            );
        }
        for w in HEDGES {
            self.insert(w, Entry::Hedge, P_HEDGE);
        }
        for w in FUNCTION_WORDS {
            self.insert(w, Entry::Func, P_FUNC);
        }
    }

    fn add_labels(&mut self, vocab: &Vocabulary) {
        for (i, name) in vocab.labels.iter().enumerate() {
            let words = name.replace(['_', '-'], " ");
            self.insert(&words, Entry::Label(LabelWord::Exact(i)), P_LABEL);
            let joined: String = words.split_whitespace().collect();
            self.insert(&joined, Entry::Label(LabelWord::Exact(i)), P_LABEL);
            // A compound label is also written in two words ("dropoff" / "drop off"); any
            // split point is accepted since the lexicon cannot know the morphology.
            if !words.contains(' ') {
                let chars: Vec<char> = words.chars().collect();
                for cut in 2..chars.len().saturating_sub(1) {
                    let a: String = chars[..cut].iter().collect();
                    let b: String = chars[cut..].iter().collect();
                    let entry = Entry::Label(LabelWord::Exact(i));
                    self.insert(&format!("{a} {b}"), entry, P_LABEL_SYNONYM);
                }
            }
        }
        if self.labels.positive.is_some() {
            for w in POSITIVE_WORDS {
                self.insert(w, Entry::Label(LabelWord::Positive), P_LABEL_SYNONYM);
            }
            for w in NEGATIVE_WORDS {
                self.insert(w, Entry::Label(LabelWord::Negative), P_LABEL_SYNONYM);
            }
        }
    }

    fn add_classes(&mut self, vocab: &Vocabulary) {
        let classes = vocab
            .objects
            .iter()
            .map(|c| (c, false))
            .chain(vocab.terrains.iter().map(|c| (c, true)));
        for (name, terrain) in classes.clone() {
            let entry = Entry::Class {
                name: name.clone(),
                terrain,
            };
            let words = name.replace(['_', '-'], " ");
            self.insert(&words, entry.clone(), P_CLASS);
            for plural in plurals(&words) {
                self.insert(&plural, entry.clone(), P_PLURAL);
            }
        }
        for (phrase, target) in CLASS_SYNONYMS {
            if let Some((name, terrain)) = classes.clone().find(|(n, _)| n.as_str() == *target) {
                let entry = Entry::Class {
                    name: name.clone(),
                    terrain,
                };
                self.insert(phrase, entry, P_CLASS_SYNONYM);
            }
        }
    }

    fn add_concepts(&mut self, vocab: &Vocabulary) {
        // Which concept claims each phrase group, by name first, then by doc comment.
        let mut claimed: Vec<Option<(usize, u8)>> = vec![None; GROUPS.len()];
        for (ci, concept) in vocab.concepts.iter().enumerate() {
            let words = name_words(&concept.name);
            if words.is_empty() {
                continue;
            }
            let trigger = Entry::Trigger {
                concept: ci,
                negated: false,
            };
            self.insert(&words.join(" "), trigger.clone(), P_NAME);
            for variant in name_variants(&words) {
                self.insert(&variant, trigger.clone(), P_NAME_VARIANT);
            }
            let head = head_word(&words);
            if let Some(g) = GROUPS.iter().position(|g| group_mentions(g, head)) {
                if claimed[g].is_none() {
                    claimed[g] = Some((ci, P_GROUP));
                }
            }
        }
        for (ci, concept) in vocab.concepts.iter().enumerate() {
            let doc_words: Vec<String> = super::normalize::tokenize(&concept.doc);
            for (g, group) in GROUPS.iter().enumerate() {
                if claimed[g].is_some() {
                    continue;
                }
                let affirmed = doc_words.iter().enumerate().any(|(i, w)| {
                    group.heads.contains(&w.as_str())
                        && !(i > 0 && NEGATIONS.contains(&doc_words[i - 1].as_str()))
                });
                if affirmed {
                    claimed[g] = Some((ci, P_DOC_GROUP));
                }
            }
        }
        for (g, group) in GROUPS.iter().enumerate() {
            if let Some((ci, priority)) = claimed[g] {
                self.add_group(group, ci, false, priority);
            } else if let Some((ci, _)) = group.opposite.and_then(|o| claimed[o]) {
                self.add_group(group, ci, true, P_OPPOSITE);
            }
        }
    }

    fn add_group(&mut self, group: &Group, concept: usize, negated: bool, priority: u8) {
        for p in group.phrases {
            self.insert(p, Entry::Trigger { concept, negated }, priority);
        }
        for p in group.negated_phrases {
            let entry = Entry::Trigger {
                concept,
                negated: !negated,
            };
            self.insert(p, entry, priority);
        }
    }
}

/// The words of a concept name without its copula: `is_far_away_from` → far, away, from.
pub fn name_words(name: &str) -> Vec<String> {
    let mut words: Vec<String> = name
        .split('_')
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .collect();
    if words.len() > 1 && matches!(words[0].as_str(), "is" | "has" | "are" | "being" | "does") {
        words.remove(0);
    }
    words
}

pub fn is_content(word: &str) -> bool {
    !FUNCTION_WORDS.contains(&word) && !PREPOSITIONS.contains(&word)
}

/// The word a concept name is about: its first content word, or its last word when it has
/// none (`is_on` → "on").
fn head_word(words: &[String]) -> &str {
    words
        .iter()
        .find(|w| is_content(w))
        .or(words.last())
        .map(String::as_str)
        .unwrap_or("")
}

/// Shorter forms of a concept name: without its non-head content words ("far from"), and,
/// when the head leads, the bare head ("far", "close").
fn name_variants(words: &[String]) -> Vec<String> {
    let head = head_word(words).to_string();
    let mut out = Vec::new();
    let without_others: Vec<&str> = words
        .iter()
        .filter(|w| **w == head || !is_content(w))
        .map(String::as_str)
        .collect();
    out.push(without_others.join(" "));
    if words.first().map(String::as_str) == Some(head.as_str()) && words.len() > 1 {
        out.push(head.clone());
        let content: Vec<&str> = words
            .iter()
            .take_while(|w| is_content(w))
            .map(String::as_str)
            .collect();
        out.push(content.join(" "));
    }
    out
}

fn group_mentions(group: &Group, head: &str) -> bool {
    group.heads.contains(&head) || group.phrases.contains(&head)
}

/// Regular plural forms of a class name (of its last word).
fn plurals(words: &str) -> Vec<String> {
    let mut out = vec![format!("{words}s")];
    if words.ends_with(['s', 'x', 'z']) || words.ends_with("sh") || words.ends_with("ch") {
        out.push(format!("{words}es"));
    }
    if let Some(stem) = words.strip_suffix('y') {
        out.push(format!("{stem}ies"));
    }
    // A class named in the plural ("tiles") also answers to its singular.
    if let Some(stem) = words.strip_suffix('s') {
        out.push(stem.to_string());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(name: &str) -> Vec<String> {
        name_words(name)
    }

    #[test]
    fn name_variants_keep_the_head() {
        assert_eq!(
            name_variants(&words("is_far_away_from")),
            vec!["far from", "far", "far away"]
        );
        assert_eq!(name_variants(&words("is_in_front_of")), vec!["in front of"]);
        assert_eq!(name_variants(&words("is_on")), vec!["on"]);
        assert_eq!(head_word(&words("is_in_the_way")), "way");
    }
}
