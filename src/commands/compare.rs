//! `grainpack compare`: run a scenario and write its report.

use std::process::ExitCode;

use std::path::Path;

use grainpack::compare::{run_scenario, Progress, Scenario, BUILT_IN_OUTPUT, DEFAULT_SCENARIO};
use grainpack::error::Error;
use grainpack::report::write_comparison;

use crate::cli::CompareArgs;

pub fn run(args: CompareArgs) -> anyhow::Result<ExitCode> {
    let scenario = match &args.scenario {
        Some(path) => Scenario::load(path)?,
        // In the repository the committed scenario (and report folder); elsewhere the same
        // scenario built into the binary, reporting to ./grainpack-paper.
        None if Path::new(DEFAULT_SCENARIO).is_file() => {
            Scenario::load(Path::new(DEFAULT_SCENARIO))?
        }
        None => {
            eprintln!(
                "grainpack: no {DEFAULT_SCENARIO} here: running the built-in paper scenario into {BUILT_IN_OUTPUT}/"
            );
            Scenario::built_in()
        }
    };
    let output = args.output.unwrap_or_else(|| scenario.output_dir());
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::flag("--threads", e.to_string()))?;
    let progress = Progress::for_stderr();
    let comparison = pool.install(|| run_scenario(&scenario, &progress))?;
    write_comparison(&comparison, &output)?;
    eprintln!(
        "wrote {} ({:.1} s on {threads} thread{})",
        output.join("report.md").display(),
        comparison.timings.total_seconds,
        if threads == 1 { "" } else { "s" }
    );
    Ok(ExitCode::SUCCESS)
}
