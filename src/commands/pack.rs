//! `grainpack pack`: form a packing with one strategy.

use std::process::ExitCode;

use grainpack::deposition::{deposit, EnvelopeDeposition, EnvelopeParams, StopRule};
use grainpack::io::{packing_to_csv, packing_to_json, write_output, Output};
use grainpack::packing::BoxSpec;

use crate::cli::{Method, PackArgs, PackingFormat};

pub fn run(args: PackArgs) -> anyhow::Result<ExitCode> {
    let (input, width) = super::open_draws(&args.draws, args.box_args.width)?;
    let box_spec = BoxSpec {
        width,
        height: args.box_args.height,
        overfill: args.box_args.overfill,
    };
    box_spec.validate()?;
    let stop_rule = StopRule {
        max_discards: args.box_args.max_discards,
        max_particles: args.box_args.max_particles,
    };
    let mut strategy = match args.method {
        Method::Envelope => EnvelopeDeposition::new(EnvelopeParams { dx: args.dx })?,
    };
    let mut packing = deposit(&mut strategy, box_spec, input.draws, &stop_rule)?;
    if let Some(run) = packing.run.as_mut() {
        run.draws = input.origin;
        run.draws_file = input.draws_file;
    }
    let text = match args.format {
        PackingFormat::Json => packing_to_json(&packing),
        PackingFormat::Csv => packing_to_csv(&packing),
    };
    write_output(&Output::from_option(args.output), text.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
