//! Exact frictionless deposition (`--method rolling`): hand-worked cases at their analytic rest
//! points, degenerate inputs, and properties over many packings.

use grainpack::io::command_line::flag_message;
use grainpack::Parameter;
use std::f64::consts::PI;

use grainpack::deposition::{
    deposit, replay, Deposition, Pile, RollOff, RollingDeposition, RollingParams, StopRule,
};
use grainpack::draws::DrawSource;
use grainpack::error::{DepositionFailure, Error};
use grainpack::geometry::Disk;
use grainpack::grading::{Grading, SizeClass, PRESETS};
use grainpack::packing::{BoxSpec, Packing};
use grainpack::rng::Seed;
use grainpack::validate::{check_geometry, support_angles, unsupported_disks};

use crate::common::{grainpack, stderr, words};

fn pile(disks: &[(f64, f64, f64)]) -> Pile {
    Pile::from_disks(
        BoxSpec::default(),
        disks.iter().map(|&(x, y, r)| Disk::new(x, y, r)),
    )
}

fn settle_with(
    params: RollingParams,
    disks: &[(f64, f64, f64)],
    r: f64,
    drop_x: f64,
) -> (f64, f64) {
    let rest = RollingDeposition::new(params)
        .unwrap()
        .settle(&pile(disks), r, drop_x)
        .unwrap();
    assert!(rest.settled);
    (rest.centre.x, rest.centre.y)
}

fn settle(disks: &[(f64, f64, f64)], r: f64, drop_x: f64) -> (f64, f64) {
    settle_with(RollingParams::default(), disks, r, drop_x)
}

fn assert_near(got: (f64, f64), want: (f64, f64)) {
    let d = (got.0 - want.0).hypot(got.1 - want.1);
    assert!(d < 1e-9, "rest {got:?}, expected {want:?} ({d:e} mm off)");
}

/// Frictionless static equilibrium without the crest shortcut: on the floor, or the nearest
/// supports on the left and on the right of the vertical at most 180° apart. A single support
/// straight below (an unstable balance) fails.
fn in_stable_equilibrium(disk: &Disk, before: &[Disk], box_spec: &BoxSpec, tolerance: f64) -> bool {
    if disk.y - disk.r <= tolerance {
        return true;
    }
    let angles = support_angles(disk, before, box_spec, tolerance);
    let left = angles.iter().copied().filter(|&a| a < 0.0).reduce(f64::max);
    let right = angles.iter().copied().filter(|&a| a > 0.0).reduce(f64::min);
    matches!((left, right), (Some(l), Some(r)) if r - l <= PI + 1e-9)
}

fn rolling_packing(grading: Grading, seed: u64, box_spec: BoxSpec, max: Option<usize>) -> Packing {
    let source = DrawSource::new(grading, Seed::Pcg(seed), box_spec.width).unwrap();
    let stop = StopRule {
        max_particles: max,
        ..StopRule::default()
    };
    deposit(&mut RollingDeposition::default(), &box_spec, source, &stop).unwrap()
}

/// Overlap-free to 1e-9 mm, inside the box, and every disk in stable equilibrium on the disks
/// before it (contacts within 1e-9 mm).
fn assert_exact_and_stable(packing: &Packing, what: &str) {
    let geometry = check_geometry(packing, 1e-9);
    assert!(geometry.passes(), "{what}: {geometry:?}");
    assert!(
        unsupported_disks(packing, 1e-9).is_empty(),
        "{what}: unsupported disks"
    );
    let disks = packing.disks();
    for (i, d) in disks.iter().enumerate() {
        assert!(
            in_stable_equilibrium(d, &disks[..i], &packing.box_spec, 1e-9),
            "{what}: disk {i} at ({}, {}) is not in stable equilibrium",
            d.x,
            d.y
        );
    }
}

#[test]
fn a_disk_dropped_on_the_bare_floor_rests_on_it_below_its_drop_point() {
    assert_eq!(settle(&[], 10.0, 100.2), (100.2, 10.0));
    // The wall rule first: a drop within r of a wall slides down the wall.
    assert_eq!(settle(&[], 10.0, 3.0), (10.0, 10.0));
    assert_eq!(settle(&[], 10.0, 249.0), (240.0, 10.0));
}

#[test]
fn a_disk_rolls_off_one_disk_past_its_equator_and_falls_to_the_floor() {
    // A 10 mm disk on a 20 mm one: it rolls on the arc of radius 30 to the equator at x = 130,
    // then falls to the floor, clear of the big disk (centres 31.6 mm apart).
    assert_near(settle(&[(100.0, 20.0, 20.0)], 10.0, 110.0), (130.0, 10.0));
    assert_near(settle(&[(100.0, 20.0, 20.0)], 10.0, 90.0), (70.0, 10.0));
    // A 10 mm disk on a 5 mm one meets the floor above the small disk's equator.
    let x = 160.0 - (15.0f64 * 15.0 - 25.0).sqrt();
    assert_near(settle(&[(160.0, 5.0, 5.0)], 10.0, 151.0), (x, 10.0));
}

#[test]
fn a_disk_comes_to_rest_in_the_valley_between_two_disks_at_the_analytic_point() {
    // Asymmetric valley: centres 25 apart, the rest is the apex of the triangle of sides 20.
    let floor = [(100.0, 10.0, 10.0), (125.0, 10.0, 10.0)];
    let want = (112.5, 10.0 + (400.0f64 - 12.5 * 12.5).sqrt());
    assert_near(settle(&floor, 10.0, 104.0), want);
    assert_near(settle(&floor, 10.0, 121.0), want);
    // Unequal disks: the intersection of the circles of radius 30 and 20.
    let (a, b) = ((100.0, 20.0, 20.0), (140.0, 10.0, 10.0));
    let rest = settle(&[a, b], 10.0, 120.0);
    let (da, db) = (
        (rest.0 - a.0).hypot(rest.1 - a.1),
        (rest.0 - b.0).hypot(rest.1 - b.1),
    );
    assert!(
        (da - 30.0).abs() < 1e-9 && (db - 20.0).abs() < 1e-9,
        "{rest:?}"
    );
    assert!(rest.0 > a.0 && rest.0 < b.0);
}

#[test]
fn a_disk_rolls_under_an_overhang_into_a_cavity_the_envelope_covers_with_its_lid() {
    // The paper's Fig. 14: a disk Q overhangs the space right of a big disk P; a small disk S on
    // the floor further right. A 10 mm disk dropped on S's left flank rolls left, under Q, and
    // stops on the floor against S.
    let (p, q, s) = (
        (100.0, 25.0, 25.0),
        (
            100.0 + 35.0 * (PI / 3.0).sin(),
            25.0 + 35.0 * (PI / 3.0).cos(),
            10.0,
        ),
        (160.0, 5.0, 5.0),
    );
    let disks = [p, q, s];
    let rest = settle(&disks, 10.0, 151.0);
    assert_near(rest, (160.0 - 200.0f64.sqrt(), 10.0));
    // Under the overhang: its top is below Q's bottom, and it reaches under Q.
    assert!(rest.1 + 10.0 < q.1 - q.2);
    assert!(rest.0 - 10.0 < q.0 + q.2);
    // The envelope cannot reach it: the highest boundary line there is Q's lid, far above.
    let line = pile(&disks).highest_boundary_line(10.0, rest.0);
    assert!(line > rest.1 + 40.0, "line {line}");
}

#[test]
fn a_disk_rolling_under_an_overhang_can_wedge_between_a_support_and_the_disk_above() {
    // S is a floor disk, O hangs (held fixed) low above the valley left of S: the rolling disk
    // meets O's underside and stops wedged between S below and O above.
    let s = (150.0, 10.0, 10.0);
    let o = (125.0, 40.0, 10.0);
    let rest = settle(&[s, o], 10.0, 148.0);
    let ds = (rest.0 - s.0).hypot(rest.1 - s.1);
    let d_o = (rest.0 - o.0).hypot(rest.1 - o.1);
    assert!(
        (ds - 20.0).abs() < 1e-9 && (d_o - 20.0).abs() < 1e-9,
        "{rest:?}"
    );
    assert!(rest.1 < o.1, "below the overhang's centre");
    assert!(rest.1 > 10.0, "off the floor");
}

#[test]
fn a_wall_column_is_not_a_rest_the_disk_rolls_off_away_from_the_wall() {
    // A disk clamped to x = r onto a same-size disk at x = r: exactly on its crest, the wall on
    // the left; it rolls off to the right, to the floor.
    assert_near(settle(&[(10.0, 10.0, 10.0)], 10.0, 2.0), (30.0, 10.0));
    // At the right wall it rolls off to the left, whatever the default side.
    assert_near(settle(&[(240.0, 10.0, 10.0)], 10.0, 249.0), (220.0, 10.0));
    let left = RollingParams {
        roll_off: RollOff::Left,
        ..RollingParams::default()
    };
    assert_near(
        settle_with(left, &[(10.0, 10.0, 10.0)], 10.0, 2.0),
        (30.0, 10.0),
    );
}

#[test]
fn a_disk_slides_down_a_wall_past_disks_that_leave_it_room() {
    // Clamped to x = 10, it falls along the wall beside disks that leave exactly room for it
    // (a tangent graze, gap 0) or more, down to the floor.
    let disks = [(31.0, 10.0, 10.0), (30.0, 50.0, 10.0)];
    assert_eq!(settle(&disks, 10.0, 1.0), (10.0, 10.0));
    // A disk that leaves too little room stops it on the wall: a wall and a support.
    let rest = settle(&[(28.0, 10.0, 10.0)], 10.0, 1.0);
    assert_near(rest, (10.0, 10.0 + (400.0f64 - 18.0 * 18.0).sqrt()));
}

#[test]
fn a_slot_as_wide_as_the_disk_up_to_rounding_lets_it_through_and_a_narrower_one_jams_it() {
    // A 40 mm disk whose left side is 20 mm from the wall, up to one rounding error (as a pile
    // built of 10 mm multiples gives): the 20 mm disk falls past it to the floor.
    let k = (39.99999999999999, 38.2842712474619, 20.0);
    assert_eq!(settle(&[k], 10.0, 2.0), (10.0, 10.0));
    // The same between two disks, in the middle of the box.
    let pair = [(100.0, 30.0, 10.0), (139.99999999999997, 30.0, 10.0)];
    assert_eq!(settle(&pair, 10.0, 120.0), (120.0, 10.0));
    // 1 µm too narrow: jammed between the wall and the disk, a rigid-body rest.
    let narrow = (39.999, 38.2842712474619, 20.0);
    let jam = settle(&[narrow], 10.0, 2.0);
    assert_near(jam, (10.0, narrow.1 + (900.0f64 - 29.999 * 29.999).sqrt()));
}

#[test]
fn two_contacts_reached_at_the_same_instant_are_decided_together() {
    // Dropped over a symmetric valley, it touches both disks at once and stays.
    let floor = [(100.0, 10.0, 10.0), (120.0, 10.0, 10.0)];
    assert_near(settle(&floor, 10.0, 110.0), (110.0, 10.0 + 300.0f64.sqrt()));
    // A triangular lattice with a second-row site empty: rolling right on the second-row disk,
    // the disk reaches that disk's equator, and touches both first-row disks there at the same
    // instant: three contacts in one event.
    let h = 10.0 + 300.0f64.sqrt();
    let lattice = [
        (10.0, 10.0, 10.0),
        (30.0, 10.0, 10.0),
        (50.0, 10.0, 10.0),
        (70.0, 10.0, 10.0),
        (20.0, h, 10.0),
    ];
    assert_near(settle(&lattice, 10.0, 25.0), (40.0, h));
    // A gap of exactly one diameter between two disks: it falls into it touching both and the
    // floor at once.
    let gap = [(100.0, 10.0, 10.0), (140.0, 10.0, 10.0)];
    assert_eq!(settle(&gap, 10.0, 120.0), (120.0, 10.0));
    assert_near(settle(&gap, 10.0, 121.0), (120.0, 10.0));
}

#[test]
fn a_disk_dropped_exactly_on_another_disks_crest_rolls_off_to_the_documented_side() {
    let one = [(100.0, 10.0, 10.0)];
    assert_near(settle(&one, 10.0, 100.0), (120.0, 10.0));
    let left = RollingParams {
        roll_off: RollOff::Left,
        ..RollingParams::default()
    };
    assert_near(settle_with(left, &one, 10.0, 100.0), (80.0, 10.0));
    // On a crest with the right side blocked by a disk it rolls off to the left.
    let blocked = [(100.0, 10.0, 10.0), (120.0, 30.0, 10.0)];
    let rest = settle(&blocked, 10.0, 100.0);
    assert!(rest.0 < 100.0, "{rest:?}");
}

#[test]
fn equal_disks_in_a_perfect_row_are_filled_valley_by_valley() {
    let row: Vec<(f64, f64, f64)> = (0..12)
        .map(|i| (10.0 + 20.0 * i as f64, 10.0, 10.0))
        .collect();
    let h = 10.0 + 300.0f64.sqrt();
    for i in 0..12 {
        // On every crest and in every valley.
        let crest = 10.0 + 20.0 * i as f64;
        let rest = settle(&row, 10.0, crest);
        let valley = crest + 10.0;
        assert_near(rest, (valley, h));
        if i < 11 {
            assert_near(settle(&row, 10.0, crest + 10.0), (crest + 10.0, h));
        }
    }
}

#[test]
fn rolling_packings_of_every_preset_are_overlap_free_and_every_disk_is_stable() {
    for preset in PRESETS {
        for seed in 1..=100 {
            let packing = rolling_packing(
                Grading::preset(preset).unwrap(),
                seed,
                BoxSpec::default(),
                None,
            );
            assert!(packing.particles.len() > 20);
            assert_exact_and_stable(&packing, &format!("{preset} seed {seed}"));
        }
    }
}

#[test]
fn rolling_packings_in_a_wide_box_are_overlap_free_and_every_disk_is_stable() {
    let wide = BoxSpec {
        width: 3_000.0,
        height: 200.0,
        overfill: 10.0,
    };
    for (preset, seed) in [("A", 1), ("C", 2)] {
        let packing = rolling_packing(Grading::preset(preset).unwrap(), seed, wide, None);
        assert!(packing.particles.len() > 300);
        assert_exact_and_stable(&packing, &format!("wide {preset} seed {seed}"));
    }
}

#[test]
fn monodisperse_rolling_packings_have_no_coincident_disks_and_terminate() {
    let single = Grading {
        name: "d20".into(),
        description: None,
        classes: vec![SizeClass {
            diameter: 20.0,
            percent: 100.0,
        }],
    };
    let box_spec = BoxSpec {
        width: 500.0,
        height: 300.0,
        overfill: 10.0,
    };
    for seed in 1..=12 {
        let packing = rolling_packing(single.clone(), seed, box_spec, None);
        assert!(packing.particles.len() > 250, "seed {seed}");
        assert_exact_and_stable(&packing, &format!("monodisperse seed {seed}"));
    }
}

#[test]
fn rolling_replaying_its_own_packing_puts_every_disk_back_exactly() {
    let packing = rolling_packing(Grading::preset("B").unwrap(), 3, BoxSpec::default(), None);
    let report = replay(&mut RollingDeposition::default(), &packing).unwrap();
    assert_eq!(report.method, "rolling");
    assert_eq!(report.summary.max_distance, 0.0);
}

#[test]
fn an_event_cap_too_small_fails_naming_the_draw() {
    let params = RollingParams {
        max_events: 1,
        ..RollingParams::default()
    };
    let source = DrawSource::new(Grading::preset("A").unwrap(), Seed::Pcg(1), 250.0).unwrap();
    let err = deposit(
        &mut RollingDeposition::new(params).unwrap(),
        &BoxSpec::default(),
        source,
        &StopRule::default(),
    )
    .unwrap_err();
    match &err {
        Error::Deposition {
            draw: Some(_),
            cause: DepositionFailure::NoRest { max_events: 1, .. },
        } => {}
        other => panic!("not matched as no rest: {other:?}"),
    }
    assert_eq!(err.parameter(), Some(Parameter::MaxEvents));
    assert!(err.to_string().contains("(max_events)"), "{err}");
    assert!(flag_message(&err).contains("(--max-events)"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let out = grainpack(
        dir.path(),
        &words("pack --method rolling --grading A --seed 1 --max-events 1 -o p.json"),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("(--max-events)"), "{}", stderr(&out));
}

#[test]
fn pack_method_rolling_writes_a_packing_with_its_rules_and_tolerances() {
    let dir = tempfile::tempdir().unwrap();
    let out = grainpack(
        dir.path(),
        &words("pack --method rolling --grading A --seed 1 -o r.json"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(dir.path().join("r.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["method"], "rolling");
    let params = &json["run"]["parameters"];
    assert_eq!(params["roll_off"], "right");
    assert_eq!(params["contact_tolerance"], 1e-10);
    assert_eq!(params["angle_tolerance"], 1e-9);
    assert_eq!(params["min_drop"], 1e-12);
    assert_eq!(params["max_events"], 10_000);
    // And the one-step replay of another strategy's packing.
    let out = grainpack(dir.path(), &words("pack --grading A --seed 1 -o e.json"));
    assert!(out.status.success());
    let out = grainpack(
        dir.path(),
        &words("pack --method rolling --replay e.json -o rep.json"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let rep: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("rep.json")).unwrap())
            .unwrap();
    assert_eq!(rep["method"], "rolling");
    assert_eq!(rep["reference_method"], "envelope");
}

#[test]
fn bad_input_to_the_rolling_flags_exits_2_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let base = ["pack", "--grading", "A", "--seed", "1"];
    for (extra, flag) in [
        (
            &["--method", "rolling", "--roll-off", "up"][..],
            "--roll-off",
        ),
        (
            &["--method", "rolling", "--max-events", "0"][..],
            "--max-events",
        ),
        (
            &["--method", "rolling", "--max-events", "-3"][..],
            "--max-events",
        ),
        (
            &["--method", "rolling", "--max-events", "1000001"][..],
            "--max-events",
        ),
        (&["--method", "rolling", "--dx", "0.5"][..], "--dx"),
        (
            &["--method", "rolling", "--friction", "0.5"][..],
            "--friction",
        ),
        (
            &["--method", "rolling", "--max-steps", "10"][..],
            "--max-steps",
        ),
        (
            &["--method", "envelope", "--roll-off", "left"][..],
            "--roll-off",
        ),
        (
            &["--method", "rapier", "--max-events", "10"][..],
            "--max-events",
        ),
        (&["--method", "rollin"][..], "--method"),
    ] {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let out = grainpack(dir.path(), &args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = stderr(&out);
        assert!(err.contains(flag), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    }
}

/// Today's rests as the algorithm placed them before it was made faster (tests/fixtures/
/// rolling_rests.txt, written by `grainpack pack --method rolling --format csv` at commit 3e2ea81):
/// every block `# GRADING SEED WIDTH HEIGHT MAX_DISCARDS` then `x,y` per kept disk. A speed-up may
/// change a last bit, never a rest.
#[test]
fn rolling_puts_every_disk_of_the_recorded_packings_where_it_did_before_it_was_made_faster() {
    let fixture = include_str!("fixtures/rolling_rests.txt");
    let mut blocks = fixture.split("# ").filter(|b| !b.is_empty());
    let mut count = 0;
    for block in blocks.by_ref() {
        let mut lines = block.lines();
        let head: Vec<&str> = lines.next().unwrap().split(' ').collect();
        let grading = match head[0] {
            "d20" => Grading {
                name: "d20".into(),
                description: None,
                classes: vec![SizeClass {
                    diameter: 20.0,
                    percent: 100.0,
                }],
            },
            preset => Grading::preset(preset).unwrap(),
        };
        let [seed, width, height, discards] = [1, 2, 3, 4].map(|i| head[i].parse::<f64>().unwrap());
        let box_spec = BoxSpec {
            width,
            height,
            overfill: 10.0,
        };
        let source = DrawSource::new(grading, Seed::Pcg(seed as u64), box_spec.width).unwrap();
        let stop = StopRule {
            max_discards: discards as usize,
            max_particles: None,
        };
        let packing = deposit(&mut RollingDeposition::default(), &box_spec, source, &stop).unwrap();
        let want: Vec<(f64, f64)> = lines
            .map(|l| {
                let (x, y) = l.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        let what = head.join(" ");
        assert_eq!(packing.particles.len(), want.len(), "{what}: disks kept");
        for (i, (p, w)) in packing.particles.iter().zip(&want).enumerate() {
            let off = (p.x - w.0).hypot(p.y - w.1);
            assert!(
                off <= 1e-9,
                "{what}: disk {i} at ({}, {}), was {w:?}",
                p.x,
                p.y
            );
        }
        count += 1;
    }
    assert_eq!(count, 33);
}
