//! What each phase of a comparison runs and what it may cost: a strategy kept to the boundary
//! study's narrowest widths (`boundary.strategy_widths`) and the per-phase budgets of
//! `timings.md` (`budget_seconds`).

use std::path::Path;

use grainpack::compare::boundary::run_boundary;
use grainpack::compare::{Progress, Scenario};
use grainpack::deposition::StrategyKind;
use grainpack::report::figures::boundary_svg;
use grainpack::report::markdown::timings_markdown;

fn tiny() -> Scenario {
    Scenario::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/compare/tiny.toml"
    )))
    .unwrap()
}

/// The tiny scenario's boundary study with the cheap strategies only, three widths.
fn cheap_boundary() -> Scenario {
    let mut s = tiny();
    s.boundary.strategies = vec![StrategyKind::Envelope, StrategyKind::Rolling];
    s.boundary.widths = vec![150.0, 300.0, 450.0];
    s
}

#[test]
fn a_boundary_strategy_kept_to_the_narrowest_widths_runs_only_those_and_has_no_wall_effect() {
    let full = run_boundary(&cheap_boundary(), &Progress::hidden()).unwrap();
    let mut limited = cheap_boundary();
    limited
        .boundary
        .strategy_widths
        .insert(StrategyKind::Rolling, 2);
    let part = run_boundary(&limited, &Progress::hidden()).unwrap();

    let rows = |s: &grainpack::compare::boundary::BoundaryStudy, k: StrategyKind| {
        s.rows
            .iter()
            .filter(|r| r.strategy == k)
            .cloned()
            .collect::<Vec<_>>()
    };
    // The strategy not limited is untouched, wall effect and threshold included.
    assert_eq!(
        rows(&full, StrategyKind::Envelope),
        rows(&part, StrategyKind::Envelope)
    );
    assert!(rows(&part, StrategyKind::Envelope)
        .iter()
        .all(|r| r.wall_effect.is_some() && r.negligible.is_some()));
    // The limited one measures the same packings at its widths, but has no bulk value.
    let (all, two) = (
        rows(&full, StrategyKind::Rolling),
        rows(&part, StrategyKind::Rolling),
    );
    assert_eq!(
        two.iter().map(|r| r.width).collect::<Vec<_>>(),
        vec![150.0, 300.0]
    );
    for (a, b) in all.iter().zip(&two) {
        assert_eq!(
            (a.particles, a.interior, a.whole_box),
            (b.particles, b.interior, b.whole_box)
        );
        assert_eq!((b.wall_effect, b.negligible), (None, None));
    }
    assert!(full.threshold.iter().any(|t| t.0 == StrategyKind::Rolling));
    assert!(part.threshold.iter().all(|t| t.0 != StrategyKind::Rolling));

    // The report says why the row has no wall effect, and the figure still draws.
    let mut report = crate::compare::two_threads().report.clone();
    report.boundary = Some(part.clone());
    let md = grainpack::report::report_markdown(&report);
    assert!(
        md.contains("| rolling | 300 | 2 |") && md.contains("| — | — |"),
        "{md}"
    );
    assert!(
        md.contains("**rolling**: run up to 300 mm wide only, so it has no bulk value"),
        "{md}"
    );
    let svg = boundary_svg(&part);
    assert!(svg.contains("envelope bulk value") && !svg.contains("rolling bulk value"));
}

#[test]
fn bad_strategy_widths_and_budgets_are_errors_naming_the_field() {
    let dir = tempfile::TempDir::new().unwrap();
    let head = "name = \"x\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\"]\n";
    let cases = [
        (
            "[boundary]\nstrategy_widths = { rolling = 1 }\n",
            "boundary.strategy_widths.rolling: is not one of `boundary.strategies`",
        ),
        (
            "[boundary]\nwidths = [250.0, 500.0]\nstrategy_widths = { envelope = 3 }\n",
            "boundary.strategy_widths.envelope: must be within 1-2",
        ),
        (
            "[boundary]\nstrategy_widths = { envelope = 0 }\n",
            "boundary.strategy_widths.envelope: must be within 1-",
        ),
        (
            "budget_seconds = { ensemble = -1.0 }\n",
            "budget_seconds.ensemble: must be a positive number of seconds, got -1",
        ),
    ];
    for (i, (tail, needle)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("s{i}.toml"));
        std::fs::write(&path, format!("{head}{tail}")).unwrap();
        let err = Scenario::load(&path).unwrap_err().to_string();
        assert!(err.contains(needle), "{needle}: {err}");
    }
}

#[test]
fn timings_md_sets_each_phase_beside_its_budget_and_flags_the_phases_over_it() {
    let comparison = crate::compare::two_threads();
    let mut timings = comparison.timings.clone();
    timings.budget_seconds = [
        ("ensemble".to_string(), 1e-6),
        ("boundary".to_string(), 1e6),
        ("statics".to_string(), 6.0),
    ]
    .into_iter()
    .collect();
    let md = timings_markdown(&comparison.report, &timings);
    let line = |phase: &str| {
        md.lines()
            .find(|l| l.starts_with(&format!("| {phase} |")))
            .unwrap_or_else(|| panic!("{phase} in {md}"))
            .to_string()
    };
    assert!(line("ensemble").ends_with("| 0.0 (over) |"), "{md}");
    assert!(line("boundary").ends_with("| 1000000.0 |"), "{md}");
    assert!(line("replays").ends_with("| — |"), "{md}");
    assert_eq!(line("statics"), "| statics | not run | — | — | 6.0 |");
    assert!(md.contains("1000006.0 s in all"), "{md}");
    // Without budgets, no budget sentence.
    timings.budget_seconds.clear();
    assert!(!timings_markdown(&comparison.report, &timings).contains("Budgets"));
}
