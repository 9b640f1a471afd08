//! The grading plot: percent finer by mass against diameter on a log axis, target and result, like
//! Konishi (1971) Fig. 15 and the usual geotechnical grading curve.

use plotters::prelude::*;

use super::{draw_legend, PALETTE, SVG_INFALLIBLE};
use crate::analysis::GradingComparison;

/// One result curve and its legend entry; the target curve is taken from the first series that
/// records one.
#[derive(Clone, Copy, Debug)]
pub struct GradingSeries<'a> {
    /// Legend text, e.g. `result (envelope, 34 particles)`.
    pub label: &'a str,
    /// The result's grading next to the target's.
    pub grading: &'a GradingComparison,
    /// Its colour (default: the palette's, by position).
    pub colour: Option<RGBColor>,
}

/// How to draw a grading plot.
#[derive(Clone, Debug)]
pub struct GradingPlotOptions {
    /// Caption (default `Grading by mass`).
    pub title: String,
    /// Figure size, px (default 720 × 480).
    pub width: u32,
    /// Figure height, px (default 480).
    pub height: u32,
    /// A line under the caption, e.g. why the result departs from the target (default none).
    pub note: Option<String>,
}

impl Default for GradingPlotOptions {
    fn default() -> Self {
        GradingPlotOptions {
            title: "Grading by mass".to_string(),
            width: 720,
            height: 480,
            note: None,
        }
    }
}

/// The grading plot of `series` as an SVG document.
pub fn grading_plot_svg(series: &[GradingSeries<'_>], options: &GradingPlotOptions) -> String {
    let mut svg = String::new();
    draw_grading(&mut svg, series, options).expect(SVG_INFALLIBLE);
    svg
}

/// A log range with some room around every diameter (a 20–50 mm grading gets 14–70 mm), so the
/// curve fills the plot; the axis stays logarithmic as geotechnical practice has it.
fn diameter_range(series: &[GradingSeries<'_>]) -> (f64, f64) {
    let diameters = series
        .iter()
        .flat_map(|s| s.grading.points.iter().map(|p| p.diameter_mm));
    let (lo, hi) = diameters.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    });
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0) {
        return (1.0, 100.0);
    }
    (lo / 1.4, hi * 1.4)
}

/// 1, 2, …, 9 × 10^k inside [lo, hi]: the ticks of a log grading chart (plotters finds none in
/// a range narrower than a decade).
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut ticks = Vec::new();
    let mut decade = 10f64.powf(lo.log10().floor());
    while decade <= hi {
        ticks.extend(
            (1..10)
                .map(|m| m as f64 * decade)
                .filter(|&t| t >= lo && t <= hi),
        );
        decade *= 10.0;
    }
    ticks
}

/// Line width and marker of the i-th result series: each narrower than the one before and with
/// its own marker, so that identical curves (the same draws packed by several strategies) stay
/// visible as nested stripes instead of hiding one another.
fn series_style(i: usize) -> (u32, usize) {
    (7u32.saturating_sub(2 * i as u32).max(1), i % 4)
}

/// The factor the i-th of n result series' diameters are drawn at: the same draws packed by
/// several strategies give nearly the same grading, and curves drawn on one another hide all but
/// the top one; set off by 2 % apart (on the log axis, about 10 px), each stays visible.
fn dodge(i: usize, n: usize) -> f64 {
    1.0 + 0.02 * (i as f64 - (n as f64 - 1.0) / 2.0)
}

/// The outline of marker `shape` (circle, square, triangle, diamond) of half-size `s` px around
/// (dx, 0), as a polygon, so that every marker is one element type.
fn marker_points(shape: usize, s: i32, dx: i32) -> Vec<(i32, i32)> {
    let points = match shape {
        0 => (0..16)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 16.0;
                (
                    (s as f64 * a.cos()).round() as i32,
                    (s as f64 * a.sin()).round() as i32,
                )
            })
            .collect(),
        1 => vec![(-s, -s), (s, -s), (s, s), (-s, s)],
        2 => vec![(0, -s - 1), (s + 1, s), (-s - 1, s)],
        _ => vec![(0, -s - 2), (s + 2, 0), (0, s + 2), (-s - 2, 0)],
    };
    points.into_iter().map(|(x, y)| (x + dx, y)).collect()
}

fn draw_grading(
    svg: &mut String,
    series: &[GradingSeries<'_>],
    options: &GradingPlotOptions,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, (options.width, options.height)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = match &options.note {
        Some(note) => {
            let (plot, foot) = root.split_vertically(options.height - 34);
            foot.draw(&Text::new(
                note.clone(),
                (16, 8),
                ("sans-serif", super::TEXT_SIZE)
                    .into_font()
                    .color(&RGBColor(70, 70, 70)),
            ))?;
            plot
        }
        None => root,
    };
    let (lo, hi) = diameter_range(series);
    let mut chart = ChartBuilder::on(&root)
        .caption(options.title.as_str(), ("sans-serif", 18))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (lo..hi).log_scale().with_key_points(log_ticks(lo, hi)),
            0.0..100.0,
        )?;
    chart
        .configure_mesh()
        .x_desc(if series.len() > 1 {
            "diameter d (mm, log scale; the results set off up to ±3 % sideways, so none hides another)"
        } else {
            "diameter d (mm, log scale)"
        })
        .y_desc("percent finer by mass (%)")
        .x_label_formatter(&|d| format!("{d}"))
        .y_label_formatter(&|p| format!("{p:.0}"))
        .y_labels(11)
        .max_light_lines(1)
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(200, 200, 200))
        .axis_desc_style(("sans-serif", 15))
        .label_style(("sans-serif", super::TEXT_SIZE))
        .draw()?;

    for (i, s) in series.iter().enumerate() {
        let colour = s.colour.unwrap_or(PALETTE[i % PALETTE.len()]);
        let (width, shape) = series_style(i);
        let points: Vec<(f64, f64)> = s
            .grading
            .points
            .iter()
            .filter(|p| p.count > 0 || p.result_percent_finer > 0.0)
            .map(|p| {
                (
                    p.diameter_mm * dodge(i, series.len()),
                    p.result_percent_finer,
                )
            })
            .collect();
        let line = colour.stroke_width(width);
        let size = 3 + width as i32 / 2;
        chart
            .draw_series(LineSeries::new(points.clone(), line))?
            .label(s.label)
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (24, 0)], line)
                    + Polygon::new(marker_points(shape, size, 12), colour.filled())
            });
        chart.draw_series(points.iter().map(|&p| {
            EmptyElement::at(p) + Polygon::new(marker_points(shape, size, 0), colour.filled())
        }))?;
    }
    // The target last, on top: dashed black with open squares, in the legend as drawn.
    let target = series.iter().find_map(|s| {
        let label = s.grading.target.as_deref()?;
        let points: Vec<(f64, f64)> = s
            .grading
            .points
            .iter()
            .filter_map(|p| Some((p.diameter_mm, p.target_percent_finer?)))
            .collect();
        Some((label, points))
    });
    if let Some((label, points)) = target {
        let style = BLACK.stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(points.clone(), 8, 5, style))?
            .label(format!("target: {label}"))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (7, 0)], style)
                    + PathElement::new(vec![(12, 0), (19, 0)], style)
                    + Rectangle::new([(8, -4), (16, 4)], WHITE.filled())
                    + Rectangle::new([(8, -4), (16, 4)], style)
            });
        chart.draw_series(
            points
                .iter()
                .map(|&p| EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], WHITE.filled())),
        )?;
        chart.draw_series(points.iter().map(|&p| {
            EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], BLACK.stroke_width(2))
        }))?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present()?;
    Ok(())
}
