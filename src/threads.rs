//! Running a stage on a chosen number of worker threads.

use crate::error::{Error, Result};

/// Runs `work` on a rayon pool of `threads` threads, or on the global pool (all cores) for
/// `None`; `Some(0)` is an invalid option. The caller's cancellation flag
/// ([`crate::cancel::current`]) goes with the work to the pool.
pub(crate) fn on_threads<T: Send>(threads: Option<usize>, work: impl FnOnce() -> Result<T> + Send) -> Result<T> {
    let flag = crate::cancel::current();
    match threads {
        Some(0) => Err(Error::InvalidOption {
            name: "threads",
            reason: "must be at least 1".to_string(),
        }),
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| Error::InvalidOption {
                name: "threads",
                reason: e.to_string(),
            })?
            .install(|| match flag {
                Some(flag) => flag.run(work),
                None => work(),
            }),
        None => work(),
    }
}
