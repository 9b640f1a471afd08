//! `grainpack sample`: write a draws file.

use std::process::ExitCode;

use grainpack::draws::DrawsFile;
use grainpack::io::command_line::{Content, Output};
use grainpack::io::write_draws_json;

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
    // Streamed: 10⁷ draws are 715 MB of text.
    let write = |w: &mut dyn std::io::Write| write_draws_json(&file, w);
    super::write_contents(&[("--output", &output, Content::Streamed(&write))])?;
    Ok(ExitCode::SUCCESS)
}
