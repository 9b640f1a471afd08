//! `grainpack pack`: form a packing with one strategy, or replay a packing one disk at a time.

use std::path::Path;
use std::process::ExitCode;

use grainpack::analysis::{default_contact_tolerance, detect_contacts};
use grainpack::deposition::{
    deposit, replay, Deposition, EnvelopeDeposition, EnvelopeParams, PileMode, RigidBodyDeposition,
    RigidBodyParams, StopRule,
};
use grainpack::error::{num, Error};
use grainpack::io::{
    packing_to_csv, packing_to_json, packing_to_lammps, packing_to_vtk, read_packing, Output,
};
use grainpack::packing::{scaled_discards, BoxSpec};
use grainpack::Mm;

use crate::cli::{Method, PackArgs, PackingFormat};

pub fn run(args: PackArgs) -> anyhow::Result<ExitCode> {
    let output = Output::from_option(args.output.clone());
    let inputs: Vec<&Path> = [
        args.replay.as_deref(),
        args.draws.draws.as_deref(),
        super::grading_file(args.draws.grading.as_deref()),
    ]
    .into_iter()
    .flatten()
    .collect();
    super::check_outputs(&[("--output", &output)], &inputs)?;
    let mut strategy = strategy(&args)?;
    if let Some(path) = &args.replay {
        return run_replay(&args, strategy.as_mut(), path, &output);
    }
    let (input, width) = super::open_draws(&args.draws, args.box_args.width)?;
    let box_spec = BoxSpec {
        width,
        height: args.box_args.height,
        overfill: args.box_args.overfill,
    };
    box_spec.validate()?;
    check_grid(&args, width)?;
    // The paper's 10 discards fill its 250 mm box; a wider box gets proportionally more, as the
    // report's boundary study does, or it stops half empty.
    let paper = (StopRule::default().max_discards, BoxSpec::default().width);
    let max_discards = args.box_args.max_discards.unwrap_or_else(|| {
        if width > paper.1 {
            scaled_discards(paper.0, paper.1, width).min(crate::cli::MAX_DISCARDS as usize)
        } else {
            paper.0
        }
    });
    let stop_rule = StopRule {
        max_discards,
        max_particles: args.box_args.max_particles,
    };
    let mut packing = deposit(strategy.as_mut(), box_spec, input.draws, &stop_rule)?;
    if let Some(run) = packing.run.as_mut() {
        run.draws = input.origin;
        run.draws_file = input.draws_file;
    }
    if args.contacts {
        let tolerance = default_contact_tolerance(&packing);
        packing.contacts = Some(detect_contacts(&packing, tolerance));
        packing.contact_tolerance = Some(tolerance);
    }
    if !packing.unsettled.is_empty() {
        eprintln!(
            "warning: {} disk(s) did not come to rest within --max-steps ({}); recorded in \"unsettled\"",
            packing.unsettled.len(),
            packing.labels_of_draws(&packing.unsettled)
        );
    }
    let text = match args.format {
        PackingFormat::Json => packing_to_json(&packing),
        PackingFormat::Csv => packing_to_csv(&packing),
        PackingFormat::Vtk => {
            let detected;
            let contacts = match &packing.contacts {
                Some(c) => c,
                None => {
                    detected = detect_contacts(&packing, default_contact_tolerance(&packing));
                    &detected
                }
            };
            packing_to_vtk(&packing, contacts)
        }
        PackingFormat::Lammps => packing_to_lammps(&packing),
    };
    super::write_outputs(&[("--output", &output, text.as_bytes())])?;
    Ok(ExitCode::SUCCESS)
}

/// The most grid points the envelope may have across the box: each disk scans them all, so a
/// tiny `--dx` would run for hours.
pub const MAX_GRID_POINTS: f64 = 1e6;

/// Checks that `--dx` gives at most [`MAX_GRID_POINTS`] across a box of `width`.
fn check_grid(args: &PackArgs, width: Mm) -> grainpack::error::Result<()> {
    let dx = match args.method {
        Method::Envelope => args.dx.unwrap_or(grainpack::deposition::DEFAULT_DX),
        Method::Rapier => return Ok(()),
    };
    if width / dx > MAX_GRID_POINTS {
        return Err(Error::flag(
            "--dx",
            format!(
                "{} mm puts more than {} grid points across the {} mm box; use --dx {} or more",
                num(dx),
                num(MAX_GRID_POINTS),
                num(width),
                num(width / MAX_GRID_POINTS)
            ),
        ));
    }
    Ok(())
}

fn strategy(args: &PackArgs) -> grainpack::error::Result<Box<dyn Deposition>> {
    Ok(match args.method {
        Method::Envelope => {
            for (flag, given) in [
                ("--friction", args.friction.is_some()),
                ("--pile", args.pile.is_some()),
                ("--max-steps", args.max_steps.is_some()),
            ] {
                if given {
                    return Err(Error::flag(flag, "applies to --method rapier only"));
                }
            }
            let dx = args.dx.unwrap_or(grainpack::deposition::DEFAULT_DX);
            Box::new(EnvelopeDeposition::new(EnvelopeParams { dx })?)
        }
        Method::Rapier => {
            if args.dx.is_some() {
                return Err(Error::flag("--dx", "applies to --method envelope only"));
            }
            let defaults = RigidBodyParams::default();
            Box::new(RigidBodyDeposition::new(RigidBodyParams {
                friction: args.friction.unwrap_or(defaults.friction),
                pile: args.pile.unwrap_or(defaults.pile),
                max_steps: args.max_steps.unwrap_or(defaults.max_steps),
                ..defaults
            })?)
        }
    })
}

/// `pack --replay FILE`: the one-step cross-check, written as a replay report.
fn run_replay(
    args: &PackArgs,
    strategy: &mut dyn Deposition,
    path: &Path,
    output: &Output,
) -> anyhow::Result<ExitCode> {
    if args.pile == Some(PileMode::Dynamic) {
        return Err(Error::flag(
            "--pile",
            "dynamic cannot be used with --replay, which holds the file's pile fixed",
        )
        .into());
    }
    let packing = read_packing(path)?;
    check_grid(args, packing.box_spec.width)?;
    let report = replay(strategy, &packing)?;
    eprintln!(
        "replay of {} ({}) by {}: {}",
        path.display(),
        report.reference_method,
        report.method,
        report.summary.line()
    );
    let mut text = serde_json::to_string_pretty(&report)?;
    text.push('\n');
    super::write_outputs(&[("--output", output, text.as_bytes())])?;
    Ok(ExitCode::SUCCESS)
}
