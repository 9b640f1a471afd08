//! A progress bar on a terminal (indicatif), silent elsewhere; one per phase of a comparison, or
//! an open-ended count for a run whose length is not known beforehand (`pack`).

use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Progress of the phases of a comparison run. `Progress::hidden()` draws nothing (tests, pipes).
pub struct Progress {
    visible: bool,
    bar: Mutex<Option<ProgressBar>>,
}

impl Progress {
    /// Draws on standard error when it is a terminal.
    pub fn on_terminal() -> Self {
        use std::io::IsTerminal;
        Progress {
            visible: std::io::stderr().is_terminal(),
            bar: Mutex::new(None),
        }
    }

    pub fn hidden() -> Self {
        Progress {
            visible: false,
            bar: Mutex::new(None),
        }
    }

    /// Starts a phase of `total` steps.
    pub fn start(&self, phase: &str, total: usize) {
        if !self.visible {
            return;
        }
        let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{prefix:>12} [{bar:40}] {pos}/{len} {elapsed}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix(phase.to_string());
        *self.bar.lock().expect("progress lock") = Some(bar);
    }

    /// Starts a phase of unknown length: a running count of `unit` and the elapsed time.
    pub fn start_open(&self, phase: &str, unit: &str) {
        if !self.visible {
            return;
        }
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template(&format!("{{prefix:>12}} {{pos}} {unit} {{elapsed}}"))
                .expect("valid template"),
        );
        bar.set_prefix(phase.to_string());
        *self.bar.lock().expect("progress lock") = Some(bar);
    }

    pub fn tick(&self) {
        if let Some(bar) = self.bar.lock().expect("progress lock").as_ref() {
            bar.inc(1);
        }
    }

    pub fn finish(&self) {
        if let Some(bar) = self.bar.lock().expect("progress lock").take() {
            bar.finish_and_clear();
        }
    }
}
