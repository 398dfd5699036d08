//! z3 takes SIGINT for itself while it searches; the solver passes it on to the program's
//! own handler, so Ctrl-C is not mistaken for a time limit.
//!
//! In its own test binary: signal handlers belong to the whole process.

#![cfg(unix)]

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use synapse::solve::{solve, Backend, Cmp, Formula, HoleSpec, Limits, Problem, Soft};

static SIGINT_SEEN: AtomicBool = AtomicBool::new(false);

extern "C" fn on_sigint(_: libc::c_int) {
    SIGINT_SEEN.store(true, Ordering::SeqCst);
}

/// Thousands of soft constraints over sums of holes: z3 is still searching after seconds.
fn hard_problem() -> Problem {
    let mut soft = Vec::new();
    for i in 0..3000u64 {
        let d = ((i * 37) % 1009) as f64 / 7.0;
        let s = ((i * 53) % 997) as f64 / 11.0;
        let f = Formula::And(vec![
            Formula::threshold(0, Cmp::Lt, d),
            Formula::threshold(1, Cmp::Gt, s),
            Formula::threshold(2, Cmp::Lt, (i % 89) as f64),
        ]);
        soft.push(Soft {
            formula: if i % 3 == 0 { f.not() } else { f },
            weight: 1,
            tag: i as usize,
        });
    }
    Problem {
        holes: (0..3)
            .map(|i| HoleSpec::unbounded(format!("h{i}")))
            .collect(),
        soft,
        hard: vec![],
    }
}

#[test]
fn a_sigint_during_the_search_reaches_the_programs_handler() {
    let handler: extern "C" fn(libc::c_int) = on_sigint;
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, handler as libc::sighandler_t);
    }
    let limits = Limits {
        time: Duration::from_secs(120),
        memory_mb: 2048,
    };
    let interrupter = std::thread::spawn(|| {
        std::thread::sleep(Duration::from_secs(2));
        // SAFETY: raising a signal has no memory-safety preconditions.
        unsafe {
            libc::raise(libc::SIGINT);
        }
    });
    let started = Instant::now();
    let solution = solve(&hard_problem(), Backend::Z3, &limits).unwrap();
    interrupter.join().unwrap();
    assert!(
        SIGINT_SEEN.load(Ordering::SeqCst),
        "the handler never saw SIGINT"
    );
    // z3 took the signal as its cancel: the search stopped long before its limit.
    assert!(
        started.elapsed() < Duration::from_secs(60),
        "{:?}",
        started.elapsed()
    );
    assert!(!solution.optimal);
}
