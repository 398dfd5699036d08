//! MaxSMT over the holes: the solver layer of learning (the paper's Algorithm 3).
//!
//! Takes a [`Problem`] — holes with hard bounds, weighted soft residual formulas (already
//! merged by [`merge`]), optional hard formulas — and produces a [`Solution`]: one value
//! per hole, the interval around it that keeps the objective, the satisfied weight and
//! which soft constraints hold. Two backends:
//!
//! * [`Backend::Exact`] (`exact`): branch and bound over the grid of cells that the
//!   constants induce (`grid`), for problems whose atoms each mention one hole — the shape
//!   partial evaluation of decision lists over threshold predicates produces. Global
//!   optimum unless the time limit hits.
//! * [`Backend::Z3`] (`z3_backend`): z3's `Optimize`, for anything else (atoms over sums
//!   of holes), always under a time and a memory limit.
//!
//! [`Backend::Auto`] picks the exact solver whenever the shape allows. Whatever ran, the
//! answer is post-processed the same way (`values`): the point is moved inside its optimal
//! intervals and each value chosen by one documented rule, so both backends report
//! comparably. Invariants of every returned solution: `satisfied_weight` is the weight of
//! the soft formulas that evaluate true at `values` (checked by evaluating them), each value
//! lies in its interval and in its hole's bounds, and a time limit yields a solution with
//! `optimal == false`, never an error. A requested [`Cancel`] ([`solve_cancellable`]) stops
//! the search like a time limit that has just run out.
//!
//! z3's model is mapped onto the same grid exactly (the model itself is asked how each
//! value compares with the constants); a model cut short by the time limit is improved by
//! coordinate ascent before it is reported, and with no model at all the exact solver's
//! seed is used. For atoms over several holes there is no grid: z3's values are reported
//! as they are, with single-point intervals.
//!
//! Files, in pipeline order: `problem` (the types), `simplify` and `merge` (canonical form
//! and hash-consing, called by the partial evaluator; `fast_hash` is the tables' hasher),
//! `grid` (compilation onto cells), `segments` / `profile` / `trim` (one-hole scans),
//! `exact` (the search), `values` (the interval and value rule), `z3_backend`, `error`.

mod error;
mod exact;
mod fast_hash;
mod grid;
mod merge;
mod posterior;
mod prefer;
mod problem;
mod profile;
mod segments;
mod simplify;
mod trim;
mod values;
mod z3_backend;

use std::time::Instant;

use crate::cancel::Cancel;

pub use error::SolveError;
pub(crate) use fast_hash::FastMap;
pub use merge::{merge, Merger};
pub use posterior::{Prior, Segment};
pub use problem::{
    Atom, Backend, Cmp, Formula, HoleSpec, Interval, Limits, Problem, Soft, Solution, Stats,
    ValueEvidence,
};

use grid::Compiled;

/// Time allowed after the deadline for post-processing (improving a cut-short z3 model,
/// placing values), so that even a solver stopped at its limit reports intervals.
const POLISH_GRACE: std::time::Duration = std::time::Duration::from_millis(200);

/// Solves `problem` with `backend` within `limits` (see the module docs).
pub fn solve(problem: &Problem, backend: Backend, limits: &Limits) -> Result<Solution, SolveError> {
    solve_guided(problem, backend, limits, &mut |_: &[f64]| Vec::new())
}

/// Rounds of asking the guide for evidence: the evidence for one hole depends on where
/// the others are, so it is asked again once the values have moved.
const GUIDE_ROUNDS: usize = 2;

/// Like [`solve`], but the values are chosen inside their optimal intervals with the
/// evidence `guide` returns for the values placed so far (one [`ValueEvidence`] per hole,
/// or none). The objective, the intervals' optimality and every invariant of [`solve`]
/// are unchanged: evidence only moves a value within what the constraints leave optimal.
pub fn solve_guided(
    problem: &Problem,
    backend: Backend,
    limits: &Limits,
    guide: &mut dyn FnMut(&[f64]) -> Vec<ValueEvidence>,
) -> Result<Solution, SolveError> {
    solve_cancellable(problem, backend, limits, guide, &Cancel::never())
}

/// [`solve_guided`] whose search also stops, as at its time limit (the best point found,
/// `optimal == false`), soon after `cancel` is requested: within one node of the exact
/// search, or one poll of z3's watchdog.
pub fn solve_cancellable(
    problem: &Problem,
    backend: Backend,
    limits: &Limits,
    guide: &mut dyn FnMut(&[f64]) -> Vec<ValueEvidence>,
    cancel: &Cancel,
) -> Result<Solution, SolveError> {
    let started = Instant::now();
    let deadline = started + limits.time;
    let stop = Stop { deadline, cancel };
    grid::validate(problem)?;
    let mut solution = match backend {
        Backend::Exact => solve_exact(Compiled::new(problem)?, problem, stop, guide)?,
        Backend::Auto => match Compiled::new(problem) {
            Ok(compiled) => solve_exact(compiled, problem, stop, guide)?,
            Err(SolveError::UnsupportedShape(_)) => {
                solve_with_z3(problem, stop, limits.memory_mb, guide)?
            }
            Err(e) => return Err(e),
        },
        Backend::Z3 => solve_with_z3(problem, stop, limits.memory_mb, guide)?,
    };
    solution.stats.elapsed = started.elapsed();
    Ok(solution)
}

/// What a hole held at one of its bounds would gain past it: moving hole `h` anywhere in
/// `relaxed` outside its own bounds, the other holes at `values`, the best value found and
/// the extra soft weight it satisfies. `None` when nothing past the bounds does better (or
/// the problem's shape has no grid: atoms over several holes).
pub fn gain_past_bounds(
    problem: &Problem,
    values: &[f64],
    h: usize,
    relaxed: (f64, f64),
) -> Option<(f64, u64)> {
    let spec = problem.holes.get(h)?;
    let (lo, hi) = (spec.lo, spec.hi);
    let mut wider = problem.clone();
    wider.holes[h].lo = relaxed.0.min(lo);
    wider.holes[h].hi = relaxed.1.max(hi);
    let c = Compiled::new(&wider).ok()?;
    let point: Vec<u32> = values
        .iter()
        .enumerate()
        .map(|(i, v)| c.cell_of(i, *v).clamp(c.bounds[i].0, c.bounds[i].1))
        .collect();
    let (blo, _) = c.bounds[h];
    let prof = profile::profile(&c, h, &point);
    let here = prof[(point[h] - blo) as usize];
    let mut best: Option<(f64, profile::Key)> = None;
    for (i, key) in prof.iter().enumerate() {
        let cell = blo + i as u32;
        let v = values::representative(&c.consts[h], cell);
        let iv = values::interval(&c.consts[h], cell, cell);
        // Only cells wholly outside the original bounds count.
        let outside = iv.hi < lo
            || iv.lo > hi
            || (iv.hi == lo && !iv.hi_closed)
            || (iv.lo == hi && !iv.lo_closed);
        if outside && *key > here && best.is_none_or(|(_, k)| *key > k) {
            best = Some((v.clamp(iv.lo, iv.hi), *key));
        }
    }
    let (v, key) = best?;
    Some((
        v,
        profile::soft_part(key).saturating_sub(profile::soft_part(here)),
    ))
}

/// Whether some values within the holes' bounds satisfy every formula of `hard`:
/// `Some(true)` or `Some(false)`, `None` when `limits` ran out first. A satisfiability
/// question, not an optimisation: the exact search stops at the first point that satisfies
/// everything and prunes every box on which one formula is false, which makes it far
/// cheaper than [`solve`] with the same formulas as soft constraints.
pub fn feasible(
    holes: &[HoleSpec],
    hard: Vec<Formula>,
    limits: &Limits,
) -> Result<Option<bool>, SolveError> {
    let deadline = deadline_after(Instant::now(), limits.time);
    let problem = Problem {
        holes: holes.to_vec(),
        soft: Vec::new(),
        hard,
    };
    grid::validate(&problem)?;
    let never = Cancel::never();
    let stop = Stop {
        deadline,
        cancel: &never,
    };
    if exact_supports(&problem) {
        let outcome = exact::search(&Compiled::new(&problem)?, stop);
        return Ok(match (outcome.point, outcome.optimal) {
            (Some(_), _) => Some(true),
            (None, true) => Some(false),
            (None, false) => None,
        });
    }
    match solve_with_z3(&problem, stop, limits.memory_mb, &mut |_: &[f64]| {
        Vec::new()
    }) {
        Ok(solution) if solution.hard_satisfied => Ok(Some(true)),
        Ok(_) => Ok(None),
        Err(SolveError::Infeasible) => Ok(Some(false)),
        Err(e) => Err(e),
    }
}

/// `start + limit`, or a week after `start` when that is not representable (the longest
/// time limit the command line accepts is a week).
pub fn deadline_after(start: Instant, limit: std::time::Duration) -> Instant {
    const WEEK: std::time::Duration = std::time::Duration::from_secs(7 * 24 * 3600);
    start
        .checked_add(limit)
        .unwrap_or_else(|| start + limit.min(WEEK))
}

/// Whether the exact solver handles `problem` (every atom mentions at most one hole).
pub fn exact_supports(problem: &Problem) -> bool {
    grid::unsupported_shape(problem).is_none()
}

type Guide<'a> = &'a mut dyn FnMut(&[f64]) -> Vec<ValueEvidence>;

/// When a search must stop: at its deadline, or once it is asked to.
#[derive(Clone, Copy)]
pub(crate) struct Stop<'a> {
    pub deadline: Instant,
    pub cancel: &'a Cancel,
}

impl Stop<'_> {
    pub fn now(&self) -> bool {
        self.cancel.is_requested() || Instant::now() >= self.deadline
    }

    /// The deadline of the work after the search (placing values): its grace past the
    /// deadline, or none once stopping was asked for.
    fn polish_deadline(&self) -> Instant {
        if self.cancel.is_requested() {
            Instant::now()
        } else {
            self.deadline + POLISH_GRACE
        }
    }
}

fn solve_exact(
    compiled: Compiled,
    problem: &Problem,
    stop: Stop,
    guide: Guide,
) -> Result<Solution, SolveError> {
    let outcome = exact::search(&compiled, stop);
    if outcome.point.is_none() && outcome.optimal {
        return Err(SolveError::Infeasible);
    }
    let point = outcome.point.clone().unwrap_or(outcome.fallback);
    let stats = Stats {
        constraints: compiled.cons.len(),
        constants: compiled.consts.iter().map(Vec::len).sum(),
        nodes: outcome.nodes,
        ..Stats::default()
    };
    let found = Found {
        point,
        optimal: outcome.optimal,
        backend: Backend::Exact,
        stats,
    };
    Ok(finish(problem, &compiled, found, stop, guide))
}

fn solve_with_z3(
    problem: &Problem,
    stop: Stop,
    memory_mb: u64,
    guide: Guide,
) -> Result<Solution, SolveError> {
    let compiled = if exact_supports(problem) {
        Some(Compiled::new(problem)?)
    } else {
        None
    };
    let answer = z3_backend::solve_z3(problem, compiled.as_ref(), stop, memory_mb)?;
    let reason = answer.reason.clone();
    match (&compiled, answer.cells, answer.values) {
        (Some(c), Some(mut cells), _) => {
            // A model read after an interruption is not guaranteed to respect the bounds.
            for (cell, &(lo, hi)) in cells.iter_mut().zip(&c.bounds) {
                *cell = (*cell).clamp(lo, hi);
            }
            let z3_key = profile::objective(c, &cells);
            let mut stats = stats_of(c);
            stats.z3_reason = reason;
            stats.z3_objective = Some(profile::soft_part(z3_key).saturating_add(c.always_weight));
            // A non-optimal model is improved coordinate-wise before it is reported.
            let point = if answer.optimal {
                cells
            } else {
                profile::ascend(c, cells, 2, stop.polish_deadline())
            };
            let found = Found {
                point,
                optimal: answer.optimal,
                backend: Backend::Z3,
                stats,
            };
            Ok(finish(problem, c, found, stop, guide))
        }
        (Some(c), None, _) => {
            // No model before the limit: fall back to the exact solver's seed.
            let start: Vec<u32> = c.bounds.iter().map(|b| b.0).collect();
            let point = profile::ascend(c, start, 2, stop.polish_deadline());
            let found = Found {
                point,
                optimal: false,
                backend: Backend::Z3,
                stats: Stats {
                    z3_reason: reason,
                    ..stats_of(c)
                },
            };
            Ok(finish(problem, c, found, stop, guide))
        }
        (None, _, values) => {
            let stats = Stats {
                z3_reason: reason,
                constraints: problem.soft.len(),
                ..Stats::default()
            };
            let values = values.unwrap_or_else(|| problem.holes.iter().map(midpoint).collect());
            let optimal = answer.optimal;
            Ok(report_values(
                problem,
                values,
                degenerate_intervals,
                optimal,
                stats,
            ))
        }
    }
}

fn stats_of(c: &Compiled) -> Stats {
    Stats {
        constraints: c.cons.len(),
        constants: c.consts.iter().map(Vec::len).sum(),
        ..Stats::default()
    }
}

/// Midpoint of a hole's bounds (the finite end when one is infinite, 0 when both are).
fn midpoint(h: &HoleSpec) -> f64 {
    match (h.lo.is_finite(), h.hi.is_finite()) {
        (true, true) => h.lo / 2.0 + h.hi / 2.0,
        (true, false) => h.lo,
        (false, true) => h.hi,
        (false, false) => 0.0,
    }
}

/// Without a grid (atoms over several holes) the interval of a value is the value itself.
fn degenerate_intervals(values: &[f64]) -> Vec<Interval> {
    values
        .iter()
        .map(|&v| Interval {
            lo: v,
            hi: v,
            lo_closed: true,
            hi_closed: true,
        })
        .collect()
}

/// What a backend found on the grid, before values are placed.
struct Found {
    point: Vec<u32>,
    optimal: bool,
    backend: Backend,
    stats: Stats,
}

fn finish(problem: &Problem, c: &Compiled, found: Found, stop: Stop, guide: Guide) -> Solution {
    let Found {
        point,
        optimal,
        backend,
        stats,
    } = found;
    let grace = stop.polish_deadline();
    let mut placed = values::place(c, point, &[], grace);
    for _ in 0..GUIDE_ROUNDS {
        // Evidence only moves values within their intervals; a stopped search skips it.
        if stop.cancel.is_requested() {
            break;
        }
        let evidence = guide(&placed.values);
        if evidence.is_empty() {
            break;
        }
        let scores = prefer::cell_scores(c, &evidence);
        let point = prefer::search(c, placed.point, &scores, grace);
        placed = values::place(c, point, &evidence, grace);
    }
    let intervals = placed.intervals;
    let posteriors = placed.posteriors;
    let mut s = report_values(problem, placed.values, |_| Vec::new(), optimal, stats);
    s.intervals = intervals;
    s.intervals_maximal = placed.maximal;
    s.posteriors = posteriors;
    s.backend = backend;
    s
}

fn report_values(
    problem: &Problem,
    values: Vec<f64>,
    intervals: impl Fn(&[f64]) -> Vec<Interval>,
    optimal: bool,
    stats: Stats,
) -> Solution {
    let (satisfied_weight, satisfied) = problem.evaluate(&values);
    let in_bounds = problem
        .holes
        .iter()
        .zip(&values)
        .all(|(h, &v)| h.lo <= v && v <= h.hi);
    let hard_satisfied = in_bounds && problem.hard.iter().all(|f| f.eval(&values));
    Solution {
        intervals: intervals(&values),
        posteriors: vec![Vec::new(); values.len()],
        values,
        satisfied_weight,
        total_weight: problem.total_weight(),
        satisfied,
        optimal,
        // Without a grid the intervals are the values themselves.
        intervals_maximal: false,
        hard_satisfied,
        backend: Backend::Z3,
        stats,
    }
}
