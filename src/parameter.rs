//! The parameters a user sets, named by a type the library owns: an [`Error`](crate::Error)
//! about a value says which parameter ([`Error::parameter`](crate::Error::parameter)), and a
//! reason that cites another parameter ([`Reason`]) lets its reader name it: the library by its
//! field name (`max_discards`), the command line by its flag (`--max-discards`).

use std::fmt;

/// A parameter a user sets. It displays as its library name: the field that holds it
/// (`width` of [`BoxSpec`](crate::packing::BoxSpec), `max_discards` of
/// [`StopRule`](crate::packing::StopRule)), or the argument that takes it (`tolerance` of
/// [`detect_contacts`](crate::analysis::detect_contacts)). Two structs' fields of one name are
/// two variants (the rigid body's `settle_window`, LAMMPS' [`Parameter::LammpsSettleWindow`]).
/// New variants may come.
///
/// ```
/// use grainpack::prelude::*;
///
/// let rule = StopRule { max_discards: 0, max_particles: None };
/// let parameter = rule.validate().unwrap_err().parameter();
/// assert_eq!(parameter, Some(Parameter::MaxDiscards));
/// assert_eq!(Parameter::MaxDiscards.to_string(), "max_discards");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Parameter {
    /// The box's width W, mm ([`BoxSpec::width`](crate::packing::BoxSpec::width)).
    Width,
    /// The box's height H, mm ([`BoxSpec::height`](crate::packing::BoxSpec::height)).
    Height,
    /// The overfill ΔH above H, mm ([`BoxSpec::overfill`](crate::packing::BoxSpec::overfill)).
    Overfill,
    /// Discards in a row that stop a run
    /// ([`StopRule::max_discards`](crate::packing::StopRule::max_discards)).
    MaxDiscards,
    /// Kept disks that stop a run
    /// ([`StopRule::max_particles`](crate::packing::StopRule::max_particles)).
    MaxParticles,
    /// A random generator's seed ([`Seed`](crate::rng::Seed)).
    Seed,
    /// A grading: a preset's name or a grading file ([`Grading`](crate::grading::Grading)).
    Grading,
    /// A deposition method's name ([`Method`](crate::deposition::Method)).
    Method,
    /// A strategy's name ([`StrategyKind`](crate::deposition::StrategyKind)).
    Strategy,
    /// The envelope's grid spacing Δx, mm
    /// ([`EnvelopeParams::dx`](crate::deposition::EnvelopeParams::dx)).
    Dx,
    /// The rolling walk's contact tolerance, mm
    /// ([`RollingParams::contact_tolerance`](crate::deposition::RollingParams::contact_tolerance)).
    RollingContactTolerance,
    /// The rolling walk's angle tolerance, rad
    /// ([`RollingParams::angle_tolerance`](crate::deposition::RollingParams::angle_tolerance)).
    AngleTolerance,
    /// The rolling walk's least drop, mm
    /// ([`RollingParams::min_drop`](crate::deposition::RollingParams::min_drop)).
    MinDrop,
    /// The rolling walk's event limit
    /// ([`RollingParams::max_events`](crate::deposition::RollingParams::max_events)).
    MaxEvents,
    /// Whether a rigid-body pile is fixed or moving ([`PileMode`](crate::deposition::PileMode)).
    Pile,
    /// The rigid-body time step, s (`RigidBodyParams::dt`).
    Dt,
    /// The rigid-body contact stiffness, Hz (`RigidBodyParams::contact_hz`).
    ContactHz,
    /// The rigid-body contact damping ratio (`RigidBodyParams::contact_damping_ratio`).
    ContactDampingRatio,
    /// The rigid-body linear damping, 1/s (`RigidBodyParams::linear_damping`).
    LinearDamping,
    /// The Coulomb friction coefficient μ between disks (and with the floor and walls unless
    /// [`Parameter::WallFriction`] is given): a rigid-body or LAMMPS run's, a physics check's,
    /// a statics solve's, a comparison's list of them.
    Friction,
    /// The friction coefficient with the floor and walls, when it differs from
    /// [`Parameter::Friction`].
    WallFriction,
    /// The distance a rigid-body disk may move in the settle window and count as settled, mm
    /// (`RigidBodyParams::settle_distance`).
    SettleDistance,
    /// The speed under which a rigid-body disk counts as settled, mm/s
    /// (`RigidBodyParams::settle_speed`).
    SettleSpeed,
    /// The gap above the pile a rigid-body disk is released at, mm
    /// (`RigidBodyParams::release_gap`).
    ReleaseGap,
    /// The sideways nudge a rigid-body disk on a crest gets, mm
    /// (`RigidBodyParams::crest_nudge`).
    CrestNudge,
    /// The moving pile's wake threshold (`RigidBodyParams::wake_threshold`).
    WakeThreshold,
    /// The moving pile's sleep speed, mm/s (`RigidBodyParams::sleep_speed`).
    SleepSpeed,
    /// Rapier's substeps per time step (`RigidBodyParams::substeps`).
    Substeps,
    /// The steps a rigid-body disk must stay settled (`RigidBodyParams::settle_window`).
    SettleWindow,
    /// The rigid-body step limit per disk (`RigidBodyParams::max_steps`).
    MaxSteps,
    /// A LAMMPS run's or a physics check's simulated time limit, s.
    TimeLimit,
    /// The distance a disk may move in a physics check and count as stable, mm
    /// ([`PhysicsCheckParams::threshold`](crate::validate::PhysicsCheckParams::threshold)).
    Threshold,
    /// The sideways nudge each disk gets in a physics check, mm
    /// ([`PhysicsCheckParams::nudge`](crate::validate::PhysicsCheckParams::nudge)).
    Nudge,
    /// MPI ranks of a LAMMPS run ([`LammpsParams::ranks`](crate::lammps::LammpsParams::ranks)).
    Ranks,
    /// LAMMPS' contact overlap at rest, mm
    /// ([`LammpsParams::overlap`](crate::lammps::LammpsParams::overlap)).
    LammpsOverlap,
    /// LAMMPS' contact damping ratio
    /// ([`LammpsParams::damping_ratio`](crate::lammps::LammpsParams::damping_ratio)).
    LammpsDampingRatio,
    /// LAMMPS' drag, 1/s ([`LammpsParams::drag`](crate::lammps::LammpsParams::drag)).
    LammpsDrag,
    /// LAMMPS' settle window, s
    /// ([`LammpsParams::settle_window`](crate::lammps::LammpsParams::settle_window)).
    LammpsSettleWindow,
    /// LAMMPS' settle distance, mm
    /// ([`LammpsParams::settle_distance`](crate::lammps::LammpsParams::settle_distance)).
    LammpsSettleDistance,
    /// LAMMPS' settle speed, mm/s
    /// ([`LammpsParams::settle_speed`](crate::lammps::LammpsParams::settle_speed)).
    LammpsSettleSpeed,
    /// LAMMPS' time steps per contact duration
    /// ([`LammpsParams::steps_per_contact`](crate::lammps::LammpsParams::steps_per_contact)).
    LammpsStepsPerContact,
    /// The gap above the pile a LAMMPS disk is released at, mm
    /// ([`LammpsDepositionParams::release_gap`](crate::deposition::LammpsDepositionParams::release_gap)).
    LammpsReleaseGap,
    /// The smallest radius a LAMMPS pile is set up for, mm
    /// ([`LammpsDepositionParams::r_min`](crate::deposition::LammpsDepositionParams::r_min)).
    LammpsRMin,
    /// The largest radius a LAMMPS pile is set up for, mm
    /// ([`LammpsDepositionParams::r_max`](crate::deposition::LammpsDepositionParams::r_max)).
    LammpsRMax,
    /// The disks' density, kg/m³
    /// ([`ForceParams::density`](crate::statics::ForceParams::density)).
    Density,
    /// The gap within which two surfaces touch, mm: the argument of
    /// [`detect_contacts`](crate::analysis::detect_contacts) and
    /// [`check`](crate::validate::check), [`ForceParams::tolerance`](crate::statics::ForceParams::tolerance).
    Tolerance,
    /// The contact tolerance of [`analyze`](crate::analysis::analyze), mm.
    ContactTolerance,
    /// The statics solver's iteration limit
    /// ([`ForceParams::max_iterations`](crate::statics::ForceParams::max_iterations)).
    MaxIterations,
    /// Whether the statics searches for the least friction μ*
    /// ([`ForceParams::least_friction`](crate::statics::ForceParams::least_friction)).
    LeastFriction,
    /// The window a void ratio is measured in ([`Window`](crate::analysis::Window)).
    Window,
    /// The packing a function is given.
    Packing,
}

impl Parameter {
    /// Every parameter, in declaration order.
    pub const ALL: [Parameter; 51] = [
        Parameter::Width,
        Parameter::Height,
        Parameter::Overfill,
        Parameter::MaxDiscards,
        Parameter::MaxParticles,
        Parameter::Seed,
        Parameter::Grading,
        Parameter::Method,
        Parameter::Strategy,
        Parameter::Dx,
        Parameter::RollingContactTolerance,
        Parameter::AngleTolerance,
        Parameter::MinDrop,
        Parameter::MaxEvents,
        Parameter::Pile,
        Parameter::Dt,
        Parameter::ContactHz,
        Parameter::ContactDampingRatio,
        Parameter::LinearDamping,
        Parameter::Friction,
        Parameter::WallFriction,
        Parameter::SettleDistance,
        Parameter::SettleSpeed,
        Parameter::ReleaseGap,
        Parameter::CrestNudge,
        Parameter::WakeThreshold,
        Parameter::SleepSpeed,
        Parameter::Substeps,
        Parameter::SettleWindow,
        Parameter::MaxSteps,
        Parameter::TimeLimit,
        Parameter::Threshold,
        Parameter::Nudge,
        Parameter::Ranks,
        Parameter::LammpsOverlap,
        Parameter::LammpsDampingRatio,
        Parameter::LammpsDrag,
        Parameter::LammpsSettleWindow,
        Parameter::LammpsSettleDistance,
        Parameter::LammpsSettleSpeed,
        Parameter::LammpsStepsPerContact,
        Parameter::LammpsReleaseGap,
        Parameter::LammpsRMin,
        Parameter::LammpsRMax,
        Parameter::Density,
        Parameter::Tolerance,
        Parameter::ContactTolerance,
        Parameter::MaxIterations,
        Parameter::LeastFriction,
        Parameter::Window,
        Parameter::Packing,
    ];

    /// The library's name: the field or argument that holds it, snake_case (`max_discards`).
    pub const fn name(self) -> &'static str {
        match self {
            Parameter::Width => "width",
            Parameter::Height => "height",
            Parameter::Overfill => "overfill",
            Parameter::MaxDiscards => "max_discards",
            Parameter::MaxParticles => "max_particles",
            Parameter::Seed => "seed",
            Parameter::Grading => "grading",
            Parameter::Method => "method",
            Parameter::Strategy => "strategy",
            Parameter::Dx => "dx",
            Parameter::RollingContactTolerance | Parameter::ContactTolerance => "contact_tolerance",
            Parameter::AngleTolerance => "angle_tolerance",
            Parameter::MinDrop => "min_drop",
            Parameter::MaxEvents => "max_events",
            Parameter::Pile => "pile",
            Parameter::Dt => "dt",
            Parameter::ContactHz => "contact_hz",
            Parameter::ContactDampingRatio => "contact_damping_ratio",
            Parameter::LinearDamping => "linear_damping",
            Parameter::Friction => "friction",
            Parameter::WallFriction => "wall_friction",
            Parameter::SettleDistance | Parameter::LammpsSettleDistance => "settle_distance",
            Parameter::SettleSpeed | Parameter::LammpsSettleSpeed => "settle_speed",
            Parameter::ReleaseGap | Parameter::LammpsReleaseGap => "release_gap",
            Parameter::CrestNudge => "crest_nudge",
            Parameter::WakeThreshold => "wake_threshold",
            Parameter::SleepSpeed => "sleep_speed",
            Parameter::Substeps => "substeps",
            Parameter::SettleWindow | Parameter::LammpsSettleWindow => "settle_window",
            Parameter::MaxSteps => "max_steps",
            Parameter::TimeLimit => "time_limit",
            Parameter::Threshold => "threshold",
            Parameter::Nudge => "nudge",
            Parameter::Ranks => "ranks",
            Parameter::LammpsOverlap => "overlap",
            Parameter::LammpsDampingRatio => "damping_ratio",
            Parameter::LammpsDrag => "drag",
            Parameter::LammpsStepsPerContact => "steps_per_contact",
            Parameter::LammpsRMin => "r_min",
            Parameter::LammpsRMax => "r_max",
            Parameter::Density => "density",
            Parameter::Tolerance => "tolerance",
            Parameter::MaxIterations => "max_iterations",
            Parameter::LeastFriction => "least_friction",
            Parameter::Window => "window",
            Parameter::Packing => "packing",
        }
    }
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a value is refused ([`Error::InvalidParameter`](crate::Error::InvalidParameter),
/// [`Error::InvalidGrading`](crate::Error::InvalidGrading)): text that may cite parameters
/// (`use dx 0.5 or more`). It displays each cited parameter by its library name;
/// [`Reason::naming`] writes them as a reader names them (the command line: `use --dx 0.5 or
/// more`).
///
/// ```
/// use grainpack::{Parameter, Reason};
///
/// let reason = Reason::from("must be a count");
/// assert_eq!(reason.to_string(), "must be a count");
/// assert_eq!(reason.naming(|p| format!("--{p}")), "must be a count");
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Reason {
    parts: Vec<Part>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Part {
    Text(String),
    Cite(Parameter),
}

impl Reason {
    /// The text with each cited parameter written by `name`.
    pub fn naming(&self, name: impl Fn(Parameter) -> String) -> String {
        self.parts
            .iter()
            .map(|part| match part {
                Part::Text(text) => text.clone(),
                Part::Cite(p) => name(*p),
            })
            .collect()
    }

    /// The parameters the text cites, in order.
    pub fn cited(&self) -> impl Iterator<Item = Parameter> + '_ {
        self.parts.iter().filter_map(|part| match part {
            Part::Cite(p) => Some(*p),
            Part::Text(_) => None,
        })
    }

    /// The reason followed by `text`.
    pub(crate) fn then(mut self, text: impl Into<String>) -> Self {
        self.parts.push(Part::Text(text.into()));
        self
    }

    /// The reason followed by a citation of `parameter`.
    pub(crate) fn cite(mut self, parameter: Parameter) -> Self {
        self.parts.push(Part::Cite(parameter));
        self
    }
}

impl From<String> for Reason {
    fn from(text: String) -> Self {
        Reason {
            parts: vec![Part::Text(text)],
        }
    }
}

impl From<&str> for Reason {
    fn from(text: &str) -> Self {
        Reason::from(text.to_string())
    }
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.naming(|p| p.name().to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_lists_every_parameter_once_in_declaration_order() {
        for (i, p) in Parameter::ALL.iter().enumerate() {
            assert_eq!(*p as usize, i, "{p:?}");
        }
    }
}
