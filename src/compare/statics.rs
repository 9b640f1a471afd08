//! Would the pile stand? (report part 7): whole-pile statics of the ensemble's packings.
//!
//! Every other check frees one disk at a time; here the pile is balanced as a whole
//! ([`crate::statics`]). For the first [`StaticsSettings::seeds`] seeds of every grading and
//! strategy it finds μ*, the least Coulomb friction at which an admissible set of contact forces
//! exists, and the frictionless split's tension count. It then tests the prediction "the pile
//! stands iff μ ≥ μ*" against rapier's moving pile (`check --physics --pile dynamic`, every disk
//! free) at each [`StaticsSettings::frictions`] μ, on the rolling packings of the first
//! [`StaticsSettings::check_seeds`] seeds: the costly part, so a subset (the prediction is
//! decided far from μ*, and the disagreements the issue measured sit within 0.3 of it, which the
//! five μ of every packing checked straddle).
//!
//! The normal forces of the admissible packings at μ* are pooled as f / ⟨f⟩ for the
//! distribution P(f / ⟨f⟩), set beside the exponential tail reported for granular piles.
//!
//! ## References
//! C.-h. Liu, S. R. Nagel, D. A. Schecter, S. N. Coppersmith, S. Majumdar, O. Narayan,
//! T. A. Witten (1995), *Force fluctuations in bead packs*, Science 269, 513: P(f) decays as
//! exp(−f / f₀) above the mean force.
//! F. Radjai, M. Jean, J.-J. Moreau, S. Roux (1996), *Force distributions in dense
//! two-dimensional granular systems*, PRL 77, 274: the same exponential fall-off above ⟨f⟩ in
//! 2D disk packings, a power law below it.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::ensemble::Ensemble;
use super::progress::Progress;
use super::scenario::{Scenario, SeedRange, MAX_LIST};
use super::stats::Summary;
use super::ComparisonReport;
use crate::deposition::{PileMode, StrategyKind};
use crate::error::{num, Error, Result};
use crate::packing::{ContactTarget, Packing};
use crate::statics::{forces, ForceParams, Forces, MAX_LEAST_FRICTION};
use crate::validate::{
    check_physics, check_with_lammps, Engine, PhysicsCheckParams, MAX_TIME_LIMIT,
};

/// The statics part's settings (`[statics]`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StaticsSettings {
    /// Run the part (default true within a `[statics]` table; a scenario without one skips it).
    pub enabled: bool,
    /// μ* for the first this many seeds of each grading and strategy (default 6).
    pub seeds: usize,
    /// The μ the moving pile is tested at (default 0.05, 0.2, 0.4, 0.6, 0.9).
    pub frictions: Vec<f64>,
    /// The moving-pile check runs on the packings of the first this many seeds (default 2).
    pub check_seeds: usize,
    /// Also check each packing at μ* plus each of these (default none; e.g. -0.05, 0.05): where
    /// the prediction is closest to its edge. A μ that comes out at 0 or below is skipped.
    pub around_least_friction: Vec<f64>,
    /// The strategies whose packings are checked (default rolling only).
    pub check_strategies: Vec<StrategyKind>,
    /// The same checks in LAMMPS too, on the first this many of the checked seeds (default 0:
    /// rapier only). LAMMPS must be installed (`docs/lammps.md`).
    pub lammps_seeds: usize,
    /// The gradings LAMMPS checks (default empty: every grading of the scenario).
    pub lammps_gradings: Vec<String>,
    /// The μ of [`Self::frictions`] LAMMPS checks at (default empty: all of them, and every μ*
    /// offset).
    pub lammps_frictions: Vec<f64>,
    /// Simulated time of each moving-pile check, s (default 1: a collapsing pile moves a disk past
    /// the 0.5 mm threshold within a few tenths of a second, a standing one settles sooner).
    pub time_limit: f64,
    /// A tested μ this close to μ* (default 0.05) is "on the limit": a disagreement there is the
    /// resolution of soft contacts, not of the prediction.
    pub near: f64,
}

impl Default for StaticsSettings {
    fn default() -> Self {
        StaticsSettings {
            enabled: true,
            seeds: 6,
            frictions: vec![0.05, 0.2, 0.4, 0.6, 0.9],
            check_seeds: 2,
            around_least_friction: Vec::new(),
            check_strategies: vec![StrategyKind::Rolling],
            lammps_seeds: 0,
            lammps_gradings: Vec::new(),
            lammps_frictions: Vec::new(),
            time_limit: 1.0,
            near: 0.05,
        }
    }
}

impl StaticsSettings {
    /// Checks every value, naming its field, with `bad(field, reason)` (the scenario's file error).
    pub fn validate(&self, bad: impl Fn(&str, String) -> Error) -> Result<()> {
        if !self.enabled {
            return Ok(());
        }
        if self.seeds == 0 {
            return Err(bad("statics.seeds", "must be at least 1".into()));
        }
        for (field, len) in [
            ("statics.frictions", self.frictions.len()),
            ("statics.lammps_frictions", self.lammps_frictions.len()),
            ("statics.lammps_gradings", self.lammps_gradings.len()),
            (
                "statics.around_least_friction",
                self.around_least_friction.len(),
            ),
            ("statics.check_strategies", self.check_strategies.len()),
        ] {
            if len > MAX_LIST {
                return Err(bad(field, format!("has {len} entries, at most {MAX_LIST}")));
            }
        }
        // Each subset of seeds within the one it is taken from.
        for (field, value, of, bound) in [
            (
                "statics.check_seeds",
                self.check_seeds,
                "statics.seeds",
                self.seeds,
            ),
            (
                "statics.lammps_seeds",
                self.lammps_seeds,
                "statics.check_seeds",
                self.check_seeds,
            ),
        ] {
            if value > bound {
                return Err(bad(
                    field,
                    format!("must be at most {of} ({bound}), got {value}"),
                ));
            }
        }
        for (i, mu) in self.lammps_frictions.iter().enumerate() {
            if !self.frictions.contains(mu) {
                return Err(bad(
                    &format!("statics.lammps_frictions[{i}]"),
                    format!("{} is not one of statics.frictions", num(*mu)),
                ));
            }
        }
        for (i, &d) in self.around_least_friction.iter().enumerate() {
            if !(d.is_finite() && d.abs() <= 1.0) {
                return Err(bad(
                    &format!("statics.around_least_friction[{i}]"),
                    format!("must be a number from -1 to 1, got {}", num(d)),
                ));
            }
        }
        if self.frictions.is_empty() && self.check_seeds > 0 {
            return Err(bad(
                "statics.frictions",
                "needs at least one μ when check_seeds > 0".into(),
            ));
        }
        for (i, &mu) in self.frictions.iter().enumerate() {
            if !(mu.is_finite() && mu > 0.0 && mu <= MAX_LEAST_FRICTION) {
                return Err(bad(
                    &format!("statics.frictions[{i}]"),
                    format!(
                        "must be a friction coefficient above 0 and up to {}, got {}",
                        num(MAX_LEAST_FRICTION),
                        num(mu)
                    ),
                ));
            }
        }
        if !(self.time_limit.is_finite()
            && self.time_limit > 0.0
            && self.time_limit <= MAX_TIME_LIMIT)
        {
            return Err(bad(
                "statics.time_limit",
                format!(
                    "must be a positive number of seconds up to {}, got {}",
                    num(MAX_TIME_LIMIT),
                    num(self.time_limit)
                ),
            ));
        }
        if !(self.near.is_finite() && self.near >= 0.0 && self.near < 1.0) {
            return Err(bad(
                "statics.near",
                format!("must be from 0 to below 1, got {}", num(self.near)),
            ));
        }
        Ok(())
    }
}

/// One packing's whole-pile statics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StaticsRecord {
    /// The grading's name, as in the scenario.
    pub grading: String,
    /// The pcg seed of the draws.
    pub seed: u64,
    /// The strategy that made the packing.
    pub strategy: StrategyKind,
    /// Particles in the packing.
    pub particles: usize,
    /// Disks the frictionless split needs a pull (or a sideways force) at.
    pub tension: usize,
    /// μ*, when the pile stands at some μ up to the search's limit.
    pub least_friction: Option<f64>,
    /// Why there is no μ*, or `found`.
    pub standing: Standing,
    /// The verdict of the least-friction search (why there is no μ*).
    pub verdict: String,
}

/// What the least-friction search found for one packing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Standing {
    /// μ*.
    Found,
    /// Cannot stand at any friction (a lid, a disk on one off-centre contact, a mechanism).
    Never,
    /// Stands with unlimited friction but not at the search's cap: μ* > [`MAX_LEAST_FRICTION`].
    AboveCap,
    /// The solver stopped undecided (a pile on the very edge of admissibility).
    Undecided,
}

/// Why an engine and the prediction "stands iff μ ≥ μ*" differ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Disagreement {
    /// μ within [`StaticsSettings::near`] of μ*: a disk on the friction limit.
    OnTheLimit,
    /// Predicted to stand, and disks moved: an admissible force set exists, but it is only a
    /// necessary condition; the pile has a way to move (a mechanism, a crest a nudge tips).
    NotSufficient,
    /// Predicted to fall, and no disk passed the threshold, but some still moved at the time
    /// limit.
    TimeLimit,
    /// Predicted to fall, stood and settled, in rapier: its soft contacts (overlaps of a few
    /// µm) support what rigid disks cannot.
    SoftContacts,
    /// Predicted to fall, stood and settled, in LAMMPS (stiff contacts): the disks found a
    /// configuration that stands within the threshold of the file's.
    SettledNearby,
}

impl Disagreement {
    /// The class as the report names it.
    pub fn label(self) -> &'static str {
        match self {
            Disagreement::OnTheLimit => "a disk on the limit (μ near μ*)",
            Disagreement::NotSufficient => "admissible but moved (μ* is necessary, not sufficient)",
            Disagreement::TimeLimit => "still moving at the time limit",
            Disagreement::SoftContacts => "stood on soft contacts",
            Disagreement::SettledNearby => "settled nearby",
        }
    }
}

/// Why rapier and LAMMPS differ on a pile (one stood, the other moved).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum EngineSplit {
    /// Both engines' largest moves within a factor 2 of the threshold: the same motion, cut
    /// on either side of 0.5 mm.
    NearThreshold,
    /// rapier moved a disk past twice the threshold, LAMMPS held every disk (stiff contacts do
    /// not let a disk through where soft ones do, or the coarse step overshoots).
    RapierOnly,
    /// LAMMPS moved a disk past twice the threshold, rapier held every disk (soft contacts
    /// hold what stiff ones let go).
    LammpsOnly,
}

impl EngineSplit {
    /// The class as the report names it.
    pub fn label(self) -> &'static str {
        match self {
            EngineSplit::NearThreshold => "the same motion either side of the threshold",
            EngineSplit::RapierOnly => "only rapier moved",
            EngineSplit::LammpsOnly => "only LAMMPS moved",
        }
    }
}

/// One engine's whole-pile check of one packing at one μ.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EngineCheck {
    /// No disk moved past the threshold.
    pub stood: bool,
    /// The disks that did (indices in `particles`).
    pub unstable: Vec<usize>,
    /// The farthest any disk moved, mm.
    pub max_distance: f64,
    /// Whether every disk came to rest before the time limit.
    pub settled: bool,
    /// How it differs from the prediction.
    pub disagreement: Option<Disagreement>,
}

/// One packing at one μ: the prediction, rapier's moving pile and (on the LAMMPS seeds)
/// LAMMPS'.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrossCheck {
    /// The grading's name, as in the scenario.
    pub grading: String,
    /// The pcg seed of the draws.
    pub seed: u64,
    /// The strategy that made the packing.
    pub strategy: StrategyKind,
    /// The μ the engines ran at, between disks and with the floor and walls.
    pub friction: f64,
    /// For a check at μ* + offset ([`StaticsSettings::around_least_friction`]), the offset.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
    /// μ* of the packing; `None` when it has none.
    pub least_friction: Option<f64>,
    /// μ ≥ μ*.
    pub predicted: bool,
    /// rapier's moving pile (`check --physics --pile dynamic`).
    pub rapier: EngineCheck,
    /// LAMMPS' moving pile, on the LAMMPS seeds, gradings and μ; `None` elsewhere.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lammps: Option<EngineCheck>,
    /// Why rapier and LAMMPS differ, when they do.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub engines: Option<EngineSplit>,
}

impl CrossCheck {
    /// rapier and LAMMPS give the same verdict (`None` without a LAMMPS run).
    pub fn engines_agree(&self) -> Option<bool> {
        self.lammps.as_ref().map(|l| l.stood == self.rapier.stood)
    }
}

/// The engine check of `report` against the prediction.
fn engine_check(
    report: &crate::validate::PhysicsReport,
    predicted: bool,
    near_limit: bool,
    soft: bool,
) -> EngineCheck {
    let stood = report.passes();
    let kind = if near_limit {
        Disagreement::OnTheLimit
    } else if predicted {
        Disagreement::NotSufficient
    } else if !report.settled {
        Disagreement::TimeLimit
    } else if soft {
        Disagreement::SoftContacts
    } else {
        Disagreement::SettledNearby
    };
    let disagreement = (predicted != stood).then_some(kind);
    EngineCheck {
        stood,
        unstable: report.unstable.clone(),
        max_distance: report.max_distance,
        settled: report.settled,
        disagreement,
    }
}

/// Why rapier and LAMMPS differ, when one stood and the other moved, at `threshold` mm.
fn engine_split(rapier: &EngineCheck, lammps: &EngineCheck, threshold: f64) -> Option<EngineSplit> {
    if rapier.stood == lammps.stood {
        return None;
    }
    let (moved, held) = if rapier.stood {
        (lammps, rapier)
    } else {
        (rapier, lammps)
    };
    Some(
        if moved.max_distance <= 2.0 * threshold && held.max_distance >= 0.5 * threshold {
            EngineSplit::NearThreshold
        } else if rapier.stood {
            EngineSplit::LammpsOnly
        } else {
            EngineSplit::RapierOnly
        },
    )
}

/// One bin of P(f / ⟨f⟩).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ForceBin {
    /// The bin's lower edge, f / ⟨f⟩.
    pub from: f64,
    /// The bin's upper edge, f / ⟨f⟩.
    pub to: f64,
    /// Disk–disk contacts whose f / ⟨f⟩ falls in the bin.
    pub count: usize,
    /// Probability density: count / (all × width).
    pub density: f64,
}

/// P(f / ⟨f⟩) of the disk–disk normal forces of the admissible packings at μ*.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ForceDistribution {
    /// Packings pooled: those with a μ*.
    pub packings: usize,
    /// Disk–disk contacts pooled.
    pub contacts: usize,
    /// Bins of width 0.25 from 0 up to the largest f / ⟨f⟩.
    pub bins: Vec<ForceBin>,
    /// β of a least-squares fit P ∝ exp(−β f / ⟨f⟩) over the bins above f = ⟨f⟩ (`None` with
    /// fewer than three such bins).
    pub tail_beta: Option<f64>,
    /// The largest f / ⟨f⟩.
    pub largest: f64,
}

/// μ* of one grading × strategy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StaticsRow {
    /// The grading's name, as in the scenario.
    pub grading: String,
    /// The strategy that made the packings.
    pub strategy: StrategyKind,
    /// Packings whose μ* was sought.
    pub packings: usize,
    /// Over the packings that stand at some μ.
    pub least_friction: Option<Summary>,
    /// Packings that cannot stand at any μ (a lid, a disk on one off-centre contact).
    pub never: usize,
    /// Packings that stand only above the search's cap (μ* > [`MAX_LEAST_FRICTION`]): no μ*.
    pub above_cap: usize,
    /// Packings whose search stopped undecided.
    pub undecided: usize,
    /// Per packing, disks the frictionless split needs a pull or a sideways force at.
    pub tension: Summary,
}

/// Report part 7.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StaticsSection {
    /// The first and the last seed.
    pub seeds: [u64; 2],
    /// μ* per grading × strategy, in the scenario's order.
    pub rows: Vec<StaticsRow>,
    /// Every packing's statics, in the ensemble's order.
    pub records: Vec<StaticsRecord>,
    /// Every moving-pile check, packing by packing, each packing's μ in order.
    pub checks: Vec<CrossCheck>,
    /// [`StaticsSettings::check_seeds`].
    pub check_seeds: usize,
    /// [`StaticsSettings::lammps_seeds`].
    pub lammps_seeds: usize,
    /// The gradings LAMMPS checked (empty: all).
    pub lammps_gradings: Vec<String>,
    /// [`StaticsSettings::time_limit`], s.
    pub time_limit: f64,
    /// [`StaticsSettings::near`].
    pub near: f64,
    /// P(f / ⟨f⟩) of the disk–disk normal forces, pooled over the packings at μ*.
    pub distribution: ForceDistribution,
}

/// The force set drawn per strategy (first grading, first seed): at μ* when it stands, else the
/// frictionless split (its pulls marked).
pub struct ForceFigure {
    /// The panel's title: grading, seed, strategy and which forces.
    pub title: String,
    /// The strategy that made the packing.
    pub strategy: StrategyKind,
    /// The force set drawn.
    pub forces: Forces,
}

/// The width of the P(f / ⟨f⟩) bins.
const BIN: f64 = 0.25;

/// Runs the part on the ensemble's packings.
pub(crate) fn run_statics(
    scenario: &Scenario,
    ensemble: &Ensemble,
    progress: &Progress,
) -> Result<StaticsSection> {
    let settings = &scenario.statics;
    let seeds = SeedRange {
        first: scenario.seeds.first,
        count: settings.seeds.min(scenario.seeds.count),
    };
    let tasks: Vec<usize> = (0..ensemble.records.len())
        .filter(|&i| {
            let r = &ensemble.records[i];
            r.seed < seeds.first + seeds.count as u64
        })
        .collect();
    let checked = |i: usize| {
        let r = &ensemble.records[i];
        settings.check_strategies.contains(&r.strategy)
            && r.seed < scenario.seeds.first + settings.check_seeds as u64
    };
    let in_lammps = |i: usize| {
        let r = &ensemble.records[i];
        checked(i)
            && r.seed < scenario.seeds.first + settings.lammps_seeds as u64
            && (settings.lammps_gradings.is_empty()
                || settings.lammps_gradings.contains(&r.grading))
    };
    // Found once, before any work: a missing engine fails the run at once, in one line.
    let lammps = if tasks.iter().any(|&i| in_lammps(i)) {
        Some(crate::lammps::Lammps::find(1)?)
    } else {
        None
    };
    progress.start("statics", tasks.len());
    type Done = (StaticsRecord, Vec<f64>, Vec<CrossCheck>);
    let done: Vec<Done> = tasks
        .par_iter()
        .map(|&i| -> Result<Done> {
            let (r, packing) = (&ensemble.records[i], &ensemble.packings[i]);
            let split = forces(packing, &ForceParams::default())?;
            let (least, verdict) = least_friction_verdict(
                packing,
                &ForceParams {
                    least_friction: true,
                    ..ForceParams::default()
                },
            )?;
            let mu = least
                .as_ref()
                .and_then(|l| l.summary.least_friction.as_ref())
                .map(|l| l.mu);
            let ratios: Vec<f64> = match (&least, mu) {
                (Some(least), Some(_)) => least
                    .contacts
                    .iter()
                    .filter(|c| matches!(c.b, ContactTarget::Particle(_)))
                    .map(|c| c.normal_force_ratio)
                    .collect(),
                _ => Vec::new(),
            };
            let mut checks = Vec::new();
            if checked(i) {
                let around = settings
                    .around_least_friction
                    .iter()
                    .filter_map(|&d| mu.map(|m| (m + d, Some(d))))
                    .filter(|&(f, _)| f > 0.0);
                let tested: Vec<(f64, Option<f64>)> = settings
                    .frictions
                    .iter()
                    .map(|&f| (f, None))
                    .chain(around)
                    .collect();
                for (friction, offset) in tested {
                    let params = PhysicsCheckParams {
                        friction,
                        pile: PileMode::Dynamic,
                        time_limit: settings.time_limit,
                        ..PhysicsCheckParams::default()
                    };
                    let predicted = mu.is_some_and(|m| friction >= m);
                    let near_limit = mu.is_some_and(|m| (friction - m).abs() <= settings.near);
                    let rapier = engine_check(
                        &check_physics(packing, &params)?,
                        predicted,
                        near_limit,
                        true,
                    );
                    let lammps_at = settings.lammps_frictions.is_empty()
                        || (offset.is_none() && settings.lammps_frictions.contains(&friction));
                    let lammps = match (&lammps, in_lammps(i) && lammps_at) {
                        (Some(engine), true) => Some(engine_check(
                            &check_with_lammps(
                                packing,
                                &PhysicsCheckParams {
                                    engine: Engine::Lammps,
                                    ..params
                                },
                                engine,
                            )?,
                            predicted,
                            near_limit,
                            false,
                        )),
                        _ => None,
                    };
                    checks.push(CrossCheck {
                        grading: r.grading.clone(),
                        seed: r.seed,
                        strategy: r.strategy,
                        friction,
                        offset,
                        least_friction: mu,
                        predicted,
                        engines: lammps
                            .as_ref()
                            .and_then(|l| engine_split(&rapier, l, params.threshold)),
                        rapier,
                        lammps,
                    });
                }
            }
            progress.tick();
            Ok((
                StaticsRecord {
                    grading: r.grading.clone(),
                    seed: r.seed,
                    strategy: r.strategy,
                    particles: r.particles,
                    tension: split.summary.tension.len() + split.summary.sideways.len(),
                    least_friction: mu,
                    standing: match &least {
                        None => Standing::Undecided,
                        Some(_) if mu.is_some() => Standing::Found,
                        Some(l) if l.summary.least_friction_above.is_some() => Standing::AboveCap,
                        Some(_) => Standing::Never,
                    },
                    verdict,
                },
                ratios,
                checks,
            ))
        })
        .collect::<Result<_>>()?;
    progress.finish();
    let mut records = Vec::new();
    let mut ratios = Vec::new();
    let mut checks = Vec::new();
    let mut admissible = 0;
    for (record, r, c) in done {
        if record.least_friction.is_some() {
            admissible += 1;
        }
        records.push(record);
        ratios.extend(r);
        checks.extend(c);
    }
    let mut rows = Vec::new();
    for g in &scenario.gradings {
        for &strategy in &scenario.strategies {
            let of: Vec<&StaticsRecord> = records
                .iter()
                .filter(|r| &r.grading == g && r.strategy == strategy)
                .collect();
            let Some(tension) =
                Summary::of(&of.iter().map(|r| r.tension as f64).collect::<Vec<_>>())
            else {
                continue;
            };
            let mus: Vec<f64> = of.iter().filter_map(|r| r.least_friction).collect();
            let count = |s: Standing| of.iter().filter(|r| r.standing == s).count();
            rows.push(StaticsRow {
                grading: g.clone(),
                strategy,
                packings: of.len(),
                least_friction: Summary::of(&mus),
                never: count(Standing::Never),
                above_cap: count(Standing::AboveCap),
                undecided: count(Standing::Undecided),
                tension,
            });
        }
    }
    Ok(StaticsSection {
        seeds: [seeds.first, seeds.first + seeds.count.max(1) as u64 - 1],
        rows,
        records,
        checks,
        check_seeds: settings.check_seeds,
        lammps_seeds: settings.lammps_seeds,
        lammps_gradings: settings.lammps_gradings.clone(),
        time_limit: settings.time_limit,
        near: settings.near,
        distribution: distribution(&ratios, admissible),
    })
}

/// The least-friction forces of `packing` under `params` and their verdict. A pile exactly on
/// the edge of admissibility (a frictionless moving pile) can leave the solver undecided: then
/// no forces and no μ*, and the verdict `undecided: …` says why, so that one such packing does
/// not end the run.
pub fn least_friction_verdict(
    packing: &Packing,
    params: &ForceParams,
) -> Result<(Option<Forces>, String)> {
    match forces(packing, params) {
        Ok(least) => {
            let verdict = least.summary.verdict.clone();
            Ok((Some(least), verdict))
        }
        Err(Error::Statics(why)) => Ok((None, format!("undecided: {why}"))),
        Err(e) => Err(e),
    }
}

/// P(f / ⟨f⟩) in bins of [`BIN`], and the fitted exponential tail.
fn distribution(ratios: &[f64], packings: usize) -> ForceDistribution {
    let largest = ratios.iter().copied().fold(0.0, f64::max);
    let count = ((largest / BIN).floor() as usize + 1).max(1);
    let mut counts = vec![0usize; count];
    for &f in ratios {
        counts[((f.max(0.0) / BIN).floor() as usize).min(count - 1)] += 1;
    }
    let all = ratios.len().max(1) as f64;
    let bins: Vec<ForceBin> = counts
        .iter()
        .enumerate()
        .map(|(k, &c)| ForceBin {
            from: k as f64 * BIN,
            to: (k + 1) as f64 * BIN,
            count: c,
            density: c as f64 / (all * BIN),
        })
        .collect();
    // Fit ln P = a − β f over the non-empty bins above the mean, at their centres.
    let tail: Vec<(f64, f64)> = bins
        .iter()
        .filter(|b| b.from >= 1.0 && b.count > 0)
        .map(|b| (0.5 * (b.from + b.to), b.density.ln()))
        .collect();
    let tail_beta = (tail.len() >= 3).then(|| {
        let n = tail.len() as f64;
        let (mx, my) = (
            tail.iter().map(|p| p.0).sum::<f64>() / n,
            tail.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let sxy: f64 = tail.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = tail.iter().map(|p| (p.0 - mx).powi(2)).sum();
        -sxy / sxx
    });
    ForceDistribution {
        packings,
        contacts: ratios.len(),
        bins,
        tail_beta,
        largest,
    }
}

/// One force set per strategy for the figures: the first grading's first seed.
pub(crate) fn force_figures(
    report: &ComparisonReport,
    ensemble: &Ensemble,
) -> Result<Vec<ForceFigure>> {
    let (Some(g), seed) = (
        report.grading_names().first().copied(),
        report.scenario.seeds[0],
    ) else {
        return Ok(Vec::new());
    };
    let mut figures = Vec::new();
    for &strategy in &report.scenario.strategies {
        let Some(packing) = ensemble.packing(g, seed, strategy) else {
            continue;
        };
        let least = forces(
            packing,
            &ForceParams {
                least_friction: true,
                ..ForceParams::default()
            },
        )?;
        let (forces, at) = match least.summary.least_friction.as_ref().map(|l| l.mu) {
            Some(mu) => (
                least,
                format!("forces at μ* = {}", crate::statics::mu_star_text(mu)),
            ),
            // A blank picture says why it is blank: the verdict's first clause names the disk
            // no friction can hold (a lid disk, ringed in the figure).
            None if least.contacts.is_empty() => {
                let why = least
                    .summary
                    .verdict
                    .split(';')
                    .next()
                    .unwrap_or("")
                    .trim_start_matches("infeasible at any μ: ")
                    .to_string();
                (
                    least,
                    format!("no force set at any μ, so no force lines:\n{why}"),
                )
            }
            None => (
                forces(packing, &ForceParams::default())?,
                "forces frictionless".into(),
            ),
        };
        figures.push(ForceFigure {
            title: format!("{g}, seed {seed}, {}: {at}", strategy.label()),
            strategy,
            forces,
        });
    }
    Ok(figures)
}

/// Mean μ* of a strategy on a grading, over its packings that stand at some μ (for the friction
/// part's table).
pub fn mean_least_friction(
    section: &StaticsSection,
    strategy: StrategyKind,
    grading: &str,
) -> Option<f64> {
    section
        .rows
        .iter()
        .find(|r| r.strategy == strategy && r.grading == grading)
        .and_then(|r| r.least_friction.as_ref().map(|s| s.mean))
}
