//! The scaling study's targets: bounds a scenario sets on what its series measure
//! (`[scaling] targets = [...]`), checked against the run and reported met or not. The library
//! holds no targets of its own: a study without `targets` reports none.

use serde::{Deserialize, Serialize};

use super::scaling::{ProcessRun, ScalingPoint, ScalingReport, SeriesResult, SeriesSettings};
use crate::error::num;

/// What a target bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Quantity {
    /// CPU time, s: of the deposition, or of the process run `command`.
    CpuSeconds,
    /// CPU time per disk of the deposition, µs.
    PerDiskUs,
    /// Disks deposited per CPU second.
    DisksPerSecond,
    /// The last tenth's CPU time per disk over the first tenth's (flat cost in N: 1).
    Growth,
    /// Disks left unsettled.
    Unsettled,
    /// Deepest disk–disk overlap, mm.
    MaxOverlap,
    /// Peak resident memory of the process run `command`, MB.
    PeakMemoryMb,
}

impl Quantity {
    /// How the report names it.
    fn name(self) -> &'static str {
        match self {
            Quantity::CpuSeconds => "CPU time",
            Quantity::PerDiskUs => "CPU time per disk",
            Quantity::DisksPerSecond => "throughput",
            Quantity::Growth => "last 10 % of the disks against the first 10 %",
            Quantity::Unsettled => "unsettled disks",
            Quantity::MaxOverlap => "deepest overlap",
            Quantity::PeakMemoryMb => "peak memory",
        }
    }

    /// A value with its unit, as the report prints it.
    fn show(self, value: f64) -> String {
        match self {
            Quantity::CpuSeconds => format!("{value:.2} s"),
            Quantity::PerDiskUs => format!("{value:.2} µs"),
            Quantity::DisksPerSecond => format!("{value:.0} disks/s"),
            Quantity::Growth => format!("{value:.2}×"),
            Quantity::Unsettled => format!("{value}"),
            Quantity::MaxOverlap => format!("{value:.4} mm"),
            Quantity::PeakMemoryMb => format!("{value:.0} MB"),
        }
    }

    /// A bound with its unit: the value as given, not rounded (in exponent form when huge or
    /// tiny).
    fn show_bound(self, value: f64) -> String {
        let value = num(value);
        match self {
            Quantity::CpuSeconds => format!("{value} s"),
            Quantity::PerDiskUs => format!("{value} µs per disk"),
            Quantity::DisksPerSecond => format!("{value} disks/s"),
            Quantity::Growth => format!("{value}×"),
            Quantity::Unsettled => value,
            Quantity::MaxOverlap => format!("{value} mm"),
            Quantity::PeakMemoryMb => format!("{value} MB"),
        }
    }

    /// Whether a process run measures it (a deposition measures the others).
    fn of_process(self) -> bool {
        matches!(self, Quantity::CpuSeconds | Quantity::PeakMemoryMb)
    }

    fn of_point(self, p: &ScalingPoint) -> f64 {
        match self {
            Quantity::CpuSeconds => p.cpu_seconds,
            Quantity::PerDiskUs => p.per_disk_us,
            Quantity::DisksPerSecond => p.particles as f64 / p.cpu_seconds,
            Quantity::Growth => p.growth(),
            Quantity::Unsettled => p.unsettled as f64,
            Quantity::MaxOverlap => p.max_overlap,
            Quantity::PeakMemoryMb => unreachable!("validated: a process quantity"),
        }
    }

    /// The time per disk, µs, that bound `value` on N = `n` disks amounts to, for the chart's
    /// dashed lines; `None` for a quantity that is not a time.
    fn per_disk_us(self, value: f64, n: usize) -> Option<f64> {
        match self {
            Quantity::CpuSeconds => Some(value * 1e6 / n as f64),
            Quantity::PerDiskUs => Some(value),
            Quantity::DisksPerSecond => Some(1e6 / value),
            _ => None,
        }
    }
}

/// One target of a scaling scenario: a bound on a quantity one series measures at one N.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// The report's name for it (default: the series, N and quantity).
    #[serde(default)]
    pub what: Option<String>,
    /// The label of the series it bounds.
    pub series: String,
    /// The quantity bounded.
    pub quantity: Quantity,
    /// The N it bounds, one of the series' counts (default: the largest); a process run is at
    /// the largest.
    #[serde(default)]
    pub n: Option<usize>,
    /// Bound the process run `pack`, `analyze --json` or `check` of a series with
    /// `process = true` (`pack`, or `forces` or `forces --least-friction` of a statics series:
    /// [`super::scaling::SeriesKind::process_commands`]) instead of its deposition (default
    /// none: the deposition).
    #[serde(default)]
    pub command: Option<String>,
    /// Bound the ratio of the quantity to the same quantity of this series at the same N
    /// (default none: the quantity itself). Only `per-disk-us` and `disks-per-second`.
    #[serde(default)]
    pub against: Option<String>,
    /// The bound: exactly one of `at_most` and `at_least`.
    #[serde(default)]
    pub at_most: Option<f64>,
    /// The lower bound (see `at_most`).
    #[serde(default)]
    pub at_least: Option<f64>,
    /// Draw the bound on the chart as a dashed line of time per disk labelled `target A: <line>` (B, C, … for the next)
    /// (default none). Only a deposition's `cpu-seconds`, `per-disk-us` or `disks-per-second`
    /// without `against`.
    #[serde(default)]
    pub line: Option<String>,
}

/// The series labelled `label` (labels are unique: validated), or why a target cannot name it.
fn named<'a>(series: &'a [SeriesSettings], label: &str) -> Result<&'a SeriesSettings, String> {
    series
        .iter()
        .find(|s| s.label == label)
        .ok_or_else(|| format!("names no series: no series is labelled {label:?}"))
}

impl Target {
    /// Why this target cannot be checked against `series`, as `(field, reason)`; `None` when it
    /// can.
    pub(crate) fn problem(&self, series: &[SeriesSettings]) -> Option<(&'static str, String)> {
        let bounded = match named(series, &self.series) {
            Ok(s) => s,
            Err(reason) => return Some(("series", reason)),
        };
        let largest = *bounded.counts.last().expect("validated: not empty");
        let n = self.n.unwrap_or(largest);
        if !bounded.counts.contains(&n) {
            return Some((
                "n",
                format!(
                    "must be one of the series' counts {:?}, got {n}",
                    bounded.counts
                ),
            ));
        }
        match (self.at_most, self.at_least) {
            (Some(_), Some(_)) | (None, None) => {
                return Some(("at_most", "give exactly one of at_most and at_least".into()))
            }
            (Some(v), None) | (None, Some(v)) if !(v.is_finite() && v >= 0.0) => {
                let field = if self.at_most.is_some() {
                    "at_most"
                } else {
                    "at_least"
                };
                return Some((
                    field,
                    format!("must be a non-negative number, got {}", num(v)),
                ));
            }
            _ => {}
        }
        if let Some(command) = &self.command {
            let commands = bounded.kind.process_commands();
            if !commands.contains(&command.as_str()) {
                return Some((
                    "command",
                    format!(
                        "must be one of {commands:?}, the process runs of series {:?}, got {command:?}",
                        bounded.label
                    ),
                ));
            }
            if !bounded.process {
                return Some((
                    "command",
                    format!(
                        "series {:?} has no process runs (process = true)",
                        bounded.label
                    ),
                ));
            }
            if n != largest {
                return Some(("n", "a process run is at the series' largest N".into()));
            }
            if !self.quantity.of_process() {
                return Some((
                    "quantity",
                    "a process run measures only cpu-seconds and peak-memory-mb".into(),
                ));
            }
        } else if self.quantity == Quantity::PeakMemoryMb {
            return Some((
                "quantity",
                "peak-memory-mb is measured only for a process run (give command)".into(),
            ));
        }
        if let Some(against) = &self.against {
            let other = match named(series, against) {
                Ok(s) => s,
                Err(reason) => return Some(("against", reason)),
            };
            if !other.counts.contains(&n) {
                return Some((
                    "against",
                    format!("series {against:?} has no run of N = {n}"),
                ));
            }
            if self.command.is_some()
                || !matches!(
                    self.quantity,
                    Quantity::PerDiskUs | Quantity::DisksPerSecond
                )
            {
                return Some((
                    "against",
                    "compares only a deposition's per-disk-us or disks-per-second".into(),
                ));
            }
        }
        if self.line.is_some()
            && (self.command.is_some()
                || self.against.is_some()
                || self.quantity.per_disk_us(1.0, 1).is_none()
                || self.bound() == 0.0)
        {
            return Some((
                "line",
                "draws only a deposition's positive time: cpu-seconds, per-disk-us or \
                 disks-per-second without against"
                    .into(),
            ));
        }
        None
    }

    fn bound(&self) -> f64 {
        self.at_most
            .or(self.at_least)
            .expect("validated: one bound")
    }

    /// The chart's dashed line: its label and its time per disk, µs.
    pub(crate) fn chart_line(&self, series: &[SeriesSettings]) -> Option<(String, f64)> {
        let label = self.line.as_ref()?;
        let bounded = named(series, &self.series).ok()?;
        let n = self.n.or(bounded.counts.last().copied())?;
        let us = self.quantity.per_disk_us(self.bound(), n)?;
        Some((label.clone(), us))
    }
}

/// One target with what the study measured for it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetCheck {
    /// The target's name: `what`, or the series, N and quantity.
    pub what: String,
    /// The bound as the report prints it, e.g. `at most 2 µs per disk`.
    pub target: String,
    /// The value measured, as the report prints it.
    pub measured: String,
    /// Whether the study ran the target's point and the value is within the bound.
    pub met: bool,
}

fn series_result<'a>(report: &'a ScalingReport, label: &str) -> &'a SeriesResult {
    report
        .series
        .iter()
        .find(|s| s.settings.label == label)
        .expect("validated: the target names a series")
}

fn point(series: &SeriesResult, n: usize) -> &ScalingPoint {
    series
        .points
        .iter()
        .find(|p| p.requested == n)
        .expect("validated: n is one of the series' counts")
}

fn process<'a>(report: &'a ScalingReport, series: &str, command: &str) -> &'a ProcessRun {
    report
        .processes
        .iter()
        .find(|p| p.series == series && p.command == command)
        .expect("validated: the series has process runs")
}

/// Checks `target` (validated against the report's series) against the report's figures.
pub fn check(report: &ScalingReport, target: &Target) -> TargetCheck {
    let bounded = series_result(report, &target.series);
    let n = target
        .n
        .unwrap_or(*bounded.settings.counts.last().expect("validated"));
    let q = target.quantity;
    let (value, measured, ran) = match (&target.command, &target.against) {
        (Some(command), _) => {
            let run = process(report, &target.series, command);
            let value = match q {
                Quantity::PeakMemoryMb => run.peak_memory_mb,
                _ => run.cpu_seconds,
            };
            // `forces` exits 1 on a pile that cannot stand: its verdict, not a failed run.
            let verdict = command.starts_with("forces") && run.exit_code == Some(1);
            let exit = match run.exit_code {
                Some(0) => String::new(),
                Some(1) if verdict => " (exit 1: the verdict, cannot stand)".to_string(),
                Some(code) => format!(" (exit {code})"),
                None => " (ended by a signal)".to_string(),
            };
            (
                value,
                format!("{}{exit}", q.show(value)),
                run.exit_code == Some(0) || verdict,
            )
        }
        (None, Some(against)) => {
            let (this, other) = (
                q.of_point(point(bounded, n)),
                q.of_point(point(series_result(report, against), n)),
            );
            let ratio = this / other;
            (
                ratio,
                format!("{ratio:.2}× ({} against {})", q.show(this), q.show(other)),
                true,
            )
        }
        (None, None) => {
            let p = point(bounded, n);
            let value = q.of_point(p);
            let detail = match q {
                Quantity::Growth => format!(
                    " ({:.2} against {:.2} µs per disk)",
                    p.last_tenth_us, p.first_tenth_us
                ),
                _ => String::new(),
            };
            (value, format!("{}{detail}", q.show(value)), true)
        }
    };
    let (met, bound) = match (target.at_most, target.at_least) {
        (Some(most), _) => (
            value <= most,
            format!("at most {}", show_bound(target, most)),
        ),
        (None, Some(least)) => (
            value >= least,
            format!("at least {}", show_bound(target, least)),
        ),
        (None, None) => unreachable!("validated: one bound"),
    };
    let source = match &target.command {
        Some(command) => format!("`{command}`"),
        None => String::new(),
    };
    let what = target.what.clone().unwrap_or_else(|| {
        let of = if source.is_empty() {
            String::new()
        } else {
            format!(" of {source}")
        };
        format!("{}, N = {n}: {}{of}", target.series, q.name())
    });
    TargetCheck {
        what,
        target: bound,
        measured,
        met: met && ran,
    }
}

fn show_bound(target: &Target, value: f64) -> String {
    match &target.against {
        Some(against) => format!("{}× {against}'s", num(value)),
        None => target.quantity.show_bound(value),
    }
}
