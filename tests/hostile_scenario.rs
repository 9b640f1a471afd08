//! Hostile scenario files, round 3: the scaling study's `[scaling]` table and the comparison's
//! newer sections. Every value is refused before the run with one line naming its field, and
//! every number the reports echo is short whatever its magnitude.

use std::path::Path;

use grainpack::compare::scaling::{run_scaling, Measured, ScalingScenario, SeriesKind};
use grainpack::compare::scenario::PHASES;
use grainpack::compare::{Progress, Scenario};
use grainpack::report::markdown::timings_markdown;
use grainpack::report::scaling::scaling_markdown;
use tempfile::TempDir;

use crate::common::fails_with;

/// A scaling scenario: `head` lines in `[scaling]`, then `series` (inline tables), then `tail`.
fn scaling_text(head: &str, series: &str, tail: &str) -> String {
    format!("name = \"s\"\ntitle = \"s\"\n[scaling]\n{head}\nseries = [\n{series}\n]\n{tail}\n")
}

/// One envelope series of grading A, labelled `label`, with the given extra fields.
fn series(label: &str, extra: &str) -> String {
    format!(
        "{{ label = \"{label}\", strategy = \"envelope\", grading = \"A\", width = 2000.0, counts = [10]{extra} }},"
    )
}

fn load(text: &str) -> grainpack::error::Result<ScalingScenario> {
    ScalingScenario::from_toml(text, Path::new("s.toml"))
}

/// The error `text` gets, checked to be one line naming `field` once, right after the file.
fn refused(text: &str, field: &str) -> String {
    let e = load(text).expect_err(field).to_string();
    assert!(e.starts_with(&format!("s.toml: {field}: ")), "{field}: {e}");
    assert_eq!(e.matches(field).count(), 1, "{field} named once: {e}");
    assert!(!e.contains('\n') && !e.contains("\\n"), "one line: {e:?}");
    e
}

/// A process run that ran nothing: what the binary would measure, without a process.
fn no_process(_: &[&str]) -> grainpack::error::Result<Measured> {
    Ok(Measured {
        cpu_seconds: 0.5,
        wall_seconds: 0.5,
        peak_memory_mb: 10.0,
        exit_code: Some(0),
    })
}

#[test]
fn a_target_on_a_process_run_its_statics_series_never_makes_is_refused_before_the_run() {
    let forces = "{ label = \"f\", strategy = \"rolling\", grading = \"A\", width = 2000.0, counts = [20], kind = \"forces\", process = true },";
    let both = format!("{}\n{forces}", series("e", ", process = true"));
    let target = |series: &str, command: &str| {
        format!(
            "targets = [{{ series = \"{series}\", command = \"{command}\", quantity = \"cpu-seconds\", at_most = 1e3 }}]"
        )
    };
    for (on, command) in [("f", "check"), ("f", "analyze --json"), ("e", "forces")] {
        let e = refused(
            &scaling_text("", &both, &target(on, command)),
            "scaling.targets[0].command",
        );
        assert!(e.contains(&format!("got \"{command}\"")), "{e}");
    }
    // What the targets may name is what the study runs: one list, its commands' words.
    let scenario = load(&scaling_text("", &both, &target("f", "forces"))).unwrap();
    let report = run_scaling(&scenario, &no_process, &Progress::hidden()).unwrap();
    let commands: Vec<&str> = report
        .processes
        .iter()
        .map(|p| p.command.as_str())
        .collect();
    let expected: Vec<&str> = [SeriesKind::Deposition, SeriesKind::Forces]
        .iter()
        .flat_map(|k| k.process_commands().iter().copied())
        .collect();
    assert_eq!(commands, expected);
    assert_eq!(report.processes[4].command_line, "grainpack forces p.json");
    assert!(report.targets[0].met, "{:?}", report.targets);
}

#[test]
fn every_list_of_the_scaling_study_and_of_the_statics_section_is_capped_at_100() {
    let counts = |n: usize| {
        let list: Vec<String> = (1..=n).map(|c| c.to_string()).collect();
        format!(
            "{{ label = \"e\", strategy = \"envelope\", grading = \"A\", width = 2000.0, counts = [{}] }},",
            list.join(", ")
        )
    };
    load(&scaling_text("", &counts(100), "")).expect("100 counts");
    let e = refused(
        &scaling_text("", &counts(101), ""),
        "scaling.series[0].counts",
    );
    assert!(e.contains("has 101 entries, at most 100"), "{e}");
    let many: Vec<String> = (0..101).map(|i| series(&format!("e{i}"), "")).collect();
    refused(&scaling_text("", &many.join("\n"), ""), "scaling.series");
    load(&scaling_text("", &many[..100].join("\n"), "")).expect("100 series");
    let targets = vec!["{ series = \"e\", quantity = \"growth\", at_most = 2.0 }"; 101];
    refused(
        &scaling_text(
            "",
            &series("e", ""),
            &format!("targets = [{}]", targets.join(", ")),
        ),
        "scaling.targets",
    );
    // The comparison's statics section: 101 friction coefficients.
    let mus: Vec<String> = (1..=101)
        .map(|i| format!("{:?}", i as f64 / 100.0))
        .collect();
    let text = format!(
        "name = \"q\"\ngradings = [\"A\"]\nseeds = {{ first = 1, count = 1 }}\nstrategies = [\"rolling\"]\n[statics]\nfrictions = [{}]\n",
        mus.join(", ")
    );
    let e = Scenario::from_toml(&text, Path::new("q.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("q.toml: statics.frictions: has 101 entries, at most 100"),
        "{e}"
    );
}

#[test]
fn a_scaling_value_of_the_wrong_type_is_named_by_its_path_on_one_line() {
    let e = refused(
        &scaling_text(
            "",
            "{ label = \"e\", strategy = \"envelope\", grading = \"A\", width = \"wide\", counts = [10] },",
            "",
        ),
        "scaling.series[0].width",
    );
    assert!(e.contains("expected f64 (line 6)"), "{e}");
    refused(
        &scaling_text(
            "",
            "{ label = \"e\", strategy = \"envelope\", grading = \"A\", width = 2000.0, counts = [-10] },",
            "",
        ),
        "scaling.series[0].counts[0]",
    );
    refused(
        &scaling_text(
            "",
            &series("e", ""),
            "targets = [{ series = \"e\", quantity = \"growth\", at_most = \"2\" }]",
        ),
        "scaling.targets[0].at_most",
    );
    refused(
        &scaling_text("seed = -1", &series("e", ""), ""),
        "scaling.seed",
    );
}

#[test]
fn a_scaling_seed_beyond_a_toml_integer_is_named_out_of_range_not_an_unknown_field() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let text = scaling_text("seed = 18446744073709551615", &series("e", ""), "");
    assert!(ScalingScenario::is_scaling_toml(&text));
    std::fs::write(d.join("s.toml"), &text).unwrap();
    let e = fails_with(d, &["compare", "s.toml"], "s.toml: scaling.seed: ");
    assert!(e.contains("got 18446744073709551615"), "{e}");
    load(&scaling_text(
        "seed = 9223372036854775807",
        &series("e", ""),
        "",
    ))
    .expect("the largest TOML integer is a seed");
}

#[test]
fn a_scaling_box_is_named_by_its_own_fields_and_must_hold_the_largest_disk_before_the_run() {
    let e = refused(
        &scaling_text("height = -1.0", &series("e", ""), ""),
        "scaling.height",
    );
    assert!(e.contains("must be a positive number of mm"), "{e}");
    assert!(!e.contains("--height"), "{e}");
    // Grading A's largest disk is 50 mm.
    let e = refused(
        &scaling_text("height = 1.0", &series("e", ""), ""),
        "scaling.height",
    );
    assert!(e.contains("taller than the largest disk"), "{e}");
    refused(
        &scaling_text("height = 50.0", &series("e", ""), ""),
        "scaling.height",
    );
    load(&scaling_text("height = 60.0", &series("e", ""), "")).expect("a 60 mm box holds one");
    let narrow =
        "{ label = \"e\", strategy = \"envelope\", grading = \"A\", width = 30.0, counts = [10] },";
    let e = refused(&scaling_text("", narrow, ""), "scaling.series[0].width");
    assert!(
        e.contains("wider than the largest disk of grading A (50 mm), got 30"),
        "{e}"
    );
    assert!(!e.contains("--width"), "{e}");
}

#[test]
fn a_scaling_series_label_is_at_most_100_printable_bytes_and_unique() {
    let long = "x".repeat(101);
    let e = refused(
        &scaling_text("", &series(&long, ""), ""),
        "scaling.series[0].label",
    );
    assert!(e.contains("got 101 bytes"), "{e}");
    assert!(!e.contains("grainpack-scaling"), "no temporary path: {e}");
    load(&scaling_text("", &series(&"x".repeat(100), ""), "")).expect("100 bytes");
    refused(
        &scaling_text("", &series("", ""), ""),
        "scaling.series[0].label",
    );
    refused(
        &scaling_text("", &series("a\\tb", ""), ""),
        "scaling.series[0].label",
    );
    let twice = format!("{}\n{}", series("e", ""), series("e", ""));
    let e = refused(&scaling_text("", &twice, ""), "scaling.series[1].label");
    assert!(e.contains("scaling.series[0]"), "{e}");
}

#[test]
fn a_budget_for_a_phase_the_run_does_not_have_is_refused_naming_it() {
    let text = "name = \"q\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 1 }\nstrategies = [\"envelope\"]\nbudget_seconds = { ensemble = 1.0, bogus = 1.0 }\n";
    let e = Scenario::from_toml(text, Path::new("q.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("q.toml: budget_seconds.bogus: is not a phase of the run: one of ensemble, "),
        "{e}"
    );
    // The phases a budget may name are those a run times.
    for p in &crate::compare::two_threads().timings.phases {
        assert!(PHASES.contains(&p.phase.as_str()), "{}", p.phase);
    }
}

#[test]
fn the_scaling_report_says_when_a_box_filled_before_n_disks() {
    // 10 disks fit on the floor of a 2 m box; 200 do not fit in a 200 mm one 60 mm high.
    let small = "{ label = \"small\", strategy = \"envelope\", grading = \"A\", width = 200.0, counts = [200] },";
    for (head, series, said) in [
        (
            "",
            series("e", ""),
            "no run filled its box: a run of N deposited N disks",
        ),
        (
            "height = 60.0",
            small.to_string(),
            "1 run filled its box before N disks",
        ),
    ] {
        let scenario = load(&scaling_text(head, &series, "")).unwrap();
        let report = run_scaling(&scenario, &no_process, &Progress::hidden()).unwrap();
        let md = scaling_markdown(&report);
        assert!(md.contains(said), "{said} in {}", &md[..400.min(md.len())]);
        assert!(!md.contains("no disk is discarded"), "{md}");
    }
}

#[test]
fn huge_or_tiny_numbers_in_the_scaling_report_its_messages_and_timings_are_in_exponent_form() {
    let targets = "targets = [
  { series = \"e\", quantity = \"cpu-seconds\", at_most = 1e300 },
  { series = \"e\", quantity = \"max-overlap\", at_least = 1e-300 },
  { series = \"r\", quantity = \"per-disk-us\", against = \"e\", at_most = 1e300 },
]";
    let both = format!(
        "{}\n{}",
        series("e", ""),
        "{ label = \"r\", strategy = \"rolling\", grading = \"A\", width = 2000.0, counts = [10] },"
    );
    let scenario = load(&scaling_text("", &both, targets)).unwrap();
    let report = run_scaling(&scenario, &no_process, &Progress::hidden()).unwrap();
    let md = scaling_markdown(&report);
    for needle in [
        "| at most 1e300 s |",
        "| at least 1e-300 mm |",
        "| at most 1e300× e's |",
    ] {
        assert!(md.contains(needle), "{needle} in {md}");
    }
    assert!(!md.contains("00000000000000000000"), "{md}");
    let e = refused(
        &scaling_text(
            "",
            &series("e", ""),
            "targets = [{ series = \"e\", quantity = \"growth\", at_most = -1e300 }]",
        ),
        "scaling.targets[0].at_most",
    );
    assert!(e.ends_with("got -1e300"), "{e}");
    let comparison = crate::compare::two_threads();
    let mut timings = comparison.timings.clone();
    timings.budget_seconds = [
        ("ensemble".to_string(), 1e300),
        ("statics".to_string(), 1e300),
    ]
    .into_iter()
    .collect();
    let md = timings_markdown(&comparison.report, &timings);
    assert!(md.contains("| 1.0e300 |"), "{md}");
    assert!(
        md.contains("| statics | not run | — | — | 1.0e300 |"),
        "{md}"
    );
    assert!(md.contains("2.0e300 s in all"), "{md}");
    assert!(!md.contains("00000000000000000000"), "{md}");
}
