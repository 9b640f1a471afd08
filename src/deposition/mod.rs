//! Sequential deposition: one trait for the strategies, one driver loop for the paper's stop rule.
//!
//! A strategy answers one question, [`Deposition::settle`]: where does a disk of radius r, dropped
//! at x, come to rest on this pile, which it does not move (the paper's assumption 1, §2.2)? The
//! driver [`deposit`] applies the draws in order, asks the strategy, and applies the stop rule of
//! §3: a disk whose top would rise more than ΔH above H is discarded, and the run stops once
//! `max_discards` disks have been discarded (10 in the paper), when the draws run out, or at
//! `max_particles`. Keeping the loop out of the strategies is what lets the comparison harness
//! ask any strategy about any pile (the one-step replay) and run every strategy on identical
//! draws.
//!
//! The one strategy whose deposited disks move, rapier's moving pile
//! ([`MovingPileDeposition`], `--pile dynamic`), is not a [`Deposition`]: it owns its disks and
//! the same driver runs it through [`Depositor`], so that the fixed-pile contract of `settle`
//! holds by construction (no strategy is handed a pile it could move). The registry
//! ([`StrategyKind::build`]) gives either as a [`Strategy`].
//!
//! ## References
//! Konishi (1971) §2.2 (assumptions), §3 (the algorithm and its stop rule).

mod driver;
mod envelope;
mod kind;
mod lammps_pile;
mod moving_pile;
mod pile;
mod replay;
mod rigid_body;
mod rolling;
mod surface;
mod work;

pub(crate) use driver::RunPile;

pub use crate::physics::{
    PileMode, RigidBodyParams, DEFAULT_SLEEP_SPEED, DEFAULT_WAKE_THRESHOLD, GRAVITY_MM_S2,
    MAX_CONTACT_HZ, MAX_DT, MAX_STEPS, MIN_DT,
};
pub use driver::{deposit, deposit_with, Depositor, DrawItem};
pub use envelope::{
    downhill_step, grid_limits, start_index, EnvelopeDeposition, EnvelopeParams, DEFAULT_DX,
    MAX_GRID_POINTS,
};
pub use kind::{
    Method, Strategy, StrategyKind, StrategyParams, DEFAULT_CONTACT_TOLERANCE, EXACT_OVERLAP_BOUND,
    RIGID_BODY_OVERLAP_BOUND,
};
pub use lammps_pile::{
    radii_of, LammpsDeposition, LammpsDepositionParams, MAX_LAMMPS_DISKS, MAX_LAMMPS_TIME_LIMIT,
};
pub use moving_pile::MovingPileDeposition;
pub use pile::{highest_boundary_line, offset_circle_height, FirstContact, Pile, MAX_COLUMNS};
pub use replay::{replay, ReplayDisk, ReplayReport, ReplaySummary, REPLAY_FORMAT};
pub use rigid_body::{crest_nudge_direction, RigidBodyDeposition, MAX_CREST_NUDGES};
pub use rolling::{RollOff, RollingDeposition, RollingParams};
pub use surface::MAX_SURFACE_POINTS;
pub use work::{Deposited, Trial, Work};

// The stop rule is part of every packing's run record, so it lives with it.
pub use crate::packing::{StopRule, MAX_DISCARDS, MAX_PARTICLES};

use crate::error::Result;
use crate::geometry::Point;
use crate::packing::BoxSpec;
use crate::Mm;

/// Where a strategy put a disk. Made by [`Rest::at`] (fields may be added: it is
/// `#[non_exhaustive]`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Rest {
    /// The disk's centre.
    pub centre: Point,
    /// False when the strategy gave up before the disk came to rest (rigid-body strategies'
    /// step limit); the disk is recorded where it was.
    pub settled: bool,
    /// What finding the rest took.
    pub work: Work,
}

impl Rest {
    /// A disk at rest with its centre at `centre`, found at no recorded cost.
    pub fn at(centre: Point) -> Rest {
        Rest {
            centre,
            settled: true,
            work: Work::default(),
        }
    }

    /// The same rest with what finding it took.
    pub fn with_work(self, work: Work) -> Rest {
        Rest { work, ..self }
    }

    /// The same position, recorded as where the disk was when the strategy gave up (it had not
    /// come to rest).
    pub fn unsettled(self) -> Rest {
        Rest {
            settled: false,
            ..self
        }
    }
}

/// How far each of a moving pile's `disks` is from its `first_rest`, mm, in pile order (both
/// moving piles' `displacements`).
pub(crate) fn moved_since_rest(disks: &[crate::geometry::Disk], first_rest: &[Rest]) -> Vec<Mm> {
    disks
        .iter()
        .zip(first_rest)
        .map(|(d, rest)| d.centre().distance(rest.centre))
        .collect()
}

/// A deposition strategy on a fixed pile: where each dropped disk comes to rest.
///
/// # The contract
/// [`settle`](Deposition::settle) is given the pile (the disks kept so far, which never move),
/// the disk's radius `r` (mm, positive, less than half the box width) and its drop point
/// `drop_x` (mm, within `[0, width]`: the driver refuses other draws before asking). It returns
/// a [`Rest`] whose centre
/// - is finite;
/// - keeps the disk inside the box: `r ≤ x ≤ width − r` and `y ≥ r`, to within
///   [`overlap_bound`](Deposition::overlap_bound) (the strategy applies the paper's wall rule,
///   [`BoxSpec::clamp_to_walls`], itself: only it knows its grid);
/// - overlaps no pile disk by more than [`overlap_bound`](Deposition::overlap_bound).
///
/// The rest may lie above the box's H + ΔH: the driver then discards the disk (the paper's stop
/// rule). The driver checks all three properties of every rest, through the pile's index, and
/// ends the run with [`DepositionFailure::BrokenContract`](crate::error::DepositionFailure)
/// naming the draw where one fails; a strategy's own error ends it the same way.
///
/// ```
/// use grainpack::prelude::*;
///
/// /// Every disk straight down onto the floor, wherever it was dropped: it ignores the pile.
/// struct Floor;
///
/// impl Deposition for Floor {
///     fn name(&self) -> &'static str {
///         "floor"
///     }
///     fn settle(&mut self, pile: &Pile, r: Mm, drop_x: Mm) -> Result<Rest> {
///         Ok(Rest::at(Point::new(pile.box_spec.clamp_to_walls(drop_x, r), r)))
///     }
/// }
///
/// let box_spec = BoxSpec::default();
/// let draws = DrawSource::new(Grading::preset("A")?, Seed::Pcg(1), box_spec.width)?;
/// // The second disk lands on the first one's spot more often than not: the driver says so.
/// match deposit(&mut Floor, &box_spec, draws, &StopRule::default()) {
///     Err(Error::Deposition { draw: Some(_), cause: DepositionFailure::BrokenContract { .. } }) => {}
///     other => panic!("{other:?}"),
/// }
/// # Ok::<(), grainpack::Error>(())
/// ```
pub trait Deposition {
    /// Stable id used in files, reports and `--method`.
    fn name(&self) -> &'static str;

    /// Where a disk of radius `r`, dropped at `drop_x` (before any snapping or wall rule), comes to
    /// rest on `pile`, which it does not move, and the [`Work`] that took. Strategies may cache
    /// what they learn from a pile that only grows, but must give the same answer for the same
    /// pile. See the trait's contract.
    fn settle(&mut self, pile: &Pile, r: Mm, drop_x: Mm) -> Result<Rest>;

    /// The strategy's parameters, recorded in packing files.
    fn parameters(&self) -> serde_json::Value {
        serde_json::Value::Null
    }

    /// The deepest overlap its rests may have with a pile disk, the floor or a wall, mm (default
    /// [`EXACT_OVERLAP_BOUND`], rounding: an exact geometric strategy's).
    fn overlap_bound(&self) -> Mm {
        EXACT_OVERLAP_BOUND
    }
}

/// The stop rule's test for one rest position: is the disk's top above H + ΔH?
pub fn exceeds_ceiling(box_spec: &BoxSpec, rest_y: Mm, r: Mm) -> bool {
    rest_y + r > box_spec.ceiling()
}

/// Reproducible uniforms in [0, 1) for unit tests' scattered piles (a 64-bit LCG, no
/// dependency).
#[cfg(test)]
pub(crate) fn test_uniforms(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}
