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
    let work = move || {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            learn(&program, pref, &demos, &scenes, &options)
        }))
        .unwrap_or_else(|_| {
            Err(Diagnostic::error(
                codes::SOLVER_FAILED,
                "the learner stopped with an internal error",
            ))
        })
    };
    match run_cancellable(work, cancel) {
        Ok(Some(result)) => LearnEnd::Done(Box::new(result)),
        Ok(None) => LearnEnd::Cancelled,
        Err(message) => LearnEnd::Done(Box::new(Err(Diagnostic::error(
            codes::SOLVER_FAILED,
            message,
        )))),
    }
}

/// Runs `work` on a worker thread and waits for it; `Ok(None)` as soon as `cancel` is
/// set (the worker is left to finish on its own), `Err` when the worker cannot start or
/// dies without an answer.
pub fn run_cancellable<T: Send + 'static>(
    work: impl FnOnce() -> T + Send + 'static,
    cancel: &AtomicBool,
) -> Result<Option<T>, String> {
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("synapse-learn".into())
        .spawn(move || {
            // The receiver is gone when the wait was cancelled: nobody wants the result.
            let _ = tx.send(work());
        })
        .map_err(|e| format!("cannot start the learner: {e}"))?;
    loop {
        if cancel.load(Ordering::SeqCst) {
            return Ok(None);
        }
        match rx.recv_timeout(POLL) {
            Ok(result) => return Ok(Some(result)),
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err("the learner stopped without an answer".into())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn finished_work_is_returned() {
        let never = AtomicBool::new(false);
        assert_eq!(run_cancellable(|| 42, &never), Ok(Some(42)));
    }

    /// The worker blocks until the test lets it go, which it does only after the wait
    /// returned: the wait cannot have ended by the work finishing.
    #[test]
    fn cancelling_stops_the_wait_not_the_worker() {
        let (release, blocked) = mpsc::channel::<()>();
        let finished = Arc::new(AtomicBool::new(false));
        let done = finished.clone();
        let cancel = Arc::new(AtomicBool::new(false));
        let setter = cancel.clone();
        let canceller = std::thread::spawn(move || setter.store(true, Ordering::SeqCst));
        let result = run_cancellable(
            move || {
                let _ = blocked.recv();
                done.store(true, Ordering::SeqCst);
                7
            },
            &cancel,
        );
        canceller.join().unwrap();
        assert_eq!(result, Ok(None));
        assert!(!finished.load(Ordering::SeqCst));
        release.send(()).unwrap();
    }

    #[test]
    fn a_worker_that_dies_is_an_error() {
        let never = AtomicBool::new(false);
        let result: Result<Option<()>, String> =
            run_cancellable(|| panic!("the worker fails"), &never);
        assert!(result.is_err());
    }
}
