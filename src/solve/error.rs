//! Why a problem cannot be solved. Time limits are not errors: they give a solution with
//! `optimal == false`.

use std::fmt;

use crate::diagnostics::{codes, Diagnostic};

#[derive(Debug, Clone, PartialEq)]
pub enum SolveError {
    /// A hole's lower bound is above its upper bound, or a bound is NaN.
    InvalidBounds { hole: String, lo: f64, hi: f64 },
    /// An atom refers to a hole index outside `Problem::holes`.
    UnknownHole { index: usize, holes: usize },
    /// A coefficient is NaN or infinite.
    InvalidCoefficient { hole: usize, coeff: f64 },
    /// The soft weights add up to more than `u64::MAX`.
    WeightOverflow,
    /// No values within the bounds satisfy every hard formula.
    Infeasible,
    /// The exact solver was forced on a shape it does not handle.
    UnsupportedShape(String),
    /// z3 failed for a reason other than a time or memory limit.
    Z3(String),
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolveError::InvalidBounds { hole, lo, hi } => {
                write!(
                    f,
                    "hole `{hole}` has bounds [{lo}, {hi}], which contain no value"
                )
            }
            SolveError::UnknownHole { index, holes } => write!(
                f,
                "a constraint refers to hole #{index}, but the problem has {holes} holes"
            ),
            SolveError::InvalidCoefficient { hole, coeff } => {
                write!(
                    f,
                    "hole #{hole} has coefficient {coeff}, which is not finite"
                )
            }
            SolveError::WeightOverflow => write!(f, "the constraint weights overflow 64 bits"),
            SolveError::Infeasible => write!(
                f,
                "no values within the hole bounds satisfy every hard constraint"
            ),
            SolveError::UnsupportedShape(why) => {
                write!(f, "the exact solver cannot handle this problem: {why}")
            }
            SolveError::Z3(why) => write!(f, "z3 failed: {why}"),
        }
    }
}

impl std::error::Error for SolveError {}

impl From<SolveError> for Diagnostic {
    fn from(e: SolveError) -> Diagnostic {
        let message = e.to_string();
        match e {
            SolveError::InvalidBounds { .. } => {
                Diagnostic::error(codes::CONFLICTING_HOLE_BOUNDS, message)
                    .with_hint("make the lower bound at most the upper bound")
            }
            SolveError::Infeasible => Diagnostic::error(codes::CONFLICTING_HOLE_BOUNDS, message)
                .with_hint("widen the hole bounds or drop a hard constraint"),
            SolveError::UnsupportedShape(_) => Diagnostic::error(codes::SOLVER_FAILED, message)
                .with_hint("use the z3 backend (or `auto`) for atoms over several holes"),
            SolveError::UnknownHole { .. }
            | SolveError::InvalidCoefficient { .. }
            | SolveError::WeightOverflow
            | SolveError::Z3(_) => Diagnostic::error(codes::SOLVER_FAILED, message),
        }
    }
}
