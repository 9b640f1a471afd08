//! The comparison report's figures, one function per figure; each returns an SVG document.
//!
//! Packings are drawn by [`crate::render`] (circles in the packing's own millimetres); charts by
//! plotters, sharing the palette of the analysis figures so a strategy keeps one colour.

use plotters::prelude::*;

use super::{counted, draw_legend, PALETTE, PALETTE_HEX, SVG_INFALLIBLE, TEXT_SIZE};
use crate::compare::agreement::ReplayedDisk;
use crate::compare::boundary::BoundaryStudy;
use crate::compare::sweep::SweepPoint;
use crate::compare::ComparisonReport;
use crate::deposition::{Method, StrategyKind};
use crate::packing::Packing;
use crate::render::{
    diameters_present, legend_panel, packing_panel, panels_svg, particle_count, scale_bar_mm,
    LegendItem, RenderOptions, LID_LEGEND, LID_RING,
};

/// The palette index of a strategy, the same in every figure.
fn strategy_index(s: StrategyKind) -> usize {
    s.index() % PALETTE.len()
}

/// The colour of a strategy, the same in every figure.
pub(crate) fn strategy_colour(s: StrategyKind) -> RGBColor {
    PALETTE[strategy_index(s)]
}

/// Pixels per mm of the side-by-side packings, at most: a wide box gets fewer
/// ([`page_scale`]).
const PACKING_SCALE: f64 = 2.0;
/// Pixels per mm of the gallery, at most.
const GALLERY_SCALE: f64 = 1.6;
/// Packing panels per row.
const PANELS_PER_ROW: usize = 2;
/// The width a figure is drawn for, px: about what a rendered page shows it at, so that its
/// 13–14 px text reads at 12 px or more.
pub(crate) const PAGE_WIDTH: f64 = 900.0;

/// A panel's title broken into lines that fit a panel of a box `width` mm at `scale` px per mm
/// (14 px text, about 8 px a character).
fn panel_title(title: &str, width: f64, scale: f64) -> String {
    let chars = ((width * scale + 20.0) / 8.0) as usize;
    title
        .lines()
        .flat_map(|line| super::wrap(line, chars))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Pixels per mm that fit [`PANELS_PER_ROW`] panels of a box `width` mm wide (with their 20 px
/// margins) in [`PAGE_WIDTH`], at most `most`.
fn page_scale(width: f64, most: f64) -> f64 {
    ((PAGE_WIDTH / PANELS_PER_ROW as f64 - 40.0) / width).min(most)
}

/// The same draws packed by each strategy, side by side (the paper's Figs. 5–13), with a legend
/// panel: scale bar, the shading of each diameter, the contact lines and the H line. Every
/// panel shades one diameter alike and names the contact tolerance it draws.
pub(crate) fn side_by_side_svg(panels: &[(String, &Packing)]) -> String {
    let packings: Vec<&Packing> = panels.iter().map(|p| p.1).collect();
    let (diameters, size_range) = diameters_present(&packings);
    let box_width = packings.first().map_or(250.0, |p| p.box_spec.width);
    let scale = page_scale(box_width, PACKING_SCALE);
    // The lid count of part 1b and `render`: against the disks before each disk, which holds
    // only where those stayed put (not in a moving pile).
    let lids: Vec<_> = packings
        .iter()
        .map(|p| {
            (!p.pile_moved()).then(|| {
                crate::validate::unsupported_disks(p, crate::analysis::default_contact_tolerance(p))
            })
        })
        .collect();
    let any_lid = lids.iter().flatten().any(|l| !l.is_empty());
    let mut drawn: Vec<_> = panels
        .iter()
        .zip(&lids)
        .map(|((title, packing), lids)| {
            let tolerance = crate::analysis::default_contact_tolerance(packing);
            let lid_text = match lids {
                Some(l) => counted(l.len(), "lid disk", "lid disks"),
                None => "no lid count: the pile moved".into(),
            };
            packing_panel(
                packing,
                &RenderOptions {
                    contacts: true,
                    scale,
                    title: Some(panel_title(
                        &format!(
                            "{title} ({}; {lid_text})\ncontacts: gap below {} mm",
                            particle_count(packing.particles.len()),
                            crate::error::num(tolerance)
                        ),
                        box_width,
                        scale,
                    )),
                    size_range: Some(size_range),
                    outlines: lids
                        .iter()
                        .flatten()
                        .map(|u| (packing.particles[u.particle].disk(), LID_RING))
                        .collect(),
                    ..RenderOptions::default()
                },
            )
        })
        .collect();
    let width = drawn.first().map_or(400.0, |p| p.width);
    let mut key = vec![
        LegendItem::ScaleBar(scale_bar_mm(box_width)),
        LegendItem::Sizes(diameters, size_range),
        LegendItem::Line(
            "#036",
            "",
            "contact: centre to centre (or to the wall)".into(),
        ),
        LegendItem::Line(
            "#c03",
            "6 4",
            "H, the box height; the walls reach H + ΔH".into(),
        ),
    ];
    if any_lid {
        key.push(LegendItem::Ring(LID_RING, LID_LEGEND.into()));
    }
    drawn.push(legend_panel(&key, width, scale));
    panels_svg(&drawn, PANELS_PER_ROW)
}

/// The worst errors against rolling: each rolling pile with the disk's drop point, the
/// method's rest outlined in the method's colour, the rolling rest in rolling's, and a legend.
pub(crate) fn gallery_svg(worst: &[(String, &Packing, &ReplayedDisk)]) -> String {
    let packings: Vec<&Packing> = worst.iter().map(|w| w.1).collect();
    let (diameters, size_range) = diameters_present(&packings);
    let box_width = packings.first().map_or(250.0, |p| p.box_spec.width);
    let scale = page_scale(box_width, GALLERY_SCALE);
    let mut drawn: Vec<_> = worst
        .iter()
        .map(|(title, packing, d)| {
            let mut pile = (*packing).clone();
            let drop_x = pile.particles.get(d.particle).map(|p| p.drop_x);
            pile.particles.truncate(d.particle);
            packing_panel(
                &pile,
                &RenderOptions {
                    scale,
                    title: Some(panel_title(title, box_width, scale)),
                    outlines: vec![
                        (d.rest, PALETTE_HEX[strategy_index(d.method)]),
                        (
                            d.reference,
                            PALETTE_HEX[strategy_index(StrategyKind::Rolling)],
                        ),
                    ],
                    drop_points: drop_x.into_iter().collect(),
                    size_range: Some(size_range),
                    ..RenderOptions::default()
                },
            )
        })
        .collect();
    let width = drawn.first().map_or(400.0, |p| p.width);
    drawn.push(legend_panel(
        &[
            LegendItem::Ring(
                PALETTE_HEX[strategy_index(StrategyKind::Envelope)],
                "the envelope's rest of the disk (envelope panels)".into(),
            ),
            LegendItem::Ring(
                PALETTE_HEX[strategy_index(StrategyKind::RapierFixed)],
                "rapier's rest of the disk (rapier-fixed panels)".into(),
            ),
            LegendItem::Ring(
                PALETTE_HEX[strategy_index(StrategyKind::Rolling)],
                "the exact rolling rest of the same disk".into(),
            ),
            LegendItem::DropPoint("its drop point (dotted: straight below it)".into()),
            LegendItem::ScaleBar(scale_bar_mm(box_width)),
            LegendItem::Sizes(diameters, size_range),
            LegendItem::Line("#c03", "6 4", "H, the box height".into()),
        ],
        width,
        scale,
    ));
    panels_svg(&drawn, PANELS_PER_ROW)
}

/// Void ratio per seed, one panel per grading, one series per strategy (the paper's Fig. 16).
pub(crate) fn void_ratio_per_seed_svg(report: &ComparisonReport) -> String {
    let mut svg = String::new();
    draw_void_ratio(&mut svg, report).expect(SVG_INFALLIBLE);
    svg
}

fn draw_void_ratio(
    svg: &mut String,
    report: &ComparisonReport,
) -> Result<(), Box<dyn std::error::Error>> {
    let gradings = report.grading_names();
    // Two panels a row: a page's width.
    let columns = gradings.len().clamp(1, 2);
    let rows = gradings.len().max(1).div_ceil(columns);
    let root =
        SVGBackend::with_string(svg, (440 * columns as u32, 400 * rows as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let (lo, hi) = report
        .runs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(r.void_ratio), hi.max(r.void_ratio))
        });
    let pad = ((hi - lo) * 0.1).max(0.01);
    let [first, last] = report.scenario.seeds;
    for (area, g) in root.split_evenly((rows, columns)).iter().zip(&gradings) {
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("Void ratio per seed, grading {g}"),
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            // Room above the data for the legend: a row per strategy, about 2 pads each.
            .build_cartesian_2d(
                first as f64 - 0.5..last as f64 + 0.5,
                lo - pad..hi + (2.0 * report.scenario.strategies.len() as f64).max(4.0) * pad,
            )?;
        chart
            .configure_mesh()
            .label_style(("sans-serif", TEXT_SIZE))
            .axis_desc_style(("sans-serif", TEXT_SIZE))
            // Seeds are whole: a few seeds get ticks at halves, which stay unlabelled.
            .x_label_formatter(&|x| {
                if x.fract() == 0.0 {
                    format!("{x:.0}")
                } else {
                    String::new()
                }
            })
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
            // A strategy run on fewer seeds than the scenario (`strategy_seeds`) says which.
            let label = match (points.first(), points.last()) {
                (Some(a), Some(b)) if points.len() as u64 <= last - first => {
                    if a.0 == b.0 {
                        format!("{} (seed {})", strategy.label(), a.0)
                    } else {
                        format!("{} (seeds {}–{})", strategy.label(), a.0, b.0)
                    }
                }
                _ => strategy.label().to_string(),
            };
            chart
                .draw_series(LineSeries::new(points.clone(), colour.stroke_width(1)))?
                .label(label)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (18, 0)], colour.stroke_width(2))
                        + Circle::new((9, 0), 3, colour.filled())
                });
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    root.present()?;
    Ok(())
}

/// The colour of a sweep's method: the colour of the strategy it measures.
fn method_colour(method: &str, index: usize) -> RGBColor {
    match method.parse::<Method>().ok() {
        Some(method) => strategy_colour(method.kind()),
        None => PALETTE[index % PALETTE.len()],
    }
}

/// The sweep's methods, in the order of their first point.
fn sweep_methods(points: &[SweepPoint]) -> Vec<&str> {
    let mut methods: Vec<&str> = Vec::new();
    for p in points {
        if !methods.contains(&p.method.as_str()) {
            methods.push(&p.method);
        }
    }
    methods
}

/// A log-axis tick: `1`, `10`, `10000` rather than `10000.0`; `0.05` as is; only 1, 2 and 5 ×
/// 10^k are labelled, so that the top of a decade does not run its labels together.
fn log_tick(v: f64) -> String {
    let mantissa = v / 10f64.powf(v.log10().floor());
    if ![1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6) {
        return String::new();
    }
    if v >= 1.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A marked kind of sweep point: legend text, which points, outline shape.
type SweepMark = (&'static str, fn(&SweepPoint) -> bool, u32);

/// A sweep curve to draw: method, colour, and each point at its (x, error) position.
type Curve<'a> = (&'a str, RGBColor, Vec<((f64, f64), &'a SweepPoint)>);

/// Error against the deterministic cost of each setting, log–log, one panel per method with
/// settings to sweep (its cost has its own unit), with the knee, the default, the cheapest
/// setting on target and the target itself marked and in the legend (report part 4). A method of
/// one setting (rolling, at error 0) would be a lone point on an empty panel: it is in the table
/// and on the time chart, where every method shares the axis.
pub(crate) fn speed_accuracy_svg(points: &[SweepPoint]) -> String {
    let methods: Vec<&str> = sweep_methods(points)
        .into_iter()
        .filter(|&m| points.iter().filter(|p| p.method == m).count() > 1)
        .collect();
    let curves: Vec<Curve<'_>> = methods
        .iter()
        .enumerate()
        .map(|(i, &m)| {
            let of: Vec<_> = points
                .iter()
                .filter(|p| p.method == m)
                .map(|p| ((p.cost, p.p95_error), p))
                .collect();
            (m, method_colour(m, i), of)
        })
        .collect();
    let mut svg = String::new();
    {
        // One panel under the other at a page's width, so that the text reads at 12 px or more.
        let root = SVGBackend::with_string(&mut svg, (900, 440 * curves.len().max(1) as u32))
            .into_drawing_area();
        root.fill(&WHITE).expect(SVG_INFALLIBLE);
        for (area, curve) in root
            .split_evenly((curves.len().max(1), 1))
            .iter()
            .zip(&curves)
        {
            draw_sweep_panel(
                area,
                std::slice::from_ref(curve),
                crate::compare::sweep::cost_unit(curve.0),
                &format!("{}: accuracy against cost", curve.0),
            )
            .expect(SVG_INFALLIBLE);
        }
        root.present().expect(SVG_INFALLIBLE);
    }
    svg
}

/// The same points against measured time per disk, every method on one axis: CPU time of the
/// deposition, the least of [`crate::compare::sweep::TIMING_REPEATS`] (machine-dependent).
pub(crate) fn speed_accuracy_timed_svg(
    points: &[SweepPoint],
    seconds_per_disk: &[f64],
    machine: &str,
) -> String {
    let methods = sweep_methods(points);
    let curves: Vec<Curve<'_>> = methods
        .iter()
        .enumerate()
        .map(|(i, &m)| {
            let of: Vec<_> = points
                .iter()
                .zip(seconds_per_disk)
                .filter(|(p, _)| p.method == m)
                .map(|(p, &t)| (((t * 1e6).max(1e-3), p.p95_error), p))
                .collect();
            (m, method_colour(m, i), of)
        })
        .collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 560)).into_drawing_area();
        root.fill(&WHITE).expect(SVG_INFALLIBLE);
        draw_sweep_panel(
            &root,
            &curves,
            &format!(
                "CPU time per disk, µs (deposition only, least of {}; {machine})",
                crate::compare::sweep::TIMING_REPEATS
            ),
            "Error against time per disk, every method on one axis (one-step replays)",
        )
        .expect(SVG_INFALLIBLE);
        root.present().expect(SVG_INFALLIBLE);
    }
    svg
}

fn draw_sweep_panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    curves: &[Curve<'_>],
    x_desc: &str,
    caption: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    use crate::compare::sweep::ERROR_TARGET;
    let floor = 1e-5;
    let all = || curves.iter().flat_map(|c| c.2.iter().map(|q| q.0));
    let (x_lo, x_hi) = all().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.0), hi.max(p.0))
    });
    let (y_lo, y_hi) = all().fold((ERROR_TARGET, ERROR_TARGET), |(lo, hi), p| {
        (lo.min(p.1.max(floor)), hi.max(p.1))
    });
    if !(x_lo.is_finite() && x_hi > 0.0) {
        return Ok(());
    }
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 17))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(84)
        .build_cartesian_2d(
            (x_lo / 2.0..x_hi * 6.0).log_scale(),
            (y_lo / 3.0..y_hi * 8.0).log_scale(),
        )?;
    chart
        .configure_mesh()
        .label_style(("sans-serif", TEXT_SIZE))
        .axis_desc_style(("sans-serif", TEXT_SIZE))
        .x_desc(x_desc)
        .y_desc("95 % one-step distance from the rolling rest, mm")
        .x_label_formatter(&|v| log_tick(*v))
        .y_label_formatter(&|v| log_tick(*v))
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    let (x0, x1) = (x_lo / 2.0, x_hi * 6.0);
    let target = RGBColor(90, 90, 90).stroke_width(1);
    chart
        .draw_series(DashedLineSeries::new(
            [(x0, ERROR_TARGET), (x1, ERROR_TARGET)],
            6,
            4,
            target,
        ))?
        .label(format!("target: 95 % within {ERROR_TARGET} mm"))
        .legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (7, 0)], target)
                + PathElement::new(vec![(11, 0), (18, 0)], target)
        });
    for (method, colour, series) in curves {
        let colour = *colour;
        chart
            .draw_series(LineSeries::new(
                series.iter().map(|s| s.0),
                colour.stroke_width(2),
            ))?
            .label(if *method == Method::Rolling.name() {
                "rolling (the reference: error 0, drawn at the floor)"
            } else {
                method
            })
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (18, 0)], colour.stroke_width(2))
                    + Circle::new((9, 0), 4, colour.filled())
            });
        chart.draw_series(series.iter().map(|s| Circle::new(s.0, 4, colour.filled())))?;
    }
    // Each label where it covers no point, mark, other label, the target line or the legend.
    let mut placer = LabelPlacer::new(
        chart.plotting_area().get_pixel_range(),
        curves
            .iter()
            .flat_map(|c| c.2.iter().map(|s| chart.backend_coord(&s.0))),
    );
    placer.avoid_row(chart.backend_coord(&(x0, ERROR_TARGET)).1);
    let legend_rows = 4 + curves.len();
    let legend_chars = curves
        .iter()
        .map(|c| c.0.len())
        .chain([40])
        .max()
        .unwrap_or(40);
    // The legend's size as plotters draws it at TEXT_SIZE: about 7 px a character beside a
    // 40 px mark column, 20 px a row (measured on the drawn SVG: a larger guess pushed labels
    // needlessly far from their points).
    placer.avoid_corner(
        (7 * legend_chars + 44) as i32,
        (20 * legend_rows + 10) as i32,
    );
    for (_, colour, series) in curves {
        for s in series {
            let at = chart.backend_coord(&s.0);
            let offset = placer.place(at, &s.1.setting);
            chart.draw_series(std::iter::once(
                EmptyElement::at(s.0)
                    + Text::new(
                        s.1.setting.clone(),
                        offset,
                        ("sans-serif", TEXT_SIZE).into_font().color(colour),
                    ),
            ))?;
        }
    }
    let marks: [SweepMark; 3] = [
        ("knee of the curve", |p| p.knee, 0),
        ("default setting", |p| p.default, 1),
        ("cheapest on target", |p| p.cheapest_on_target, 2),
    ];
    for (label, pick, shape) in marks {
        let style = BLACK.stroke_width(2);
        let chosen: Vec<(f64, f64)> = curves
            .iter()
            .flat_map(|c| c.2.iter().filter(|s| pick(s.1)).map(|s| s.0))
            .collect();
        // A legend entry only for a mark the panel draws.
        if chosen.is_empty() {
            continue;
        }
        chart
            .draw_series(
                chosen.iter().map(|&p| {
                    EmptyElement::at(p) + PathElement::new(mark_outline(shape, 0), style)
                }),
            )?
            .label(label)
            .legend(move |(x, y)| {
                EmptyElement::at((x, y)) + PathElement::new(mark_outline(shape, 9), style)
            });
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

/// A pixel box: left, top, right, bottom.
type PixelBox = (i32, i32, i32, i32);

/// Greedy placement of point labels on a chart: each label takes the first of a few offsets
/// around its point whose box stays inside the plot and overlaps nothing placed so far.
struct LabelPlacer {
    plot: PixelBox,
    taken: Vec<PixelBox>,
}

/// Pixel width of a [`TEXT_SIZE`] character, about, and the height of a label.
const LABEL_CHAR: f64 = 7.0;
const LABEL_HEIGHT: i32 = 14;
/// Half the size of the largest point mark (the triangle).
const MARK_RADIUS: i32 = 14;

impl LabelPlacer {
    fn new(
        (xs, ys): (std::ops::Range<i32>, std::ops::Range<i32>),
        points: impl Iterator<Item = (i32, i32)>,
    ) -> Self {
        let r = MARK_RADIUS;
        LabelPlacer {
            plot: (xs.start, ys.start, xs.end, ys.end),
            taken: points.map(|(x, y)| (x - r, y - r, x + r, y + r)).collect(),
        }
    }

    /// Keeps labels off a horizontal line at pixel row `y`.
    fn avoid_row(&mut self, y: i32) {
        self.taken.push((self.plot.0, y - 2, self.plot.2, y + 2));
    }

    /// Keeps labels out of the upper right corner (the legend), `w` × `h` px.
    fn avoid_corner(&mut self, w: i32, h: i32) {
        self.taken
            .push((self.plot.2 - w, self.plot.1, self.plot.2, self.plot.1 + h));
    }

    /// Pixels of box `b` over what is taken; `None` when it leaves the plot.
    fn covered(&self, b: PixelBox) -> Option<i32> {
        let inside =
            b.0 >= self.plot.0 && b.1 >= self.plot.1 && b.2 <= self.plot.2 && b.3 <= self.plot.3;
        inside.then(|| {
            self.taken
                .iter()
                .map(|t| {
                    (b.2.min(t.2) - b.0.max(t.0)).max(0) * (b.3.min(t.3) - b.1.max(t.1)).max(0)
                })
                .sum()
        })
    }

    /// The offset from `at` of the top left of `text`, now taken.
    fn place(&mut self, at: (i32, i32), text: &str) -> (i32, i32) {
        let w = (LABEL_CHAR * text.chars().count() as f64).ceil() as i32;
        let h = LABEL_HEIGHT;
        let r = MARK_RADIUS;
        let candidates = [
            (r + 2, -h / 2),
            (r - 4, -r - h),
            (r - 4, r),
            (-r - 2 - w, -h / 2),
            (-w / 2, -r - h - 2),
            (-w / 2, r + 2),
            (-r + 4 - w, -r - h),
            (-r + 4 - w, r),
            (r + 2, -r - 2 * h),
            (r + 2, r + h),
            (-r - 2 - w, -r - 2 * h),
            (-r - 2 - w, r + h),
        ];
        let overlap = |(dx, dy): (i32, i32)| {
            self.covered((at.0 + dx, at.1 + dy, at.0 + dx + w, at.1 + dy + h))
        };
        // The first clear candidate; in a crowd, the one that covers least.
        let offset = candidates
            .into_iter()
            .find(|&c| overlap(c) == Some(0))
            .or_else(|| {
                candidates
                    .into_iter()
                    .filter_map(|c| overlap(c).map(|o| (o, c)))
                    .min_by_key(|&(o, _)| o)
                    .map(|(_, c)| c)
            })
            .unwrap_or(candidates[0]);
        self.taken.push((
            at.0 + offset.0,
            at.1 + offset.1,
            at.0 + offset.0 + w,
            at.1 + offset.1 + h,
        ));
        offset
    }
}

/// A closed outline around a point, px: a ring (knee), a square (default), a triangle (cheapest
/// on target), centred on (dx, 0).
fn mark_outline(shape: u32, dx: i32) -> Vec<(i32, i32)> {
    let points: Vec<(i32, i32)> = match shape {
        0 => (0..=24)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 24.0;
                (
                    (10.0 * a.cos()).round() as i32,
                    (10.0 * a.sin()).round() as i32,
                )
            })
            .collect(),
        1 => vec![(-7, -7), (7, -7), (7, 7), (-7, 7), (-7, -7)],
        _ => vec![(0, -13), (12, 8), (-12, 8), (0, -13)],
    };
    points.into_iter().map(|(x, y)| (x + dx, y)).collect()
}

/// The boundary study in two panels (report part 6): (a) interior and whole-box void ratio
/// against box width with ±1 sd bars, each strategy's bulk value as a dotted line; (b) the wall
/// effect against the threshold it is judged by (the whole box's seed-to-seed sd), so that
/// "negligible" reads as a point under its line.
pub fn boundary_svg(study: &BoundaryStudy) -> String {
    let mut svg = String::new();
    draw_boundary(&mut svg, study).expect(SVG_INFALLIBLE);
    svg
}

fn draw_boundary(
    svg: &mut String,
    study: &BoundaryStudy,
) -> Result<(), Box<dyn std::error::Error>> {
    use crate::compare::boundary::BoundaryRow;
    // One panel under the other at a page's width.
    let root = SVGBackend::with_string(svg, (900, 1100)).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_vertically(580);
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
    let mut strategies: Vec<StrategyKind> = Vec::new();
    for r in &study.rows {
        if !strategies.contains(&r.strategy) {
            strategies.push(r.strategy);
        }
    }
    let rows_of = |s: StrategyKind| -> Vec<&BoundaryRow> {
        study.rows.iter().filter(|r| r.strategy == s).collect()
    };
    let grading = study.grading.split(' ').next().unwrap_or("");
    let x_range = -0.5..widths.len() as f64 - 0.5;

    // (a) void ratios.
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
    let pad = ((hi - lo) * 0.08).max(0.01);
    let mut chart = ChartBuilder::on(&left)
        .caption(
            format!("(a) Void ratio against box width, grading {grading}"),
            ("sans-serif", 17),
        )
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(60)
        // Room above the data for the legend.
        .build_cartesian_2d(x_range.clone(), lo - pad..hi + 9.0 * pad)?;
    chart
        .configure_mesh()
        .label_style(("sans-serif", TEXT_SIZE))
        .axis_desc_style(("sans-serif", TEXT_SIZE))
        .x_labels(widths.len())
        .x_label_formatter(&label)
        .x_desc("box width B, mm")
        .y_desc("void ratio e (mean ± 1 sd over seeds)")
        .light_line_style(WHITE)
        .draw()?;
    let lanes = 2 * strategies.len();
    for (k, &strategy) in strategies.iter().enumerate() {
        let colour = strategy_colour(strategy);
        let rows = rows_of(strategy);
        for (j, (what, pick, whole)) in [
            (
                format!(
                    "interior (less {} mm at each wall)",
                    crate::error::num(study.wall_band)
                ),
                (|r: &BoundaryRow| r.interior)
                    as fn(&BoundaryRow) -> crate::compare::stats::Summary,
                false,
            ),
            ("whole box".to_string(), |r: &BoundaryRow| r.whole_box, true),
        ]
        .into_iter()
        .enumerate()
        {
            // Every (strategy, window) pair gets its own lane beside the width, so that no two
            // error bars lie on top of each other.
            let lane = (2 * k + j) as f64;
            let shift = 0.09 * (lane - (lanes as f64 - 1.0) / 2.0);
            let style = colour.stroke_width(2);
            let points: Vec<(f64, f64)> = rows
                .iter()
                .map(|r| (at(r.width) + shift, pick(r).mean))
                .collect();
            if whole {
                chart
                    .draw_series(DashedLineSeries::new(points.clone(), 7, 4, style))?
                    .label(format!("{} {what}", strategy.label()))
                    .legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (7, 0)], style)
                            + PathElement::new(vec![(11, 0), (18, 0)], style)
                            + Circle::new((9, 0), 4, WHITE.filled())
                            + Circle::new((9, 0), 4, style)
                    });
            } else {
                chart
                    .draw_series(LineSeries::new(points.clone(), style))?
                    .label(format!("{} {what}", strategy.label()))
                    .legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (18, 0)], style)
                            + Circle::new((9, 0), 4, colour.filled())
                    });
            }
            chart.draw_series(rows.iter().map(|r| {
                let s = pick(r);
                ErrorBar::new_vertical(
                    at(r.width) + shift,
                    s.mean - s.sd,
                    s.mean,
                    s.mean + s.sd,
                    colour.mix(0.8).stroke_width(1),
                    7,
                )
            }))?;
            let fill = if whole {
                WHITE.filled()
            } else {
                colour.filled()
            };
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, fill)))?;
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, style)))?;
        }
        if let Some(widest) = rows.last().filter(|r| r.wall_effect.is_some()) {
            let bulk = widest.interior.mean;
            let dotted = colour.mix(0.9).stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(
                    [(x_range.start, bulk), (x_range.end, bulk)],
                    2,
                    3,
                    dotted,
                ))?
                .label(format!(
                    "{} bulk value {bulk:.3} (interior of the widest box)",
                    strategy.label()
                ))
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (2, 0)], dotted)
                        + PathElement::new(vec![(5, 0), (7, 0)], dotted)
                        + PathElement::new(vec![(10, 0), (12, 0)], dotted)
                        + PathElement::new(vec![(15, 0), (17, 0)], dotted)
                });
        }
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;

    // (b) wall effect against its threshold.
    let top = study
        .rows
        .iter()
        .map(|r| r.wall_effect.unwrap_or(0.0).max(r.whole_box.sd))
        .fold(0.0, f64::max);
    let mut chart = ChartBuilder::on(&right)
        .caption("(b) Wall effect against the scatter", ("sans-serif", 17))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(x_range, 0.0..top * 1.6 + 1e-6)?;
    chart
        .configure_mesh()
        .label_style(("sans-serif", TEXT_SIZE))
        .axis_desc_style(("sans-serif", TEXT_SIZE))
        .x_labels(widths.len())
        .x_label_formatter(&label)
        .x_desc("box width B, mm")
        .y_desc("|whole-box mean − bulk value| and sd")
        .light_line_style(WHITE)
        .draw()?;
    for (k, &strategy) in strategies.iter().enumerate() {
        let colour = strategy_colour(strategy);
        // A strategy without a bulk value of its own (`strategy_widths`) has no wall effect.
        let rows: Vec<&BoundaryRow> = rows_of(strategy)
            .into_iter()
            .filter(|r| r.wall_effect.is_some())
            .collect();
        if rows.is_empty() {
            continue;
        }
        let shift = 0.06 * (k as f64 - (strategies.len() as f64 - 1.0) / 2.0);
        let style = colour.stroke_width(2);
        let effect: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (at(r.width) + shift, r.wall_effect.unwrap_or(0.0)))
            .collect();
        chart
            .draw_series(LineSeries::new(effect.clone(), style))?
            .label(format!(
                "{} wall effect (filled: negligible)",
                strategy.label()
            ))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (18, 0)], style)
                    + Circle::new((9, 0), 4, colour.filled())
            });
        chart.draw_series(rows.iter().zip(&effect).map(|(r, &p)| {
            let fill = if r.negligible == Some(true) {
                colour.filled()
            } else {
                WHITE.filled()
            };
            Circle::new(p, 5, fill)
        }))?;
        chart.draw_series(effect.iter().map(|&p| Circle::new(p, 5, style)))?;
        let threshold = colour.mix(0.7).stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(
                rows.iter().map(|r| (at(r.width) + shift, r.whole_box.sd)),
                4,
                4,
                threshold,
            ))?
            .label(format!(
                "{} threshold: sd of the whole box's e",
                strategy.label()
            ))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (5, 0)], threshold)
                    + PathElement::new(vec![(9, 0), (14, 0)], threshold)
            });
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crowded_label_takes_the_place_that_covers_least() {
        let mut placer = LabelPlacer::new((0..400, 0..400), std::iter::empty());
        // Every candidate around (200, 200) is partly covered, the right side more.
        placer.taken.push((150, 150, 270, 250));
        let text = "0123456789";
        let w = (LABEL_CHAR * text.len() as f64).ceil() as i32;
        let first = placer
            .covered((216, 193, 216 + w, 193 + LABEL_HEIGHT))
            .unwrap();
        assert!(first > 0, "the first candidate is covered");
        let (dx, dy) = placer.place((200, 200), text);
        let taken = *placer.taken.last().unwrap();
        assert_eq!(
            taken,
            (200 + dx, 200 + dy, 200 + dx + w, 200 + dy + LABEL_HEIGHT)
        );
        placer.taken.pop();
        let chosen = placer.covered(taken).unwrap();
        assert!(chosen > 0 && chosen < first, "{chosen} against {first}");
    }
}
