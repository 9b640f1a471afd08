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
pub const MIN_CI_PACKINGS: usize = 4;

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
    let agree = s.checks.iter().filter(|c| c.disagreement.is_none()).count();
    let checks = if s.checks.is_empty() {
        String::new()
    } else {
        format!(
            "; rapier's moving pile agreed with \"stands iff μ ≥ μ*\" in {agree} of {} runs",
            s.checks.len()
        )
    };
    Some(format!(
        "As a whole, the exact rolling piles need Coulomb friction μ* from {lo:.3} to {hi:.3} to stand{checks}."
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
        let frictions: Vec<f64> = {
            let mut f: Vec<f64> = s.checks.iter().map(|c| c.friction).collect();
            f.sort_by(f64::total_cmp);
            f.dedup();
            f
        };
        let _ = writeln!(
            md,
            "\n**The prediction against the moving pile.** \"Stands iff μ ≥ μ*\" against `check --physics --pile dynamic --friction μ` (rapier, every disk free, {} s of simulated time, a disk moving more than 0.5 mm fails it) on the rolling packings of the first {} seed{} of each grading: {} runs. The check is the costly part, hence the subset: away from μ* the prediction is decided by a wide margin, and every packing is tried at all {} μ, so each has tested μ on both sides of its μ* whenever 0.05 ≤ μ* ≤ 0.9.\n",
            crate::error::num(s.time_limit),
            s.check_seeds,
            if s.check_seeds == 1 { "" } else { "s" },
            s.checks.len(),
            frictions.len()
        );
        let _ = write!(md, "| grading |");
        for f in &frictions {
            let _ = write!(md, " μ = {f} |");
        }
        let _ = writeln!(md);
        let _ = writeln!(md, "|---|{}", "---|".repeat(frictions.len()));
        for g in report.grading_names() {
            let _ = write!(md, "| {g} |");
            for &f in &frictions {
                let of: Vec<_> = s
                    .checks
                    .iter()
                    .filter(|c| c.grading == g && c.friction == f)
                    .collect();
                let agree = of.iter().filter(|c| c.disagreement.is_none()).count();
                let _ = write!(md, " {agree} of {} agree |", of.len());
            }
            let _ = writeln!(md);
        }
        let wrong: Vec<_> = s
            .checks
            .iter()
            .filter(|c| c.disagreement.is_some())
            .collect();
        if wrong.is_empty() {
            let _ = writeln!(md, "\nNo disagreement.\n");
        } else {
            let _ = writeln!(md, "\nThe disagreements:\n");
            for c in wrong {
                let why = c.disagreement.expect("filtered");
                let _ = writeln!(
                    md,
                    "- {} seed {}, μ = {} (μ* = {}): predicted to {}, the moving pile {} ({} disk{} past 0.5 mm, largest move {:.2} mm{}): {}.",
                    c.grading,
                    c.seed,
                    c.friction,
                    c.least_friction
                        .map_or("none".to_string(), crate::statics::mu_star_text),
                    if c.predicted { "stand" } else { "fall" },
                    if c.stood { "stood" } else { "moved" },
                    c.unstable,
                    if c.unstable == 1 { "" } else { "s" },
                    c.max_distance,
                    if c.settled { "" } else { ", still moving at the time limit" },
                    why.label()
                );
            }
            let _ = writeln!(
                md,
                "\n\"On the limit\": |μ − μ*| ≤ {}, where a disk at the friction limit decides, and rapier's soft contacts (overlaps of a few µm, slip before the cone is reached) shift the threshold by about that much. \"Soft contacts\" further from μ*: the moving pile found or lost a nearby configuration the rigid disks do not have. \"Time limit\": still moving, under the threshold, when the simulated time ran out.\n",
                s.near
            );
        }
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
        "Force chains (first grading, first seed; line width ∝ normal force; at μ* where the pile stands, else the frictionless split with its pulls marked, or no lines where no force set exists at any μ):\n"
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
