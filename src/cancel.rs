//! Cooperative cancellation: a caller runs a stage under a [`Cancel`] flag
//! ([`Cancel::run`]); the stage calls [`check`] between units of work (holes, stages) and
//! stops with [`Error::Cancelled`] once the flag is raised from another thread.
//!
//! ```
//! use holefill::cancel::{check, Cancel};
//! let flag = Cancel::new();
//! assert!(flag.run(|| check()).is_ok());
//! flag.cancel();
//! assert!(flag.run(|| check()).is_err());
//! ```

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::error::{Error, Result};

/// A flag shared between the thread that runs a stage and one that may cancel it.
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

thread_local! {
    static CURRENT: RefCell<Option<Cancel>> = const { RefCell::new(None) };
}

impl Cancel {
    /// A flag not raised.
    pub fn new() -> Cancel {
        Cancel::default()
    }

    /// Raises the flag: the stage running under it stops at its next [`check`].
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether the flag is raised.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// Runs `work` on this thread with this flag as the one [`check`] and [`current`] see
    /// (the previous one restored afterwards).
    pub fn run<T>(&self, work: impl FnOnce() -> T) -> T {
        let previous = CURRENT.with(|c| c.replace(Some(self.clone())));
        struct Restore(Option<Cancel>);
        impl Drop for Restore {
            fn drop(&mut self) {
                CURRENT.with(|c| *c.borrow_mut() = self.0.take());
            }
        }
        let _restore = Restore(previous);
        work()
    }
}

/// The flag this thread runs under, if any; a stage takes it before handing work to
/// other threads and checks it there with [`Cancel::run`] or [`Cancel::is_cancelled`].
pub fn current() -> Option<Cancel> {
    CURRENT.with(|c| c.borrow().clone())
}

/// `Err(Error::Cancelled)` when the flag of this thread is raised, else `Ok(())`.
pub fn check() -> Result<()> {
    match current() {
        Some(flag) if flag.is_cancelled() => Err(Error::Cancelled),
        _ => Ok(()),
    }
}
