//! `grainpack compare`: run a scenario and write its report.

use grainpack::Parameter;
use std::path::Path;
use std::process::ExitCode;

use grainpack::compare::scaling::{run_scaling, ScalingScenario};
use grainpack::compare::{run_scenario, Scenario, BUILT_IN_OUTPUT, DEFAULT_SCENARIO};
use grainpack::error::Error;
use grainpack::io::command_line::{check_not_inputs, check_report_folder, Output};
use grainpack::io::read_text;
use grainpack::report::{comparison_files, write_comparison, write_scaling, SCALING_FILES};

use crate::cli::CompareArgs;

pub fn run(args: CompareArgs) -> anyhow::Result<ExitCode> {
    // In the repository the committed scenario (and report folder); elsewhere the same scenario
    // built into the binary, reporting to ./grainpack-paper.
    let path = match &args.scenario {
        Some(path) => Some(path.as_path()),
        None => Some(Path::new(DEFAULT_SCENARIO)).filter(|p| p.is_file()),
    };
    // Read once, capped: the scenario may be a FIFO or `<(cat s.toml)`, readable only once.
    let mut scenario = match path {
        Some(path) => {
            let text = read_text(path)?;
            if ScalingScenario::is_scaling_toml(&text) {
                let scenario = ScalingScenario::from_toml(&text, path)?;
                if args.friction.is_some() {
                    return Err(Error::invalid(
                        Parameter::Friction,
                        "does not apply to a scaling scenario, which has no friction axis",
                    )
                    .into());
                }
                return run_scaling_study(path, scenario, args.output, args.threads);
            }
            Scenario::from_toml(&text, path)?
        }
        None => {
            say!(
                "grainpack: no {DEFAULT_SCENARIO} here: running the built-in paper scenario into {BUILT_IN_OUTPUT}/"
            );
            Scenario::built_in()
        }
    };
    if let Some(values) = args.friction {
        scenario.set_friction(values)?;
    }
    let output = args.output.unwrap_or_else(|| scenario.output_dir());
    let inputs = scenario_inputs(&scenario, path);
    let inputs: Vec<&Path> = inputs.iter().map(|p| p.as_path()).collect();
    check_report_outputs(&comparison_files(&scenario), &inputs, &output)?;
    let threads = match args.threads {
        Some(n) => n,
        None => threads_from_env()?
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::command_line("--threads", e.to_string()))?;
    let progress = super::progress_bar::for_stderr();
    let comparison = pool.install(|| run_scenario(&scenario, &progress))?;
    write_comparison(&comparison, &output)?;
    say!(
        "wrote {} ({:.1} s on {threads} thread{})",
        output.join("report.md").display(),
        comparison.timings.total_seconds,
        if threads == 1 { "" } else { "s" }
    );
    Ok(ExitCode::SUCCESS)
}

/// `RAYON_NUM_THREADS`, honoured as rayon's global pool would when `--threads` is not given: an
/// integer 1-256, or 0, unset or empty (blank) for every core (`None`), as rayon reads it;
/// anything else is refused by name.
fn threads_from_env() -> anyhow::Result<Option<usize>> {
    let Some(value) = std::env::var_os("RAYON_NUM_THREADS") else {
        return Ok(None);
    };
    if value.to_str().is_some_and(|v| v.trim().is_empty()) {
        return Ok(None);
    }
    match value.to_str().and_then(|v| v.trim().parse::<u64>().ok()) {
        Some(0) => Ok(None),
        Some(n) if n <= crate::cli::MAX_THREADS => Ok(Some(n as usize)),
        // An environment variable, not a flag: named as it is spelt, without `--`.
        _ => Err(anyhow::anyhow!(
            "RAYON_NUM_THREADS: must be a thread count 0-{} (0: every core), got {:?}",
            crate::cli::MAX_THREADS,
            value.to_string_lossy()
        )),
    }
}

/// A scaling scenario (one with a `[scaling]` table): its runs are timed one at a time on this
/// thread, so `--threads` does not apply.
fn run_scaling_study(
    path: &Path,
    scenario: ScalingScenario,
    output: Option<std::path::PathBuf>,
    threads: Option<usize>,
) -> anyhow::Result<ExitCode> {
    if threads.is_some() {
        return Err(Error::command_line(
            "--threads",
            "does not apply to a scaling scenario, whose runs are timed one at a time",
        )
        .into());
    }
    let output = output.unwrap_or_else(|| scenario.output_dir());
    let names: Vec<String> = SCALING_FILES.iter().map(|n| n.to_string()).collect();
    let gradings = scenario.grading_files();
    let inputs: Vec<&Path> = [path]
        .into_iter()
        .chain(gradings.iter().map(|p| p.as_path()))
        .collect();
    check_report_outputs(&names, &inputs, &output)?;
    let exe = std::env::current_exe()?;
    let run_command = |args: &[&str]| super::process::run_measured(&exe, args);
    let report = run_scaling(&scenario, &run_command, &super::progress_bar::for_stderr())?;
    write_scaling(&report, &output)?;
    say!(
        "wrote {} ({:.0} s)",
        output.join("report.md").display(),
        report.total_wall_seconds
    );
    Ok(ExitCode::SUCCESS)
}

/// The scenario file (`None`: built in) and its grading files: inputs no report file may be.
fn scenario_inputs(scenario: &Scenario, path: Option<&Path>) -> Vec<std::path::PathBuf> {
    let gradings = scenario
        .gradings
        .iter()
        .chain([
            &scenario.sweep.grading,
            &scenario.boundary.grading,
            &scenario.friction_axis.grading,
        ])
        .filter(|g| !grainpack::grading::Grading::is_preset(g))
        .map(|g| scenario.base_dir.join(g));
    path.map(Path::to_path_buf)
        .into_iter()
        .chain(gradings)
        .collect()
}

/// Before any work: the report folder `dir` can be swapped in whole, and none of the files
/// `names` the report writes there is one of `inputs`.
fn check_report_outputs(
    names: &[String],
    inputs: &[&Path],
    dir: &Path,
) -> grainpack::error::Result<()> {
    check_report_folder("--output", dir)?;
    let outputs: Vec<Output> = names
        .iter()
        .map(|name| Output::File(dir.join(name)))
        .collect();
    let flags: Vec<super::OutputFlag> = outputs.iter().map(|o| ("--output", o)).collect();
    check_not_inputs(&flags, inputs)
}
