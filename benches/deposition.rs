//! Cost per disk of the rapier strategy as the pile grows (`cargo bench --bench deposition`).
//!
//! Placing one disk should cost no more with 5,000 disks deposited than with none
//! ("model no more than a scene needs"): each disk falls in a local world holding only the
//! settled disks near it, as parentless colliders outside the solver's active set, and only the
//! falling disk is simulated. This deposits 5,500 disks of
//! grading A in a box 5,000 mm wide (tall enough that none is discarded) and prints the time and
//! steps per disk for the first 500 and for disks 5,000–5,500, then the same drop beside piles of
//! 0, 5,000 and 20,000 disks (the scene held constant). Plain `Instant` timing, one run.

use std::time::{Duration, Instant};

use grainpack::deposition::{
    crest_nudge_direction, deposit_with, Deposition, Pile, RigidBodyDeposition, RigidBodyParams,
    StopRule, Trial,
};
use grainpack::draws::DrawSource;
use grainpack::grading::Grading;
use grainpack::packing::BoxSpec;
use grainpack::rng::Seed;

/// Each trial's time (the clock read as the driver ends each one) and steps, with the crest
/// nudges given and the trials that needed one.
#[derive(Default)]
struct TrialClock {
    per_disk: Vec<(Duration, usize)>,
    nudges: usize,
    nudged_trials: usize,
}

impl TrialClock {
    /// Runs `strategy` through the driver, timing each trial from the end of the one before.
    fn deposit(
        &mut self,
        strategy: &mut dyn Deposition,
        box_spec: BoxSpec,
        draws: DrawSource,
        stop: &StopRule,
    ) -> grainpack::packing::Packing {
        let mut last = Instant::now();
        let mut on_trial = |trial: &Trial| {
            let now = Instant::now();
            let work = trial.rest.work;
            self.per_disk.push((now - last, work.steps));
            self.nudges += work.nudges;
            self.nudged_trials += usize::from(work.nudges > 0);
            last = now;
        };
        deposit_with(strategy, &box_spec, draws, stop, &mut on_trial)
            .expect("runs")
            .packing
    }
}

fn main() {
    paper_box();
    wide_box();
    same_drop_beside_a_growing_pile();
}

/// The same drop (a 20 mm disk onto the bare floor) beside a block of N settled disks it never
/// touches: the cost of one drop with the scene held constant, so only the pile's size varies.
fn same_drop_beside_a_growing_pile() {
    let box_spec = BoxSpec {
        width: 5_000.0,
        height: 3_000.0,
        overfill: 10.0,
    };
    for n in [0usize, 5_000, 20_000] {
        let disks = (0..n).map(|k| {
            let (i, j) = ((k % 100) as f64, (k / 100) as f64);
            grainpack::geometry::Disk::new(2_610.0 + 20.0 * i, 10.0 + 20.0 * j, 10.0)
        });
        let pile = Pile::from_disks(box_spec, disks);
        let mut strategy = RigidBodyDeposition::new(RigidBodyParams::default()).expect("valid");
        strategy.settle(&pile, 10.0, 100.0).expect("settles");
        let (start, mut steps) = (Instant::now(), 0);
        for k in 0..100 {
            steps += strategy
                .settle(&pile, 10.0, 100.0 + k as f64)
                .expect("settles")
                .work
                .steps;
        }
        let time = start.elapsed().as_secs_f64();
        println!(
            "rapier, one drop beside {n:>6} settled disks: {:.1} µs per drop, {:.2} µs per step",
            time * 1e4,
            time * 1e6 / steps as f64
        );
    }
}

/// The paper's 250 × 125 mm box, presets A–C, 20 seeds each: time and steps per trial, with the
/// crest nudge (default) and without (`crest_nudge` 0, which accepts crest balances).
fn paper_box() {
    for (preset, crest_nudge) in ["A", "B", "C"]
        .into_iter()
        .flat_map(|p| [(p, RigidBodyParams::default().crest_nudge), (p, 0.0)])
    {
        let params = RigidBodyParams {
            crest_nudge,
            ..RigidBodyParams::default()
        };
        let mut strategy = RigidBodyDeposition::new(params).expect("valid");
        let mut timed = TrialClock::default();
        let (mut max_overlap, mut on_crest): (f64, usize) = (0.0, 0);
        for seed in 1..=20 {
            let box_spec = BoxSpec::default();
            let source = DrawSource::new(
                Grading::preset(preset).expect("preset"),
                Seed::Pcg(seed),
                box_spec.width,
            )
            .expect("draws");
            let packing = timed.deposit(&mut strategy, box_spec, source, &StopRule::default());
            let report = grainpack::validate::check_geometry(&packing, 0.02);
            max_overlap = max_overlap.max(report.max_overlap);
            // Rests the settle's crest test would nudge, on the disks before each.
            on_crest += (0..packing.particles.len())
                .filter(|&i| {
                    let pile = Pile::from_packing_prefix(&packing, i);
                    crest_nudge_direction(&packing.particles[i].disk(), &pile).is_some()
                })
                .count();
        }
        let time: Duration = timed.per_disk.iter().map(|(t, _)| *t).sum();
        let steps: usize = timed.per_disk.iter().map(|(_, s)| *s).sum();
        let k = timed.per_disk.len() as f64;
        println!(
            "rapier, paper box, preset {preset}, 20 seeds, crest_nudge {crest_nudge}: {:.3} ms per trial, {:.0} steps per trial, max overlap {:.4} mm, {} rests on a crest, {} nudges in {} of {} trials",
            time.as_secs_f64() * 1e3 / k,
            steps as f64 / k,
            max_overlap,
            on_crest,
            timed.nudges,
            timed.nudged_trials,
            timed.per_disk.len()
        );
    }
}

fn wide_box() {
    let n = 5_500;
    let box_spec = BoxSpec {
        width: 5_000.0,
        height: 3_000.0,
        overfill: 10.0,
    };
    let source = DrawSource::new(
        Grading::preset("A").expect("preset A"),
        Seed::Pcg(1),
        box_spec.width,
    )
    .expect("draws");
    let mut strategy =
        RigidBodyDeposition::new(RigidBodyParams::default()).expect("defaults are valid");
    let mut timed = TrialClock::default();
    let stop = StopRule {
        max_discards: 10,
        max_particles: Some(n),
    };
    let start = Instant::now();
    let packing = timed.deposit(&mut strategy, box_spec, source, &stop);
    let total = start.elapsed();
    assert!(packing.discarded.is_empty(), "the box is tall enough");
    let report = |label: &str, range: std::ops::Range<usize>| {
        let slice = &timed.per_disk[range];
        let time: Duration = slice.iter().map(|(t, _)| *t).sum();
        let steps: usize = slice.iter().map(|(_, s)| *s).sum();
        let k = slice.len() as f64;
        println!(
            "rapier, {label}: {:.3} ms per disk, {:.0} steps per disk, {:.2} µs per step",
            time.as_secs_f64() * 1e3 / k,
            steps as f64 / k,
            time.as_secs_f64() * 1e6 / steps as f64
        );
    };
    println!(
        "{} disks in a {} mm box in {:.1} s ({} unsettled)",
        packing.particles.len(),
        box_spec.width,
        total.as_secs_f64(),
        packing.unsettled.len()
    );
    report("disks 0-500", 0..500);
    report("disks 5,000-5,500", 5_000..n);
}
