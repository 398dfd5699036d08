//! What learning has to say besides the values: the warnings `learn`, the REPL and
//! `--format json` report, built once from a [`LearnResult`].

use super::LearnResult;
use crate::check::types::Type;
use crate::diagnostics::{codes, Diagnostic};
use crate::writeback::number;

fn unit(ty: Type) -> &'static str {
    match ty {
        Type::Meters => " m",
        Type::Degrees => " deg",
        _ => "",
    }
}

/// Every warning about `result`, most serious first. `time_limit` (seconds) is named in
/// the warning of a solver stopped by it.
pub fn warnings(result: &LearnResult, time_limit: f64) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    if !result.solution.optimal {
        let memory = result
            .solution
            .stats
            .z3_reason
            .as_deref()
            .is_some_and(|r| r.contains("memory"));
        out.push(if memory {
            Diagnostic::warning(
                codes::SOLVER_MEMORY,
                "the solver stopped at its memory limit; this is the best program found so far",
            )
            .with_hint("raise --memory-limit for a proven optimum")
        } else {
            Diagnostic::warning(
                codes::SOLVER_TIMEOUT,
                format!(
                    "the solver stopped at its time limit ({time_limit} s); this is the best program found so far"
                ),
            )
            .with_hint("raise --time-limit for a proven optimum")
        });
    }
    if result.evidence_skipped {
        out.push(
            Diagnostic::warning(
                codes::SOLVER_TIMEOUT,
                format!(
                    "the time limit ({time_limit} s) came before the unlabelled pixels were read: \
                     each value is placed inside its interval without their evidence"
                ),
            )
            .with_hint("raise --time-limit for values that generalise better"),
        );
    }
    if result.solution.optimal
        && !result.solution.intervals_maximal
        && result.solution.backend == crate::solve::Backend::Exact
    {
        out.push(
            Diagnostic::warning(
                codes::SOLVER_TIMEOUT,
                format!(
                    "the time limit ({time_limit} s) stopped widening the intervals: each keeps \
                     the optimal objective but may be narrower than the optimal one (written `within`)"
                ),
            )
            .with_hint("raise --time-limit for the optimal intervals"),
        );
    }
    out.extend(result.conflicts.iter().map(|c| c.diagnostic()));
    let missed: Vec<&str> = result
        .demos
        .iter()
        .filter(|d| !d.satisfied())
        .map(|d| d.id.as_str())
        .collect();
    if !missed.is_empty() {
        out.push(
            Diagnostic::warning(
                codes::UNSATISFIED_DEMOS,
                format!(
                    "no values of the holes satisfy every demonstration; the learned program misses {}: {}",
                    missed.len(),
                    missed.join(", ")
                ),
            )
            .with_hint("`synapse explain PROGRAM --demos FILE` says why, demonstration by demonstration"),
        );
    }
    for b in &result.at_bound {
        let side = if b.upper { "upper" } else { "lower" };
        out.push(
            Diagnostic::warning(
                codes::VALUE_AT_BOUND,
                format!(
                    "{} is held at its declared {side} bound {}{u}: {}{u} would satisfy more of the demonstrations (about {} more labelled pixels)",
                    b.hole,
                    number(b.bound),
                    number(b.better),
                    number(b.gain),
                    u = unit(b.ty),
                ),
            )
            .with_hint(format!(
                "widen the bound of {} in the program (`{} in LO..HI`) if such values make sense",
                b.hole, b.hole
            )),
        );
    }
    for s in result.stated.iter().filter(|s| !s.inside) {
        let Some(h) = result.holes.iter().find(|h| h.id == s.hole) else {
            continue;
        };
        let iv = h.interval;
        out.push(Diagnostic::warning(
            codes::STATED_VALUE_CONTRADICTED,
            format!(
                "demonstration {} says \"{}\", but the demonstrations need {} in {}{} .. {}{}; it is {}{u}",
                s.demo,
                s.text,
                h.name,
                if iv.lo_closed { "[" } else { "(" },
                number(iv.lo),
                number(iv.hi),
                if iv.hi_closed { "]" } else { ")" },
                number(h.value),
                u = unit(h.ty),
            ),
        ));
    }
    if !result.unconstrained.is_empty() {
        out.push(
            Diagnostic::warning(
                codes::UNCONSTRAINED_HOLE,
                format!(
                    "no demonstration constrains {}: {} a default, not learned",
                    result.unconstrained.join(", "),
                    if result.unconstrained.len() == 1 {
                        "its value is"
                    } else {
                        "their values are"
                    }
                ),
            )
            .with_hint("give a demonstration where it matters (`synapse query` proposes one)"),
        );
    }
    out
}
