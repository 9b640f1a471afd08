//! `grainpack render`: a packing as SVG.

use std::process::ExitCode;

use grainpack::error::Error;
use grainpack::io::{read_packing, write_atomically};
use grainpack::render::{packing_svg, particle_count, RenderOptions};

use crate::cli::RenderArgs;

pub fn run(args: RenderArgs) -> anyhow::Result<ExitCode> {
    if !(args.scale.is_finite() && args.scale > 0.0) {
        return Err(Error::flag(
            "--scale",
            format!(
                "must be a positive number of pixels per mm, got {}",
                args.scale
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
    let packing = read_packing(&args.file)?;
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
    write_atomically(&args.output, packing_svg(&packing, &options).as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
