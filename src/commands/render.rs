//! `grainpack render`: a packing as SVG.

use std::process::ExitCode;

use grainpack::error::{num, Error};
use grainpack::io::{read_packing, Output};
use grainpack::render::{packing_svg, particle_count, RenderOptions};

use crate::cli::RenderArgs;

/// The largest `--scale`, px/mm: beyond it a 250 mm box is a picture of more than 250,000 px.
pub const MAX_SCALE: f64 = 1000.0;

pub fn run(args: RenderArgs) -> anyhow::Result<ExitCode> {
    let output = Output::File(args.output.clone());
    super::check_outputs(&[("--output", &output)], &[&args.file])?;
    if !(args.scale.is_finite() && args.scale > 0.0 && args.scale <= MAX_SCALE) {
        return Err(Error::flag(
            "--scale",
            format!(
                "must be a positive number of pixels per mm up to {}, got {}",
                num(MAX_SCALE),
                num(args.scale)
            ),
        )
        .into());
    }
    let is_svg = args
        .output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    if !is_svg {
        return Err(Error::flag(
            "--output",
            format!(
                "{}: the picture is SVG; name the file *.svg",
                args.output.display()
            ),
        )
        .into());
    }
    let mut packing = read_packing(&args.file)?;
    if args.contacts && packing.contacts.is_none() {
        // The tolerance `analyze` and `contacts` use (the envelope's Δx for its packings).
        let tolerance = grainpack::analysis::default_contact_tolerance(&packing);
        packing.contacts = Some(
            grainpack::analysis::detect_contacts(&packing, tolerance)
                .map_err(|e| e.for_flag("--contacts"))?,
        );
    }
    let options = RenderOptions {
        contacts: args.contacts,
        scale: args.scale,
        title: Some(format!(
            "{} ({})",
            args.file.display(),
            particle_count(packing.particles.len())
        )),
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
        packing_svg(&packing, &options)
    };
    super::write_outputs(&[("--output", &output, svg.as_bytes())])?;
    Ok(ExitCode::SUCCESS)
}
