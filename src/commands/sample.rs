//! `grainpack sample`: write a draws file.

use std::process::ExitCode;

use grainpack::draws::DrawsFile;
use grainpack::io::{draws_to_json, Output};

use crate::cli::SampleArgs;

pub fn run(args: SampleArgs) -> anyhow::Result<ExitCode> {
    let output = Output::from_option(args.output);
    let inputs: Vec<&std::path::Path> = super::grading_file(Some(&args.grading))
        .into_iter()
        .collect();
    super::check_outputs(&[("--output", &output)], &inputs)?;
    let mut source = super::draw_source(&args.grading, args.rng, &args.seed, args.width)?;
    let draws = source.next_draws(args.count)?;
    let file = DrawsFile::new(source.origin().clone(), draws);
    super::write_outputs(&[("--output", &output, draws_to_json(&file).as_bytes())])?;
    Ok(ExitCode::SUCCESS)
}
