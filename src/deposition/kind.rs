//! The one list of grainpack's strategies: what each is called, how it is built from its
//! parameters, and what its packings promise (contact tolerance, overlap bound). The command line,
//! the scenarios, the scaling study, the analysis and the report all name strategies through it,
//! so adding a strategy touches this file (and the strategy's own).

use crate::parameter::Parameter;
use serde::{Deserialize, Serialize};

use super::{
    Deposition, EnvelopeDeposition, EnvelopeParams, MovingPileDeposition, PileMode,
    RigidBodyDeposition, RigidBodyParams, RollingDeposition, RollingParams, DEFAULT_DX,
};
use super::{LammpsDeposition, LammpsDepositionParams};
use crate::error::{Error, Result};
use crate::lammps::ContactModel;
use crate::Mm;

/// Contact tolerance for packings whose disks touch to within solver accuracy (rigid-body
/// strategies, hand-built packings), mm: above the rigid-body overlap bound
/// ([`RIGID_BODY_OVERLAP_BOUND`]) with room for the settle threshold.
pub const DEFAULT_CONTACT_TOLERANCE: Mm = 0.05;

/// The deepest disk–disk overlap a rigid-body strategy with a fixed pile is held to, mm.
pub const RIGID_BODY_OVERLAP_BOUND: Mm = 0.02;

/// The deepest overlap of the exact strategies (the envelope, rolling), mm: rounding only.
pub const EXACT_OVERLAP_BOUND: Mm = 1e-9;

/// A deposition method: the family a packing file records as its `method` (`--method`; default
/// [`Method::Envelope`], the paper's).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Method {
    /// The paper's highest boundary line on a grid.
    #[default]
    Envelope,
    /// Rigid-body physics (rapier2d): each disk falls gently, as in water, until it rests.
    Rapier,
    /// Exact frictionless deposition in closed form: each disk falls and rolls on the fixed pile
    /// to a stable equilibrium (no lid, no soft contacts).
    Rolling,
    /// LAMMPS (soft Hooke contacts with friction): the moving pile, one disk at a time, every
    /// disk integrated until it rests; small scenes.
    Lammps,
}

impl Method {
    /// Every method, in `--method`'s order.
    pub const ALL: [Method; 4] = [
        Method::Envelope,
        Method::Rapier,
        Method::Rolling,
        Method::Lammps,
    ];

    /// The name files, `--method` and [`Deposition::name`] use.
    pub fn name(self) -> &'static str {
        match self {
            Method::Envelope => "envelope",
            Method::Rapier => "rapier",
            Method::Rolling => "rolling",
            Method::Lammps => "lammps",
        }
    }

    /// One line on what the method does (`--method`'s help).
    pub fn description(self) -> &'static str {
        match self {
            Method::Envelope => "The paper's highest boundary line on a grid",
            Method::Rapier => {
                "Rigid-body physics (rapier2d): each disk falls gently, as in water, until it rests"
            }
            Method::Rolling => {
                "Exact frictionless deposition in closed form: each disk falls and rolls on the \
                 fixed pile to a stable equilibrium (no lid, no soft contacts)"
            }
            Method::Lammps => {
                "LAMMPS: each disk falls onto the whole free pile (soft contacts, friction), \
                 which may rearrange; small scenes"
            }
        }
    }

    /// The strategy of this method with its default parameters.
    pub fn kind(self) -> StrategyKind {
        match self {
            Method::Envelope => StrategyKind::Envelope,
            Method::Rapier => StrategyKind::RapierFixed,
            Method::Rolling => StrategyKind::Rolling,
            Method::Lammps => StrategyKind::Lammps,
        }
    }

    /// The tolerance this method's packings' contacts are best detected with, mm, given the
    /// parameters the packing file records (`run.parameters`): the grid spacing Δx for the
    /// envelope (see [`crate::analysis::default_contact_tolerance`]), else
    /// [`DEFAULT_CONTACT_TOLERANCE`].
    pub fn contact_tolerance(self, parameters: &serde_json::Value) -> Mm {
        match self {
            Method::Envelope => parameters
                .get("dx")
                .and_then(serde_json::Value::as_f64)
                .unwrap_or(DEFAULT_DX),
            Method::Rapier | Method::Rolling | Method::Lammps => DEFAULT_CONTACT_TOLERANCE,
        }
    }

    /// Parses a packing file's `run.parameters` as this method's parameter struct, unknown
    /// fields refused as in every file, and checks the values as the flags' are checked. Only
    /// the object form `pack` writes is read: serde would take an array as the fields in order
    /// (`[-5]` as an envelope's Δx), past the checks that look a field up by name. On failure:
    /// the path within the parameters (serde's, `.` for the whole) and why.
    pub fn check_parameters(
        self,
        parameters: &serde_json::Value,
    ) -> std::result::Result<(), (String, String)> {
        fn parse<T: serde::de::DeserializeOwned>(
            v: &serde_json::Value,
            validate: fn(&T) -> Result<()>,
        ) -> std::result::Result<(), (String, String)> {
            let typed = serde_path_to_error::deserialize::<_, T>(v)
                .map_err(|e| (e.path().to_string(), e.into_inner().to_string()))?;
            validate(&typed).map_err(|e| match e {
                // A parameter's library name is the field that holds it.
                crate::Error::InvalidParameter { parameter, reason } => {
                    (parameter.to_string(), reason.to_string())
                }
                other => (".".to_string(), other.to_string()),
            })
        }
        if !parameters.is_object() {
            let kind = match parameters {
                serde_json::Value::Array(_) => "an array",
                serde_json::Value::Null => "null",
                serde_json::Value::Bool(_) => "a boolean",
                serde_json::Value::Number(_) => "a number",
                serde_json::Value::String(_) => "a string",
                serde_json::Value::Object(_) => "an object",
            };
            return Err((
                ".".to_string(),
                format!(
                    "must be an object of named parameters (as `pack` writes them), got {kind}"
                ),
            ));
        }
        match self {
            Method::Envelope => parse(parameters, EnvelopeParams::validate),
            Method::Rapier => parse(parameters, RigidBodyParams::validate),
            Method::Rolling => parse(parameters, RollingParams::validate),
            Method::Lammps => {
                // The derived contact model beside the settings it was derived from.
                let mut settings = parameters.clone();
                let model = settings
                    .as_object_mut()
                    .and_then(|o| o.remove("contact_model"));
                if let Some(model) = model {
                    serde_path_to_error::deserialize::<_, ContactModel>(model).map_err(|e| {
                        (
                            format!("contact_model.{}", e.path()),
                            e.into_inner().to_string(),
                        )
                    })?;
                }
                parse(&settings, LammpsDepositionParams::validate)
            }
        }
    }
}

/// A strategy by name: a method with what sets its packings apart (the rigid-body pile, the
/// envelope's full-scan walk). Scenarios name strategies by [`StrategyKind::name`].
///
/// ```
/// use grainpack::prelude::*;
///
/// let kind: StrategyKind = "rapier-fixed".parse()?;
/// let mut strategy = kind.build(&StrategyParams::default())?;
/// assert_eq!(strategy.name(), "rapier");
/// assert_eq!(kind.overlap_bound(), Some(0.02));
/// # Ok::<(), grainpack::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum StrategyKind {
    /// The paper's highest boundary line.
    Envelope,
    /// rapier2d, deposited disks fixed (the paper's assumption 1).
    RapierFixed,
    /// rapier2d, every disk dynamic.
    RapierDynamic,
    /// Exact frictionless deposition in closed form: the ground truth the others are measured
    /// against.
    Rolling,
    /// The envelope by its readable full scan, O(N) per grid point (`pack --reference`): the same
    /// packings, the naive cost.
    EnvelopeReference,
    /// LAMMPS' moving pile (`--method lammps`): the reference rapier's moving pile is held to.
    Lammps,
}

impl StrategyKind {
    /// Every strategy, in the order reports list them.
    pub const ALL: [StrategyKind; 6] = [
        StrategyKind::Envelope,
        StrategyKind::RapierFixed,
        StrategyKind::RapierDynamic,
        StrategyKind::Rolling,
        StrategyKind::EnvelopeReference,
        StrategyKind::Lammps,
    ];

    /// The name scenarios and reports use: `envelope`, `rapier-fixed`, …
    pub fn name(self) -> &'static str {
        match self {
            StrategyKind::Envelope => "envelope",
            StrategyKind::RapierFixed => "rapier-fixed",
            StrategyKind::RapierDynamic => "rapier-dynamic",
            StrategyKind::Rolling => "rolling",
            StrategyKind::EnvelopeReference => "envelope-reference",
            StrategyKind::Lammps => "lammps",
        }
    }

    /// How reports label it: its name, or the `pack` flags for the full scan.
    pub fn label(self) -> &'static str {
        match self {
            StrategyKind::EnvelopeReference => "envelope --reference",
            other => other.name(),
        }
    }

    /// Its position in [`StrategyKind::ALL`].
    pub fn index(self) -> usize {
        StrategyKind::ALL
            .iter()
            .position(|&k| k == self)
            .expect("ALL lists every strategy")
    }

    /// The method its packings record.
    pub fn method(self) -> Method {
        match self {
            StrategyKind::Envelope | StrategyKind::EnvelopeReference => Method::Envelope,
            StrategyKind::RapierFixed | StrategyKind::RapierDynamic => Method::Rapier,
            StrategyKind::Rolling => Method::Rolling,
            StrategyKind::Lammps => Method::Lammps,
        }
    }

    /// The strategy of `method` that `pile` (rapier) and `reference` (the envelope's full scan)
    /// choose; each is ignored by the methods it does not apply to.
    pub fn of(method: Method, pile: PileMode, reference: bool) -> StrategyKind {
        match method {
            Method::Envelope if reference => StrategyKind::EnvelopeReference,
            Method::Envelope => StrategyKind::Envelope,
            Method::Rapier => match pile {
                PileMode::Fixed => StrategyKind::RapierFixed,
                PileMode::Dynamic => StrategyKind::RapierDynamic,
            },
            Method::Rolling => StrategyKind::Rolling,
            Method::Lammps => StrategyKind::Lammps,
        }
    }

    /// The `grainpack pack` flags that choose it (beside their defaults, which choose the rest).
    pub fn pack_flags(self) -> Vec<&'static str> {
        let mut flags = vec!["--method", self.method().name()];
        match self {
            StrategyKind::EnvelopeReference => flags.push("--reference"),
            StrategyKind::RapierFixed => flags.extend(["--pile", "fixed"]),
            StrategyKind::RapierDynamic => flags.extend(["--pile", "dynamic"]),
            StrategyKind::Envelope | StrategyKind::Rolling | StrategyKind::Lammps => {}
        }
        flags
    }

    /// Whether deposited disks move as later ones arrive (rapier's dynamic pile, LAMMPS'): its
    /// disks are then no longer where the disks before them held them.
    pub fn moves_pile(self) -> bool {
        matches!(self, StrategyKind::RapierDynamic | StrategyKind::Lammps)
    }

    /// The deepest disk–disk overlap its packings are held to, mm; `None` for a moving pile,
    /// whose loads add up down the pile with no bound.
    pub fn overlap_bound(self) -> Option<Mm> {
        match self {
            StrategyKind::Envelope | StrategyKind::EnvelopeReference | StrategyKind::Rolling => {
                Some(EXACT_OVERLAP_BOUND)
            }
            StrategyKind::RapierFixed => Some(RIGID_BODY_OVERLAP_BOUND),
            StrategyKind::RapierDynamic | StrategyKind::Lammps => None,
        }
    }

    /// The tolerance its packings' contacts are best detected with, mm (see
    /// [`Method::contact_tolerance`]).
    pub fn contact_tolerance(self, params: &StrategyParams) -> Mm {
        match self.method() {
            Method::Envelope => params.envelope.dx,
            Method::Rapier | Method::Rolling | Method::Lammps => DEFAULT_CONTACT_TOLERANCE,
        }
    }

    /// The strategy, built from its method's parameters in `params` (the others are unused; the
    /// kind sets the rigid-body pile): a fixed-pile [`Deposition`], the [`MovingPileDeposition`]
    /// for [`StrategyKind::RapierDynamic`], or the [`LammpsDeposition`].
    pub fn build(self, params: &StrategyParams) -> Result<Strategy> {
        let fixed = |s: Box<dyn Deposition + Send>| Strategy::FixedPile(s);
        Ok(match self {
            StrategyKind::Envelope => fixed(Box::new(EnvelopeDeposition::new(params.envelope)?)),
            StrategyKind::EnvelopeReference => {
                fixed(Box::new(EnvelopeDeposition::reference(params.envelope)?))
            }
            StrategyKind::RapierFixed => {
                fixed(Box::new(RigidBodyDeposition::new(RigidBodyParams {
                    pile: PileMode::Fixed,
                    ..params.rigid_body
                })?))
            }
            StrategyKind::RapierDynamic => {
                Strategy::MovingPile(Box::new(MovingPileDeposition::new(params.rigid_body)?))
            }
            StrategyKind::Rolling => fixed(Box::new(RollingDeposition::new(params.rolling)?)),
            StrategyKind::Lammps => {
                Strategy::Lammps(Box::new(LammpsDeposition::new(params.lammps)?))
            }
        })
    }

    /// The strategy with its default parameters.
    pub fn build_default(self) -> Result<Strategy> {
        self.build(&StrategyParams::default())
    }
}

/// A strategy as the registry builds it: one that answers where a disk rests on a pile it does
/// not move, or the moving pile, which holds its own disks. [`deposit`](super::deposit) runs
/// either.
#[non_exhaustive]
pub enum Strategy {
    /// A fixed-pile strategy (the paper's assumption 1): the envelope, rapier's fixed pile,
    /// rolling.
    FixedPile(Box<dyn Deposition + Send>),
    /// Rapier's moving pile.
    MovingPile(Box<MovingPileDeposition>),
    /// LAMMPS' moving pile.
    Lammps(Box<LammpsDeposition>),
}

impl Strategy {
    /// The method name its packings record (`envelope`, `rapier`, `rolling`).
    pub fn name(&self) -> &'static str {
        match self {
            Strategy::FixedPile(s) => s.name(),
            Strategy::MovingPile(_) => Method::Rapier.name(),
            Strategy::Lammps(_) => Method::Lammps.name(),
        }
    }

    /// Its parameters, as packing files record them.
    pub fn parameters(&self) -> serde_json::Value {
        match self {
            Strategy::FixedPile(s) => s.parameters(),
            Strategy::MovingPile(m) => m.parameters(),
            Strategy::Lammps(l) => l.parameters(),
        }
    }

    /// The fixed-pile strategy, which can answer one-disk questions on a given pile (the
    /// one-step replay); `None` for the moving pile.
    pub fn fixed_pile(&mut self) -> Option<&mut (dyn Deposition + Send)> {
        match self {
            Strategy::FixedPile(s) => Some(s.as_mut()),
            Strategy::MovingPile(_) | Strategy::Lammps(_) => None,
        }
    }

    /// Rapier's moving pile (its record of first rests), `None` for the others.
    pub fn moving_pile(&self) -> Option<&MovingPileDeposition> {
        match self {
            Strategy::MovingPile(m) => Some(m),
            Strategy::FixedPile(_) | Strategy::Lammps(_) => None,
        }
    }

    /// LAMMPS' moving pile (its record of first rests, its contact model), `None` for the
    /// others.
    pub fn lammps(&self) -> Option<&LammpsDeposition> {
        match self {
            Strategy::Lammps(l) => Some(l),
            Strategy::FixedPile(_) | Strategy::MovingPile(_) => None,
        }
    }
}

impl std::fmt::Display for StrategyKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Every method's parameters; [`StrategyKind::build`] takes those of the strategy's method.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StrategyParams {
    /// The envelope's (default [`EnvelopeParams::default`]).
    pub envelope: EnvelopeParams,
    /// The rigid-body strategies' (default [`RigidBodyParams::default`]; the kind sets `pile`).
    pub rigid_body: RigidBodyParams,
    /// The rolling strategy's (default [`RollingParams::default`]).
    pub rolling: RollingParams,
    /// LAMMPS' moving pile's (default [`LammpsDepositionParams::default`]).
    pub lammps: LammpsDepositionParams,
}

/// `name` among `names`, or an [`Error::InvalidParameter`] on `parameter` listing them all.
fn by_name<T: Copy>(
    parameter: Parameter,
    name: &str,
    all: &[T],
    name_of: impl Fn(T) -> &'static str,
) -> Result<T> {
    all.iter()
        .copied()
        .find(|&t| name_of(t) == name)
        .ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|&t| name_of(t)).collect();
            Error::invalid(
                parameter,
                format!(
                    "unknown {parameter} '{name}'; expected one of {}",
                    names.join(", ")
                ),
            )
        })
}

impl std::str::FromStr for Method {
    type Err = Error;

    /// A method by [`Method::name`]; another name is an error listing them.
    fn from_str(name: &str) -> Result<Method> {
        by_name(Parameter::Method, name, &Method::ALL, Method::name)
    }
}

impl std::str::FromStr for StrategyKind {
    type Err = Error;

    /// A strategy by [`StrategyKind::name`]; another name is an error listing them.
    fn from_str(name: &str) -> Result<StrategyKind> {
        by_name(
            Parameter::Strategy,
            name,
            &StrategyKind::ALL,
            StrategyKind::name,
        )
    }
}

// Here rather than in packing: the packing module does not know the methods.
impl crate::packing::Packing {
    /// The grainpack method that made it, `None` for a strategy of a library user's own (which
    /// names itself in [`Packing::method`](crate::packing::Packing::method)).
    pub fn known_method(&self) -> Option<Method> {
        self.method.parse().ok()
    }
}
