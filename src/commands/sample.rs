//! `grainpack sample`: write a draws file.

use std::process::ExitCode;

use grainpack::draws::DrawsFile;
use grainpack::error::Error;
use grainpack::io::{draws_to_json, write_output, Output};

use crate::cli::SampleArgs;

pub fn run(args: SampleArgs) -> anyhow::Result<ExitCode> {
    if args.count == 0 {
        return Err(Error::flag("--count", "must be at least 1").into());
    }
    let mut source = super::draw_source(&args.grading, args.rng, &args.seed, args.width)?;
    let draws = source.next_draws(args.count)?;
    let file = DrawsFile::new(source.origin().clone(), draws);
    write_output(
        &Output::from_option(args.output),
        draws_to_json(&file).as_bytes(),
    )?;
    Ok(ExitCode::SUCCESS)
}
