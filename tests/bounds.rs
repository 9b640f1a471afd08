//! Work bounded by what it needs: the neighbour search whatever the sizes, typed and bounded
//! inputs, limits checked before the work, numbers printed in full nowhere.

use grainpack::io::command_line::flag_message;
use std::fs;
use std::path::Path;

use grainpack::analysis::{detect_contacts, DEFAULT_CONTACT_TOLERANCE};
use grainpack::geometry::Disk;
use grainpack::packing::{BoxSpec, ContactTarget, Packing};
use grainpack::validate::{check_geometry, holds_up, support_angles, unsupported_disks};
use tempfile::TempDir;

use crate::common::{
    close_pairs_by_brute_force, detected_pairs, envelope_packing, fails_with, grainpack,
    hand_built, stderr, stdout, words,
};

/// A packing of `disks` in a box of `width` × `height`, drawn in order.
fn packing_of(disks: &[Disk], width: f64, height: f64) -> Packing {
    let box_spec = BoxSpec {
        width,
        height,
        overfill: 0.0,
    };
    let disks: Vec<_> = disks.iter().map(|d| (d.x, d.y, d.r)).collect();
    hand_built("rapier", box_spec, &disks)
}

/// A 200 × 200 square lattice of touching 1 mm disks under one disk of radius `big`.
fn lattice_under(big: f64) -> Packing {
    let mut disks: Vec<Disk> = (0..40_000)
        .map(|k| Disk::new(0.5 + (k % 200) as f64, 0.5 + (k / 200) as f64, 0.5))
        .collect();
    disks.push(Disk::new(5e5, 201.0 + big, big));
    packing_of(&disks, 1e6, 1e6)
}

#[test]
fn one_huge_disk_among_small_ones_does_not_widen_the_neighbour_search() {
    // With cells as wide as the largest disk every small disk was a candidate of every other
    // (20 s for check, contacts never finished); the search's candidate bound would then stop
    // it and call the lattice a heap.
    let packing = lattice_under(4.9e5);
    let report = check_geometry(&packing, 0.0);
    assert!(!report.heaped, "{}", report.verdict());
    assert!(report.passes(), "{}", report.verdict());
    let contacts = detect_contacts(&packing, DEFAULT_CONTACT_TOLERANCE).unwrap();
    let between = contacts
        .iter()
        .filter(|c| matches!(c.b, ContactTarget::Particle(_)))
        .count();
    // 2 · 200 · 199 lattice neighbours; the big disk is 1 mm above the top row.
    assert_eq!(between, 2 * 200 * 199);
}

#[test]
fn the_neighbour_search_finds_what_a_scan_of_every_pair_finds() {
    // Radii over nine orders of magnitude, a disk covering hundreds, a touching tiny pair.
    let mut state = 12345u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut disks = vec![Disk::new(500.0, 500.0, 400.0)];
    for _ in 0..600 {
        let r = 10f64.powf(-6.0 + 8.0 * next());
        disks.push(Disk::new(1000.0 * next(), 1000.0 * next(), r));
    }
    disks.push(Disk::new(3.0, 3.0, 1e-9));
    disks.push(Disk::new(3.0, 3.0 + 2e-9, 1e-9));
    let packing = packing_of(&disks, 2000.0, 2000.0);
    for tolerance in [0.0, 0.5, 20.0] {
        let mut found = detected_pairs(&packing, tolerance);
        found.sort_unstable();
        let all = close_pairs_by_brute_force(&disks, tolerance);
        assert_eq!(found, all, "tolerance {tolerance}");
    }
    // The deepest overlap too, with its pair.
    let report = check_geometry(&packing, 0.0);
    let mut deepest = (0.0, None);
    for i in 0..disks.len() {
        for j in i + 1..disks.len() {
            let overlap = -disks[i].gap(&disks[j]);
            if overlap > deepest.0 {
                deepest = (overlap, Some((i, j)));
            }
        }
    }
    assert_eq!(report.max_overlap, deepest.0);
    assert_eq!(report.worst_pair.map(|w| (w.a, w.b)), deepest.1);
}

#[test]
fn a_heap_of_coincident_disks_fails_the_check_without_the_quadratic_scan() {
    let disks = vec![Disk::new(10.0, 10.0, 1.0); 20_000];
    let report = check_geometry(&packing_of(&disks, 20.0, 20.0), 0.0);
    assert!(report.heaped);
    assert!(!report.passes());
    assert!(
        report.verdict().contains("heaped on one another"),
        "{}",
        report.verdict()
    );
}

#[test]
fn the_unsupported_count_through_the_neighbour_search_is_the_scan_of_earlier_disks() {
    for (preset, seed) in [("A", 1), ("B", 2), ("C", 3)] {
        let packing = envelope_packing(preset, seed);
        let disks = packing.disks();
        let tolerance = 0.5;
        let scanned: Vec<(usize, usize)> = disks
            .iter()
            .enumerate()
            .filter_map(|(i, d)| {
                let angles = support_angles(d, &disks[..i], &packing.box_spec, tolerance);
                (!holds_up(&angles)).then_some((i, angles.len()))
            })
            .collect();
        let found: Vec<(usize, usize)> = unsupported_disks(&packing, tolerance)
            .iter()
            .map(|u| (u.particle, u.supports))
            .collect();
        assert!(!scanned.is_empty(), "{preset} {seed}: no lid to compare");
        assert_eq!(found, scanned, "{preset} {seed}");
    }
}

/// A one-disk packing of `method` written by `pack`, as JSON for editing, in `dir/name`.
fn one_disk_packing(dir: &Path, method: &str) -> serde_json::Value {
    let out = grainpack(
        dir,
        &[
            "pack",
            "--method",
            method,
            "--grading",
            "A",
            "--seed",
            "1",
            "--max-particles",
            "1",
            "-o",
            "one.json",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    serde_json::from_str(&fs::read_to_string(dir.join("one.json")).unwrap()).unwrap()
}

#[test]
fn a_huge_parameters_tree_is_refused_as_it_is_read() {
    // Read into an untyped tree, a 51 MB array took 1.5 GB; the reader now stops at the bound.
    let dir = TempDir::new().unwrap();
    let mut p = one_disk_packing(dir.path(), "envelope");
    p["run"]["parameters"] = serde_json::json!(vec![0; 10_000]);
    fs::write(dir.path().join("big.json"), p.to_string()).unwrap();
    fails_with(
        dir.path(),
        &["check", "big.json"],
        "holds more than 256 values",
    );
    let mut p = one_disk_packing(dir.path(), "envelope");
    p["run"]["parameters"] = serde_json::json!({"dx": 0.5, "deep": [[[[[1]]]]]});
    fs::write(dir.path().join("deep.json"), p.to_string()).unwrap();
    fails_with(dir.path(), &["check", "deep.json"], "nests deeper than 4");
}

#[test]
fn an_unknown_field_in_a_strategys_parameters_is_refused() {
    let dir = TempDir::new().unwrap();
    for (method, field) in [
        ("envelope", "dx"),
        ("rapier", "contact_hz"),
        ("rolling", "max_events"),
    ] {
        let mut p = one_disk_packing(dir.path(), method);
        assert!(p["run"]["parameters"].get(field).is_some(), "{method}");
        p["run"]["parameters"]["typo"] = serde_json::json!(1);
        fs::write(dir.path().join("typo.json"), p.to_string()).unwrap();
        fails_with(
            dir.path(),
            &["check", "typo.json"],
            "run.parameters.typo: unknown field `typo`",
        );
        // A wrong type names its field too.
        let mut p = one_disk_packing(dir.path(), method);
        p["run"]["parameters"][field] = serde_json::json!([1]);
        fs::write(dir.path().join("type.json"), p.to_string()).unwrap();
        fails_with(
            dir.path(),
            &["analyze", "type.json"],
            &format!("run.parameters.{field}"),
        );
    }
    // A strategy grainpack does not know keeps its own (bounded) parameters.
    let mut p = one_disk_packing(dir.path(), "envelope");
    p["method"] = serde_json::json!("mine");
    p["run"]["parameters"] = serde_json::json!({"stiffness": 3, "mode": "slow"});
    fs::write(dir.path().join("mine.json"), p.to_string()).unwrap();
    let out = grainpack(dir.path(), &["check", "mine.json"]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn a_strategys_parameters_as_a_positional_array_are_refused_and_checked_as_the_flags_are() {
    // serde took `[-5]` as an envelope's Δx, past the check of `run.parameters.dx` by name.
    let dir = TempDir::new().unwrap();
    for (method, fields) in [
        ("envelope", serde_json::json!([-5])),
        ("rapier", serde_json::json!([1, 4])),
        (
            "rolling",
            serde_json::json!([1e-10, 1e-9, 1e-12, 0, "right"]),
        ),
    ] {
        let mut p = one_disk_packing(dir.path(), method);
        p["run"]["parameters"] = fields;
        fs::write(dir.path().join("seq.json"), p.to_string()).unwrap();
        for command in ["check", "analyze", "render"] {
            let mut args = vec![command, "seq.json"];
            if command == "render" {
                args.extend(["-o", "seq.svg"]);
            }
            fails_with(
                dir.path(),
                &args,
                "seq.json: run.parameters: must be an object of named parameters (as `pack` writes them), got an array",
            );
        }
        assert!(!dir.path().join("seq.svg").exists());
    }
    // The object form's values meet the flags' checks, named by their field.
    for (method, field, value, needle) in [
        (
            "rapier",
            "dt",
            serde_json::json!(-1.0),
            "run.parameters.dt: must be a positive number",
        ),
        (
            "rolling",
            "max_events",
            serde_json::json!(0),
            "run.parameters.max_events: must be at least 1",
        ),
        (
            "rolling",
            "min_drop",
            serde_json::json!(1.0),
            "run.parameters.min_drop: must be in (0, 0.001]",
        ),
    ] {
        let mut p = one_disk_packing(dir.path(), method);
        p["run"]["parameters"][field] = value;
        fs::write(dir.path().join("bad.json"), p.to_string()).unwrap();
        fails_with(dir.path(), &["analyze", "bad.json"], needle);
    }
}

#[test]
fn every_scenario_count_is_bounded_and_checked_before_the_run() {
    let dir = TempDir::new().unwrap();
    fs::write(
        dir.path().join("wide.json"),
        r#"{"name": "my sand", "classes": [{"diameter": 300.0, "percent": 100.0}]}"#,
    )
    .unwrap();
    let head = "name = \"x\"\ngradings = [\"A\"]\nstrategies = [\"envelope\"]\n";
    let seeds = "seeds = { first = 1, count = 2 }\n";
    let many_dx = format!("[sweep]\ndx = [{}]\n", vec!["1.0"; 101].join(", "));
    let cases: Vec<(String, &str)> = vec![
        (format!("{head}seeds = {{ first = 1, count = 1000000000 }}\n"), "seeds.count: must be within 1-10000, got 1000000000"),
        (format!("{head}{seeds}[sweep]\nseeds = {{ first = 1, count = 20000 }}\n"), "sweep.seeds.count"),
        (format!("{head}{seeds}[failures]\nkonishi_seed_pairs = 9000000000000000000\n"), "failures.konishi_seed_pairs: must be at most 100000"),
        (format!("{head}{seeds}[failures]\nkonishi_numbers_needed = 1000000000000\n"), "failures.konishi_numbers_needed: must be at most 200000"),
        // The one validator of --max-steps, naming the field (not the flag) in a scenario file.
        (format!("{head}{seeds}[failures]\nshort_max_steps = 1000001\n"), "failures.short_max_steps: max_steps: must be within 1-1000000"),
        (format!("{head}{seeds}max_discards = 1000001\n"), "s5.toml: max_discards: must be within 1-1000000, got 1000001"),
        (format!("{head}{seeds}[agreement]\ngallery = 1000000000\n"), "agreement.gallery: must be at most 100"),
        (format!("{head}{seeds}{many_dx}"), "sweep.dx: has 101 entries, at most 100"),
        (format!("{head}{seeds}[failures]\ncoarse_solver = {{ steps_per_second = 30.0, contact_hz = 1e300 }}\n"), "contact_hz: must be at most 1000000 Hz (the finest time step's rate), got 1e300"),
        // A box too low for any disk, before the run rather than "no particles" after it.
        (format!("{head}{seeds}[box]\nwidth = 250.0\nheight = 1.0\noverfill = 0.0\n"), "box.height: H + ΔH = 1 mm is lower than the smallest disk of gradings[0]"),
        // A grading file's class too wide is named by the file, not by the grading's name.
        ("name = \"x\"\ngradings = [\"wide.json\"]\nstrategies = [\"envelope\"]\nseeds = { first = 1, count = 2 }\n".to_string(), "gradings[0]: "),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("s{i}.toml"));
        fs::write(&path, text).unwrap();
        let err = grainpack::compare::scenario::Scenario::load(&path)
            .unwrap_err()
            .to_string();
        assert!(err.contains(needle), "{needle}: {err}");
    }
    let err = grainpack::compare::scenario::Scenario::load(&dir.path().join("s10.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("wide.json: classes[0].diameter: 300 mm is not narrower")
            && !err.contains("my sand"),
        "{err}"
    );
    // The run itself refuses the low box at once, naming the field.
    fails_with(dir.path(), &["compare", "s9.toml"], "box.height");
}

#[test]
fn a_grading_file_too_wide_for_the_box_is_named_by_the_file() {
    let dir = TempDir::new().unwrap();
    fs::write(
        dir.path().join("g.json"),
        r#"{"name": "my sand", "classes": [{"diameter": 20.0, "percent": 100.0}]}"#,
    )
    .unwrap();
    for command in [&["pack"][..], &["sample", "--count", "3"]] {
        let args = [command, &words("--grading g.json --seed 1 --width 10")].concat();
        let err = fails_with(
            dir.path(),
            &args,
            "g.json: classes[0].diameter: 20 mm is not narrower than the box (--width 10)",
        );
        assert!(!err.contains("my sand"), "{err}");
    }
}

#[test]
fn a_run_without_a_particle_count_stops_at_the_documented_limit() {
    use grainpack::deposition::{StopRule, MAX_PARTICLES};
    // A 1 mm grading in a tall box grew until the allocator aborted; the limit now ends it
    // (measured by hand at 10⁷ disks: docs/performance.md).
    assert_eq!(StopRule::default().particle_limit(), MAX_PARTICLES);
    let over = StopRule {
        max_particles: Some(MAX_PARTICLES + 1),
        ..StopRule::default()
    };
    assert!(flag_message(&over.validate().unwrap_err())
        .contains("--max-particles: must be at most 10000000"));
}

#[test]
fn render_draws_the_contacts_analyze_and_contacts_count() {
    // It detected at 0.05 mm, not at the envelope's Δx: 56 lines against 72 contacts.
    let dir = TempDir::new().unwrap();
    let run = |args: &[&str]| {
        let out = grainpack(dir.path(), args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        out
    };
    run(&words("pack --grading A --seed 1 -o p.json"));
    run(&words("render p.json --contacts -o c.svg"));
    run(&["render", "p.json", "-o", "plain.svg"]);
    let csv = stdout(&run(&["contacts", "p.json", "--format", "csv"]));
    let contacts = csv.lines().count() - 1;
    let lines = |name: &str| {
        fs::read_to_string(dir.path().join(name))
            .unwrap()
            .matches("<line")
            .count()
    };
    assert!(contacts > 60, "{contacts}");
    // And the contact line's legend entry.
    assert_eq!(lines("c.svg") - lines("plain.svg"), contacts + 1);
}

#[test]
fn render_bounds_the_contact_lines_of_an_svg_as_it_bounds_its_disks() {
    // 2 disks with 2 M contacts made a 176 MB SVG: the disk count was the only bound. Here 26,000
    // disks (within the SVG's 200,000) list 31 distinct contacts each (within a file's 32).
    let dir = TempDir::new().unwrap();
    let n = 26_000usize;
    let mut p = Packing::new("hand", BoxSpec::default());
    p.particles = (0..n)
        .map(|i| grainpack::packing::Particle {
            x: 1.0 + (i % 200) as f64,
            y: 1.0 + (i / 200) as f64,
            r: 0.5,
            drop_x: 1.0 + (i % 200) as f64,
            draw: i,
        })
        .collect();
    p.contacts = Some(
        (0..n)
            .flat_map(|a| (1..=31).map(move |k| (a, (a + k) % n)))
            .map(|(a, b)| grainpack::packing::Contact {
                a: a.min(b),
                b: ContactTarget::Particle(a.max(b)),
                normal: [1.0, 0.0],
                gap: 0.0,
            })
            .collect(),
    );
    fs::write(
        dir.path().join("many.json"),
        grainpack::io::packing_to_json(&p),
    )
    .unwrap();
    fails_with(
        dir.path(),
        &words("render many.json --contacts -o many.svg"),
        "--contacts: many.svg: 806000 contacts make an SVG of about 72 MB",
    );
    assert!(!dir.path().join("many.svg").exists());
    // Without the contacts the disks alone are drawn.
    let out = grainpack(dir.path(), &words("render many.json -o disks.svg"));
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn numbers_a_user_gave_are_echoed_in_short_form() {
    let dir = TempDir::new().unwrap();
    let err = fails_with(
        dir.path(),
        &words("pack --grading A --seed 1 --dx 1e300"),
        "--dx 1e300)",
    );
    assert!(err.len() < 200, "{err}");
    // A radius of 5e-324 in the grading lines of analyze.
    let mut p = one_disk_packing(dir.path(), "envelope");
    let second = p["particles"][0].clone();
    let mut tiny = second.clone();
    tiny["r"] = serde_json::json!(5e-324);
    tiny["draw"] = serde_json::json!(7);
    p["particles"] = serde_json::json!([second, tiny]);
    fs::write(dir.path().join("tiny.json"), p.to_string()).unwrap();
    let out = grainpack(dir.path(), &["analyze", "tiny.json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("  d 1e-323 mm: result"), "{text}");
    assert!(text.lines().all(|l| l.len() < 200), "{text}");
}

#[test]
fn exactly_a_million_grid_points_are_accepted() {
    // 150 / 0.00015 is 1000000.0000000001 in floating point.
    let dir = TempDir::new().unwrap();
    let ok = grainpack(
        dir.path(),
        &words("pack --grading A --seed 1 --width 150 --dx 0.00015 --max-particles 1 -o p.json"),
    );
    assert!(ok.status.success(), "{}", stderr(&ok));
    fails_with(
        dir.path(),
        &words("pack --grading A --seed 1 --width 150 --dx 0.000149 --max-particles 1 -o p.json"),
        "--dx: 0.000149 mm puts more than 1000000 grid points across the 150 mm box",
    );
}

#[test]
fn a_pack_that_outgrows_a_memory_limit_ends_naming_max_particles_not_aborting() {
    // Under `ulimit -v` 250 MB the default cap of 10⁷ disks in a 1 km box aborted (exit 134) at
    // an allocation of the pile's.
    use std::os::unix::process::CommandExt;
    let dir = TempDir::new().unwrap();
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_grainpack"));
    command.current_dir(dir.path()).args(words(
        "pack --grading A --seed 1 --method rolling --width 1e6 --height 1e6 -o p.json",
    ));
    // SAFETY: setrlimit in the child before exec.
    unsafe {
        command.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: 250 << 20,
                rlim_max: 250 << 20,
            };
            libc::setrlimit(libc::RLIMIT_AS, &limit);
            Ok(())
        });
    }
    let out = command.output().unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with("error: --max-particles: out of memory at ") && err.lines().count() == 1,
        "{err}"
    );
    assert!(!dir.path().join("p.json").exists());
}

#[test]
fn a_nudge_farther_than_rapiers_speed_limit_lets_it_travel_is_refused_and_one_within_is_honoured() {
    // rapier caps a body's speed at 400 mm/s: a 5 mm nudge moved a disk 2.167 mm, as 3 and 20 did.
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let out = grainpack(
        d,
        &words("pack --grading A --seed 1 --max-particles 3 -o p3.json"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    for nudge in ["2.2", "5", "20"] {
        fails_with(
            d,
            &[
                "check",
                "--physics",
                "--threshold",
                "100",
                "--nudge",
                nudge,
                "p3.json",
            ],
            "--nudge: at most 2.166 mm: ",
        );
    }
    // Within the limit, a disk on the floor (neutral) ends the nudge that far away.
    let out = grainpack(
        d,
        &words("check --physics --threshold 100 --nudge 2 p3.json -o r.json"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let report: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.join("r.json")).unwrap()).unwrap();
    let moved = report["max_distance"].as_f64().unwrap();
    assert!((moved - 2.0).abs() < 0.01, "{moved}");
}

#[test]
fn the_physics_check_refuses_a_threshold_no_run_can_resolve() {
    // A threshold of 1e300 with a 1e299 nudge reported ok while the nudged runs turned NaN.
    let dir = TempDir::new().unwrap();
    one_disk_packing(dir.path(), "envelope");
    fails_with(
        dir.path(),
        &words("check --physics --threshold 1e300 --nudge 1e299 one.json"),
        "--threshold: must be a positive number of mm up to 1000000, got 1e300",
    );
}
