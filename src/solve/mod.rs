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
//! `optimal == false`, never an error.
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
mod problem;
mod profile;
mod segments;
mod simplify;
mod trim;
mod values;
mod z3_backend;

use std::time::Instant;

pub use error::SolveError;
pub(crate) use fast_hash::FastMap;
pub use merge::{merge, Merger};
pub use problem::{
    Atom, Backend, Cmp, Formula, HoleSpec, Interval, Limits, Problem, Soft, Solution, Stats,
};

use grid::Compiled;

/// Time allowed after the deadline for post-processing (improving a cut-short z3 model,
/// placing values), so that even a solver stopped at its limit reports intervals.
const POLISH_GRACE: std::time::Duration = std::time::Duration::from_millis(200);

/// Solves `problem` with `backend` within `limits` (see the module docs).
pub fn solve(problem: &Problem, backend: Backend, limits: &Limits) -> Result<Solution, SolveError> {
    let started = Instant::now();
    let deadline = started + limits.time;
    grid::validate(problem)?;
    let mut solution = match backend {
        Backend::Exact => solve_exact(Compiled::new(problem)?, problem, deadline)?,
        Backend::Auto => match Compiled::new(problem) {
            Ok(compiled) => solve_exact(compiled, problem, deadline)?,
            Err(SolveError::UnsupportedShape(_)) => {
                solve_with_z3(problem, deadline, limits.memory_mb)?
            }
            Err(e) => return Err(e),
        },
        Backend::Z3 => solve_with_z3(problem, deadline, limits.memory_mb)?,
    };
    solution.stats.elapsed = started.elapsed();
    Ok(solution)
}

/// Whether the exact solver handles `problem` (every atom mentions at most one hole).
pub fn exact_supports(problem: &Problem) -> bool {
    grid::unsupported_shape(problem).is_none()
}

fn solve_exact(
    compiled: Compiled,
    problem: &Problem,
    deadline: Instant,
) -> Result<Solution, SolveError> {
    let outcome = exact::search(&compiled, deadline);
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
    Ok(finish(
        problem,
        &compiled,
        point,
        outcome.optimal,
        Backend::Exact,
        stats,
        deadline,
    ))
}

fn solve_with_z3(
    problem: &Problem,
    deadline: Instant,
    memory_mb: u64,
) -> Result<Solution, SolveError> {
    let compiled = if exact_supports(problem) {
        Some(Compiled::new(problem)?)
    } else {
        None
    };
    let answer = z3_backend::solve_z3(problem, compiled.as_ref(), deadline, memory_mb)?;
    match (&compiled, answer.cells, answer.values) {
        (Some(c), Some(mut cells), _) => {
            // A model read after an interruption is not guaranteed to respect the bounds.
            for (cell, &(lo, hi)) in cells.iter_mut().zip(&c.bounds) {
                *cell = (*cell).clamp(lo, hi);
            }
            let z3_key = profile::objective(c, &cells);
            let mut stats = stats_of(c);
            stats.z3_objective = Some(profile::soft_part(z3_key).saturating_add(c.always_weight));
            // A non-optimal model is improved coordinate-wise before it is reported.
            let point = if answer.optimal {
                cells
            } else {
                profile::ascend(c, cells, 2, deadline + POLISH_GRACE)
            };
            Ok(finish(
                problem,
                c,
                point,
                answer.optimal,
                Backend::Z3,
                stats,
                deadline,
            ))
        }
        (Some(c), None, _) => {
            // No model before the limit: fall back to the exact solver's seed.
            let start: Vec<u32> = c.bounds.iter().map(|b| b.0).collect();
            let point = profile::ascend(c, start, 2, deadline + POLISH_GRACE);
            Ok(finish(
                problem,
                c,
                point,
                false,
                Backend::Z3,
                stats_of(c),
                deadline,
            ))
        }
        (None, _, values) => {
            let stats = Stats {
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

fn finish(
    problem: &Problem,
    c: &Compiled,
    point: Vec<u32>,
    optimal: bool,
    backend: Backend,
    stats: Stats,
    deadline: Instant,
) -> Solution {
    let placed = values::place(c, point, deadline + POLISH_GRACE);
    let intervals = placed.intervals;
    let mut s = report_values(problem, placed.values, |_| Vec::new(), optimal, stats);
    s.intervals = intervals;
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
        values,
        satisfied_weight,
        total_weight: problem.total_weight(),
        satisfied,
        optimal,
        hard_satisfied,
        backend: Backend::Z3,
        stats,
    }
}
