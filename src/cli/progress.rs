//! Spinners on stderr while a long step runs (planning, storyboards, explanations, loads):
//! only on a terminal, never with `--quiet`, and cleared when the step ends.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

static QUIET: AtomicBool = AtomicBool::new(false);

/// Silence every spinner (`--quiet`).
pub fn set_quiet(q: bool) {
    QUIET.store(q, Ordering::Relaxed);
}

/// Whether spinners are shown: stderr is a terminal and `--quiet` was not given.
pub fn shown() -> bool {
    !QUIET.load(Ordering::Relaxed) && std::io::stderr().is_terminal()
}

/// A spinner saying `what` until it is dropped (nothing at all when not [`shown`]).
pub struct Spinner(Option<ProgressBar>);

impl Spinner {
    pub fn start(what: impl Into<String>) -> Spinner {
        if !shown() {
            return Spinner(None);
        }
        let bar = ProgressBar::new_spinner();
        bar.set_style(ProgressStyle::with_template("{spinner} {msg} ({elapsed})").unwrap_or_else(|_| ProgressStyle::default_spinner()));
        bar.set_message(what.into());
        bar.enable_steady_tick(Duration::from_millis(100));
        Spinner(Some(bar))
    }
}

impl Drop for Spinner {
    fn drop(&mut self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}

/// Run `f` under a spinner saying `what`.
pub fn during<T>(what: impl Into<String>, f: impl FnOnce() -> T) -> T {
    let _s = Spinner::start(what);
    f()
}
