//! `grainpack compare`: run a scenario and write its report.

use std::path::Path;
use std::process::ExitCode;

use grainpack::compare::{run_scenario, Progress, Scenario, BUILT_IN_OUTPUT, DEFAULT_SCENARIO};
use grainpack::error::Error;
use grainpack::io::{check_report_folder, Output};
use grainpack::report::{comparison_files, write_comparison};

use crate::cli::CompareArgs;

pub fn run(args: CompareArgs) -> anyhow::Result<ExitCode> {
    // In the repository the committed scenario (and report folder); elsewhere the same scenario
    // built into the binary, reporting to ./grainpack-paper.
    let path = match &args.scenario {
        Some(path) => Some(path.as_path()),
        None => Some(Path::new(DEFAULT_SCENARIO)).filter(|p| p.is_file()),
    };
    let scenario = match path {
        Some(path) => Scenario::load(path)?,
        None => {
            eprintln!(
                "grainpack: no {DEFAULT_SCENARIO} here: running the built-in paper scenario into {BUILT_IN_OUTPUT}/"
            );
            Scenario::built_in()
        }
    };
    let output = args.output.unwrap_or_else(|| scenario.output_dir());
    check_report_outputs(&scenario, path, &output)?;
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

/// Before any work: the report folder can be swapped in whole, and none of the files the report
/// writes is the scenario file (`None`: built in) or one of its grading files.
fn check_report_outputs(
    scenario: &Scenario,
    path: Option<&Path>,
    dir: &Path,
) -> grainpack::error::Result<()> {
    check_report_folder("--output", dir)?;
    let gradings: Vec<std::path::PathBuf> = scenario
        .gradings
        .iter()
        .chain([&scenario.sweep.grading, &scenario.boundary.grading])
        .filter(|g| grainpack::grading::Grading::preset(g).is_none())
        .map(|g| scenario.base_dir.join(g))
        .collect();
    let mut inputs: Vec<&Path> = path.into_iter().collect();
    inputs.extend(gradings.iter().map(|g| g.as_path()));
    let outputs: Vec<Output> = comparison_files(scenario)
        .iter()
        .map(|name| Output::File(dir.join(name)))
        .collect();
    let flags: Vec<super::OutputFlag> = outputs.iter().map(|o| ("--output", o)).collect();
    super::check_not_inputs(&flags, &inputs)
}
