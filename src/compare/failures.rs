//! Where methods fail (report part 5), each mode provoked on purpose and detected:
//! - the envelope's lid (Fig. 14): disks the disks before them cannot hold up, counted per
//!   grading and confirmed by `check --physics`;
//! - rapier with too coarse a time step and too soft contacts: deep overlaps;
//! - rapier with too small a step limit: disks recorded as unsettled;
//! - extreme size ratios: small disks among large ones, for both strategies;
//! - the middle-product generator falling to 0 or into a cycle.

use rayon::prelude::*;
use serde::Serialize;

use super::agreement::{replay_classified, AgreementSummary, ReplayedDisk};
use super::ensemble::{make_packing, Ensemble};
use super::progress::Progress;
use super::scenario::Scenario;
use crate::deposition::StrategyKind;
use crate::deposition::{EnvelopeDeposition, RigidBodyDeposition, RigidBodyParams};
use crate::draws::DrawSource;
use crate::error::{num, Error, Result};
use crate::geometry::for_each_close_pair;
use crate::geometry::Disk;
use crate::grading::Grading;
use crate::packing::Packing;
use crate::rng::{MiddleProduct, Seed};
use crate::validate::{check_geometry, unsupported_disks};
use crate::Mm;

/// Lid disks of the envelope in one grading's ensemble.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LidCount {
    /// The grading's name, as in the scenario.
    pub grading: String,
    /// Envelope packings of that grading.
    pub packings: usize,
    /// Particles in them.
    pub disks: usize,
    /// Envelope disks the disks before them cannot hold up.
    pub lids: usize,
    /// Of those, how many `check --physics` saw move (`None` when not run).
    pub confirmed_by_physics: Option<usize>,
    /// Envelope disks `check --physics` saw move in all (lids and their dependants).
    pub unstable_envelope: Option<usize>,
    /// The same for the fixed-pile rigid-body packings of the same draws (for contrast).
    pub unstable_rapier_fixed: Option<usize>,
}

/// A rigid-body probe with a deliberately bad setting.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolverProbe {
    /// The setting and the grading, e.g. `1/30 s, 30 Hz, grading A`.
    pub setting: String,
    /// Packings made (runs that stopped with an error are left out).
    pub packings: usize,
    /// Particles in them.
    pub disks: usize,
    /// Deepest disk–disk overlap, mm.
    pub max_overlap: Mm,
    /// Disk pairs overlapping by more than [`DEEP_OVERLAP`].
    pub deep_overlaps: usize,
    /// Disk pairs overlapping by more than half the smaller radius: one disk has passed into the
    /// other (tunnelling), not merely compressed a soft contact.
    pub interpenetrations: usize,
    /// Disks recorded as unsettled, over the packings.
    pub unsettled: usize,
    /// Runs that stopped with an error (a disk left the box, a non-finite position).
    pub errors: Vec<String>,
}

/// Both strategies on an extreme grading.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExtremeGrading {
    /// The extreme grading's classes, e.g. `2 mm 0.2 %, 50 mm 99.8 %`.
    pub grading: String,
    /// Largest over smallest diameter.
    pub size_ratio: f64,
    /// Particles of the envelope packings.
    pub envelope_disks: usize,
    /// Lid disks of the envelope packings: disks the disks before them cannot hold up.
    pub envelope_lids: usize,
    /// Particles of the rigid-body packings.
    pub rapier_disks: usize,
    /// Deepest disk–disk overlap of the rigid-body packings, mm.
    pub rapier_max_overlap: Mm,
    /// Disks of the rigid-body packings recorded as unsettled.
    pub rapier_unsettled: usize,
    /// Rapier replaying the envelope packings.
    pub agreement: AgreementSummary,
}

/// The middle-product generator over random seed pairs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GeneratorDegeneration {
    /// Seed pairs tried, drawn from pcg seed 0.
    pub seed_pairs: usize,
    /// Numbers a paper-sized packing draws.
    pub numbers_needed: u64,
    /// Pairs that degenerate within that many numbers (the failing number counted).
    pub degenerate_early: usize,
    /// Pairs that fell to 0 / entered a cycle within 200,000 numbers.
    pub fell_to_zero: usize,
    /// Pairs that entered a cycle within 200,000 numbers.
    pub cycled: usize,
    /// Median count of numbers before degeneration (over pairs that degenerate in the limit).
    pub median_life: Option<u64>,
    /// What `pack` says for the shortest-lived pair.
    pub example_error: Option<String>,
}

/// Report part 5: each failure mode, provoked on purpose and detected.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FailureModes {
    /// The envelope's lid disks, per grading of the ensemble.
    pub lids: Vec<LidCount>,
    /// Rapier with too coarse a time step and too soft contacts, on the scenario's first grading.
    pub coarse_solver: SolverProbe,
    /// Rapier with too small a step limit (`failures.short_max_steps`), on the scenario's first
    /// grading.
    pub short_step_limit: SolverProbe,
    /// Both strategies on the extreme grading.
    pub extreme: ExtremeGrading,
    /// The middle-product generator falling to 0 or into a cycle.
    pub generator: GeneratorDegeneration,
}

/// Counts the envelope's lid disks per grading of an ensemble.
pub(crate) fn lid_counts(scenario: &Scenario, ensemble: &Ensemble) -> Vec<LidCount> {
    scenario
        .gradings
        .iter()
        .map(|g| {
            let of = |s: StrategyKind| {
                ensemble
                    .records
                    .iter()
                    .filter(move |r| &r.grading == g && r.strategy == s)
            };
            let envelope: Vec<_> = of(StrategyKind::Envelope).collect();
            let confirmed = envelope.iter().try_fold(0, |acc, r| {
                let unstable = r.unstable.as_ref()?;
                Some(
                    acc + r
                        .unsupported
                        .iter()
                        .flatten()
                        .filter(|i| unstable.contains(i))
                        .count(),
                )
            });
            let unstable = |rs: Vec<&super::ensemble::RunRecord>| {
                (!rs.is_empty())
                    .then(|| {
                        rs.iter()
                            .map(|r| r.unstable.as_ref().map(Vec::len))
                            .sum::<Option<usize>>()
                    })
                    .flatten()
            };
            LidCount {
                grading: g.clone(),
                packings: envelope.len(),
                disks: envelope.iter().map(|r| r.particles).sum(),
                lids: envelope
                    .iter()
                    .flat_map(|r| r.unsupported.iter().flatten())
                    .count(),
                confirmed_by_physics: confirmed.filter(|_| !envelope.is_empty()),
                unstable_envelope: unstable(envelope.clone()),
                unstable_rapier_fixed: unstable(of(StrategyKind::RapierFixed).collect()),
            }
        })
        .collect()
}

fn probe(
    scenario: &Scenario,
    grading: &Grading,
    params: RigidBodyParams,
    setting: String,
    progress: &Progress,
) -> Result<SolverProbe> {
    let stop_rule = scenario.stop_rule();
    let mut result = SolverProbe {
        setting,
        packings: 0,
        disks: 0,
        max_overlap: 0.0,
        deep_overlaps: 0,
        interpenetrations: 0,
        unsettled: 0,
        errors: Vec::new(),
    };
    // The seeds in parallel (the phase would otherwise hold one thread), folded in order.
    let seeds: Vec<u64> = scenario.failures.seeds.seeds().collect();
    let packings: Vec<(u64, Result<Packing>)> = seeds
        .par_iter()
        .map(|&seed| {
            let packing = RigidBodyDeposition::new(params).and_then(|mut strategy| {
                make_packing(
                    &mut strategy,
                    grading,
                    Seed::Pcg(seed),
                    &scenario.box_spec,
                    &stop_rule,
                )
            });
            progress.tick();
            (seed, packing)
        })
        .collect();
    for (seed, packing) in packings {
        match packing {
            Ok(p) => {
                result.packings += 1;
                result.disks += p.particles.len();
                result.max_overlap = result.max_overlap.max(check_geometry(&p, 0.0).max_overlap);
                result.deep_overlaps += overlapping_pairs(&p, |_, _| DEEP_OVERLAP);
                result.interpenetrations += overlapping_pairs(&p, |a, b| 0.5 * a.r.min(b.r));
                result.unsettled += p.unsettled.len();
            }
            Err(e @ Error::Deposition { .. }) => result.errors.push(format!("seed {seed}: {e}")),
            Err(e) => return Err(e),
        }
    }
    Ok(result)
}

/// Disk pairs overlapping by more than `depth(a, b)`, mm.
fn overlapping_pairs(packing: &Packing, depth: impl Fn(&Disk, &Disk) -> Mm) -> usize {
    let disks = packing.disks();
    let mut n = 0;
    for_each_close_pair(&disks, 0.0, |i, j, gap| {
        if -gap > depth(&disks[i], &disks[j]) {
            n += 1;
        }
    });
    n
}

/// The longest life of a middle-product seed pair the failure study follows, numbers.
pub(crate) const KONISHI_LIFE_LIMIT: u64 = 200_000;

/// An overlap deep enough to count as a failure of a coarse solver, mm (five times the fixed
/// pile's bound).
pub const DEEP_OVERLAP: Mm = 0.1;

fn degeneration(settings: &super::scenario::FailureSettings) -> GeneratorDegeneration {
    const LIMIT: u64 = KONISHI_LIFE_LIMIT;
    // Seed pairs drawn from pcg seed 0: reproducible, and independent of the generator tested.
    let mut pairs = Seed::Pcg(0).generator();
    let seeds: Vec<(u32, u32)> = (0..settings.konishi_seed_pairs)
        .map(|_| {
            let mut draw = || (pairs.next_uniform().expect("pcg does not degenerate") * 1e6) as u32;
            (draw(), draw())
        })
        .collect();
    // Each pair's life (numbers, and whether it ended in a cycle), in the pairs' order.
    let ends: Vec<Option<(u64, bool)>> = seeds
        .par_iter()
        .map(|&(x0, x1)| {
            let mut g = MiddleProduct::new(x0, x1);
            match (0..LIMIT).find_map(|_| g.next_number().err()) {
                Some(Error::DegenerateGenerator { numbers, what, .. }) => {
                    Some((numbers, what.contains("cycle")))
                }
                _ => None,
            }
        })
        .collect();
    let mut lives = Vec::new();
    let (mut zero, mut cycle) = (0, 0);
    let mut shortest: Option<(u64, u32, u32)> = None;
    for (&(x0, x1), end) in seeds.iter().zip(ends) {
        if let Some((numbers, cycled)) = end {
            if cycled {
                cycle += 1;
            } else {
                zero += 1;
            }
            lives.push(numbers);
            if shortest.is_none_or(|s| numbers < s.0) {
                shortest = Some((numbers, x0, x1));
            }
        }
    }
    lives.sort_unstable();
    let example_error = shortest.and_then(|(_, x0, x1)| {
        let grading = Grading::preset("A").expect("preset");
        let seed = Seed::Konishi(x0, x1);
        let mut source = DrawSource::new(grading, seed, 250.0).ok()?;
        source
            .next_draws(settings.konishi_numbers_needed as usize / 2)
            .err()
            .map(|e| crate::io::command_line::flag_message(&e))
    });
    GeneratorDegeneration {
        seed_pairs: settings.konishi_seed_pairs,
        numbers_needed: settings.konishi_numbers_needed,
        degenerate_early: lives
            .iter()
            // `numbers` counts the failing number too: a pair that fails at the last number a
            // packing needs has failed that packing.
            .filter(|&&n| n <= settings.konishi_numbers_needed)
            .count(),
        fell_to_zero: zero,
        cycled: cycle,
        median_life: (!lives.is_empty()).then(|| lives[lives.len() / 2]),
        example_error,
    }
}

/// Runs every failure-mode probe of the scenario, as the progress phase `failures` (one unit per
/// probe packing, and one for the generator).
pub fn run_failures(
    scenario: &Scenario,
    ensemble: &Ensemble,
    progress: &Progress,
) -> Result<FailureModes> {
    let settings = &scenario.failures;
    progress.start("failures", 3 * settings.seeds.count + 1);
    let base = scenario.grading(&scenario.gradings[0])?;
    let coarse_solver = probe(
        scenario,
        &base,
        settings.coarse_solver.params(),
        format!("{}, grading {}", settings.coarse_solver.label(), base.name),
        progress,
    )?;
    let short_step_limit = probe(
        scenario,
        &base,
        RigidBodyParams {
            max_steps: settings.short_max_steps,
            ..RigidBodyParams::default()
        },
        format!(
            "max_steps {}, grading {}",
            settings.short_max_steps, base.name
        ),
        progress,
    )?;

    let extreme_grading = scenario.extreme_grading();
    let stop_rule = scenario.stop_rule();
    let (mut envelope_disks, mut envelope_lids, mut rapier_disks, mut rapier_unsettled) =
        (0, 0, 0, 0);
    let mut rapier_max_overlap: Mm = 0.0;
    let mut replayed = Vec::new();
    let seeds: Vec<u64> = settings.seeds.seeds().collect();
    let extremes: Vec<(Packing, Packing, Vec<ReplayedDisk>)> = seeds
        .par_iter()
        .map(|&seed| {
            let envelope = make_packing(
                &mut EnvelopeDeposition::default(),
                &extreme_grading,
                Seed::Pcg(seed),
                &scenario.box_spec,
                &stop_rule,
            )?;
            let mut rigid = RigidBodyDeposition::new(RigidBodyParams::default())?;
            let rapier = make_packing(
                &mut rigid,
                &extreme_grading,
                Seed::Pcg(seed),
                &scenario.box_spec,
                &stop_rule,
            )?;
            let mut rigid = RigidBodyDeposition::new(RigidBodyParams::default())?;
            let dx = crate::deposition::EnvelopeParams::default().dx;
            let replay = replay_classified(
                &mut rigid,
                StrategyKind::RapierFixed,
                &envelope,
                false,
                dx,
                0,
                seed,
            )?;
            progress.tick();
            Ok((envelope, rapier, replay))
        })
        .collect::<Result<_>>()?;
    for (envelope, rapier, replay) in extremes {
        envelope_disks += envelope.particles.len();
        envelope_lids += unsupported_disks(
            &envelope,
            crate::analysis::default_contact_tolerance(&envelope),
        )
        .len();
        rapier_disks += rapier.particles.len();
        rapier_unsettled += rapier.unsettled.len();
        rapier_max_overlap = rapier_max_overlap.max(check_geometry(&rapier, 0.0).max_overlap);
        replayed.extend(replay);
    }
    let diameters: Vec<Mm> = extreme_grading.classes.iter().map(|c| c.diameter).collect();
    let extreme = ExtremeGrading {
        grading: settings
            .extreme_grading
            .iter()
            .map(|&(d, p)| format!("{} mm {} %", num(d), num(p)))
            .collect::<Vec<_>>()
            .join(", "),
        size_ratio: diameters.last().copied().unwrap_or(1.0)
            / diameters.first().copied().unwrap_or(1.0),
        envelope_disks,
        envelope_lids,
        rapier_disks,
        rapier_max_overlap,
        rapier_unsettled,
        agreement: AgreementSummary::of(&replayed),
    };
    let generator = degeneration(settings);
    progress.tick();
    progress.finish();
    Ok(FailureModes {
        lids: lid_counts(scenario, ensemble),
        coarse_solver,
        short_step_limit,
        extreme,
        generator,
    })
}
