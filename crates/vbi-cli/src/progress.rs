//! Progress bars on stderr, silent when stderr is not a terminal or with --quiet.

use std::io::IsTerminal;

use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// `--quiet` of the running command: no progress output anywhere.
static QUIET: AtomicBool = AtomicBool::new(false);

/// Silence every progress bar and spinner of this process (`--quiet`).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

fn hidden(quiet: bool) -> bool {
    quiet || QUIET.load(Ordering::Relaxed) || !std::io::stderr().is_terminal()
}

/// A progress bar over `total` units, hidden when `quiet` or stderr is not a terminal.
pub fn bar(total: u64, quiet: bool, message: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if hidden(quiet) {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    if let Ok(style) = ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(message.to_string());
    bar
}

/// Run `work` with a spinner and `message` on stderr (hidden when `quiet` or stderr is
/// not a terminal): for steps that can take seconds without a count to show (the step
/// plan, an eigen-solve of a fine mesh).
pub fn spinner_while<T>(quiet: bool, message: &str, work: impl FnOnce() -> T) -> T {
    if hidden(quiet) {
        return work();
    }
    let spinner = ProgressBar::new_spinner();
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        spinner.set_style(style);
    }
    spinner.set_message(message.to_string());
    spinner.enable_steady_tick(std::time::Duration::from_millis(200));
    let result = work();
    spinner.finish_and_clear();
    result
}
