//! # grainpack
//!
//! Loose 2D packings of disks formed by sequential deposition, after
//!
//! > J. Konishi (1971), *Simulation of the deformation process of granular medium (1st report):
//! > formation of granular medium using the Monte Carlo method* (in Japanese).
//!
//! The pipeline mirrors the paper and the file tree:
//!
//! 1. [`grading`]: a weight-based grading curve, turned into number fractions (§2.1);
//! 2. [`rng`] and [`draws`]: the Monte Carlo particle draws, one size and one drop point per trial;
//! 3. [`deposition`]: one [`Deposition`](deposition::Deposition) trait, the driver loop with the
//!    paper's stop rule, and one file per strategy (the paper's highest boundary line first,
//!    rapier's rigid bodies, exact rolling, LAMMPS' moving pile);
//! 4. [`packing`]: the result, with its file format ([`io`] reads and writes every file);
//! 5. [`analysis`]: void ratio, contacts, coordination and fabric, grading (the paper's
//!    Figs. 15–19);
//! 6. [`validate`]: is a packing overlap-free and inside its box, and does it stand under
//!    gravity (rapier or LAMMPS)?
//! 7. [`statics`]: the contact forces of a whole pile under its weight, and the least friction
//!    μ* at which a statically admissible set exists;
//! 8. [`render`]: pictures like the paper's Figs. 5–13;
//! 9. [`compare`] and [`report`]: the comparison harness (scenarios, runs, agreement rates) and
//!    the report it writes.
//!
//! [`geometry`] holds the disks and the one neighbour search; [`lammps`] the LAMMPS engine
//! (data files, decks, runs); [`error`] the typed errors, [`parameter`] the names of the
//! parameters they are about. All lengths are millimetres ([`Mm`]),
//! forces newtons per metre of thickness.
//!
//! ```
//! use grainpack::prelude::*;
//!
//! let box_spec = BoxSpec::default(); // 250 × 125 mm, ΔH 10 mm
//! let grading = Grading::preset("A")?;
//! let draws = DrawSource::new(grading, Seed::Pcg(1), box_spec.width)?;
//! let packing = deposit(&mut EnvelopeDeposition::default(), &box_spec, draws, &StopRule::default())?;
//! assert_eq!(packing.particles.len(), 39);
//! # Ok::<(), grainpack::Error>(())
//! ```

#![warn(missing_docs)]

pub mod analysis;
pub mod compare;
pub mod deposition;
pub mod draws;
pub mod error;
mod float_text;
pub mod geometry;
pub mod grading;
pub mod io;
pub mod lammps;
pub mod packing;
pub mod parameter;
pub(crate) mod physics;
pub mod render;
pub mod report;
pub mod rng;
mod scratch;
pub mod statics;
pub mod validate;

pub use error::Error;
pub use parameter::{Parameter, Reason};
// A strategy's parameters are a JSON value (`Deposition::parameters`, a packing's
// `run.parameters`): the crate that makes them is part of the API.
pub use serde_json;

/// A length in millimetres, the unit of every length in files, flags and the API.
pub type Mm = f64;

/// `grainpack <version>`, recorded in every file written (the draws, packing and report files,
/// each made by a different module, so it lives at the root).
pub fn generator_string() -> String {
    format!("grainpack {}", env!("CARGO_PKG_VERSION"))
}

/// The commonly used items in one import.
pub mod prelude {
    pub use crate::analysis::{analyze, detect_contacts, Analysis, Window};
    pub use crate::deposition::{
        deposit, deposit_with, Deposited, Deposition, EnvelopeDeposition, EnvelopeParams, Method,
        MovingPileDeposition, Pile, PileMode, Rest, RigidBodyDeposition, RigidBodyParams,
        RollingDeposition, RollingParams, StopRule, StrategyKind, StrategyParams, Trial, Work,
    };
    pub use crate::draws::{Draw, DrawSource};
    pub use crate::error::{Breach, DepositionFailure, Error, Result};
    pub use crate::geometry::{Disk, Point};
    pub use crate::grading::Grading;
    pub use crate::packing::{BoxSpec, Contact, ContactTarget, Packing, Particle};
    pub use crate::parameter::{Parameter, Reason};
    pub use crate::rng::{RngKind, Seed};
    pub use crate::statics::{forces, ForceParams, Forces};
    pub use crate::validate::{check, check_geometry, GeometryReport};
    pub use crate::Mm;
}
