//! The comparison report's figures, one function per figure; each returns an SVG document.
//!
//! Packings are drawn by [`crate::render`] (circles in the packing's own millimetres); charts by
//! plotters, sharing the palette of the analysis figures so a strategy keeps one colour.

use plotters::prelude::*;

use super::{draw_legend, PALETTE, SVG_INFALLIBLE};
use crate::compare::agreement::ReplayedDisk;
use crate::compare::boundary::BoundaryStudy;
use crate::compare::sweep::SweepPoint;
use crate::compare::{ComparisonReport, StrategyName};
use crate::packing::Packing;
use crate::render::{packing_panel, panels_svg, particle_count, RenderOptions};

/// The palette index of a strategy, the same in every figure.
pub fn strategy_colour(s: StrategyName) -> RGBColor {
    PALETTE[match s {
        StrategyName::Envelope => 0,
        StrategyName::RapierFixed => 1,
        StrategyName::RapierDynamic => 2,
    }]
}

/// The same draws packed by each strategy, side by side (the paper's Figs. 5–13).
pub fn side_by_side_svg(panels: &[(String, &Packing)]) -> String {
    let drawn: Vec<_> = panels
        .iter()
        .map(|(title, packing)| {
            packing_panel(
                packing,
                &RenderOptions {
                    contacts: true,
                    scale: 2.0,
                    title: Some(format!(
                        "{title} ({})",
                        particle_count(packing.particles.len())
                    )),
                    ..RenderOptions::default()
                },
            )
        })
        .collect();
    panels_svg(&drawn, 3)
}

/// The worst disagreements: each pile with the envelope's rest (blue) and the rigid body's (red).
pub fn gallery_svg(worst: &[(String, &Packing, &ReplayedDisk)]) -> String {
    let drawn: Vec<_> = worst
        .iter()
        .map(|(title, packing, d)| {
            let mut pile = (*packing).clone();
            pile.particles.truncate(d.particle);
            packing_panel(
                &pile,
                &RenderOptions {
                    scale: 1.6,
                    title: Some(title.clone()),
                    outlines: vec![(d.envelope, "#1f4e9c"), (d.rigid, "#d1342f")],
                    ..RenderOptions::default()
                },
            )
        })
        .collect();
    panels_svg(&drawn, 3)
}

/// Void ratio per seed, one panel per grading, one series per strategy (the paper's Fig. 16).
pub fn void_ratio_per_seed_svg(report: &ComparisonReport) -> String {
    let mut svg = String::new();
    draw_void_ratio(&mut svg, report).expect(SVG_INFALLIBLE);
    svg
}

fn draw_void_ratio(
    svg: &mut String,
    report: &ComparisonReport,
) -> Result<(), Box<dyn std::error::Error>> {
    let gradings = report.grading_names();
    let width = 420 * gradings.len().max(1) as u32;
    let root = SVGBackend::with_string(svg, (width, 380)).into_drawing_area();
    root.fill(&WHITE)?;
    let (lo, hi) = report
        .runs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(r.void_ratio), hi.max(r.void_ratio))
        });
    let pad = ((hi - lo) * 0.1).max(0.01);
    let [first, last] = report.scenario.seeds;
    for (area, g) in root
        .split_evenly((1, gradings.len().max(1)))
        .iter()
        .zip(&gradings)
    {
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("Void ratio per seed, grading {g}"),
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(50)
            // Room above the data for the legend.
            .build_cartesian_2d(
                first as f64 - 0.5..last as f64 + 0.5,
                lo - pad..hi + 4.0 * pad,
            )?;
        chart
            .configure_mesh()
            .x_label_formatter(&|x| format!("{x:.0}"))
            .x_desc("seed")
            .y_desc("void ratio e")
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for &strategy in &report.scenario.strategies {
            let colour = strategy_colour(strategy);
            let points: Vec<(f64, f64)> = report
                .runs
                .iter()
                .filter(|r| &r.grading == g && r.strategy == strategy)
                .map(|r| (r.seed as f64, r.void_ratio))
                .collect();
            chart
                .draw_series(LineSeries::new(points.clone(), colour.stroke_width(1)))?
                .label(strategy.label())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                });
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    root.present()?;
    Ok(())
}

/// Error against time per disk, log–log, one curve per method, the knee circled (report part 4).
pub fn speed_accuracy_svg(points: &[SweepPoint], seconds_per_disk: &[f64]) -> String {
    let mut svg = String::new();
    draw_speed_accuracy(&mut svg, points, seconds_per_disk).expect(SVG_INFALLIBLE);
    svg
}

fn draw_speed_accuracy(
    svg: &mut String,
    points: &[SweepPoint],
    seconds_per_disk: &[f64],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, (760, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let floor = 1e-5;
    let xy: Vec<(f64, f64)> = points
        .iter()
        .zip(seconds_per_disk)
        .map(|(p, &s)| ((s * 1e6).max(1e-3), p.p95_error.max(floor)))
        .collect();
    let (x_lo, x_hi) = xy.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.0), hi.max(p.0))
    });
    let (y_lo, y_hi) = xy.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.1), hi.max(p.1))
    });
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Speed against accuracy (one-step replays)",
            ("sans-serif", 18),
        )
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(
            (x_lo / 2.0..x_hi * 5.0).log_scale(),
            (y_lo / 2.0..y_hi * 2.0).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc("time per disk, µs (this machine)")
        .y_desc("95 % one-step error vs converged, mm")
        .draw()?;
    for (method, colour) in [("envelope", PALETTE[0]), ("rapier", PALETTE[1])] {
        let series: Vec<((f64, f64), &SweepPoint)> = xy
            .iter()
            .zip(points)
            .filter(|(_, p)| p.method == method)
            .map(|(&q, p)| (q, p))
            .collect();
        if series.is_empty() {
            continue;
        }
        chart
            .draw_series(LineSeries::new(
                series.iter().map(|s| s.0),
                colour.stroke_width(2),
            ))?
            .label(method)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
            });
        chart.draw_series(series.iter().map(|s| Circle::new(s.0, 4, colour.filled())))?;
        chart.draw_series(
            series
                .iter()
                .filter(|s| s.1.knee)
                .map(|s| Circle::new(s.0, 10, colour.stroke_width(2))),
        )?;
        // Labels alternate above and below their points, so neighbours do not overprint.
        chart.draw_series(series.iter().enumerate().map(|(i, s)| {
            let dy = if i % 2 == 0 { -16 } else { 4 };
            EmptyElement::at(s.0)
                + Text::new(
                    s.1.setting.clone(),
                    (8, dy),
                    ("sans-serif", 12).into_font().color(&colour),
                )
        }))?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}

/// Interior and whole-box void ratio against box width, with ±1 sd bars (report part 6).
pub fn boundary_svg(study: &BoundaryStudy) -> String {
    let mut svg = String::new();
    draw_boundary(&mut svg, study).expect(SVG_INFALLIBLE);
    svg
}

fn draw_boundary(
    svg: &mut String,
    study: &BoundaryStudy,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, (720, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let values = study.rows.iter().flat_map(|r| {
        [
            r.interior.mean - r.interior.sd,
            r.interior.mean + r.interior.sd,
            r.whole_box.mean - r.whole_box.sd,
            r.whole_box.mean + r.whole_box.sd,
        ]
    });
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    // The widths double from one to the next: equal steps on the axis, labelled with the width.
    let mut widths: Vec<f64> = study.rows.iter().map(|r| r.width).collect();
    widths.sort_by(f64::total_cmp);
    widths.dedup();
    let at = |width: f64| widths.iter().position(|&w| w == width).unwrap_or(0) as f64;
    let label = |x: &f64| {
        let i = x.round();
        match widths.get(i as usize) {
            Some(w) if (x - i).abs() < 1e-6 && i >= 0.0 => format!("{w:.0}"),
            _ => String::new(),
        }
    };
    let pad = ((hi - lo) * 0.1).max(0.01);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Boundary effect, grading {}",
                study.grading.split(' ').next().unwrap_or("")
            ),
            ("sans-serif", 18),
        )
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..widths.len() as f64 - 0.5, lo - pad..hi + pad)?;
    chart
        .configure_mesh()
        .x_labels(widths.len())
        .x_label_formatter(&label)
        .x_desc("box width B, mm")
        .y_desc("void ratio e (mean ± sd)")
        .draw()?;
    let strategies: Vec<StrategyName> =
        study
            .rows
            .iter()
            .map(|r| r.strategy)
            .fold(Vec::new(), |mut v, s| {
                if !v.contains(&s) {
                    v.push(s);
                }
                v
            });
    for (k, &strategy) in strategies.iter().enumerate() {
        // A small sideways shift per strategy keeps their error bars apart.
        let shift = 0.06 * (k as f64 - (strategies.len() as f64 - 1.0) / 2.0);
        let colour = strategy_colour(strategy);
        let rows: Vec<_> = study
            .rows
            .iter()
            .filter(|r| r.strategy == strategy)
            .collect();
        for (what, pick, dashed) in [
            (
                "interior",
                (|r: &crate::compare::boundary::BoundaryRow| r.interior) as fn(&_) -> _,
                false,
            ),
            (
                "whole box",
                |r: &crate::compare::boundary::BoundaryRow| r.whole_box,
                true,
            ),
        ] {
            let style = if dashed {
                colour.mix(0.5).stroke_width(2)
            } else {
                colour.stroke_width(2)
            };
            chart
                .draw_series(LineSeries::new(
                    rows.iter().map(|r| (at(r.width) + shift, pick(r).mean)),
                    style,
                ))?
                .label(if dashed {
                    format!("{} {what}", strategy.label())
                } else {
                    format!(
                        "{} {what} (less {} mm at each wall)",
                        strategy.label(),
                        study.wall_band
                    )
                })
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
            chart.draw_series(rows.iter().map(|r| {
                let s = pick(r);
                ErrorBar::new_vertical(
                    at(r.width) + shift,
                    s.mean - s.sd,
                    s.mean,
                    s.mean + s.sd,
                    style,
                    8,
                )
            }))?;
        }
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}
