//! `grainpack forces`: contact forces of a packing under self-weight (JSON, CSV or VTK) and the
//! verdict: exit 0 when the pile can stand, 1 when it cannot, 2 on bad input.

use std::process::ExitCode;

use grainpack::io::{forces_to_csv, forces_to_json, forces_to_vtk, read_packing, Output};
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
    let text = match args.format {
        ForcesFormat::Json => forces_to_json(&result),
        ForcesFormat::Csv => forces_to_csv(&result),
        ForcesFormat::Vtk => forces_to_vtk(&packing, &result),
    };
    let verdict = format!("{}\n", result.summary.verdict);
    if output == Output::Stdout {
        super::write_outputs(&[("--output", &output, text.as_bytes())])?;
        // The verdict beside the data on stdout goes to stderr, where a lost line (a closed or
        // full stderr) costs nothing of the result.
        let _ = grainpack::io::write_stderr(&verdict);
    } else {
        // The verdict printed in the same all-or-none write: a stdout that fails puts the file
        // back as it was.
        super::write_outputs(&[
            ("--output", &output, text.as_bytes()),
            ("standard output", &Output::Stdout, verdict.as_bytes()),
        ])?;
    }
    Ok(if result.summary.feasible {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
