//! The exact solver: branch and bound over boxes of grid cells.
//!
//! Takes a [`Compiled`] problem (every atom on one hole) and when to stop (a deadline, a
//! cancel), and produces the point (one cell per hole) of maximum satisfied soft weight
//! among those satisfying every hard constraint, with a flag saying whether the search
//! finished (then the point is a global optimum) or was stopped (then it is the best found).
//!
//! A box is a range of cells per hole. Each box carries only the constraints its ranges
//! leave *undecided*, plus the weight of those they already satisfy, so deep boxes are
//! cheap. Upper bound of a box = satisfied + undecided weight; a hard constraint false on
//! a box prunes it. Boxes whose bound does not beat the incumbent are pruned. A box is split
//! on the hole carrying the most undecided atom weight (in a sample of at most
//! [`SAMPLE`] undecided constraints), at the median of those atoms' thresholds, so both
//! halves decide some atoms. The search is depth first, better bound first; the incumbent
//! is seeded by coordinate ascent and replaced only on strict improvement.
//!
//! Probing (`solve::trim`) does what many levels of splitting would do over long work
//! lists: at the root every hole's range is cut down, twice over, to the cells whose
//! one-hole upper bound beats the incumbent, and a box with at least [`TRIM_FROM`]
//! undecided constraints probes its split hole before splitting. Both halves of a split
//! are evaluated in one pass over the parent's list, and constraints that do not mention
//! the split hole are carried over without evaluation.
//!
//! Ties: among optimal points the reported one is the first reached in this deterministic
//! order (the seed if it is optimal; otherwise the first optimal leaf, children with equal
//! bounds visited lower cells first). `solve::values` then moves it inside its optimal
//! intervals.

use rayon::prelude::*;

use super::grid::{Compiled, Kind, Tri};
use super::profile::{ascend, hard_part, objective, soft_part};
use super::trim::trim;
use super::Stop;

/// Undecided constraints inspected to choose a split.
pub const SAMPLE: usize = 512;
/// Work lists longer than this are filtered in parallel.
const PARALLEL_FROM: usize = 1 << 15;
/// Boxes with at least this many undecided constraints probe their split hole first.
pub const TRIM_FROM: usize = 2048;
/// Rounds of probing every hole at the root.
const TRIM_ROUNDS: usize = 2;
/// Coordinate-ascent rounds for the seed.
const SEED_ROUNDS: usize = 2;

pub struct Outcome {
    /// The best point found, if any satisfies the hard constraints.
    pub point: Option<Vec<u32>>,
    /// A best-effort point when none satisfying the hard constraints was found.
    pub fallback: Vec<u32>,
    /// Soft weight of the non-constant constraints satisfied at `point`.
    pub best: u64,
    pub optimal: bool,
    pub nodes: u64,
}

struct Frame {
    lo: Vec<u32>,
    hi: Vec<u32>,
    list: Vec<u32>,
    sat: u64,
    unknown: u64,
}

/// What a box leaves of a parent's work list.
pub(super) struct Refined {
    pub list: Vec<u32>,
    pub sat: u64,
    pub unknown: u64,
    pub hard_false: bool,
}

pub fn search(c: &Compiled, stop: Stop) -> Outcome {
    let start: Vec<u32> = c.bounds.iter().map(|b| b.0).collect();
    let seed = ascend(c, start, SEED_ROUNDS, stop.deadline);
    let seed_key = objective(c, &seed);
    let mut point = None;
    let mut best = 0u64;
    if hard_part(seed_key) == c.hard_count as u64 && !c.hard_false {
        best = soft_part(seed_key);
        point = Some(seed.clone());
    }
    let mut outcome = Outcome {
        point,
        fallback: seed,
        best,
        optimal: false,
        nodes: 0,
    };
    if c.hard_false {
        outcome.optimal = true;
        return outcome;
    }

    let mut lo: Vec<u32> = c.bounds.iter().map(|b| b.0).collect();
    let mut hi: Vec<u32> = c.bounds.iter().map(|b| b.1).collect();
    let all: Vec<u32> = (0..c.cons.len() as u32).collect();
    let mut root = refine(c, &all, &lo, &hi);
    if root.hard_false {
        outcome.optimal = true;
        return outcome;
    }
    if outcome.point.is_some() {
        for _ in 0..TRIM_ROUNDS {
            for h in 0..c.holes() {
                if stop.now() {
                    return outcome;
                }
                match trim(c, &lo, &hi, &root.list, root.sat, h, outcome.best) {
                    Some((a, b)) => (lo[h], hi[h]) = (a, b),
                    None => {
                        // No point of the box beats the seed: it is optimal.
                        outcome.optimal = true;
                        return outcome;
                    }
                }
            }
            let sat = root.sat;
            root = refine(c, &root.list, &lo, &hi);
            root.sat += sat;
            if root.hard_false {
                outcome.optimal = true;
                return outcome;
            }
        }
    }
    let mut stack = vec![Frame {
        lo,
        hi,
        list: root.list,
        sat: root.sat,
        unknown: root.unknown,
    }];
    while let Some(mut f) = stack.pop() {
        outcome.nodes += 1;
        if stop.now() {
            return outcome;
        }
        let beaten = |bound: u64, o: &Outcome| o.point.is_some() && bound <= o.best;
        if beaten(f.sat + f.unknown, &outcome) {
            continue;
        }
        if f.list.is_empty() {
            outcome.best = f.sat;
            outcome.point = Some(f.lo);
            continue;
        }
        let (h, mut m) = choose_split(c, &f);
        if f.list.len() >= TRIM_FROM && outcome.point.is_some() {
            // Long work lists make deep splitting expensive; probe the hole first.
            let Some((a, b)) = trim(c, &f.lo, &f.hi, &f.list, f.sat, h, outcome.best) else {
                continue;
            };
            (f.lo[h], f.hi[h]) = (a, b);
            if a == b {
                let r = refine(c, &f.list, &f.lo, &f.hi);
                let sat = f.sat + r.sat;
                if !r.hard_false && !beaten(sat + r.unknown, &outcome) {
                    stack.push(Frame {
                        list: r.list,
                        sat,
                        unknown: r.unknown,
                        ..f
                    });
                }
                continue;
            }
            m = m.clamp(a + 1, b);
        }
        let mut left_hi = f.hi.clone();
        left_hi[h] = m - 1;
        let mut right_lo = f.lo.clone();
        right_lo[h] = m;
        let (left, right) = refine_split(c, &f.list, [(&f.lo, &left_hi), (&right_lo, &f.hi)], h, m);
        let mut children = Vec::with_capacity(2);
        for (r, lo, hi) in [
            (left, f.lo.clone(), left_hi),
            (right, right_lo, f.hi.clone()),
        ] {
            let sat = f.sat + r.sat;
            if r.hard_false || beaten(sat + r.unknown, &outcome) {
                continue;
            }
            children.push(Frame {
                lo,
                hi,
                list: r.list,
                sat,
                unknown: r.unknown,
            });
        }
        // Depth first, better bound on top; on equal bounds the left (lower cells) child
        // is explored first.
        if children.len() == 2
            && children[0].sat + children[0].unknown >= children[1].sat + children[1].unknown
        {
            children.swap(0, 1);
        }
        stack.extend(children);
    }
    outcome.optimal = true;
    outcome
}

/// The constraints of `list` the box `lo..=hi` leaves undecided, and the weight of those it
/// satisfies.
pub(super) fn refine(c: &Compiled, list: &[u32], lo: &[u32], hi: &[u32]) -> Refined {
    let one = |chunk: &[u32]| {
        let mut r = Refined {
            list: Vec::new(),
            sat: 0,
            unknown: 0,
            hard_false: false,
        };
        for &i in chunk {
            let con = c.cons[i as usize];
            match c.eval3(con.root, lo, hi) {
                Tri::True if !con.hard => r.sat += con.weight,
                Tri::True => {}
                Tri::False if con.hard => {
                    r.hard_false = true;
                    return r;
                }
                Tri::False => {}
                Tri::Unknown => {
                    r.list.push(i);
                    if !con.hard {
                        r.unknown += con.weight;
                    }
                }
            }
        }
        r
    };
    if list.len() < PARALLEL_FROM {
        return one(list);
    }
    let parts: Vec<Refined> = list.par_chunks(PARALLEL_FROM / 4).map(one).collect();
    let mut r = Refined {
        list: Vec::with_capacity(parts.iter().map(|p| p.list.len()).sum()),
        sat: 0,
        unknown: 0,
        hard_false: false,
    };
    for p in parts {
        r.list.extend(p.list);
        r.sat += p.sat;
        r.unknown += p.unknown;
        r.hard_false |= p.hard_false;
    }
    r
}

/// Both halves of a split at once: each constraint is read once, and one that does not
/// mention the split hole keeps its status without being evaluated.
fn refine_split(
    c: &Compiled,
    list: &[u32],
    boxes: [(&[u32], &[u32]); 2],
    h: usize,
    m: u32,
) -> (Refined, Refined) {
    let bit = 1u64 << (h % 64);
    let one = |chunk: &[u32]| {
        let mut out = [Refined::empty(), Refined::empty()];
        for &i in chunk {
            let con = c.cons[i as usize];
            let truths = if con.mask & bit == 0 {
                (Tri::Unknown, Tri::Unknown)
            } else {
                c.eval_split(&con, boxes, h as u32, m)
            };
            for (r, t) in out.iter_mut().zip([truths.0, truths.1]) {
                r.record(i, &con, t);
            }
        }
        out
    };
    if list.len() < PARALLEL_FROM {
        let [l, r] = one(list);
        return (l, r);
    }
    let parts: Vec<[Refined; 2]> = list.par_chunks(PARALLEL_FROM / 4).map(one).collect();
    let mut out = [Refined::empty(), Refined::empty()];
    for part in parts {
        for (o, p) in out.iter_mut().zip(part) {
            o.absorb(p);
        }
    }
    let [l, r] = out;
    (l, r)
}

impl Refined {
    fn empty() -> Refined {
        Refined {
            list: Vec::new(),
            sat: 0,
            unknown: 0,
            hard_false: false,
        }
    }

    fn record(&mut self, i: u32, con: &super::grid::Constraint, t: Tri) {
        match t {
            Tri::True if !con.hard => self.sat += con.weight,
            Tri::True => {}
            Tri::False => self.hard_false |= con.hard,
            Tri::Unknown => {
                self.list.push(i);
                if !con.hard {
                    self.unknown += con.weight;
                }
            }
        }
    }

    fn absorb(&mut self, p: Refined) {
        self.list.extend(p.list);
        self.sat += p.sat;
        self.unknown += p.unknown;
        self.hard_false |= p.hard_false;
    }
}

/// The hole to split and the first cell of the right half (`lo[h] < m <= hi[h]`).
fn choose_split(c: &Compiled, f: &Frame) -> (usize, u32) {
    let n = c.holes();
    let mut weight = vec![0u128; n];
    let mut cuts: Vec<Vec<u32>> = vec![Vec::new(); n];
    let step = f.list.len().div_ceil(SAMPLE).max(1);
    for &i in f.list.iter().step_by(step) {
        let con = c.cons[i as usize];
        // Hard constraints get the weight of a light soft one so feasibility splits happen.
        let w = if con.hard { 1 } else { con.weight.max(1) };
        undecided_atoms(c, con.root, f, &mut |h, m| {
            weight[h] += u128::from(w);
            cuts[h].push(m);
        });
    }
    let h = (0..n)
        .filter(|&h| !cuts[h].is_empty())
        .max_by(|&a, &b| weight[a].cmp(&weight[b]).then(b.cmp(&a)));
    match h {
        Some(h) => {
            let mid = cuts[h].len() / 2;
            let (_, &mut m, _) = cuts[h].select_nth_unstable(mid);
            (h, m)
        }
        None => {
            // Unreachable for a non-empty list (an undecided constraint has an undecided
            // atom); split the widest range so the search still terminates.
            let h = (0..n).max_by_key(|&h| f.hi[h] - f.lo[h]).unwrap_or(0);
            (h, f.lo[h] + (f.hi[h] - f.lo[h]).div_ceil(2))
        }
    }
}

/// Calls `visit(hole, split)` for every undecided atom under node `n` in the box.
fn undecided_atoms(c: &Compiled, n: u32, f: &Frame, visit: &mut impl FnMut(usize, u32)) {
    let node = c.nodes[n as usize];
    let h = node.a as usize;
    match node.kind {
        Kind::False | Kind::True => {}
        Kind::Below | Kind::AtLeast => {
            if f.lo[h] < node.b && node.b <= f.hi[h] {
                visit(h, node.b);
            }
        }
        Kind::Is | Kind::IsNot => {
            let p = node.b;
            if f.lo[h] <= p && p <= f.hi[h] && f.lo[h] < f.hi[h] {
                visit(h, if p > f.lo[h] { p } else { p + 1 });
            }
        }
        Kind::And | Kind::Or => {
            for &k in &c.kids[node.a as usize..(node.a + node.b) as usize] {
                if c.eval3(k, &f.lo, &f.hi) == Tri::Unknown {
                    undecided_atoms(c, k, f, visit);
                }
            }
        }
    }
}
