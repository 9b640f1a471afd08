//! The moving pile (`--pile dynamic`): a type of its own beside the fixed-pile strategies, and
//! its record of where each disk first came to rest. Small piles keep these fast; no test
//! measures time.

use grainpack::deposition::{
    deposit, MovingPileDeposition, PileMode, RigidBodyDeposition, RigidBodyParams, StopRule,
    StrategyKind, StrategyParams,
};
use grainpack::draws::DrawSource;
use grainpack::grading::Grading;
use grainpack::packing::BoxSpec;
use grainpack::rng::{RngKind, Seed};

fn draws(preset: &str, seed: u64) -> DrawSource {
    let width = BoxSpec::default().width;
    DrawSource::new(
        Grading::preset(preset).unwrap(),
        RngKind::Pcg,
        Seed::Pcg(seed),
        width,
    )
    .unwrap()
}

fn up_to(n: usize) -> StopRule {
    StopRule {
        max_particles: Some(n),
        ..StopRule::default()
    }
}

#[test]
fn the_fixed_pile_rigid_body_strategy_refuses_to_be_built_as_a_moving_pile() {
    let err = RigidBodyDeposition::new(RigidBodyParams {
        pile: PileMode::Dynamic,
        ..RigidBodyParams::default()
    })
    .err()
    .expect("a fixed-pile strategy with a dynamic pile is refused");
    assert_eq!(err.parameter(), Some("pile"));
    assert!(err.to_string().contains("MovingPileDeposition"), "{err}");
}

#[test]
fn the_registry_builds_the_moving_pile_from_its_name_and_records_it_as_dynamic() {
    let moving = StrategyKind::from_name("rapier-dynamic").unwrap();
    let strategy = moving.build(&StrategyParams::default()).unwrap();
    assert_eq!(strategy.name(), "rapier");
    assert_eq!(strategy.parameters()["pile"], "dynamic");
    // Built directly from the fixed-pile defaults it is a moving pile all the same.
    let direct = MovingPileDeposition::new(RigidBodyParams::default()).unwrap();
    assert_eq!(direct.params().pile, PileMode::Dynamic);
}

#[test]
fn a_moving_pile_records_where_each_disk_first_came_to_rest_and_how_far_it_moved_since() {
    let mut moving = MovingPileDeposition::new(RigidBodyParams::default()).unwrap();
    let packing = deposit(&mut moving, BoxSpec::default(), draws("B", 2), &up_to(12)).unwrap();
    let first = moving.first_rest();
    assert_eq!(first.len(), packing.particles.len());
    // The first disk came to rest on the bare floor below its drop point.
    let p0 = &packing.particles[0];
    assert!((first[0].y - p0.r).abs() < 0.01, "{:?}", first[0]);
    let x0 = BoxSpec::default().clamp_to_walls(p0.drop_x, p0.r);
    assert!((first[0].x - x0).abs() < 0.01, "{:?}", first[0]);
    // Each displacement is the distance from the first rest to where the packing has the disk.
    let moved = moving.displacements();
    assert_eq!(moved.len(), packing.particles.len());
    for ((d, rest), p) in moved.iter().zip(first).zip(&packing.particles) {
        assert!((d - (p.x - rest.x).hypot(p.y - rest.y)).abs() < 1e-9);
    }
    // Frictionless, later disks push earlier ones along the floor: the pile moved.
    assert!(moved.iter().any(|&d| d > 0.01), "{moved:?}");
}
