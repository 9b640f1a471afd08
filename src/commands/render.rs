//! `grainpack render`: a packing as SVG, or as a PNG bitmap (`-o FILE.png`) for packings too large
//! for an SVG a viewer opens.

use std::process::ExitCode;

use grainpack::error::{num, Error};
use grainpack::io::command_line::{as_flag, Output};
use grainpack::io::read_packing;
use grainpack::packing::Packing;
use grainpack::render::{
    diameters_present, legend_panel, packing_panel, panels_svg, particle_count, scale_bar_mm,
    LegendItem, RenderOptions,
};
use grainpack::Mm;

use crate::cli::RenderArgs;

/// The largest `--scale`, px/mm: beyond it a 250 mm box is a picture of more than 250,000 px.
pub const MAX_SCALE: f64 = 1000.0;

/// The most disks `render` draws as SVG (about 200 bytes a disk: 40 MB); past it a PNG
/// (`-o FILE.png`, [`grainpack::render::PNG_MAX_SIDE`] px at most) is the picture a person can
/// open.
pub const MAX_SVG_DISKS: usize = 200_000;

/// The most contact lines `render --contacts` draws (about 90 bytes a line: 36 MB); a file's
/// contacts are bounded per particle, not in all, so 200,000 disks could list millions.
pub const MAX_SVG_CONTACTS: usize = 400_000;

pub fn run(args: RenderArgs) -> anyhow::Result<ExitCode> {
    let output = Output::File(args.output.clone());
    super::check_outputs(&[("--output", &output)], &[&args.file])?;
    if !(args.scale.is_finite() && args.scale > 0.0 && args.scale <= MAX_SCALE) {
        return Err(Error::command_line(
            "--scale",
            format!(
                "must be a positive number of pixels per mm up to {}, got {}",
                num(MAX_SCALE),
                num(args.scale)
            ),
        )
        .into());
    }
    let is = |ext: &str| {
        args.output
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case(ext))
    };
    let (is_svg, is_png) = (is("svg"), is("png"));
    if !is_svg && !is_png {
        return Err(Error::command_line(
            "--output",
            format!(
                "{}: the picture is SVG or PNG; name the file *.svg or *.png",
                args.output.display()
            ),
        )
        .into());
    }
    if is_png && (args.contacts || args.forces) {
        let flag = if args.contacts {
            "--contacts"
        } else {
            "--forces"
        };
        return Err(Error::command_line(
            flag,
            "is drawn in an SVG only; a PNG shows the disks (name the file *.svg)",
        )
        .into());
    }
    let mut packing = read_packing(&args.file)?;
    if is_png {
        let (png, _) = grainpack::render::packing_png(&packing, args.scale);
        super::write_outputs(&[("--output", &output, &png)])?;
        return Ok(ExitCode::SUCCESS);
    }
    if packing.particles.len() > MAX_SVG_DISKS {
        return Err(Error::command_line(
            "--output",
            format!(
                "{}: {} disks make an SVG of about {} MB that few viewers open (the limit is {MAX_SVG_DISKS}); name the file *.png for a bitmap",
                args.output.display(),
                packing.particles.len(),
                packing.particles.len() * 200 / 1_000_000
            ),
        )
        .into());
    }
    if args.contacts && packing.contacts.is_none() {
        // The tolerance `analyze` and `contacts` use (the envelope's Δx for its packings).
        let tolerance = grainpack::analysis::default_contact_tolerance(&packing);
        packing.contacts = Some(
            grainpack::analysis::detect_contacts(&packing, tolerance)
                .map_err(|e| as_flag(e, "--contacts"))?,
        );
    }
    let drawn = packing.contacts.as_ref().map_or(0, Vec::len);
    if args.contacts && drawn > MAX_SVG_CONTACTS {
        return Err(Error::command_line(
            "--contacts",
            format!(
                "{}: {drawn} contacts make an SVG of about {} MB that few viewers open (the limit is {MAX_SVG_CONTACTS}); render the disks alone",
                args.output.display(),
                drawn * 90 / 1_000_000
            ),
        )
        .into());
    }
    // The lid count `check` and the report make: against the disks before each disk, which only
    // holds where those stayed put (not in a moving pile).
    let unsupported = (!packing.pile_moved()).then(|| {
        grainpack::validate::unsupported_disks(
            &packing,
            grainpack::analysis::default_contact_tolerance(&packing),
        )
    });
    let (diameters, size_range) = diameters_present(&[&packing]);
    let options = RenderOptions {
        contacts: args.contacts,
        scale: args.scale,
        title: Some(title(&args.file, &packing, unsupported.as_deref())),
        outlines: unsupported
            .iter()
            .flatten()
            .map(|u| {
                (
                    packing.particles[u.particle].disk(),
                    grainpack::render::LID_RING,
                )
            })
            .collect(),
        size_range: Some(size_range),
        ..RenderOptions::default()
    };
    let svg = if args.forces {
        let params = grainpack::statics::ForceParams {
            friction: args.friction,
            least_friction: args.least_friction,
            ..Default::default()
        };
        let forces = grainpack::statics::forces(&packing, &params)?;
        grainpack::render::forces_svg(&packing, &forces, &options)
    } else {
        packing_with_key(
            &packing,
            &options,
            &args,
            diameters,
            size_range,
            unsupported.is_some(),
        )
    };
    super::write_outputs(&[("--output", &output, svg.as_bytes())])?;
    Ok(ExitCode::SUCCESS)
}

/// The packing's picture with its key under it: scale bar, sizes, the H line, and the contact
/// line and lid ring where they are drawn.
fn packing_with_key(
    packing: &Packing,
    options: &RenderOptions,
    args: &RenderArgs,
    diameters: Vec<Mm>,
    size_range: (Mm, Mm),
    marks_lids: bool,
) -> String {
    let picture = packing_panel(packing, options);
    let mut key = vec![
        LegendItem::ScaleBar(scale_bar_mm(packing.box_spec.width)),
        LegendItem::Sizes(diameters, size_range),
        LegendItem::Line(
            "#c03",
            "6 4",
            "H, the box height; the walls reach H + ΔH".into(),
        ),
    ];
    if args.contacts {
        key.push(LegendItem::Line(
            "#036",
            "",
            "contact: line between the centres (or to the wall) of touching disks".into(),
        ));
    }
    if marks_lids {
        key.push(LegendItem::Ring(
            grainpack::render::LID_RING,
            grainpack::render::LID_LEGEND.into(),
        ));
    }
    let legend = legend_panel(&key, picture.width, args.scale);
    panels_svg(&[picture, legend], 1)
}

/// The picture's caption: the file, the count, and how it was made — method, grading, seed —
/// as far as the file records it; then the lid count, or why there is none.
fn title(
    file: &std::path::Path,
    packing: &Packing,
    unsupported: Option<&[grainpack::validate::Unsupported]>,
) -> String {
    let mut made = vec![packing.method.clone()];
    if let Some(run) = &packing.run {
        if let Some(pile) = run.parameters.get("pile").and_then(|p| p.as_str()) {
            made[0] = format!("{} ({pile} pile)", packing.method);
        }
        match (&run.draws, &run.draws_file) {
            (Some(o), _) => {
                made.push(format!("grading {}", o.grading.name));
                made.push(format!("seed {} ({:?})", o.seed, o.rng).to_lowercase());
            }
            (None, Some(f)) => made.push(format!("draws {f}")),
            (None, None) => {}
        }
    }
    let lids = match unsupported {
        Some([]) => "no lid disk".to_string(),
        Some([_]) => "1 lid disk, ringed".to_string(),
        Some(u) => format!("{} lid disks, ringed", u.len()),
        None => "no lid count: the pile moved".to_string(),
    };
    format!(
        "{} ({}; {lids})\n{}",
        file.display(),
        particle_count(packing.particles.len()),
        made.join(", ")
    )
}
