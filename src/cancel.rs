//! Stopping long work early when someone asks: the REPL's Ctrl-C.
//!
//! Work that can take long (loading a scene, evaluating a program over it, the solver's
//! search) takes a [`Cancel`] and polls it where stopping leaves nothing half-made: between
//! the files of a scene, between the tiles of an evaluation, between the nodes of a search.
//! A stopped step returns [`Cancelled`] (or its own error for it) and no partial result.
//! The command line never asks to stop: it passes [`Cancel::never`], which costs one branch
//! per poll.

use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A request to stop, shared by whoever may ask ([`Cancel::request`]) and the work that
/// polls it. Clones share the request; it cannot be withdrawn.
#[derive(Clone, Default)]
pub struct Cancel(Option<Arc<AtomicBool>>);

/// The work stopped because it was asked to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cancelled;

impl fmt::Display for Cancelled {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("interrupted")
    }
}

impl std::error::Error for Cancelled {}

impl From<Cancelled> for crate::diagnostics::Diagnostic {
    fn from(_: Cancelled) -> Self {
        crate::diagnostics::Diagnostic::error(
            crate::diagnostics::codes::INTERRUPTED,
            "interrupted before it was done",
        )
    }
}

impl Cancel {
    /// A request that is never made (the command line's).
    pub fn never() -> Cancel {
        Cancel(None)
    }

    /// A request that has not been made yet.
    pub fn new() -> Cancel {
        Cancel(Some(Arc::new(AtomicBool::new(false))))
    }

    /// Asks the work to stop. A [`Cancel::never`] ignores it.
    pub fn request(&self) {
        if let Some(flag) = &self.0 {
            flag.store(true, Ordering::SeqCst);
        }
    }

    pub fn is_requested(&self) -> bool {
        self.0.as_ref().is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// `Err(Cancelled)` once stopping was asked for: `cancel.check()?` at a poll point.
    pub fn check(&self) -> Result<(), Cancelled> {
        if self.is_requested() {
            Err(Cancelled)
        } else {
            Ok(())
        }
    }
}

impl fmt::Debug for Cancel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0 {
            None => f.write_str("Cancel::never"),
            Some(_) => write!(f, "Cancel {{ requested: {} }}", self.is_requested()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_reaches_every_clone() {
        let cancel = Cancel::new();
        let work = cancel.clone();
        assert_eq!(work.check(), Ok(()));
        cancel.request();
        assert!(work.is_requested());
        assert_eq!(work.check(), Err(Cancelled));
    }

    #[test]
    fn never_is_never_requested() {
        let never = Cancel::never();
        never.request();
        assert_eq!(never.check(), Ok(()));
        assert_eq!(Cancel::default().check(), Ok(()));
    }
}
