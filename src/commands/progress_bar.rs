//! The terminal's progress bar (indicatif), drawn for the library's [`Progress`]: terminal code
//! stays in the binary.

use std::sync::Mutex;
use std::time::Duration;

use grainpack::compare::{PhaseDisplay, Progress, ProgressMode};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// One bar on standard error for the running phase.
#[derive(Default)]
struct Bar(Mutex<Option<ProgressBar>>);

impl PhaseDisplay for Bar {
    fn start(&self, phase: &str, total: Option<usize>, unit: &str) {
        let bar =
            ProgressBar::with_draw_target(total.map(|n| n as u64), ProgressDrawTarget::stderr());
        let template = match total {
            Some(_) => format!("{{prefix:>10}} [{{bar:40}}] {{pos}}/{{len}} {unit} {{elapsed}}"),
            None => format!("{{prefix:>10}} {{pos}} {unit} {{elapsed}}"),
        };
        bar.set_style(
            ProgressStyle::with_template(&template)
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix(phase.to_string());
        // Redraw the elapsed time even while no unit finishes.
        bar.enable_steady_tick(Duration::from_millis(250));
        *self.0.lock().expect("bar lock") = Some(bar);
    }

    fn tick(&self) {
        if let Some(bar) = self.0.lock().expect("bar lock").as_ref() {
            bar.inc(1);
        }
    }

    fn finish(&self) {
        if let Some(bar) = self.0.lock().expect("bar lock").take() {
            bar.finish_and_clear();
        }
    }
}

fn stderr_is_terminal() -> bool {
    use std::io::IsTerminal;
    std::io::stderr().is_terminal()
}

fn with_bar(mode: ProgressMode) -> Progress {
    Progress::new(mode).with_display(Box::new(Bar::default()))
}

/// Bars when standard error is a terminal, lines otherwise (`compare`).
pub fn for_stderr() -> Progress {
    with_bar(if stderr_is_terminal() {
        ProgressMode::Bars
    } else {
        ProgressMode::Lines
    })
}

/// Bars when standard error is a terminal, otherwise only the heartbeat lines of a long phase
/// (`pack`, whose stderr scripts read).
pub fn on_terminal() -> Progress {
    with_bar(ProgressMode::quiet_unless_terminal(stderr_is_terminal()))
}
