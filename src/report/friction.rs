//! The report part "Friction: when does the fixed pile hold?" ([`crate::compare::friction`]):
//! its table, its computed statements, its cost line, the summary's sentence and its figure.
//!
//! ## References
//! I. Bratberg, F. Radjai, A. Hansen (2002), *Dynamic rearrangements and packing regimes in
//! randomly deposited two-dimensional granular beds*, Phys. Rev. E 66, 031303: dynamic
//! deposition gives a higher solid fraction than the geometric rule with the same critical angle.

use std::fmt::Write;

use plotters::prelude::*;

use super::figures::strategy_colour;
use super::{draw_legend, SVG_INFALLIBLE, TEXT_SIZE};
use crate::compare::friction::{within_scatter, FrictionRow, FrictionStudy};
use crate::compare::stats::Summary;
use crate::compare::ComparisonReport;
use crate::deposition::StrategyKind;
use crate::error::num;

/// The part's figure.
pub const FRICTION_FIGURE: &str = "friction.svg";

const MOVING: StrategyKind = StrategyKind::RapierDynamic;

/// `mean ± sd`.
fn mean_sd(s: &Summary, digits: usize) -> String {
    format!("{:.*} ± {:.*}", digits, s.mean, digits, s.sd)
}

/// The half-width of the 95 % CI, 0 for a single value.
fn ci(s: &Summary) -> f64 {
    s.ci95.unwrap_or(0.0)
}

/// A displacement in mm with two significant figures (`0.0031`, `1.9`, `12`), 0 as `0`.
fn moved_mm(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v >= 10.0 {
        format!("{v:.0}")
    } else {
        let digits = ((-v.log10()).floor() as i64 + 2).max(1) as usize;
        format!("{v:.digits$}")
    }
}

fn mu_text(friction: Option<f64>) -> String {
    friction.map_or("— (frictionless)".into(), num)
}

/// A list of μ values as text: `0, 0.1 and 0.2`.
fn mu_list(mus: &[f64]) -> String {
    let texts: Vec<String> = mus.iter().map(|&m| num(m)).collect();
    match texts.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
    }
}

/// The one sentence the report's summary takes from this part: at which friction, if any, the
/// moving pile reproduces rapier's fixed pile.
pub(crate) fn summary_sentence(study: &FrictionStudy) -> Option<String> {
    let threshold = study
        .thresholds
        .iter()
        .find(|t| t.0 == StrategyKind::RapierFixed)?;
    let largest = *study.frictions.last()?;
    Some(match threshold.1 {
        Some(mu) => format!(
            "From friction μ = {} on (of {} measured up to {}), the moving pile's void ratio matches rapier's fixed pile within the seed-to-seed scatter (grading {}, {} seeds): there, holding deposited disks fixed, the paper's assumption 1, changes the void ratio by less than the scatter.",
            num(mu),
            study.frictions.len(),
            num(largest),
            grading_name(study),
            seed_count(study)
        ),
        None => format!(
            "At no friction up to μ = {} does the moving pile's void ratio match rapier's fixed pile within the seed-to-seed scatter (grading {}, {} seeds): holding deposited disks fixed, the paper's assumption 1, changes the void ratio at every friction measured.",
            num(largest),
            grading_name(study),
            seed_count(study)
        ),
    })
}

fn seed_count(study: &FrictionStudy) -> u64 {
    study.seeds[1] + 1 - study.seeds[0]
}

fn grading_name(study: &FrictionStudy) -> &str {
    study.grading.split(' ').next().unwrap_or("")
}

/// The cost table's line for this part, when it ran.
pub(crate) fn cost_row(report: &ComparisonReport) -> Option<String> {
    let study = report.friction.as_ref()?;
    let count = |s: StrategyKind| {
        let runs: Vec<_> = study.runs.iter().filter(|r| r.strategy == s).collect();
        let disks: usize = runs.iter().map(|r| r.particles).sum();
        format!("{} {} packings ({disks} disks)", s.label(), runs.len())
    };
    Some(format!(
        "| friction | {}, {}, {}, {}; μ* of each (`forces --least-friction`) |",
        count(MOVING),
        count(StrategyKind::RapierFixed),
        count(StrategyKind::Envelope),
        count(StrategyKind::Rolling)
    ))
}

/// The part, when the scenario ran it.
pub(crate) fn section(md: &mut String, report: &ComparisonReport) {
    let Some(study) = &report.friction else {
        return;
    };
    let _ = writeln!(
        md,
        "## {}. Friction: when does the fixed pile hold?\n",
        super::markdown::friction_part(report)
    );
    if let Some(sentence) = summary_sentence(study) {
        let _ = writeln!(md, "**In short**: {sentence}\n");
    }
    let _ = writeln!(
        md,
        "The paper's assumption 1 holds deposited disks fixed; only the moving pile (`rapier-dynamic`) tests it, and frictionless no loose pile stands. Here the moving pile and rapier's fixed pile run at each friction coefficient μ ∈ {{{}}} (Coulomb sliding friction at every contact, floor and walls included; disks roll freely), on the identical draws of grading {}, seeds {}–{}, beside the frictionless fixed piles (`envelope`, `rolling`, which do not depend on μ){}. **moved**: each disk's distance from where it first came to rest (its own fall over, the pile quiet) to where the run left it, over every disk of every seed: the mean, the 95th percentile and the largest. **μ\\***: the least friction at which the finished pile can stand as a whole (floor and walls at the same μ), mean over the packings that have one (`grainpack forces --least-friction`), with those that cannot stand at any μ and those whose search stopped undecided, at the very edge of admissibility (a frictionless pile in equilibrium stands exactly at μ* = 0); a pile that needs more than its own μ stands in rapier on its soft contacts. Void ratio, coordination and anisotropy as in part 1 ([{FRICTION_FIGURE}]({FRICTION_FIGURE})).\n",
        study.frictions.iter().map(|&m| num(m)).collect::<Vec<_>>().join(", "),
        grading_name(study),
        study.seeds[0],
        study.seeds[1],
        study
            .solver
            .as_ref()
            .map_or(String::new(), |s| format!("; the rapier runs at {s}")),
    );
    let _ = writeln!(md, "| strategy | μ | packings | particles | void ratio e | 95 % CI | coordination | anisotropy | moved, mean | moved, 95 % | moved, max | μ* (packings) | unsettled | max overlap |");
    let _ = writeln!(
        md,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &study.rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.strategy.label(),
            mu_text(r.friction),
            r.void_ratio.n,
            r.particles.mean,
            mean_sd(&r.void_ratio, 3),
            r.void_ratio.ci95.map_or("—".into(), |h| format!(
                "{:.3}–{:.3}",
                r.void_ratio.mean - h,
                r.void_ratio.mean + h
            )),
            mean_sd(&r.coordination_number, 2),
            mean_sd(&r.anisotropy, 2),
            moved_mm(r.displacement_mean),
            moved_mm(r.displacement_p95),
            moved_mm(r.displacement_max),
            least_friction_cell(r),
            r.unsettled,
            crate::error::fixed(r.max_overlap, 4),
        );
    }
    let _ = writeln!(md);
    for line in statements(study) {
        let _ = writeln!(md, "- {line}");
    }
    if let Some(line) = frictionless_on_more_seeds(report, study) {
        let _ = writeln!(md, "- {line}");
    }
    let _ = writeln!(md, "\n![void ratio against friction]({FRICTION_FIGURE})\n");
}

/// Where this part's few seeds leave μ = 0 unresolved, part 1a's whole ensemble may resolve it:
/// the moving and the rolling pile of the same grading, each with its 95 % CI.
fn frictionless_on_more_seeds(report: &ComparisonReport, study: &FrictionStudy) -> Option<String> {
    let unresolved = study
        .paired
        .iter()
        .any(|p| p.friction == 0.0 && p.fixed == StrategyKind::Rolling && p.sign() == 0);
    if !unresolved {
        return None;
    }
    let grading = grading_name(study);
    let row = |k: StrategyKind| {
        report
            .ensemble
            .iter()
            .find(|r| r.grading == grading && r.strategy == k)
    };
    let (m, f) = (row(MOVING)?, row(StrategyKind::Rolling)?);
    let (hm, hf) = (m.void_ratio.ci95?, f.void_ratio.ci95?);
    let apart = m.void_ratio.mean + hm < f.void_ratio.mean - hf
        || f.void_ratio.mean + hf < m.void_ratio.mean - hm;
    Some(format!(
        "**At μ = 0 on more seeds**: part 1a's {} packings of grading {grading} {}: the moving pile's e {:.3} (95 % CI {:.3}–{:.3}) against rolling's {:.3} ({:.3}–{:.3}).",
        m.void_ratio.n.min(f.void_ratio.n),
        if apart { "resolve it" } else { "do not resolve it either" },
        m.void_ratio.mean,
        m.void_ratio.mean - hm,
        m.void_ratio.mean + hm,
        f.void_ratio.mean,
        f.void_ratio.mean - hf,
        f.void_ratio.mean + hf,
    ))
}

/// μ*'s cell: the mean and how many packings it is over, and those without one.
fn least_friction_cell(r: &FrictionRow) -> String {
    let mut notes = Vec::new();
    if let Some(s) = &r.least_friction {
        notes.push(s.n.to_string());
    }
    if r.least_friction_missing > 0 {
        notes.push(format!("{} cannot stand", r.least_friction_missing));
    }
    if r.least_friction_undecided > 0 {
        notes.push(format!("{} undecided", r.least_friction_undecided));
    }
    let mean = r
        .least_friction
        .as_ref()
        .map_or("—".to_string(), |s| format!("{:.3}", s.mean));
    format!("{mean} ({})", notes.join("; "))
}

/// The part's findings, each computed from the rows.
fn statements(study: &FrictionStudy) -> Vec<String> {
    let mut lines = Vec::new();
    // Fixed piles with the same finding and the same numbers (envelope, rolling and rapier's
    // fixed pile often share their void ratios) get one sentence, not one each.
    let mut findings: Vec<(Vec<StrategyKind>, String)> = Vec::new();
    let moving = |mu: f64| study.row(MOVING, Some(mu));
    for &(fixed, threshold) in &study.thresholds {
        let within: Vec<f64> = study
            .frictions
            .iter()
            .copied()
            .filter(|&mu| match (moving(mu), study.fixed_row(fixed, mu)) {
                (Some(m), Some(f)) => within_scatter(m, f),
                _ => false,
            })
            .collect();
        let against = "{against}";
        let closest = study
            .frictions
            .iter()
            .filter_map(|&mu| {
                let (m, f) = (moving(mu)?, study.fixed_row(fixed, mu)?);
                Some((mu, m.void_ratio.mean - f.void_ratio.mean, m, f))
            })
            .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
        let detail = closest.map_or(String::new(), |(mu, d, m, f)| {
            format!(
                " (closest at μ = {}: e {:.3} against {:.3}, a difference of {:+.3} against a scatter of {:.3})",
                num(mu),
                m.void_ratio.mean,
                f.void_ratio.mean,
                d,
                m.void_ratio.sd.max(f.void_ratio.sd)
            )
        });
        let text = match threshold {
            Some(mu) => {
                let earlier: Vec<f64> = within.iter().copied().filter(|&m| m < mu).collect();
                format!(
                    "the moving pile reproduces {against} from μ = {} on, its mean void ratio within the larger seed-to-seed sd of the two at every μ from there{}{detail}.",
                    num(mu),
                    if earlier.is_empty() {
                        String::new()
                    } else {
                        format!(" (also at μ = {}, but not at every μ between)", mu_list(&earlier))
                    }
                )
            }
            None if within.is_empty() => format!(
                "the moving pile reproduces {against} at no μ measured{detail}."
            ),
            None => format!(
                "the moving pile comes within the scatter of {against} at μ = {} only, not at every larger μ{detail}.",
                mu_list(&within)
            ),
        };
        match findings.iter_mut().find(|f| f.1 == text) {
            Some(f) => f.0.push(fixed),
            None => findings.push((vec![fixed], text)),
        }
    }
    for (piles, text) in findings {
        let name = |k: StrategyKind| {
            if k == StrategyKind::RapierFixed {
                "rapier's fixed pile at the same μ".to_string()
            } else {
                format!("the frictionless {} pile", k.label())
            }
        };
        let (labels, against) = match piles.as_slice() {
            [one] => (format!("**{}**", one.label()), name(*one)),
            many => (
                many.iter()
                    .map(|k| format!("**{}**", k.label()))
                    .collect::<Vec<_>>()
                    .join(", "),
                format!(
                    "each of these piles ({})",
                    many.iter().map(|&k| name(k)).collect::<Vec<_>>().join("; ")
                ),
            ),
        };
        lines.push(format!("{labels}: {}", text.replace("{against}", &against)));
    }
    let mut against = Vec::new();
    for geometric in [StrategyKind::Envelope, StrategyKind::Rolling] {
        let mut by_sign: [Vec<f64>; 3] = Default::default();
        for p in study.paired.iter().filter(|p| p.fixed == geometric) {
            by_sign[(p.sign() + 1) as usize].push(p.friction);
        }
        let [denser, same, looser] = &by_sign;
        let mut parts = Vec::new();
        if !denser.is_empty() {
            parts.push(format!("denser at μ = {}", mu_list(denser)));
        }
        if !same.is_empty() {
            parts.push(format!("not resolved at μ = {}", mu_list(same)));
        }
        if !looser.is_empty() {
            parts.push(format!("looser at μ = {}", mu_list(looser)));
        }
        let range: Vec<String> = study
            .paired
            .iter()
            .filter(|p| p.fixed == geometric)
            .map(|p| format!("{:+.3}", p.difference.mean))
            .collect();
        if !parts.is_empty() {
            against.push(format!(
                "against {}, {} (mean differences {} in μ's order)",
                geometric.label(),
                parts.join(", "),
                range.join(", ")
            ));
        }
    }
    let denser_everywhere = study
        .paired
        .iter()
        .filter(|p| p.fixed != StrategyKind::RapierFixed)
        .all(|p| p.sign() < 0);
    let denser_somewhere = study
        .paired
        .iter()
        .any(|p| p.fixed != StrategyKind::RapierFixed && p.sign() < 0);
    let looser_somewhere = study
        .paired
        .iter()
        .any(|p| p.fixed != StrategyKind::RapierFixed && p.sign() > 0);
    let verdict = if denser_everywhere {
        "This run bears their finding out at every friction measured"
    } else if looser_somewhere {
        "This run contradicts their finding where the moving pile is looser"
    } else if denser_somewhere {
        "This run bears their finding out where the difference is resolved and cannot tell it elsewhere (more seeds would narrow the intervals)"
    } else {
        "This run cannot resolve the difference at any friction (more seeds would narrow the intervals)"
    };
    if !against.is_empty() {
        lines.push(format!(
            "**Against the published finding**: Bratberg, Radjai & Hansen (Phys. Rev. E 66, 031303, 2002) found that a pile built by a geometric deposition rule is generically unstable and rearranges when simulated dynamically, so that dynamic deposition gives a denser packing than the geometric rule. Here the moving pile's void ratio less the geometric pile's on the same draws, seed by seed (denser or looser when the 95 % CI of the difference excludes 0): {}. {verdict}. Their geometric rule's critical angle acts as a rolling friction, while rapier's μ is sliding friction with free rolling, so the comparison is of the direction of the effect, not of one parameter.",
            against.join("; and ")
        ));
    }
    let fixed_moved = study.fixed_piles_moved();
    let moved: Vec<String> = study
        .frictions
        .iter()
        .filter_map(|&mu| {
            let m = moving(mu)?;
            Some(format!(
                "{} mm at μ = {}",
                moved_mm(m.displacement_mean),
                num(mu)
            ))
        })
        .collect();
    lines.push(format!(
        "**Moved after deposition**: on the moving pile a disk moved on average {}; on every fixed pile {}.",
        moved.join(", "),
        if fixed_moved == 0.0 {
            "no disk moved after its rest, as assumption 1 says".to_string()
        } else {
            format!("disks moved up to {} mm", moved_mm(fixed_moved))
        }
    ));
    lines
}

/// Void ratio against μ (a), the fixed piles as bands of mean ± 95 % CI (rapier-fixed's
/// following μ, the frictionless piles' level), the moving pile as points with 95 % CI bars and
/// each seed; and (b) how far the moving pile's disks moved after first rest, mean and 95th
/// percentile, on a log axis.
pub fn friction_svg(study: &FrictionStudy) -> String {
    let mut svg = String::new();
    draw(&mut svg, study).expect(SVG_INFALLIBLE);
    svg
}

fn draw(svg: &mut String, study: &FrictionStudy) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, (900, 1060)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(600);
    let largest = study.frictions.last().copied().unwrap_or(1.0).max(1e-3);
    let x_range = -0.04 * largest..1.04 * largest;
    // Panel (a) has room beyond the largest μ for the frictionless piles' CI bars.
    let x_range_a = x_range.start..1.08 * largest;
    let grading = grading_name(study);

    // (a) void ratio.
    let (lo, hi) = study
        .rows
        .iter()
        .flat_map(|r| {
            [
                r.void_ratio.mean - ci(&r.void_ratio),
                r.void_ratio.mean + ci(&r.void_ratio),
            ]
        })
        .chain(
            study
                .runs
                .iter()
                .filter(|r| r.strategy == MOVING)
                .map(|r| r.void_ratio),
        )
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let pad = ((hi - lo) * 0.08).max(0.005);
    let mut chart = ChartBuilder::on(&top)
        .caption(
            format!(
                "(a) Void ratio against friction, grading {grading}, seeds {}–{}",
                study.seeds[0], study.seeds[1]
            ),
            ("sans-serif", 17),
        )
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(64)
        // Room above the data for the legend's rows.
        .build_cartesian_2d(x_range_a.clone(), lo - pad..hi + 10.0 * pad)?;
    chart
        .configure_mesh()
        .label_style(("sans-serif", TEXT_SIZE))
        .axis_desc_style(("sans-serif", TEXT_SIZE))
        .x_desc("friction coefficient μ (rapier's piles)")
        .y_desc("void ratio e")
        .light_line_style(WHITE)
        .draw()?;
    // The fixed piles' void ratios nearly coincide (rapier-fixed repeats rolling's), so no band
    // of one hides another: the frictionless piles are dashed means with their 95 % CI as a bar
    // of their own beyond the largest μ, rapier-fixed squares with bars set off to the left.
    for (i, (strategy, dash)) in [
        (StrategyKind::Envelope, (7, 4)),
        (StrategyKind::Rolling, (2, 3)),
    ]
    .into_iter()
    .enumerate()
    {
        let Some(row) = study.row(strategy, None) else {
            continue;
        };
        let colour = strategy_colour(strategy);
        let (m, h) = (row.void_ratio.mean, ci(&row.void_ratio));
        let line = colour.stroke_width(2);
        let x_bar = largest * (1.03 + 0.025 * i as f64);
        chart
            .draw_series(DashedLineSeries::new(
                [(x_range_a.start, m), (x_range_a.end, m)],
                dash.0,
                dash.1,
                line,
            ))?
            .label(format!(
                "{} (frictionless fixed pile): mean, bar 95 % CI at the right",
                strategy.label()
            ))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (dash.0, 0)], line)
                    + PathElement::new(vec![(dash.0 + dash.1, 0), (18, 0)], line)
            });
        chart.draw_series(std::iter::once(ErrorBar::new_vertical(
            x_bar,
            m - h,
            m,
            m + h,
            line,
            8,
        )))?;
    }
    let fixed: Vec<&FrictionRow> = study
        .frictions
        .iter()
        .filter_map(|&mu| study.row(StrategyKind::RapierFixed, Some(mu)))
        .collect();
    if !fixed.is_empty() {
        let colour = strategy_colour(StrategyKind::RapierFixed);
        let x = |r: &FrictionRow| r.friction.unwrap_or(0.0) - 0.015 * largest;
        let line = colour.stroke_width(2);
        let points: Vec<(f64, f64)> = fixed.iter().map(|r| (x(r), r.void_ratio.mean)).collect();
        chart
            .draw_series(LineSeries::new(points.clone(), line))?
            .label("rapier-fixed at μ: mean (squares), bar 95 % CI (set off to the left)")
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (18, 0)], line)
                    + Rectangle::new([(5, -4), (13, 4)], colour.filled())
            });
        chart.draw_series(fixed.iter().map(|r| {
            let (m, h) = (r.void_ratio.mean, ci(&r.void_ratio));
            ErrorBar::new_vertical(x(r), m - h, m, m + h, line, 8)
        }))?;
        chart.draw_series(
            points.iter().map(|&p| {
                EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], colour.filled())
            }),
        )?;
    }
    let moving: Vec<&FrictionRow> = study
        .frictions
        .iter()
        .filter_map(|&mu| study.row(MOVING, Some(mu)))
        .collect();
    let colour = strategy_colour(MOVING);
    let line = colour.stroke_width(2);
    let points: Vec<(f64, f64)> = moving
        .iter()
        .map(|r| (r.friction.unwrap_or(0.0), r.void_ratio.mean))
        .collect();
    chart
        .draw_series(LineSeries::new(points.clone(), line))?
        .label("rapier-dynamic (moving pile): mean, bar 95 % CI")
        .legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (18, 0)], line)
                + Circle::new((9, 0), 4, colour.filled())
        });
    chart.draw_series(moving.iter().map(|r| {
        let (m, h) = (r.void_ratio.mean, ci(&r.void_ratio));
        ErrorBar::new_vertical(r.friction.unwrap_or(0.0), m - h, m, m + h, line, 10)
    }))?;
    chart.draw_series(points.iter().map(|&p| Circle::new(p, 5, colour.filled())))?;
    let seeds: Vec<(f64, f64)> = study
        .runs
        .iter()
        .filter(|r| r.strategy == MOVING)
        .map(|r| (r.friction.unwrap_or(0.0) + 0.015 * largest, r.void_ratio))
        .collect();
    let thin = colour.stroke_width(1);
    chart
        .draw_series(seeds.iter().map(|&p| Circle::new(p, 3, thin)))?
        .label("rapier-dynamic, one seed (set off to the right)")
        .legend(move |(x, y)| Circle::new((x + 9, y), 3, thin));
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;

    // (b) how far the moving pile's disks moved.
    let floor = 1e-4;
    let values = moving
        .iter()
        .flat_map(|r| [r.displacement_mean, r.displacement_p95])
        .map(|v| v.max(floor));
    let (y_lo, y_hi) = values.fold((f64::INFINITY, floor), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let y_lo = if y_lo.is_finite() { y_lo } else { floor };
    let mut chart = ChartBuilder::on(&bottom)
        .caption(
            "(b) How far the moving pile's disks moved after first coming to rest",
            ("sans-serif", 17),
        )
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x_range, (y_lo / 3.0..y_hi * 30.0).log_scale())?;
    chart
        .configure_mesh()
        .label_style(("sans-serif", TEXT_SIZE))
        .axis_desc_style(("sans-serif", TEXT_SIZE))
        .x_desc("friction coefficient μ")
        .y_desc("displacement, mm (log)")
        .y_label_formatter(&|v| num(*v))
        .light_line_style(WHITE)
        .draw()?;
    for (what, pick, dashed) in [
        (
            "mean over every disk",
            (|r: &FrictionRow| r.displacement_mean) as fn(&FrictionRow) -> f64,
            false,
        ),
        (
            "95th percentile",
            |r: &FrictionRow| r.displacement_p95,
            true,
        ),
    ] {
        let points: Vec<(f64, f64)> = moving
            .iter()
            .map(|r| (r.friction.unwrap_or(0.0), pick(r).max(floor)))
            .collect();
        let label = format!("rapier-dynamic, {what}");
        if dashed {
            chart
                .draw_series(DashedLineSeries::new(points.clone(), 7, 4, line))?
                .label(label)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (7, 0)], line)
                        + PathElement::new(vec![(11, 0), (18, 0)], line)
                        + Circle::new((9, 0), 4, WHITE.filled())
                        + Circle::new((9, 0), 4, line)
                });
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, WHITE.filled())))?;
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, line)))?;
        } else {
            chart
                .draw_series(LineSeries::new(points.clone(), line))?
                .label(label)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (18, 0)], line)
                        + Circle::new((9, 0), 4, colour.filled())
                });
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
        }
    }
    let fixed_moved = study.fixed_piles_moved();
    let note = if fixed_moved == 0.0 {
        "fixed piles (envelope, rapier-fixed, rolling): 0 mm, not drawn on the log axis".to_string()
    } else {
        format!("fixed piles: up to {} mm", moved_mm(fixed_moved))
    };
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
        .label(note)
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.mix(0.0)));
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}
