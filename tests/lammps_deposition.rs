//! `--method lammps`, LAMMPS' moving pile: the same draws as rapier's moving pile, at rest near
//! where rapier's rests them, overlap-free, read back, deterministic, refused for a box too
//! large. These run the real engine (`lmp`) on narrow boxes of a few disks.

use grainpack::Parameter;
use std::sync::OnceLock;

use grainpack::deposition::{
    deposit, deposit_with, MovingPileDeposition, Rest, RigidBodyParams, Strategy, StrategyKind,
    StrategyParams,
};
use grainpack::deposition::{LammpsDeposition, LammpsDepositionParams, MAX_LAMMPS_DISKS};
use grainpack::draws::DrawSource;
use grainpack::grading::Grading;
use grainpack::packing::{BoxSpec, Packing, StopRule};
use grainpack::rng::Seed;
use grainpack::validate::check_geometry;

use crate::common::{fails_with, grainpack, ok, words};

/// The narrow box of these tests: 80 mm wide, H 30 mm, ΔH 10 mm.
const NARROW: BoxSpec = BoxSpec {
    width: 80.0,
    height: 30.0,
    overfill: 10.0,
};

/// Grading A's pcg draws for seed 1 across `width`.
fn draws(width: f64) -> DrawSource {
    let grading = Grading::preset("A").expect("preset exists");
    DrawSource::new(grading, Seed::Pcg(1), width).unwrap()
}

/// LAMMPS' packing of the narrow box (the paper's stop rule) with the rests it reported, made
/// once for the tests that read it.
fn lammps_packing() -> &'static (Packing, Vec<Rest>) {
    static MADE: OnceLock<(Packing, Vec<Rest>)> = OnceLock::new();
    MADE.get_or_init(|| {
        let mut lammps = LammpsDeposition::new(LammpsDepositionParams::default()).unwrap();
        let mut rests = Vec::new();
        let deposited = deposit_with(
            &mut lammps,
            &NARROW,
            draws(NARROW.width),
            &StopRule::default(),
            &mut |trial| {
                if trial.kept {
                    rests.push(trial.rest);
                }
            },
        )
        .expect("LAMMPS deposits");
        assert_eq!(lammps.first_rest(), &rests[..]);
        (deposited.packing, rests)
    })
}

#[test]
fn lammps_deposits_the_same_draws_as_rapiers_moving_pile_and_rests_them_near_where_it_does() {
    let (packing, _) = lammps_packing();
    let mut rapier = MovingPileDeposition::new(RigidBodyParams::default()).unwrap();
    let reference = deposit(
        &mut rapier,
        &NARROW,
        draws(NARROW.width),
        &StopRule::default(),
    )
    .unwrap();
    assert_eq!(packing.method, "lammps");
    assert!(packing.particles.len() >= 3, "{:?}", packing.particles);
    assert_eq!(packing.discarded, reference.discarded, "the same discards");
    assert_eq!(
        packing.run.as_ref().unwrap().trials,
        reference.run.as_ref().unwrap().trials
    );
    assert_eq!(packing.particles.len(), reference.particles.len());
    for (p, q) in packing.particles.iter().zip(&reference.particles) {
        // The same draw, radius and drop point: the identical draws.
        assert_eq!((p.draw, p.r, p.drop_x), (q.draw, q.r, q.drop_x));
        // At rest within a tenth of a mm of rapier's rest: the same pile, another engine.
        let d = (p.x - q.x).hypot(p.y - q.y);
        assert!(d < 0.1, "draw {}: {d} mm from rapier's", p.draw);
    }
    assert!(packing.unsettled.is_empty(), "{:?}", packing.unsettled);
}

#[test]
fn a_lammps_pile_is_overlap_free_to_a_hundredth_of_a_mm_and_inside_its_box() {
    let (packing, rests) = lammps_packing();
    let report = check_geometry(packing, 0.0);
    assert!(report.max_overlap <= 0.01, "{}", report.max_overlap);
    assert!(report.max_outside <= 0.01, "{}", report.max_outside);
    // Every kept disk first rested below H + ΔH, and the pile has each where it is now.
    assert_eq!(rests.len(), packing.particles.len());
    assert!(rests
        .iter()
        .zip(&packing.particles)
        .all(|(rest, p)| rest.centre.y + p.r <= NARROW.ceiling()));
}

#[test]
fn the_registry_builds_lammps_from_its_method_and_records_its_contact_model() {
    let kind = "lammps".parse::<StrategyKind>().expect("a strategy");
    assert!(kind.moves_pile());
    let strategy = kind.build(&StrategyParams::default()).unwrap();
    assert!(matches!(strategy, Strategy::Lammps(_)));
    assert_eq!(strategy.name(), "lammps");
    let (packing, _) = lammps_packing();
    let parameters = &packing.run.as_ref().unwrap().parameters;
    assert_eq!(parameters["friction"], 0.0);
    assert_eq!(parameters["time_limit"], 10.0);
    assert_eq!(
        parameters["release_gap"],
        RigidBodyParams::default().release_gap
    );
    assert!(parameters["contact_model"]["kn"].as_f64().unwrap() > 0.0);
    assert!(parameters["contact_model"]["dt"].as_f64().unwrap() > 0.0);
}

#[test]
fn running_lammps_twice_gives_the_same_packing_byte_for_byte_and_it_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let line = "pack --method lammps --grading A --seed 1 --width 60 --height 20 --max-particles 3 --friction 0.5";
    for out in ["a.json", "b.json"] {
        let mut args = words(line);
        args.extend(["-o", out]);
        ok(dir.path(), &args);
    }
    let a = std::fs::read(dir.path().join("a.json")).unwrap();
    let b = std::fs::read(dir.path().join("b.json")).unwrap();
    assert!(a == b, "two runs differ");
    let packing = grainpack::io::read_packing(&dir.path().join("a.json")).expect("reads back");
    assert_eq!(packing.method, "lammps");
    assert_eq!(packing.particles.len(), 3);
    let parameters = &packing.run.as_ref().unwrap().parameters;
    assert_eq!(parameters["friction"], 0.5);
    // The grading's radii, 10 to 25 mm, set the contact model.
    assert_eq!(
        (parameters["r_min"].as_f64(), parameters["r_max"].as_f64()),
        (Some(10.0), Some(25.0))
    );
    // Soft contacts: the walls' and the disks' overlaps are micrometres, not rounding.
    ok(dir.path(), &words("check --tolerance 0.01 a.json"));
}

#[test]
fn a_box_too_large_for_lammps_is_refused_in_one_line_naming_the_width() {
    let dir = tempfile::tempdir().unwrap();
    let line = fails_with(
        dir.path(),
        &words("pack --method lammps --grading A --seed 1 --width 2500"),
        "--width",
    );
    assert!(line.contains(&MAX_LAMMPS_DISKS.to_string()), "{line}");
    let wide = BoxSpec {
        width: 2500.0,
        ..BoxSpec::default()
    };
    let mut lammps = LammpsDeposition::new(LammpsDepositionParams::default()).unwrap();
    let err = deposit(&mut lammps, &wide, draws(wide.width), &StopRule::default()).unwrap_err();
    assert_eq!(err.parameter(), Some(Parameter::Width));
    // Its own flags go with --method lammps only, and the others' not with it.
    let out = grainpack(
        dir.path(),
        &words("pack --method rapier --grading A --seed 1 --time-limit 5"),
    );
    assert_eq!(out.status.code(), Some(2));
    fails_with(
        dir.path(),
        &words("pack --method lammps --grading A --seed 1 --pile dynamic"),
        "--pile",
    );
}
