//! The ensemble: every strategy on identical particle draws, for every grading and seed, with
//! each packing analysed and validated (report part 1).

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use super::progress::Progress;
use super::scenario::Scenario;
use crate::analysis::{analyze_detected, default_contact_tolerance, AngleHistogram, Window};
use crate::deposition::{deposit_with, Depositor, StopRule, StrategyKind, Trial};
use crate::draws::DrawSource;
use crate::error::Result;
use crate::grading::Grading;
use crate::packing::{BoxSpec, Packing};
use crate::rng::Seed;
use crate::validate::{check_geometry, check_physics, unsupported_disks, PhysicsCheckParams};

/// One packing, made from `grading`'s draws with `seed` (its generator), by `strategy`.
pub fn make_packing<S: Depositor + ?Sized>(
    strategy: &mut S,
    grading: &Grading,
    seed: Seed,
    box_spec: &BoxSpec,
    stop_rule: &StopRule,
) -> Result<Packing> {
    make_packing_with(strategy, grading, seed, box_spec, stop_rule, &mut |_| {})
}

/// [`make_packing`], telling `on_trial` about each trial as it ends.
pub(crate) fn make_packing_with<S: Depositor + ?Sized>(
    strategy: &mut S,
    grading: &Grading,
    seed: Seed,
    box_spec: &BoxSpec,
    stop_rule: &StopRule,
    on_trial: &mut dyn FnMut(&Trial),
) -> Result<Packing> {
    let draws = DrawSource::new(grading.clone(), seed, box_spec.width)?;
    let origin = draws.origin().clone();
    let mut packing = deposit_with(strategy, box_spec, draws, stop_rule, on_trial)?.packing;
    if let Some(run) = packing.run.as_mut() {
        run.draws = Some(origin);
    }
    Ok(packing)
}

/// What the report keeps of one packing (everything but its time).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunRecord {
    /// Grading label, as in the scenario.
    pub grading: String,
    /// The pcg seed of the draws.
    pub seed: u64,
    /// The strategy that made the packing.
    pub strategy: StrategyKind,
    /// Particles deposited.
    pub particles: usize,
    /// Trials discarded by the stop rule.
    pub discarded: usize,
    /// Void ratio e of the window [0, B] × [0, H].
    pub void_ratio: f64,
    /// Coordination number: 2 × disk–disk contacts / particles.
    pub coordination_number: f64,
    /// The contact tolerance the analysis used, mm (the method's default).
    pub contact_tolerance: f64,
    /// Fabric anisotropy a = 2 (l1 − l2) / (l1 + l2).
    pub anisotropy: f64,
    /// Principal direction of the contact normals, degrees in [0°, 180°); `None` when isotropic.
    pub principal_direction_deg: Option<f64>,
    /// Deepest disk–disk overlap, mm.
    pub max_overlap: f64,
    /// Disks that did not come to rest (rigid-body strategies).
    pub unsettled: usize,
    /// Particles (indices) that moved under `check --physics`; `None` when not run.
    pub unstable: Option<Vec<usize>>,
    /// Particles (indices) the disks before them cannot hold up without friction: for the
    /// envelope the Fig. 14 lid, for rapier-fixed disks balanced on a single disk's top; `None`
    /// for a moving pile, whose disks are no longer where their predecessors held them.
    pub unsupported: Option<Vec<usize>>,
    /// The 15° histogram of contact-plane angles.
    pub contact_angles: AngleHistogram,
}

/// An ensemble's records, packings (same order) and wall-clock seconds per packing.
pub struct Ensemble {
    /// What the report keeps of each packing.
    pub records: Vec<RunRecord>,
    /// The packings, in the order of `records`.
    pub packings: Vec<Packing>,
    /// Wall-clock time to make each packing, s, in the order of `records`.
    pub seconds: Vec<f64>,
}

impl Ensemble {
    /// The packing of (grading, seed, strategy), if the ensemble made it.
    pub fn packing(&self, grading: &str, seed: u64, strategy: StrategyKind) -> Option<&Packing> {
        self.records
            .iter()
            .position(|r| r.grading == grading && r.seed == seed && r.strategy == strategy)
            .map(|i| &self.packings[i])
    }
}

/// Analyses and validates one packing into its record; `physics`: run `check --physics` with
/// these settings.
pub(crate) fn record_of(
    packing: &Packing,
    grading: &str,
    seed: u64,
    strategy: StrategyKind,
    physics: Option<&PhysicsCheckParams>,
) -> Result<RunRecord> {
    let tolerance = default_contact_tolerance(packing);
    let analysis = analyze_detected(packing, &Window::of_box(&packing.box_spec), tolerance)?;
    let geometry = check_geometry(packing, 0.0);
    let unstable = match physics {
        Some(params) => Some(check_physics(packing, params)?.unstable),
        None => None,
    };
    Ok(RunRecord {
        grading: grading.to_string(),
        seed,
        strategy,
        particles: packing.particles.len(),
        discarded: packing.discarded.len(),
        void_ratio: analysis.void_ratio,
        coordination_number: analysis.coordination_number,
        contact_tolerance: tolerance,
        anisotropy: analysis.fabric.anisotropy,
        principal_direction_deg: analysis.fabric.principal_direction_deg,
        max_overlap: geometry.max_overlap,
        unsettled: packing.unsettled.len(),
        unstable,
        // Against the disks before them only where those stayed put.
        unsupported: (!strategy.moves_pile()).then(|| {
            unsupported_disks(
                packing,
                tolerance.max(crate::analysis::DEFAULT_CONTACT_TOLERANCE),
            )
            .into_iter()
            .map(|u| u.particle)
            .collect()
        }),
        contact_angles: analysis.contact_angle_histogram,
    })
}

/// Runs the scenario's ensemble, in parallel over (grading, seed) and deterministic whatever the
/// thread count: each task builds its own strategies and the results are collected in order.
pub(crate) fn run_ensemble(scenario: &Scenario, progress: &Progress) -> Result<Ensemble> {
    let gradings: Vec<(String, Grading)> = scenario
        .gradings
        .iter()
        .map(|g| Ok((g.clone(), scenario.grading(g)?)))
        .collect::<Result<_>>()?;
    // One task per packing, in (grading, seed, strategy) order, so that a strategy run on fewer
    // seeds (`strategy_seeds`) leaves no thread idle behind a long task.
    let tasks: Vec<(usize, u64, StrategyKind)> = (0..gradings.len())
        .flat_map(|g| {
            scenario
                .seeds
                .seeds()
                .enumerate()
                .flat_map(move |(i, seed)| {
                    scenario
                        .strategies
                        .iter()
                        .filter(move |&&s| i < scenario.seed_count(s))
                        .map(move |&s| (g, seed, s))
                })
        })
        .collect();
    let stop_rule = scenario.stop_rule();
    let physics = scenario.physics_check.then(|| PhysicsCheckParams {
        pile: scenario.physics_pile,
        friction: scenario.physics_friction,
        ..PhysicsCheckParams::default()
    });
    progress.start("ensemble", tasks.len());
    let results: Vec<(RunRecord, Packing, f64)> = tasks
        .par_iter()
        .map(|&(g, seed, strategy)| {
            let (name, grading) = &gradings[g];
            let mut deposition = strategy.build_default()?;
            let start = Instant::now();
            let packing = make_packing(
                &mut deposition,
                grading,
                Seed::Pcg(seed),
                &scenario.box_spec,
                &stop_rule,
            )?;
            let seconds = start.elapsed().as_secs_f64();
            let record = record_of(&packing, name, seed, strategy, physics.as_ref())?;
            progress.tick();
            Ok((record, packing, seconds))
        })
        .collect::<Result<_>>()?;
    progress.finish();
    let mut ensemble = Ensemble {
        records: Vec::new(),
        packings: Vec::new(),
        seconds: Vec::new(),
    };
    for (record, packing, seconds) in results {
        ensemble.records.push(record);
        ensemble.packings.push(packing);
        ensemble.seconds.push(seconds);
    }
    Ok(ensemble)
}
