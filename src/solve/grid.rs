//! Compilation of a problem onto the grid of cells its constants induce.
//!
//! Takes a [`Problem`] whose atoms each mention one hole and produces a [`Compiled`]
//! problem: for each hole the sorted distinct finite constants it is compared with (and its
//! finite bounds), and every non-constant constraint as a flat node arena in negation normal
//! form whose atoms compare a *cell index* with a threshold.
//!
//! With constants `c_0 < … < c_{k-1}` a hole has `2k + 1` cells: even cell `2i` is the open
//! interval `(c_{i-1}, c_i)` (with `c_{-1} = -∞`, `c_k = +∞`) and odd cell `2i + 1` is the
//! point `c_i`. Every atom's truth is constant on a cell, so a box of cell ranges decides an
//! atom (true/false) or leaves it unknown, and an assignment of one cell per hole decides
//! every constraint. The cells allowed by a hole's bounds form one range, since finite
//! bounds are constants of the grid.

use super::error::SolveError;
use super::problem::{Cmp, Formula, Problem};

/// Three-valued truth.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tri {
    False,
    True,
    Unknown,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    False,
    True,
    /// `cell < t`
    Below,
    /// `cell >= t`
    AtLeast,
    /// `cell == t`
    Is,
    /// `cell != t`
    IsNot,
    /// `a` = first child in `kids`, `b` = number of children.
    And,
    Or,
}

/// One node: for atoms `a` is the hole and `b` the threshold cell.
#[derive(Debug, Clone, Copy)]
pub struct Node {
    pub kind: Kind,
    pub a: u32,
    pub b: u32,
}

#[derive(Debug, Clone, Copy)]
pub struct Constraint {
    pub root: u32,
    pub weight: u64,
    pub hard: bool,
}

#[derive(Debug, Clone)]
pub struct Compiled {
    /// Per hole, sorted distinct finite constants.
    pub consts: Vec<Vec<f64>>,
    /// Per hole, parallel to `consts`: does the constant occur in a constraint (rather than
    /// only as a bound)? The value rule treats bound-only ends as open-ended.
    pub in_constraint: Vec<Vec<bool>>,
    /// Per hole, the inclusive range of cells its bounds allow.
    pub bounds: Vec<(u32, u32)>,
    pub nodes: Vec<Node>,
    pub kids: Vec<u32>,
    /// The constraints the bounds leave undecided; soft ones first, in problem order.
    pub cons: Vec<Constraint>,
    /// Number of hard constraints in `cons`.
    pub hard_count: usize,
    /// Weight of soft constraints that hold for every value within the bounds.
    pub always_weight: u64,
    /// A hard formula false for every value within the bounds.
    pub hard_false: bool,
    /// Per hole, the constraints (indices into `cons`) that mention it.
    pub by_hole: Vec<Vec<u32>>,
}

/// Why a problem is outside the exact solver's shape, if it is.
pub fn unsupported_shape(problem: &Problem) -> Option<String> {
    let mut why = None;
    let mut check = |f: &Formula| {
        f.for_each_atom(&mut |a| {
            let live = a.terms.iter().filter(|t| t.1 != 0.0).count();
            if live > 1 && why.is_none() {
                why = Some(format!(
                    "an atom compares a sum over {live} holes (the exact solver needs one hole per atom)"
                ));
            }
        })
    };
    problem.soft.iter().for_each(|s| check(&s.formula));
    problem.hard.iter().for_each(&mut check);
    why
}

/// Checks bounds, hole indices, coefficients and the total weight.
pub fn validate(problem: &Problem) -> Result<(), SolveError> {
    for h in &problem.holes {
        if h.lo.is_nan()
            || h.hi.is_nan()
            || h.lo > h.hi
            || h.lo == f64::INFINITY
            || h.hi == f64::NEG_INFINITY
        {
            return Err(SolveError::InvalidBounds {
                hole: h.name.clone(),
                lo: h.lo,
                hi: h.hi,
            });
        }
    }
    let holes = problem.holes.len();
    let mut err = None;
    let mut check = |f: &Formula| {
        f.for_each_atom(&mut |a| {
            for &(h, c) in &a.terms {
                if err.is_some() {
                    return;
                }
                if h >= holes {
                    err = Some(SolveError::UnknownHole { index: h, holes });
                } else if !c.is_finite() {
                    err = Some(SolveError::InvalidCoefficient { hole: h, coeff: c });
                }
            }
        })
    };
    problem.soft.iter().for_each(|s| check(&s.formula));
    problem.hard.iter().for_each(&mut check);
    if let Some(e) = err {
        return Err(e);
    }
    problem
        .soft
        .iter()
        .try_fold(0u64, |acc, s| acc.checked_add(s.weight))
        .ok_or(SolveError::WeightOverflow)?;
    Ok(())
}

/// A single-hole atom as `hole CMP constant` (dividing by the coefficient; a non-unit
/// coefficient rounds the threshold to the nearest float).
fn as_threshold(a: &super::problem::Atom) -> Option<(usize, Cmp, f64)> {
    let live: Vec<&(usize, f64)> = a.terms.iter().filter(|t| t.1 != 0.0).collect();
    match live.as_slice() {
        [] => None,
        [(h, c)] if *c == 1.0 => Some((*h, a.cmp, a.constant)),
        [(h, c)] if *c > 0.0 => Some((*h, a.cmp, a.constant / c)),
        [(h, c)] => Some((*h, a.cmp.mirror(), a.constant / c)),
        _ => None,
    }
}

impl Compiled {
    /// Compiles a validated problem. Fails when an atom mentions several holes.
    pub fn new(problem: &Problem) -> Result<Compiled, SolveError> {
        if let Some(why) = unsupported_shape(problem) {
            return Err(SolveError::UnsupportedShape(why));
        }
        let n = problem.holes.len();
        // No simplification pass here: the arena folds constants itself, and a formula the
        // bounds decide is recognised by evaluating it over the whole bounds box.
        let formulas: Vec<(&Formula, u64, bool)> = problem
            .soft
            .iter()
            .map(|s| (&s.formula, s.weight, false))
            .chain(problem.hard.iter().map(|f| (f, 0, true)))
            .collect();

        let mut consts: Vec<Vec<f64>> = vec![Vec::new(); n];
        for (h, spec) in problem.holes.iter().enumerate() {
            for b in [spec.lo, spec.hi] {
                if b.is_finite() {
                    consts[h].push(unsigned_zero(b));
                }
            }
        }
        for (f, _, _) in &formulas {
            f.for_each_atom(&mut |a| {
                if let Some((h, _, c)) = as_threshold(a) {
                    if c.is_finite() {
                        consts[h].push(unsigned_zero(c));
                    }
                }
            });
        }
        let in_constraint: Vec<Vec<bool>> = consts
            .iter_mut()
            .zip(&problem.holes)
            .map(|(cs, spec)| {
                let nb = usize::from(spec.lo.is_finite()) + usize::from(spec.hi.is_finite());
                // The first `nb` entries are the bounds; mark the rest, then sort both.
                let mut tagged: Vec<(f64, bool)> =
                    cs.iter().enumerate().map(|(i, &c)| (c, i >= nb)).collect();
                tagged.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(y.1.cmp(&x.1)));
                let mut flags = Vec::with_capacity(tagged.len());
                cs.clear();
                for (c, from_constraint) in tagged {
                    if cs.last().is_some_and(|l: &f64| l.total_cmp(&c).is_eq()) {
                        continue; // the first of equal constants carries the flag (true first)
                    }
                    cs.push(c);
                    flags.push(from_constraint);
                }
                flags
            })
            .collect();
        let bounds = problem
            .holes
            .iter()
            .zip(&consts)
            .map(|(spec, cs)| {
                let lo = if spec.lo.is_finite() {
                    point_cell(cs, spec.lo)
                } else {
                    0
                };
                let hi = if spec.hi.is_finite() {
                    point_cell(cs, spec.hi)
                } else {
                    2 * cs.len() as u32
                };
                (lo, hi)
            })
            .collect();

        let mut compiled = Compiled {
            consts,
            in_constraint,
            bounds,
            nodes: Vec::new(),
            kids: Vec::new(),
            cons: Vec::new(),
            hard_count: 0,
            always_weight: 0,
            hard_false: false,
            by_hole: vec![Vec::new(); n],
        };
        let lo: Vec<u32> = compiled.bounds.iter().map(|b| b.0).collect();
        let hi: Vec<u32> = compiled.bounds.iter().map(|b| b.1).collect();
        for &(f, weight, hard) in &formulas {
            let (nodes, kids) = (compiled.nodes.len(), compiled.kids.len());
            let root = compiled.add(f, false);
            match compiled.eval3(root, &lo, &hi) {
                Tri::Unknown => {}
                decided => {
                    compiled.nodes.truncate(nodes);
                    compiled.kids.truncate(kids);
                    if decided == Tri::True && !hard {
                        compiled.always_weight = compiled.always_weight.saturating_add(weight);
                    }
                    compiled.hard_false |= hard && decided == Tri::False;
                    continue;
                }
            }
            let idx = compiled.cons.len() as u32;
            let mut seen: Vec<usize> = Vec::new();
            f.for_each_atom(&mut |a| {
                if let Some((h, _, _)) = as_threshold(a) {
                    seen.push(h);
                }
            });
            seen.sort_unstable();
            seen.dedup();
            for h in seen {
                compiled.by_hole[h].push(idx);
            }
            compiled.cons.push(Constraint { root, weight, hard });
            compiled.hard_count += usize::from(hard);
        }
        Ok(compiled)
    }

    fn push(&mut self, kind: Kind, a: u32, b: u32) -> u32 {
        self.nodes.push(Node { kind, a, b });
        (self.nodes.len() - 1) as u32
    }

    /// Adds `f` (negated when `neg`) to the arena in negation normal form.
    fn add(&mut self, f: &Formula, neg: bool) -> u32 {
        match f {
            Formula::Const(b) => {
                let kind = if *b != neg { Kind::True } else { Kind::False };
                self.push(kind, 0, 0)
            }
            Formula::Not(g) => self.add(g, !neg),
            Formula::And(fs) | Formula::Or(fs) => {
                let conj = matches!(f, Formula::And(_)) != neg;
                let children: Vec<u32> = fs.iter().map(|g| self.add(g, neg)).collect();
                let start = self.kids.len() as u32;
                self.kids.extend(&children);
                let kind = if conj { Kind::And } else { Kind::Or };
                self.push(kind, start, children.len() as u32)
            }
            Formula::Atom(a) => match as_threshold(a) {
                None => {
                    let kind = if a.cmp.holds(0.0, a.constant) != neg {
                        Kind::True
                    } else {
                        Kind::False
                    };
                    self.push(kind, 0, 0)
                }
                Some((h, cmp, c)) => {
                    let cmp = if neg { cmp.negate() } else { cmp };
                    if !c.is_finite() {
                        let kind = if cmp.holds(0.0, c) {
                            Kind::True
                        } else {
                            Kind::False
                        };
                        return self.push(kind, 0, 0);
                    }
                    let p = point_cell(&self.consts[h], c);
                    let (kind, t) = match cmp {
                        Cmp::Lt => (Kind::Below, p),
                        Cmp::Le => (Kind::Below, p + 1),
                        Cmp::Gt => (Kind::AtLeast, p + 1),
                        Cmp::Ge => (Kind::AtLeast, p),
                        Cmp::Eq => (Kind::Is, p),
                        Cmp::Ne => (Kind::IsNot, p),
                    };
                    self.push(kind, h as u32, t)
                }
            },
        }
    }

    pub fn holes(&self) -> usize {
        self.consts.len()
    }

    /// Truth of node `n` over the box `lo..=hi` (per hole, inclusive cell ranges).
    pub fn eval3(&self, n: u32, lo: &[u32], hi: &[u32]) -> Tri {
        let node = self.nodes[n as usize];
        let h = node.a as usize;
        match node.kind {
            Kind::False => Tri::False,
            Kind::True => Tri::True,
            Kind::Below => below(lo[h], hi[h], node.b),
            Kind::AtLeast => not(below(lo[h], hi[h], node.b)),
            Kind::Is => is(lo[h], hi[h], node.b),
            Kind::IsNot => not(is(lo[h], hi[h], node.b)),
            Kind::And | Kind::Or => {
                let conj = node.kind == Kind::And;
                let (stop, go) = if conj {
                    (Tri::False, Tri::True)
                } else {
                    (Tri::True, Tri::False)
                };
                let mut all = go;
                for &k in &self.kids[node.a as usize..(node.a + node.b) as usize] {
                    match self.eval3(k, lo, hi) {
                        t if t == stop => return stop,
                        Tri::Unknown => all = Tri::Unknown,
                        _ => {}
                    }
                }
                all
            }
        }
    }

    /// The cell holding value `v` for hole `h`.
    pub fn cell_of(&self, h: usize, v: f64) -> u32 {
        let cs = &self.consts[h];
        let v = unsigned_zero(v);
        match cs.binary_search_by(|c| c.total_cmp(&v)) {
            Ok(i) => 2 * i as u32 + 1,
            Err(i) => 2 * i as u32,
        }
    }
}

/// The odd cell of constant `c`, which must be in `cs`.
fn point_cell(cs: &[f64], c: f64) -> u32 {
    let c = unsigned_zero(c);
    let i = cs.partition_point(|x| x.total_cmp(&c).is_lt());
    2 * i as u32 + 1
}

/// `-0.0 == 0.0` in every comparison, so the grid keeps one of them (sorting and searching
/// use `total_cmp`, which would tell them apart).
fn unsigned_zero(c: f64) -> f64 {
    if c == 0.0 {
        0.0
    } else {
        c
    }
}

fn below(lo: u32, hi: u32, t: u32) -> Tri {
    if hi < t {
        Tri::True
    } else if lo >= t {
        Tri::False
    } else {
        Tri::Unknown
    }
}

fn is(lo: u32, hi: u32, p: u32) -> Tri {
    if p < lo || p > hi {
        Tri::False
    } else if lo == hi {
        Tri::True
    } else {
        Tri::Unknown
    }
}

fn not(t: Tri) -> Tri {
    match t {
        Tri::True => Tri::False,
        Tri::False => Tri::True,
        Tri::Unknown => Tri::Unknown,
    }
}
