//! Hash-consing of residuals: identical formulas become one soft constraint whose weight is
//! the sum of theirs.
//!
//! Every formula is simplified first (see [`Formula::simplify`]), so residuals that differ
//! only in the order of their conjuncts, in double negations or in always-true atoms merge
//! too. The merged list keeps first-occurrence order and the first occurrence's tag, so the
//! result does not depend on hashing. Constant residuals are kept (a `Const(false)` is a
//! demonstration no values can satisfy; it still counts in the total weight).

use std::hash::Hasher;

use super::fast_hash::{FastHasher, FastMap};
use super::problem::{Formula, Soft};

/// End of a hash chain.
const NONE: u32 = u32::MAX;
use super::simplify::{canonical_cmp, canonical_hash};

/// Streaming merger, for callers that produce residuals one pixel at a time.
#[derive(Debug, Default)]
pub struct Merger {
    /// Per hash, the first constraint with it; `next` chains the others (no allocation per
    /// distinct residual beyond the constraint itself).
    by_hash: FastMap<u64, u32>,
    next: Vec<u32>,
    soft: Vec<Soft>,
}

impl Merger {
    pub fn new() -> Self {
        Merger::default()
    }

    /// Adds `weight` to the constraint equal to `formula` (after simplification), creating it
    /// with `tag` if it is new. Returns its index in the merged list.
    pub fn add(&mut self, formula: &Formula, weight: u64, tag: usize) -> usize {
        self.add_simplified(formula.simplify(), weight, tag)
    }

    /// Like [`Merger::add`], taking the formula by value (cheaper: no copy is made).
    pub fn add_owned(&mut self, formula: Formula, weight: u64, tag: usize) -> usize {
        self.add_simplified(formula.into_simplified(), weight, tag)
    }

    /// Like [`Merger::add`] for a formula the caller already simplified.
    pub fn add_simplified(&mut self, formula: Formula, weight: u64, tag: usize) -> usize {
        let mut hasher = FastHasher::default();
        canonical_hash(&formula, &mut hasher);
        let i = self.soft.len();
        let head = self.by_hash.entry(hasher.finish()).or_insert(NONE);
        let mut at = *head;
        while at != NONE {
            let k = at as usize;
            if canonical_cmp(&self.soft[k].formula, &formula).is_eq() {
                self.soft[k].weight = self.soft[k].weight.saturating_add(weight);
                return k;
            }
            at = self.next[k];
        }
        // New: pushed at the head of its chain (lookups compare full formulas, so the
        // chain order does not matter; the merged list keeps first-occurrence order).
        self.next.push(*head);
        *head = i as u32;
        self.soft.push(Soft {
            formula,
            weight,
            tag,
        });
        i
    }

    /// Adds `weight` to constraint `index` (one returned by an `add`), for callers that
    /// know a residual equals one already added without building it again.
    /// Returns `false`, changing nothing, when there is no such constraint.
    pub fn add_weight(&mut self, index: usize, weight: u64) -> bool {
        match self.soft.get_mut(index) {
            Some(s) => {
                s.weight = s.weight.saturating_add(weight);
                true
            }
            None => false,
        }
    }

    pub fn len(&self) -> usize {
        self.soft.len()
    }

    pub fn is_empty(&self) -> bool {
        self.soft.is_empty()
    }

    pub fn finish(self) -> Vec<Soft> {
        self.soft
    }
}

/// Merges a list of soft constraints (see the module docs).
pub fn merge(soft: impl IntoIterator<Item = Soft>) -> Vec<Soft> {
    let mut merger = Merger::new();
    for s in soft {
        merger.add_owned(s.formula, s.weight, s.tag);
    }
    merger.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::problem::Cmp;

    #[test]
    fn identical_residuals_sum_their_weights() {
        let a = Formula::And(vec![
            Formula::threshold(0, Cmp::Lt, 1.0),
            Formula::threshold(1, Cmp::Gt, 2.0),
        ]);
        let b = Formula::And(vec![
            Formula::threshold(1, Cmp::Gt, 2.0),
            Formula::threshold(0, Cmp::Lt, 1.0).not().not(),
        ]);
        let c = Formula::threshold(0, Cmp::Lt, 1.5);
        let merged = merge(vec![
            Soft {
                formula: a,
                weight: 2,
                tag: 7,
            },
            Soft {
                formula: c,
                weight: 1,
                tag: 8,
            },
            Soft {
                formula: b,
                weight: 3,
                tag: 9,
            },
        ]);
        assert_eq!(merged.len(), 2);
        assert_eq!((merged[0].weight, merged[0].tag), (5, 7));
        assert_eq!((merged[1].weight, merged[1].tag), (1, 8));
    }
}
