//! The moving pile (`--pile dynamic`): a type of its own beside the fixed-pile strategies, and
//! its record of where each disk first came to rest. Small piles keep these fast; no test
//! measures time.

use grainpack::deposition::{
    deposit, deposit_with, MovingPileDeposition, PileMode, Rest, RigidBodyDeposition,
    RigidBodyParams, Strategy, StrategyKind, StrategyParams, DEFAULT_SLEEP_SPEED,
    DEFAULT_WAKE_THRESHOLD, RIGID_BODY_OVERLAP_BOUND,
};
use grainpack::draws::Draw;
use grainpack::packing::BoxSpec;
use grainpack::validate::check_geometry;
use grainpack::Parameter;

use crate::common::{pcg_draws, up_to};

#[test]
fn the_fixed_pile_rigid_body_strategy_refuses_to_be_built_as_a_moving_pile() {
    let err = RigidBodyDeposition::new(RigidBodyParams {
        pile: PileMode::Dynamic,
        ..RigidBodyParams::default()
    })
    .err()
    .expect("a fixed-pile strategy with a dynamic pile is refused");
    assert_eq!(err.parameter(), Some(Parameter::Pile));
    assert!(err.to_string().contains("MovingPileDeposition"), "{err}");
}

#[test]
fn the_registry_builds_the_moving_pile_from_its_name_and_records_it_as_dynamic() {
    let moving = "rapier-dynamic".parse::<StrategyKind>().unwrap();
    let strategy = moving.build(&StrategyParams::default()).unwrap();
    assert_eq!(strategy.name(), "rapier");
    assert_eq!(strategy.parameters()["pile"], "dynamic");
    // Built directly from the fixed-pile defaults it is a moving pile all the same.
    let direct = MovingPileDeposition::new(RigidBodyParams::default()).unwrap();
    assert_eq!(direct.params().pile, PileMode::Dynamic);
}

#[test]
fn the_registry_builds_a_moving_pile_exactly_for_the_kind_that_moves_its_pile() {
    for kind in StrategyKind::ALL {
        let strategy = kind.build_default().unwrap();
        let moving = matches!(strategy, Strategy::MovingPile(_));
        // LAMMPS' moving pile is a type of its own.
        let lammps = matches!(strategy, Strategy::Lammps(_));
        assert_eq!(moving || lammps, kind.moves_pile(), "{kind}");
        assert_eq!(strategy.moving_pile().is_some(), moving, "{kind}");
        assert_eq!(strategy.lammps().is_some(), lammps, "{kind}");
    }
}

/// The rests of the kept trials, as the driver reported them while it ran.
fn kept_rests(strategy: &mut Strategy, preset: &str, n: usize) -> (Vec<Rest>, Vec<(f64, f64)>) {
    let mut rests = Vec::new();
    let deposited = deposit_with(
        strategy,
        &BoxSpec::default(),
        pcg_draws(preset, 2),
        &up_to(n),
        &mut |trial| {
            if trial.kept {
                rests.push(trial.rest);
            }
        },
    )
    .unwrap();
    let ended = deposited
        .packing
        .particles
        .iter()
        .map(|p| (p.x, p.y))
        .collect();
    (rests, ended)
}

#[test]
fn a_fixed_pile_strategy_leaves_every_disk_where_it_came_to_rest() {
    for kind in StrategyKind::ALL.into_iter().filter(|k| !k.moves_pile()) {
        let mut strategy = kind.build_default().unwrap();
        let (rests, ended) = kept_rests(&mut strategy, "B", 12);
        let rested: Vec<(f64, f64)> = rests.iter().map(|r| (r.centre.x, r.centre.y)).collect();
        assert_eq!(rested, ended, "{kind}");
    }
}

#[test]
fn a_moving_pile_records_where_each_disk_first_came_to_rest_and_how_far_it_moved_since() {
    let mut strategy = StrategyKind::RapierDynamic.build_default().unwrap();
    let (rests, ended) = kept_rests(&mut strategy, "B", 12);
    let moving = strategy.moving_pile().unwrap();
    // The record is what the settle step returned for each kept disk, in packing order.
    assert_eq!(moving.first_rest(), &rests[..]);
    // Each displacement is the distance from the first rest to where the packing has the disk.
    let moved = moving.displacements();
    assert_eq!(moved.len(), ended.len());
    for ((d, rest), (x, y)) in moved.iter().zip(&rests).zip(&ended) {
        assert!((d - (x - rest.centre.x).hypot(y - rest.centre.y)).abs() < 1e-12);
    }
    // Frictionless, later disks push earlier ones along the floor: the pile moved.
    assert!(moved.iter().any(|&d| d > 0.01), "{moved:?}");
    // A second run starts from an empty pile and a fresh record.
    let again = kept_rests(&mut strategy, "B", 12);
    assert_eq!(again.0, rests);
}

fn with_threshold(tau: f64) -> MovingPileDeposition {
    MovingPileDeposition::new(RigidBodyParams {
        wake_threshold: Some(tau),
        ..RigidBodyParams::default()
    })
    .unwrap()
}

fn dropped(disks: &[(f64, f64)]) -> impl Iterator<Item = grainpack::error::Result<Draw>> + '_ {
    disks
        .iter()
        .map(|&(diameter, drop_x)| Ok(Draw { diameter, drop_x }))
}

#[test]
fn the_wake_threshold_and_the_sleep_speed_must_be_non_negative_numbers_and_errors_name_them() {
    type Set = fn(&mut RigidBodyParams, f64);
    type Get = fn(&RigidBodyParams) -> Option<f64>;
    let fields: [(&str, Set, Get, f64); 2] = [
        (
            "wake_threshold",
            |p, v| p.wake_threshold = Some(v),
            |p| p.wake_threshold,
            DEFAULT_WAKE_THRESHOLD,
        ),
        (
            "sleep_speed",
            |p, v| p.sleep_speed = Some(v),
            |p| p.sleep_speed,
            DEFAULT_SLEEP_SPEED,
        ),
    ];
    // Not given, the moving pile takes the default and records it; a fixed pile records none.
    let moving = MovingPileDeposition::new(RigidBodyParams::default()).unwrap();
    let fixed = StrategyKind::RapierFixed.build_default().unwrap();
    for (name, set, get, default) in fields {
        for v in [-0.5, -0.1, f64::NAN, f64::INFINITY] {
            let mut params = RigidBodyParams::default();
            set(&mut params, v);
            let err = MovingPileDeposition::new(params)
                .err()
                .unwrap_or_else(|| panic!("{name} = {v} was accepted"));
            let parameter = err.parameter().map(|p| p.to_string());
            assert_eq!(parameter.as_deref(), Some(name), "{err}");
        }
        assert_eq!(get(moving.params()), Some(default), "{name}");
        assert_eq!(moving.parameters()[name], default, "{name}");
        assert!(fixed.parameters().get(name).is_none(), "{name}");
    }
}

#[test]
fn a_disk_far_from_where_later_disks_fall_is_never_simulated_again() {
    let box_spec = BoxSpec {
        width: 1000.0,
        height: 200.0,
        overfill: 10.0,
    };
    // One disk at the left, then a heap at the right, 600 mm away.
    let mut disks = vec![(20.0, 100.0)];
    disks.extend((0..12).map(|i| (16.0 + (i % 3) as f64 * 4.0, 700.0 + (i % 4) as f64 * 9.0)));
    for (tau, woken) in [(DEFAULT_WAKE_THRESHOLD, 0), (0.0, disks.len() - 1)] {
        let mut moving = with_threshold(tau);
        let packing =
            deposit(&mut moving, &box_spec, dropped(&disks), &up_to(disks.len())).unwrap();
        assert_eq!(packing.particles.len(), disks.len());
        assert_eq!(moving.wakes()[0], woken, "τ = {tau}");
        // The heap's disks disturbed one another: the awake set grew beyond the new disk.
        if tau > 0.0 {
            assert!(
                moving.wakes()[1..].iter().any(|&w| w > 0),
                "{:?}",
                moving.wakes()
            );
        }
    }
}

#[test]
fn the_awake_set_pile_rests_where_the_reference_does_when_nothing_else_is_disturbed() {
    let box_spec = BoxSpec {
        width: 400.0,
        height: 100.0,
        overfill: 10.0,
    };
    // Three disks apart on the floor, then a small one onto the middle one: it rolls off to the
    // floor beside it, pushing nothing far away.
    let disks = [(20.0, 60.0), (20.0, 200.0), (20.0, 340.0), (8.0, 203.0)];
    let run = |tau: f64| {
        let mut moving = with_threshold(tau);
        let packing = deposit(&mut moving, &box_spec, dropped(&disks), &up_to(4)).unwrap();
        (packing, moving.first_rest().to_vec())
    };
    // The small disk weighs 0.16 of the middle one: τ = 0.1 wakes the middle one, the default
    // 0.5 does not (it stays where it rested, below the threshold).
    let ((awake, awake_rests), (reference, reference_rests)) = (run(0.1), run(0.0));
    let (unwoken, _) = run(DEFAULT_WAKE_THRESHOLD);
    assert_eq!(unwoken.particles[1].x, 200.0);
    assert_eq!(awake.particles.len(), 4);
    // The outer disks, never touched, rest where they first came to rest in both: single-precision
    // worlds about different origins agree to within 1e-4 mm. The middle disk, pushed aside by
    // the small one, and the small one agree to within 0.01 mm (the reference simulates both in
    // one world from the first step, the awake set wakes the middle one within 8 steps).
    for (i, tolerance) in [(0, 1e-4), (2, 1e-4), (1, 0.01), (3, 0.01)] {
        let (a, b) = (&awake.particles[i], &reference.particles[i]);
        assert!(
            (a.x - b.x).abs() < tolerance && (a.y - b.y).abs() < tolerance,
            "{a:?} {b:?}"
        );
        let (a, b) = (&awake_rests[i], &reference_rests[i]);
        assert!(
            (a.centre.x - b.centre.x).abs() < tolerance
                && (a.centre.y - b.centre.y).abs() < tolerance,
            "{a:?} {b:?}"
        );
        assert!(a.settled && b.settled);
    }
    assert!(
        (reference.particles[1].x - reference_rests[1].centre.x).abs() > 0.1,
        "the middle disk was pushed"
    );
    // The small disk did not stay on top.
    assert!(awake.particles[3].y < 20.0, "{:?}", awake.particles[3]);
}

#[test]
fn the_awake_set_pile_keeps_its_overlaps_within_the_rigid_body_bound() {
    for (preset, seed) in [("A", 1), ("B", 3), ("C", 2)] {
        let mut moving = with_threshold(DEFAULT_WAKE_THRESHOLD);
        let packing = deposit(
            &mut moving,
            &BoxSpec::default(),
            pcg_draws(preset, seed),
            &up_to(25),
        )
        .unwrap();
        let geometry = check_geometry(&packing, RIGID_BODY_OVERLAP_BOUND);
        assert!(
            geometry.max_overlap <= RIGID_BODY_OVERLAP_BOUND,
            "{preset} seed {seed}: {}",
            geometry.max_overlap
        );
        assert!(packing.unsettled.is_empty(), "{preset} seed {seed}");
    }
}

/// Every trial's rest of a moving pile on `preset`'s draws, with `params`.
fn trial_rests(params: RigidBodyParams, preset: &str, n: usize) -> Vec<Rest> {
    let mut moving = MovingPileDeposition::new(params).unwrap();
    let mut rests = Vec::new();
    deposit_with(
        &mut moving,
        &BoxSpec::default(),
        pcg_draws(preset, 3),
        &up_to(n),
        &mut |trial| rests.push(trial.rest),
    )
    .unwrap();
    rests
}

#[test]
fn a_settle_ends_once_its_awake_disks_are_slow_under_a_steady_load_though_they_still_creep() {
    // A quiet test no moving disk passes (not a micrometre in a window): only the calm test
    // (slower than the sleep speed, its contact forces steady) can end a settle.
    let strict = RigidBodyParams {
        settle_distance: 0.0,
        settle_speed: 0.0,
        max_steps: 3000,
        ..RigidBodyParams::default()
    };
    let calm = trial_rests(strict, "B", 8);
    assert!(
        calm.iter().all(|r| r.settled && r.work.steps < 3000),
        "{calm:?}"
    );
    // With the sleep speed 0 nothing is calm: every settle but those the quiet test ends runs
    // to the step limit.
    let never = trial_rests(
        RigidBodyParams {
            sleep_speed: Some(0.0),
            ..strict
        },
        "B",
        8,
    );
    assert!(
        never.iter().any(|r| !r.settled && r.work.steps == 3000),
        "{never:?}"
    );
}

#[test]
fn woken_disks_that_no_longer_touch_the_new_disk_go_back_to_sleep_and_cost_no_more_steps() {
    let box_spec = BoxSpec {
        width: 1000.0,
        height: 200.0,
        overfill: 10.0,
    };
    // A heap at the right, then disks far from it at the left: the heap's late disks wake
    // disks that come to rest away from the falling one.
    let mut disks: Vec<(f64, f64)> = (0..14)
        .map(|i| (16.0 + (i % 3) as f64 * 4.0, 700.0 + (i % 4) as f64 * 9.0))
        .collect();
    disks.extend((0..4).map(|i| (20.0, 100.0 + 30.0 * i as f64)));
    let cost = |sleep_speed: f64| {
        let mut moving = MovingPileDeposition::new(RigidBodyParams {
            sleep_speed: Some(sleep_speed),
            ..RigidBodyParams::default()
        })
        .unwrap();
        let mut body_steps = 0;
        deposit_with(
            &mut moving,
            &box_spec,
            dropped(&disks),
            &up_to(disks.len()),
            &mut |trial| body_steps += trial.rest.work.body_steps,
        )
        .unwrap();
        body_steps
    };
    let (asleep, awake) = (cost(DEFAULT_SLEEP_SPEED), cost(0.0));
    assert!(asleep < awake, "{asleep} body steps against {awake}");
}

/// A row of four 20 mm disks on the floor of a box about 80 mm wide, with the gaps `gaps` (mm:
/// at each wall, then between the disks), a 10 mm disk resting on the first two, then a
/// 20 mm disk dropped into the pocket of the second and third, which it wakes (its force on
/// each, 0.58 of their weight, is over τ = 0.5). Returns each disk's wakes.
fn row_under_a_small_disk(friction: f64, gaps: [f64; 4]) -> Vec<usize> {
    let mut x = gaps[0] + 10.0;
    let mut row = Vec::new();
    for g in &gaps[1..] {
        row.push(x);
        x += 20.0 + g;
    }
    row.push(x);
    let width = x + 10.0 + gaps[0];
    let mut disks: Vec<(f64, f64)> = row.iter().map(|&x| (20.0, x)).collect();
    disks.push((10.0, (row[0] + row[1]) / 2.0));
    disks.push((20.0, (row[1] + row[2]) / 2.0));
    let box_spec = BoxSpec {
        width,
        height: 200.0,
        overfill: 10.0,
    };
    let mut moving = MovingPileDeposition::new(RigidBodyParams {
        friction,
        ..RigidBodyParams::default()
    })
    .unwrap();
    let packing = deposit(&mut moving, &box_spec, dropped(&disks), &up_to(disks.len())).unwrap();
    assert_eq!(packing.particles.len(), disks.len());
    assert!(packing.unsettled.is_empty());
    moving.wakes().to_vec()
}

#[test]
fn a_disk_woken_under_a_sleeping_disk_that_does_not_move_does_not_wake_the_disk_above_it() {
    // With friction the floor holds the woken second disk where it was (it moves micrometres):
    // the small disk on it keeps its support. To the solver the sleeping small disk is a fixed
    // ceiling, so its force on the woken disk falls from 0.67 of its weight to about 0; that
    // fall woke it, and in a wide pile the disks above it in turn.
    let wakes = row_under_a_small_disk(0.5, [0.005, 0.01, 0.01, 0.01]);
    assert_eq!(wakes[1..3], [1, 1], "{wakes:?}");
    assert_eq!(wakes[4], 0, "{wakes:?}");
}

#[test]
fn a_woken_disk_that_moves_wakes_the_disk_resting_on_it() {
    // Frictionless, with 0.2 mm between the first two disks, the new disk pushes the second
    // one that far along the floor, under the small disk, which is woken and moves.
    let wakes = row_under_a_small_disk(0.0, [0.0, 0.2, 0.0, 0.0]);
    assert!(wakes[1] >= 1 && wakes[4] >= 1, "{wakes:?}");
}

/// The moving pile's defaults with the load test on ([`RigidBodyParams::carry_load`]).
fn carrying_load() -> RigidBodyParams {
    RigidBodyParams {
        carry_load: true,
        ..RigidBodyParams::default()
    }
}

/// A row of four 20 mm disks 0.01 mm apart on the floor of a box 0.02 mm wider at each wall
/// (neither the walls nor the neighbours touch them), two 20 mm disks in the pockets of the
/// first three, then, if given, a disk (diameter, dropped at a row disk's centre plus an
/// offset, mm). Returns each disk's wakes.
fn two_disks_on_a_row_then(last: Option<(f64, usize, f64)>) -> Vec<usize> {
    let row: Vec<f64> = (0..4).map(|i| 10.02 + 20.01 * i as f64).collect();
    let mut disks: Vec<(f64, f64)> = row.iter().map(|&x| (20.0, x)).collect();
    disks.push((20.0, (row[0] + row[1]) / 2.0));
    disks.push((20.0, (row[1] + row[2]) / 2.0));
    if let Some((diameter, at, offset)) = last {
        disks.push((diameter, row[at] + offset));
    }
    let box_spec = BoxSpec {
        width: row[3] + 10.02,
        height: 200.0,
        overfill: 10.0,
    };
    let mut moving = MovingPileDeposition::new(carrying_load()).unwrap();
    let packing = deposit(&mut moving, &box_spec, dropped(&disks), &up_to(disks.len())).unwrap();
    assert_eq!(packing.particles.len(), disks.len());
    assert!(packing.unsettled.is_empty());
    let geometry = check_geometry(&packing, RIGID_BODY_OVERLAP_BOUND);
    assert!(
        geometry.max_overlap <= RIGID_BODY_OVERLAP_BOUND,
        "{}",
        geometry.max_overlap
    );
    moving.wakes().to_vec()
}

#[test]
fn a_sleeping_disk_whose_supports_carry_an_added_load_stays_asleep() {
    // A 40 mm disk, four times their weight, in the pocket between the two upper disks: 2.1
    // of a weight on each (over τ = 0.5), but 13° from the vertical, inside the 60° between
    // the normals of the two floor disks each rests on. Without the load test it wakes both.
    let before = two_disks_on_a_row_then(None);
    let after = two_disks_on_a_row_then(Some((40.0, 1, 0.0)));
    assert_eq!(after[4..6], before[4..6], "{before:?} then {after:?}");
}

#[test]
fn a_sleeping_disk_whose_supports_cannot_carry_an_added_load_wakes() {
    // A 20 mm disk dropped at the row's last disk comes to rest on it and its neighbour and
    // pushes it sideways, which only the floor holds: frictionless, the floor cannot carry it.
    let before = two_disks_on_a_row_then(None);
    let after = two_disks_on_a_row_then(Some((20.0, 3, -5.0)));
    assert!(after[3] > before[3], "{before:?} then {after:?}");
}

#[test]
fn with_the_load_test_each_disk_of_a_wide_pile_is_woken_about_once_whatever_the_pile_holds() {
    // Each new disk's load is carried down its force chains to the floor; a sleeping disk that
    // can carry it where it is stays asleep, so a disk wakes about once, when it is buried.
    // Without the load test (A pcg seed 1, 100 disks, 1 m box): 6.2 wakes per disk on average,
    // 94 times the body steps in the last tenth of the disks as in the first.
    let box_spec = BoxSpec {
        width: 1000.0,
        height: 1e6,
        ..BoxSpec::default()
    };
    let draws = grainpack::draws::DrawSource::new(
        grainpack::grading::Grading::preset("A").unwrap(),
        grainpack::rng::Seed::Pcg(1),
        box_spec.width,
    )
    .unwrap();
    let mut moving = MovingPileDeposition::new(carrying_load()).unwrap();
    let mut body_steps = Vec::new();
    deposit_with(&mut moving, &box_spec, draws, &up_to(100), &mut |trial| {
        body_steps.push(trial.rest.work.body_steps)
    })
    .unwrap();
    let wakes = moving.wakes();
    let mean = wakes.iter().sum::<usize>() as f64 / wakes.len() as f64;
    assert!(mean < 2.5, "{mean} wakes per disk");
    let tenth = body_steps.len() / 10;
    let (first, last): (usize, usize) = (
        body_steps[..tenth].iter().sum(),
        body_steps[body_steps.len() - tenth..].iter().sum(),
    );
    assert!(last < 10 * first, "{last} body steps against {first}");
}

#[test]
fn with_the_load_test_no_floor_disk_is_squeezed_into_its_neighbour_under_a_wedge() {
    // A pcg seed 9 on the paper's box, frictionless: without the load test a floor disk is
    // left 0.21 mm into its neighbour (in a 300-disk pile in a 1 m box, 12.2 mm), the awake
    // disks squeezed under the pile's load into a wedge of fixed ones. With it a sleeping disk
    // that carries its added load stays where it is and passes no load down.
    let mut moving = MovingPileDeposition::new(carrying_load()).unwrap();
    let packing = deposit(
        &mut moving,
        &BoxSpec::default(),
        pcg_draws("A", 9),
        &grainpack::deposition::StopRule::default(),
    )
    .unwrap();
    let geometry = check_geometry(&packing, RIGID_BODY_OVERLAP_BOUND);
    assert!(
        geometry.max_overlap <= RIGID_BODY_OVERLAP_BOUND,
        "{}",
        geometry.max_overlap
    );
}
