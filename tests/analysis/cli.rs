//! `grainpack analyze` as a user runs it: the `--json` contract, the figures, the errors.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::common::{grainpack, stderr, stdout};

/// Packs preset `grading` with `seed` into `dir` and returns the file.
fn pack(dir: &Path, grading: &str, seed: &str) -> PathBuf {
    let file = dir.join(format!("{grading}-{seed}.json"));
    let out = grainpack(
        dir,
        &[
            "pack",
            "--grading",
            grading,
            "--seed",
            seed,
            "-o",
            file.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    file
}

fn analyze_json(file: &Path, extra: &[&str]) -> Value {
    let mut args = vec!["analyze", file.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    let out = grainpack(file.parent().unwrap(), &args);
    assert!(out.status.success(), "{}", stderr(&out));
    serde_json::from_slice(&out.stdout).expect("--json prints one JSON object")
}

#[test]
fn analyze_json_parses_and_carries_every_key_of_the_contract() {
    let dir = tempfile::tempdir().unwrap();
    let file = pack(dir.path(), "A", "1");
    let v = analyze_json(&file, &[]);
    for key in [
        "particles",
        "void_ratio",
        "porosity",
        "window",
        "contact_tolerance_mm",
        "contacts",
        "wall_contacts",
        "coordination_number",
        "contact_angle_histogram",
        "fabric",
        "grading",
    ] {
        assert!(v.get(key).is_some(), "missing key {key} in {v}");
    }
    let particles = v["particles"].as_u64().unwrap();
    assert!(particles > 0);
    assert_eq!(v["window"], serde_json::json!([0.0, 0.0, 250.0, 125.0]));
    // An envelope packing's contacts are detected with its grid spacing Δx.
    assert_eq!(v["contact_tolerance_mm"].as_f64(), Some(0.5));
    let e = v["void_ratio"].as_f64().unwrap();
    assert!((v["porosity"].as_f64().unwrap() - e / (1.0 + e)).abs() < 1e-12);
    let contacts = v["contacts"].as_u64().unwrap();
    assert!(v["wall_contacts"].as_u64().is_some());
    let z = v["coordination_number"].as_f64().unwrap();
    assert!((z - 2.0 * contacts as f64 / particles as f64).abs() < 1e-12);
    let bins = v["contact_angle_histogram"].as_array().unwrap();
    let centres: Vec<f64> = bins
        .iter()
        .map(|b| b["center_deg"].as_f64().unwrap())
        .collect();
    assert_eq!(
        centres,
        [-75.0, -60.0, -45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0]
    );
    let counted: u64 = bins.iter().map(|b| b["count"].as_u64().unwrap()).sum();
    assert_eq!(counted, contacts);
    let fabric = &v["fabric"];
    assert_eq!(fabric["eigenvalues"].as_array().unwrap().len(), 2);
    assert!(fabric["anisotropy"].as_f64().is_some());
    assert!(fabric.get("principal_direction_deg").is_some());
    let grading = &v["grading"];
    assert!(grading["target"]
        .as_str()
        .unwrap()
        .contains("reconstruction"));
    let points = grading["points"].as_array().unwrap();
    let diameters: Vec<f64> = points
        .iter()
        .map(|p| p["diameter_mm"].as_f64().unwrap())
        .collect();
    assert_eq!(diameters, [20.0, 30.0, 40.0, 50.0]);
    for p in points {
        assert!(p["result_percent_finer"].as_f64().is_some());
        assert!(p["target_percent_finer"].as_f64().is_some());
    }
}

#[test]
fn analyze_json_void_ratio_agrees_with_the_segment_formula_over_the_disks_crossing_h() {
    // Independently of the window code: the disks of a packing are inside the walls and above
    // the floor, so only H cuts them, and the solid below H is the full disks less the segments
    // above H.
    let dir = tempfile::tempdir().unwrap();
    let file = pack(dir.path(), "B", "7");
    let packing: Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    let (width, height) = (
        packing["box"]["width"].as_f64().unwrap(),
        packing["box"]["height"].as_f64().unwrap(),
    );
    let solid: f64 = packing["particles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let (y, r) = (p["y"].as_f64().unwrap(), p["r"].as_f64().unwrap());
            let full = std::f64::consts::PI * r * r;
            let d = height - y; // the H line's height above the centre
            if d >= r {
                full
            } else if d <= -r {
                0.0
            } else {
                full - (r * r * (d / r).acos() - d * (r * r - d * d).sqrt())
            }
        })
        .sum();
    let expected = (width * height - solid) / solid;
    let v = analyze_json(&file, &[]);
    let e = v["void_ratio"].as_f64().unwrap();
    assert!(
        (e - expected).abs() < 1e-9,
        "void ratio {e}, expected {expected}"
    );
}

#[test]
fn analyze_writes_the_rose_and_the_grading_plot_with_the_reconstruction_label() {
    let dir = tempfile::tempdir().unwrap();
    let file = pack(dir.path(), "C", "3");
    let rose = dir.path().join("rose.svg");
    let plot = dir.path().join("grading.svg");
    let out = grainpack(
        dir.path(),
        &[
            "analyze",
            file.to_str().unwrap(),
            "--rose",
            rose.to_str().unwrap(),
            "--grading-plot",
            plot.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = stdout(&out);
    assert!(summary.contains("void ratio"), "{summary}");
    let rose = std::fs::read_to_string(rose).unwrap();
    assert!(
        rose.starts_with("<svg") && rose.contains("contacts"),
        "{rose}"
    );
    let plot = std::fs::read_to_string(plot).unwrap();
    assert!(plot.starts_with("<svg"));
    assert!(plot.contains("reconstruction of Konishi (1971) Fig. 2"));
}

#[test]
fn analyze_refuses_bad_windows_tolerances_and_empty_files_in_one_line_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let file = pack(dir.path(), "A", "2");
    let f = file.to_str().unwrap();
    let empty = dir.path().join("empty.json");
    let mut text: Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    text["particles"] = serde_json::json!([]);
    std::fs::write(&empty, text.to_string()).unwrap();
    let cases: [(&[&str], &str); 6] = [
        (&["analyze", f, "--window", "0,0,300,100"], "--window"),
        (&["analyze", f, "--window", "10,10,10,50"], "--window"),
        (&["analyze", f, "--window", "-5,0,100,100"], "--window"),
        (&["analyze", f, "--window", "1,2,3"], "--window"),
        (
            &["analyze", f, "--contact-tolerance", "-0.1"],
            "--contact-tolerance",
        ),
        (&["analyze", empty.to_str().unwrap()], "particles"),
    ];
    for (args, names) in cases {
        let out = grainpack(dir.path(), args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(names), "{args:?}: {err}");
    }
}
