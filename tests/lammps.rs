//! `check --physics --engine lammps`: the real LAMMPS run on small piles (`.ci/run` installs it;
//! nothing here is mocked).

use std::process::Command;

use grainpack::deposition::{deposit, RollingDeposition, StopRule};
use grainpack::lammps::{centres_as_read, Lammps};
use grainpack::packing::{BoxSpec, Packing};
use grainpack::validate::{check_physics, check_with_lammps, Engine, PhysicsCheckParams};

use crate::common::{
    envelope_packing, pcg_draws, stable_packing, stderr, stdout, unstable_packing,
};
use grainpack::deposition::PileMode;

fn lammps(ranks: usize) -> Lammps {
    Lammps::find(ranks).expect("LAMMPS is installed (.ci/run installs it)")
}

fn rolling_packing(preset: &str, seed: u64) -> Packing {
    deposit(
        &mut RollingDeposition::default(),
        &BoxSpec::default(),
        pcg_draws(preset, seed),
        &StopRule::default(),
    )
    .unwrap()
}

fn in_lammps(pile: PileMode) -> PhysicsCheckParams {
    PhysicsCheckParams {
        engine: Engine::Lammps,
        pile,
        ..PhysicsCheckParams::default()
    }
}

#[test]
fn an_exported_pile_reads_into_lammps_to_the_last_bit_on_one_rank_and_on_two() {
    let packing = rolling_packing("A", 1);
    for ranks in [1, 2] {
        let centres = centres_as_read(&packing, &lammps(ranks)).unwrap();
        for (p, c) in packing.particles.iter().zip(&centres) {
            assert_eq!(*c, Some(p.centre()), "{ranks} ranks");
        }
    }
}

#[test]
fn lammps_flags_a_disk_resting_on_a_slope_against_nothing_as_rapier_does() {
    for pile in [PileMode::Fixed, PileMode::Dynamic] {
        let report = check_physics(&unstable_packing(), &in_lammps(pile)).unwrap();
        let rapier = check_physics(
            &unstable_packing(),
            &PhysicsCheckParams {
                pile,
                ..PhysicsCheckParams::default()
            },
        )
        .unwrap();
        assert_eq!(
            report.unstable,
            rapier.unstable,
            "{pile:?}: {}",
            report.verdict()
        );
        assert!(report.verdict().contains("LAMMPS"), "{}", report.verdict());
    }
}

#[test]
fn lammps_passes_a_hand_built_stable_packing_and_its_disks_move_by_no_more_than_the_nudge() {
    for pile in [PileMode::Fixed, PileMode::Dynamic] {
        let report = check_physics(&stable_packing(), &in_lammps(pile)).unwrap();
        assert!(report.passes(), "{pile:?}: {}", report.verdict());
        assert!(report.settled, "{pile:?}: {}", report.verdict());
        let bound = PhysicsCheckParams::default().nudge + 0.01;
        assert!(report.max_distance < bound, "{}", report.verdict());
    }
}

#[test]
fn lammps_finds_the_same_lid_disks_of_an_envelope_packing_as_rapier() {
    let packing = envelope_packing("A", 1);
    let params = PhysicsCheckParams {
        nudge: 0.0,
        ..in_lammps(PileMode::Fixed)
    };
    let report = check_physics(&packing, &params).unwrap();
    let rapier = check_physics(
        &packing,
        &PhysicsCheckParams {
            nudge: 0.0,
            ..PhysicsCheckParams::default()
        },
    )
    .unwrap();
    assert!(!report.unstable.is_empty(), "{}", report.verdict());
    assert_eq!(report.unstable, rapier.unstable, "{}", report.verdict());
}

#[test]
fn the_contact_stiffness_keeps_a_settled_piles_overlaps_within_the_target() {
    // Friction holds the rolling pile of A seed 1 but for its creeping disks; what the weight
    // presses into the contacts is the elastic overlap the model bounds (1e-3 mm).
    let packing = rolling_packing("A", 1);
    let params = PhysicsCheckParams {
        friction: 0.5,
        nudge: 0.0,
        time_limit: 0.5,
        ..in_lammps(PileMode::Dynamic)
    };
    let report = check_with_lammps(&packing, &params, &lammps(1)).unwrap();
    let mut moved = packing.clone();
    for (p, d) in moved.particles.iter_mut().zip(&report.displacements) {
        p.x += d.dx;
        p.y += d.dy;
    }
    let geometry = grainpack::validate::check_geometry(&moved, 0.0);
    let deepest = geometry.max_overlap;
    let target = params.lammps.overlap;
    assert!(
        deepest <= target,
        "deepest overlap {deepest} mm, target {target}"
    );
    assert!(
        deepest > target / 100.0,
        "no load reached the contacts: {deepest} mm"
    );
}

#[test]
fn check_physics_with_engine_lammps_exits_1_and_writes_the_json_fields_rapiers_check_writes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("unstable.json"),
        grainpack::io::packing_to_json(&unstable_packing()),
    )
    .unwrap();
    let mut keys = Vec::new();
    for engine in ["rapier", "lammps"] {
        let out = crate::common::grainpack(
            dir.path(),
            &[
                "check",
                "--physics",
                "unstable.json",
                "--engine",
                engine,
                "-o",
                &format!("{engine}.json"),
            ],
        );
        assert_eq!(out.status.code(), Some(1), "{engine}: {}", stderr(&out));
        assert!(
            stdout(&out).starts_with("FAIL: 2 particles, 1 unstable"),
            "{}",
            stdout(&out)
        );
        let text = std::fs::read_to_string(dir.path().join(format!("{engine}.json"))).unwrap();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        let mut top: Vec<String> = json.as_object().unwrap().keys().cloned().collect();
        top.retain(|k| k != "lammps_model");
        let mut disk: Vec<String> = json["displacements"][0]
            .as_object()
            .unwrap()
            .keys()
            .cloned()
            .collect();
        top.sort();
        disk.sort();
        assert_eq!(json["params"]["engine"], engine);
        keys.push((top, disk));
    }
    assert_eq!(keys[0], keys[1]);
}

#[test]
fn a_missing_lammps_is_a_one_line_error_that_says_how_to_install_it() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("p.json"),
        grainpack::io::packing_to_json(&stable_packing()),
    )
    .unwrap();
    for (variable, value) in [
        ("GRAINPACK_LAMMPS", "/nonexistent/lmp"),
        ("PATH", "/nonexistent"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_grainpack"))
            .current_dir(dir.path())
            .env(variable, value)
            .args(["check", "--physics", "--engine", "lammps", "p.json"])
            .output()
            .unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{variable}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains("apt-get install lammps"), "{err}");
    }
}

#[test]
fn ranks_are_refused_for_rapier_and_outside_one_to_1024() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("p.json"),
        grainpack::io::packing_to_json(&stable_packing()),
    )
    .unwrap();
    crate::common::fails_with(
        dir.path(),
        &["check", "--physics", "--ranks", "2", "p.json"],
        "--ranks",
    );
    for ranks in ["0", "1025"] {
        crate::common::fails_with(
            dir.path(),
            &[
                "check",
                "--physics",
                "--engine",
                "lammps",
                "--ranks",
                ranks,
                "p.json",
            ],
            "--ranks",
        );
    }
    crate::common::fails_with(
        dir.path(),
        &["check", "--physics", "--wall-friction", "-1", "p.json"],
        "--wall-friction",
    );
}

#[test]
fn two_ranks_give_the_verdict_of_one() {
    let packing = unstable_packing();
    let params = in_lammps(PileMode::Dynamic);
    let one = check_with_lammps(&packing, &params, &lammps(1)).unwrap();
    let two = check_with_lammps(&packing, &params, &lammps(2)).unwrap();
    assert_eq!(one.unstable, two.unstable);
    assert_eq!(two.params.lammps.ranks, 2);
}
