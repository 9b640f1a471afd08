//! What `settle` reports of its work, and what the driver and the replay add up.

use grainpack::deposition::{deposit_with, grid_limits, replay, start_index, Trial, REPLAY_FORMAT};
use grainpack::prelude::*;

use crate::common::pcg_draws;

/// Runs `kind` on preset A and returns the run and every trial the driver reported.
fn run(kind: StrategyKind, seed: u64) -> (Deposited, Vec<Trial>) {
    let mut strategy = kind.build_default().unwrap();
    let mut trials = Vec::new();
    let deposited = deposit_with(
        &mut strategy,
        &BoxSpec::default(),
        pcg_draws("A", seed),
        &StopRule::default(),
        &mut |t| trials.push(*t),
    )
    .unwrap();
    (deposited, trials)
}

#[test]
fn each_strategy_reports_the_work_it_does_and_no_other() {
    for kind in [
        StrategyKind::Envelope,
        StrategyKind::Rolling,
        StrategyKind::RapierFixed,
    ] {
        let (deposited, trials) = run(kind, 2);
        let work = deposited.work;
        match kind {
            StrategyKind::Envelope => {
                // At least the drop point and its two neighbours, for every trial.
                assert!(work.grid_points >= 3 * trials.len(), "{work:?}");
                assert_eq!((work.steps, work.events, work.nudges), (0, 0, 0));
            }
            StrategyKind::Rolling => {
                assert!(trials.iter().all(|t| t.rest.work.events >= 1), "{work:?}");
                assert_eq!((work.steps, work.grid_points, work.nudges), (0, 0, 0));
            }
            _ => {
                assert!(trials.iter().all(|t| t.rest.work.steps >= 1), "{work:?}");
                assert_eq!((work.events, work.grid_points), (0, 0));
            }
        }
    }
}

#[test]
fn a_run_adds_up_the_work_of_every_trial_kept_or_discarded() {
    let (deposited, trials) = run(StrategyKind::Rolling, 4);
    let packing = &deposited.packing;
    assert!(
        !packing.discarded.is_empty(),
        "the stop rule discards disks"
    );
    assert_eq!(trials.len(), packing.run.as_ref().unwrap().trials);
    let kept: Vec<usize> = trials.iter().filter(|t| t.kept).map(|t| t.draw).collect();
    let discarded: Vec<usize> = trials.iter().filter(|t| !t.kept).map(|t| t.draw).collect();
    assert_eq!(
        kept,
        packing.particles.iter().map(|p| p.draw).collect::<Vec<_>>()
    );
    assert_eq!(discarded, packing.discarded);
    let sum: Work = trials.iter().map(|t| t.rest.work).sum();
    assert_eq!(deposited.work, sum);
    assert!(sum.events > trials.len(), "some disks roll: {sum:?}");
}

#[test]
fn replaying_a_packing_repeats_the_work_of_its_kept_trials() {
    // Rolling on its own piles asks the very questions the run asked of its kept disks.
    let (deposited, trials) = run(StrategyKind::Rolling, 5);
    let kept: Work = trials.iter().filter(|t| t.kept).map(|t| t.rest.work).sum();
    let report = replay(&mut RollingDeposition::default(), &deposited.packing).unwrap();
    assert_eq!(report.work, kept);
    // The work is the caller's, not the replay file's.
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["format"], REPLAY_FORMAT);
    assert!(json.get("work").is_none(), "{json}");
}

#[test]
fn the_indexed_envelope_walk_evaluates_each_grid_point_once() {
    let (deposited, trials) = run(StrategyKind::Envelope, 6);
    let dx = EnvelopeParams::default().dx;
    let mut pile = Pile::empty(deposited.packing.box_spec);
    let mut checked = 0;
    for t in trials.iter().filter(|t| t.kept) {
        let p = deposited
            .packing
            .particles
            .iter()
            .find(|p| p.draw == t.draw)
            .unwrap();
        let limits = grid_limits(&pile.box_spec, p.r, dx).unwrap();
        let start = start_index(p.drop_x, dx, limits);
        let end = (t.rest.centre.x / dx).round() as i64;
        // The start and its two neighbours, then one new point per step, where in the box.
        let points = (start.min(end) - 1..=start.max(end) + 1)
            .filter(|m| (limits.0..=limits.1).contains(m))
            .count();
        assert_eq!(t.rest.work.grid_points, points, "draw {}", t.draw);
        pile.push(p.disk());
        checked += 1;
    }
    assert!(checked > 10);
}
