//! Constant folding and canonical form of residual formulas.
//!
//! [`Formula::simplify`] takes any formula and returns an equivalent one in negation normal
//! form with no `Not` node: negations are pushed into atoms (`¬(x < c)` is `x >= c`, exact
//! over the reals), nested `And`/`Or` are flattened, constants are folded, children are
//! sorted and deduplicated, and atoms are normalised (terms merged and sorted by hole, zero
//! coefficients dropped, `-x < c` rewritten as `x > -c`, an atom against ±infinity or NaN
//! folded to the constant it is for every finite value). Equal residuals therefore become
//! structurally identical, which is what [`crate::solve::merge`] relies on.

use std::cmp::Ordering;
use std::hash::{Hash, Hasher};

use super::problem::{Atom, Formula};

impl Formula {
    /// An equivalent formula in canonical negation normal form (see the module docs).
    pub fn simplify(&self) -> Formula {
        nnf(self.clone(), false)
    }

    /// [`Formula::simplify`] reusing this formula's allocations (atoms keep their term
    /// vectors), for callers that produce residuals by the million.
    pub fn into_simplified(self) -> Formula {
        nnf(self, false)
    }

    /// True when the formula mentions no hole.
    pub fn is_const(&self) -> bool {
        matches!(self, Formula::Const(_))
    }
}

fn nnf(f: Formula, negated: bool) -> Formula {
    match f {
        Formula::Const(b) => Formula::Const(b != negated),
        Formula::Atom(a) => normalise_atom(a, negated),
        Formula::Not(g) => nnf(*g, !negated),
        Formula::And(fs) => junction(fs, negated, !negated),
        Formula::Or(fs) => junction(fs, negated, negated),
    }
}

/// Simplifies the children of an `And` (`conjunction`) or `Or` under `negated`.
fn junction(fs: Vec<Formula>, negated: bool, conjunction: bool) -> Formula {
    // The absorbing element: false for a conjunction, true for a disjunction.
    let absorbing = !conjunction;
    let mut kids = Vec::with_capacity(fs.len());
    for f in fs {
        match nnf(f, negated) {
            Formula::Const(b) if b == absorbing => return Formula::Const(absorbing),
            Formula::Const(_) => {}
            Formula::And(inner) if conjunction => kids.extend(inner),
            Formula::Or(inner) if !conjunction => kids.extend(inner),
            other => kids.push(other),
        }
    }
    kids.sort_by(canonical_cmp);
    kids.dedup_by(|a, b| canonical_cmp(a, b) == Ordering::Equal);
    match kids.len() {
        0 => Formula::Const(!absorbing),
        1 => kids.pop().unwrap_or(Formula::Const(!absorbing)),
        _ if conjunction => Formula::And(kids),
        _ => Formula::Or(kids),
    }
}

fn normalise_atom(a: Atom, negated: bool) -> Formula {
    let cmp = if negated { a.cmp.negate() } else { a.cmp };
    let mut merged = a.terms;
    if merged.len() > 1 {
        merged.sort_by_key(|t| t.0);
        merged.dedup_by(|next, kept| {
            let same = next.0 == kept.0;
            if same {
                kept.1 += next.1;
            }
            same
        });
    }
    merged.retain(|t| t.1 != 0.0);
    // With finite coefficients and finite hole values the left side is finite, so the
    // comparison with ±inf or NaN has the same outcome for every value; 0 stands for any.
    let all_finite = merged.iter().all(|t| t.1.is_finite());
    if merged.is_empty() || (all_finite && !a.constant.is_finite()) {
        return Formula::Const(cmp.holds(0.0, a.constant));
    }
    let mut constant = a.constant;
    let mut cmp = cmp;
    if merged.len() == 1 && merged[0].1 == -1.0 {
        // -x CMP c  ⇔  x MIRROR(CMP) -c, exactly (negation is exact in floating point).
        merged[0].1 = 1.0;
        constant = -constant;
        cmp = cmp.mirror();
    }
    if constant == 0.0 {
        constant = 0.0; // one zero: -0.0 and 0.0 compare equal, make them identical too
    }
    Formula::Atom(Atom {
        terms: merged,
        cmp,
        constant,
    })
}

/// A total structural order on formulas (floats by `total_cmp`), used to sort children.
pub fn canonical_cmp(a: &Formula, b: &Formula) -> Ordering {
    fn rank(f: &Formula) -> u8 {
        match f {
            Formula::Const(_) => 0,
            Formula::Atom(_) => 1,
            Formula::Not(_) => 2,
            Formula::And(_) => 3,
            Formula::Or(_) => 4,
        }
    }
    match (a, b) {
        (Formula::Const(x), Formula::Const(y)) => x.cmp(y),
        (Formula::Atom(x), Formula::Atom(y)) => atom_cmp(x, y),
        (Formula::Not(x), Formula::Not(y)) => canonical_cmp(x, y),
        (Formula::And(xs), Formula::And(ys)) | (Formula::Or(xs), Formula::Or(ys)) => {
            for (x, y) in xs.iter().zip(ys) {
                let o = canonical_cmp(x, y);
                if o != Ordering::Equal {
                    return o;
                }
            }
            xs.len().cmp(&ys.len())
        }
        _ => rank(a).cmp(&rank(b)),
    }
}

fn atom_cmp(x: &Atom, y: &Atom) -> Ordering {
    for (s, t) in x.terms.iter().zip(&y.terms) {
        let o = s.0.cmp(&t.0).then(s.1.total_cmp(&t.1));
        if o != Ordering::Equal {
            return o;
        }
    }
    x.terms
        .len()
        .cmp(&y.terms.len())
        .then(x.cmp.cmp(&y.cmp))
        .then(x.constant.total_cmp(&y.constant))
}

/// Hashes a formula structurally (floats by bit pattern), consistent with
/// [`canonical_cmp`] equality.
pub fn canonical_hash(f: &Formula, state: &mut impl Hasher) {
    match f {
        Formula::Const(b) => (0u8, *b).hash(state),
        Formula::Atom(a) => {
            1u8.hash(state);
            for (h, c) in &a.terms {
                (h, c.to_bits()).hash(state);
            }
            (a.cmp, a.constant.to_bits()).hash(state);
        }
        Formula::Not(g) => {
            2u8.hash(state);
            canonical_hash(g, state);
        }
        Formula::And(fs) | Formula::Or(fs) => {
            (
                if matches!(f, Formula::And(_)) {
                    3u8
                } else {
                    4u8
                },
                fs.len(),
            )
                .hash(state);
            fs.iter().for_each(|g| canonical_hash(g, state));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::problem::Cmp;

    fn t(h: usize, cmp: Cmp, c: f64) -> Formula {
        Formula::threshold(h, cmp, c)
    }

    #[test]
    fn negation_is_pushed_into_atoms() {
        let f = Formula::And(vec![t(0, Cmp::Lt, 1.0), t(1, Cmp::Ge, 2.0)]).not();
        assert_eq!(
            f.simplify(),
            Formula::Or(vec![t(0, Cmp::Ge, 1.0), t(1, Cmp::Lt, 2.0)])
        );
    }

    #[test]
    fn infinite_constants_fold() {
        assert_eq!(
            t(0, Cmp::Lt, f64::INFINITY).simplify(),
            Formula::Const(true)
        );
        assert_eq!(
            t(0, Cmp::Gt, f64::INFINITY).simplify(),
            Formula::Const(false)
        );
        assert_eq!(
            t(0, Cmp::Eq, f64::INFINITY).simplify(),
            Formula::Const(false)
        );
        let f = Formula::And(vec![t(0, Cmp::Lt, f64::INFINITY), t(1, Cmp::Gt, 3.0)]);
        assert_eq!(f.simplify(), t(1, Cmp::Gt, 3.0));
    }

    #[test]
    fn order_and_duplicates_do_not_matter() {
        let a = Formula::Or(vec![
            t(1, Cmp::Gt, 3.0),
            t(0, Cmp::Le, 2.0),
            t(1, Cmp::Gt, 3.0),
        ]);
        let b = Formula::Or(vec![
            t(0, Cmp::Le, 2.0),
            Formula::Or(vec![t(1, Cmp::Gt, 3.0)]),
        ]);
        assert_eq!(a.simplify(), b.simplify());
    }

    #[test]
    fn negative_unit_coefficient_is_mirrored() {
        let f = Formula::Atom(Atom {
            terms: vec![(0, -1.0)],
            cmp: Cmp::Lt,
            constant: 2.0,
        });
        assert_eq!(f.simplify(), t(0, Cmp::Gt, -2.0));
        let g = Formula::Atom(Atom {
            terms: vec![(0, 1.0), (0, -1.0)],
            cmp: Cmp::Lt,
            constant: 2.0,
        });
        assert_eq!(g.simplify(), Formula::Const(true));
    }
}
