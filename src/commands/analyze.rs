//! `grainpack analyze`: void ratio, contacts, fabric and grading of a packing, as a summary or
//! JSON, with the rose diagram and the grading plot on request.

use std::fmt::Write;
use std::process::ExitCode;

use grainpack::analysis::{
    analyze, analyze_detected, default_contact_tolerance, Analysis, ContactSource, Window,
};
use grainpack::error::{fixed, num};
use grainpack::io::command_line::Output;
use grainpack::report::{
    grading_plot_svg, rose_svg, GradingPlotOptions, GradingSeries, RoseOptions, RoseSeries,
};

use super::OutputFlag;
use crate::cli::AnalyzeArgs;

pub fn run(args: AnalyzeArgs) -> anyhow::Result<ExitCode> {
    let rose_output = args.rose.clone().map(Output::File);
    let plot_output = args.grading_plot.clone().map(Output::File);
    let files: Vec<OutputFlag> = [("--rose", &rose_output), ("--grading-plot", &plot_output)]
        .into_iter()
        .filter_map(|(flag, output)| output.as_ref().map(|o| (flag, o)))
        .chain([("standard output", &Output::Stdout)])
        .collect();
    super::check_outputs(&files, &[&args.file])?;
    let packing = super::read_nonempty_packing(&args.file)?;
    let window = args
        .window
        .unwrap_or_else(|| Window::of_box(&packing.box_spec));
    // An explicit tolerance is a request for geometric detection; otherwise the file's own
    // contacts (a strategy's parry/rapier detection) take precedence.
    let analysis = match args.contact_tolerance {
        Some(tolerance) => analyze_detected(&packing, &window, tolerance)?,
        None => analyze(&packing, &window, default_contact_tolerance(&packing))?,
    };
    warn_if_overlapping(&packing, &analysis);
    let name = args.file.display().to_string();
    let rose = rose_output.as_ref().map(|_| {
        let label = format!("{}, {} contacts", packing.method, analysis.contacts);
        rose_svg(
            &[RoseSeries {
                label: &label,
                histogram: &analysis.contact_angle_histogram,
                colour: None,
            }],
            &RoseOptions {
                title: format!("Contact plane angles: {name}"),
                ..RoseOptions::default()
            },
        )
    });
    let plot = plot_output.as_ref().map(|_| {
        let label = format!(
            "result ({}, {} particles)",
            packing.method, analysis.particles
        );
        grading_plot_svg(
            &[GradingSeries {
                label: &label,
                grading: &analysis.grading,
                colour: None,
            }],
            &GradingPlotOptions {
                title: format!("Grading by mass: {name}"),
                ..GradingPlotOptions::default()
            },
        )
    });
    let text = if args.json {
        let mut json = serde_json::to_string_pretty(&analysis)?;
        json.push('\n');
        json
    } else {
        summary(&name, &packing.method, &analysis)
    };
    let mut outputs = vec![("standard output", &Output::Stdout, text.as_bytes())];
    if let (Some(output), Some(svg)) = (&rose_output, &rose) {
        outputs.push(("--rose", output, svg.as_bytes()));
    }
    if let (Some(output), Some(svg)) = (&plot_output, &plot) {
        outputs.push(("--grading-plot", output, svg.as_bytes()));
    }
    super::write_outputs(&outputs)?;
    Ok(ExitCode::SUCCESS)
}

/// Overlapping disks count their shared area twice: the void ratio is too low, negative when the
/// solid exceeds the window. Said on stderr, so the JSON keys stay as documented.
fn warn_if_overlapping(packing: &grainpack::packing::Packing, analysis: &Analysis) {
    match analysis.deepest_overlap {
        Some((depth, a, b)) if depth > OVERLAP_WARNING_MM => say!(
            "warning: disks overlap by up to {} mm ({} and {}); the void ratio counts overlaps twice",
            fixed(depth, 3),
            packing.label(a),
            packing.label(b)
        ),
        _ if analysis.void_ratio < 0.0 => {
            say!("warning: the void ratio is negative: the disks hold more area than the window")
        }
        _ => {}
    }
}

/// The overlap beyond which `analyze` warns, mm: the rigid-body strategies' bound (0.02 mm) is
/// within it.
const OVERLAP_WARNING_MM: f64 = grainpack::analysis::DEFAULT_CONTACT_TOLERANCE;

/// A few lines a researcher reads at a glance.
fn summary(name: &str, method: &str, a: &Analysis) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{name}: {} particles ({method})", a.particles);
    let _ = writeln!(
        s,
        "void ratio {:.4}, porosity {:.4} in window {} mm",
        a.void_ratio, a.porosity, a.window
    );
    let source = match (a.contact_source, a.contact_tolerance_mm) {
        (ContactSource::File, Some(t)) => format!("from the file, tolerance {} mm", num(t)),
        (ContactSource::File, None) => "from the file, tolerance not recorded".to_string(),
        (ContactSource::Geometric, t) => {
            format!("detected, tolerance {} mm", num(t.unwrap_or_default()))
        }
    };
    let _ = writeln!(
        s,
        "contacts ({source}): {} particle-particle, {} wall/floor; coordination number {:.3}",
        a.contacts, a.wall_contacts, a.coordination_number
    );
    let bins: Vec<String> = a
        .contact_angle_histogram
        .bins
        .iter()
        .map(|b| format!("{}:{}", b.center_deg, b.count))
        .collect();
    let _ = writeln!(s, "contact planes (deg:count): {}", bins.join(" "));
    let f = &a.fabric;
    let direction = match f.principal_direction_deg {
        Some(t) => format!("{t:.1}° (of the normals)"),
        None => "none (isotropic)".to_string(),
    };
    let _ = writeln!(
        s,
        "fabric: eigenvalues {:.4}, {:.4}; anisotropy {:.4}; principal direction {direction}",
        f.eigenvalues[0], f.eigenvalues[1], f.anisotropy
    );
    let target = a
        .grading
        .target
        .as_deref()
        .unwrap_or("not recorded in the file");
    let _ = writeln!(s, "grading, percent finer by mass (target {target}):");
    for p in &a.grading.points {
        let t = p
            .target_percent_finer
            .map_or("-".to_string(), |t| format!("{t:.1}"));
        let _ = writeln!(
            s,
            "  d {:>5} mm: result {:>5.1}, target {:>5}  ({} particles)",
            num(p.diameter_mm),
            p.result_percent_finer,
            t,
            p.count
        );
    }
    s
}
