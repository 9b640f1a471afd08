//! Friction as an axis of the comparison (report part "Friction: when does the fixed pile
//! hold?"): the paper's assumption 1 says deposited disks never move; the moving pile
//! (`rapier-dynamic`) is the only strategy that tests it, and frictionless no loose packing
//! stands. So the moving pile and rapier's fixed pile run at each friction coefficient μ of the
//! scenario's `friction` list, on identical draws (one grading, a few seeds), beside the
//! frictionless fixed piles (`envelope`, `rolling`), which do not depend on μ.
//!
//! Per packing: void ratio, coordination and anisotropy (as the ensemble measures them), how
//! far each disk moved after it first came to rest (zero on a fixed pile), and μ*, the least
//! friction at which the finished pile can stand as a whole ([`crate::statics`]).
//!
//! The moving pile reproduces a fixed pile at μ when their mean void ratios differ by less than
//! the larger of their seed-to-seed standard deviations; [`FrictionStudy::thresholds`] gives, per
//! fixed pile, the least μ of the list from which on it does at every larger μ too.
//!
//! ## References
//! Konishi (1971) §2.2 (assumption 1: deposited disks fixed; assumption 2: no friction).
//! I. Bratberg, F. Radjai, A. Hansen (2002), *Dynamic rearrangements and packing regimes in
//! randomly deposited two-dimensional granular beds*, Phys. Rev. E 66, 031303
//! (arXiv:cond-mat/0207695): a pile built by a geometric deposition rule is generically
//! unstable and rearranges when simulated dynamically, so dynamic deposition gives a higher
//! solid fraction (a lower void ratio) than the geometric rule with the same critical angle
//! (their critical angle is a rolling friction; rapier's μ is sliding friction with free
//! rolling).

use crate::parameter::Parameter;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::ensemble::{make_packing_with, record_of};
use super::progress::Progress;
use super::scenario::{Scenario, SeedRange, SolverSetting, MAX_LIST};
use super::stats::{quantile, sorted, Summary};
use crate::deposition::{StrategyKind, Trial};
use crate::error::{num, Error, Result};
use crate::packing::Packing;
use crate::rng::Seed;
use crate::statics::ForceParams;
use crate::Mm;

/// The largest friction coefficient a scenario or `--friction` may ask for: a contact at
/// μ = 1000 holds any load a pile of disks puts on it, as a larger μ would.
pub(crate) const MAX_FRICTION: f64 = 1000.0;

/// The fixed piles the moving pile is compared with, in the report's order; rapier-fixed runs
/// at each μ, the others are frictionless by construction.
pub const FIXED_PILES: [StrategyKind; 3] = [
    StrategyKind::Envelope,
    StrategyKind::RapierFixed,
    StrategyKind::Rolling,
];

/// The friction axis's settings beside the scenario's `friction` list (`[friction_axis]`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FrictionSettings {
    /// Grading (default "B").
    pub grading: String,
    /// Seeds; at least 2, for the seed-to-seed scatter (default 1–3).
    pub seeds: SeedRange,
    /// The time step and contact stiffness of the rapier runs (default: the strategies' own,
    /// 1/480 s and 960 Hz).
    pub solver: Option<SolverSetting>,
}

impl Default for FrictionSettings {
    fn default() -> Self {
        FrictionSettings {
            grading: "B".into(),
            seeds: SeedRange { first: 1, count: 3 },
            solver: None,
        }
    }
}

/// Checks a list of friction coefficients (the scenario's `friction`, `compare --friction`): at
/// most [`MAX_LIST`] values, each a number within 0–[`MAX_FRICTION`], ascending (a value listed
/// twice would run twice). On failure: the index of the bad value (`None`: the list) and why.
pub(crate) fn check_frictions(values: &[f64]) -> std::result::Result<(), (Option<usize>, String)> {
    if values.len() > MAX_LIST {
        return Err((
            None,
            format!("has {} values, at most {MAX_LIST}", values.len()),
        ));
    }
    for (i, &mu) in values.iter().enumerate() {
        if !(mu.is_finite() && (0.0..=MAX_FRICTION).contains(&mu)) {
            return Err((
                Some(i),
                format!(
                    "must be a friction coefficient within 0-{}, got {}",
                    num(MAX_FRICTION),
                    num(mu)
                ),
            ));
        }
        if i > 0 && mu <= values[i - 1] {
            return Err((
                Some(i),
                format!(
                    "must be above the value before it ({}): the list is ascending",
                    num(values[i - 1])
                ),
            ));
        }
    }
    Ok(())
}

/// One packing of the friction axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrictionRun {
    /// The strategy that made the packing.
    pub strategy: StrategyKind,
    /// μ of the rapier runs; `None` for the frictionless fixed piles.
    pub friction: Option<f64>,
    /// The pcg seed of the draws.
    pub seed: u64,
    /// Particles deposited.
    pub particles: usize,
    /// Void ratio e of the window [0, B] × [0, H].
    pub void_ratio: f64,
    /// Coordination number: 2 × disk–disk contacts / particles.
    pub coordination_number: f64,
    /// Fabric anisotropy a.
    pub anisotropy: f64,
    /// Deepest disk–disk overlap, mm.
    pub max_overlap: f64,
    /// Disks that did not come to rest.
    pub unsettled: usize,
    /// Each disk's distance from where it first came to rest to where the run left it, mm
    /// (summarised in the rows; not in report.json).
    #[serde(skip)]
    pub displacements: Vec<Mm>,
    /// μ* of the finished pile; `None` when it cannot stand at any μ up to the search's limit,
    /// or when the search was undecided.
    pub least_friction: Option<f64>,
    /// The search stopped undecided: the pile stands at the very edge of admissibility, as a
    /// frictionless moving pile in equilibrium does at μ = 0.
    pub least_friction_undecided: bool,
}

/// One strategy at one μ over the seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrictionRow {
    /// The strategy that made the packings.
    pub strategy: StrategyKind,
    /// `None` for the frictionless fixed piles (envelope, rolling).
    pub friction: Option<f64>,
    /// Particles per packing.
    pub particles: Summary,
    /// Void ratio e of the window [0, B] × [0, H], per packing.
    pub void_ratio: Summary,
    /// Coordination number, per packing.
    pub coordination_number: Summary,
    /// Fabric anisotropy a, per packing.
    pub anisotropy: Summary,
    /// Mean over every disk of every seed of its displacement after first rest, mm.
    pub displacement_mean: Mm,
    /// The 95th percentile of those displacements, mm.
    pub displacement_p95: Mm,
    /// The largest of those displacements, mm.
    pub displacement_max: Mm,
    /// μ* over the packings that have one.
    pub least_friction: Option<Summary>,
    /// Packings that cannot stand at any μ the search tries.
    pub least_friction_missing: usize,
    /// Packings whose search stopped undecided.
    pub least_friction_undecided: usize,
    /// The deepest disk–disk overlap of any packing, mm.
    pub max_overlap: f64,
    /// Disks that did not come to rest, over all packings.
    pub unsettled: usize,
}

/// The friction axis: every row, and per fixed pile the least μ from which on the moving pile
/// reproduces it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrictionStudy {
    /// The axis's grading label.
    pub grading: String,
    /// The first and last pcg seed.
    pub seeds: [u64; 2],
    /// The rapier runs' time step and contact stiffness, when not the strategies' defaults.
    pub solver: Option<String>,
    /// The friction coefficients μ of the axis, ascending.
    pub frictions: Vec<f64>,
    /// The frictionless fixed piles, then rapier-fixed and rapier-dynamic at each μ.
    pub rows: Vec<FrictionRow>,
    /// (fixed pile, least μ): `None` when the moving pile does not reproduce it at the largest μ.
    pub thresholds: Vec<(StrategyKind, Option<f64>)>,
    /// The moving pile's void ratio less each fixed pile's, seed by seed on identical draws, at
    /// each μ: the draws' own scatter (how many large disks, where they fell) drops out.
    pub paired: Vec<PairedDifference>,
    /// Every packing, in the rows' order of strategy and μ, then by seed.
    pub runs: Vec<FrictionRun>,
}

/// The moving pile's void ratio less a fixed pile's on the same draws, over the seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairedDifference {
    /// The fixed pile compared with the moving pile.
    pub fixed: StrategyKind,
    /// μ of the moving pile (and of rapier-fixed when that is the fixed pile).
    pub friction: f64,
    /// Moving pile's void ratio less the fixed pile's, over the seeds paired by draws.
    pub difference: Summary,
}

impl PairedDifference {
    /// -1 when the moving pile is denser (the 95 % CI of the difference below 0), 1 when looser,
    /// 0 when the CI holds 0.
    pub(crate) fn sign(&self) -> i32 {
        let (m, h) = (self.difference.mean, self.difference.ci95.unwrap_or(0.0));
        if m + h < 0.0 {
            -1
        } else if m - h > 0.0 {
            1
        } else {
            0
        }
    }
}

impl FrictionStudy {
    /// The row of `strategy` at `friction` (`None`: a frictionless fixed pile).
    pub fn row(&self, strategy: StrategyKind, friction: Option<f64>) -> Option<&FrictionRow> {
        self.rows
            .iter()
            .find(|r| r.strategy == strategy && r.friction == friction)
    }

    /// The farthest any disk of a fixed pile moved after it first came to rest, mm: 0 when
    /// assumption 1 holds, as it should on every fixed pile.
    pub(crate) fn fixed_piles_moved(&self) -> Mm {
        self.rows
            .iter()
            .filter(|r| r.strategy != StrategyKind::RapierDynamic)
            .map(|r| r.displacement_max)
            .fold(0.0, f64::max)
    }

    /// The row `strategy` is compared with at `mu`: rapier-fixed's at μ, the others' only row.
    pub(crate) fn fixed_row(&self, strategy: StrategyKind, mu: f64) -> Option<&FrictionRow> {
        let at = (strategy == StrategyKind::RapierFixed).then_some(mu);
        self.row(strategy, at)
    }
}

/// Whether two rows' mean void ratios differ by less than the larger seed-to-seed sd.
pub(crate) fn within_scatter(a: &FrictionRow, b: &FrictionRow) -> bool {
    (a.void_ratio.mean - b.void_ratio.mean).abs() < a.void_ratio.sd.max(b.void_ratio.sd)
}

/// Each disk's distance from its first rest to where `packing` has it, mm.
fn displacements(packing: &Packing, first: &[(Mm, Mm)]) -> Vec<Mm> {
    packing
        .particles
        .iter()
        .zip(first)
        .map(|(p, &(x, y))| (p.x - x).hypot(p.y - y))
        .collect()
}

/// μ* of `packing` (floor and walls at the same μ), `None` when it has none; `Err(None)`
/// when the search stopped undecided.
fn least_friction_of(packing: &Packing) -> std::result::Result<Option<f64>, Option<Error>> {
    let params = ForceParams {
        least_friction: true,
        ..ForceParams::default()
    };
    match super::statics::least_friction_verdict(packing, &params) {
        Ok((Some(found), _)) => Ok(found.summary.least_friction.map(|l| l.mu)),
        Ok((None, _)) => Err(None),
        Err(e) => Err(Some(e)),
    }
}

/// Runs the axis as the progress phase `friction` (one unit per packing), in parallel and
/// deterministic whatever the thread count.
pub(crate) fn run_friction(scenario: &Scenario, progress: &Progress) -> Result<FrictionStudy> {
    let settings = &scenario.friction_axis;
    let grading = scenario.grading(&settings.grading)?;
    let stop_rule = scenario.stop_rule();
    let box_spec = scenario.box_spec;
    let params = SolverSetting::strategy_params(settings.solver.as_ref());
    // The moving piles first: they are most of the cost, and a long task started last would
    // leave the other thread idle.
    let mut tasks: Vec<(StrategyKind, Option<f64>, u64)> = Vec::new();
    for strategy in [StrategyKind::RapierDynamic, StrategyKind::RapierFixed] {
        for &mu in &scenario.friction {
            tasks.extend(settings.seeds.seeds().map(|s| (strategy, Some(mu), s)));
        }
    }
    for strategy in [StrategyKind::Envelope, StrategyKind::Rolling] {
        tasks.extend(settings.seeds.seeds().map(|s| (strategy, None, s)));
    }
    progress.start("friction", tasks.len());
    let mut runs: Vec<FrictionRun> = tasks
        .par_iter()
        .map(|&(strategy, friction, seed)| {
            let mut params = params;
            params.rigid_body.friction = friction.unwrap_or(0.0);
            // Where each kept disk first came to rest: what `settle` answered, before later
            // disks moved it (the driver's record of each trial).
            let mut first = Vec::new();
            let packing = make_packing_with(
                &mut strategy.build(&params)?,
                &grading,
                Seed::Pcg(seed),
                &box_spec,
                &stop_rule,
                &mut |t: &Trial| {
                    if t.kept {
                        first.push((t.rest.centre.x, t.rest.centre.y));
                    }
                },
            )?;
            let mu_star = match least_friction_of(&packing) {
                Err(Some(e)) => return Err(e),
                other => other.map_err(|_| ()),
            };
            let record = record_of(&packing, &settings.grading, seed, strategy, None)?;
            let run = FrictionRun {
                strategy,
                friction,
                seed,
                particles: record.particles,
                void_ratio: record.void_ratio,
                coordination_number: record.coordination_number,
                anisotropy: record.anisotropy,
                max_overlap: record.max_overlap,
                unsettled: record.unsettled,
                displacements: displacements(&packing, &first),
                least_friction: mu_star.unwrap_or(None),
                least_friction_undecided: mu_star.is_err(),
            };
            progress.tick();
            Ok(run)
        })
        .collect::<Result<_>>()?;
    progress.finish();
    runs.sort_by(|a, b| {
        order(a.strategy)
            .cmp(&order(b.strategy))
            .then(
                a.friction
                    .unwrap_or(0.0)
                    .total_cmp(&b.friction.unwrap_or(0.0)),
            )
            .then(a.seed.cmp(&b.seed))
    });

    let mut keys: Vec<(StrategyKind, Option<f64>)> =
        [StrategyKind::Envelope, StrategyKind::Rolling]
            .into_iter()
            .map(|s| (s, None))
            .collect();
    for strategy in [StrategyKind::RapierFixed, StrategyKind::RapierDynamic] {
        keys.extend(scenario.friction.iter().map(|&mu| (strategy, Some(mu))));
    }
    let rows: Vec<FrictionRow> = keys
        .into_iter()
        .map(|(strategy, friction)| {
            let of: Vec<&FrictionRun> = runs
                .iter()
                .filter(|r| r.strategy == strategy && r.friction == friction)
                .collect();
            row_of(strategy, friction, &of)
        })
        .collect();
    let mut study = FrictionStudy {
        grading: grading.label(),
        seeds: [
            settings.seeds.first,
            settings.seeds.first + settings.seeds.count as u64 - 1,
        ],
        solver: settings.solver.as_ref().map(SolverSetting::label),
        frictions: scenario.friction.clone(),
        rows,
        thresholds: Vec::new(),
        paired: Vec::new(),
        runs,
    };
    study.paired = paired(&study);
    study.thresholds = FIXED_PILES
        .iter()
        .map(|&fixed| (fixed, threshold(&study, fixed)))
        .collect();
    Ok(study)
}

/// Every fixed pile against the moving pile at every μ, seed by seed.
fn paired(study: &FrictionStudy) -> Vec<PairedDifference> {
    let void_ratio = |strategy: StrategyKind, friction: Option<f64>, seed: u64| {
        study
            .runs
            .iter()
            .find(|r| r.strategy == strategy && r.friction == friction && r.seed == seed)
            .map(|r| r.void_ratio)
    };
    let mut out = Vec::new();
    for &fixed in &FIXED_PILES {
        for &mu in &study.frictions {
            let at = (fixed == StrategyKind::RapierFixed).then_some(mu);
            let differences: Vec<f64> = study
                .runs
                .iter()
                .filter(|r| r.strategy == StrategyKind::RapierDynamic && r.friction == Some(mu))
                .filter_map(|r| Some(r.void_ratio - void_ratio(fixed, at, r.seed)?))
                .collect();
            if let Some(difference) = Summary::of(&differences) {
                out.push(PairedDifference {
                    fixed,
                    friction: mu,
                    difference,
                });
            }
        }
    }
    out
}

/// A strategy's place in the rows: the frictionless fixed piles, rapier-fixed, the moving pile.
fn order(s: StrategyKind) -> usize {
    [
        StrategyKind::Envelope,
        StrategyKind::Rolling,
        StrategyKind::RapierFixed,
        StrategyKind::RapierDynamic,
    ]
    .iter()
    .position(|&k| k == s)
    .unwrap_or(usize::MAX)
}

/// The least μ of the list from which on the moving pile reproduces `fixed` at every larger μ.
fn threshold(study: &FrictionStudy, fixed: StrategyKind) -> Option<f64> {
    let holds = |mu: f64| match (
        study.row(StrategyKind::RapierDynamic, Some(mu)),
        study.fixed_row(fixed, mu),
    ) {
        (Some(moving), Some(fixed)) => within_scatter(moving, fixed),
        _ => false,
    };
    let mus = &study.frictions;
    (0..mus.len())
        .find(|&i| mus[i..].iter().all(|&mu| holds(mu)))
        .map(|i| mus[i])
}

fn row_of(strategy: StrategyKind, friction: Option<f64>, runs: &[&FrictionRun]) -> FrictionRow {
    let summary = |f: fn(&FrictionRun) -> f64| {
        Summary::of(&runs.iter().map(|r| f(r)).collect::<Vec<_>>()).expect("seeds ≥ 2")
    };
    let moved = sorted(runs.iter().flat_map(|r| r.displacements.iter().copied()));
    let mus: Vec<f64> = runs.iter().filter_map(|r| r.least_friction).collect();
    FrictionRow {
        strategy,
        friction,
        particles: summary(|r| r.particles as f64),
        void_ratio: summary(|r| r.void_ratio),
        coordination_number: summary(|r| r.coordination_number),
        anisotropy: summary(|r| r.anisotropy),
        displacement_mean: moved.iter().sum::<f64>() / moved.len().max(1) as f64,
        displacement_p95: if moved.is_empty() {
            0.0
        } else {
            quantile(&moved, 0.95)
        },
        displacement_max: moved.last().copied().unwrap_or(0.0),
        least_friction: Summary::of(&mus),
        least_friction_undecided: runs.iter().filter(|r| r.least_friction_undecided).count(),
        least_friction_missing: runs
            .iter()
            .filter(|r| r.least_friction.is_none() && !r.least_friction_undecided)
            .count(),
        max_overlap: runs.iter().map(|r| r.max_overlap).fold(0.0, f64::max),
        unsettled: runs.iter().map(|r| r.unsettled).sum(),
    }
}

impl Scenario {
    /// Puts `values` in place of the scenario's `friction` list (`compare --friction`), checked
    /// as the field is and named by the flag.
    pub fn set_friction(&mut self, values: Vec<f64>) -> Result<()> {
        let flag = |reason: String| crate::error::Error::invalid(Parameter::Friction, reason);
        if values.is_empty() {
            return Err(flag("needs at least one friction coefficient".into()));
        }
        check_frictions(&values).map_err(|(i, reason)| match i {
            Some(i) => flag(format!("value {} {reason}", i + 1)),
            None => flag(reason),
        })?;
        let seeds = self.friction_axis.seeds.count;
        if seeds < 2 {
            return Err(flag(format!(
                "needs friction_axis.seeds.count of at least 2 in the scenario (the seed-to-seed scatter), got {seeds}"
            )));
        }
        self.friction = values;
        Ok(())
    }
}
