//! The friction axis of the comparison (`friction = [...]`, `compare --friction`): its
//! validation, and its rows on a small scenario.

use std::path::Path;

use grainpack::compare::friction::FIXED_PILES;
use grainpack::compare::{run_scenario, Progress, Scenario};
use grainpack::deposition::StrategyKind;
use grainpack::report::{comparison_files, friction_svg, report_markdown, FRICTION_FIGURE};

use crate::common::fails_with;

/// A scenario of one cheap ensemble packing, every study off, and `friction` (a TOML line) with
/// two seeds of grading A in a small box.
fn scenario_text(friction: &str) -> String {
    format!(
        "name = \"f\"\ngradings = [\"A\"]\nseeds = {{ first = 1, count = 1 }}\nstrategies = [\"envelope\"]\nphysics_check = false\n{friction}\n[box]\nwidth = 150.0\nheight = 60.0\noverfill = 10.0\n[friction_axis]\ngrading = \"A\"\nseeds = {{ first = 1, count = 2 }}\n[agreement]\nenabled = false\n[sweep]\nenabled = false\n[failures]\nenabled = false\n[boundary]\nenabled = false\n"
    )
}

#[test]
fn a_negative_nan_unordered_or_too_long_friction_list_is_an_error_naming_the_field() {
    let dir = tempfile::TempDir::new().unwrap();
    let too_many = format!(
        "friction = [{}]",
        (0..101)
            .map(|i| format!("{}.0", i))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let cases = [
        (
            "friction = [0.0, -0.1]".to_string(),
            "friction[1]: must be a friction coefficient within 0-1000, got -0.1",
        ),
        (
            "friction = [nan]".to_string(),
            "friction[0]: must be a friction coefficient within 0-1000, got NaN",
        ),
        ("friction = [inf]".to_string(), "friction[0]"),
        (
            "friction = [0.5, 0.1]".to_string(),
            "friction[1]: must be above the value before it (0.5)",
        ),
        ("friction = [0.1, 0.1]".to_string(), "friction[1]"),
        (too_many, "friction: has 101 values, at most 100"),
        ("friction = [\"x\"]".to_string(), "friction[0]"),
    ];
    for (i, (line, needle)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("s{i}.toml"));
        std::fs::write(&path, scenario_text(line)).unwrap();
        let err = Scenario::load(&path).unwrap_err().to_string();
        assert!(err.contains(needle), "{needle}: {err}");
    }
    let one_seed = scenario_text("friction = [0.5]").replace("count = 2", "count = 1");
    std::fs::write(dir.path().join("one.toml"), one_seed).unwrap();
    let err = Scenario::load(&dir.path().join("one.toml"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("friction_axis.seeds.count"), "{err}");
    // The flag is checked as the field is, and named.
    std::fs::write(dir.path().join("ok.toml"), scenario_text("")).unwrap();
    for (value, needle) in [
        (
            "-0.5",
            "--friction: value 1 must be a friction coefficient within 0-1000, got -0.5",
        ),
        (
            "0.1,nan",
            "--friction: value 2 must be a friction coefficient",
        ),
        (
            "0.5,0.2",
            "--friction: value 2 must be above the value before it",
        ),
        ("x", "--friction"),
    ] {
        fails_with(
            dir.path(),
            &["compare", "ok.toml", "-o", "out", "--friction", value],
            needle,
        );
    }
    assert!(!dir.path().join("out").exists());
}

#[test]
fn the_friction_axis_gives_a_row_per_strategy_and_mu_and_only_the_moving_pile_moves() {
    let scenario =
        Scenario::from_toml(&scenario_text("friction = [0.0, 0.5]"), Path::new("f.toml")).unwrap();
    assert!(comparison_files(&scenario).contains(&FRICTION_FIGURE.to_string()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let comparison = pool
        .install(|| run_scenario(&scenario, &Progress::hidden()))
        .unwrap();
    let study = comparison.report.friction.as_ref().expect("the axis ran");
    assert_eq!(study.frictions, [0.0, 0.5]);
    let keys: Vec<(StrategyKind, Option<f64>)> = study
        .rows
        .iter()
        .map(|r| (r.strategy, r.friction))
        .collect();
    assert_eq!(
        keys,
        [
            (StrategyKind::Envelope, None),
            (StrategyKind::Rolling, None),
            (StrategyKind::RapierFixed, Some(0.0)),
            (StrategyKind::RapierFixed, Some(0.5)),
            (StrategyKind::RapierDynamic, Some(0.0)),
            (StrategyKind::RapierDynamic, Some(0.5)),
        ]
    );
    for row in &study.rows {
        assert_eq!(row.void_ratio.n, 2, "{:?}", row.strategy);
        assert!(row.displacement_mean >= 0.0 && row.displacement_p95 >= 0.0);
        assert!(row.displacement_p95 <= row.displacement_max);
        if row.strategy.moves_pile() {
            // Frictionless, floor disks slide apart under the disks they carry.
            if row.friction == Some(0.0) {
                assert!(row.displacement_mean > 0.0, "{row:?}");
            }
        } else {
            assert_eq!(row.displacement_max, 0.0, "{:?} moved", row.strategy);
        }
    }
    for run in &study.runs {
        assert_eq!(run.displacements.len(), run.particles);
        assert!(run.displacements.iter().all(|&d| d >= 0.0 && d.is_finite()));
    }
    // Identical draws: seed by seed, every fixed pile against the moving pile at every μ.
    assert_eq!(study.paired.len(), FIXED_PILES.len() * 2);
    assert_eq!(study.thresholds.len(), FIXED_PILES.len());
    let md = report_markdown(&comparison.report);
    // Without a statics part the friction part is 7 and the cost part follows it.
    assert!(
        md.contains("## 7. Friction: when does the fixed pile hold?"),
        "{md}"
    );
    assert!(md.contains("## 8. What each phase costs"), "{md}");
    assert!(md.contains("| rapier-dynamic | 0.5 | 2 |"), "{md}");
    assert!(md.contains("Bratberg, Radjai & Hansen"));
    assert!(md.contains("| friction | rapier-dynamic 4 packings"));
    let svg = friction_svg(study);
    assert!(svg.contains("Void ratio against friction"));
}

#[test]
fn the_first_rests_the_driver_reports_are_those_the_moving_pile_records() {
    use grainpack::deposition::{deposit_with, MovingPileDeposition, RigidBodyParams, StopRule};
    use grainpack::draws::DrawSource;
    use grainpack::grading::Grading;
    use grainpack::packing::BoxSpec;
    use grainpack::rng::Seed;

    let box_spec = BoxSpec {
        width: 150.0,
        height: 60.0,
        overfill: 10.0,
    };
    let draws =
        DrawSource::new(Grading::preset("A").unwrap(), Seed::Pcg(1), box_spec.width).unwrap();
    let mut moving = MovingPileDeposition::new(RigidBodyParams::default()).unwrap();
    let mut first = Vec::new();
    let stop = StopRule {
        max_particles: Some(8),
        ..StopRule::default()
    };
    deposit_with(&mut moving, &box_spec, draws, &stop, &mut |t| {
        if t.kept {
            first.push((t.rest.centre.x, t.rest.centre.y));
        }
    })
    .unwrap();
    let recorded: Vec<(f64, f64)> = moving
        .first_rest()
        .iter()
        .map(|r| (r.centre.x, r.centre.y))
        .collect();
    assert_eq!(first, recorded);
}
