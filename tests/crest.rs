//! Unstable balances: a disk on the very top of a single support (a crest), which any real
//! disturbance topples. `check --physics` nudges each disk to find one; the rapier strategy's
//! settle test nudges a disk off one rather than accept it as rest.

use std::process::Command;

use grainpack::deposition::{
    crest_nudge_direction, deposit, Deposition, Pile, PileMode, RigidBodyDeposition,
    RigidBodyParams, StopRule,
};
use grainpack::draws::DrawSource;
use grainpack::geometry::Disk;
use grainpack::grading::Grading;
use grainpack::packing::{BoxSpec, Packing};
use grainpack::rng::Seed;
use grainpack::validate::{check_physics, PhysicsCheckParams};

use crate::common::{hand_built, words};

/// The wall column: a disk clamped to x = r by the wall rule on a same-size disk at x = r.
const WALL_COLUMN: [(f64, f64, f64); 2] = [(10.0, 10.0, 10.0), (10.0, 30.0, 10.0)];
/// A disk exactly on top of another in the middle of the floor.
const MID_COLUMN: [(f64, f64, f64); 2] = [(100.0, 10.0, 10.0), (100.0, 30.0, 10.0)];

fn fixed(nudge: f64) -> PhysicsCheckParams {
    PhysicsCheckParams {
        pile: PileMode::Fixed,
        nudge,
        ..PhysicsCheckParams::default()
    }
}

#[test]
fn check_physics_reports_a_disk_balanced_on_a_crest_as_unstable() {
    for column in [WALL_COLUMN, MID_COLUMN] {
        let packing = hand_built("hand-built", BoxSpec::default(), &column);
        let report = check_physics(&packing, &fixed(PhysicsCheckParams::default().nudge)).unwrap();
        assert_eq!(report.unstable, [1], "{column:?}: {}", report.verdict());
        let d = &report.displacements[1];
        // Tipped to the right, it rolls off down the lower disk's flank.
        assert!(d.distance > 1.0 && d.dx > 0.0 && d.dy < 0.0, "{d:?}");
        assert!(d.nudge > 0.0, "tipped by the nudge to the right: {d:?}");
        // Without the nudge a perfect balance passes: the nudge is what finds it.
        let unnudged = check_physics(&packing, &fixed(0.0)).unwrap();
        assert!(unnudged.passes(), "{column:?}: {}", unnudged.verdict());
        // All free, the disks are nudged at once, in opposite directions: the top one falls.
        let dynamic = PhysicsCheckParams {
            pile: PileMode::Dynamic,
            ..PhysicsCheckParams::default()
        };
        let report = check_physics(&packing, &dynamic).unwrap();
        assert!(
            report.unstable.contains(&1),
            "{column:?}: {}",
            report.verdict()
        );
        let unnudged = check_physics(
            &packing,
            &PhysicsCheckParams {
                nudge: 0.0,
                ..dynamic
            },
        )
        .unwrap();
        assert!(unnudged.passes(), "{column:?}: {}", unnudged.verdict());
    }
}

#[test]
fn check_physics_with_its_nudge_passes_disks_resting_in_valleys_and_on_the_floor() {
    // Two floor disks touching, a third in the valley on top, a fourth alone on the floor.
    let packing = hand_built(
        "hand-built",
        BoxSpec::default(),
        &[
            (10.0, 10.0, 10.0),
            (30.0, 10.0, 10.0),
            (20.0, 10.0 + 300.0f64.sqrt(), 10.0),
            (150.0, 15.0, 15.0),
        ],
    );
    let params = fixed(PhysicsCheckParams::default().nudge);
    let report = check_physics(&packing, &params).unwrap();
    assert!(report.passes(), "{}", report.verdict());
    // The valley disk returns to its bottom; a floor disk, neutral, stays where the nudge left it.
    assert!(report.displacements[2].distance < 0.02, "{report:?}");
    let floor = report.displacements[3].distance;
    assert!(
        (floor - params.nudge).abs() < 0.02,
        "a free floor disk travels the nudge: {floor}"
    );
}

#[test]
fn check_physics_passes_fixed_pile_rapier_packings_of_every_preset_with_the_nudge() {
    for preset in ["A", "B", "C"] {
        for seed in 1..=2 {
            let packing = rapier_packing(preset, seed, RigidBodyParams::default());
            let report =
                check_physics(&packing, &fixed(PhysicsCheckParams::default().nudge)).unwrap();
            assert!(
                report.passes(),
                "{preset} seed {seed}: {}",
                report.verdict()
            );
        }
    }
}

fn pile(disks: &[(f64, f64, f64)]) -> Pile {
    Pile::from_disks(
        BoxSpec::default(),
        disks.iter().map(|&(x, y, r)| Disk::new(x, y, r)),
    )
}

fn rapier_packing(preset: &str, seed: u64, params: RigidBodyParams) -> Packing {
    let box_spec = BoxSpec::default();
    let draws = DrawSource::new(
        Grading::preset(preset).unwrap(),
        Seed::Pcg(seed),
        box_spec.width,
    )
    .unwrap();
    let mut strategy = RigidBodyDeposition::new(params).unwrap();
    deposit(&mut strategy, &box_spec, draws, &StopRule::default()).unwrap()
}

#[test]
fn rapier_does_not_leave_a_disk_on_a_crest_of_the_wall_column() {
    // Dropped at x = 3, the wall rule clamps the disk to x = 10, straight above the floor disk.
    let floor = pile(&WALL_COLUMN[..1]);
    let mut rapier = RigidBodyDeposition::new(RigidBodyParams::default()).unwrap();
    let rest = rapier.settle(&floor, 10.0, 3.0).unwrap();
    assert!(rest.settled);
    assert!(rest.work.nudges >= 1);
    // Nudged away from the wall, it rolls down the floor disk's flank to the floor beside it.
    assert!((rest.centre.x - 30.0).abs() < 0.05, "x = {}", rest.centre.x);
    assert!((rest.centre.y - 10.0).abs() < 0.05, "y = {}", rest.centre.y);
    // Without the nudge the settle test accepts the balance on the crest.
    let mut accepting = RigidBodyDeposition::new(RigidBodyParams {
        crest_nudge: 0.0,
        ..RigidBodyParams::default()
    })
    .unwrap();
    let balanced = accepting.settle(&floor, 10.0, 3.0).unwrap();
    assert!(
        (balanced.centre.x - 10.0).abs() < 0.01,
        "x = {}",
        balanced.centre.x
    );
    assert!(balanced.centre.y > 29.9, "y = {}", balanced.centre.y);
    let wall = RigidBodyDeposition::new(RigidBodyParams::default())
        .unwrap()
        .settle(&pile(&[(240.0, 10.0, 10.0)]), 10.0, 249.0)
        .unwrap();
    assert!(
        (wall.centre.x - 220.0).abs() < 0.05,
        "away from the right wall: x = {}",
        wall.centre.x
    );
}

#[test]
fn rapier_rolls_a_disk_dropped_exactly_on_a_crest_off_to_the_right() {
    let floor = pile(&MID_COLUMN[..1]);
    let rest = RigidBodyDeposition::new(RigidBodyParams::default())
        .unwrap()
        .settle(&floor, 10.0, 100.0)
        .unwrap();
    assert!(rest.settled);
    assert!(
        (rest.centre.x - 120.0).abs() < 0.05,
        "x = {}",
        rest.centre.x
    );
    assert!((rest.centre.y - 10.0).abs() < 0.05, "y = {}", rest.centre.y);
}

#[test]
fn no_rapier_rest_of_any_preset_is_on_a_crest() {
    for preset in ["A", "B", "C"] {
        for seed in 1..=5 {
            let packing = rapier_packing(preset, seed, RigidBodyParams::default());
            for i in 0..packing.particles.len() {
                let before = Pile::from_packing_prefix(&packing, i);
                let disk = packing.particles[i].disk();
                assert_eq!(
                    crest_nudge_direction(&disk, &before),
                    None,
                    "{preset} seed {seed}: particle {i} at {disk:?}"
                );
            }
            assert!(packing.unsettled.is_empty(), "{preset} seed {seed}");
        }
    }
}

#[test]
fn a_bad_nudge_is_a_one_line_error_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("column.json");
    std::fs::write(
        &file,
        grainpack::io::packing_to_json(&hand_built("hand-built", BoxSpec::default(), &WALL_COLUMN)),
    )
    .unwrap();
    for nudge in ["-0.1", "0.5", "nan"] {
        let out = Command::new(env!("CARGO_BIN_EXE_grainpack"))
            .current_dir(dir.path())
            .args(["check", "--physics", "column.json", "--nudge", nudge])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "--nudge {nudge}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("--nudge"), "{err}");
    }
    let out = Command::new(env!("CARGO_BIN_EXE_grainpack"))
        .current_dir(dir.path())
        .args(words("check --physics column.json --pile fixed"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "the wall column fails the check"
    );
}

#[test]
fn a_disk_jammed_between_a_wall_and_a_disk_is_not_reported_unstable() {
    // A disk of r 10 at the left wall, held 0.74 mm above the floor by a floor disk whose centre is
    // 20 mm away at 87.9° from the vertical: rigid disks cannot pass, soft contacts may squeeze
    // it through (the rolling packing of C seed 20 has one).
    let angle = 87.8767f64.to_radians();
    let (x, y) = (10.0, 10.741);
    let packing = hand_built(
        "hand-built",
        BoxSpec::default(),
        &[
            (x + 20.0 * angle.sin(), y - 20.0 * angle.cos(), 10.0),
            (x, y, 10.0),
        ],
    );
    let report = check_physics(&packing, &fixed(PhysicsCheckParams::default().nudge)).unwrap();
    assert!(report.passes(), "{}", report.verdict());
    if report.displacements[1].distance > report.params.threshold {
        assert_eq!(report.jammed, [1], "{}", report.verdict());
        // Named as every command names a disk.
        assert!(report.verdict().contains("jammed"));
        assert!(
            report.verdict().ends_with(": particle 1 (draw 1)"),
            "{}",
            report.verdict()
        );
    }
}

/// The rolling packing of `preset` and `seed` in the paper's box.
fn rolling_packing(preset: &str, seed: u64) -> Packing {
    let box_spec = BoxSpec::default();
    let grading = Grading::preset(preset).unwrap();
    let draws = DrawSource::new(grading, Seed::Pcg(seed), box_spec.width).unwrap();
    deposit(
        &mut grainpack::deposition::RollingDeposition::default(),
        &box_spec,
        draws,
        &StopRule::default(),
    )
    .unwrap()
}

#[test]
fn the_nudge_leaves_an_exact_rest_near_a_crest_where_it_is_and_still_tips_the_largest_crest() {
    // Particle 21 of rolling A seed 56 rests 0.06° off the top of the disk below, held by a side
    // support: stable, and a 0.05 mm nudge (as much arc as 0.06° at R = 50 mm) pushed it over.
    let packing = rolling_packing("A", 56);
    let report = check_physics(&packing, &fixed(PhysicsCheckParams::default().nudge)).unwrap();
    assert!(report.passes(), "{}", report.verdict());
    let pushed_over = check_physics(&packing, &fixed(0.05)).unwrap();
    assert_eq!(pushed_over.unstable, [21], "{}", pushed_over.verdict());
    // The default still tips a disk off the crest of two 50 mm disks, the presets' largest R.
    let column = hand_built(
        "hand-built",
        BoxSpec::default(),
        &[(125.0, 25.0, 25.0), (125.0, 75.0, 25.0)],
    );
    let report = check_physics(&column, &fixed(PhysicsCheckParams::default().nudge)).unwrap();
    assert_eq!(report.unstable, [1], "{}", report.verdict());
}
