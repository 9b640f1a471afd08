//! `grainpack compare`: run a scenario and write its report.

use std::process::ExitCode;

use grainpack::compare::scaling::{run_scaling, ScalingScenario};
use grainpack::compare::{run_scenario, Progress, Scenario, DEFAULT_SCENARIO};
use grainpack::error::Error;
use grainpack::report::{write_comparison, write_scaling};

use crate::cli::CompareArgs;

pub fn run(args: CompareArgs) -> anyhow::Result<ExitCode> {
    let path = args.scenario.unwrap_or_else(|| DEFAULT_SCENARIO.into());
    if ScalingScenario::is_scaling_file(&path) {
        return run_scaling_study(&path, args.output, args.threads);
    }
    let scenario = Scenario::load(&path)?;
    let output = args.output.unwrap_or_else(|| scenario.output_dir());
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::flag("--threads", e.to_string()))?;
    let progress = Progress::on_terminal();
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

/// A scaling scenario (one with a `[scaling]` table): its runs are timed one at a time on this
/// thread, so `--threads` does not apply.
fn run_scaling_study(
    path: &std::path::Path,
    output: Option<std::path::PathBuf>,
    threads: Option<usize>,
) -> anyhow::Result<ExitCode> {
    if threads.is_some() {
        return Err(Error::flag(
            "--threads",
            "does not apply to a scaling scenario, whose runs are timed one at a time",
        )
        .into());
    }
    let scenario = ScalingScenario::load(path)?;
    let output = output.unwrap_or_else(|| scenario.output_dir());
    let exe = std::env::current_exe()?;
    let report = run_scaling(&scenario, &exe, &Progress::on_terminal())?;
    write_scaling(&report, &output)?;
    eprintln!(
        "wrote {} ({:.0} s)",
        output.join("report.md").display(),
        report.total_wall_seconds
    );
    Ok(ExitCode::SUCCESS)
}
