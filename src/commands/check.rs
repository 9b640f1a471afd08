//! `grainpack check`: the geometric verdict, or with `--physics` the stability verdict (exit 0
//! ok, 1 not).

use grainpack::Parameter;
use std::process::ExitCode;

use grainpack::error::Error;
use grainpack::io::command_line::Output;
use grainpack::validate::{check, check_physics, PhysicsCheckParams};

use crate::cli::CheckArgs;

pub fn run(args: CheckArgs) -> anyhow::Result<ExitCode> {
    if args.physics {
        return run_physics(args);
    }
    // The flag before the file, as every command checks its values before reading.
    Error::check_non_negative_mm(Parameter::Tolerance, args.tolerance)?;
    super::check_outputs(&[("standard output", &Output::Stdout)], &[&args.file])?;
    let packing = super::read_nonempty_packing(&args.file)?;
    let report = check(&packing, args.tolerance)?;
    super::print(&report.verdict())?;
    Ok(if report.passes() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn run_physics(args: CheckArgs) -> anyhow::Result<ExitCode> {
    if args.engine == crate::cli::PhysicsEngine::Rapier && args.ranks != 1 {
        return Err(Error::invalid(Parameter::Ranks, "applies to --engine lammps only").into());
    }
    let params = PhysicsCheckParams {
        engine: args.engine.into(),
        friction: args.friction,
        wall_friction: args.wall_friction,
        threshold: args.threshold,
        time_limit: args.time_limit,
        nudge: args.nudge,
        pile: args.pile.into(),
        lammps: grainpack::lammps::LammpsParams {
            ranks: args.ranks,
            ..Default::default()
        },
        ..PhysicsCheckParams::default()
    };
    params.validate()?;
    let output = args.output.map(|path| Output::from_option(Some(path)));
    let outputs: Vec<super::OutputFlag> = output
        .iter()
        .map(|o| ("--output", o))
        .chain([("standard output", &Output::Stdout)])
        .collect();
    super::check_outputs(&outputs, &[&args.file])?;
    let packing = super::read_nonempty_packing(&args.file)?;
    let report = check_physics(&packing, &params)?;
    let verdict = format!("{}\n", report.verdict());
    match &output {
        Some(output) => {
            let mut text = serde_json::to_string_pretty(&report)?;
            text.push('\n');
            // One all-or-none write: a stdout that fails puts the file back as it was.
            super::write_outputs(&[
                ("--output", output, text.as_bytes()),
                ("standard output", &Output::Stdout, verdict.as_bytes()),
            ])?;
        }
        None => super::print(&verdict)?,
    }
    Ok(if report.passes() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
