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
//! ## References
//! Konishi (1971) §2.2 (assumptions), §3 (the algorithm and its stop rule).

mod envelope;
mod kind;
mod moving_pile;
mod pile;
mod replay;
mod rigid_body;
mod rolling;
mod work;

pub use crate::physics::{
    PileMode, RigidBodyParams, GRAVITY, MAX_CONTACT_HZ, MAX_DT, MAX_STEPS, MIN_DT,
};
pub use envelope::{
    downhill_step, grid_limits, start_index, EnvelopeDeposition, EnvelopeParams, DEFAULT_DX,
    MAX_GRID_POINTS,
};
pub use kind::{
    Method, StrategyKind, StrategyParams, DEFAULT_CONTACT_TOLERANCE, EXACT_OVERLAP_BOUND,
    RIGID_BODY_OVERLAP_BOUND,
};
pub use moving_pile::MovingPileDeposition;
pub use pile::{highest_boundary_line, offset_circle_height, Pile, MAX_COLUMNS};
pub use replay::{replay, ReplayDisk, ReplayReport, ReplaySummary, REPLAY_FORMAT};
pub use rigid_body::{crest_nudge_direction, RigidBodyDeposition, MAX_CREST_NUDGES};
pub use rolling::{RollOff, RollingDeposition, RollingParams};
pub use work::{Deposited, Trial, Work};

// The stop rule is part of every packing's run record, so it lives with it.
pub use crate::packing::{StopRule, MAX_DISCARDS, MAX_PARTICLES};

use crate::draws::Draw;
use crate::error::{Error, Result};
use crate::geometry::Disk;
use crate::packing::{BoxSpec, Packing, Particle, RunInfo, StopReason};
use crate::Mm;

/// Where a strategy put a disk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rest {
    /// Centre, mm.
    pub x: Mm,
    pub y: Mm,
    /// False when the strategy gave up before the disk came to rest (rigid-body strategies'
    /// step limit); the disk is recorded where it was.
    pub settled: bool,
    /// What finding the rest took.
    pub work: Work,
}

/// A deposition strategy.
pub trait Deposition {
    /// Stable id used in files, reports and `--method`.
    fn name(&self) -> &'static str;

    /// Where a disk of radius `r`, dropped at `drop_x` (before any snapping or wall rule), comes to
    /// rest on `pile`, which it does not move, and the [`Work`] that took. Strategies may cache
    /// what they learn from a pile that only grows, but must give the same answer for the same
    /// pile.
    fn settle(&mut self, pile: &Pile, r: Mm, drop_x: Mm) -> Result<Rest>;

    /// Called by the driver after each trial that `settle` placed, with whether the disk was kept
    /// (`pile` then already holds it) or discarded. A strategy whose deposited disks move (the
    /// rigid-body strategy's dynamic pile) moves the disks of `pile` to where they now are; the
    /// default changes nothing, as the paper's deposited disks never move.
    fn commit(&mut self, _kept: bool, _pile: &mut Pile) {}

    /// The strategy's parameters, recorded in packing files.
    fn parameters(&self) -> serde_json::Value {
        serde_json::Value::Null
    }
}

/// The stop rule's test for one rest position: is the disk's top above H + ΔH?
pub fn exceeds_ceiling(box_spec: &BoxSpec, rest_y: Mm, r: Mm) -> bool {
    rest_y + r > box_spec.ceiling()
}

/// Runs `strategy` on `draws` in `box_spec` until the stop rule ends it. The packing's `run` is
/// filled except for where the draws came from, which the caller knows.
///
/// Every run ends: each trial either discards a disk (at most `max_discards`) or keeps one, and
/// the disks kept cannot cover more than the box up to H + ΔH without overlapping
/// ([`Error::Overfilled`]). A draw must fit the box: a disk narrower than it, dropped inside it
/// ([`Error::DrawOutsideBox`]).
pub fn deposit<I>(
    strategy: &mut dyn Deposition,
    box_spec: BoxSpec,
    draws: I,
    stop_rule: &StopRule,
) -> Result<Packing>
where
    I: IntoIterator<Item = Result<Draw>>,
{
    Ok(deposit_with(strategy, box_spec, draws, stop_rule, &mut |_| {})?.packing)
}

/// [`deposit`], telling `on_trial` about each trial as it ends (a progress count, a clock read
/// between trials) and returning the work of all of them with the packing.
pub fn deposit_with<I>(
    strategy: &mut dyn Deposition,
    box_spec: BoxSpec,
    draws: I,
    stop_rule: &StopRule,
    on_trial: &mut dyn FnMut(&Trial),
) -> Result<Deposited>
where
    I: IntoIterator<Item = Result<Draw>>,
{
    box_spec.validate()?;
    stop_rule.validate()?;
    let mut packing = Packing::new(strategy.name(), box_spec);
    let mut pile = Pile::empty(box_spec);
    let mut draws = draws.into_iter().enumerate();
    let mut trials = 0;
    // Disks inside the box up to H + ΔH that do not overlap cover less than its area: a strategy
    // whose kept disks cover more overlaps them, and would keep them below H + ΔH for ever.
    let box_area = box_spec.width * box_spec.ceiling();
    let mut area = 0.0;
    let mut work = Work::default();
    let stop_reason = loop {
        if packing.particles.len() >= stop_rule.particle_limit() {
            break StopReason::MaxParticles;
        }
        let Some((index, draw)) = draws.next() else {
            break StopReason::DrawsExhausted;
        };
        let draw = draw?;
        trials += 1;
        let r = draw.radius();
        if draw.diameter >= box_spec.width {
            return Err(Error::deposition(format!(
                "diameter {} mm is not narrower than the box (--width {})",
                crate::error::num(draw.diameter),
                crate::error::num(box_spec.width)
            ))
            .with_draw(index));
        }
        if !(draw.drop_x >= 0.0 && draw.drop_x <= box_spec.width) {
            return Err(Error::DrawOutsideBox {
                draw: index,
                drop_x: draw.drop_x,
                width: box_spec.width,
            });
        }
        let rest = strategy
            .settle(&pile, r, draw.drop_x)
            .map_err(|e| e.with_draw(index))?;
        work += rest.work;
        if exceeds_ceiling(&box_spec, rest.y, r) {
            strategy.commit(false, &mut pile);
            on_trial(&Trial {
                draw: index,
                rest,
                kept: false,
            });
            packing.discarded.push(index);
            if packing.discarded.len() >= stop_rule.max_discards {
                break StopReason::MaxDiscards;
            }
            continue;
        }
        if !rest.settled {
            packing.unsettled.push(index);
        }
        packing.particles.push(Particle {
            x: rest.x,
            y: rest.y,
            r,
            drop_x: draw.drop_x,
            draw: index,
        });
        pile.push(Disk::new(rest.x, rest.y, r));
        strategy.commit(true, &mut pile);
        on_trial(&Trial {
            draw: index,
            rest,
            kept: true,
        });
        area += std::f64::consts::PI * r * r;
        if area > box_area {
            return Err(Error::Overfilled {
                draw: index,
                strategy: strategy.name(),
                area,
                box_area,
            });
        }
    };
    // A moving pile (rigid-body `--pile dynamic`) records where its disks ended.
    for (p, d) in packing.particles.iter_mut().zip(pile.disks()) {
        p.x = d.x;
        p.y = d.y;
    }
    packing.run = Some(RunInfo {
        generator: crate::generator_string(),
        draws: None,
        draws_file: None,
        // A run stopped by the limit, not a given count, records the limit it met.
        stop_rule: StopRule {
            max_particles: match stop_reason {
                StopReason::MaxParticles => Some(stop_rule.particle_limit()),
                _ => stop_rule.max_particles,
            },
            ..*stop_rule
        },
        parameters: strategy.parameters(),
        stop_reason,
        trials,
    });
    Ok(Deposited { packing, work })
}
