//! Which optimal point: a second branch and bound, among the points that reach the
//! optimum, for the one the evidence finds most plausible.
//!
//! Takes a [`Compiled`] problem, an optimal point (its soft weight is the target), and a
//! score per cell of every hole (`cell_scores`: the log of the posterior weight the
//! evidence puts on the cell's values); produces the point of maximum total score among
//! those satisfying every hard constraint with the target soft weight.
//!
//! Why it is needed: optimal points form a union of boxes, not one box. An "unsafe" click
//! on a sidewalk 7.6 m from a person and 2 m from a car is explained by `?d_person ≥ 7.6`
//! or by `?d_car ≥ 2`; both are optimal, and moving holes one at a time inside their
//! intervals (`values`) cannot go from one to the other. The evidence can: the first
//! choice leaves `?d_person` a sliver of values few pixels support, the second keeps
//! every hole in a wide, well-supported cell.
//!
//! The search is the exact solver's (boxes of cell ranges, constraints carried while
//! undecided), with the objective reversed into a constraint — a box whose satisfied plus
//! undecided weight falls short of the target is pruned — and the score as the thing to
//! maximise: a box's bound is the sum over holes of the best cell score in its range. It
//! stops at a node or work budget or the deadline and then returns the best point found,
//! which is never worse than the point it started from.

use std::time::Instant;

use super::exact::refine;
use super::grid::{Compiled, Kind, Tri};
use super::posterior::stated_factor;
use super::problem::ValueEvidence;
use super::profile::{hard_part, objective, soft_part};
use super::values::interval;

/// Boxes the search may visit before it settles for the best point found.
pub const NODE_BUDGET: u64 = 20_000;
/// Constraint evaluations the search may spend (about 60 ms on this project's 2-core VM):
/// whole masks make long constraint lists, and there the optimal region is tight enough
/// that the first boxes already decide; a few clicks make lists of tens of constraints.
pub const WORK_BUDGET: u64 = 2_000_000;

/// Score of a cell with no posterior weight at all, relative to the best: so unlikely
/// that any supported alternative wins, yet finite so boxes can still be compared.
const EMPTY: f64 = -50.0;

/// Per hole, per cell allowed by its bounds (index `cell - bounds.0`), the log posterior
/// weight of the cell's values; `None` for a hole without evidence (all its cells tie).
pub fn cell_scores(c: &Compiled, evidence: &[ValueEvidence]) -> Vec<Option<Vec<f64>>> {
    (0..c.holes())
        .map(|h| {
            let e = evidence.get(h)?;
            if e.breakpoints.is_empty() && e.stated.is_empty() {
                return None;
            }
            let (blo, bhi) = c.bounds[h];
            let mass = PosteriorMass::new(e);
            let masses: Vec<f64> = (blo..=bhi)
                .map(|cell| {
                    let iv = interval(&c.consts[h], cell, cell);
                    mass.of(iv.lo, iv.hi)
                })
                .collect();
            let top = masses.iter().copied().fold(0.0, f64::max);
            if top <= 0.0 {
                return None;
            }
            Some(
                masses
                    .iter()
                    .map(|m| {
                        if *m > 0.0 {
                            (m / top).ln().max(EMPTY)
                        } else {
                            EMPTY
                        }
                    })
                    .collect(),
            )
        })
        .collect()
}

/// Posterior weight of runs of a hole's values: prior half by value (over the span of the
/// breakpoints), half by pixels (each breakpoint's weight split between its two
/// segments), times the likelihood of the segment and the stated values' factor. Built
/// once per hole with prefix sums, so the weight of any run costs two binary searches.
pub struct PosteriorMass<'e> {
    e: &'e ValueEvidence,
    span: (f64, f64),
    pixels: f64,
    top: f64,
    /// Prefix sums of the whole segments' weights: `prefix[j]` is segments `0..j`.
    prefix: Vec<f64>,
}

impl<'e> PosteriorMass<'e> {
    pub fn new(e: &'e ValueEvidence) -> PosteriorMass<'e> {
        let b = &e.breakpoints;
        let n = b.len();
        let span = match (b.first(), b.last()) {
            (Some(f), Some(l)) => (f.0, l.0),
            _ => (0.0, 0.0),
        };
        let pixels: f64 = b.iter().map(|(_, w)| w).sum();
        let top = e
            .log_likelihood
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let mut table = PosteriorMass {
            e,
            span,
            pixels,
            top,
            prefix: Vec::with_capacity(n + 2),
        };
        let mut sum = 0.0;
        table.prefix.push(0.0);
        for j in 0..=n {
            let (lo, hi) = table.segment(j);
            sum += table.part(j, lo, hi);
            table.prefix.push(sum);
        }
        table
    }

    /// Segment `j` lies between breakpoint `j-1` and `j` (−∞ and +∞ at the ends).
    fn segment(&self, j: usize) -> (f64, f64) {
        let b = &self.e.breakpoints;
        (
            if j == 0 {
                f64::NEG_INFINITY
            } else {
                b[j - 1].0
            },
            if j == b.len() { f64::INFINITY } else { b[j].0 },
        )
    }

    /// The weight of the part `[a, z]` of segment `j`.
    fn part(&self, j: usize, a: f64, z: f64) -> f64 {
        let b = &self.e.breakpoints;
        let n = b.len();
        let (s_lo, s_hi) = self.segment(j);
        let (a, z) = (s_lo.max(a), s_hi.min(z));
        if a > z {
            return 0.0;
        }
        let width = s_hi - s_lo;
        let share = if width.is_finite() && width > 0.0 {
            ((z - a) / width).clamp(0.0, 1.0)
        } else if j == 0 || j == n {
            0.0
        } else {
            1.0
        };
        let pixel_prior =
            (if j > 0 { b[j - 1].1 } else { 0.0 } + if j < n { b[j].1 } else { 0.0 }) / 2.0 * share;
        let span = self.span.1 - self.span.0;
        let value_prior = if span > 0.0 {
            ((z.min(self.span.1) - a.max(self.span.0)).max(0.0)) / span
        } else {
            0.0
        };
        let prior = 0.5 * value_prior + 0.5 * pixel_prior / self.pixels.max(f64::MIN_POSITIVE);
        let likelihood = match self.e.log_likelihood.get(j) {
            Some(ll) if self.top.is_finite() => (ll - self.top).exp(),
            _ => 1.0,
        };
        prior * likelihood * stated_factor(&self.e.stated, a, z)
    }

    /// The posterior weight of the values in `[lo, hi]`.
    pub fn of(&self, lo: f64, hi: f64) -> f64 {
        let b = &self.e.breakpoints;
        if lo > hi {
            return 0.0;
        }
        if b.is_empty() {
            // Only stated values: the run nearest to them is the most plausible.
            return stated_factor(&self.e.stated, lo, hi);
        }
        let first = b.partition_point(|(v, _)| *v <= lo);
        let last = b.partition_point(|(v, _)| *v < hi);
        if first == last {
            return self.part(first, lo, hi);
        }
        // The end segments are cut by `lo` and `hi`; those between are whole.
        self.part(first, lo, hi)
            + (self.prefix[last] - self.prefix[first + 1]).max(0.0)
            + self.part(last, lo, hi)
    }
}

/// The most plausible optimal point (see the module docs); `start` must be optimal.
pub fn search(
    c: &Compiled,
    start: Vec<u32>,
    scores: &[Option<Vec<f64>>],
    deadline: Instant,
) -> Vec<u32> {
    let key = objective(c, &start);
    if hard_part(key) != c.hard_count as u64 || scores.iter().all(Option::is_none) {
        return start;
    }
    let target = soft_part(key);
    let score_of = |h: usize, cell: u32| -> f64 {
        scores[h]
            .as_ref()
            .map(|s| s[(cell - c.bounds[h].0) as usize])
            .unwrap_or(0.0)
    };
    let tables: Vec<Option<RangeMax>> = scores
        .iter()
        .map(|s| s.as_ref().map(|s| RangeMax::new(s)))
        .collect();
    let bound = |lo: &[u32], hi: &[u32]| -> f64 {
        (0..c.holes())
            .map(|h| match &tables[h] {
                Some(t) => t.max(
                    (lo[h] - c.bounds[h].0) as usize,
                    (hi[h] - c.bounds[h].0) as usize,
                ),
                None => 0.0,
            })
            .sum()
    };
    let total =
        |point: &[u32]| -> f64 { point.iter().enumerate().map(|(h, &x)| score_of(h, x)).sum() };
    let mut best_point = start.clone();
    let mut best = total(&start);
    let lo: Vec<u32> = c.bounds.iter().map(|b| b.0).collect();
    let hi: Vec<u32> = c.bounds.iter().map(|b| b.1).collect();
    let all: Vec<u32> = (0..c.cons.len() as u32).collect();
    let root = refine(c, &all, &lo, &hi);
    if root.hard_false {
        return start;
    }
    let mut stack = vec![(lo, hi, root.list, root.sat, root.unknown)];
    let mut nodes = 0u64;
    let mut work = all.len() as u64;
    while let Some((lo, hi, list, sat, unknown)) = stack.pop() {
        nodes += 1;
        work += 2 * list.len() as u64;
        if nodes > NODE_BUDGET || work > WORK_BUDGET || Instant::now() >= deadline {
            break;
        }
        if sat + unknown < target || bound(&lo, &hi) <= best {
            continue;
        }
        if list.is_empty() {
            work += (0..c.holes())
                .map(|h| u64::from(hi[h] - lo[h]) + 1)
                .sum::<u64>();
            // Every constraint is decided on this box: any cell of each range reaches the
            // same objective, so take each hole's best.
            let point: Vec<u32> = (0..c.holes())
                .map(|h| {
                    (lo[h]..=hi[h])
                        .max_by(|a, b| score_of(h, *a).total_cmp(&score_of(h, *b)))
                        .unwrap_or(lo[h])
                })
                .collect();
            let s = total(&point);
            if s > best && sat >= target {
                best = s;
                best_point = point;
            }
            continue;
        }
        let Some((h, m)) = split(c, &list, &lo, &hi) else {
            continue;
        };
        let mut children = Vec::with_capacity(2);
        for (clo, chi) in [
            (lo.clone(), {
                let mut x = hi.clone();
                x[h] = m - 1;
                x
            }),
            (
                {
                    let mut x = lo.clone();
                    x[h] = m;
                    x
                },
                hi.clone(),
            ),
        ] {
            let r = refine(c, &list, &clo, &chi);
            if r.hard_false || sat + r.sat + r.unknown < target {
                continue;
            }
            let b = bound(&clo, &chi);
            children.push((b, (clo, chi, r.list, sat + r.sat, r.unknown)));
        }
        // Better bound on top of the stack.
        children.sort_by(|a, b| a.0.total_cmp(&b.0));
        stack.extend(children.into_iter().map(|(_, f)| f));
    }
    best_point
}

/// The hole and cell to split at: the first undecided atom of the first undecided
/// constraint (any undecided atom makes progress; the bound does the ordering).
fn split(c: &Compiled, list: &[u32], lo: &[u32], hi: &[u32]) -> Option<(usize, u32)> {
    for &i in list {
        if let Some(found) = undecided_atom(c, c.cons[i as usize].root, lo, hi) {
            return Some(found);
        }
    }
    None
}

fn undecided_atom(c: &Compiled, n: u32, lo: &[u32], hi: &[u32]) -> Option<(usize, u32)> {
    let node = c.nodes[n as usize];
    let h = node.a as usize;
    match node.kind {
        Kind::False | Kind::True => None,
        Kind::Below | Kind::AtLeast => (lo[h] < node.b && node.b <= hi[h]).then_some((h, node.b)),
        Kind::Is | Kind::IsNot => {
            let p = node.b;
            (lo[h] <= p && p <= hi[h] && lo[h] < hi[h])
                .then_some((h, if p > lo[h] { p } else { p + 1 }))
        }
        Kind::And | Kind::Or => c.kids[node.a as usize..(node.a + node.b) as usize]
            .iter()
            .filter(|&&k| c.eval3(k, lo, hi) == Tri::Unknown)
            .find_map(|&k| undecided_atom(c, k, lo, hi)),
    }
}

/// Maximum over index ranges in O(1) (a sparse table).
struct RangeMax {
    levels: Vec<Vec<f64>>,
}

impl RangeMax {
    fn new(values: &[f64]) -> RangeMax {
        let mut levels = vec![values.to_vec()];
        let mut width = 1;
        while 2 * width <= values.len() {
            let prev = &levels[levels.len() - 1];
            let next: Vec<f64> = (0..=values.len() - 2 * width)
                .map(|i| prev[i].max(prev[i + width]))
                .collect();
            levels.push(next);
            width *= 2;
        }
        RangeMax { levels }
    }

    /// Maximum of `values[a..=b]`.
    fn max(&self, a: usize, b: usize) -> f64 {
        let len = b - a + 1;
        let k = (usize::BITS - 1 - len.leading_zeros()) as usize;
        let level = &self.levels[k];
        level[a].max(level[b + 1 - (1 << k)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prefix-sum table agrees with adding up the segments one by one.
    #[test]
    fn posterior_mass_by_prefix_sums_matches_a_sum_over_segments() {
        let e = ValueEvidence {
            breakpoints: (0..50)
                .map(|i| (0.3 * i as f64, 1.0 + (i % 7) as f64))
                .collect(),
            log_likelihood: (0..=50).map(|j| -((j as f64 - 20.0).abs()) / 5.0).collect(),
            stated: vec![4.0],
        };
        let table = PosteriorMass::new(&e);
        let brute = |lo: f64, hi: f64| -> f64 {
            (0..=e.breakpoints.len())
                .map(|j| table.part(j, lo, hi))
                .sum()
        };
        for (lo, hi) in [
            (-1.0, 20.0),
            (0.0, 0.0),
            (0.31, 0.59),
            (1.0, 7.7),
            (3.0, 3.3),
            (14.0, 100.0),
        ] {
            // Prefix sums subtract: compare to within rounding of the total.
            let total = brute(f64::NEG_INFINITY, f64::INFINITY);
            let (a, b) = (table.of(lo, hi), brute(lo, hi));
            assert!((a - b).abs() <= 1e-12 * total, "[{lo}, {hi}]: {a} vs {b}");
        }
    }

    #[test]
    fn range_max_matches_a_scan() {
        let values: Vec<f64> = (0..37).map(|i| ((i * 7919) % 31) as f64).collect();
        let t = RangeMax::new(&values);
        for a in 0..values.len() {
            for b in a..values.len() {
                let want = values[a..=b]
                    .iter()
                    .copied()
                    .fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(t.max(a, b), want, "{a}..={b}");
            }
        }
    }
}
