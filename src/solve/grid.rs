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
    /// Bit `h % 64` is set for every hole `h` the constraint mentions, so a clear bit
    /// proves a hole absent.
    pub mask: u64,
    pub shape: Shape,
}

/// The common shapes get a loop instead of a tree walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// Anything: walk the tree from `root`.
    Tree,
    /// A conjunction of the atoms `nodes[start..start + len]` (a single atom is one).
    All { start: u32, len: u32 },
    /// A disjunction of the atoms `nodes[start..start + len]`.
    Any { start: u32, len: u32 },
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
    /// Scratch for `add`: ids of children compiled but not yet attached (empty between
    /// calls).
    pending: Vec<u32>,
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
    let mut live = a.terms.iter().filter(|t| t.1 != 0.0);
    let &(h, c) = live.next()?;
    if live.next().is_some() {
        return None;
    }
    Some(if c == 1.0 {
        (h, a.cmp, a.constant)
    } else if c > 0.0 {
        (h, a.cmp, a.constant / c)
    } else {
        (h, a.cmp.mirror(), a.constant / c)
    })
}

impl Compiled {
    /// Compiles a validated problem. Fails when an atom mentions several holes.
    pub fn new(problem: &Problem) -> Result<Compiled, SolveError> {
        let n = problem.holes.len();
        // No simplification pass here: the arena folds constants itself, and a formula the
        // bounds decide is recognised by evaluating it over the whole bounds box.
        let formulas: Vec<(&Formula, u64, bool)> = problem
            .soft
            .iter()
            .map(|s| (&s.formula, s.weight, false))
            .chain(problem.hard.iter().map(|f| (f, 0, true)))
            .collect();

        // Every atom gets an id in traversal order (the order `add` visits them too). Its
        // point cell comes from sorting (constant, id) pairs per hole, which is much
        // cheaper than a binary search per atom once there are millions of them.
        const BOUND: u32 = u32::MAX;
        let mut pairs: Vec<Vec<(f64, u32)>> = vec![Vec::new(); n];
        for (h, spec) in problem.holes.iter().enumerate() {
            for b in [spec.lo, spec.hi] {
                if b.is_finite() {
                    pairs[h].push((unsigned_zero(b), BOUND));
                }
            }
        }
        let mut atoms = 0u32;
        let mut several_holes = false;
        for (f, _, _) in &formulas {
            f.for_each_atom(&mut |a| {
                match as_threshold(a) {
                    Some((h, _, c)) if c.is_finite() => pairs[h].push((unsigned_zero(c), atoms)),
                    Some(_) => {}
                    None => several_holes |= a.terms.iter().any(|t| t.1 != 0.0),
                }
                atoms += 1;
            });
        }
        if several_holes {
            let why = unsupported_shape(problem).unwrap_or_default();
            return Err(SolveError::UnsupportedShape(why));
        }
        let mut atom_cell = vec![0u32; atoms as usize];
        let mut consts: Vec<Vec<f64>> = Vec::with_capacity(n);
        let mut in_constraint: Vec<Vec<bool>> = Vec::with_capacity(n);
        for mut ps in pairs {
            ps.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
            let mut cs: Vec<f64> = Vec::new();
            let mut flags: Vec<bool> = Vec::new();
            for (c, id) in ps {
                if cs.last().is_none_or(|l| l.total_cmp(&c).is_ne()) {
                    cs.push(c);
                    flags.push(false);
                }
                let last = cs.len() - 1;
                if id != BOUND {
                    flags[last] = true;
                    atom_cell[id as usize] = 2 * last as u32 + 1;
                }
            }
            consts.push(cs);
            in_constraint.push(flags);
        }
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
            pending: Vec::new(),
        };
        let mut seen: Vec<u32> = Vec::new();
        let lo: Vec<u32> = compiled.bounds.iter().map(|b| b.0).collect();
        let hi: Vec<u32> = compiled.bounds.iter().map(|b| b.1).collect();
        let mut next_atom = 0usize;
        for &(f, weight, hard) in &formulas {
            let (nodes, kids) = (compiled.nodes.len(), compiled.kids.len());
            let root = compiled.add(f, false, &atom_cell, &mut next_atom);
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
            let shape = compiled.shape_of(root);
            // The atoms of this formula are the nodes just pushed.
            let mut mask = 0u64;
            seen.clear();
            seen.extend(
                compiled.nodes[nodes..]
                    .iter()
                    .filter(|node| node.kind.is_atom())
                    .map(|node| node.a),
            );
            seen.sort_unstable();
            seen.dedup();
            for &h in &seen {
                compiled.by_hole[h as usize].push(idx);
                mask |= 1 << (h % 64);
            }
            compiled.cons.push(Constraint {
                root,
                weight,
                hard,
                mask,
                shape,
            });
            compiled.hard_count += usize::from(hard);
        }
        Ok(compiled)
    }

    fn shape_of(&self, root: u32) -> Shape {
        let node = self.nodes[root as usize];
        match node.kind {
            Kind::Below | Kind::AtLeast | Kind::Is | Kind::IsNot => Shape::All {
                start: root,
                len: 1,
            },
            Kind::And | Kind::Or => {
                let kids = &self.kids[node.a as usize..(node.a + node.b) as usize];
                // Atom children are pushed just before their parent, in order.
                let start = root - node.b;
                let contiguous = kids
                    .iter()
                    .enumerate()
                    .all(|(i, &k)| k == start + i as u32 && self.nodes[k as usize].kind.is_atom());
                match (contiguous, node.kind) {
                    (true, Kind::And) => Shape::All { start, len: node.b },
                    (true, _) => Shape::Any { start, len: node.b },
                    (false, _) => Shape::Tree,
                }
            }
            Kind::True | Kind::False => Shape::Tree,
        }
    }

    /// Truth of constraint `con` in the two halves of a box split on hole `h` before
    /// cell `m` (left: `lo..=left_hi`, right: `right_lo..=hi`), in one pass.
    #[inline]
    pub fn eval_split(
        &self,
        con: &Constraint,
        boxes: [(&[u32], &[u32]); 2],
        h: u32,
        m: u32,
    ) -> (Tri, Tri) {
        let (start, len, conj) = match con.shape {
            Shape::Tree => {
                let [(l_lo, l_hi), (r_lo, r_hi)] = boxes;
                return (
                    self.eval3(con.root, l_lo, l_hi),
                    self.eval3(con.root, r_lo, r_hi),
                );
            }
            Shape::All { start, len } => (start, len, true),
            Shape::Any { start, len } => (start, len, false),
        };
        let (lo, hi) = (boxes[0].0, boxes[1].1);
        let (stop, go) = if conj {
            (Tri::False, Tri::True)
        } else {
            (Tri::True, Tri::False)
        };
        let (mut left, mut right) = (go, go);
        for node in &self.nodes[start as usize..(start + len) as usize] {
            let a = node.a as usize;
            let (l, r) = if node.a == h {
                (atom3(node, lo[a], m - 1), atom3(node, m, hi[a]))
            } else {
                let t = atom3(node, lo[a], hi[a]);
                (t, t)
            };
            left = join(left, l, stop);
            right = join(right, r, stop);
            if left == stop && right == stop {
                break;
            }
        }
        (left, right)
    }

    fn push(&mut self, kind: Kind, a: u32, b: u32) -> u32 {
        self.nodes.push(Node { kind, a, b });
        (self.nodes.len() - 1) as u32
    }

    /// Adds `f` (negated when `neg`) to the arena in negation normal form.
    ///
    /// `cells[id]` is the point cell of the constant of the atom with traversal id `id`;
    /// `next` counts atoms in the same order as the constant-collection pass.
    fn add(&mut self, f: &Formula, neg: bool, cells: &[u32], next: &mut usize) -> u32 {
        match f {
            Formula::Const(b) => {
                let kind = if *b != neg { Kind::True } else { Kind::False };
                self.push(kind, 0, 0)
            }
            Formula::Not(g) => self.add(g, !neg, cells, next),
            Formula::And(fs) | Formula::Or(fs) => {
                let conj = matches!(f, Formula::And(_)) != neg;
                // Children's ids wait on a shared stack (their own children come and go
                // above them), so compiling a million formulas allocates nothing per node.
                let mark = self.pending.len();
                for g in fs {
                    let child = self.add(g, neg, cells, next);
                    self.pending.push(child);
                }
                let start = self.kids.len() as u32;
                let count = (self.pending.len() - mark) as u32;
                self.kids.extend(self.pending.drain(mark..));
                let kind = if conj { Kind::And } else { Kind::Or };
                self.push(kind, start, count)
            }
            Formula::Atom(a) => {
                let id = *next;
                *next += 1;
                self.add_atom(a, neg, cells.get(id).copied())
            }
        }
    }

    fn add_atom(&mut self, a: &super::problem::Atom, neg: bool, cell: Option<u32>) -> u32 {
        match as_threshold(a) {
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
                let p = match cell {
                    Some(p) => p,
                    None => point_cell(&self.consts[h], c),
                };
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
            Kind::Below | Kind::AtLeast | Kind::Is | Kind::IsNot => atom3(&node, lo[h], hi[h]),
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

impl Kind {
    pub fn is_atom(self) -> bool {
        matches!(self, Kind::Below | Kind::AtLeast | Kind::Is | Kind::IsNot)
    }
}

/// Truth of an atom node when its hole ranges over cells `lo..=hi`.
#[inline]
pub fn atom3(node: &Node, lo: u32, hi: u32) -> Tri {
    match node.kind {
        Kind::Below => below(lo, hi, node.b),
        Kind::AtLeast => not(below(lo, hi, node.b)),
        Kind::Is => is(lo, hi, node.b),
        Kind::IsNot => not(is(lo, hi, node.b)),
        Kind::True => Tri::True,
        Kind::False => Tri::False,
        Kind::And | Kind::Or => Tri::Unknown,
    }
}

/// Adds one child's truth to a running conjunction (`stop` = false) or disjunction
/// (`stop` = true).
#[inline]
pub fn join(acc: Tri, x: Tri, stop: Tri) -> Tri {
    if acc == stop || x == stop {
        stop
    } else if x == Tri::Unknown {
        Tri::Unknown
    } else {
        acc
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
