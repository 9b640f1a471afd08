//! The rapier strategy, the one-step replay, contact detection and `check --physics`.
//! Small piles and few seeds keep these fast; no test measures time.

use std::path::Path;
use std::process::{Command, Output};

use grainpack::analysis::detect_contacts;
use grainpack::deposition::{
    deposit, replay, Deposition, EnvelopeDeposition, MovingPileDeposition, Pile, PileMode,
    RigidBodyDeposition, RigidBodyParams, StopRule,
};
use grainpack::draws::DrawSource;
use grainpack::geometry::Disk;
use grainpack::grading::Grading;
use grainpack::packing::{BoxSpec, ContactTarget, Packing};
use grainpack::rng::Seed;
use grainpack::validate::{check_geometry, check_physics, PhysicsCheckParams};

use crate::common::{hand_built, pcg_draws, stable_packing, unstable_packing, up_to, words};

/// The documented bound on disk–disk overlap of fixed-pile rapier packings, mm.
const OVERLAP_BOUND: f64 = 0.02;

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grainpack"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the grainpack binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn pile(box_spec: BoxSpec, disks: &[(f64, f64, f64)]) -> Pile {
    Pile::from_disks(box_spec, disks.iter().map(|&(x, y, r)| Disk::new(x, y, r)))
}

fn rapier() -> RigidBodyDeposition {
    RigidBodyDeposition::new(RigidBodyParams::default()).unwrap()
}

fn settle(disks: &[(f64, f64, f64)], r: f64, drop_x: f64) -> (f64, f64) {
    let rest = rapier()
        .settle(&pile(BoxSpec::default(), disks), r, drop_x)
        .unwrap();
    assert!(rest.settled, "the disk came to rest");
    (rest.centre.x, rest.centre.y)
}

fn rapier_packing(preset: &str, seed: u64, params: RigidBodyParams, stop: StopRule) -> Packing {
    let mut strategy = RigidBodyDeposition::new(params).unwrap();
    deposit(
        &mut strategy,
        &BoxSpec::default(),
        pcg_draws(preset, seed),
        &stop,
    )
    .unwrap()
}

#[test]
fn a_disk_dropped_on_the_empty_floor_rests_on_it_below_its_drop_point() {
    let (x, y) = settle(&[], 10.0, 123.4);
    assert!((x - 123.4).abs() < 0.02, "x = {x}");
    assert!((y - 10.0).abs() < 0.02, "y = {y}");
}

#[test]
fn a_disk_dropped_in_a_valley_rests_at_the_analytic_position() {
    // Floor disks of r 15 at x 100 and 135; a disk of r 10 touching both sits at
    // x = 117.5, y = 15 + sqrt(25² − 17.5²).
    let floor = [(100.0, 15.0, 15.0), (135.0, 15.0, 15.0)];
    let (x, y) = settle(&floor, 10.0, 112.0);
    let y_exact = 15.0 + (25.0f64.powi(2) - 17.5f64.powi(2)).sqrt();
    assert!((x - 117.5).abs() < 0.02, "x = {x}");
    assert!((y - y_exact).abs() < 0.02, "y = {y}, exact {y_exact}");
}

#[test]
fn a_disk_dropped_at_a_wall_slides_down_it_to_the_floor() {
    let (x, y) = settle(&[], 25.0, 3.0);
    assert!((x - 25.0).abs() < 0.02, "x = {x}");
    assert!((y - 25.0).abs() < 0.02, "y = {y}");
    let (x, y) = settle(&[], 10.0, 249.9);
    assert!((x - 240.0).abs() < 0.02, "x = {x}");
    assert!((y - 10.0).abs() < 0.02, "y = {y}");
}

#[test]
fn a_disk_dropped_on_a_single_disk_rolls_off_over_its_widest_point_to_the_floor() {
    // Frictionless, the small disk follows the big one's flank down to its equator (x = 125 + 35,
    // where the offset circle is vertical), then drops straight to the floor: below the equator
    // the flank curves away under it. It does not end touching the big disk.
    let floor = [(125.0, 25.0, 25.0)];
    let (x, y) = settle(&floor, 10.0, 130.0);
    assert!((x - 160.0).abs() < 0.02, "x = {x}");
    assert!((y - 10.0).abs() < 0.02, "on the floor, y = {y}");
    let (x, _) = settle(&floor, 10.0, 120.0);
    assert!((x - 90.0).abs() < 0.02, "the other side, x = {x}");
}

#[test]
fn rapier_packings_of_every_preset_overlap_by_at_most_the_documented_bound() {
    for preset in ["A", "B", "C"] {
        for seed in 1..=3 {
            let p = rapier_packing(
                preset,
                seed,
                RigidBodyParams::default(),
                StopRule::default(),
            );
            assert!(p.unsettled.is_empty(), "{preset}/{seed}: all settled");
            let report = check_geometry(&p, OVERLAP_BOUND);
            assert!(report.passes(), "{preset}/{seed}: {}", report.verdict());
            assert!(p.particles.len() > 20, "{preset}/{seed}: a full box");
        }
    }
}

#[test]
fn a_disk_that_does_not_rest_within_max_steps_is_recorded_as_unsettled_not_waited_for() {
    let params = RigidBodyParams {
        max_steps: 3,
        ..RigidBodyParams::default()
    };
    let stop = up_to(3);
    let p = rapier_packing("A", 1, params, stop);
    assert_eq!(p.particles.len(), 3);
    assert_eq!(p.unsettled.len(), 3, "three steps are too few for any disk");
    let dir = tempfile::tempdir().unwrap();
    let out = run(
        dir.path(),
        &words(
            "pack --method rapier --grading A --seed 1 --max-particles 2 --max-steps 3 -o u.json",
        ),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("unsettled"), "{}", stderr(&out));
    let text = std::fs::read_to_string(dir.path().join("u.json")).unwrap();
    let file: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(file["unsettled"].as_array().unwrap().len(), 2);
    assert_eq!(file["run"]["parameters"]["max_steps"], 3);
    let out = run(dir.path(), &["check", "u.json", "--tolerance", "100"]);
    assert_eq!(out.status.code(), Some(1), "unsettled disks fail the check");
    assert!(String::from_utf8_lossy(&out.stdout).contains("2 disk(s) did not come to rest"));
}

#[test]
fn a_disk_that_leaves_the_box_is_unstable_in_the_physics_check() {
    // A verdict on the packing, not a failed run. (The moving pile, which owns its disks, is
    // never handed a pile disk outside the box.)
    let report = check_physics(
        &hand_built(
            "hand-built",
            BoxSpec::default(),
            &[(50.0, 10.0, 10.0), (-1.0, 30.0, 10.0)],
        ),
        &PhysicsCheckParams::default(),
    )
    .unwrap();
    assert!(!report.passes());
    assert_eq!(report.unstable, vec![1]);
    let verdict = report.verdict();
    assert!(
        verdict.starts_with("FAIL") && verdict.contains("first particle 1 (draw 1): left the box"),
        "{verdict}"
    );
}

#[test]
fn invalid_rapier_flags_are_one_line_errors_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (args, flag) in [
        (vec!["--friction=-1"], "--friction"),
        (vec!["--max-steps", "0"], "--max-steps"),
        (vec!["--pile", "sideways"], "--pile"),
    ] {
        let mut all = words("pack --method rapier --grading A --seed 1");
        all.extend(args);
        let out = run(dir.path(), &all);
        assert_eq!(out.status.code(), Some(2), "{all:?}");
        let err = stderr(&out);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(flag), "{err}");
    }
    for (args, flag) in [
        (
            vec![
                "--method",
                "rapier",
                "--pile",
                "dynamic",
                "--replay",
                "missing.json",
            ],
            "--pile",
        ),
        (
            vec!["--friction", "0.3", "--grading", "A", "--seed", "1"],
            "--friction",
        ),
        (
            vec!["--max-steps", "9", "--grading", "A", "--seed", "1"],
            "--max-steps",
        ),
        (
            vec!["--replay", "missing.json", "--width", "300"],
            "--width",
        ),
        (vec!["--replay", "missing.json"], "missing.json"),
    ] {
        let mut all = vec!["pack"];
        all.extend(args);
        let out = run(dir.path(), &all);
        assert_eq!(out.status.code(), Some(2), "{all:?}");
        let err = stderr(&out);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(flag), "{err}");
    }
}

#[test]
fn the_same_inputs_give_byte_identical_rapier_packing_files() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["one.json", "two.json"] {
        let out = run(
            dir.path(),
            &[
                "pack",
                "--method",
                "rapier",
                "--grading",
                "C",
                "--seed",
                "7",
                "-o",
                name,
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let one = std::fs::read(dir.path().join("one.json")).unwrap();
    let two = std::fs::read(dir.path().join("two.json")).unwrap();
    assert_eq!(one, two);
}

#[test]
fn a_dynamic_pile_records_where_its_disks_ended_and_its_mode() {
    let params = RigidBodyParams {
        pile: PileMode::Dynamic,
        ..RigidBodyParams::default()
    };
    let mut moving = MovingPileDeposition::new(params).unwrap();
    let p = deposit(
        &mut moving,
        &BoxSpec::default(),
        pcg_draws("B", 2),
        &up_to(12),
    )
    .unwrap();
    assert_eq!(p.particles.len(), 12);
    assert_eq!(p.run.as_ref().unwrap().parameters["pile"], "dynamic");
    // Positions are the final ones: the pile is at rest and overlap-free to within the soft
    // contacts' compression.
    let report = check_geometry(&p, 0.05);
    assert!(report.passes(), "{}", report.verdict());
}

#[test]
fn rapier_replaying_its_own_packing_file_puts_every_disk_back_bit_for_bit() {
    // A full run (with discarded disks that entered and left the world), written and read back:
    // the replay grows a fresh world one disk at a time and must give the same answers.
    let p = rapier_packing("A", 3, RigidBodyParams::default(), StopRule::default());
    assert!(!p.discarded.is_empty());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.json");
    std::fs::write(&path, grainpack::io::packing_to_json(&p)).unwrap();
    let read = grainpack::io::read_packing(&path).unwrap();
    let report = replay(&mut rapier(), &read).unwrap();
    assert_eq!(report.disks.len(), p.particles.len());
    assert_eq!(
        report.summary.max_distance,
        0.0,
        "{}",
        report.summary.line()
    );
}

#[test]
fn replays_run_both_ways_and_report_agreement_per_disk_and_in_summary() {
    let dir = tempfile::tempdir().unwrap();
    let make = |method: &str, name: &str| {
        let out = run(
            dir.path(),
            &[
                "pack",
                "--method",
                method,
                "--grading",
                "B",
                "--seed",
                "4",
                "-o",
                name,
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
    };
    make("envelope", "e.json");
    make("rapier", "r.json");
    for (method, file) in [("rapier", "e.json"), ("envelope", "r.json")] {
        let out = run(
            dir.path(),
            &[
                "pack", "--method", method, "--replay", file, "-o", "rep.json",
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(stderr(&out).contains("within 0.5 mm"), "{}", stderr(&out));
        let text = std::fs::read_to_string(dir.path().join("rep.json")).unwrap();
        let rep: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(rep["format"], "grainpack-replay/1");
        assert_eq!(rep["method"], method);
        let disks = rep["disks"].as_array().unwrap();
        assert!(!disks.is_empty());
        for d in disks {
            for key in ["draw", "dx", "dy", "distance"] {
                assert!(d.get(key).is_some(), "{key} in {d}");
            }
        }
        let within = rep["summary"]["within_0_5_mm"].as_f64().unwrap();
        // Measured over 20 seeds per preset: 90–92 %; a single packing stays well above half.
        assert!(within > 0.6, "agreement {within}");
        assert!(rep["summary"]["worst"].as_array().unwrap().len() <= 10);
    }
}

#[test]
fn detected_contacts_agree_with_parry2d_and_serialise_with_named_walls() {
    let stop = up_to(25);
    let p = rapier_packing("C", 5, RigidBodyParams::default(), stop);
    let tolerance = 0.05;
    let contacts = detect_contacts(&p, tolerance).unwrap();
    let mut pairs = 0;
    for c in &contacts {
        if let ContactTarget::Particle(b) = c.b {
            pairs += 1;
            let (da, db) = (p.particles[c.a], p.particles[b]);
            // parry2d in f32, relative to disk a to keep the coordinates small.
            let pos1 = parry2d::math::Pose::translation(0.0, 0.0);
            let pos2 = parry2d::math::Pose::translation((db.x - da.x) as f32, (db.y - da.y) as f32);
            let contact = parry2d::query::contact(
                &pos1,
                &parry2d::shape::Ball::new(da.r as f32),
                &pos2,
                &parry2d::shape::Ball::new(db.r as f32),
                tolerance as f32,
            )
            .unwrap()
            .expect("parry finds the contact");
            assert!(
                (contact.dist as f64 - c.gap).abs() < 1e-4,
                "{c:?} vs {contact:?}"
            );
            assert!((contact.normal1.x as f64 - c.normal[0]).abs() < 1e-5);
            assert!((contact.normal1.y as f64 - c.normal[1]).abs() < 1e-5);
        }
    }
    assert!(
        pairs >= p.particles.len(),
        "a resting pile has ≥ N contacts"
    );
    assert!(contacts.iter().any(|c| c.b == ContactTarget::Floor));

    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("p.json"),
        grainpack::io::packing_to_json(&p),
    )
    .unwrap();
    let out = run(
        dir.path(),
        &words("contacts p.json --tolerance 0.05 -o c.json"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(dir.path().join("c.json")).unwrap();
    let file: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(file["contact_tolerance"], 0.05);
    let listed = file["contacts"].as_array().unwrap();
    assert_eq!(listed.len(), contacts.len());
    assert!(listed.iter().any(|c| c["b"] == "floor"));
    let out = run(dir.path(), &["contacts", "p.json", "--tolerance=-1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--tolerance"));
}

fn with_pile(pile: PileMode) -> PhysicsCheckParams {
    PhysicsCheckParams {
        pile,
        ..PhysicsCheckParams::default()
    }
}

#[test]
fn check_physics_flags_a_disk_resting_on_a_slope_against_nothing() {
    for pile in [PileMode::Dynamic, PileMode::Fixed] {
        let report = check_physics(&unstable_packing(), &with_pile(pile)).unwrap();
        // All free, the small disk also pushes the floor disk along the frictionless floor.
        let expected: &[usize] = match pile {
            PileMode::Fixed => &[1],
            PileMode::Dynamic => &[0, 1],
        };
        assert_eq!(report.unstable, expected, "{pile:?}: {}", report.verdict());
        assert!(!report.passes());
    }
}

#[test]
fn check_physics_passes_a_hand_built_stable_packing() {
    for pile in [PileMode::Dynamic, PileMode::Fixed] {
        let report = check_physics(&stable_packing(), &with_pile(pile)).unwrap();
        assert!(report.passes(), "{pile:?}: {}", report.verdict());
        // A free floor disk travels the sideways nudge; nothing moves much farther.
        let bound = PhysicsCheckParams::default().nudge + 0.05;
        assert!(report.max_distance < bound, "{}", report.verdict());
    }
}

#[test]
fn check_physics_exits_1_on_an_unstable_packing_and_0_on_a_stable_one() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, p: &Packing| {
        std::fs::write(dir.path().join(name), grainpack::io::packing_to_json(p)).unwrap();
    };
    write("stable.json", &stable_packing());
    write("unstable.json", &unstable_packing());
    let out = run(dir.path(), &["check", "--physics", "stable.json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let out = run(
        dir.path(),
        &words("check --physics unstable.json --pile fixed --friction 0 -o phys.json"),
    );
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("1 unstable"));
    let text = std::fs::read_to_string(dir.path().join("phys.json")).unwrap();
    let rep: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(rep["displacements"].as_array().unwrap().len(), 2);
    let out = run(
        dir.path(),
        &words("check --physics stable.json --threshold 0"),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--threshold"));
}

#[test]
fn check_physics_with_a_fixed_pile_finds_envelope_disks_resting_against_nothing() {
    // Envelope packings carry the paper's Fig. 14 lid: some disk stops against the imaginary
    // wall under an overhang. Freed alone on the others held fixed, it rolls away; rapier's own
    // packings have no such disk.
    let params = with_pile(PileMode::Fixed);
    let mut found = 0;
    for seed in 1..=3 {
        let e = deposit(
            &mut EnvelopeDeposition::default(),
            &BoxSpec::default(),
            pcg_draws("A", seed),
            &StopRule::default(),
        )
        .unwrap();
        found += check_physics(&e, &params).unwrap().unstable.len();
        let r = rapier_packing("A", seed, RigidBodyParams::default(), StopRule::default());
        let report = check_physics(&r, &params).unwrap();
        assert!(report.passes(), "rapier A/{seed}: {}", report.verdict());
    }
    assert!(found > 0, "some envelope disk rests against nothing");
}

#[test]
fn a_pile_far_from_the_origin_of_a_million_millimetre_box_settles_as_well_as_in_the_papers_box() {
    // The same 150 draws dropped over the paper's 250 mm box, and over the last 250 mm of a
    // 10⁶ mm box (a pile against its right wall), where single-precision positions are 0.06 mm
    // apart: in one world of the whole box no disk settled there.
    let grading = Grading::preset("A").unwrap();
    let near_box = |width: f64| BoxSpec {
        width,
        height: 2_000.0,
        overfill: 10.0,
    };
    let draws: Vec<_> = DrawSource::new(grading, Seed::Pcg(5), 250.0)
        .unwrap()
        .take(150)
        .map(|d| d.unwrap())
        .collect();
    let pack = |box_spec: BoxSpec, shift: f64| {
        let shifted = draws.iter().map(|d| {
            Ok(grainpack::draws::Draw {
                drop_x: d.drop_x + shift,
                ..*d
            })
        });
        deposit(&mut rapier(), &box_spec, shifted, &StopRule::default()).unwrap()
    };
    let paper = pack(near_box(250.0), 0.0);
    let far = pack(near_box(1.0e6), 1.0e6 - 250.0);
    for (name, p) in [("paper box", &paper), ("far end of 10^6 mm", &far)] {
        assert_eq!(p.particles.len(), 150, "{name}");
        assert!(
            p.unsettled.is_empty(),
            "{name}: {:?} unsettled",
            p.unsettled
        );
        let report = check_geometry(p, OVERLAP_BOUND);
        assert!(report.passes(), "{name}: {}", report.verdict());
    }
    // The wide box has no left wall near, so the piles differ; its first disk rests on the
    // floor.
    let floor = far.particles[0].y - far.particles[0].r;
    assert!(floor.abs() < 0.01, "first disk on the floor: {floor}");
}
