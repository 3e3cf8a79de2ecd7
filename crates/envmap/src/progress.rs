//! Progress reporting for long conversions, without tying the library to a terminal crate.

use std::sync::atomic::{AtomicU64, Ordering};

/// Receives progress from a long operation. Called from several threads at once, so it
/// must be cheap and thread-safe; units are output texels (or rows, as the caller says
/// with `start`).
pub trait Progress: Sync {
    /// The operation is about to do `total` units of work.
    fn start(&self, total: u64);
    /// `n` more units are done.
    fn advance(&self, n: u64);
    /// A step that reports no units begins (`"writing out.exr"`: encoding and writing a
    /// file), so that a front end can show that something is still happening.
    fn phase(&self, _what: &str) {}
}

/// A [`Progress`] that ignores everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _total: u64) {}
    fn advance(&self, _n: u64) {}
}

/// A [`Progress`] that counts, for tests and for callers that poll.
#[derive(Debug, Default)]
pub struct CountProgress {
    /// The last total announced.
    pub total: AtomicU64,
    /// The units done so far.
    pub done: AtomicU64,
}

impl Progress for CountProgress {
    fn start(&self, total: u64) {
        self.total.fetch_add(total, Ordering::Relaxed);
    }
    fn advance(&self, n: u64) {
        self.done.fetch_add(n, Ordering::Relaxed);
    }
}
