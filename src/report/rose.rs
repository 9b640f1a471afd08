//! The polar rose diagram of contact-plane angles, like Konishi (1971) Figs. 17–19.
//!
//! Each 15° bin is a wedge whose radius is the bin's share of the particle–particle contacts (or
//! its count). A contact plane at θ is the same plane as at θ + 180°, so every wedge is drawn
//! twice, point-symmetric about the centre, and the figure reads like the paper's. The spokes are
//! labelled with the folded plane angle (0° horizontal, 90° vertical). Several histograms (e.g.
//! one per strategy) are drawn as small multiples, one rose per series side by side on the same
//! radial scale, each in its palette colour: overlaid translucent roses mix into colours no
//! legend swatch matches once there are more than two.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{PALETTE, SVG_INFALLIBLE, TEXT_SIZE};
use crate::analysis::{fold_axial_deg, AngleHistogram, BIN_WIDTH_DEG};

/// One histogram of a rose diagram and its legend entry.
#[derive(Clone, Copy, Debug)]
pub struct RoseSeries<'a> {
    /// Legend text, e.g. `envelope, 52 contacts`.
    pub label: &'a str,
    /// The contact-plane angles to draw.
    pub histogram: &'a AngleHistogram,
    /// Its colour (default: the palette's, by position).
    pub colour: Option<RGBColor>,
}

/// How to draw a rose diagram.
#[derive(Clone, Debug)]
pub struct RoseOptions {
    /// Caption above the roses (default `Contact plane angles`).
    pub title: String,
    /// Width of each series' square panel, px (default 440).
    pub size: u32,
    /// Panels per row (default 2: four series make a 2 × 2 figure 880 px wide, which a page shows
    /// at about its own size, so that its 12–15 px text stays readable).
    pub columns: usize,
    /// Radius as percent of each series' contacts (default true, which makes series with
    /// different numbers of contacts comparable); false: raw counts.
    pub relative: bool,
}

impl Default for RoseOptions {
    fn default() -> Self {
        RoseOptions {
            title: "Contact plane angles".to_string(),
            size: 440,
            columns: 2,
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

/// The outline of a whole rose: for each bin, in angle order round the circle, its arc at the
/// bin's radius, joined to the next bin's by a radial step. One closed path per series leaves
/// no seams between wedges.
fn rose_outline(bars: &[(f64, f64)]) -> Vec<(f64, f64)> {
    // Arc resolution: 1° segments read as a smooth arc at any figure size.
    const STEPS: usize = 15;
    let mut bins: Vec<(f64, f64)> = bars
        .iter()
        .flat_map(|&(c, v)| [(c, v), (c + 180.0, v)])
        .collect();
    bins.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut points = Vec::new();
    for &(center, r) in &bins {
        let start = center - 0.5 * BIN_WIDTH_DEG;
        points
            .extend((0..=STEPS).map(|i| polar(r, start + BIN_WIDTH_DEG * i as f64 / STEPS as f64)));
    }
    if let Some(&first) = points.first() {
        points.push(first);
    }
    points
}

/// Plotters' draw results are string-backend errors that cannot happen ([`SVG_INFALLIBLE`]).
type Drawn = Result<(), Box<dyn std::error::Error>>;

fn draw_rose(svg: &mut String, series: &[RoseSeries<'_>], options: &RoseOptions) -> Drawn {
    let size = options.size;
    let panels = series.len().max(1);
    let columns = options.columns.clamp(1, panels);
    let rows = panels.div_ceil(columns);
    let width = size * columns as u32;
    let what = if options.relative {
        "radius: % of each series' particle–particle contacts per 15° bin; θ and θ + 180° are one plane; 0° horizontal, 90° vertical"
    } else {
        "radius: particle–particle contacts per 15° bin; θ and θ + 180° are one plane; 0° horizontal, 90° vertical"
    };
    // About 7 px a character at [`TEXT_SIZE`].
    let lines = super::wrap(what, (width as usize).saturating_sub(20) / 7);
    let head_height = 44 + 18 * lines.len() as u32;
    let root =
        SVGBackend::with_string(svg, (width, head_height + size * rows as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let (head, body) = root.split_vertically(head_height);
    let centred = |x: i32, y: i32, text: &str, font: FontDesc<'_>| -> Drawn {
        head.draw(&Text::new(
            text.to_string(),
            (x, y),
            font.color(&BLACK).pos(Pos::new(HPos::Center, VPos::Center)),
        ))?;
        Ok(())
    };
    let width = width as i32;
    centred(
        width / 2,
        22,
        &options.title,
        ("sans-serif", 20).into_font(),
    )?;
    for (i, line) in lines.iter().enumerate() {
        centred(
            width / 2,
            50 + 18 * i as i32,
            line,
            ("sans-serif", TEXT_SIZE).into_font(),
        )?;
    }

    let values: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| bar_values(s.histogram, options.relative))
        .collect();
    let max = values.iter().flatten().map(|&(_, v)| v).fold(0.0, f64::max);
    let step = ring_step(if max > 0.0 { max } else { 10.0 });
    let outer = (max / step).ceil().max(1.0) * step;
    let unit = if options.relative { "%" } else { "" };
    let areas = body.split_evenly((rows, columns));
    for (i, area) in areas.iter().enumerate() {
        let Some(s) = series.get(i) else {
            continue;
        };
        let colour = s.colour.unwrap_or(PALETTE[i % PALETTE.len()]);
        draw_one_rose(area, s.label, &values[i], colour, outer, step, unit)?;
    }
    root.present()?;
    Ok(())
}

/// One series' rose in its panel: caption with a colour swatch, rings, spokes, the rose, ring
/// values on white so that they read over the wedges.
fn draw_one_rose(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    label: &str,
    bars: &[(f64, f64)],
    colour: RGBColor,
    outer: f64,
    step: f64,
    unit: &str,
) -> Drawn {
    let (w, _) = area.dim_in_pixel();
    let (caption, plot) = area.split_vertically(30);
    let text_width = (label.chars().count() as i32) * 8;
    let left = (w as i32 - text_width - 22) / 2;
    caption.draw(&Rectangle::new(
        [(left, 8), (left + 14, 22)],
        colour.mix(0.8).filled(),
    ))?;
    caption.draw(&Rectangle::new(
        [(left, 8), (left + 14, 22)],
        colour.stroke_width(1),
    ))?;
    caption.draw(&Text::new(
        label.to_string(),
        (left + 22, 15),
        ("sans-serif", 16)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center)),
    ))?;
    // Room around the outer ring for the spoke labels.
    let extent = outer * 1.24;
    let mut chart = ChartBuilder::on(&plot)
        .margin(8)
        .build_cartesian_2d(-extent..extent, -extent..extent)?;
    let grid = RGBColor(200, 200, 200);
    let rings = (outer / step).round() as usize;
    let circle = |r: f64| -> Vec<(f64, f64)> { (0..=360).map(|k| polar(r, k as f64)).collect() };
    // The rose first, the grid over it (thin and light), so that rings stay readable inside it.
    let outline = rose_outline(bars);
    if bars.iter().any(|&(_, v)| v > 0.0) {
        chart.draw_series(std::iter::once(Polygon::new(
            outline.clone(),
            colour.mix(0.75).filled(),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            outline,
            colour.stroke_width(2),
        )))?;
    }
    for i in 1..=rings {
        let style = if i == rings {
            RGBColor(110, 110, 110).stroke_width(1)
        } else {
            grid.mix(0.9).stroke_width(1)
        };
        chart.draw_series(std::iter::once(PathElement::new(
            circle(step * i as f64),
            style,
        )))?;
    }
    let label_font = ("sans-serif", 16).into_font().color(&RGBColor(50, 50, 50));
    for k in 0..12 {
        let angle = 30.0 * k as f64;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), polar(outer, angle)],
            grid.mix(0.9).stroke_width(1),
        )))?;
        let text = format!("{}°", fold_axial_deg(angle).round() as i64);
        chart.draw_series(std::iter::once(Text::new(
            text,
            polar(outer * 1.13, angle),
            label_font.clone().pos(Pos::new(HPos::Center, VPos::Center)),
        )))?;
    }
    // Ring values along the 90° spoke, each on a white box.
    for i in 1..=rings {
        let r = step * i as f64;
        let text = format!("{}{unit}", trim_number(r));
        let half = 4 * text.chars().count() as i32 + 4;
        chart.draw_series(std::iter::once(
            EmptyElement::at((0.0, r))
                + Rectangle::new([(-half, -9), (half, 8)], WHITE.mix(0.85).filled())
                + Text::new(
                    text,
                    (0, -1),
                    ("sans-serif", TEXT_SIZE)
                        .into_font()
                        .color(&RGBColor(40, 40, 40))
                        .pos(Pos::new(HPos::Center, VPos::Center)),
                ),
        ))?;
    }
    Ok(())
}

/// `10` rather than `10.0`, `2.5` as is.
fn trim_number(v: f64) -> String {
    let s = format!("{v:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}
