//! Segmentation: a sentence's items are cut into clauses.
//!
//! Takes the scanned items and produces [`Segment`]s, cutting at clause boundaries
//! ("since", "because", "as", "but", "thus", "even though", …), at sentence ends, and at a
//! comma followed by a subject pronoun ("even though it is on tiles, it is …"). Commas and
//! "and" inside a clause do not cut: they coordinate, and the clause builder needs them to
//! distribute a predicate over a list of objects. A segment opened by "even though", "even
//! if", "although", "though", "while" or "despite" is concessive. Invariant: segments hold
//! no boundary or stop items, and every other item is in exactly one segment.

use super::lexicon::Entry;
use super::scan::Item;

#[derive(Debug, Clone, Default)]
pub struct Segment {
    pub concessive: bool,
    pub items: Vec<Item>,
}

const SUBJECTS: &[&str] = &["it", "this", "that", "there", "i", "we"];

pub fn segments(items: &[Item]) -> Vec<Segment> {
    let mut out = Vec::new();
    let mut current = Segment::default();
    for (i, item) in items.iter().enumerate() {
        let cut = match item.entry() {
            Some(Entry::Boundary { concessive }) => Some(*concessive),
            Some(Entry::Stop) => Some(false),
            Some(Entry::Comma)
                if items
                    .get(i + 1)
                    .is_some_and(|next| SUBJECTS.contains(&next.text.as_str())) =>
            {
                Some(false)
            }
            _ => None,
        };
        match cut {
            Some(concessive) => {
                let done = std::mem::take(&mut current);
                if !done.items.is_empty() {
                    out.push(done);
                }
                current.concessive = concessive;
            }
            None => current.items.push(item.clone()),
        }
    }
    if !current.items.is_empty() {
        out.push(current);
    }
    out
}
