//! `grainpack forces`: contact forces of a packing under self-weight (JSON, CSV or VTK) and the
//! verdict: exit 0 when the pile can stand, 1 when it cannot, 2 on bad input.

use std::process::ExitCode;

use grainpack::io::command_line::{Content, Output};
use grainpack::io::{read_packing, write_forces_csv, write_forces_json, write_forces_vtk};
use grainpack::statics::{forces, ForceParams};

use crate::cli::{ForcesArgs, ForcesFormat};

pub fn run(args: ForcesArgs) -> anyhow::Result<ExitCode> {
    let params = ForceParams {
        friction: args.friction,
        wall_friction: args.wall_friction,
        least_friction: args.least_friction,
        density: args.density,
        tolerance: args.tolerance,
        ..ForceParams::default()
    };
    params.validate()?;
    let output = Output::from_option(args.output);
    super::check_outputs(&[("--output", &output)], &[&args.file])?;
    let packing = read_packing(&args.file)?;
    let result = forces(&packing, &params)?;
    let format = args.format;
    // Streamed: a 10⁶-disk pile's forces are 840 MB of JSON that need not be held in memory.
    let write = |w: &mut dyn std::io::Write| match format {
        ForcesFormat::Json => write_forces_json(&result, w),
        ForcesFormat::Csv => write_forces_csv(&result, w),
        ForcesFormat::Vtk => write_forces_vtk(&packing, &result, w),
    };
    let data = ("--output", &output, Content::Streamed(&write));
    let verdict = format!("{}\n", result.summary.verdict);
    if output == Output::Stdout {
        super::write_contents(&[data])?;
        // The verdict beside the data on stdout goes to stderr, where a lost line (a closed or
        // full stderr) costs nothing of the result.
        let _ = grainpack::io::command_line::write_stderr(&verdict);
    } else {
        // The verdict printed in the same all-or-none write: a stdout that fails puts the file
        // back as it was.
        super::write_contents(&[
            data,
            (
                "standard output",
                &Output::Stdout,
                Content::Bytes(verdict.as_bytes()),
            ),
        ])?;
    }
    Ok(if result.summary.feasible {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
