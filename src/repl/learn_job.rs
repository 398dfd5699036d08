//! Learning that can be cancelled: the solve runs on a worker thread while the caller
//! waits, polling a cancellation flag (the terminal front end sets it on Ctrl-C).
//!
//! Cancelling stops the wait, not the solver: the worker owns copies of everything it
//! reads, finishes within the solver's time limit, and its result is dropped. The caller
//! therefore keeps its previous program untouched, which is the point of cancelling.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use crate::check::program::Program;
use crate::demos::Demo;
use crate::diagnostics::{codes, Diagnostic};
use crate::learn::{learn, LearnOptions, LearnResult};
use crate::scene_dirs::SceneDirs;

/// How often the wait looks at the cancellation flag.
const POLL: Duration = Duration::from_millis(25);

#[derive(Debug)]
pub enum LearnEnd {
    Done(Box<Result<LearnResult, Diagnostic>>),
    Cancelled,
}

/// Learns preference `pref` of `program` from `demos` on a worker thread; returns early
/// with [`LearnEnd::Cancelled`] once `cancel` is set.
pub fn learn_cancellable(
    program: Program,
    pref: usize,
    demos: Vec<Demo>,
    scenes: SceneDirs,
    options: LearnOptions,
    cancel: &AtomicBool,
) -> LearnEnd {
    let (tx, rx) = mpsc::channel();
    let spawned = std::thread::Builder::new()
        .name("synapse-learn".into())
        .spawn(move || {
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                learn(&program, pref, &demos, &scenes, &options)
            }))
            .unwrap_or_else(|_| {
                Err(Diagnostic::error(
                    codes::SOLVER_FAILED,
                    "the learner stopped with an internal error",
                ))
            });
            // The receiver is gone when the wait was cancelled: nobody wants the result.
            let _ = tx.send(result);
        });
    if let Err(e) = spawned {
        return LearnEnd::Done(Box::new(Err(Diagnostic::error(
            codes::SOLVER_FAILED,
            format!("cannot start the learner: {e}"),
        ))));
    }
    loop {
        if cancel.load(Ordering::SeqCst) {
            return LearnEnd::Cancelled;
        }
        match rx.recv_timeout(POLL) {
            Ok(result) => return LearnEnd::Done(Box::new(result)),
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return LearnEnd::Done(Box::new(Err(Diagnostic::error(
                    codes::SOLVER_FAILED,
                    "the learner stopped without an answer",
                ))))
            }
        }
    }
}
