//! `grainpack forces` on the command line: formats, exit codes and refused flags.

use std::fs;

use grainpack::io::{packing_to_json, FORCES_CSV_HEADER};
use tempfile::TempDir;

use super::packing_of;
use crate::common::{grainpack, stderr, stdout, words};

fn pyramid_file(dir: &TempDir) {
    let r = 10.0;
    let p = packing_of(
        100.0,
        &[
            (40.0, r, r),
            (60.0, r, r),
            (50.0, r + 2.0 * r * (std::f64::consts::PI / 3.0).sin(), r),
        ],
    );
    fs::write(dir.path().join("p.json"), packing_to_json(&p)).unwrap();
}

#[test]
fn forces_writes_json_csv_and_vtk_and_exits_by_the_verdict() {
    let dir = TempDir::new().unwrap();
    pyramid_file(&dir);
    let out = grainpack(dir.path(), &["forces", "p.json", "-o", "f.json"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stdout(&out).starts_with("needs a pull without friction at 1 of 3 disks"));
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.path().join("f.json")).unwrap()).unwrap();
    assert_eq!(json["format"], "grainpack-forces/1");
    assert_eq!(json["summary"]["tension"], serde_json::json!([1]));
    assert_eq!(json["summary"]["feasible"], false);
    let out = grainpack(
        dir.path(),
        &words("forces p.json --least-friction -o l.json"),
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.path().join("l.json")).unwrap()).unwrap();
    let mu = json["summary"]["least_friction"]["mu"].as_f64().unwrap();
    assert!((mu - (2.0 - 3f64.sqrt())).abs() < 2e-3, "{mu}");
    let out = grainpack(
        dir.path(),
        &words("forces p.json --friction 0.5 --format csv"),
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = stdout(&out);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], FORCES_CSV_HEADER);
    // Three disk pairs and two floor contacts, one line each.
    assert_eq!(lines.len(), 1 + 5, "{csv}");
    assert!(stderr(&out).starts_with("admissible at μ = 0.5"));
    let out = grainpack(
        dir.path(),
        &words("forces p.json --friction 0.5 --format vtk -o f.vtk"),
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let vtk = fs::read_to_string(dir.path().join("f.vtk")).unwrap();
    // 3 disks + 2 floor points; 5 lines with five cell arrays.
    assert!(vtk.contains("POINTS 5 double"), "{vtk}");
    assert!(vtk.contains("LINES 5 15"));
    assert!(vtk.contains("CELL_DATA 5\nSCALARS normal_force double 1"));
    assert!(vtk.contains("SCALARS tangential_force double 1"));
}

#[test]
fn forces_refuses_bad_flags_with_exit_2_naming_the_flag_and_writes_nothing() {
    let dir = TempDir::new().unwrap();
    pyramid_file(&dir);
    for (args, flag) in [
        (vec!["--friction", "-1"], "--friction"),
        (vec!["--friction", "nan"], "--friction"),
        (vec!["--wall-friction", "inf"], "--wall-friction"),
        (vec!["--density", "-5"], "--density"),
        (vec!["--density", "0"], "--density"),
        (vec!["--tolerance", "-0.1"], "--tolerance"),
    ] {
        let mut all = vec!["forces", "p.json", "-o", "f.json"];
        all.extend(args);
        let out = grainpack(dir.path(), &all);
        assert_eq!(out.status.code(), Some(2), "{all:?}");
        assert!(
            stderr(&out).starts_with(&format!("error: {flag}: ")),
            "{}",
            stderr(&out)
        );
        assert!(!dir.path().join("f.json").exists());
    }
    let empty = packing_of(100.0, &[]);
    fs::write(dir.path().join("e.json"), packing_to_json(&empty)).unwrap();
    let out = grainpack(dir.path(), &["forces", "e.json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no particles"), "{}", stderr(&out));
    let out = grainpack(dir.path(), &["forces", "p.json", "-o", "p.json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).starts_with("error: --output: "),
        "{}",
        stderr(&out)
    );
}

#[test]
fn render_forces_draws_pulls_in_red_limit_contacts_in_orange_and_a_force_scale() {
    let dir = TempDir::new().unwrap();
    pyramid_file(&dir);
    let out = grainpack(dir.path(), &words("render p.json --forces -o s.svg"));
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = fs::read_to_string(dir.path().join("s.svg")).unwrap();
    assert!(svg.contains("normal force, N/m"));
    // The frictionless pyramid pulls its second floor disk in: one red line.
    assert_eq!(
        svg.matches(r##"stroke="#d22" stroke-width"##).count(),
        1 + 1,
        "{svg}"
    );
    let out = grainpack(
        dir.path(),
        &words("render p.json --forces --least-friction -o l.svg"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = fs::read_to_string(dir.path().join("l.svg")).unwrap();
    // The top's two contacts are at the limit, drawn in orange besides the legend's sample.
    assert_eq!(
        svg.matches(r##"stroke="#f80" stroke-width"##).count(),
        2 + 1,
        "{svg}"
    );
    assert!(svg.contains("at μ* = 0.26"), "{svg}");
    // No pull drawn at μ*, so none in the legend either; the disk shading and the H line are
    // keyed.
    assert_eq!(svg.matches(r##"stroke="#d22""##).count(), 0, "{svg}");
    assert!(svg.contains("disk diameter (shading)") && svg.contains("H, the box height"));
}

#[test]
fn a_force_chain_picture_without_a_force_set_keys_only_what_it_draws() {
    // A disk touching nothing: no force set at any μ, so no lines, and a legend that lists no
    // pull or limit mark and does not call the μ* search frictionless.
    let dir = TempDir::new().unwrap();
    let p = packing_of(100.0, &[(50.0, 10.0, 10.0), (20.0, 60.0, 10.0)]);
    fs::write(dir.path().join("p.json"), packing_to_json(&p)).unwrap();
    let out = grainpack(
        dir.path(),
        &words("render p.json --forces --least-friction -o s.svg"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = fs::read_to_string(dir.path().join("s.svg")).unwrap();
    assert!(svg.contains("none: no force set"), "{svg}");
    for absent in [
        r##"stroke="#d22""##,
        r##"stroke="#f80""##,
        "frictionless",
        "pull",
    ] {
        assert!(!svg.contains(absent), "{absent} in {svg}");
    }
    assert!(svg.contains("μ* searched: none found") && svg.contains("cannot stand"));
    assert!(svg.contains("H, the box height"));
}

#[test]
fn a_force_set_at_least_friction_reports_no_normal_force_below_zero() {
    // A moving pile (rapier-dynamic, grading A, seed 1 of the paper's box, made before its
    // wake test changed) whose set at μ* had one normal force at −2·10⁻⁸ N/m: the solver's
    // rounding of n ≥ 0, which a reader of the file would take for a pull.
    let dir = TempDir::new().unwrap();
    fs::write(
        dir.path().join("p.json"),
        include_str!("../fixtures/moving_pile_a1.json"),
    )
    .unwrap();
    let out = grainpack(
        dir.path(),
        &words("forces p.json --least-friction -o l.json"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.path().join("l.json")).unwrap()).unwrap();
    let normal: Vec<f64> = json["contacts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["normal_force"].as_f64().unwrap())
        .collect();
    assert!(normal.len() > 50, "{}", normal.len());
    assert!(normal.iter().all(|&n| n >= 0.0), "{normal:?}");
}

#[test]
fn a_pile_whose_disks_moved_after_deposition_gets_one_frictionless_verdict_from_the_whole_pile() {
    // Rapier's moving pile, A seed 2: the deposition-order split "needed a pull at 9 of 30
    // disks" (exit 1) while the least-friction search said it stood from μ* = 0.000.
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let out = grainpack(
        d,
        &words("pack --method rapier --pile dynamic --grading A --seed 2 -o m.json"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&fs::read_to_string(d.join(name)).unwrap()).unwrap()
    };
    let split = grainpack(d, &words("forces m.json -o f.json"));
    let least = grainpack(d, &words("forces m.json --least-friction -o l.json"));
    let (f, l) = (read("f.json"), read("l.json"));
    assert_eq!(
        f["summary"]["model"],
        "frictionless-whole-pile",
        "{}",
        stdout(&split)
    );
    let stands = f["summary"]["feasible"].as_bool().unwrap();
    assert_eq!(split.status.code(), Some(if stands { 0 } else { 1 }));
    assert!(
        !stdout(&split).contains("needs a pull"),
        "{}",
        stdout(&split)
    );
    assert_eq!(f["summary"]["tension"], serde_json::json!([]));
    // The same answer as the search's: μ* = 0 exactly when it stands without friction.
    let mu = l["summary"]["least_friction"]["mu"].as_f64();
    assert_eq!(
        stands,
        mu == Some(0.0),
        "{} / {}",
        stdout(&split),
        stdout(&least)
    );
    if stands {
        assert!(
            stdout(&least).starts_with("admissible without friction between disks (μ* = 0)"),
            "{}",
            stdout(&least)
        );
    }
    // A fixed pile keeps the split: its deposition order is its support order.
    let out = grainpack(
        d,
        &words("pack --method rolling --grading A --seed 2 -o r.json"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    grainpack(d, &words("forces r.json -o fr.json"));
    assert_eq!(read("fr.json")["summary"]["model"], "frictionless-split");
}
