//! Scanning: normalised tokens become [`Item`]s by longest match against the [`Lexicon`].
//!
//! Takes the token list of [`tokenize`](super::normalize::tokenize) and produces one item
//! per matched phrase, keeping the phrase's text for reports. Tokens the lexicon does not
//! know become [`Kind::Prep`] (a preposition), the entry of the one content word they are
//! a single typo away from ("sidwalk"), or [`Kind::Word`] (an unknown word).
//! Invariant: the items' texts, joined by spaces, are exactly the tokens joined by spaces.

use super::lexicon::{Entry, Lexicon};
use super::synonyms::PREPOSITIONS;

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Kind {
    Known(Entry),
    Prep,
    Word,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Item {
    pub kind: Kind,
    pub text: String,
}

impl Item {
    pub fn entry(&self) -> Option<&Entry> {
        match &self.kind {
            Kind::Known(e) => Some(e),
            _ => None,
        }
    }

    pub fn is(&self, entry: &Entry) -> bool {
        self.entry() == Some(entry)
    }
}

pub fn scan(tokens: &[String], lexicon: &Lexicon) -> Vec<Item> {
    let mut items = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        if let Some((len, entry)) = lexicon.longest_match(&tokens[i..]) {
            items.push(Item {
                kind: Kind::Known(entry.clone()),
                text: tokens[i..i + len].join(" "),
            });
            i += len;
            continue;
        }
        let kind = if PREPOSITIONS.contains(&tokens[i].as_str()) {
            Kind::Prep
        } else if let Some((_, entry)) = lexicon.correct_typo(&tokens[i]) {
            Kind::Known(entry.clone())
        } else {
            Kind::Word
        };
        items.push(Item {
            kind,
            text: tokens[i].clone(),
        });
        i += 1;
    }
    disambiguate_so(&mut items);
    absorb_position_verbs(&mut items);
    items
}

/// Verbs of position that only link a subject to a location predicate ("a person is
/// standing in front of it", "a car is parked next to it").
const POSITION_VERBS: &[&str] = &[
    "standing",
    "stands",
    "sitting",
    "sits",
    "parked",
    "waiting",
    "placed",
    "positioned",
    "lying",
    "stationed",
    "staying",
    "stopped",
    "stopping",
];

/// A position verb right before a predicate (past hedges) carries no content of its own.
fn absorb_position_verbs(items: &mut [Item]) {
    for i in 0..items.len() {
        if items[i].kind != Kind::Word || !POSITION_VERBS.contains(&items[i].text.as_str()) {
            continue;
        }
        let next = items[i + 1..]
            .iter()
            .find(|it| !matches!(it.entry(), Some(Entry::Hedge)));
        if next.is_some_and(|it| matches!(it.entry(), Some(Entry::Trigger { .. }))) {
            items[i].kind = Kind::Known(Entry::Func);
        }
    }
}

/// "so" is a degree word before a predicate or label ("so close"), and a clause boundary
/// otherwise ("…, so it is unsafe").
fn disambiguate_so(items: &mut [Item]) {
    for i in 0..items.len() {
        if items[i].text != "so" {
            continue;
        }
        let before_predicate = matches!(
            items.get(i + 1).and_then(Item::entry),
            Some(Entry::Trigger { .. }) | Some(Entry::Label(_)) | Some(Entry::Hedge)
        );
        items[i].kind = Kind::Known(if before_predicate {
            Entry::Hedge
        } else {
            Entry::Boundary { concessive: false }
        });
    }
}
