//! Long commands on a worker thread, so that Ctrl-C answers at once.
//!
//! The session gives [`run`] the work, with copies or shared handles of everything it
//! reads, and waits, looking at the front end's flag. Once the flag is set the wait ends
//! with `None` and the work's own [`Cancel`] is requested: it stops at its next poll
//! (between files, fields, tiles, search nodes) and its result is dropped. A session
//! changes its state only from a finished job's result, so an interrupted command leaves
//! it as it was, however far the work had got.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use crate::cancel::Cancel;
use crate::cli::STACK_BYTES;

/// How often the wait looks at the flag: well within the time a person notices.
const POLL: Duration = Duration::from_millis(25);

/// Runs `work` on a worker thread and waits for it: `None` as soon as `flag` is set (the
/// work's cancel is then requested and the worker is left to stop on its own), also when
/// the work finished after it was set: a Ctrl-C while a command ran interrupts it, however
/// close to its end. A panic of
/// the work is resumed here, as if it had run on this thread. Without a thread (the system
/// refused one) the work runs here, to the end.
pub fn run<T: Send + 'static, W: FnOnce(&Cancel) -> T + Send + 'static>(
    flag: &AtomicBool,
    work: W,
) -> Option<T> {
    let cancel = Cancel::new();
    let worker_cancel = cancel.clone();
    // The work is handed over once the thread exists, so that it is still here to run
    // when there is none.
    let (hand, take) = mpsc::channel::<W>();
    let (tx, rx) = mpsc::channel();
    let spawned = std::thread::Builder::new()
        .name("synapse-repl-job".into())
        .stack_size(STACK_BYTES)
        .spawn(move || {
            if let Ok(work) = take.recv() {
                let result =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(&worker_cancel)));
                // The receiver is gone when the wait was interrupted: nobody wants it.
                let _ = tx.send(result);
            }
        });
    if spawned.is_err() {
        return Some(work(&Cancel::never()));
    }
    if let Err(mpsc::SendError(work)) = hand.send(work) {
        return Some(work(&Cancel::never()));
    }
    loop {
        if flag.load(Ordering::SeqCst) {
            cancel.request();
            return None;
        }
        match rx.recv_timeout(POLL) {
            Ok(Ok(_)) if flag.load(Ordering::SeqCst) => return None,
            Ok(Ok(result)) => return Some(result),
            Ok(Err(panic)) => std::panic::resume_unwind(panic),
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                panic!("a REPL worker stopped without an answer")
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
        assert_eq!(run(&never, |_| 42), Some(42));
    }

    /// The worker blocks until the test lets it go, which it does only after the wait
    /// returned: the wait cannot have ended by the work finishing. The work is then told
    /// to stop.
    #[test]
    fn the_flag_ends_the_wait_and_asks_the_work_to_stop() {
        let (release, blocked) = mpsc::channel::<()>();
        let (report, told) = mpsc::channel::<bool>();
        let flag = Arc::new(AtomicBool::new(false));
        let setter = flag.clone();
        let interrupter = std::thread::spawn(move || setter.store(true, Ordering::SeqCst));
        let result = run(&flag, move |cancel| {
            let _ = blocked.recv();
            let _ = report.send(cancel.is_requested());
            7
        });
        interrupter.join().unwrap();
        assert_eq!(result, None);
        release.send(()).unwrap();
        assert_eq!(told.recv_timeout(Duration::from_secs(60)), Ok(true));
    }

    #[test]
    fn a_panic_of_the_work_reaches_the_caller() {
        let never = AtomicBool::new(false);
        let caught = std::panic::catch_unwind(|| run(&never, |_| -> u8 { panic!("a bug") }));
        assert!(caught.is_err());
    }
}
