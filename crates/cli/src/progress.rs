//! The one progress bar of every long job: counted work (rows traced, texels converted,
//! frames rendered) as a bar with an ETA, and steps that count nothing (a bake, encoding and
//! writing a file) as a spinner that keeps turning. It is drawn on standard error only when
//! that is a terminal (indicatif's rule), so logs and pipes see none of it, and never with
//! `--quiet`. It serves the libraries through their [`Progress`] trait.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use envmap::Progress;
use indicatif::{ProgressBar, ProgressStyle};

/// What the counted units are, for the bar's text.
#[derive(Clone, Copy, Debug)]
pub enum Units {
    /// Shown as `pos/len NAME` (rows, frames).
    Counted(&'static str),
    /// Shown as a percentage (texels: millions of them).
    Percent,
}

/// A progress bar, or nothing when quiet.
pub struct Bar {
    bar: Option<ProgressBar>,
    what: String,
    units: Units,
    /// Showing a spinner (a phase) rather than the bar.
    spinning: AtomicBool,
}

/// How often a spinner turns by itself.
const TICK: Duration = Duration::from_millis(100);

impl Bar {
    /// A bar for `what` (`"tracing"`), its length given by [`Progress::start`].
    pub fn new(quiet: bool, what: &str, units: Units) -> Bar {
        let bar = (!quiet).then(|| {
            let b = ProgressBar::new(0);
            b.set_style(bar_style(what, units));
            b
        });
        Bar {
            bar,
            what: what.to_string(),
            units,
            spinning: AtomicBool::new(false),
        }
    }

    /// A bar for `what` that starts as a spinner saying `message` (a step that counts
    /// nothing, until [`Progress::start`]).
    pub fn spinner(quiet: bool, what: &str, units: Units, message: &str) -> Bar {
        let bar = Bar::new(quiet, what, units);
        bar.phase(message);
        bar
    }

    /// Runs `f` (which prints) with the bar out of the way.
    pub fn suspend<R>(&self, f: impl FnOnce() -> R) -> R {
        match &self.bar {
            Some(b) => b.suspend(f),
            None => f(),
        }
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl Drop for Bar {
    // An error return clears the bar too, so the message is not written over it.
    fn drop(&mut self) {
        self.finish();
    }
}

fn bar_style(what: &str, units: Units) -> ProgressStyle {
    let count = match units {
        Units::Counted(name) => format!("{{pos}}/{{len}} {name}"),
        Units::Percent => "{percent:>3}%".to_string(),
    };
    ProgressStyle::with_template(&format!(
        "{{spinner}} {what} [{{bar:40}}] {count} {{elapsed_precise}} (eta {{eta}})"
    ))
    .expect("valid template")
    .progress_chars("=> ")
}

impl Progress for Bar {
    fn start(&self, total: u64) {
        if let Some(b) = &self.bar {
            if self.spinning.swap(false, Ordering::Relaxed) {
                // Back from a phase to counted work: a fresh bar.
                b.disable_steady_tick();
                b.set_position(0);
                b.set_length(total);
                b.reset_elapsed();
                b.reset_eta();
                b.set_style(bar_style(&self.what, self.units));
            } else {
                // Accumulated: a conversion may announce its work in parts.
                b.inc_length(total);
            }
        }
    }

    fn advance(&self, n: u64) {
        if let Some(b) = &self.bar {
            b.inc(n);
        }
    }

    fn phase(&self, what: &str) {
        if let Some(b) = &self.bar {
            self.spinning.store(true, Ordering::Relaxed);
            b.set_style(
                ProgressStyle::with_template("{spinner} {msg} {elapsed_precise}")
                    .expect("valid template"),
            );
            b.set_message(crate::out::printable(what).into_owned());
            b.reset_elapsed();
            b.enable_steady_tick(TICK);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counted_work_fills_the_bar_and_a_phase_turns_it_into_a_spinner() {
        let bar = Bar::new(false, "testing", Units::Percent);
        bar.start(60);
        bar.start(40);
        bar.advance(25);
        let b = bar.bar.as_ref().unwrap();
        // The length is the sum announced, so the bar moves (not stuck at 0 %).
        assert_eq!((b.position(), b.length()), (25, Some(100)));
        bar.phase("writing x.exr");
        assert!(bar.spinning.load(Ordering::Relaxed));
        assert_eq!(b.message(), "writing x.exr");
        bar.start(10);
        assert_eq!((b.position(), b.length()), (0, Some(10)));
    }

    #[test]
    fn quiet_has_no_bar() {
        let bar = Bar::new(true, "testing", Units::Counted("rows"));
        bar.start(10);
        bar.advance(10);
        bar.phase("x");
        assert!(bar.bar.is_none());
    }
}
