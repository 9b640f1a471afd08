//! `grainpack pack`: form a packing with one strategy, or replay a packing one disk at a time.

use std::path::Path;
use std::process::ExitCode;

use grainpack::analysis::{default_contact_tolerance, detect_contacts};
use grainpack::deposition::{
    deposit_with, replay, Deposition, EnvelopeParams, Method, RigidBodyParams, RollingParams,
    StopRule, Strategy, StrategyKind, StrategyParams, MAX_PARTICLES,
};
use grainpack::deposition::{radii_of, LammpsDepositionParams};
use grainpack::error::Error;
use grainpack::io::command_line::{as_flag, Content, Output};
use grainpack::io::{
    packing_to_lammps, packing_to_vtk, read_packing, write_packing_csv, write_packing_json,
};
use grainpack::packing::{scaled_discards, BoxSpec, StopReason};
use grainpack::Mm;

use crate::cli::{PackArgs, PackingFormat};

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
    if args.contacts && args.format == PackingFormat::Csv {
        return Err(Error::command_line(
            "--contacts",
            "the CSV format has no contacts (x,y,r per disk); use --format json",
        )
        .into());
    }
    if let Some(path) = &args.replay {
        let mut strategy = strategy(&args, &params(&args))?;
        let Some(fixed) = strategy.fixed_pile() else {
            let (flag, what) = match args.method {
                Method::Lammps => ("--method", "lammps moves its pile, so it"),
                _ => ("--pile", "dynamic"),
            };
            return Err(Error::command_line(
                flag,
                format!("{what} cannot be used with --replay, which holds the file's pile fixed"),
            )
            .into());
        };
        return run_replay(&args, fixed, path, &output);
    }
    let (mut input, width) = super::open_draws(&args.draws, args.box_args.width)?;
    let mut params = params(&args);
    if args.method == Method::Lammps {
        // LAMMPS' contact model is made for the run's radii: the grading's, else the draws'.
        let radii = match &input.origin {
            Some(origin) => radii_of(origin.grading.classes.iter().map(|c| c.diameter)),
            None => {
                let draws: Vec<_> = input.draws.by_ref().collect::<Result<_, _>>()?;
                let radii = radii_of(draws.iter().map(|d| d.diameter));
                input.draws = Box::new(draws.into_iter().map(Ok));
                radii
            }
        };
        if let Some((r_min, r_max)) = radii {
            params.lammps.r_min = r_min;
            params.lammps.r_max = r_max;
        }
    }
    let mut strategy = strategy(&args, &params)?;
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
    // Long runs (a tall box, tiny disks) show how far they are: a count of the disks kept (of
    // --max-particles when given) on a terminal, a heartbeat line off one.
    let progress = super::progress_bar::on_terminal();
    progress.start_counting("packing", args.box_args.max_particles, "disks");
    // Counted in disks kept (not trials, which include the discarded ones), to meet
    // --max-particles.
    let deposited = deposit_with(
        &mut strategy,
        &box_spec,
        input.draws,
        &stop_rule,
        &mut |trial| {
            if trial.kept {
                progress.tick();
            }
        },
    );
    progress.finish();
    let mut packing = deposited?.packing;
    if let Some(run) = packing.run.as_mut() {
        run.draws = input.origin;
        run.draws_file = input.draws_file;
    }
    if args.contacts {
        let tolerance = default_contact_tolerance(&packing);
        packing.contacts =
            Some(detect_contacts(&packing, tolerance).map_err(|e| as_flag(e, "--contacts"))?);
        packing.contact_tolerance = Some(tolerance);
    }
    let stopped_at_limit = packing
        .run
        .as_ref()
        .is_some_and(|r| r.stop_reason == StopReason::MaxParticles);
    if stopped_at_limit && args.box_args.max_particles.is_none() {
        say!(
            "warning: stopped at {MAX_PARTICLES} disks, the most a packing may hold (see --max-particles)"
        );
    }
    if !packing.unsettled.is_empty() {
        let limit = match args.method {
            Method::Lammps => "--time-limit",
            _ => "--max-steps",
        };
        say!(
            "warning: {} disk(s) did not come to rest within {limit} ({}); recorded in \"unsettled\"",
            packing.unsettled.len(),
            packing.labels_of_draws(&packing.unsettled)
        );
    }
    // VTK draws the contacts as lines: the file's own, else detected at the default tolerance.
    let vtk_contacts = match (args.format, &packing.contacts) {
        (PackingFormat::Vtk, None) => Some(
            detect_contacts(&packing, default_contact_tolerance(&packing))
                .map_err(|e| as_flag(e, "--format"))?,
        ),
        _ => None,
    };
    if output == Output::Stdout {
        use std::io::IsTerminal;
        grainpack::io::command_line::check_terminal_output(
            packing.particles.len(),
            std::io::stdout().is_terminal(),
        )?;
    }
    let format = args.format;
    let write = |w: &mut dyn std::io::Write| match format {
        PackingFormat::Json => write_packing_json(&packing, w),
        PackingFormat::Csv => write_packing_csv(&packing, w),
        PackingFormat::Vtk => {
            let contacts = vtk_contacts
                .as_ref()
                .or(packing.contacts.as_ref())
                .expect("detected above when the file has none");
            w.write_all(packing_to_vtk(&packing, contacts).as_bytes())
        }
        PackingFormat::Lammps => w.write_all(packing_to_lammps(&packing).as_bytes()),
    };
    super::write_contents(&[("--output", &output, Content::Streamed(&write))])?;
    Ok(ExitCode::SUCCESS)
}

/// Checks that `--dx` gives at most [`grainpack::deposition::MAX_GRID_POINTS`] across a box of
/// `width`.
fn check_grid(args: &PackArgs, width: Mm) -> grainpack::error::Result<()> {
    match args.method {
        Method::Envelope => params(args).envelope.check_grid(width),
        _ => Ok(()),
    }
}

/// The strategies' parameters, the defaults but for the flags given.
fn params(args: &PackArgs) -> StrategyParams {
    let defaults = StrategyParams::default();
    StrategyParams {
        envelope: EnvelopeParams {
            dx: args.dx.unwrap_or(defaults.envelope.dx),
        },
        rigid_body: RigidBodyParams {
            friction: args.friction.unwrap_or(defaults.rigid_body.friction),
            pile: args.pile.unwrap_or(defaults.rigid_body.pile),
            max_steps: args.max_steps.unwrap_or(defaults.rigid_body.max_steps),
            ..defaults.rigid_body
        },
        rolling: RollingParams {
            roll_off: args.roll_off.unwrap_or(defaults.rolling.roll_off),
            max_events: args.max_events.unwrap_or(defaults.rolling.max_events),
            ..defaults.rolling
        },
        lammps: LammpsDepositionParams {
            friction: args.friction.unwrap_or(defaults.lammps.friction),
            time_limit: args.time_limit.unwrap_or(defaults.lammps.time_limit),
            ..defaults.lammps
        },
    }
}

fn strategy(args: &PackArgs, params: &StrategyParams) -> grainpack::error::Result<Strategy> {
    // Each strategy's own flags, refused with the others.
    let own: &[(&'static str, bool, &[Method])] = &[
        ("--dx", args.dx.is_some(), &[Method::Envelope]),
        ("--reference", args.reference, &[Method::Envelope]),
        (
            "--friction",
            args.friction.is_some(),
            &[Method::Rapier, Method::Lammps],
        ),
        ("--pile", args.pile.is_some(), &[Method::Rapier]),
        ("--max-steps", args.max_steps.is_some(), &[Method::Rapier]),
        ("--time-limit", args.time_limit.is_some(), &[Method::Lammps]),
        ("--roll-off", args.roll_off.is_some(), &[Method::Rolling]),
        (
            "--max-events",
            args.max_events.is_some(),
            &[Method::Rolling],
        ),
    ];
    for &(flag, given, methods) in own {
        if given && !methods.contains(&args.method) {
            let names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
            let only = if names.len() == 1 { " only" } else { "" };
            return Err(Error::command_line(
                flag,
                format!("applies to --method {}{only}", names.join(" or ")),
            ));
        }
    }
    StrategyKind::of(args.method, params.rigid_body.pile, args.reference).build(params)
}

/// `pack --replay FILE`: the one-step cross-check, written as a replay report.
fn run_replay(
    args: &PackArgs,
    strategy: &mut dyn Deposition,
    path: &Path,
    output: &Output,
) -> anyhow::Result<ExitCode> {
    let packing = read_packing(path)?;
    check_grid(args, packing.box_spec.width)?;
    let report = replay(strategy, &packing)?;
    say!(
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
