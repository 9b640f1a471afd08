//! The report part "Would the pile stand?" on a tiny scenario, its settings' validation, and the
//! contact search the statics stand on checked against every pair.

use std::path::Path;

use grainpack::compare::statics::{mean_least_friction, Standing, StaticsSection};
use grainpack::compare::{run_scenario, Progress, Scenario};
use grainpack::deposition::StrategyKind;
use grainpack::report::statics::{summary_sentence, FORCE_DISTRIBUTION_FIGURE};
use grainpack::report::{comparison_files, report_markdown};
use grainpack::statics::{forces, ForceParams};

const HEAD: &str = "name = \"st\"\ntitle = \"statics\"\ngradings = [\"A\"]\nseeds = { first = 1, count = 2 }\nstrategies = [\"envelope\", \"rolling\"]\nphysics_check = false\n[box]\nwidth = 150.0\nheight = 80.0\noverfill = 10.0\n[agreement]\nenabled = false\n[sweep]\nenabled = false\n[failures]\nenabled = false\n[boundary]\nenabled = false\n";

fn scenario(statics: &str) -> grainpack::error::Result<Scenario> {
    Scenario::from_toml(&format!("{HEAD}{statics}"), Path::new("st.toml"))
}

#[test]
fn the_statics_part_finds_mu_star_checks_it_against_rapier_and_lammps_and_draws_its_figures() {
    let s = scenario(
        "[statics]\nseeds = 2\ncheck_seeds = 1\nlammps_seeds = 1\nfrictions = [0.05, 0.9]\n",
    )
    .unwrap();
    let c = run_scenario(&s, &Progress::hidden()).unwrap();
    let part: &StaticsSection = c.report.statics.as_ref().expect("the part ran");
    assert_eq!(part.records.len(), 4, "2 seeds × 2 strategies");
    // Each μ* is the one `forces --least-friction` finds on the same packing.
    for r in &part.records {
        let p = c.ensemble.packing(&r.grading, r.seed, r.strategy).unwrap();
        let direct = forces(
            p,
            &ForceParams {
                least_friction: true,
                ..ForceParams::default()
            },
        )
        .unwrap();
        let mu = direct.summary.least_friction.as_ref().map(|l| l.mu);
        assert_eq!(
            r.least_friction,
            mu,
            "{} seed {}",
            r.strategy.label(),
            r.seed
        );
    }
    // The moving pile: rolling seed 1 at both μ; the prediction is μ ≥ μ*, and every
    // disagreement (and only a disagreement) has a cause.
    assert_eq!(part.checks.len(), 2);
    for check in &part.checks {
        assert_eq!(check.seed, 1);
        let mu = check
            .least_friction
            .expect("the rolling pile stands at some μ");
        assert_eq!(check.predicted, check.friction >= mu);
        assert_eq!(
            check.rapier.disagreement.is_some(),
            check.predicted != check.rapier.stood
        );
        // LAMMPS ran the same check (real LAMMPS, installed by .ci/run).
        let lammps = check
            .lammps
            .as_ref()
            .expect("lammps_seeds = 1 runs LAMMPS on seed 1");
        assert_eq!(
            lammps.disagreement.is_some(),
            check.predicted != lammps.stood
        );
        assert_eq!(check.engines.is_some(), lammps.stood != check.rapier.stood);
    }
    // The table's mean is the mean of the records.
    let rolling: Vec<f64> = part
        .records
        .iter()
        .filter(|r| r.strategy == StrategyKind::Rolling)
        .filter_map(|r| r.least_friction)
        .collect();
    let mean = mean_least_friction(part, StrategyKind::Rolling, "A").unwrap();
    assert!((mean - rolling.iter().sum::<f64>() / rolling.len() as f64).abs() < 1e-12);
    // P(f / ⟨f⟩) holds every disk–disk force of the standing piles, and integrates to 1.
    let d = &part.distribution;
    assert_eq!(d.bins.iter().map(|b| b.count).sum::<usize>(), d.contacts);
    let area: f64 = d.bins.iter().map(|b| b.density * (b.to - b.from)).sum();
    assert!((area - 1.0).abs() < 1e-9, "{area}");
    let md = report_markdown(&c.report);
    assert!(md.contains("Would the pile stand?"), "{md}");
    assert!(md.contains("rapier and LAMMPS agree"), "{md}");
    assert!(md.contains("95 % CI"), "{md}");
    assert!(
        md.contains(&format!("| A | rolling | 2 | {mean:.3} |")),
        "{md}"
    );
    // Two packings give a range, not a 95 % CI (its t quantile at n = 2 is 12.7).
    let row = md
        .lines()
        .find(|l| l.starts_with(&format!("| A | rolling | 2 | {mean:.3} |")))
        .unwrap();
    assert!(row.contains("| – (n = 2) |") && !row.contains('±'), "{row}");
    for r in &part.records {
        assert_eq!(
            r.standing == Standing::Found,
            r.least_friction.is_some(),
            "{r:?}"
        );
    }
    let sentence = summary_sentence(&c.report).unwrap();
    assert!(
        sentence.contains("held in rapier") && sentence.contains("in LAMMPS"),
        "{sentence}"
    );
    let files = comparison_files(&s);
    assert!(files.contains(&FORCE_DISTRIBUTION_FIGURE.to_string()));
    assert!(files.contains(&"forces_rolling.svg".to_string()));
    let dir = tempfile::TempDir::new().unwrap();
    grainpack::report::write_comparison(&c, dir.path()).unwrap();
    let svg = std::fs::read_to_string(dir.path().join("forces_rolling.svg")).unwrap();
    assert!(
        svg.contains("seed 1, rolling"),
        "the force-chain figure is titled"
    );
}

#[test]
fn a_scenario_without_a_statics_table_skips_the_part() {
    let s = scenario("").unwrap();
    assert!(!s.statics.enabled);
    assert!(!comparison_files(&s).contains(&FORCE_DISTRIBUTION_FIGURE.to_string()));
}

#[test]
fn bad_statics_settings_are_refused_naming_the_field() {
    for (table, field) in [
        ("seeds = 0\n", "statics.seeds"),
        ("seeds = 2\ncheck_seeds = 3\n", "statics.check_seeds"),
        ("frictions = [0.2, -1.0]\n", "statics.frictions[1]"),
        ("frictions = [0.2, nan]\n", "statics.frictions[1]"),
        ("time_limit = 0.0\n", "statics.time_limit"),
        ("time_limit = 1000.0\n", "statics.time_limit"),
        ("near = 2.0\n", "statics.near"),
        (
            "check_seeds = 1\nlammps_seeds = 2\n",
            "statics.lammps_seeds",
        ),
        (
            "frictions = [0.2]\nlammps_frictions = [0.3]\n",
            "statics.lammps_frictions[0]",
        ),
        ("lammps_gradings = [\"B\"]\n", "statics.lammps_gradings[0]"),
        (
            "check_strategies = [\"rapier-fixed\"]\n",
            "statics.check_strategies[0]",
        ),
        (
            "around_least_friction = [2.0]\n",
            "statics.around_least_friction[0]",
        ),
        ("speed = 2.0\n", "speed"),
    ] {
        let e = scenario(&format!("[statics]\n{table}"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{table}: {e}");
    }
}

#[test]
fn the_contact_search_finds_exactly_the_pairs_a_scan_of_every_pair_finds() {
    // A rolling pile (touching disks, many ties) and disks of very different sizes, some of which
    // share cells and some of which sit alone in a coarse grid.
    let mut piles = vec![super::rolling_packing(3)];
    let mut mixed = Vec::new();
    let mut x = 0.5;
    for k in 0..200 {
        let r = [0.3, 1.0, 4.0, 20.0][k % 4];
        mixed.push((x + r, 30.0 + (k % 7) as f64 * 9.5 + r, r));
        x += 2.0 * r + [0.0, 0.01, 0.2, 3.0][k % 3];
    }
    piles.push(super::packing_of(x + 50.0, &mixed));
    for p in &piles {
        for tolerance in [0.0, 0.05, 0.5, 5.0] {
            let found = crate::common::detected_pairs(p, tolerance);
            let every = crate::common::close_pairs_by_brute_force(&p.disks(), tolerance);
            assert_eq!(found, every, "tolerance {tolerance}");
        }
    }
}
