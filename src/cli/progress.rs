//! What the commands say on stderr while they work: a progress bar when more than one
//! image is rendered (hidden when stderr is not a terminal, and with --quiet), and the
//! "wrote ..." lines, printed above the bar so that it is not torn, and not at all with
//! --quiet. Warnings and errors are not routed here: they always print.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// The progress of one command.
pub struct Progress {
    bar: ProgressBar,
    quiet: bool,
}

impl Progress {
    /// A bar of `total` steps, drawn only when there is more than one step, stderr is a
    /// terminal and `quiet` is off.
    pub fn new(total: u64, quiet: bool) -> Progress {
        let target = if total > 1 && !quiet { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
        let bar = ProgressBar::with_draw_target(Some(total), target);
        let style = ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed} (eta {eta}) {msg}")
            .expect("the template is valid");
        bar.set_style(style);
        Progress { bar, quiet }
    }

    /// Sets the number of steps, once known; the bar shows from here when there are two or
    /// more (and stderr is a terminal, and not --quiet).
    pub fn set_total(&self, total: u64) {
        self.bar.set_length(total);
        if total > 1 && !self.quiet {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    /// Runs `print` (output on stdout) with the bar cleared, so the two do not interleave.
    pub fn suspend(&self, print: impl FnOnce()) {
        self.bar.suspend(print);
    }

    /// Prints a line of what was done ("wrote x.png"), unless --quiet.
    pub fn note(&self, line: &str) {
        if self.quiet {
            return;
        }
        if self.bar.is_hidden() {
            gbshade::error::eprint_line(&format!("{line}"));
        } else {
            self.bar.println(line);
        }
    }

    /// Shows what the next step is.
    pub fn doing(&self, what: &str) {
        self.bar.set_message(what.to_string());
    }

    /// One step done.
    pub fn step(&self) {
        self.bar.inc(1);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
