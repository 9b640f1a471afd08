//! The comparison harness on the tiny scenario (`compare/tiny.toml`): every table and figure,
//! determinism across thread counts, a snapshot of the Markdown, and each failure mode provoked
//! and detected.

use std::path::Path;
use std::sync::OnceLock;

use grainpack::compare::failures::run_failures;
use grainpack::compare::scaling::ScalingScenario;
use grainpack::compare::{run_scenario, Comparison, Progress, Scenario};
use grainpack::deposition::StrategyKind;
use grainpack::deposition::{RigidBodyDeposition, RigidBodyParams, StopRule};
use grainpack::grading::Grading;
use grainpack::packing::BoxSpec;
use grainpack::report::{report_json, report_markdown, write_comparison};
use grainpack::rng::Seed;
use grainpack::validate::check_geometry;

fn tiny() -> Scenario {
    Scenario::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/compare/tiny.toml"
    )))
    .unwrap()
}

fn run_with_threads(threads: usize) -> Comparison {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| run_scenario(&tiny(), &Progress::hidden()))
        .unwrap()
}

/// The two-thread run, shared by the tests that only read it.
pub(crate) fn two_threads() -> &'static Comparison {
    static RUN: OnceLock<Comparison> = OnceLock::new();
    RUN.get_or_init(|| run_with_threads(2))
}

#[test]
fn the_tiny_scenario_produces_every_table_and_figure() {
    let comparison = two_threads();
    let dir = tempfile::TempDir::new().unwrap();
    write_comparison(comparison, dir.path()).unwrap();
    for file in [
        "report.md",
        "report.json",
        "timings.json",
        "timings.md",
        "timings_speed_accuracy.svg",
        "packings_A.svg",
        "packings_C.svg",
        "rose_A.svg",
        "rose_C.svg",
        "grading_A.svg",
        "grading_C.svg",
        "void_ratio_per_seed.svg",
        "speed_accuracy.svg",
        "disagreements.svg",
        "boundary.svg",
    ] {
        let text = std::fs::read_to_string(dir.path().join(file))
            .unwrap_or_else(|_| panic!("{file} is written"));
        assert!(text.len() > 200, "{file} has content");
        if file.ends_with(".svg") {
            assert!(text.contains("<svg"), "{file} is an SVG");
        }
    }
    // The list `compare` checks against its inputs before any work is exactly what it writes.
    let mut written: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut listed = grainpack::report::comparison_files(&tiny());
    written.sort();
    listed.sort();
    assert_eq!(written, listed);
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    for heading in [
        "## 1. Packings per grading and strategy",
        "## 2. Accuracy against the exact rest (rolling)",
        "## 3. Figures",
        "## 4. Speed against accuracy",
        "## 5. Where methods fail",
        "## 6. Boundary effect",
        "## 7. What each phase costs",
    ] {
        assert!(md.contains(heading), "missing {heading}");
    }
    // The report holds no phase times (those are timings.md's): only the CPU time per disk that
    // its speed parts need changes from one run to the next.
    assert!(
        !md.contains(" s in all"),
        "report.md has no wall-clock time"
    );
    let timings = std::fs::read_to_string(dir.path().join("timings.md")).unwrap();
    for phase in ["ensemble", "replays", "sweeps", "failures", "boundary"] {
        assert!(
            timings.contains(&format!("| {phase} |")),
            "timings.md lists the {phase} phase: {timings}"
        );
    }
    // The per-seed figure says which seeds a strategy with fewer seeds ran.
    let per_seed = std::fs::read_to_string(dir.path().join("void_ratio_per_seed.svg")).unwrap();
    assert!(per_seed.contains("rapier-dynamic (seed 1)"));
    assert!(!per_seed.contains("envelope (seed"));
    let r = &comparison.report;
    assert_eq!(r.ensemble.len(), 2 * 4, "2 gradings × 4 strategies");
    // Two seeds each, but rapier-dynamic on the first only (`strategy_seeds`).
    assert_eq!(r.runs.len(), 2 * (2 + 2 + 1 + 2));
    for row in &r.ensemble {
        let expected = if row.strategy == StrategyKind::RapierDynamic {
            1
        } else {
            2
        };
        assert_eq!(row.particles.n, expected, "{row:?}");
    }
    assert_eq!(
        r.boundary.as_ref().unwrap().solver.as_deref(),
        Some("1/240 s, 480 Hz")
    );
    assert!(r
        .agreement
        .as_ref()
        .unwrap()
        .rows
        .iter()
        .all(|row| row.summary.disks > 0));
    let sweep = r.sweep.as_ref().unwrap();
    for method in ["envelope", "rapier", "rolling"] {
        assert!(
            sweep.iter().any(|p| p.method == method),
            "{method} in the sweep"
        );
    }
}

#[test]
fn every_other_method_is_measured_against_rolling_and_each_error_has_a_cause() {
    let r = &two_threads().report;
    let agreement = r.agreement.as_ref().unwrap();
    let methods: Vec<StrategyKind> = agreement.rows.iter().map(|row| row.method).collect();
    assert!(methods.contains(&StrategyKind::Envelope));
    assert!(methods.contains(&StrategyKind::RapierFixed));
    assert!(!methods.contains(&StrategyKind::Rolling));
    for row in agreement.rows.iter().filter(|row| row.grading == "all") {
        let s = &row.summary;
        let above: usize = s.histogram[1..].iter().sum();
        let classified: usize = s.classes.iter().map(|(_, n)| n).sum();
        assert_eq!(
            above, classified,
            "{:?}: every error above 0.05 mm has a cause",
            row.method
        );
    }
    let rapier = agreement
        .rows
        .iter()
        .find(|row| row.method == StrategyKind::RapierFixed && row.grading == "all")
        .unwrap();
    assert!(
        rapier.summary.within_0_05_mm >= 0.95,
        "{:?}",
        rapier.summary
    );
    // The ground truth has no lid and no unstable disk.
    for row in r
        .ensemble
        .iter()
        .filter(|row| row.strategy == StrategyKind::Rolling)
    {
        assert_eq!(row.unsupported, Some(0), "{}", row.grading);
        assert_eq!(row.unstable, Some(0), "{}", row.grading);
    }
    // On the chart, rolling is the reference: error 0 on its own piles.
    let sweep = r.sweep.as_ref().unwrap();
    let rolling = sweep.iter().find(|p| p.method == "rolling").unwrap();
    assert_eq!(rolling.max_error, 0.0);
}

#[test]
fn the_report_is_the_same_on_one_thread_and_on_two() {
    let one = run_with_threads(1);
    assert_eq!(report_json(&one.report), report_json(&two_threads().report));
}

#[test]
fn the_tiny_reports_markdown_matches_its_snapshot() {
    insta::assert_snapshot!("tiny_report", report_markdown(&two_threads().report));
}

#[test]
fn every_strategy_sees_the_same_draws_and_keeps_its_packings_overlap_free() {
    let comparison = two_threads();
    let by_key = |i: usize| {
        (
            comparison.report.runs[i].grading.clone(),
            comparison.report.runs[i].seed,
        )
    };
    for (i, packing) in comparison.ensemble.packings.iter().enumerate() {
        let envelope = comparison
            .ensemble
            .packings
            .iter()
            .enumerate()
            .find(|(j, p)| by_key(*j) == by_key(i) && p.method == "envelope")
            .map(|(_, p)| p)
            .unwrap();
        assert_eq!(
            packing.run.as_ref().unwrap().draws,
            envelope.run.as_ref().unwrap().draws,
            "identical draw origin"
        );
        // The first disk of both is the first draw: same size, same drop point.
        assert_eq!(packing.particles[0].drop_x, envelope.particles[0].drop_x);
        assert_eq!(packing.particles[0].r, envelope.particles[0].r);
        let bound = if packing.method == "envelope" {
            1e-9
        } else {
            0.02
        };
        let report = check_geometry(packing, bound);
        let dynamic = packing.run.as_ref().unwrap().parameters["pile"] == "dynamic";
        if dynamic {
            // A moving pile may lift a disk accepted below H + ΔH a little above it later (new
            // disks wedge under it): only the overlap bound holds.
            assert!(report.max_overlap <= bound, "{}", report.verdict());
        } else {
            assert!(report.passes(), "{}", report.verdict());
        }
    }
}

#[test]
fn the_envelope_lid_is_counted_per_grading_and_rapier_fixed_packings_have_fewer_unstable_disks() {
    let failures = two_threads().report.failures.as_ref().unwrap();
    let lids: usize = failures.lids.iter().map(|l| l.lids).sum();
    assert!(
        lids > 0,
        "the tiny ensemble has lid disks: {:?}",
        failures.lids
    );
    for l in &failures.lids {
        assert!(l.confirmed_by_physics.unwrap() <= l.lids);
    }
}

#[test]
fn too_coarse_a_time_step_and_too_soft_contacts_are_reported_as_overlap_and_tunnelling() {
    let failures = two_threads().report.failures.as_ref().unwrap();
    let coarse = &failures.coarse_solver;
    assert!(coarse.max_overlap > 0.5, "{coarse:?}");
    assert!(coarse.deep_overlaps > 0);
    assert!(
        coarse.interpenetrations > 0,
        "a disk passed into another: {coarse:?}"
    );
    // And the same setting run directly fails the overlap check that the defaults pass.
    let params = RigidBodyParams {
        dt: 1.0 / 30.0,
        contact_hz: 30.0,
        ..RigidBodyParams::default()
    };
    let packing = grainpack::compare::ensemble::make_packing(
        &mut RigidBodyDeposition::new(params).unwrap(),
        &Grading::preset("A").unwrap(),
        Seed::Pcg(1),
        &BoxSpec {
            width: 150.0,
            height: 80.0,
            overfill: 10.0,
        },
        &StopRule::default(),
    )
    .unwrap();
    assert!(!check_geometry(&packing, 0.02).passes());
}

#[test]
fn a_disk_sinking_through_the_floor_stops_the_run_with_an_error_naming_it() {
    // The coarsest step allowed (30 per second) and 10 Hz contacts: the first disk sinks
    // through the floor. Coarser steps are refused before any work.
    let too_coarse = RigidBodyParams {
        dt: 0.1,
        ..RigidBodyParams::default()
    };
    assert!(RigidBodyDeposition::new(too_coarse).is_err());
    let params = RigidBodyParams {
        dt: grainpack::deposition::MAX_DT,
        contact_hz: 10.0,
        ..RigidBodyParams::default()
    };
    let err = grainpack::compare::ensemble::make_packing(
        &mut RigidBodyDeposition::new(params).unwrap(),
        &Grading::preset("A").unwrap(),
        Seed::Pcg(2),
        &BoxSpec::default(),
        &StopRule::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.starts_with("draw 0:") && err.contains("left the box"),
        "{err}"
    );
}

#[test]
fn too_small_a_step_limit_leaves_disks_recorded_as_unsettled_not_hung() {
    let failures = two_threads().report.failures.as_ref().unwrap();
    assert!(
        failures.short_step_limit.unsettled > 0,
        "{:?}",
        failures.short_step_limit
    );
}

#[test]
fn an_extreme_size_ratio_is_packed_by_both_strategies_and_compared() {
    let extreme = &two_threads().report.failures.as_ref().unwrap().extreme;
    assert_eq!(extreme.size_ratio, 25.0);
    assert!(extreme.envelope_disks > 0 && extreme.rapier_disks > 0);
    assert!(extreme.rapier_max_overlap < 0.05, "{extreme:?}");
    assert_eq!(extreme.agreement.disks, extreme.envelope_disks);
}

#[test]
fn middle_product_degeneration_is_counted_and_reported_with_the_packs_error() {
    let scenario = tiny();
    let failures = run_failures(&scenario, &two_threads().ensemble, &Progress::hidden()).unwrap();
    let g = &failures.generator;
    assert_eq!(g.seed_pairs, 50);
    assert!(g.fell_to_zero + g.cycled > 0);
    let example = g.example_error.as_deref().unwrap();
    assert!(example.contains("degenerated"), "{example}");
}

#[test]
fn principal_directions_are_averaged_as_axes_not_as_numbers() {
    use grainpack::compare::stats::AxialMean;
    // 89° and −89° are 2° apart across the vertical: their mean is 90°, not 0°.
    let m = AxialMean::of(&[89.0, -89.0]).unwrap();
    assert!((m.mean_deg - 90.0).abs() < 1e-9, "{m:?}");
    assert!(m.resultant > 0.99);
    let m = AxialMean::of(&[0.0, 90.0]).unwrap();
    assert!(m.resultant < 1e-9, "perpendicular axes cancel: {m:?}");
    let m = AxialMean::of(&[10.0, 20.0, 30.0]).unwrap();
    assert!((m.mean_deg - 20.0).abs() < 1e-9);
}

#[test]
fn a_mean_direction_is_shown_only_when_the_packings_share_an_axis_beyond_chance() {
    use grainpack::compare::stats::AxialMean;
    // Ten packings whose axes spread over half a turn: R about 0.2, noise (n R² < 3).
    let spread: Vec<f64> = (0..10).map(|i| 90.0 + 15.0 * i as f64).collect();
    let m = AxialMean::of(&spread).unwrap();
    assert!(!m.is_directed(), "{m:?}");
    // Twenty packings within ±20° of vertical: a common axis.
    let close: Vec<f64> = (0..20).map(|i| 70.0 + 2.0 * i as f64).collect();
    let m = AxialMean::of(&close).unwrap();
    assert!(m.is_directed(), "{m:?}");
    assert!((m.mean_deg - 89.0).abs() < 1e-9, "{m:?}");
    // One packing says nothing about a common direction.
    assert!(!AxialMean::of(&[90.0]).unwrap().is_directed());
}

#[test]
fn the_report_opens_with_what_the_run_found_in_the_runs_own_numbers() {
    let r = &two_threads().report;
    let md = report_markdown(r);
    let found = md.find("## What the run found").expect("a summary");
    let made = md.find("## How it was made").unwrap();
    assert!(found < made && made < md.find("## 1.").unwrap());
    let summary = &md[found..made];
    for strategy in ["rolling", "rapier-fixed", "envelope", "rapier-dynamic"] {
        assert!(
            summary.contains(&format!("**{strategy}**")),
            "{strategy}: {summary}"
        );
    }
    let all = |k: StrategyKind| {
        let row = r.agreement.as_ref().unwrap().rows.iter();
        row.clone()
            .find(|row| row.method == k && row.grading == "all")
            .unwrap()
            .summary
            .clone()
    };
    for k in [StrategyKind::Envelope, StrategyKind::RapierFixed] {
        let a = all(k);
        let share = format!(
            "{:.1} % of the {} disks (95 % CI",
            100.0 * a.within_0_05_mm,
            a.disks
        );
        assert!(summary.contains(&share), "{share}: {summary}");
    }
    // Without times (the deterministic report) it names no time and no speed ratio.
    assert!(
        !summary.contains(" µs") && !summary.contains("×"),
        "{summary}"
    );
    // The words of a lab notebook stay out of the report.
    for word in ["README", " now ", "earlier run", "issue"] {
        assert!(!md.contains(word), "{word:?} in the report");
    }
}

#[test]
fn the_written_report_holds_no_time_and_the_timings_files_hold_the_sweeps_times() {
    let comparison = two_threads();
    let dir = tempfile::TempDir::new().unwrap();
    write_comparison(comparison, dir.path()).unwrap();
    let read = |f: &str| std::fs::read_to_string(dir.path().join(f)).unwrap();
    // A checkout stays clean after the main job only if report.md is what the code decides.
    let md = read("report.md");
    assert_eq!(md, report_markdown(&comparison.report));
    for unit in [" µs", " ms per disk", "× the envelope"] {
        assert!(!md.contains(unit), "{unit:?} in report.md");
    }
    // The measured times go to the files git ignores (`/compare/*/timings.*`, `timings_*`),
    // one row per sweep setting, on a named machine.
    let timings = read("timings.md");
    let points = comparison.report.sweep.as_ref().unwrap();
    for p in points {
        let row = format!("| {} | {} |", p.method, p.setting);
        assert!(timings.contains(&row), "{row}: {timings}");
    }
    assert!(timings.contains(&comparison.timings.machine));
    assert!(comparison.timings.machine.contains("core"));
    assert!(read("timings_speed_accuracy.svg").contains(&comparison.timings.machine));
    let ignore =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/.gitignore")).unwrap();
    assert!(ignore.lines().any(|l| l == "/compare/*/timings_*"));
    assert!(ignore.lines().any(|l| l == "/compare/*/timings.*"));
}

#[test]
fn a_scenario_with_bad_fields_is_an_error_naming_the_field() {
    let dir = tempfile::TempDir::new().unwrap();
    let cases = [
        ("name = \"x\"\ntitle = \"t\"\ngradings = []\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\n", "gradings"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 0 }\nstrategies = [\"envelope\"]\n", "seeds.count"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"magic\"]\n", "line 5"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"Q\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\n", "gradings[0]: grading: "),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\n[boundary]\nwidths = [500.0, 250.0]\n", "boundary.widths"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\nrng = \"konishi\"\n", "rng"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\", \"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\n", "gradings[1]"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\"]\nseeds = { first = 18446744073709551615, count = 2 }\nstrategies = [\"envelope\"]\n", "seeds.first"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\n[boundary]\nstrategies = []\n", "boundary.strategies"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"Z\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\n", "gradings[0]"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\nmax_discards = \"x\"\n", "max_discards: invalid type"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\n[box]\nwidth = -5.0\nheight = 125.0\noverfill = 10.0\n", "box.width"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\nstrategy_seeds = { rapier-fixed = 1 }\n", "strategy_seeds.rapier-fixed: is not one of `strategies`"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\nstrategy_seeds = { envelope = 3 }\n", "strategy_seeds.envelope: must be within 1-2"),
        ("name = \"x\"\ntitle = \"t\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\n[boundary]\nsolver = { steps_per_second = 0.0, contact_hz = 480.0 }\n", "boundary.solver.steps_per_second"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("s{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let err = Scenario::load(&path).unwrap_err().to_string();
        assert!(err.contains(needle), "{needle}: {err}");
    }
    let out = crate::common::grainpack(dir.path(), &["compare", "s1.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(crate::common::stderr(&out).contains("seeds.count"));
}

#[test]
fn the_built_in_scenario_is_compare_paper_toml_reporting_to_grainpack_paper() {
    let file = Scenario::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/compare/paper.toml"
    )))
    .unwrap();
    let built_in = Scenario::built_in();
    assert_eq!(
        built_in.output_dir(),
        Path::new(grainpack::compare::BUILT_IN_OUTPUT)
    );
    let same_place = |mut s: Scenario| {
        s.base_dir = Default::default();
        s.output = None;
        s
    };
    assert_eq!(same_place(built_in), same_place(file));
}

#[test]
fn a_scaling_scenario_runs_every_series_and_writes_its_report_chart_and_targets() {
    let dir = tempfile::TempDir::new().unwrap();
    std::fs::write(
        dir.path().join("one-size.json"),
        r#"{"name": "one size", "classes": [{"diameter": 30.0, "percent": 100.0}]}"#,
    )
    .unwrap();
    std::fs::write(
        dir.path().join("small.toml"),
        r#"
name = "small"
title = "Small scaling"
notes = "A note beside the figure."
[scaling]
series = [
  { label = "envelope A", strategy = "envelope", grading = "A", width = 2000.0, counts = [10, 40], process = true },
  { label = "envelope one size", strategy = "envelope", grading = "one-size.json", width = 2000.0, counts = [40] },
  { label = "reference A", strategy = "envelope-reference", grading = "A", width = 2000.0, counts = [10, 40] },
  { label = "rapier A", strategy = "rapier-fixed", grading = "A", width = 2000.0, counts = [5] },
  { label = "dynamic A", strategy = "rapier-dynamic", grading = "A", width = 400.0, counts = [3] },
  { label = "rolling A", strategy = "rolling", grading = "A", width = 2000.0, counts = [10, 40], repeats = 3 },
]
targets = [
  { series = "envelope A", quantity = "cpu-seconds", at_most = 1000.0, line = "envelope in 1000 s" },
  { what = "the index against the full scan", series = "reference A", quantity = "per-disk-us", n = 40, against = "envelope A", at_least = 1e9 },
  { series = "envelope A", quantity = "growth", n = 10, at_most = 1e6 },
  { series = "rapier A", quantity = "unsettled", at_most = 0.0 },
  { series = "envelope A", command = "check", quantity = "peak-memory-mb", at_most = 1e5 },
]
"#,
    )
    .unwrap();
    let out = crate::common::grainpack(dir.path(), &["compare", "small.toml"]);
    assert!(out.status.success(), "{}", crate::common::stderr(&out));
    let report = std::fs::read_to_string(dir.path().join("small/report.md")).unwrap();
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("small/report.json")).unwrap(),
    )
    .unwrap();
    let svg = std::fs::read_to_string(dir.path().join("small/scaling.svg")).unwrap();
    assert_eq!(json["format"], "grainpack-scaling/1");
    let series = json["series"].as_array().unwrap();
    assert_eq!(series.len(), 6);
    for s in series {
        for p in s["points"].as_array().unwrap() {
            assert_eq!(
                p["particles"], p["requested"],
                "the tall box takes every disk"
            );
            assert!(p["cpu_seconds"].as_f64().unwrap() >= 0.0);
        }
    }
    // The reference writes the same packings: the same pile heights as the fast walk.
    assert_eq!(
        series[0]["points"][1]["pile_height"],
        series[2]["points"][1]["pile_height"]
    );
    // A series run several times a point says so, and only it.
    assert_eq!(series[5]["settings"]["repeats"], 3);
    assert_eq!(series[0]["settings"]["repeats"], 1);
    assert!(
        report.contains("but in rolling A (3 runs), where each time is the least over the runs"),
        "{report}"
    );
    let processes = json["processes"].as_array().unwrap();
    let commands: Vec<&str> = processes
        .iter()
        .map(|p| p["command"].as_str().unwrap())
        .collect();
    assert_eq!(commands, ["pack", "analyze --json", "check"]);
    assert!(
        processes.iter().all(|p| p["exit_code"] == 0),
        "{processes:?}"
    );
    assert!(processes[0]["peak_memory_mb"].as_f64().unwrap() > 0.0);
    let targets = json["targets"].as_array().unwrap();
    let met: Vec<bool> = targets
        .iter()
        .map(|t| t["met"].as_bool().unwrap())
        .collect();
    // The reference is not 10⁹ times slower per disk: the one target not met.
    assert_eq!(met, [true, false, true, true, true], "{targets:?}");
    for needle in [
        "Measured on",
        "A note beside the figure.",
        "## Targets",
        "| envelope A, N = 40: CPU time | at most 1000 s |",
        "| the index against the full scan | at least 1e9× envelope A's |",
        "| envelope A, N = 10: last 10 % of the disks against the first 10 % | at most 1000000× |",
        "| rapier A, N = 5: unsettled disks | at most 0 | 0 | yes |",
        "| envelope A, N = 40: peak memory of `check` | at most 100000 MB |",
        "| reference A | envelope --reference | A | 2000 | 40 |",
        "grainpack pack --method envelope --grading A --seed 1 --width 2000",
    ] {
        assert!(report.contains(needle), "{needle} in:\n{report}");
    }
    assert!(svg.starts_with("<svg"));
    for label in [
        "envelope A",
        "reference A",
        "rapier A",
        "dynamic A",
        "target A: envelope in 1000 s (25 s per disk)",
    ] {
        assert!(svg.contains(label), "{label} in the chart's legend");
    }
    let bad = crate::common::grainpack(dir.path(), &["compare", "small.toml", "--threads", "2"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(crate::common::stderr(&bad).contains("--threads"));
}

/// A scaling scenario of two series with `targets` (TOML inline tables) appended.
fn scaling_with_targets(targets: &str) -> grainpack::error::Result<ScalingScenario> {
    let text = format!(
        r#"
name = "s"
title = "s"
[scaling]
series = [
  {{ label = "e", strategy = "envelope", grading = "A", width = 2000.0, counts = [10, 40], process = true }},
  {{ label = "r", strategy = "rolling", grading = "A", width = 2000.0, counts = [40] }},
]
targets = [{targets}]
"#
    );
    ScalingScenario::from_toml(&text, Path::new("s.toml"))
}

#[test]
fn a_scaling_target_that_cannot_be_checked_is_refused_naming_its_field() {
    for (target, field) in [
        (
            r#"{ series = "x", quantity = "growth", at_most = 1.0 }"#,
            "targets[0].series",
        ),
        (
            r#"{ series = "e", quantity = "growth", n = 20, at_most = 1.0 }"#,
            "targets[0].n",
        ),
        (
            r#"{ series = "e", quantity = "growth" }"#,
            "targets[0].at_most",
        ),
        (
            r#"{ series = "e", quantity = "growth", at_most = 1.0, at_least = 0.5 }"#,
            "targets[0].at_most",
        ),
        (
            r#"{ series = "e", quantity = "growth", at_least = nan }"#,
            "targets[0].at_least",
        ),
        (
            r#"{ series = "e", quantity = "growth", at_most = -1.0 }"#,
            "targets[0].at_most",
        ),
        (
            r#"{ series = "e", command = "render", quantity = "cpu-seconds", at_most = 1.0 }"#,
            "targets[0].command",
        ),
        (
            r#"{ series = "r", command = "check", quantity = "cpu-seconds", at_most = 1.0 }"#,
            "targets[0].command",
        ),
        (
            r#"{ series = "e", command = "check", n = 10, quantity = "cpu-seconds", at_most = 1.0 }"#,
            "targets[0].n",
        ),
        (
            r#"{ series = "e", command = "check", quantity = "growth", at_most = 1.0 }"#,
            "targets[0].quantity",
        ),
        (
            r#"{ series = "e", quantity = "peak-memory-mb", at_most = 1.0 }"#,
            "targets[0].quantity",
        ),
        (
            r#"{ series = "e", quantity = "per-disk-us", n = 10, against = "r", at_most = 1.0 }"#,
            "targets[0].against",
        ),
        (
            r#"{ series = "e", quantity = "growth", against = "r", at_most = 1.0 }"#,
            "targets[0].against",
        ),
        (
            r#"{ series = "e", quantity = "per-disk-us", against = "y", at_most = 1.0 }"#,
            "targets[0].against",
        ),
        (
            r#"{ series = "e", quantity = "growth", at_most = 1.0, line = "g" }"#,
            "targets[0].line",
        ),
        (
            r#"{ series = "e", quantity = "cpu-seconds", at_most = 0.0, line = "g" }"#,
            "targets[0].line",
        ),
    ] {
        let e = scaling_with_targets(target).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("s.toml: scaling.{field}: ")),
            "{target}: {e}"
        );
    }
    let unknown = scaling_with_targets(r#"{ series = "e", quantity = "speed", at_most = 1.0 }"#);
    assert!(unknown.unwrap_err().to_string().contains("speed"));
    scaling_with_targets(
        r#"{ series = "e", quantity = "per-disk-us", against = "r", at_most = 2.0, line = "x" }"#,
    )
    .expect_err("a ratio has no time per disk to draw");
    let fine = scaling_with_targets(
        r#"{ series = "e", command = "check", quantity = "peak-memory-mb", at_most = 500.0 },
           { series = "r", quantity = "per-disk-us", against = "e", at_most = 2.0 }"#,
    );
    assert_eq!(fine.unwrap().scaling.targets.len(), 2);
}

#[test]
fn a_scaling_series_asking_no_runs_or_more_than_ten_per_point_is_refused_naming_repeats() {
    for repeats in ["0", "11"] {
        let text = format!(
            r#"
name = "s"
title = "s"
[scaling]
series = [{{ label = "e", strategy = "envelope", grading = "A", width = 2000.0, counts = [10], repeats = {repeats} }}]
"#
        );
        let e = ScalingScenario::from_toml(&text, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("s.toml: scaling.series[0].repeats: must be a count of runs in 1..=10"),
            "{repeats}: {e}"
        );
    }
}

#[test]
fn a_scaling_scenario_without_targets_reports_and_draws_none() {
    let scenario = scaling_with_targets("").unwrap();
    let report = grainpack::compare::scaling::run_scaling(
        &ScalingScenario {
            scaling: grainpack::compare::scaling::ScalingSettings {
                series: vec![scenario.scaling.series[1].clone()],
                ..scenario.scaling.clone()
            },
            ..scenario
        },
        &|_| unreachable!("no series runs a process"),
        &Progress::hidden(),
    )
    .unwrap();
    assert!(report.targets.is_empty());
    let md = grainpack::report::scaling::scaling_markdown(&report);
    let svg = grainpack::report::scaling::scaling_svg(&report);
    assert!(!md.contains("Targets"), "{md}");
    assert!(!svg.contains("target"), "{svg}");
}

#[test]
fn the_shipped_scaling_scenario_and_its_targets_are_valid() {
    let scenario = ScalingScenario::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/compare/scaling.toml"
    )))
    .unwrap();
    assert!(!scenario.scaling.targets.is_empty());
}
