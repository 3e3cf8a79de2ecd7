//! Progress of a job made of several fills under one total.

use crate::progress::Progress;

/// Forwards the units done to the inner progress but not the totals: the job announces
/// one total for all its parts, and each part's fill announcing its own would reset it.
pub(crate) struct Forward<'a>(pub &'a dyn Progress);

impl Progress for Forward<'_> {
    fn start(&self, _total: u64) {}
    fn advance(&self, n: u64) {
        self.0.advance(n);
    }
    fn phase(&self, what: &str) {
        self.0.phase(what);
    }
}
