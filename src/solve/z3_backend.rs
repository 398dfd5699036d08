//! The z3 backend: weighted MaxSMT with z3's `Optimize` over real-valued holes.
//!
//! Takes a validated [`Problem`] and a deadline, and produces z3's model as approximate
//! floats plus, when the caller passes the problem's [`Compiled`] grid, the exact cell of
//! every hole (decided by asking the model itself how each value compares with the grid's
//! constants, so rounding never moves a value across a constant).
//!
//! Limits: the time limit is set as z3's `timeout` and also enforced by a watchdog thread
//! that interrupts the context, because `Optimize` in z3 4.8.12 does not reliably honour
//! the parameter in every phase. The watchdog also interrupts z3 within [`CANCEL_POLL`] of
//! a requested cancel.
//!
//! Ctrl-C: while `check` runs, z3 4.8.12 takes SIGINT for itself (its own handler cancels
//! the check), so a Ctrl-C meant for the program would only cut the search short and the
//! answer would look like a time limit. When z3 stops as cancelled before the deadline and
//! the watchdog did not ask it to, the signal is therefore raised again once z3 has put
//! the program's own handler back: the REPL then interrupts the command, the command line
//! ends as it would have without z3. The memory limit is z3's global `memory_max_size` (MB,
//! at least [`MIN_MEMORY_MB`]), in force only while `check` runs: an allocation failure
//! anywhere else (creating the context, building terms, reading the model) makes z3 return
//! null pointers the bindings do not expect, and crashes the process. Being process-wide,
//! it also limits z3 runs in other threads meanwhile. An interrupted or out-of-memory run
//! keeps z3's best model if it has one.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use z3::ast::{Ast, Bool, Real};
use z3::{Config, Context, Model, Optimize, SatResult};

use super::error::SolveError;
use super::grid::Compiled;
use super::problem::{Atom, Cmp, Formula, Problem};
use super::Stop;

/// How often the watchdog looks at the cancel.
const CANCEL_POLL: Duration = Duration::from_millis(20);

/// Serialises the setting of z3's process-global parameters.
static GLOBAL_PARAMS: Mutex<()> = Mutex::new(());

/// Lower memory limits are raised to this: z3 4.8.12 needs some memory for any work, and
/// an allocation failure outside `check` crashes the bindings.
pub const MIN_MEMORY_MB: u64 = 64;

/// z3's process-wide memory limit in MB (0 = none). It takes effect at once.
fn set_memory_limit(mb: u64) {
    let _guard = GLOBAL_PARAMS.lock().unwrap_or_else(|p| p.into_inner());
    z3::set_global_param("memory_max_size", &mb.to_string());
}

pub struct Z3Answer {
    /// Approximate model values, one per hole; `None` when z3 produced no model.
    pub values: Option<Vec<f64>>,
    /// Exact cells of the model values (when a grid was given and z3 produced a model).
    pub cells: Option<Vec<u32>>,
    /// True when z3 answered `sat` before the deadline (its model is then optimal).
    pub optimal: bool,
    /// Why z3 stopped without an answer, in its words ("canceled", "max. memory exceeded").
    pub reason: Option<String>,
}

pub fn solve_z3(
    problem: &Problem,
    grid: Option<&Compiled>,
    stop: Stop,
    memory_mb: u64,
) -> Result<Z3Answer, SolveError> {
    let deadline = stop.deadline;
    let remaining = deadline.saturating_duration_since(Instant::now());
    let mut cfg = Config::new();
    cfg.set_model_generation(true);
    // z3 reads 0 as "no limit": never pass it.
    cfg.set_timeout_msec((remaining.as_millis() as u64).max(1));
    let ctx = Context::new(&cfg);
    let opt = Optimize::new(&ctx);
    let holes: Vec<Real> = (0..problem.holes.len())
        .map(|i| Real::new_const(&ctx, format!("h{i}")))
        .collect();
    for (spec, h) in problem.holes.iter().zip(&holes) {
        if spec.lo.is_finite() {
            opt.assert(&h.ge(&real(&ctx, spec.lo)?));
        }
        if spec.hi.is_finite() {
            opt.assert(&h.le(&real(&ctx, spec.hi)?));
        }
    }
    for f in &problem.hard {
        opt.assert(&to_z3(&ctx, &holes, &f.simplify())?);
    }
    for s in &problem.soft {
        let f = s.formula.simplify();
        if s.weight == 0 || f.is_const() {
            continue; // constant residuals do not depend on the holes
        }
        opt.assert_soft(&to_z3(&ctx, &holes, &f)?, s.weight, None);
    }

    let handle = ctx.handle();
    let watchdog_interrupted = AtomicBool::new(false);
    let result = std::thread::scope(|scope| {
        let (done, wait) = channel::<()>();
        let (handle, interrupted) = (&handle, &watchdog_interrupted);
        let interrupt = move || {
            interrupted.store(true, Ordering::SeqCst);
            handle.interrupt();
        };
        scope.spawn(move || loop {
            if stop.cancel.is_requested() {
                return interrupt();
            }
            let left = deadline.saturating_duration_since(Instant::now());
            match wait.recv_timeout(left.min(CANCEL_POLL)) {
                Err(RecvTimeoutError::Timeout) if left <= CANCEL_POLL => return interrupt(),
                Err(RecvTimeoutError::Timeout) => {}
                // `check` returned: nothing to interrupt.
                _ => return,
            }
        });
        set_memory_limit(memory_mb.max(MIN_MEMORY_MB));
        let r = opt.check(&[]);
        // Building the model allocates too; a failed allocation outside `check` would
        // hand the bindings a null pointer.
        set_memory_limit(0);
        drop(done);
        r
    });
    let optimal = result == SatResult::Sat && Instant::now() <= deadline;
    if result == SatResult::Unsat {
        return Err(SolveError::Infeasible);
    }
    let reason = (result == SatResult::Unknown)
        .then(|| opt.get_reason_unknown())
        .flatten();
    let took_a_ctrl_c = reason.as_deref() == Some("canceled")
        && !watchdog_interrupted.load(Ordering::SeqCst)
        && Instant::now() < deadline;
    if took_a_ctrl_c {
        pass_on_sigint();
    }
    let model = opt.get_model();
    let Some(model) = model else {
        return Ok(Z3Answer {
            values: None,
            cells: None,
            optimal: false,
            reason,
        });
    };
    let values: Vec<f64> = holes.iter().map(|h| model_value(&model, h)).collect();
    let cells = match grid {
        Some(g) => Some(
            holes
                .iter()
                .enumerate()
                .map(|(i, h)| exact_cell(&ctx, &model, h, &g.consts[i]))
                .collect::<Result<Vec<u32>, SolveError>>()?,
        ),
        None => None,
    };
    Ok(Z3Answer {
        values: Some(values),
        cells,
        optimal,
        reason,
    })
}

/// Raises SIGINT again for the program's own handler (see the module docs).
fn pass_on_sigint() {
    #[cfg(unix)]
    // SAFETY: raising a signal has no memory-safety preconditions.
    unsafe {
        libc::raise(libc::SIGINT);
    }
}

/// The exact rational value of a finite float, as z3 reads it: the shortest decimal that
/// rounds back to it (distinct floats get distinct, equally ordered decimals).
fn real<'c>(ctx: &'c Context, v: f64) -> Result<Real<'c>, SolveError> {
    let text = format!("{v}");
    let (neg, digits) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text.as_str()),
    };
    let (int, frac) = digits.split_once('.').unwrap_or((digits, ""));
    let num = format!("{}{}{}", if neg { "-" } else { "" }, int, frac);
    let den = format!("1{}", "0".repeat(frac.len()));
    Real::from_real_str(ctx, &num, &den)
        .ok_or_else(|| SolveError::Z3(format!("z3 rejected the number {v}")))
}

fn to_z3<'c>(ctx: &'c Context, holes: &[Real<'c>], f: &Formula) -> Result<Bool<'c>, SolveError> {
    Ok(match f {
        Formula::Const(b) => Bool::from_bool(ctx, *b),
        Formula::Atom(a) => atom(ctx, holes, a)?,
        Formula::Not(g) => to_z3(ctx, holes, g)?.not(),
        Formula::And(fs) | Formula::Or(fs) => {
            let kids = fs
                .iter()
                .map(|g| to_z3(ctx, holes, g))
                .collect::<Result<Vec<_>, _>>()?;
            let refs: Vec<&Bool> = kids.iter().collect();
            if matches!(f, Formula::And(_)) {
                Bool::and(ctx, &refs)
            } else {
                Bool::or(ctx, &refs)
            }
        }
    })
}

fn atom<'c>(ctx: &'c Context, holes: &[Real<'c>], a: &Atom) -> Result<Bool<'c>, SolveError> {
    if !a.constant.is_finite() {
        // Finite left side against ±inf or NaN: the same answer for every value.
        return Ok(Bool::from_bool(ctx, a.cmp.holds(0.0, a.constant)));
    }
    let mut terms = Vec::with_capacity(a.terms.len());
    for &(h, c) in &a.terms {
        terms.push(if c == 1.0 {
            holes[h].clone()
        } else {
            Real::mul(ctx, &[&real(ctx, c)?, &holes[h]])
        });
    }
    let refs: Vec<&Real> = terms.iter().collect();
    let lhs = match refs.as_slice() {
        [] => real(ctx, 0.0)?,
        [one] => (*one).clone(),
        _ => Real::add(ctx, &refs),
    };
    let rhs = real(ctx, a.constant)?;
    Ok(match a.cmp {
        Cmp::Lt => lhs.lt(&rhs),
        Cmp::Le => lhs.le(&rhs),
        Cmp::Gt => lhs.gt(&rhs),
        Cmp::Ge => lhs.ge(&rhs),
        Cmp::Eq => lhs._eq(&rhs),
        Cmp::Ne => lhs._eq(&rhs).not(),
    })
}

fn model_value(model: &Model, h: &Real) -> f64 {
    let Some(v) = model.eval(h, true) else {
        return 0.0;
    };
    if let Some((n, d)) = v.as_real() {
        return n as f64 / d as f64;
    }
    parse_numeral(&v.to_string()).unwrap_or(0.0)
}

/// Reads z3's printed numerals: `2.5`, `(- 2.0)`, `(/ 1.0 3.0)`, `(- (/ 1.0 3.0))`.
fn parse_numeral(text: &str) -> Option<f64> {
    let spaced = text.replace(['(', ')'], " ");
    let tokens: Vec<&str> = spaced.split_whitespace().collect();
    let neg = tokens.contains(&"-");
    let nums: Vec<f64> = tokens.iter().filter_map(|t| t.parse().ok()).collect();
    let v = if tokens.contains(&"/") {
        nums.first()? / nums.get(1)?
    } else {
        *nums.first()?
    };
    Some(if neg { -v } else { v })
}

/// The grid cell of the model's value of `h`, by binary search with exact comparisons.
fn exact_cell(ctx: &Context, model: &Model, h: &Real, cs: &[f64]) -> Result<u32, SolveError> {
    let holds = |b: Bool| {
        model
            .eval(&b, true)
            .and_then(|v| v.as_bool())
            .unwrap_or(false)
    };
    // Count the constants strictly below the value.
    let (mut lo, mut hi) = (0usize, cs.len());
    while lo < hi {
        let mid = (lo + hi) / 2;
        if holds(real(ctx, cs[mid])?.lt(h)) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    if lo < cs.len() && holds(h._eq(&real(ctx, cs[lo])?)) {
        Ok(2 * lo as u32 + 1)
    } else {
        Ok(2 * lo as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numerals_parse() {
        assert_eq!(parse_numeral("2.5"), Some(2.5));
        assert_eq!(parse_numeral("(- 2.0)"), Some(-2.0));
        assert_eq!(parse_numeral("(/ 1.0 4.0)"), Some(0.25));
        assert_eq!(parse_numeral("(- (/ 1.0 4.0))"), Some(-0.25));
    }
}
