//! The scaling study's report: report.md, report.json and the log–log chart scaling.svg.

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{SVG_INFALLIBLE, TEXT_SIZE};
use crate::compare::scaling::ScalingReport;
use crate::deposition::StrategyKind;
use crate::error::{num, Result};
use crate::io::write_folder;

/// The chart's file name in the report folder.
pub(crate) const SCALING_CHART: &str = "scaling.svg";

/// Every file the scaling report writes, in the order written (checked against the inputs
/// before any run).
pub const SCALING_FILES: [&str; 3] = ["report.json", SCALING_CHART, "report.md"];

/// Writes report.md, report.json and the chart as the folder `dir`, all or nothing.
pub fn write_scaling(report: &ScalingReport, dir: &Path) -> Result<()> {
    let mut json = serde_json::to_string_pretty(report).expect("plain structs serialise");
    json.push('\n');
    let files = [
        ("report.json".to_string(), json),
        (SCALING_CHART.to_string(), scaling_svg(report)),
        ("report.md".to_string(), scaling_markdown(report)),
    ];
    debug_assert!(files.iter().map(|f| f.0.as_str()).eq(SCALING_FILES));
    write_folder(dir, &files)
}

/// Colours of the chart's series, in scenario order: twelve distinct hues (Tableau 10, darkened
/// where light, then a deep violet and a dark teal: the shipped study has twelve series, so no
/// two share a colour), more than the shared palette has; each series also gets its own marker
/// shape ([`MARKERS`]), so that two series of similar hue still differ.
const SERIES_COLOURS: [RGBColor; 12] = [
    RGBColor(78, 121, 167),
    RGBColor(242, 142, 43),
    RGBColor(225, 87, 89),
    RGBColor(118, 183, 178),
    RGBColor(89, 161, 79),
    RGBColor(196, 160, 20),
    RGBColor(176, 122, 161),
    RGBColor(255, 120, 140),
    RGBColor(156, 117, 95),
    RGBColor(0, 100, 110),
    RGBColor(106, 61, 154),
    RGBColor(120, 120, 0),
];

/// The marker shapes, one per series in turn: six, so that with the twelve colours no two of
/// a dozen series look alike, even without colour (the second six are drawn hollow).
const MARKERS: usize = 6;

/// The targets' lines: black, a colour no series has, each with its own dash pattern (dash,
/// gap, px) and a letter written on the chart beside it and in its legend entry.
const TARGET_COLOUR: RGBColor = RGBColor(0, 0, 0);
const TARGET_DASHES: [(u32, u32); 3] = [(10, 5), (2, 4), (16, 4)];

/// Width of the chart, px: about the width a page shows it at, so that its 14 px text reads.
const WIDTH: u32 = 900;
/// Height of the overview panel and of the zoom below it, px.
const OVERVIEW_HEIGHT: u32 = 520;
const ZOOM_HEIGHT: u32 = 380;
/// Height of one legend row below the chart, px.
const LEGEND_ROW: u32 = 24;
/// The zoom panel shows the series whose every point costs less than this per disk, µs (the
/// fast strategies, which the overview crowds into one band).
const ZOOM_BELOW_US: f64 = 20.0;

/// The log–log chart of CPU time per disk against N, one line per series, with the targets
/// the scenario draws (`line`) as dashed lines; below it, where several series cost less than
/// 20 µs per disk, the same axes zoomed on them.
pub fn scaling_svg(report: &ScalingReport) -> String {
    let mut svg = String::new();
    draw_scaling(&mut svg, report).expect(SVG_INFALLIBLE);
    svg
}

/// What one panel shows: its title, its series (by index into the report's), its y range.
struct PanelView {
    caption: String,
    series: Vec<usize>,
    y_range: (f64, f64),
}

fn draw_scaling(
    svg: &mut String,
    report: &ScalingReport,
) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let all: Vec<usize> = (0..report.series.len()).collect();
    let fast: Vec<usize> = all
        .iter()
        .copied()
        .filter(|&i| {
            let points = &report.series[i].points;
            !points.is_empty() && points.iter().all(|p| p.per_disk_us < ZOOM_BELOW_US)
        })
        .collect();
    let mut n_range = (100.0f64, 100.0f64);
    for p in report.series.iter().flat_map(|s| s.points.iter()) {
        n_range.0 = n_range.0.min(p.particles.max(1) as f64);
        n_range.1 = n_range.1.max(p.particles as f64);
    }
    let y_range = |series: &[usize], with_targets: bool| {
        let mut values: Vec<f64> = series
            .iter()
            .flat_map(|&i| report.series[i].points.iter().map(|p| p.per_disk_us))
            .collect();
        if with_targets {
            values.extend(report.target_lines.iter().map(|t| t.1));
        }
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(0.0f64, f64::max);
        if lo.is_finite() && hi > 0.0 {
            (lo, hi)
        } else {
            (1.0, 10.0)
        }
    };
    let mut views = vec![PanelView {
        caption: "CPU time per disk against the number of disks N".into(),
        series: all.clone(),
        y_range: {
            let (lo, hi) = y_range(&all, true);
            (lo / 2.0, hi * 2.0)
        },
    }];
    // A zoom only where the overview crowds several series together.
    if fast.len() >= 3 && fast.len() < all.len() {
        let in_zoom = |us: f64| us < ZOOM_BELOW_US;
        let targets_in: Vec<f64> = report
            .target_lines
            .iter()
            .map(|t| t.1)
            .filter(|&us| in_zoom(us))
            .collect();
        let (mut lo, mut hi) = y_range(&fast, false);
        for us in targets_in {
            (lo, hi) = (lo.min(us), hi.max(us));
        }
        views.push(PanelView {
            caption: format!(
                "Zoom: the series below {} per disk",
                format_us(ZOOM_BELOW_US)
            ),
            series: fast,
            y_range: (lo / 1.25, hi * 1.25),
        });
    }
    let entries = report.series.len() + report.target_lines.len();
    let legend_height = 16 + LEGEND_ROW * entries.div_ceil(2) as u32;
    let charts_height = OVERVIEW_HEIGHT + if views.len() > 1 { ZOOM_HEIGHT } else { 0 };
    let root =
        SVGBackend::with_string(svg, (WIDTH, charts_height + legend_height)).into_drawing_area();
    root.fill(&WHITE)?;
    let (charts, legend) = root.split_vertically(charts_height);
    let (overview, zoom) = charts.split_vertically(OVERVIEW_HEIGHT);
    for (view, area) in views.iter().zip([overview, zoom]) {
        draw_panel(&area, report, view, n_range)?;
    }
    draw_keys(&legend, report)?;
    root.present()?;
    Ok(())
}

/// One log–log panel: `view`'s series and the targets within its y range.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    report: &ScalingReport,
    view: &PanelView,
    (n_lo, n_hi): (f64, f64),
) -> std::result::Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let (y_lo, y_hi) = view.y_range;
    let mut chart = ChartBuilder::on(area)
        .caption(&view.caption, ("sans-serif", 20))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(
            (n_lo / 1.6..n_hi * 1.6).log_scale(),
            (y_lo..y_hi).log_scale(),
        )?;
    chart
        .configure_mesh()
        .label_style(("sans-serif", TEXT_SIZE))
        .axis_desc_style(("sans-serif", 15))
        .x_desc("disks deposited N")
        .y_desc("CPU time per disk")
        .x_label_formatter(&|x| format_count(*x))
        .y_label_formatter(&|y| format_us(*y))
        .draw()?;
    let line_from = n_lo / 1.5;
    for (t, (_, us)) in report.target_lines.iter().enumerate() {
        let us = *us;
        if !(y_lo..=y_hi).contains(&us) {
            continue;
        }
        let (dash, gap) = TARGET_DASHES[t % TARGET_DASHES.len()];
        chart.draw_series(DashedLineSeries::new(
            [(line_from, us), (n_hi * 1.3, us)],
            dash,
            gap,
            TARGET_COLOUR.stroke_width(1),
        ))?;
        // The letter on the line's left end, where no series starts (they begin at N ≥ 100
        // or at the smallest N, to its right).
        chart.draw_series(std::iter::once(Text::new(
            target_letter(t),
            (line_from, us),
            ("sans-serif", TEXT_SIZE)
                .into_font()
                .style(FontStyle::Bold)
                .color(&TARGET_COLOUR)
                .pos(Pos::new(HPos::Left, VPos::Bottom)),
        )))?;
    }
    for &i in &view.series {
        let s = &report.series[i];
        let colour = SERIES_COLOURS[i % SERIES_COLOURS.len()];
        let data: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|p| (p.particles as f64, p.per_disk_us))
            .collect();
        let style = colour.stroke_width(2);
        if series_dashed(report, i) {
            chart.draw_series(DashedLineSeries::new(data.clone(), 6, 4, style))?;
        } else {
            chart.draw_series(LineSeries::new(data.clone(), style))?;
        }
        let plot = chart.plotting_area();
        let (base, pixels) = (plot.get_base_pixel(), plot.strip_coord_spec());
        for at in &data {
            let (u, v) = plot.map_coordinate(at);
            draw_marker(&pixels, (u - base.0, v - base.1), i, colour)?;
        }
    }
    Ok(())
}

/// The legend below the charts, in two columns, so that it covers no data: the targets first,
/// then the series.
fn draw_keys<DB: DrawingBackend>(
    legend: &DrawingArea<DB, plotters::coord::Shift>,
    report: &ScalingReport,
) -> std::result::Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let (column, left) = ((WIDTH as i32 - 40) / 2, 96);
    let place = |k: usize| {
        (
            left / 2 + column * (k % 2) as i32,
            12 + (LEGEND_ROW as i32) * (k / 2) as i32 + LEGEND_ROW as i32 / 2,
        )
    };
    let font = ("sans-serif", TEXT_SIZE).into_font();
    for (t, (label, us)) in report.target_lines.iter().enumerate() {
        let (x, y) = place(t);
        let (dash, gap) = TARGET_DASHES[t % TARGET_DASHES.len()];
        let style = TARGET_COLOUR.stroke_width(1);
        let mut from = x;
        while from < x + 22 {
            let to = (from + dash as i32).min(x + 22);
            legend.draw(&PathElement::new([(from, y), (to, y)], style))?;
            from = to + gap as i32;
        }
        legend.draw(&Text::new(
            format!(
                "target {}: {label} ({} per disk)",
                target_letter(t),
                format_us(*us)
            ),
            (x + 32, y - 8),
            font.clone(),
        ))?;
    }
    for (i, s) in report.series.iter().enumerate() {
        let (x, y) = place(report.target_lines.len() + i);
        let colour = SERIES_COLOURS[i % SERIES_COLOURS.len()];
        let style = colour.stroke_width(2);
        if series_dashed(report, i) {
            legend.draw(&PathElement::new([(x, y), (x + 8, y)], style))?;
            legend.draw(&PathElement::new([(x + 14, y), (x + 22, y)], style))?;
        } else {
            legend.draw(&PathElement::new([(x, y), (x + 22, y)], style))?;
        }
        draw_marker(legend, (x + 11, y), i, colour)?;
        legend.draw(&Text::new(
            s.settings.label.clone(),
            (x + 32, y - 8),
            font.clone(),
        ))?;
    }
    Ok(())
}

/// The full-scan reference is drawn dashed: it is the baseline, not a strategy.
fn series_dashed(report: &ScalingReport, i: usize) -> bool {
    report.series[i].settings.strategy == StrategyKind::EnvelopeReference
}

/// Target t's letter: A, B, C, …
fn target_letter(t: usize) -> String {
    char::from(b'A' + (t % 26) as u8).to_string()
}

/// Draws series i's marker at `at` (pixels of `area`): circle, square, triangle, diamond,
/// inverted triangle, cross, in turn; filled for the first six series, hollow for the next six.
fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    (x, y): (i32, i32),
    i: usize,
    colour: RGBColor,
) -> std::result::Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let style = if (i / MARKERS).is_multiple_of(2) {
        colour.filled()
    } else {
        colour.stroke_width(2)
    };
    let at = |points: &[(i32, i32)]| -> Vec<(i32, i32)> {
        points.iter().map(|&(u, v)| (x + u, y + v)).collect()
    };
    match i % MARKERS {
        0 => area.draw(&Circle::new((x, y), 4, style))?,
        1 => area.draw(&Rectangle::new([(x - 4, y - 4), (x + 4, y + 4)], style))?,
        2 => area.draw(&Polygon::new(at(&[(0, -5), (5, 4), (-5, 4)]), style))?,
        3 => area.draw(&Polygon::new(
            at(&[(0, -5), (5, 0), (0, 5), (-5, 0)]),
            style,
        ))?,
        4 => area.draw(&Polygon::new(at(&[(0, 5), (5, -4), (-5, -4)]), style))?,
        _ => {
            let line = colour.stroke_width(2);
            area.draw(&PathElement::new(at(&[(-4, -4), (4, 4)]), line))?;
            area.draw(&PathElement::new(at(&[(-4, 4), (4, -4)]), line))?;
        }
    }
    Ok(())
}

/// 100, 1k, 10k, 1M.
fn format_count(x: f64) -> String {
    match x {
        x if x >= 1e6 => format!("{}M", x / 1e6),
        x if x >= 1e3 => format!("{}k", x / 1e3),
        x => format!("{x}"),
    }
}

/// A time given in µs, in the unit that suits it: 0.5 µs, 20 µs, 3 ms, 1 s.
fn format_us(us: f64) -> String {
    let (value, unit) = match us {
        us if us >= 1e6 => (us / 1e6, "s"),
        us if us >= 1e3 => (us / 1e3, "ms"),
        us => (us, "µs"),
    };
    format!("{} {unit}", num((value * 1000.0).round() / 1000.0))
}

/// The report in Markdown.
pub fn scaling_markdown(report: &ScalingReport) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# {}\n", report.title);
    let load = |l: Option<f64>| l.map_or("unknown".to_string(), |l| format!("{l:.2}"));
    let points = report.series.iter().flat_map(|s| &s.points);
    let short = points.clone().filter(|p| p.particles < p.requested).count();
    let height = if short == 0 {
        "high, and no run filled its box: a run of N deposited N disks".to_string()
    } else {
        format!(
            "high; {short} run{} filled {} box before N disks and deposited fewer (N below is \
             the disks deposited)",
            if short == 1 { "" } else { "s" },
            if short == 1 { "its" } else { "their" }
        )
    };
    let _ = writeln!(
        md,
        "Written by `grainpack compare` ({}), {} runs, seed {} (pcg), boxes {} mm {height}. Run \
         time {:.0} s.\n",
        report.generator,
        points.count(),
        report.seed,
        num(report.height),
        report.total_wall_seconds
    );
    let repeated: Vec<String> = report
        .series
        .iter()
        .filter(|s| s.settings.repeats > 1)
        .map(|s| format!("{} ({} runs)", s.settings.label, s.settings.repeats))
        .collect();
    let runs = if repeated.is_empty() {
        "each point is one run".to_string()
    } else {
        format!(
            "each point is one run, but in {}, where each time is the least over the runs \
             (each tenth's separately)",
            repeated.join(", ")
        )
    };
    let _ = writeln!(
        md,
        "**Measured on** {} cores, one-minute load average {} at the start and {} at the end \
         of the run (load from other work disturbs the times). Times are **CPU times** \
         of the depositing thread (`CLOCK_THREAD_CPUTIME_ID`), which load disturbs far less than \
         wall time (wall times are in report.json); {runs}. The deposition is \
         timed alone (draws included, no file written); the process runs below time whole \
         commands with `wait4`.\n",
        report.cores,
        load(report.load_average[0]),
        load(report.load_average[1])
    );
    let _ = writeln!(md, "![CPU time per disk against N]({SCALING_CHART})\n");
    if !report.notes.is_empty() {
        let _ = writeln!(md, "{}\n", report.notes);
    }
    if !report.targets.is_empty() {
        let _ = writeln!(md, "## Targets\n");
        let _ = writeln!(md, "| what | target | measured | met |");
        let _ = writeln!(md, "|---|---|---|---|");
        for t in &report.targets {
            let met = if t.met { "yes" } else { "**no**" };
            let _ = writeln!(md, "| {} | {} | {} | {met} |", t.what, t.target, t.measured);
        }
    }
    let _ = writeln!(md, "\n## Series\n");
    let _ = writeln!(
        md,
        "Per disk: CPU µs over the whole run, over its first and its last tenth of disks, and \
         their ratio (flat cost in N: 1).\n"
    );
    let _ = writeln!(
        md,
        "| series | strategy | grading | box width, mm | N | CPU, s | µs per disk | first 10 % | last 10 % | last / first | pile height, mm | unsettled | max overlap, mm |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for s in &report.series {
        for p in &s.points {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {:.3} | {:.2} | {:.2} | {:.2} | {:.2} | {:.0} | {} | {:.2e} |",
                s.settings.label,
                s.settings.strategy.label(),
                s.settings.grading,
                num(s.settings.width),
                p.particles,
                p.cpu_seconds,
                p.per_disk_us,
                p.first_tenth_us,
                p.last_tenth_us,
                p.growth(),
                p.pile_height,
                p.unsettled,
                p.max_overlap
            );
        }
    }
    if !report.processes.is_empty() {
        let _ = writeln!(md, "\n## Commands as processes, at the largest N\n");
        let _ = writeln!(
            md,
            "| series | command | N | CPU, s | wall, s | peak memory, MB | exit |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|");
        for r in &report.processes {
            let _ = writeln!(
                md,
                "| {} | `{}` | {} | {:.2} | {:.2} | {:.0} | {} |",
                r.series,
                r.command_line,
                r.particles,
                r.cpu_seconds,
                r.wall_seconds,
                r.peak_memory_mb,
                r.exit_code.map_or("signal".to_string(), |c| c.to_string())
            );
        }
    }
    md
}
