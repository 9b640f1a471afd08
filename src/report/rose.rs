//! The polar rose diagram of contact-plane angles, like Konishi (1971) Figs. 17–19.
//!
//! Each 15° bin is a wedge whose radius is the bin's share of the particle–particle contacts (or
//! its count). A contact plane at θ is the same plane as at θ + 180°, so every wedge is drawn
//! twice, point-symmetric about the centre, and the figure reads like the paper's. The spokes are
//! labelled with the folded plane angle (0° horizontal, 90° vertical). Several histograms can be
//! overlaid (e.g. the envelope against rapier): the first filled, the others outlined on top.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{draw_legend, PALETTE, SVG_INFALLIBLE};
use crate::analysis::{fold_axial_deg, AngleHistogram, BIN_WIDTH_DEG};

/// One histogram of a rose diagram and its legend entry.
#[derive(Clone, Copy, Debug)]
pub struct RoseSeries<'a> {
    /// Legend text, e.g. `envelope, 52 contacts`.
    pub label: &'a str,
    pub histogram: &'a AngleHistogram,
}

/// How to draw a rose diagram.
#[derive(Clone, Debug)]
pub struct RoseOptions {
    /// Caption above the rose (default `Contact plane angles`).
    pub title: String,
    /// Width of the square figure, px (default 640).
    pub size: u32,
    /// Radius as percent of each series' contacts (default true, which makes series with
    /// different numbers of contacts comparable); false: raw counts.
    pub relative: bool,
}

impl Default for RoseOptions {
    fn default() -> Self {
        RoseOptions {
            title: "Contact plane angles".to_string(),
            size: 640,
            relative: true,
        }
    }
}

/// The rose diagram of `series` as an SVG document.
pub fn rose_svg(series: &[RoseSeries<'_>], options: &RoseOptions) -> String {
    let mut svg = String::new();
    draw_rose(&mut svg, series, options).expect(SVG_INFALLIBLE);
    svg
}

/// The bar lengths of one series: percent of its total, or counts.
fn bar_values(histogram: &AngleHistogram, relative: bool) -> Vec<(f64, f64)> {
    let total = histogram.total();
    histogram
        .bins
        .iter()
        .map(|b| {
            let v = if relative && total > 0 {
                100.0 * b.count as f64 / total as f64
            } else if relative {
                0.0
            } else {
                b.count as f64
            };
            (b.center_deg, v)
        })
        .collect()
}

/// A ring spacing of 1, 2 or 5 × 10^k giving 3 to 5 rings up to `max`.
fn ring_step(max: f64) -> f64 {
    let raw = (max / 5.0).max(1e-9);
    let magnitude = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * magnitude)
}

fn polar(r: f64, angle_deg: f64) -> (f64, f64) {
    let a = angle_deg.to_radians();
    (r * a.cos(), r * a.sin())
}

/// The wedge of a bin centred on `center_deg` with radius `r`, as a closed outline.
fn wedge(center_deg: f64, r: f64) -> Vec<(f64, f64)> {
    const STEPS: usize = 15;
    let start = center_deg - 0.5 * BIN_WIDTH_DEG;
    let mut points = vec![(0.0, 0.0)];
    points.extend((0..=STEPS).map(|i| polar(r, start + BIN_WIDTH_DEG * i as f64 / STEPS as f64)));
    points.push((0.0, 0.0));
    points
}

fn draw_rose(
    svg: &mut String,
    series: &[RoseSeries<'_>],
    options: &RoseOptions,
) -> Result<(), Box<dyn std::error::Error>> {
    let size = options.size;
    let root = SVGBackend::with_string(svg, (size, size + 40)).into_drawing_area();
    root.fill(&WHITE)?;
    let (head, body) = root.split_vertically(48);
    head.draw(&Text::new(
        options.title.as_str(),
        (size as i32 / 2, 26),
        ("sans-serif", 20)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;

    let values: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| bar_values(s.histogram, options.relative))
        .collect();
    let max = values.iter().flatten().map(|&(_, v)| v).fold(0.0, f64::max);
    let step = ring_step(if max > 0.0 { max } else { 10.0 });
    let outer = (max / step).ceil().max(1.0) * step;
    // Room around the outer ring for the spoke labels.
    let extent = outer * 1.22;
    let mut chart = ChartBuilder::on(&body)
        .margin(16)
        .build_cartesian_2d(-extent..extent, -extent..extent)?;

    let grid = RGBColor(190, 190, 190);
    let label_font = ("sans-serif", 14).into_font().color(&RGBColor(60, 60, 60));
    let rings = (outer / step).round() as usize;
    for i in 1..=rings {
        let r = step * i as f64;
        let circle: Vec<(f64, f64)> = (0..=180).map(|k| polar(r, 2.0 * k as f64)).collect();
        let style = if i == rings {
            RGBColor(120, 120, 120).stroke_width(1)
        } else {
            grid.stroke_width(1)
        };
        chart.draw_series(std::iter::once(PathElement::new(circle, style)))?;
    }
    for k in 0..12 {
        let angle = 30.0 * k as f64;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), polar(outer, angle)],
            grid.stroke_width(1),
        )))?;
        let label = format!("{}°", fold_axial_deg(angle).round() as i64);
        chart.draw_series(std::iter::once(Text::new(
            label,
            polar(outer * 1.1, angle),
            label_font.pos(Pos::new(HPos::Center, VPos::Center)),
        )))?;
    }

    for (i, (s, bars)) in series.iter().zip(&values).enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let (fill, line) = if i == 0 {
            (colour.mix(0.55).filled(), BLACK.stroke_width(1))
        } else {
            (colour.mix(0.12).filled(), colour.stroke_width(2))
        };
        for &(center, v) in bars.iter().filter(|(_, v)| *v > 0.0) {
            for c in [center, center + 180.0] {
                chart.draw_series(std::iter::once(Polygon::new(wedge(c, v), fill)))?;
                chart.draw_series(std::iter::once(PathElement::new(wedge(c, v), line)))?;
            }
        }
        // An empty series still gets its legend entry.
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
            .label(s.label)
            .legend(move |(x, y)| {
                let corners = [(x, y - 6), (x + 16, y + 6)];
                EmptyElement::at((0, 0))
                    + Rectangle::new(corners, fill)
                    + Rectangle::new(corners, line)
            });
    }
    // Ring values along the 97.5° direction, between the 90° spoke and the first bar edge.
    let unit = if options.relative { "%" } else { "" };
    for i in 1..=rings {
        let r = step * i as f64;
        chart.draw_series(std::iter::once(Text::new(
            format!("{}{unit}", trim_number(r)),
            polar(r, 97.5),
            ("sans-serif", 12)
                .into_font()
                .color(&RGBColor(90, 90, 90))
                .pos(Pos::new(HPos::Right, VPos::Bottom)),
        )))?;
    }
    if !series.is_empty() {
        draw_legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    }
    let what = if options.relative {
        "radius: % of particle–particle contacts per 15° bin; θ and θ + 180° are one plane"
    } else {
        "radius: particle–particle contacts per 15° bin; θ and θ + 180° are one plane"
    };
    body.draw(&Text::new(
        what,
        (16, 16),
        ("sans-serif", 13).into_font().color(&RGBColor(90, 90, 90)),
    ))?;
    root.present()?;
    Ok(())
}

/// `10` rather than `10.0`, `2.5` as is.
fn trim_number(v: f64) -> String {
    let s = format!("{v:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}
