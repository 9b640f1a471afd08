//! `grainpack check`: the geometric verdict (exit 0 ok, 1 not).

use std::process::ExitCode;

use grainpack::error::Error;
use grainpack::io::read_packing;
use grainpack::validate::check_geometry;

use crate::cli::CheckArgs;

pub fn run(args: CheckArgs) -> anyhow::Result<ExitCode> {
    if !(args.tolerance.is_finite() && args.tolerance >= 0.0) {
        return Err(Error::flag(
            "--tolerance",
            format!(
                "must be a non-negative number of mm, got {}",
                args.tolerance
            ),
        )
        .into());
    }
    let packing = read_packing(&args.file)?;
    let report = check_geometry(&packing, args.tolerance);
    println!("{}", report.verdict());
    Ok(if report.passes() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
