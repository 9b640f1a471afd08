//! Progress of a comparison run, one phase at a time, on standard error: a moving bar on a
//! terminal, drawn by a [`PhaseDisplay`] the caller gives (the binary's draws with indicatif: the
//! library has no terminal code); elsewhere (a file, a pipe, CI) one line when a phase starts,
//! one when it ends with its duration, and a heartbeat line on long phases, so that a log shows
//! the run is alive and where its time went. Every phase's duration is recorded either way
//! ([`Progress::phases`]), for the report's timings. A run whose length is not known beforehand
//! (`pack`) shows an open-ended count ([`Progress::start_counting`]).

/// `eprintln!` that cannot panic: a progress line lost to a full or closed stderr must not cost
/// the run.
macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = crate::io::command_line::write_stderr(&format!("{}\n", format_args!($($arg)*)));
    }};
}

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serde::Serialize;

/// Draws the running phase on a terminal, for [`ProgressMode::Bars`]; calls come from any thread,
/// one phase at a time.
pub trait PhaseDisplay: Send + Sync {
    /// A phase of `total` units (when known) of `unit` begins.
    fn start(&self, phase: &str, total: Option<usize>, unit: &str);
    /// One unit of the phase is done.
    fn tick(&self);
    /// The phase ends: clear it from the terminal.
    fn finish(&self);
}

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProgressMode {
    /// Nothing is printed (tests, the library's default).
    Hidden,
    /// A bar per phase, drawn by the [`PhaseDisplay`] given to [`Progress::with_display`]
    /// (standard error is a terminal), and a line as each phase ends.
    Bars,
    /// Plain lines: phase start, heartbeat, phase end with its duration.
    Lines,
    /// The heartbeat lines only: a short run prints nothing, a long one shows it is alive
    /// (`pack` off a terminal, whose stderr scripts read).
    Heartbeat,
}

impl ProgressMode {
    /// Bars on a terminal, else the heartbeat alone (`pack`, whose stderr scripts read).
    pub fn quiet_unless_terminal(is_terminal: bool) -> ProgressMode {
        if is_terminal {
            ProgressMode::Bars
        } else {
            ProgressMode::Heartbeat
        }
    }
}

/// Wall-clock cost of one phase of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhaseTiming {
    /// The phase's name, e.g. `ensemble` or `replays` (a series' label in a scaling study).
    pub phase: String,
    /// The units of work the phase counted (packings, replays, settings…).
    pub tasks: usize,
    /// Wall-clock time of the phase, s.
    pub seconds: f64,
}

/// The running phase.
struct Phase {
    name: String,
    total: usize,
    /// What a tick counts (tasks, disks…).
    unit: String,
    done: Arc<AtomicUsize>,
    start: Instant,
    /// Dropping the sender stops the heartbeat thread.
    heartbeat: Option<(Sender<()>, JoinHandle<()>)>,
}

/// Progress of the phases of a comparison. Phases run one after the other; `tick` may be called
/// from any thread.
pub struct Progress {
    mode: ProgressMode,
    /// Off a terminal, a line every this often during a phase (10 s).
    heartbeat: Duration,
    current: Mutex<Option<Phase>>,
    done: Mutex<Vec<PhaseTiming>>,
    display: Option<Box<dyn PhaseDisplay>>,
}

impl Progress {
    /// Progress shown the way `mode` says, with a heartbeat line every 10 s off a terminal.
    pub fn new(mode: ProgressMode) -> Self {
        Progress {
            mode,
            heartbeat: Duration::from_secs(10),
            current: Mutex::new(None),
            done: Mutex::new(Vec::new()),
            display: None,
        }
    }

    /// `display` draws each phase ([`ProgressMode::Bars`] only; the other modes print lines).
    pub fn with_display(mut self, display: Box<dyn PhaseDisplay>) -> Self {
        self.display = Some(display);
        self
    }

    /// How it shows progress.
    pub fn mode(&self) -> ProgressMode {
        self.mode
    }

    /// Prints nothing; still records the phases' durations.
    pub fn hidden() -> Self {
        Self::new(ProgressMode::Hidden)
    }

    /// Starts a phase of `total` units (ending the previous one if it is still open).
    pub fn start(&self, phase: &str, total: usize) {
        self.begin(phase, Some(total), "tasks");
    }

    /// Starts a phase counting `unit`, of `total` of them when known.
    pub fn start_counting(&self, phase: &str, total: Option<usize>, unit: &str) {
        self.begin(phase, total, unit);
    }

    fn begin(&self, phase: &str, length: Option<usize>, unit: &str) {
        self.finish();
        let total = length.unwrap_or(0);
        let done = Arc::new(AtomicUsize::new(0));
        if let Some(display) = self.bars() {
            display.start(phase, length, unit);
        }
        let beats = matches!(self.mode, ProgressMode::Lines | ProgressMode::Heartbeat);
        let heartbeat = beats.then(|| {
            let of_total = length.map_or(String::new(), |n| format!("/{n}"));
            match (self.mode, length) {
                (ProgressMode::Heartbeat, _) => {}
                (_, Some(n)) => say!("grainpack: {phase}: started ({n} {unit})"),
                (_, None) => say!("grainpack: {phase}: started"),
            }
            let (stop, wait) = mpsc::channel::<()>();
            let (name, done, every, start, unit) = (
                phase.to_string(),
                done.clone(),
                self.heartbeat,
                Instant::now(),
                unit.to_string(),
            );
            let thread = std::thread::spawn(move || {
                while let Err(RecvTimeoutError::Timeout) = wait.recv_timeout(every) {
                    say!(
                        "grainpack: {name}: {}{of_total} {unit} after {:.0} s",
                        done.load(Ordering::Relaxed),
                        start.elapsed().as_secs_f64()
                    );
                }
            });
            (stop, thread)
        });
        *self.current.lock().expect("progress lock") = Some(Phase {
            name: phase.to_string(),
            total,
            unit: unit.to_string(),
            done,
            start: Instant::now(),
            heartbeat,
        });
    }

    /// One unit of the current phase is done.
    pub fn tick(&self) {
        if let Some(phase) = self.current.lock().expect("progress lock").as_ref() {
            phase.done.fetch_add(1, Ordering::Relaxed);
            if let Some(display) = self.bars() {
                display.tick();
            }
        }
    }

    /// Ends the current phase, if any, and records its duration.
    pub fn finish(&self) {
        let Some(phase) = self.current.lock().expect("progress lock").take() else {
            return;
        };
        let seconds = phase.start.elapsed().as_secs_f64();
        if let Some((stop, thread)) = phase.heartbeat {
            drop(stop);
            let _ = thread.join();
        }
        if let Some(display) = self.bars() {
            display.finish();
        }
        if matches!(self.mode, ProgressMode::Bars | ProgressMode::Lines) {
            say!(
                "grainpack: {}: done, {} {} in {seconds:.1} s",
                phase.name,
                phase.done.load(Ordering::Relaxed),
                phase.unit
            );
        }
        self.done.lock().expect("progress lock").push(PhaseTiming {
            phase: phase.name,
            tasks: phase.total,
            seconds,
        });
    }

    /// The display, in the mode that draws one.
    fn bars(&self) -> Option<&dyn PhaseDisplay> {
        (self.mode == ProgressMode::Bars)
            .then_some(self.display.as_deref())
            .flatten()
    }

    /// The phases finished so far, in order.
    pub fn phases(&self) -> Vec<PhaseTiming> {
        self.done.lock().expect("progress lock").clone()
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        // A run that failed mid-phase: stop the heartbeat and clear the bar.
        self.finish();
    }
}
