//! The comparison harness: every strategy on identical particle draws, and what their
//! differences mean. `grainpack compare` is a thin shell over [`run_scenario`] and the writers
//! in [`crate::report`].
//!
//! The report answers "how far can the paper's fast kinematic method be trusted, against
//! physics?" in six parts: the ensemble per grading and strategy ([`ensemble`]); the accuracy of
//! each method against the exact `rolling` rests on identical piles ([`agreement`]); figures; speed against accuracy ([`sweep`]);
//! where methods fail ([`failures`]); and the boundary effect the paper asks about
//! ([`boundary`]). With a `friction` list, friction is an axis too ([`friction`]): when does the
//! moving pile reproduce the paper's fixed pile?
//!
//! Everything in [`ComparisonReport`] is deterministic whatever the thread count; wall-clock
//! times are kept apart in [`Timings`].
//!
//! ## References
//! Konishi (1971) §4–5 (the packings, their grading, void ratio and contact angles; the lid of
//! Fig. 14; the open questions of boundary effect and particle numbers).

pub mod agreement;
pub mod boundary;
pub mod ensemble;
pub mod failures;
pub mod friction;
mod progress;
pub mod scaling;
pub mod scaling_targets;
pub mod scenario;
pub mod statics;
pub mod stats;
pub mod sweep;

pub use progress::{PhaseDisplay, PhaseTiming, Progress, ProgressMode};
pub use scenario::{scenario_base_dir, Scenario, BUILT_IN_OUTPUT, DEFAULT_SCENARIO};

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::deposition::{EnvelopeParams, StrategyKind};
use crate::error::Result;
use crate::packing::BoxSpec;
use crate::rng::RngKind;
use agreement::{replay_classified, AgreementSummary, ReplayedDisk};
use boundary::BoundaryStudy;
use ensemble::{Ensemble, RunRecord};
use failures::FailureModes;
use statics::StaticsSection;
use stats::{AxialMean, Summary};
use sweep::SweepPoint;

/// The `format` of report.json.
pub const REPORT_FORMAT: &str = "grainpack-comparison/1";

/// The particle counts the paper reports for its gradings (§4).
pub(crate) fn paper_particle_range(grading: &str) -> Option<&'static str> {
    match grading {
        "A" => Some("28–37"),
        "B" => Some("32–43"),
        "C" => Some("about 60"),
        _ => None,
    }
}

/// What the scenario was.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenarioSummary {
    /// The scenario's short name.
    pub name: String,
    /// The report's title line.
    pub title: String,
    /// The box of every ensemble packing.
    #[serde(rename = "box")]
    pub box_spec: BoxSpec,
    /// Grading labels (presets say they are reconstructions).
    pub gradings: Vec<String>,
    /// The first and last pcg seed of the ensemble.
    pub seeds: [u64; 2],
    /// The generator of the draws.
    pub rng: RngKind,
    /// The ensemble's strategies, in the report's order.
    pub strategies: Vec<StrategyKind>,
    /// Strategies run on only the first N seeds.
    pub strategy_seeds: std::collections::BTreeMap<StrategyKind, usize>,
    /// The stop rule: a packing ends once this many disks have been discarded.
    pub max_discards: usize,
    /// The grading and first and last seed of the rolling piles the speed sweep (part 4)
    /// replays: fewer than part 2's, which is why their rows differ.
    pub sweep_piles: Option<(String, [u64; 2])>,
}

/// One grading × strategy line of the ensemble table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnsembleRow {
    /// Grading label, as in the scenario.
    pub grading: String,
    /// The strategy that made the packings.
    pub strategy: StrategyKind,
    /// The particle counts the paper reports for this grading (§4); `None` for a grading not in
    /// the paper.
    pub paper_particles: Option<&'static str>,
    /// Particles per packing.
    pub particles: Summary,
    /// Void ratio e of the window [0, B] × [0, H], per packing.
    pub void_ratio: Summary,
    /// Coordination number (2 × disk–disk contacts / particles), per packing.
    pub coordination_number: Summary,
    /// Fabric anisotropy a, per packing.
    pub anisotropy: Summary,
    /// Over the packings that have a principal direction.
    pub principal_direction_deg: Option<AxialMean>,
    /// The deepest disk–disk overlap of any packing, mm.
    pub max_overlap: f64,
    /// Disks that did not come to rest, over all packings (rigid-body strategies).
    pub unsettled: usize,
    /// Disks that moved under `check --physics`, over all packings; `None` when not run.
    pub unstable: Option<usize>,
    /// Disks their predecessors cannot hold up (the lid); `None` for a moving pile.
    pub unsupported: Option<usize>,
    /// The contact tolerance of the analysis, mm (the method's default, from the first packing).
    pub contact_tolerance: f64,
}

/// One method's one-step error against the rolling rests.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AgreementRow {
    /// The method replaying the rolling packings (`envelope` or `rapier-fixed`).
    pub method: StrategyKind,
    /// A grading name, or `all`.
    pub grading: String,
    /// The disks' one-step errors and their classes.
    pub summary: AgreementSummary,
}

/// Report part 2: accuracy against the rolling rests.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AgreementSection {
    /// One row per method and grading, each method's rows followed by its `all` row.
    pub rows: Vec<AgreementRow>,
    /// The worst errors of each method, worst first within each (the gallery).
    pub worst: Vec<ReplayedDisk>,
}

/// Everything deterministic a comparison found: `report.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComparisonReport {
    /// The format tag, [`REPORT_FORMAT`].
    pub format: &'static str,
    /// The program and version that wrote the report.
    pub generator: String,
    /// What the scenario was.
    pub scenario: ScenarioSummary,
    /// One row per grading × strategy, in the scenario's order.
    pub ensemble: Vec<EnsembleRow>,
    /// Every packing of the ensemble, in (grading, seed, strategy) order.
    pub runs: Vec<RunRecord>,
    /// Report part 2, accuracy against the rolling rests; `None` when not run.
    pub agreement: Option<AgreementSection>,
    /// Report part 4, speed against accuracy, one point per setting; `None` when not run.
    pub sweep: Option<Vec<SweepPoint>>,
    /// Report part 5, where methods fail; `None` when not run.
    pub failures: Option<FailureModes>,
    /// Report part 6, the boundary effect; `None` when not run.
    pub boundary: Option<BoundaryStudy>,
    /// Part 7, whole-pile statics; absent unless the scenario has a `[statics]` table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub statics: Option<StaticsSection>,
    /// The friction axis ([`friction`]); `None` when the scenario lists no friction.
    pub friction: Option<friction::FrictionStudy>,
}

impl ComparisonReport {
    /// The scenario's grading names (presets or file names), in the scenario's order.
    pub(crate) fn grading_names(&self) -> Vec<&str> {
        let mut names: Vec<&str> = Vec::new();
        for row in &self.ensemble {
            if !names.contains(&row.grading.as_str()) {
                names.push(&row.grading);
            }
        }
        names
    }
}

/// Wall-clock time of one packing.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunTiming {
    /// Grading label.
    pub grading: String,
    /// The pcg seed of the draws.
    pub seed: u64,
    /// The strategy that made it.
    pub strategy: StrategyKind,
    /// Wall-clock time to make the packing, s.
    pub seconds: f64,
    /// That time per particle, s.
    pub seconds_per_disk: f64,
}

/// Mean time per packing and per disk of one strategy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StrategyTiming {
    /// The strategy.
    pub strategy: StrategyKind,
    /// Mean wall-clock time per packing, s.
    pub seconds_per_packing: f64,
    /// Total time over total particles, s per disk.
    pub seconds_per_disk: f64,
}

/// Machine-dependent figures: `timings.json` and `timings.md`, beside the report but apart from
/// it, so that a regenerated report differs from the committed one only where results do.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Timings {
    /// The machine that measured them: its CPU and core count ("AMD EPYC, 2 cores").
    pub machine: String,
    /// rayon's thread count.
    pub threads: usize,
    /// Wall-clock time of the whole run, s.
    pub total_seconds: f64,
    /// Per strategy, in the scenario's order.
    pub strategies: Vec<StrategyTiming>,
    /// Per ensemble packing, in the report's order.
    pub runs: Vec<RunTiming>,
    /// Per sweep point, in the report's sweep order.
    pub sweep_seconds_per_disk: Vec<f64>,
    /// Each phase of the run (ensemble, replays, sweeps, failures, boundary), in order.
    pub phases: Vec<PhaseTiming>,
    /// The scenario's budget per phase, s (`budget_seconds`).
    pub budget_seconds: std::collections::BTreeMap<String, f64>,
}

/// The CPU's model name (Linux's /proc/cpuinfo; "unknown CPU" elsewhere) and the cores the
/// process may use: times mean nothing without the machine they were measured on.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, name)| name.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!(
        "{cpu}, {cores} {}",
        if cores == 1 { "core" } else { "cores" }
    )
}

/// A finished comparison: the report, its timings, and what the figures are drawn from.
pub struct Comparison {
    /// Everything deterministic: `report.json`.
    pub report: ComparisonReport,
    /// The wall-clock times: `timings.json`.
    pub timings: Timings,
    /// The ensemble's packings, which the figures draw.
    pub ensemble: Ensemble,
}

fn ensemble_rows(scenario: &Scenario, ensemble: &Ensemble) -> Vec<EnsembleRow> {
    let mut rows = Vec::new();
    for g in &scenario.gradings {
        for &strategy in &scenario.strategies {
            let rs: Vec<&RunRecord> = ensemble
                .records
                .iter()
                .filter(|r| &r.grading == g && r.strategy == strategy)
                .collect();
            let summary = |f: &dyn Fn(&RunRecord) -> f64| {
                Summary::of(&rs.iter().map(|r| f(r)).collect::<Vec<_>>()).expect("seeds ≥ 1")
            };
            let directions: Vec<f64> = rs
                .iter()
                .filter_map(|r| r.principal_direction_deg)
                .collect();
            rows.push(EnsembleRow {
                grading: g.clone(),
                strategy,
                paper_particles: paper_particle_range(g),
                particles: summary(&|r| r.particles as f64),
                void_ratio: summary(&|r| r.void_ratio),
                coordination_number: summary(&|r| r.coordination_number),
                anisotropy: summary(&|r| r.anisotropy),
                principal_direction_deg: AxialMean::of(&directions),
                max_overlap: rs.iter().map(|r| r.max_overlap).fold(0.0, f64::max),
                unsettled: rs.iter().map(|r| r.unsettled).sum(),
                unstable: rs.iter().map(|r| r.unstable.as_ref().map(Vec::len)).sum(),
                unsupported: rs
                    .iter()
                    .map(|r| r.unsupported.as_ref().map(Vec::len))
                    .sum(),
                contact_tolerance: rs.first().map_or(0.0, |r| r.contact_tolerance),
            });
        }
    }
    rows
}

/// The methods measured against `rolling`, those of the scenario, in this order.
const MEASURED: [StrategyKind; 2] = [StrategyKind::Envelope, StrategyKind::RapierFixed];

/// Every measured method replaying every rolling packing of the ensemble, one disk at a time.
fn run_agreement(
    scenario: &Scenario,
    ensemble: &Ensemble,
    progress: &Progress,
) -> Result<AgreementSection> {
    let methods: Vec<StrategyKind> = MEASURED
        .into_iter()
        .filter(|m| scenario.strategies.contains(m))
        .collect();
    // The seeds every compared strategy ran on.
    let seeds = std::iter::once(StrategyKind::Rolling)
        .chain(methods.iter().copied())
        .map(|s| scenario.seed_count(s))
        .min()
        .unwrap_or(0);
    let tasks: Vec<(usize, u64)> = (0..scenario.gradings.len())
        .flat_map(|g| scenario.seeds.seeds().take(seeds).map(move |s| (g, s)))
        .collect();
    progress.start("replays", tasks.len());
    let envelope_dx = EnvelopeParams::default().dx;
    let results: Vec<Vec<ReplayedDisk>> = tasks
        .par_iter()
        .map(|&(g, seed)| {
            let rolling = ensemble
                .packing(&scenario.gradings[g], seed, StrategyKind::Rolling)
                .expect("the ensemble has rolling");
            let mut disks = Vec::new();
            for &method in &methods {
                let mut strategy = method.build_default()?;
                let fixed = strategy
                    .fixed_pile()
                    .expect("the measured methods have fixed piles");
                disks.extend(replay_classified(
                    fixed,
                    method,
                    rolling,
                    true,
                    envelope_dx,
                    g,
                    seed,
                )?);
            }
            progress.tick();
            Ok(disks)
        })
        .collect::<Result<_>>()?;
    progress.finish();
    let all: Vec<ReplayedDisk> = results.into_iter().flatten().collect();
    let mut rows = Vec::new();
    let mut worst = Vec::new();
    for &method in &methods {
        let of: Vec<ReplayedDisk> = all.iter().filter(|d| d.method == method).copied().collect();
        for (g, name) in scenario.gradings.iter().enumerate() {
            let disks: Vec<ReplayedDisk> = of
                .iter()
                .filter(|d| d.grading_index == g)
                .copied()
                .collect();
            rows.push(AgreementRow {
                method,
                grading: name.clone(),
                summary: AgreementSummary::of(&disks),
            });
        }
        rows.push(AgreementRow {
            method,
            grading: "all".into(),
            summary: AgreementSummary::of(&of),
        });
        // The gallery shares its panels between the methods.
        let mut mine = of;
        mine.sort_by(|a, b| b.distance.total_cmp(&a.distance));
        mine.truncate(scenario.agreement.gallery.div_ceil(methods.len().max(1)));
        worst.extend(mine.into_iter().filter(|d| d.class.is_some()));
    }
    Ok(AgreementSection { rows, worst })
}

/// Runs a scenario: the ensemble, then each enabled study. Deterministic whatever rayon's thread
/// count, apart from [`Timings`].
pub fn run_scenario(scenario: &Scenario, progress: &Progress) -> Result<Comparison> {
    let start = Instant::now();
    let earlier_phases = progress.phases().len();
    let ensemble = ensemble::run_ensemble(scenario, progress)?;
    let has = |s| scenario.strategies.contains(&s);
    let agreement = if scenario.agreement.enabled
        && has(StrategyKind::Rolling)
        && MEASURED.iter().any(|&m| has(m))
    {
        Some(run_agreement(scenario, &ensemble, progress)?)
    } else {
        None
    };
    let sweep = scenario
        .sweep
        .enabled
        .then(|| sweep::run_sweep(scenario, progress))
        .transpose()?;
    let failures = scenario
        .failures
        .enabled
        .then(|| failures::run_failures(scenario, &ensemble, progress))
        .transpose()?;
    let boundary = scenario
        .boundary
        .enabled
        .then(|| boundary::run_boundary(scenario, progress))
        .transpose()?;
    let statics = scenario
        .statics
        .enabled
        .then(|| statics::run_statics(scenario, &ensemble, progress))
        .transpose()?;
    let friction = (!scenario.friction.is_empty())
        .then(|| friction::run_friction(scenario, progress))
        .transpose()?;

    let runs: Vec<RunTiming> = ensemble
        .records
        .iter()
        .zip(&ensemble.seconds)
        .map(|(r, &seconds)| RunTiming {
            grading: r.grading.clone(),
            seed: r.seed,
            strategy: r.strategy,
            seconds,
            seconds_per_disk: seconds / r.particles.max(1) as f64,
        })
        .collect();
    let strategies = scenario
        .strategies
        .iter()
        .map(|&strategy| {
            let of: Vec<&RunTiming> = runs.iter().filter(|t| t.strategy == strategy).collect();
            let seconds: f64 = of.iter().map(|t| t.seconds).sum();
            let disks: usize = ensemble
                .records
                .iter()
                .filter(|r| r.strategy == strategy)
                .map(|r| r.particles)
                .sum();
            StrategyTiming {
                strategy,
                seconds_per_packing: seconds / of.len().max(1) as f64,
                seconds_per_disk: seconds / disks.max(1) as f64,
            }
        })
        .collect();
    let report = ComparisonReport {
        format: REPORT_FORMAT,
        generator: crate::generator_string(),
        scenario: ScenarioSummary {
            name: scenario.name.clone(),
            title: scenario.title.clone(),
            box_spec: scenario.box_spec,
            gradings: scenario
                .gradings
                .iter()
                .map(|g| scenario.grading(g).map(|g| g.label()))
                .collect::<Result<_>>()?,
            seeds: [
                scenario.seeds.first,
                scenario.seeds.first + scenario.seeds.count as u64 - 1,
            ],
            rng: scenario.rng,
            strategies: scenario.strategies.clone(),
            strategy_seeds: scenario.strategy_seeds.clone(),
            max_discards: scenario.max_discards,
            sweep_piles: scenario.sweep.enabled.then(|| {
                let s = &scenario.sweep.seeds;
                (
                    scenario.sweep.grading.clone(),
                    [s.first, s.first + s.count as u64 - 1],
                )
            }),
        },
        ensemble: ensemble_rows(scenario, &ensemble),
        runs: ensemble.records.clone(),
        agreement,
        sweep: sweep.as_ref().map(|s| s.points.clone()),
        failures,
        boundary,
        statics,
        friction,
    };
    let timings = Timings {
        machine: machine(),
        threads: rayon::current_num_threads(),
        total_seconds: start.elapsed().as_secs_f64(),
        strategies,
        runs,
        sweep_seconds_per_disk: sweep.map(|s| s.seconds_per_disk).unwrap_or_default(),
        phases: progress.phases().split_off(earlier_phases),
        budget_seconds: scenario.budget_seconds.clone(),
    };
    Ok(Comparison {
        report,
        timings,
        ensemble,
    })
}
