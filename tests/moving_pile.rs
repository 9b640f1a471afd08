//! The moving pile (`--pile dynamic`): a type of its own beside the fixed-pile strategies, and
//! its record of where each disk first came to rest. Small piles keep these fast; no test
//! measures time.

use grainpack::deposition::{
    deposit_with, MovingPileDeposition, PileMode, Rest, RigidBodyDeposition, RigidBodyParams,
    Strategy, StrategyKind, StrategyParams,
};
use grainpack::packing::BoxSpec;

use crate::common::{pcg_draws, up_to};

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
fn the_registry_builds_a_moving_pile_exactly_for_the_kind_that_moves_its_pile() {
    for kind in StrategyKind::ALL {
        let strategy = kind.build_default().unwrap();
        let moving = matches!(strategy, Strategy::MovingPile(_));
        assert_eq!(moving, kind.moves_pile(), "{kind}");
        assert_eq!(strategy.moving_pile().is_some(), moving, "{kind}");
    }
}

/// The rests of the kept trials, as the driver reported them while it ran.
fn kept_rests(strategy: &mut Strategy, preset: &str, n: usize) -> (Vec<Rest>, Vec<(f64, f64)>) {
    let mut rests = Vec::new();
    let deposited = deposit_with(
        strategy,
        BoxSpec::default(),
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
        let rested: Vec<(f64, f64)> = rests.iter().map(|r| (r.x, r.y)).collect();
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
        assert!((d - (x - rest.x).hypot(y - rest.y)).abs() < 1e-12);
    }
    // Frictionless, later disks push earlier ones along the floor: the pile moved.
    assert!(moved.iter().any(|&d| d > 0.01), "{moved:?}");
    // A second run starts from an empty pile and a fresh record.
    let again = kept_rests(&mut strategy, "B", 12);
    assert_eq!(again.0, rests);
}
