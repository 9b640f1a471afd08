//! Physical validation: is a packing stable under gravity when every disk is free to move?
//!
//! The packing is loaded into a rapier2d world (the deposition strategy's harness, so the same
//! measured contact settings apply) with every disk a dynamic body, frictionless unless asked,
//! and run until all disks are quiet or a time limit. A disk that moved more than a threshold is
//! unstable. For envelope packings this finds the paper's Fig. 14 artifact: a disk resting
//! against the imaginary wall that the highest boundary line hangs from an overhang rolls off.
//!
//! Two questions, by [`PhysicsCheckParams::pile`]:
//! - `dynamic` (default): all disks free at once. A frictionless loose pile is not stable this
//!   way: disks on the floor are pushed apart by the disks they carry and the pile spreads, so
//!   use `--friction` (measured: at 1.0 a fixed-pile rapier packing of A passes, an envelope one
//!   shows its lid disks).
//! - `fixed`: each disk alone is set free while all others are held fixed, the paper's assumption
//!   1. This isolates disks resting against nothing (the lid artifact) even without friction.
//!
//! Stable disks still move a little: the soft contacts compress under the pile's weight (about
//! 0.005 mm per contact at the default 960 Hz), which is why the threshold is far above that.
//!
//! ## References
//! Konishi (1971) Fig. 14 (unrealistic packings); `shared/RAPIER.md`.

use serde::Serialize;

use crate::deposition::{PileMode, RigidBodyParams, World};
use crate::error::{num, Error, Result};
use crate::packing::Packing;
use crate::Mm;

/// Settings of [`check_physics`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PhysicsCheckParams {
    /// Friction coefficient of every pair (`--friction`, default 0 like the deposition).
    pub friction: f64,
    /// A disk that moved more than this is unstable, mm (`--threshold`, default 0.5, the paper's
    /// grid step: far above the ≈ 0.01 mm that stable disks settle by under load).
    pub threshold: Mm,
    /// Simulated time limit, s (`--time-limit`, default 2: at the damping of 300 /s a disk on a
    /// 5° slope moves 5 mm in that time).
    pub time_limit: f64,
    /// All disks free at once (`dynamic`, default) or one at a time on the others held fixed
    /// (`--pile fixed`).
    pub pile: PileMode,
    /// The solver settings (time step, contact stiffness, damping, settle window).
    pub solver: RigidBodyParams,
}

impl Default for PhysicsCheckParams {
    fn default() -> Self {
        PhysicsCheckParams {
            friction: 0.0,
            threshold: 0.5,
            time_limit: 2.0,
            pile: PileMode::Dynamic,
            solver: RigidBodyParams::default(),
        }
    }
}

/// The longest simulated time of `check --physics`, s: a loose pile settles or shows its unstable
/// disks within a few seconds (the default is 2), and each second costs a pass over every disk
/// per time step.
pub const MAX_TIME_LIMIT: f64 = 60.0;

impl PhysicsCheckParams {
    pub fn validate(&self) -> Result<()> {
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(Error::flag(
                "--friction",
                format!("must be a non-negative number, got {}", num(self.friction)),
            ));
        }
        if !(self.threshold.is_finite() && self.threshold > 0.0) {
            return Err(Error::flag(
                "--threshold",
                format!(
                    "must be a positive number of mm, got {}",
                    num(self.threshold)
                ),
            ));
        }
        if !(self.time_limit.is_finite()
            && self.time_limit > 0.0
            && self.time_limit <= MAX_TIME_LIMIT)
        {
            return Err(Error::flag(
                "--time-limit",
                format!(
                    "must be a positive number of s up to {MAX_TIME_LIMIT}, got {}",
                    num(self.time_limit)
                ),
            ));
        }
        self.solver.validate()
    }
}

/// How far one disk moved.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Displacement {
    /// Index in `particles`.
    pub particle: usize,
    /// Its draw index.
    pub draw: usize,
    pub dx: Mm,
    pub dy: Mm,
    pub distance: Mm,
}

/// The result of [`check_physics`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhysicsReport {
    pub params: PhysicsCheckParams,
    /// Whether every disk came to rest before the time limit.
    pub settled: bool,
    /// Simulated time, s (with `--pile fixed`: the longest of the one-disk runs).
    pub time: f64,
    /// Indices (in `particles`) of the disks that moved more than the threshold.
    pub unstable: Vec<usize>,
    pub max_distance: Mm,
    /// Every disk, in file order.
    pub displacements: Vec<Displacement>,
    /// Disks whose centre left the box (they count as unstable). With `--pile dynamic` the first
    /// one stops the run (`settled` false, `time` the limit).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub left_box: Vec<LeftBox>,
}

/// A disk that left the box during the check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LeftBox {
    /// Index in `particles`.
    pub particle: usize,
    pub draw: usize,
    /// Where it went, e.g. `left the box (centre at x = 12.000, y = -0.001 mm)`.
    pub how: String,
}

impl PhysicsReport {
    pub fn passes(&self) -> bool {
        self.unstable.is_empty()
    }

    /// The one-line verdict `check --physics` prints.
    pub fn verdict(&self) -> String {
        let status = if self.passes() { "ok" } else { "FAIL" };
        let listed: Vec<String> = self
            .unstable
            .iter()
            .map(|&i| {
                let draw = self.displacements.get(i).map_or(i, |d| d.draw);
                crate::packing::disk_label(i, draw)
            })
            .collect();
        let unstable = if listed.is_empty() {
            "none".to_string()
        } else {
            listed.join(", ")
        };
        format!(
            "{status}: {} particles, {} unstable (moved more than {} mm): {unstable}; max displacement {} mm after {:.2} s{}",
            self.displacements.len(),
            self.unstable.len(),
            num(self.params.threshold),
            crate::error::fixed(self.max_distance, 3),
            self.time,
            match (self.left_box.first(), self.settled) {
                (Some(first), _) => format!(
                    "; {} disk(s) left the box, first particle {} (draw {}): {}",
                    self.left_box.len(),
                    first.particle,
                    first.draw,
                    first.how
                ),
                (None, true) => String::new(),
                (None, false) => " (time limit, still moving)".to_string(),
            }
        )
    }
}

/// Runs the packing under gravity with every disk dynamic and reports each disk's displacement.
pub fn check_physics(packing: &Packing, params: &PhysicsCheckParams) -> Result<PhysicsReport> {
    params.validate()?;
    packing.box_spec.validate()?;
    // The check's own friction and pile mode rule; the solver records them too, so the report
    // does not carry two contradicting values.
    let mut solver = params.solver;
    solver.friction = params.friction;
    solver.pile = params.pile;
    let mut world = World::new(solver, packing.box_spec);
    let max_steps = ((params.time_limit / solver.dt).ceil() as usize).max(1);
    // A disk that leaves the box (through the floor of a deep pile of small disks, or tunnelling
    // past a wall) is a verdict on the packing, not a failed run: it is unstable.
    let mut left_box = Vec::new();
    let mut final_positions = Vec::with_capacity(packing.particles.len());
    let (settled, steps) = match params.pile {
        PileMode::Dynamic => {
            let handles: Vec<_> = packing
                .particles
                .iter()
                .map(|p| world.add_dynamic(&p.disk()))
                .collect();
            let outcome = match world.run_until_quiet(&handles, max_steps) {
                Ok(outcome) => outcome,
                Err((i, escape)) => {
                    left_box.push((i, escape));
                    (false, max_steps)
                }
            };
            final_positions.extend(handles.iter().map(|h| world.position(*h)));
            outcome
        }
        PileMode::Fixed => {
            let fixed: Vec<_> = packing
                .particles
                .iter()
                .map(|p| world.add_fixed(&p.disk()))
                .collect();
            // One body is freed in turn as each disk, its fixed twin moved out of the way.
            let probe = world.add_dynamic(
                &packing
                    .particles
                    .first()
                    .map_or(crate::geometry::Disk::new(0.0, 0.0, 1.0), |p| p.disk()),
            );
            world.park(probe);
            let (mut all_settled, mut longest) = (true, 0);
            for (i, p) in packing.particles.iter().enumerate() {
                world.move_fixed(fixed[i], None);
                world.reset_dynamic(probe, &p.disk());
                let (settled, steps) = match world.run_until_quiet(&[probe], max_steps) {
                    Ok(outcome) => outcome,
                    Err((_, escape)) => {
                        left_box.push((i, escape));
                        (false, max_steps)
                    }
                };
                all_settled &= settled;
                longest = longest.max(steps);
                final_positions.push(world.position(probe));
                world.park(probe);
                world.move_fixed(fixed[i], Some(&p.disk()));
            }
            (all_settled, longest)
        }
    };
    let displacements: Vec<Displacement> = packing
        .particles
        .iter()
        .zip(&final_positions)
        .enumerate()
        .map(|(i, (p, &(x, y)))| {
            let (dx, dy) = (x - p.x, y - p.y);
            Displacement {
                particle: i,
                draw: p.draw,
                dx,
                dy,
                distance: dx.hypot(dy),
            }
        })
        .collect();
    let unstable = displacements
        .iter()
        .filter(|d| d.distance > params.threshold || left_box.iter().any(|(i, _)| *i == d.particle))
        .map(|d| d.particle)
        .collect();
    let left_box = left_box
        .into_iter()
        .map(|(i, escape)| LeftBox {
            particle: i,
            draw: packing.particles[i].draw,
            how: escape.describe(),
        })
        .collect();
    Ok(PhysicsReport {
        params: PhysicsCheckParams { solver, ..*params },
        settled,
        time: steps as f64 * solver.dt,
        unstable,
        max_distance: displacements
            .iter()
            .map(|d| d.distance)
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max),
        displacements,
        left_box,
    })
}
