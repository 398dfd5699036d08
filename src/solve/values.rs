//! From an optimal point of cells to reported values and intervals.
//!
//! Takes a [`Compiled`] problem, a point (one cell per hole) that the caller has already
//! made optimal or at least coordinate-wise optimal, and optionally [`ValueEvidence`] per
//! hole, and produces for each hole
//!
//! * its **interval**: the maximal run of cells around the hole's cell on which the
//!   objective (the other holes fixed) equals the objective at the point. Its ends are
//!   constants of the problem or ±∞, open or closed as the cells say;
//! * its **value**, chosen inside the interval to generalise to unseen data rather than to
//!   sit on a demonstration's exact value. In order:
//!   1. a value a demonstration's sentence states for the hole ("3 metres from cars"),
//!      when it lies in the interval: the person said so and the demonstrations agree;
//!   2. with evidence from the demonstrated scenes (breakpoints of unlabelled pixels
//!      strictly inside the interval): the posterior median of `solve::posterior` — the
//!      pixels' spread between two demonstrations, the hole's own unit between a
//!      demonstration and a bound, the clicks' size-principle likelihood and a bump at
//!      each stated value. On generated scenes labelled by known programs this took
//!      1-click learning at k = 30 scenes from 0.81–0.94 mIOU to 0.95–0.98 (the
//!      `click_learning_curve` example; figures in the README);
//!   3. without evidence (feature-vector demonstrations, or no open pixel inside):
//!      - both ends constants of the problem: the midpoint (a single-point interval, as
//!        from `==`, gives that point);
//!      - one end a constant, the other infinite: the constant moved inwards by the
//!        margin `max(1, |end| / 10)`, whether the end is closed or open: the finite end
//!        is a demonstration's own value, and a threshold sitting on it classifies the
//!        next, slightly different location by chance (leave-one-out on the paper's 29
//!        demonstrations: 21 of 29 with the margin, 20 with closed ends kept on the point);
//!      - one end a constant, the other only a hole bound (no constraint compares the hole
//!        with it): the same margin, but never more than half way to the bound — a bound
//!        of 90° does not drag a slope threshold to 46°, and a `far from` threshold does
//!        not collapse onto the bound 0 m, where its condition would say nothing;
//!      - no constant at either end (no constraint cares): the midpoint of finite bounds,
//!        else 1 past the finite bound, else 0.
//!
//!   The value is always clipped to the interval, hence to the bounds.
//!
//! Holes are visited in index order and each moves to the cell of its chosen value, which
//! keeps the objective (the value is inside the run); rounds repeat until no hole moves
//! (at most [`MAX_ROUNDS`]), so the final point is as optimal as the input and every value
//! lies inside its reported interval. Which optimal box the point is in (when the optimum is
//! a union of boxes) is `solve::prefer`'s choice, made before.

use std::time::Instant;

use super::grid::Compiled;
use super::posterior::{median, posterior, Prior, Segment};
use super::problem::{Interval, ValueEvidence};
use super::profile::profile;

pub const MAX_ROUNDS: usize = 4;

pub struct Placed {
    pub values: Vec<f64>,
    pub intervals: Vec<Interval>,
    /// The cell of each value.
    pub point: Vec<u32>,
    /// Per hole, the posterior its value is the median of (empty without evidence).
    pub posteriors: Vec<Vec<Segment>>,
    /// Whether every interval is the maximal one around its value with the other values
    /// where they ended. False when the deadline stopped the rounds before a round that
    /// moved nothing: an interval may then be narrower (down to its value's one cell) or
    /// computed before another hole moved.
    pub maximal: bool,
}

/// Places values and intervals (see the module docs). Past `deadline` no new round
/// starts; the first round always runs, so every hole gets an interval, but after a cut
/// the intervals of holes visited early were computed with the later holes where they
/// were then (the values still keep the objective, and each lies in its interval).
pub fn place(
    c: &Compiled,
    mut point: Vec<u32>,
    evidence: &[ValueEvidence],
    deadline: Instant,
) -> Placed {
    let n = c.holes();
    let mut values = vec![0.0; n];
    let mut intervals = vec![
        Interval {
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
            lo_closed: false,
            hi_closed: false,
        };
        n
    ];
    let mut posteriors = vec![Vec::new(); n];
    let mut maximal = false;
    for round in 0..=MAX_ROUNDS {
        let mut moved = false;
        for h in 0..n {
            if round == 0 && Instant::now() >= deadline {
                // Out of time before this hole's profile: it keeps its cell, the one
                // range of values known to keep the objective without a scan.
                intervals[h] = interval(&c.consts[h], point[h], point[h]);
                values[h] = representative(&c.consts[h], point[h]);
                moved = true;
                continue;
            }
            let prof = profile(c, h, &point);
            let blo = c.bounds[h].0;
            let here = (point[h] - blo) as usize;
            let target = prof[here];
            let mut a = here;
            while a > 0 && prof[a - 1] == target {
                a -= 1;
            }
            let mut b = here;
            while b + 1 < prof.len() && prof[b + 1] == target {
                b += 1;
            }
            let (a, b) = (blo + a as u32, blo + b as u32);
            intervals[h] = interval(&c.consts[h], a, b);
            if round == MAX_ROUNDS {
                // Last round only refreshes the intervals; the values stay where they are.
                continue;
            }
            let (v, segments) = choose_for(c, h, a, b, &intervals[h], evidence.get(h));
            posteriors[h] = segments;
            let cell = c.cell_of(h, v);
            let (v, cell) = if (a..=b).contains(&cell) {
                (v, cell)
            } else {
                // The rule's value rounded out of the run (adjacent floats); keep the cell.
                (representative(&c.consts[h], point[h]), point[h])
            };
            // Profiles depend on cells only, so a hole that keeps its cell changes no
            // other hole's interval.
            moved |= cell != point[h];
            point[h] = cell;
            values[h] = v;
        }
        if !moved || round == MAX_ROUNDS {
            // A round that moved nothing computed every interval at the final point;
            // so did the last round, which only refreshes them.
            maximal = true;
            break;
        }
        if Instant::now() >= deadline {
            break;
        }
    }
    Placed {
        values,
        intervals,
        point,
        posteriors,
        maximal,
    }
}

/// The real range covered by cells `a..=b` of a hole with constants `cs`.
pub fn interval(cs: &[f64], a: u32, b: u32) -> Interval {
    let k = cs.len() as u32;
    let (lo, lo_closed) = if a == 0 {
        (f64::NEG_INFINITY, false)
    } else if a % 2 == 1 {
        (cs[(a / 2) as usize], true)
    } else {
        (cs[(a / 2 - 1) as usize], false)
    };
    let (hi, hi_closed) = if b == 2 * k {
        (f64::INFINITY, false)
    } else if b % 2 == 1 {
        (cs[(b / 2) as usize], true)
    } else {
        (cs[(b / 2) as usize], false)
    };
    Interval {
        lo,
        hi,
        lo_closed,
        hi_closed,
    }
}

/// The rule applied to cells `a..=b` of hole `h` (see the module docs), clipped to the
/// interval, which lies within the bounds; with the posterior it came from, if any.
fn choose_for(
    c: &Compiled,
    h: usize,
    a: u32,
    b: u32,
    iv: &Interval,
    evidence: Option<&ValueEvidence>,
) -> (f64, Vec<Segment>) {
    let flags = &c.in_constraint[h];
    // The constant at an end of the run, if the run ends at a constant.
    let lo_const = (a > 0).then_some((a.saturating_sub(1) / 2) as usize);
    let hi_const = (b < 2 * flags.len() as u32).then_some((b / 2) as usize);
    let real_end = |i: Option<usize>| i.is_some_and(|i| flags[i]);
    let (lo_real, hi_real) = (real_end(lo_const), real_end(hi_const));
    if let Some(e) = evidence {
        let segments = posterior(e, iv, Prior::for_interval(iv, lo_real, hi_real));
        if let Some(v) = stated_inside(e, iv).or_else(|| median(&segments, margin)) {
            return (v.clamp(iv.lo, iv.hi), segments);
        }
    }
    (
        choose_between(iv, lo_real, hi_real).clamp(iv.lo, iv.hi),
        Vec::new(),
    )
}

/// The median of the values the sentences state for the hole that lie in the interval.
fn stated_inside(e: &ValueEvidence, iv: &Interval) -> Option<f64> {
    let mut inside: Vec<f64> = e
        .stated
        .iter()
        .copied()
        .filter(|v| iv.contains(*v))
        .collect();
    if inside.is_empty() {
        return None;
    }
    inside.sort_by(f64::total_cmp);
    Some(inside[(inside.len() - 1) / 2])
}

/// The value for an interval with no evidence inside it. `lo_real` / `hi_real` say whether
/// an end is a constant some constraint compares the hole with (rather than only a bound).
fn choose_between(iv: &Interval, lo_real: bool, hi_real: bool) -> f64 {
    match (lo_real && iv.lo.is_finite(), hi_real && iv.hi.is_finite()) {
        (true, true) => choose(iv),
        // One real end: move off it by the margin, towards the other end, but never more
        // than half way to a finite bound (a bound is not data, but the value must not
        // collapse onto it either: `far from` with a threshold of 0 m means nothing).
        (true, false) => {
            let step = margin(iv.lo).min(half_way(iv.lo, iv.hi));
            iv.lo + step
        }
        (false, true) => {
            let step = margin(iv.hi).min(half_way(iv.lo, iv.hi));
            iv.hi - step
        }
        // No constraint constant on either side: any value keeps the objective.
        (false, false) => choose(iv),
    }
}

fn half_way(lo: f64, hi: f64) -> f64 {
    if lo.is_finite() && hi.is_finite() {
        (hi - lo) / 2.0
    } else {
        f64::INFINITY
    }
}

fn margin(end: f64) -> f64 {
    (end.abs() / 10.0).max(1.0)
}

/// The value the rule picks inside `iv` when both ends count.
pub fn choose(iv: &Interval) -> f64 {
    match (iv.lo.is_finite(), iv.hi.is_finite()) {
        (true, true) if iv.lo == iv.hi => iv.lo,
        (true, true) => iv.lo / 2.0 + iv.hi / 2.0,
        (true, false) => iv.lo + margin(iv.lo),
        (false, true) => iv.hi - margin(iv.hi),
        (false, false) => 0.0,
    }
}

/// Some value inside cell `cell` (used when the rule's value is not representable).
pub fn representative(cs: &[f64], cell: u32) -> f64 {
    let iv = interval(cs, cell, cell);
    choose(&iv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_map_to_intervals() {
        let cs = [1.0, 2.0];
        let iv = interval(&cs, 0, 0);
        assert_eq!(
            (iv.lo, iv.hi, iv.hi_closed),
            (f64::NEG_INFINITY, 1.0, false)
        );
        let iv = interval(&cs, 1, 2);
        assert_eq!(
            (iv.lo, iv.lo_closed, iv.hi, iv.hi_closed),
            (1.0, true, 2.0, false)
        );
        let iv = interval(&cs, 3, 4);
        assert_eq!((iv.lo, iv.lo_closed, iv.hi), (2.0, true, f64::INFINITY));
    }

    #[test]
    fn the_value_rule() {
        let iv = |lo, lo_closed, hi, hi_closed| Interval {
            lo,
            hi,
            lo_closed,
            hi_closed,
        };
        assert_eq!(choose(&iv(1.0, false, 3.0, false)), 2.0);
        assert_eq!(choose(&iv(4.0, true, 4.0, true)), 4.0);
        assert_eq!(choose(&iv(3.0, true, f64::INFINITY, false)), 4.0);
        assert_eq!(choose(&iv(3.0, false, f64::INFINITY, false)), 4.0);
        assert_eq!(choose(&iv(f64::NEG_INFINITY, false, 50.0, false)), 45.0);
        assert_eq!(
            choose(&iv(f64::NEG_INFINITY, false, f64::INFINITY, false)),
            0.0
        );
    }

    /// The half-open case of the pixel-learning example (`?d_entrance`): a closed finite
    /// end at a demonstration's value, the other end infinite. The value must move off the
    /// data point by the margin, with either backend, and stay in its interval.
    #[test]
    fn a_closed_end_on_a_data_point_is_left_by_the_margin() {
        use crate::solve::{solve, Backend, Cmp, Formula, HoleSpec, Limits, Problem, Soft};
        let at = 1.567_548_751_831_054_7;
        for (cmp, want) in [
            (Cmp::Ge, at + 1.0),
            (Cmp::Gt, at + 1.0),
            (Cmp::Le, at - 1.0),
        ] {
            let problem = Problem {
                holes: vec![HoleSpec::unbounded("d")],
                soft: vec![Soft {
                    formula: Formula::threshold(0, cmp, at),
                    weight: 3,
                    tag: 0,
                }],
                hard: vec![],
            };
            for backend in [Backend::Exact, Backend::Z3] {
                let s = solve(&problem, backend, &Limits::default()).unwrap();
                let iv = s.intervals[0];
                assert_eq!(s.values[0], want, "{cmp:?} {backend:?}: {iv:?}");
                assert!(iv.contains(s.values[0]), "{cmp:?} {backend:?}: {iv:?}");
                assert_eq!(s.satisfied_weight, 3);
            }
        }
    }

    fn evidence(points: &[(f64, f64)]) -> crate::solve::ValueEvidence {
        crate::solve::ValueEvidence {
            breakpoints: points.to_vec(),
            ..Default::default()
        }
    }

    /// Solves a one-hole problem with `evidence`, by both backends, and checks the
    /// invariants: the value is inside its interval and the objective is unchanged.
    fn guided(
        problem: &crate::solve::Problem,
        evidence: crate::solve::ValueEvidence,
    ) -> crate::solve::Solution {
        use crate::solve::{solve, solve_guided, Backend, Limits};
        let plain = solve(problem, Backend::Exact, &Limits::default()).unwrap();
        let run = |backend| {
            let s = solve_guided(problem, backend, &Limits::default(), &mut |_: &[f64]| {
                vec![evidence.clone()]
            })
            .unwrap();
            assert!(s.intervals[0].contains(s.values[0]), "{backend:?}: {s:?}");
            assert_eq!(s.satisfied_weight, plain.satisfied_weight, "{backend:?}");
            s
        };
        let (exact, z3) = (run(Backend::Exact), run(Backend::Z3));
        assert_eq!(exact.values, z3.values, "the backends disagree");
        exact
    }

    /// A half-open interval [1.5, ∞) from one unsafe click: without evidence the value
    /// leaves the click by the margin; with the scene's open pixels between 1.5 and 4.5 it
    /// goes where they split, never to the end and never past the pixels.
    #[test]
    fn a_half_open_interval_splits_the_open_pixels() {
        use crate::solve::{Cmp, Formula, HoleSpec, Problem, Soft};
        let problem = Problem {
            holes: vec![HoleSpec::bounded("d", 0.0, f64::INFINITY)],
            soft: vec![Soft {
                formula: Formula::threshold(0, Cmp::Ge, 1.5),
                weight: 1,
                tag: 0,
            }],
            hard: vec![],
        };
        let open: Vec<(f64, f64)> = (0..=30).map(|i| (1.5 + 0.1 * i as f64, 1.0)).collect();
        let s = guided(&problem, evidence(&open));
        let v = s.values[0];
        assert!((2.7..=3.3).contains(&v), "{v}");
        // Pixels below the interval say nothing about where in it the value is.
        let below: Vec<(f64, f64)> = (0..10).map(|i| (0.1 * i as f64, 1.0)).collect();
        let s = guided(&problem, evidence(&below));
        assert_eq!(s.values[0], 2.5, "the margin rule");
    }

    /// An interval between the bound 0 and a safe click at 8 m: the value prior puts the
    /// threshold in the middle however the pixels crowd near the click, and a stated
    /// value inside the interval is taken as it is.
    #[test]
    fn between_a_bound_and_a_click_the_value_prior_and_a_stated_value() {
        use crate::solve::{Cmp, Formula, HoleSpec, Problem, Soft};
        let problem = Problem {
            holes: vec![HoleSpec::bounded("d", 0.0, f64::INFINITY)],
            soft: vec![Soft {
                formula: Formula::threshold(0, Cmp::Lt, 8.0),
                weight: 1,
                tag: 0,
            }],
            hard: vec![],
        };
        let crowded: Vec<(f64, f64)> = (0..80)
            .map(|i| (0.1 * i as f64, if i > 60 { 50.0 } else { 1.0 }))
            .collect();
        let s = guided(&problem, evidence(&crowded));
        assert!((3.0..=5.0).contains(&s.values[0]), "{}", s.values[0]);
        let mut e = evidence(&crowded);
        e.stated = vec![3.0, 12.0];
        let s = guided(&problem, e);
        assert_eq!(s.values[0], 3.0);
    }

    /// No constraint mentions the hole: the interval is its whole range, and evidence still
    /// places the value among the pixels (no evidence: the old default, 1 m from the bound).
    #[test]
    fn an_unconstrained_hole_goes_among_its_pixels() {
        use crate::solve::{Cmp, Formula, HoleSpec, Problem, Soft};
        let problem = Problem {
            holes: vec![
                HoleSpec::bounded("d", 0.0, f64::INFINITY),
                HoleSpec::bounded("e", 0.0, f64::INFINITY),
            ],
            soft: vec![Soft {
                formula: Formula::threshold(1, Cmp::Lt, 2.0),
                weight: 1,
                tag: 0,
            }],
            hard: vec![],
        };
        let s = crate::solve::solve(&problem, crate::solve::Backend::Exact, &Default::default())
            .unwrap();
        assert_eq!(s.values[0], 1.0);
        let pixels: Vec<(f64, f64)> = (0..=40).map(|i| (10.0 + 0.25 * i as f64, 1.0)).collect();
        let s = crate::solve::solve_guided(
            &problem,
            crate::solve::Backend::Exact,
            &Default::default(),
            &mut |_: &[f64]| vec![evidence(&pixels), Default::default()],
        )
        .unwrap();
        assert!((14.0..=16.0).contains(&s.values[0]), "{}", s.values[0]);
        assert!(s.intervals[0].contains(s.values[0]));
    }
}
