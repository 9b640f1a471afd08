//! The scaling study's report: report.md, report.json and the log–log chart scaling.svg.

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;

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
/// where light, then a deep violet and black: the shipped study has twelve series, so no two
/// share a colour), more than the shared palette has; each series also gets its own marker shape.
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
    RGBColor(110, 110, 110),
    RGBColor(106, 61, 154),
    RGBColor(20, 20, 20),
];

/// The targets' dashed lines: grey, a colour no series has.
const TARGET_COLOUR: RGBColor = RGBColor(80, 80, 80);

/// Width of the chart, px: about the width a page shows it at, so that its 14 px text reads.
const WIDTH: u32 = 900;
/// Height of one legend row below the chart, px.
const LEGEND_ROW: u32 = 24;

/// The log–log chart of CPU time per disk against N, one line per series, with the targets
/// the scenario draws (`line`) as dashed lines.
pub fn scaling_svg(report: &ScalingReport) -> String {
    let mut svg = String::new();
    draw_scaling(&mut svg, report).expect(SVG_INFALLIBLE);
    svg
}

fn draw_scaling(
    svg: &mut String,
    report: &ScalingReport,
) -> std::result::Result<(), Box<dyn std::error::Error>> {
    // The legend below the chart, in two columns, so that it covers no data.
    let entries = report.series.len() + report.target_lines.len();
    let legend_height = 16 + LEGEND_ROW * entries.div_ceil(2) as u32;
    let root = SVGBackend::with_string(svg, (WIDTH, 560 + legend_height)).into_drawing_area();
    root.fill(&WHITE)?;
    let (root, legend) = root.split_vertically(560);
    let mut keys: Vec<Key> = Vec::new();
    let points = report.series.iter().flat_map(|s| s.points.iter());
    let (mut n_lo, mut n_hi, mut y_lo, mut y_hi) = (100.0f64, 100.0f64, f64::INFINITY, 0.0f64);
    for p in points {
        n_lo = n_lo.min(p.particles.max(1) as f64);
        n_hi = n_hi.max(p.particles as f64);
        y_lo = y_lo.min(p.per_disk_us);
        y_hi = y_hi.max(p.per_disk_us);
    }
    for &(_, us) in &report.target_lines {
        y_lo = y_lo.min(us);
        y_hi = y_hi.max(us);
    }
    if !y_lo.is_finite() {
        (y_lo, y_hi) = (1.0, 10.0);
    }
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "CPU time per disk against the number of disks N",
            ("sans-serif", 20),
        )
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(
            (n_lo / 1.6..n_hi * 1.6).log_scale(),
            // The data and the targets, with a little room.
            (y_lo / 2.0..y_hi * 2.0).log_scale(),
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
    let n_range = (n_lo / 1.3, n_hi * 1.3);
    for (label, us) in &report.target_lines {
        let (us, colour) = (*us, TARGET_COLOUR);
        chart.draw_series(DashedLineSeries::new(
            [(n_range.0, us), (n_range.1, us)],
            8,
            5,
            colour.mix(0.7).stroke_width(1),
        ))?;
        keys.push(Key {
            label: format!("{label} ({} per disk)", format_us(us)),
            colour,
            dashed: true,
            shape: None,
        });
    }
    for (i, s) in report.series.iter().enumerate() {
        let colour = SERIES_COLOURS[i % SERIES_COLOURS.len()];
        let data: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|p| (p.particles as f64, p.per_disk_us))
            .collect();
        let dashed = s.settings.strategy == StrategyKind::EnvelopeReference;
        let style = colour.stroke_width(2);
        if dashed {
            chart.draw_series(DashedLineSeries::new(data.clone(), 6, 4, style))?;
        } else {
            chart.draw_series(LineSeries::new(data.clone(), style))?;
        }
        // Each series also has its own marker shape (circle, square, triangle), for readers
        // without colour.
        let shape = i % 3;
        let fill = colour.filled();
        match shape {
            0 => chart.draw_series(
                data.iter()
                    .map(|&at| EmptyElement::at(at) + Circle::new((0, 0), 4, fill)),
            )?,
            1 => {
                chart
                    .draw_series(data.iter().map(|&at| {
                        EmptyElement::at(at) + Rectangle::new([(-4, -4), (4, 4)], fill)
                    }))?
            }
            _ => chart.draw_series(data.iter().map(|&at| {
                EmptyElement::at(at) + Polygon::new(vec![(0, -5), (5, 4), (-5, 4)], fill)
            }))?,
        };
        keys.push(Key {
            label: s.settings.label.clone(),
            colour,
            dashed,
            shape: Some(shape),
        });
    }
    let (column, left) = ((WIDTH as i32 - 40) / 2, 96);
    for (k, key) in keys.iter().enumerate() {
        let (x, y) = (
            left / 2 + column * (k % 2) as i32,
            12 + (LEGEND_ROW as i32) * (k / 2) as i32 + LEGEND_ROW as i32 / 2,
        );
        let style = if key.shape.is_some() {
            key.colour.stroke_width(2)
        } else {
            key.colour.mix(0.7).stroke_width(1)
        };
        if key.dashed {
            legend.draw(&PathElement::new([(x, y), (x + 8, y)], style))?;
            legend.draw(&PathElement::new([(x + 14, y), (x + 22, y)], style))?;
        } else {
            legend.draw(&PathElement::new([(x, y), (x + 22, y)], style))?;
        }
        let (at, fill) = ((x + 11, y), key.colour.filled());
        match key.shape {
            Some(0) => legend.draw(&(EmptyElement::at(at) + Circle::new((0, 0), 4, fill)))?,
            Some(1) => {
                legend.draw(&(EmptyElement::at(at) + Rectangle::new([(-4, -4), (4, 4)], fill)))?
            }
            Some(_) => legend.draw(
                &(EmptyElement::at(at) + Polygon::new(vec![(0, -5), (5, 4), (-5, 4)], fill)),
            )?,
            None => {}
        }
        legend.draw(&Text::new(
            key.label.clone(),
            (x + 32, y - 8),
            ("sans-serif", TEXT_SIZE).into_font(),
        ))?;
    }
    root.present()?;
    Ok(())
}

/// One legend entry below the chart.
struct Key {
    label: String,
    colour: RGBColor,
    dashed: bool,
    /// The series' marker: a circle, a square or a triangle (0, 1, 2); `None` for a target
    /// line.
    shape: Option<usize>,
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
