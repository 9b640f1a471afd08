//! Report part 7, "Would the pile stand?": μ* per strategy and grading beside the lid and
//! unstable counts, the prediction "stands iff μ ≥ μ*" against rapier's moving pile, the
//! distribution of normal forces on a log-linear plot, and one force-chain figure per strategy.
//! Every number in the text comes from [`crate::compare::statics::StaticsSection`].
//!
//! ## References
//! C.-h. Liu et al. (1995), *Force fluctuations in bead packs*, Science 269, 513;
//! F. Radjai, M. Jean, J.-J. Moreau, S. Roux (1996), *Force distributions in dense
//! two-dimensional granular systems*, PRL 77, 274: the exponential tail of P(f / ⟨f⟩) above the
//! mean force.

use std::fmt::Write;

use plotters::prelude::*;

use super::figures::strategy_colour;
use super::{draw_legend, SVG_INFALLIBLE, TEXT_SIZE};
use crate::compare::statics::{ForceDistribution, Standing};
use crate::compare::ComparisonReport;
use crate::deposition::StrategyKind;
use crate::statics::MAX_LEAST_FRICTION;

/// The fewest packings whose μ* gets a 95 % CI in the table: below it the t quantile (12.7 at
/// n = 2, 4.3 at n = 3) makes the interval wider than the spread of μ itself, and the range
/// (shown beside it) says more.
pub(crate) const MIN_CI_PACKINGS: usize = 4;

/// The P(f / ⟨f⟩) figure's file.
pub const FORCE_DISTRIBUTION_FIGURE: &str = "force_distribution.svg";

/// The force-chain figure of a strategy.
pub(crate) fn force_chain_figure(strategy: StrategyKind) -> String {
    format!("forces_{}.svg", strategy.name().replace('-', "_"))
}

/// One sentence for the report's summary: μ* of the exact packings and the agreement with the
/// moving pile, or `None` without the part.
pub fn summary_sentence(report: &ComparisonReport) -> Option<String> {
    let s = report.statics.as_ref()?;
    let mus: Vec<f64> = s
        .records
        .iter()
        .filter(|r| r.strategy == StrategyKind::Rolling)
        .filter_map(|r| r.least_friction)
        .collect();
    if mus.is_empty() {
        return None;
    }
    let (lo, hi) = mus
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &m| {
            (a.min(m), b.max(m))
        });
    let rapier = s
        .checks
        .iter()
        .filter(|c| c.rapier.disagreement.is_none())
        .count();
    let lammps: Vec<_> = s.checks.iter().filter_map(|c| c.lammps.as_ref()).collect();
    let lammps_agree = lammps.iter().filter(|l| l.disagreement.is_none()).count();
    let checks = if s.checks.is_empty() {
        String::new()
    } else {
        format!(
            "; \"stands iff μ ≥ μ*\" held in rapier's whole-pile check in {}{}",
            rate(rapier, s.checks.len()),
            if lammps.is_empty() {
                String::new()
            } else {
                format!(" and in LAMMPS' in {}", rate(lammps_agree, lammps.len()))
            }
        )
    };
    Some(format!(
        "As a whole, the exact rolling piles are statically admissible (a necessary condition for standing) from a Coulomb friction μ* of {lo:.3} to {hi:.3} on{checks}."
    ))
}

/// The part's Markdown.
pub(crate) fn section_statics(md: &mut String, report: &ComparisonReport) {
    let Some(s) = &report.statics else {
        return;
    };
    let _ = writeln!(md, "## 7. Would the pile stand? Whole-pile statics\n");
    let _ = writeln!(
        md,
        "Every check above frees one disk at a time with the others held. Here the pile is balanced as a whole (`grainpack forces`): μ* is the least Coulomb friction, the same between disks and with the floor and walls, at which a set of contact forces balances every disk (both forces and the torque, normal forces ≥ 0, |tangential| ≤ μ · normal), found to 1e-3 on linear programs (clarabel). Seeds {}–{} of every grading and strategy; mean, range and, from {MIN_CI_PACKINGS} packings with a μ* on, the 95 % CI over the packings that stand at some μ (\"no μ*\": those that cannot stand at any μ). \"Pull\" counts the disks at which the frictionless split in deposition order needs a pulling or sideways support force. Lid and unstable are the ensemble's counts over the same strategy's packings (all seeds).\n",
        s.seeds[0], s.seeds[1]
    );
    let _ = writeln!(
        md,
        "| grading | strategy | packings | μ* mean | μ* range | μ* 95 % CI | no μ* | pull (mean per packing) | lid | unstable |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
    for row in &s.rows {
        let ens = report
            .ensemble
            .iter()
            .find(|e| e.grading == row.grading && e.strategy == row.strategy);
        let count = |v: Option<usize>| v.map_or("–".to_string(), |n| n.to_string());
        let (mean, range, ci) = match &row.least_friction {
            Some(m) => (
                format!("{:.3}", m.mean),
                format!("{:.3}–{:.3}", m.min, m.max),
                match m.ci95 {
                    Some(c) if m.n >= MIN_CI_PACKINGS => format!("± {c:.3}"),
                    _ => format!("– (n = {})", m.n),
                },
            ),
            None => ("–".into(), "–".into(), "–".into()),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {mean} | {range} | {ci} | {} | {:.1} | {} | {} |",
            row.grading,
            row.strategy.label(),
            row.packings,
            row.never,
            row.tension.mean,
            count(ens.and_then(|e| e.unsupported)),
            count(ens.and_then(|e| e.unstable)),
        );
    }
    let example = |standing: Standing| {
        s.records
            .iter()
            .find(|r| r.standing == standing)
            .map(|r| r.verdict.as_str())
    };
    if let Some(example) = example(Standing::Never) {
        let _ = writeln!(
            md,
            "\n\"No μ*\": the pile cannot stand at any friction, e.g. \"{example}\".\n"
        );
    }
    // A moving pile came to rest in rapier, so its "no μ*" needs its reason beside it: the statics
    // takes rigid disks on the contacts it detects, which a squeezed or shifted pile may defeat.
    let moving: Vec<String> = s
        .records
        .iter()
        .filter(|r| r.strategy == StrategyKind::RapierDynamic && r.standing == Standing::Never)
        .map(|r| {
            format!(
                "{} seed {}: {}",
                r.grading,
                r.seed,
                r.verdict.split(';').next().unwrap_or("")
            )
        })
        .collect();
    if !moving.is_empty() {
        let _ = writeln!(
            md,
            "The moving pile's piles without a μ* came to rest in rapier; the statics, which takes rigid disks on the contacts within the tolerance, gives each its reason: {}.\n",
            moving.join("; ")
        );
    }
    let above: Vec<String> = s
        .records
        .iter()
        .filter(|r| matches!(r.standing, Standing::AboveCap | Standing::Undecided))
        .map(|r| {
            let what = match r.standing {
                Standing::AboveCap => format!("μ* > {}", crate::error::num(MAX_LEAST_FRICTION)),
                _ => r.verdict.clone(),
            };
            format!(
                "{} seed {} {}: {what}",
                r.grading,
                r.seed,
                r.strategy.label()
            )
        })
        .collect();
    if !above.is_empty() {
        let _ = writeln!(
            md,
            "\nWithout μ* and not in the table's columns (the search's cap is μ = {}): {}.\n",
            crate::error::num(MAX_LEAST_FRICTION),
            above.join("; ")
        );
    }

    if !s.checks.is_empty() {
        section_cross_checks(md, s);
    }
    let d = &s.distribution;
    let _ = writeln!(
        md,
        "\n**Force distribution.** P(f / ⟨f⟩) of the {} disk–disk normal forces of the {} packings that stand, at their μ* (the least-squares admissible set), on a log-linear scale; ⟨f⟩ is each packing's own mean. Granular piles show an exponential tail above the mean (Liu et al., Science 269, 1995; Radjai et al., PRL 77, 1996). {} The largest force is {:.1} ⟨f⟩.\n",
        d.contacts,
        d.packings,
        match d.tail_beta {
            Some(b) => format!(
                "A fit P ∝ exp(−β f / ⟨f⟩) above the mean gives β = {b:.2} here (β = 1 is exp(−f / ⟨f⟩), drawn beside it)."
            ),
            None => "Too few forces above the mean for a fit of the tail.".into(),
        },
        d.largest
    );
    let _ = writeln!(md, "![P(f / ⟨f⟩)]({FORCE_DISTRIBUTION_FIGURE})\n");
    let _ = writeln!(
        md,
        "Force chains (first grading, first seed; line width ∝ normal force; at μ* where some μ admits a force set (necessary, not sufficient, for standing), else the frictionless split with its pulls marked, or no lines where no force set exists at any μ):\n"
    );
    for &strategy in &report.scenario.strategies {
        let _ = writeln!(
            md,
            "![force chains, {}]({})\n",
            strategy.label(),
            force_chain_figure(strategy)
        );
    }
}

/// P(f / ⟨f⟩) on a log-linear plot with exp(−f / ⟨f⟩) and the fitted tail.
pub(crate) fn force_distribution_svg(d: &ForceDistribution) -> String {
    let mut svg = String::new();
    draw_distribution(&mut svg, d).expect(SVG_INFALLIBLE);
    svg
}

fn draw_distribution(
    svg: &mut String,
    d: &ForceDistribution,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let points: Vec<(f64, f64)> = d
        .bins
        .iter()
        .filter(|b| b.count > 0)
        .map(|b| (0.5 * (b.from + b.to), b.density))
        .collect();
    let x_max = (d.largest.ceil()).max(2.0) + 0.5;
    let y_min = points
        .iter()
        .map(|p| p.1)
        .fold(1.0, f64::min)
        .min((-x_max).exp())
        * 0.5;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Normal forces of the standing piles at μ* ({} contacts, {} packings)",
                d.contacts, d.packings
            ),
            ("sans-serif", 17),
        )
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x_max, (y_min..4.0).log_scale())?;
    chart
        .configure_mesh()
        .label_style(("sans-serif", TEXT_SIZE))
        .axis_desc_style(("sans-serif", TEXT_SIZE))
        .x_desc("f / ⟨f⟩ (normal force over the packing's mean)")
        .y_desc("P(f / ⟨f⟩), probability density")
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .light_line_style(WHITE)
        .draw()?;
    let colour = strategy_colour(StrategyKind::Rolling);
    chart
        .draw_series(
            points
                .iter()
                .map(|&(x, y)| Circle::new((x, y), 5, colour.filled())),
        )?
        .label("measured, bins of 0.25")
        .legend(move |(x, y)| Circle::new((x + 9, y), 5, colour.filled()));
    let grey = RGBColor(90, 90, 90);
    let curve: Vec<(f64, f64)> = (0..=200)
        .map(|k| {
            let x = x_max * k as f64 / 200.0;
            (x, (-x).exp())
        })
        .collect();
    chart
        .draw_series(DashedLineSeries::new(curve, 8, 5, grey.stroke_width(2)))?
        .label("exp(−f / ⟨f⟩), the exponential tail")
        .legend(move |(x, y)| {
            // Dashed in the key as on the plot: two dashes.
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (7, 0)], grey.stroke_width(2))
                + PathElement::new(vec![(11, 0), (18, 0)], grey.stroke_width(2))
        });
    if let Some(beta) = d.tail_beta {
        // The fit through the tail's bins, drawn over the range it was fitted on.
        let tail: Vec<(f64, f64)> = points.iter().filter(|p| p.0 >= 1.0).copied().collect();
        let n = tail.len() as f64;
        let (mx, my) = (
            tail.iter().map(|p| p.0).sum::<f64>() / n,
            tail.iter().map(|p| p.1.ln()).sum::<f64>() / n,
        );
        let red = RGBColor(204, 85, 51);
        let line: Vec<(f64, f64)> = [1.0, d.largest.max(1.5)]
            .iter()
            .map(|&x| (x, (my - beta * (x - mx)).exp()))
            .collect();
        chart
            .draw_series(LineSeries::new(line, red.stroke_width(2)))?
            .label(format!("fit above the mean: exp(−{beta:.2} f / ⟨f⟩)"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], red.stroke_width(2)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}

/// `k of n (p %, 95 % CI lo–hi %)`, the interval Wilson's.
fn rate(k: usize, n: usize) -> String {
    let (lo, hi) = crate::compare::stats::wilson_interval(k, n);
    format!(
        "{k} of {n} runs ({:.0} %, 95 % CI {:.0}–{:.0} %)",
        100.0 * k as f64 / n.max(1) as f64,
        100.0 * lo,
        100.0 * hi
    )
}

/// The prediction "stands iff μ ≥ μ*" against rapier's and LAMMPS' whole-pile checks, and the
/// engines against each other: rates with intervals, the disagreements classified.
fn section_cross_checks(md: &mut String, s: &crate::compare::statics::StaticsSection) {
    use crate::compare::statics::{CrossCheck, Disagreement, EngineSplit};
    let frictions: Vec<f64> = {
        let mut f: Vec<f64> = s
            .checks
            .iter()
            .filter(|c| c.offset.is_none())
            .map(|c| c.friction)
            .collect();
        f.sort_by(f64::total_cmp);
        f.dedup();
        f
    };
    let offsets: Vec<f64> = {
        let mut f: Vec<f64> = s.checks.iter().filter_map(|c| c.offset).collect();
        f.sort_by(f64::total_cmp);
        f.dedup();
        f
    };
    // In the order of the scenario's strategies, each once (the checks interleave them).
    let mut strategies: Vec<StrategyKind> = Vec::new();
    for c in &s.checks {
        if !strategies.contains(&c.strategy) {
            strategies.push(c.strategy);
        }
    }
    let names: Vec<&str> = strategies.iter().map(|k| k.name()).collect();
    let lammps_runs = s.checks.iter().filter(|c| c.lammps.is_some()).count();
    let _ = writeln!(
        md,
        "\n**The prediction against the engines.** \"Stands iff μ ≥ μ*\" against `check --physics --pile dynamic --friction μ` (every disk free, the same friction with the floor and walls, {} s of simulated time, a disk moving more than 0.5 mm fails the pile) on the {} packings of the first {} seed{} of each grading, at μ = {}: rapier in {} runs{}. μ* is a necessary condition (an admissible set of contact forces exists), not a sufficient one: an engine can find a way for the pile to move that the statics does not see.\n",
        crate::error::num(s.time_limit),
        names.join(", "),
        s.check_seeds,
        if s.check_seeds == 1 { "" } else { "s" },
        frictions
            .iter()
            .map(|f| crate::error::num(*f))
            .chain(offsets.iter().map(|d| format!("μ* {} {}", if *d < 0.0 { "−" } else { "+" }, crate::error::num(d.abs()))))
            .collect::<Vec<_>>()
            .join(", "),
        s.checks.len(),
        if lammps_runs == 0 {
            String::new()
        } else {
            format!(
                ", LAMMPS (stiff Hooke contacts, `--engine lammps`) in {lammps_runs} of them (seed{} {} of {})",
                if s.lammps_seeds == 1 { "" } else { "s" },
                if s.lammps_seeds == 1 {
                    "1".to_string()
                } else {
                    format!("1–{}", s.lammps_seeds)
                },
                if s.lammps_gradings.is_empty() {
                    "every grading".to_string()
                } else {
                    s.lammps_gradings.join(", ")
                }
            )
        }
    );
    type Pair = (&'static str, fn(&CrossCheck) -> Option<bool>);
    let pairs: [Pair; 3] = [
        ("statics and rapier", |c| {
            Some(c.rapier.disagreement.is_none())
        }),
        ("statics and LAMMPS", |c| {
            c.lammps.as_ref().map(|l| l.disagreement.is_none())
        }),
        ("rapier and LAMMPS", |c| c.engines_agree()),
    ];
    let shown: Vec<&Pair> = pairs
        .iter()
        .filter(|(_, agree)| s.checks.iter().any(|c| agree(c).is_some()))
        .collect();
    let _ = write!(md, "| packings | μ |");
    for (name, _) in &shown {
        let _ = write!(md, " {name} agree |");
    }
    let _ = writeln!(md);
    let _ = writeln!(md, "|---|---|{}", "---|".repeat(shown.len()));
    let row = |md: &mut String, label: &str, mu: &str, of: &[&CrossCheck]| {
        let _ = write!(md, "| {label} | {mu} |");
        for (_, agree) in &shown {
            let verdicts: Vec<bool> = of.iter().filter_map(|c| agree(c)).collect();
            let k = verdicts.iter().filter(|&&a| a).count();
            let _ = write!(
                md,
                " {} |",
                if verdicts.is_empty() {
                    "–".to_string()
                } else {
                    rate(k, verdicts.len())
                }
            );
        }
        let _ = writeln!(md);
    };
    for &k in &strategies {
        for &f in &frictions {
            let of: Vec<&CrossCheck> = s
                .checks
                .iter()
                .filter(|c| c.strategy == k && c.offset.is_none() && c.friction == f)
                .collect();
            row(md, k.name(), &crate::error::num(f), &of);
        }
        for &d in &offsets {
            let of: Vec<&CrossCheck> = s
                .checks
                .iter()
                .filter(|c| c.strategy == k && c.offset == Some(d))
                .collect();
            let label = format!(
                "μ* {} {}",
                if d < 0.0 { "−" } else { "+" },
                crate::error::num(d.abs())
            );
            row(md, k.name(), &label, &of);
        }
        let of: Vec<&CrossCheck> = s.checks.iter().filter(|c| c.strategy == k).collect();
        row(md, &format!("**{}**", k.name()), "all", &of);
    }
    let all: Vec<&CrossCheck> = s.checks.iter().collect();
    row(md, "**all**", "all", &all);

    // The disagreements, counted by class for each pair.
    let classes = |of: &mut dyn Iterator<Item = Disagreement>| -> String {
        let mut counts: Vec<(Disagreement, usize)> = Vec::new();
        for d in of {
            match counts.iter_mut().find(|(c, _)| *c == d) {
                Some((_, n)) => *n += 1,
                None => counts.push((d, 1)),
            }
        }
        if counts.is_empty() {
            return "none".into();
        }
        counts
            .iter()
            .map(|(d, n)| format!("{n} {}", d.label()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(md, "\nThe disagreements, by kind:\n");
    let _ = writeln!(
        md,
        "- statics and rapier: {}.",
        classes(&mut s.checks.iter().filter_map(|c| c.rapier.disagreement))
    );
    if lammps_runs > 0 {
        let _ = writeln!(
            md,
            "- statics and LAMMPS: {}.",
            classes(
                &mut s
                    .checks
                    .iter()
                    .filter_map(|c| c.lammps.as_ref().and_then(|l| l.disagreement))
            )
        );
        let mut split: Vec<(EngineSplit, usize)> = Vec::new();
        for e in s.checks.iter().filter_map(|c| c.engines) {
            match split.iter_mut().find(|(c, _)| *c == e) {
                Some((_, n)) => *n += 1,
                None => split.push((e, 1)),
            }
        }
        let _ = writeln!(
            md,
            "- rapier and LAMMPS: {}.",
            if split.is_empty() {
                "none".to_string()
            } else {
                split
                    .iter()
                    .map(|(e, n)| format!("{n} {}", e.label()))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        );
    }
    // Only the kinds that occur are defined: a definition of what never happened is noise.
    let occurs = |d: Disagreement| {
        s.checks.iter().any(|c| {
            c.rapier.disagreement == Some(d)
                || c.lammps.as_ref().is_some_and(|l| l.disagreement == Some(d))
        })
    };
    let mut defined: Vec<String> = Vec::new();
    for (kind, text) in [
        (Disagreement::OnTheLimit, format!("\"On the limit\": |μ − μ*| ≤ {}, where a disk at the friction limit decides.", s.near)),
        (Disagreement::NotSufficient, "\"Admissible but moved\": a force set balances every disk within its friction cone, yet the engine's pile moves; the statics proves only that the pile may stand.".into()),
        (Disagreement::SoftContacts, "\"Stood on soft contacts\" (rapier): predicted to fall, yet it settled, held by overlaps of a few µm.".into()),
        (Disagreement::SettledNearby, "\"Settled nearby\" (LAMMPS, overlaps below 1e-3 mm): it settled within 0.5 mm of the file's positions in a configuration that stands.".into()),
        (Disagreement::TimeLimit, "\"Still moving at the time limit\": no disk past the threshold yet.".into()),
    ] {
        if occurs(kind) {
            defined.push(text);
        }
    }
    if s.checks
        .iter()
        .any(|c| c.engines == Some(EngineSplit::NearThreshold))
    {
        defined.push("Between the engines, \"the same motion either side of the threshold\": both engines' largest moves within a factor 2 of 0.5 mm.".into());
    }
    if !defined.is_empty() {
        let _ = writeln!(md, "\n{}\n", defined.join(" "));
    }
    let wrong: Vec<&CrossCheck> = s
        .checks
        .iter()
        .filter(|c| {
            c.rapier.disagreement.is_some()
                || c.lammps.as_ref().is_some_and(|l| l.disagreement.is_some())
                || c.engines.is_some()
        })
        .collect();
    const LISTED: usize = 24;
    if !wrong.is_empty() {
        let _ = writeln!(
            md,
            "Each pile where two opinions differ{}:\n",
            if wrong.len() > LISTED {
                format!(
                    " (the first {LISTED} of {}; `report.json` lists all)",
                    wrong.len()
                )
            } else {
                String::new()
            }
        );
        let engine = |name: &str, e: &crate::compare::statics::EngineCheck| {
            format!(
                "{name} {} ({} disk{} past 0.5 mm{}, largest move {:.2} mm{})",
                if e.stood { "stood" } else { "moved" },
                e.unstable.len(),
                if e.unstable.len() == 1 { "" } else { "s" },
                if e.unstable.is_empty() || e.unstable.len() > 6 {
                    String::new()
                } else {
                    format!(
                        ": particle{} {}",
                        if e.unstable.len() == 1 { "" } else { "s" },
                        e.unstable
                            .iter()
                            .map(|i| i.to_string())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                },
                e.max_distance,
                if e.settled { "" } else { ", still moving" }
            )
        };
        for c in wrong.iter().take(LISTED) {
            let why: Vec<String> = [
                c.rapier
                    .disagreement
                    .map(|d| format!("rapier: {}", d.label())),
                c.lammps
                    .as_ref()
                    .and_then(|l| l.disagreement)
                    .map(|d| format!("LAMMPS: {}", d.label())),
                c.engines.map(|e| format!("engines: {}", e.label())),
            ]
            .into_iter()
            .flatten()
            .collect();
            let _ = writeln!(
                md,
                "- {} seed {} {}, μ = {} (μ* = {}, predicted to {}): {}{} — {}.",
                c.grading,
                c.seed,
                c.strategy.name(),
                crate::error::num((c.friction * 1000.0).round() / 1000.0),
                c.least_friction
                    .map_or("none".to_string(), crate::statics::mu_star_text),
                if c.predicted { "stand" } else { "fall" },
                engine("rapier", &c.rapier),
                c.lammps
                    .as_ref()
                    .map_or(String::new(), |l| format!("; {}", engine("LAMMPS", l))),
                why.join("; ")
            );
        }
        let _ = writeln!(md);
    }
}
