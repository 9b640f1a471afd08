//! The command line's names of the library's parameters: the flag that sets each, or, for one
//! no flag sets, a description.

use crate::error::Error;
use crate::parameter::Parameter;

/// The flag that sets `parameter` (`--max-discards`), or a description of one no flag sets
/// (`rigid-body parameter dt`, `FILE` for the packing file a command reads).
pub fn flag(parameter: Parameter) -> &'static str {
    match parameter {
        Parameter::Width => "--width",
        Parameter::Height => "--height",
        Parameter::Overfill => "--overfill",
        Parameter::MaxDiscards => "--max-discards",
        Parameter::MaxParticles => "--max-particles",
        Parameter::Seed => "--seed",
        Parameter::Grading => "--grading",
        Parameter::Method => "--method",
        Parameter::Strategy => "strategy",
        Parameter::Dx => "--dx",
        Parameter::RollingContactTolerance => "contact_tolerance",
        Parameter::AngleTolerance => "angle_tolerance",
        Parameter::MinDrop => "min_drop",
        Parameter::MaxEvents => "--max-events",
        Parameter::Pile => "--pile",
        Parameter::Dt => "rigid-body parameter dt",
        Parameter::ContactHz => "rigid-body parameter contact_hz",
        Parameter::ContactDampingRatio => "rigid-body parameter contact_damping_ratio",
        Parameter::LinearDamping => "rigid-body parameter linear_damping",
        Parameter::Friction => "--friction",
        Parameter::WallFriction => "--wall-friction",
        Parameter::SettleDistance => "rigid-body parameter settle_distance",
        Parameter::SettleSpeed => "rigid-body parameter settle_speed",
        Parameter::ReleaseGap => "rigid-body parameter release_gap",
        Parameter::CrestNudge => "rigid-body parameter crest_nudge",
        Parameter::WakeThreshold => "rigid-body parameter wake_threshold",
        Parameter::SleepSpeed => "rigid-body parameter sleep_speed",
        Parameter::Substeps => "rigid-body parameter substeps",
        Parameter::SettleWindow => "rigid-body parameter settle_window",
        Parameter::MaxSteps => "--max-steps",
        Parameter::TimeLimit => "--time-limit",
        Parameter::Threshold => "--threshold",
        Parameter::Nudge => "--nudge",
        Parameter::Ranks => "--ranks",
        Parameter::LammpsOverlap => "LAMMPS parameter overlap",
        Parameter::LammpsDampingRatio => "LAMMPS parameter damping_ratio",
        Parameter::LammpsDrag => "LAMMPS parameter drag",
        Parameter::LammpsSettleWindow => "LAMMPS parameter settle_window",
        Parameter::LammpsSettleDistance => "LAMMPS parameter settle_distance",
        Parameter::LammpsSettleSpeed => "LAMMPS parameter settle_speed",
        Parameter::LammpsStepsPerContact => "LAMMPS parameter steps_per_contact",
        Parameter::LammpsReleaseGap => "LAMMPS parameter release_gap",
        Parameter::LammpsRMin => "LAMMPS parameter r_min",
        Parameter::LammpsRMax => "LAMMPS parameter r_max",
        Parameter::Density => "--density",
        Parameter::Tolerance => "--tolerance",
        Parameter::ContactTolerance => "--contact-tolerance",
        Parameter::MaxIterations => "ForceParams::max_iterations",
        Parameter::LeastFriction => "--least-friction",
        Parameter::Window => "--window",
        Parameter::Packing => "FILE",
    }
}

/// `error` as the command line prints it: each parameter written as its [`flag`]
/// (`--dx: must be …`, `… (--width 250)`).
pub fn flag_message(error: &Error) -> String {
    error.naming(|p| flag(p).to_string())
}

/// `error` restated about the value given under `flag`, when a command passes one flag's value
/// on as a library parameter of another name (`pack --contacts TOL` as `detect_contacts`'
/// `tolerance`); other errors pass unchanged.
pub fn as_flag(error: Error, flag_name: &'static str) -> Error {
    match error {
        Error::InvalidParameter { reason, .. } => {
            Error::command_line(flag_name, reason.naming(|p| flag(p).to_string()))
        }
        other => other,
    }
}
