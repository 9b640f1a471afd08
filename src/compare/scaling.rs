//! The scaling study (`grainpack compare compare/scaling.toml`): time per disk against the number
//! of disks N for every strategy, side by side in one run, with the paper's full-scan envelope
//! beside the indexed one, memory, and `pack`, `analyze --json` and `check` timed as processes
//! at the largest N.
//!
//! Times are CPU times of the thread that deposits (`CLOCK_THREAD_CPUTIME_ID`), which other
//! processes on a shared machine disturb far less than wall time; wall times and the machine's
//! load average are recorded beside them. The deposition is timed alone (drawing included,
//! writing excluded); the process runs time whole commands, writing included, and give their
//! peak resident memory (`wait4`, measured by the binary, which spawns them: see [`RunCommand`]).
//!
//! A scaling scenario is told from a comparison scenario by its `[scaling]` table.
//!
//! ## References
//! Konishi (1971) §5 (the paper stopped at about 40 disks, for memory; its open questions need
//! thousands to millions).

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::ensemble::make_packing_with;
use super::progress::Progress;
use super::scaling_targets::{check, Target, TargetCheck};
use super::scenario::{parse_toml, MAX_LIST};
use crate::deposition::{StopRule, StrategyKind};
use crate::error::{length_problem, num, Error, Result};
use crate::grading::Grading;
use crate::packing::BoxSpec;
use crate::rng::Seed;
use crate::validate::check_geometry;
use crate::Mm;

/// The `format` of the scaling study's report.json.
pub const SCALING_FORMAT: &str = "grainpack-scaling/1";

/// One curve of the study: a strategy, a grading and a box width, at several N.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SeriesSettings {
    /// The legend's label.
    pub label: String,
    /// The strategy that forms the packings.
    pub strategy: StrategyKind,
    /// A preset or a grading file (relative to the scenario file).
    pub grading: String,
    /// Box width B, mm.
    pub width: Mm,
    /// Disk counts N, ascending.
    pub counts: Vec<usize>,
    /// Also run the largest N as a `grainpack pack` process, for its peak memory, and then
    /// `analyze --json` and `check` on the file it writes, or a statics series' `forces`
    /// command (default false).
    #[serde(default)]
    pub process: bool,
    /// What is timed on each packing (default `deposition`).
    #[serde(default)]
    pub kind: SeriesKind,
    /// Runs per point, at most [`MAX_REPEATS`] (default 1), in rounds over the whole study:
    /// each time reported is its least over the runs, each tenth's separately, since a fast
    /// strategy's single run moves with the machine's load and cache contention by more than
    /// what it measures.
    #[serde(default = "one_run")]
    pub repeats: usize,
}

/// The most runs [`SeriesSettings::repeats`] asks per point.
pub const MAX_REPEATS: usize = 10;

fn one_run() -> usize {
    1
}

/// What a series times on the packings its strategy forms.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SeriesKind {
    /// The deposition itself.
    #[default]
    Deposition,
    /// The whole-pile statics without friction ([`crate::statics::forces`] at μ = 0: contact
    /// detection and the deposition-order split) on the finished packing, formed untimed.
    Forces,
    /// μ*, the least friction at which the finished pile stands (`forces --least-friction`,
    /// contact detection included).
    LeastFriction,
}

impl SeriesKind {
    /// What a `process = true` series of this kind runs as processes, in order, as
    /// [`ProcessRun::command`] and a target's `command` name them: `pack`, then what is timed on
    /// the file it writes (each of those is its words followed by the file).
    pub fn process_commands(self) -> &'static [&'static str] {
        match self {
            SeriesKind::Deposition => &["pack", "analyze --json", "check"],
            SeriesKind::Forces => &["pack", "forces"],
            SeriesKind::LeastFriction => &["pack", "forces --least-friction"],
        }
    }

    /// The statics a series of this kind times, or `None` for the deposition.
    fn force_params(self) -> Option<crate::statics::ForceParams> {
        let least_friction = match self {
            SeriesKind::Deposition => return None,
            SeriesKind::Forces => false,
            SeriesKind::LeastFriction => true,
        };
        Some(crate::statics::ForceParams {
            least_friction,
            ..Default::default()
        })
    }
}

/// The `[scaling]` table.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScalingSettings {
    /// The pcg seed of every run (default 1), a TOML integer: at most 2⁶³ − 1.
    #[serde(default = "default_seed", deserialize_with = "toml_seed")]
    pub seed: u64,
    /// Box height H, mm (default 1e6, the largest a box may have: no disk is discarded, so a
    /// run of N deposits N disks).
    #[serde(default = "default_height")]
    pub height: Mm,
    /// The curves, in the order the report shows them.
    pub series: Vec<SeriesSettings>,
    /// Bounds on what the series measure, reported met or not (default none).
    #[serde(default)]
    pub targets: Vec<Target>,
}

fn default_seed() -> u64 {
    1
}

/// A seed as TOML has integers: 0 to 2⁶³ − 1 (the reader takes larger ones, which no other TOML
/// reader need).
fn toml_seed<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u64, D::Error> {
    struct Seed;
    impl serde::de::Visitor<'_> for Seed {
        type Value = u64;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "a seed within 0-{}", i64::MAX)
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<u64, E> {
            u64::try_from(v)
                .map_err(|_| E::custom(format!("must be a seed within 0-{}, got {v}", i64::MAX)))
        }
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<u64, E> {
            match i64::try_from(v) {
                Ok(_) => Ok(v),
                Err(_) => Err(E::custom(format!(
                    "must be a seed within 0-{} (a TOML integer is 64-bit signed), got {v}",
                    i64::MAX
                ))),
            }
        }
    }
    d.deserialize_u64(Seed)
}
fn default_height() -> Mm {
    1e6
}

/// A scaling scenario file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScalingScenario {
    /// Short name, used in file names.
    pub name: String,
    /// One line for the report's title.
    pub title: String,
    /// Markdown the report prints beside the figure: what the figures mean, what bounds a
    /// target not met (default none).
    #[serde(default)]
    pub notes: String,
    /// Where the report goes, relative to the scenario file's folder (default: the name).
    #[serde(default)]
    pub output: Option<PathBuf>,
    /// The `[scaling]` table.
    pub scaling: ScalingSettings,
    /// The folder of the scenario file (grading files and the output are relative to it).
    #[serde(skip)]
    pub base_dir: PathBuf,
}

/// The most disks a series may ask for (`pack --max-particles`'s limit).
pub(crate) const MAX_SCALING_COUNT: usize = 10_000_000;

/// The most bytes of a series' label.
pub(crate) const MAX_LABEL: usize = 100;

impl ScalingScenario {
    /// Whether scenario `text` is a scaling scenario (has a `[scaling]` table); false when it is
    /// not TOML, for the comparison's loader to report. Its values are read as the loader reads
    /// them, so a value out of range is the loader's to name.
    pub fn is_scaling_toml(text: &str) -> bool {
        toml::de::DeTable::parse(text).is_ok_and(|table| table.get_ref().contains_key("scaling"))
    }

    /// Reads and validates a scaling scenario.
    pub fn load(path: &Path) -> Result<ScalingScenario> {
        Self::from_toml(&crate::io::read_text(path)?, path)
    }

    /// Parses and validates scaling scenario `text` read from `path` (see
    /// [`crate::compare::scenario_base_dir`] for where its relative paths start).
    pub fn from_toml(text: &str, path: &Path) -> Result<ScalingScenario> {
        let mut scenario: ScalingScenario = parse_toml(text, path)?;
        scenario.base_dir = crate::compare::scenario_base_dir(path);
        scenario.validate(path)?;
        Ok(scenario)
    }

    /// The series' grading files (presets aside): inputs no report file may be.
    pub fn grading_files(&self) -> Vec<PathBuf> {
        self.scaling
            .series
            .iter()
            .filter(|s| !Grading::is_preset(&s.grading))
            .map(|s| self.base_dir.join(&s.grading))
            .collect()
    }

    fn validate(&self, path: &Path) -> Result<()> {
        let bad = |field: String, reason: String| Err(Error::file(path, field, reason));
        let s = &self.scaling;
        if let Some(reason) = length_problem(s.height, false) {
            return bad("scaling.height".into(), reason);
        }
        if s.series.is_empty() {
            return bad(
                "scaling.series".into(),
                "must name at least one series".into(),
            );
        }
        for (field, len) in [
            ("scaling.series", s.series.len()),
            ("scaling.targets", s.targets.len()),
        ] {
            if len > MAX_LIST {
                return bad(
                    field.into(),
                    format!("has {len} entries, at most {MAX_LIST}"),
                );
            }
        }
        for (i, series) in s.series.iter().enumerate() {
            let field = |name: &str| format!("scaling.series[{i}].{name}");
            if let Some(reason) = label_problem(&series.label, &s.series[..i]) {
                return bad(field("label"), reason);
            }
            if let Some(reason) = length_problem(series.width, false) {
                return bad(field("width"), reason);
            }
            if series.counts.len() > MAX_LIST {
                return bad(
                    field("counts"),
                    format!("has {} entries, at most {MAX_LIST}", series.counts.len()),
                );
            }
            if series.counts.is_empty()
                || series.counts.windows(2).any(|w| w[0] >= w[1])
                || series.counts[0] == 0
                || series.counts[series.counts.len() - 1] > MAX_SCALING_COUNT
            {
                return bad(
                    field("counts"),
                    format!("must be strictly ascending counts in 1..={MAX_SCALING_COUNT}"),
                );
            }
            if !(1..=MAX_REPEATS).contains(&series.repeats) {
                return bad(
                    field("repeats"),
                    format!("must be a count of runs in 1..={MAX_REPEATS}"),
                );
            }
            let grading = self
                .grading(series)
                .map_err(|e| Error::file(path, field("grading"), e.to_string()))?;
            // The box must hold a disk of every size the grading draws, across and upright.
            let largest = grading
                .classes
                .iter()
                .map(|c| c.diameter)
                .fold(0.0, f64::max);
            if series.width <= largest {
                return bad(
                    field("width"),
                    format!(
                        "must be wider than the largest disk of grading {} ({} mm), got {}",
                        series.grading,
                        num(largest),
                        num(series.width)
                    ),
                );
            }
            if s.height <= largest {
                return bad(
                    "scaling.height".into(),
                    format!(
                        "must be taller than the largest disk of {} (grading {}, {} mm), got {}",
                        field("grading"),
                        series.grading,
                        num(largest),
                        num(s.height)
                    ),
                );
            }
        }
        for (i, target) in s.targets.iter().enumerate() {
            if let Some((name, reason)) = target.problem(&s.series) {
                return bad(format!("scaling.targets[{i}].{name}"), reason);
            }
        }
        Ok(())
    }

    fn grading(&self, series: &SeriesSettings) -> Result<Grading> {
        if let Some(preset) = Grading::find_preset(&series.grading) {
            return Ok(preset);
        }
        let file = self.base_dir.join(&series.grading);
        Grading::from_preset_or_file(&file.to_string_lossy())
    }

    /// The report folder: `output`, or the name, beside the scenario file.
    pub fn output_dir(&self) -> PathBuf {
        self.base_dir.join(
            self.output
                .clone()
                .unwrap_or_else(|| self.name.clone().into()),
        )
    }

    fn box_spec(&self, series: &SeriesSettings) -> BoxSpec {
        BoxSpec {
            width: series.width,
            height: self.scaling.height,
            overfill: 10.0,
        }
    }
}

/// Why `label` cannot label a series after `earlier`, or `None` when it can: targets name a series
/// by its label, and the reports print it in their tables.
fn label_problem(label: &str, earlier: &[SeriesSettings]) -> Option<String> {
    if label.is_empty() || label.len() > MAX_LABEL {
        return Some(format!(
            "must be a label of 1-{MAX_LABEL} bytes, got {} bytes",
            label.len()
        ));
    }
    if label.chars().any(char::is_control) {
        return Some("must have no control characters (a newline, a tab)".into());
    }
    let twin = earlier.iter().position(|s| s.label == label)?;
    Some(format!(
        "{label:?} is already the label of scaling.series[{twin}]: a target names a series by its label"
    ))
}

/// One run of the study: N disks by one strategy, timed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScalingPoint {
    /// The N asked for, and the disks deposited (fewer only if the box filled).
    pub requested: usize,
    /// Disks deposited.
    pub particles: usize,
    /// CPU time of the deposition, s (draws included, no output written); of the statics for a
    /// statics series ([`SeriesKind`]).
    pub cpu_seconds: f64,
    /// Wall-clock time of the same work, s.
    pub wall_seconds: f64,
    /// CPU time per disk, µs: over the whole run, its first tenth of trials and its last.
    pub per_disk_us: f64,
    /// CPU time per disk over the first tenth of the trials, µs.
    pub first_tenth_us: f64,
    /// CPU time per disk over the last tenth of the trials, µs.
    pub last_tenth_us: f64,
    /// Disks recorded as unsettled.
    pub unsettled: usize,
    /// Deepest disk–disk overlap, mm.
    pub max_overlap: f64,
    /// Height of the packing's highest top, mm.
    pub pile_height: Mm,
    /// A statics series' verdict on the packing (what the timed solve found).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub statics: Option<String>,
}

impl ScalingPoint {
    /// Keeps the least of each time of this run and `other`, a run of the same packing.
    fn keep_least(&mut self, other: &ScalingPoint) {
        self.cpu_seconds = self.cpu_seconds.min(other.cpu_seconds);
        self.wall_seconds = self.wall_seconds.min(other.wall_seconds);
        self.per_disk_us = self.per_disk_us.min(other.per_disk_us);
        self.first_tenth_us = self.first_tenth_us.min(other.first_tenth_us);
        self.last_tenth_us = self.last_tenth_us.min(other.last_tenth_us);
    }

    /// The last tenth's cost per disk over the first tenth's.
    pub fn growth(&self) -> f64 {
        self.last_tenth_us / self.first_tenth_us
    }
}

/// One series' results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeriesResult {
    /// The series' settings, as the scenario gives them.
    pub settings: SeriesSettings,
    /// One point per N of the series' counts, ascending.
    pub points: Vec<ScalingPoint>,
}

impl SeriesResult {
    /// The point that deposited exactly `n` disks.
    pub fn at(&self, n: usize) -> Option<&ScalingPoint> {
        self.points.iter().find(|p| p.particles == n)
    }

    /// The point of the largest N that ran.
    pub fn largest(&self) -> Option<&ScalingPoint> {
        self.points.last()
    }
}

/// A command run as a process: its CPU time (user + system), wall time and peak memory.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProcessRun {
    /// The series it belongs to.
    pub series: String,
    /// One of its series' [`SeriesKind::process_commands`].
    pub command: String,
    /// The command line, as a user would type it (file names shortened).
    pub command_line: String,
    /// Disks in the packing the command makes or reads.
    pub particles: usize,
    /// User + system CPU time, s.
    pub cpu_seconds: f64,
    /// Wall-clock time, s.
    pub wall_seconds: f64,
    /// Peak resident memory, MB.
    pub peak_memory_mb: f64,
    /// The process's exit code; `None` when a signal ended it.
    pub exit_code: Option<i32>,
}

/// The scaling study's findings: report.json.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScalingReport {
    /// The format tag, [`SCALING_FORMAT`].
    pub format: &'static str,
    /// The program and version that wrote the report.
    pub generator: String,
    /// The scenario's short name.
    pub name: String,
    /// The scenario's title line.
    pub title: String,
    /// The scenario's notes (Markdown), trimmed.
    pub notes: String,
    /// The pcg seed of every run.
    pub seed: u64,
    /// Box height H of every run, mm.
    pub height: Mm,
    /// One-minute load average at the start and the end of the run (/proc/loadavg; `None`
    /// where unavailable): how shared the machine was.
    pub load_average: [Option<f64>; 2],
    /// Logical cores the machine offers.
    pub cores: usize,
    /// Every series' results, in the scenario's order.
    pub series: Vec<SeriesResult>,
    /// The process runs, series by series, each series' commands in order.
    pub processes: Vec<ProcessRun>,
    /// Wall-clock time of the whole study, s.
    pub total_wall_seconds: f64,
    /// The scenario's targets against this run's figures.
    pub targets: Vec<TargetCheck>,
    /// The targets drawn on the chart: label and time per disk, µs.
    #[serde(skip)]
    pub target_lines: Vec<(String, f64)>,
}

/// Runs the process runs through `run_command`, then every series in turn.
pub fn run_scaling(
    scenario: &ScalingScenario,
    run_command: RunCommand,
    progress: &Progress,
) -> Result<ScalingReport> {
    let start = Instant::now();
    let load_start = load_average();
    // The process runs first, while this process is small: a child's peak memory as `wait4`
    // reports it is at least this process's resident size when the child was spawned (the
    // child starts as a copy of it, or on its memory, before it executes grainpack).
    let mut processes = Vec::new();
    for s in scenario.scaling.series.iter().filter(|s| s.process) {
        let commands = s.kind.process_commands().len();
        progress.start(&format!("{} (process)", s.label), commands);
        processes.extend(process_runs(scenario, s, run_command, progress)?);
        progress.finish();
    }
    // A repeated series runs again in rounds over the whole study, not back to back: the
    // machine's slow phases (a neighbour's load) last longer than one point's runs.
    let gradings = scenario
        .scaling
        .series
        .iter()
        .map(|s| scenario.grading(s))
        .collect::<Result<Vec<_>>>()?;
    let mut series: Vec<SeriesResult> = Vec::new();
    let rounds = scenario.scaling.series.iter().map(|s| s.repeats).max();
    for round in 0..rounds.unwrap_or(0) {
        for (i, s) in scenario.scaling.series.iter().enumerate() {
            if s.repeats <= round {
                continue;
            }
            let phase = if s.repeats > 1 {
                format!("{} (run {} of {})", s.label, round + 1, s.repeats)
            } else {
                s.label.clone()
            };
            progress.start(&phase, s.counts.len());
            let mut points = Vec::new();
            for &n in &s.counts {
                points.push(measure(scenario, s, &gradings[i], n)?);
                progress.tick();
            }
            progress.finish();
            if round == 0 {
                // Every series runs in the first round, in order: series[i] is s's.
                series.push(SeriesResult {
                    settings: s.clone(),
                    points,
                });
            } else {
                for (kept, p) in series[i].points.iter_mut().zip(&points) {
                    kept.keep_least(p);
                }
            }
        }
    }
    let mut report = ScalingReport {
        format: SCALING_FORMAT,
        generator: crate::generator_string(),
        name: scenario.name.clone(),
        title: scenario.title.clone(),
        notes: scenario.notes.trim().to_string(),
        seed: scenario.scaling.seed,
        height: scenario.scaling.height,
        load_average: [load_start, load_average()],
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        series,
        processes,
        total_wall_seconds: start.elapsed().as_secs_f64(),
        targets: Vec::new(),
        target_lines: Vec::new(),
    };
    let targets = &scenario.scaling.targets;
    report.targets = targets.iter().map(|t| check(&report, t)).collect();
    report.target_lines = targets
        .iter()
        .filter_map(|t| t.chart_line(&scenario.scaling.series))
        .collect();
    Ok(report)
}

/// Times one run of `n` disks.
fn measure(
    scenario: &ScalingScenario,
    series: &SeriesSettings,
    grading: &Grading,
    n: usize,
) -> Result<ScalingPoint> {
    let box_spec = scenario.box_spec(series);
    let stop = StopRule {
        max_discards: 10,
        max_particles: Some(n),
    };
    let tenth = (n / 10).max(1);
    let mut strategy = series.strategy.build_default()?;
    // The CPU clock read as the trials after the first tenth and before the last begin.
    let marks = [tenth, n.saturating_sub(tenth)];
    let (mut trials, mut at_marks) = (0, Vec::with_capacity(2));
    let (wall, cpu) = (Instant::now(), thread_cpu_seconds());
    let packing = make_packing_with(
        &mut strategy,
        grading,
        Seed::Pcg(scenario.scaling.seed),
        &box_spec,
        &stop,
        &mut |_| {
            trials += 1;
            if marks.contains(&trials) && at_marks.len() < 2 {
                at_marks.push(thread_cpu_seconds());
            }
        },
    )?;
    let (cpu_end, wall_seconds) = (thread_cpu_seconds(), wall.elapsed().as_secs_f64());
    let (first, last) = match at_marks[..] {
        [a, b] => (a - cpu, cpu_end - b),
        _ => (cpu_end - cpu, cpu_end - cpu),
    };
    let last_count = trials.saturating_sub(marks[1]).max(1);
    let particles = packing.particles.len();
    let mut point = ScalingPoint {
        requested: n,
        particles,
        cpu_seconds: cpu_end - cpu,
        wall_seconds,
        per_disk_us: (cpu_end - cpu) * 1e6 / trials.max(1) as f64,
        first_tenth_us: first * 1e6 / tenth.min(trials).max(1) as f64,
        last_tenth_us: last * 1e6 / last_count as f64,
        unsettled: packing.unsettled.len(),
        max_overlap: check_geometry(&packing, 0.0).max_overlap,
        pile_height: packing
            .particles
            .iter()
            .map(|p| p.y + p.r)
            .fold(0.0, f64::max),
        statics: None,
    };
    if let Some(params) = series.kind.force_params() {
        // A statics series times one pass over the finished pile: no tenths to tell apart, so
        // both carry the pass's mean.
        let (wall, cpu) = (Instant::now(), thread_cpu_seconds());
        let forces = crate::statics::forces(&packing, &params)?;
        point.cpu_seconds = thread_cpu_seconds() - cpu;
        point.wall_seconds = wall.elapsed().as_secs_f64();
        point.per_disk_us = point.cpu_seconds * 1e6 / particles.max(1) as f64;
        point.first_tenth_us = point.per_disk_us;
        point.last_tenth_us = point.per_disk_us;
        point.statics = Some(forces.summary.verdict);
    }
    Ok(point)
}

/// `pack` of the series' largest N as a process, then `analyze --json` and `check` on its
/// file; the file is removed afterwards.
fn process_runs(
    scenario: &ScalingScenario,
    series: &SeriesSettings,
    run_command: RunCommand,
    progress: &Progress,
) -> Result<Vec<ProcessRun>> {
    let n = *series.counts.last().expect("validated: not empty");
    // Removed (with the packing in it) when the runs end, fail or are interrupted.
    let dir = crate::io::ScratchFolder::new("grainpack-scaling-")?;
    let file = dir.path().join("packing.json");
    let grading = if Grading::is_preset(&series.grading) {
        series.grading.clone()
    } else {
        scenario
            .base_dir
            .join(&series.grading)
            .to_string_lossy()
            .into_owned()
    };
    let (width, height, count, seed) = (
        series.width.to_string(),
        scenario.scaling.height.to_string(),
        n.to_string(),
        scenario.scaling.seed.to_string(),
    );
    let file_arg = file.to_string_lossy().into_owned();
    let mut pack: Vec<&str> = vec!["pack"];
    pack.extend_from_slice(&series.strategy.pack_flags());
    pack.extend_from_slice(&[
        "--grading",
        &grading,
        "--seed",
        &seed,
        "--width",
        &width,
        "--height",
        &height,
        "--max-particles",
        &count,
        "-o",
        &file_arg,
    ]);
    // A statics series times its own command on the file instead of analyze and check.
    let commands: Vec<(&str, Vec<&str>)> = series
        .kind
        .process_commands()
        .iter()
        .map(|&command| match command {
            "pack" => (command, pack.clone()),
            _ => (
                command,
                command.split(' ').chain([file_arg.as_str()]).collect(),
            ),
        })
        .collect();
    let mut runs = Vec::new();
    for (command, args) in commands {
        let run = run_command(&args)?;
        runs.push(ProcessRun {
            series: series.label.clone(),
            command: command.to_string(),
            command_line: format!("grainpack {}", args.join(" ")).replace(&file_arg, "p.json"),
            particles: n,
            cpu_seconds: run.cpu_seconds,
            wall_seconds: run.wall_seconds,
            peak_memory_mb: run.peak_memory_mb,
            exit_code: run.exit_code,
        });
        progress.tick();
    }
    Ok(runs)
}

/// What running one grainpack command as a process measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured {
    /// User + system CPU time, s.
    pub cpu_seconds: f64,
    /// Wall-clock time, s.
    pub wall_seconds: f64,
    /// Peak resident memory, MB.
    pub peak_memory_mb: f64,
    /// `None` when a signal ended it.
    pub exit_code: Option<i32>,
}

/// Runs `grainpack <args>` as a process, its output discarded, and measures it. The caller (the
/// binary) spawns it: library code starts no processes.
pub type RunCommand<'a> = &'a dyn Fn(&[&str]) -> Result<Measured>;

/// The calling thread's CPU time, s.
#[cfg(unix)]
pub(crate) fn thread_cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec; the clock id is a constant every unix has.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// Wall time where no thread CPU clock is available.
#[cfg(not(unix))]
pub(crate) fn thread_cpu_seconds() -> f64 {
    use std::sync::OnceLock;
    static START: OnceLock<Instant> = OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64()
}

/// The one-minute load average, where the system says.
fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

#[cfg(test)]
mod tests {
    use super::ScalingPoint;

    fn point(cpu: f64, first: f64, last: f64) -> ScalingPoint {
        ScalingPoint {
            requested: 10,
            particles: 10,
            cpu_seconds: cpu,
            wall_seconds: 2.0 * cpu,
            per_disk_us: cpu * 1e5,
            first_tenth_us: first,
            last_tenth_us: last,
            unsettled: 0,
            max_overlap: 0.0,
            pile_height: 50.0,
            statics: None,
        }
    }

    #[test]
    fn a_repeated_point_keeps_the_least_of_each_time_each_tenth_apart() {
        let mut p = point(3.0, 1.0, 9.0);
        p.keep_least(&point(2.0, 4.0, 5.0));
        p.keep_least(&point(4.0, 0.5, 7.0));
        assert_eq!(
            (p.cpu_seconds, p.wall_seconds, p.per_disk_us),
            (2.0, 4.0, 2.0e5)
        );
        assert_eq!((p.first_tenth_us, p.last_tenth_us), (0.5, 5.0));
        assert_eq!(p.growth(), 10.0);
    }
}
