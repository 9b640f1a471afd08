//! Physical validation: is a packing stable under gravity when every disk is free to move?
//!
//! The packing is loaded into a rapier2d world (the deposition strategy's harness, so the same
//! measured contact settings apply) with every disk a dynamic body, frictionless unless asked,
//! and run until all disks are quiet or a time limit. A disk that moved more than a threshold is
//! unstable. For envelope packings this finds the paper's Fig. 14 artifact: a disk resting
//! against the imaginary wall that the highest boundary line hangs from an overhang rolls off.
//!
//! Stable disks still move a little: the soft contacts compress under the pile's weight (about
//! 0.005 mm per contact at the default 960 Hz), which is why the threshold is far above that.
//!
//! ## References
//! Konishi (1971) Fig. 14 (unrealistic packings); `shared/RAPIER.md`.

use serde::Serialize;

use crate::deposition::{RigidBodyParams, World};
use crate::error::{Error, Result};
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
    /// The solver settings (time step, contact stiffness, damping, settle window).
    pub solver: RigidBodyParams,
}

impl Default for PhysicsCheckParams {
    fn default() -> Self {
        PhysicsCheckParams {
            friction: 0.0,
            threshold: 0.5,
            time_limit: 2.0,
            solver: RigidBodyParams::default(),
        }
    }
}

impl PhysicsCheckParams {
    pub fn validate(&self) -> Result<()> {
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(Error::flag(
                "--friction",
                format!("must be a non-negative number, got {}", self.friction),
            ));
        }
        if !(self.threshold.is_finite() && self.threshold > 0.0) {
            return Err(Error::flag(
                "--threshold",
                format!("must be a positive number of mm, got {}", self.threshold),
            ));
        }
        if !(self.time_limit.is_finite() && self.time_limit > 0.0) {
            return Err(Error::flag(
                "--time-limit",
                format!("must be a positive number of s, got {}", self.time_limit),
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
    /// Simulated time, s.
    pub time: f64,
    /// Indices (in `particles`) of the disks that moved more than the threshold.
    pub unstable: Vec<usize>,
    pub max_distance: Mm,
    /// Every disk, in file order.
    pub displacements: Vec<Displacement>,
}

impl PhysicsReport {
    pub fn passes(&self) -> bool {
        self.unstable.is_empty()
    }

    /// The one-line verdict `check --physics` prints.
    pub fn verdict(&self) -> String {
        let status = if self.passes() { "ok" } else { "FAIL" };
        let listed: Vec<String> = self.unstable.iter().map(|i| i.to_string()).collect();
        let unstable = if listed.is_empty() {
            "none".to_string()
        } else {
            listed.join(", ")
        };
        format!(
            "{status}: {} particles, {} unstable (moved more than {} mm): {unstable}; max displacement {:.3} mm after {:.2} s{}",
            self.displacements.len(),
            self.unstable.len(),
            self.params.threshold,
            self.max_distance,
            self.time,
            if self.settled { "" } else { " (time limit, still moving)" }
        )
    }
}

/// Runs the packing under gravity with every disk dynamic and reports each disk's displacement.
pub fn check_physics(packing: &Packing, params: &PhysicsCheckParams) -> Result<PhysicsReport> {
    params.validate()?;
    packing.box_spec.validate()?;
    let mut solver = params.solver;
    solver.friction = params.friction;
    let mut world = World::new(solver, packing.box_spec);
    let handles: Vec<_> = packing
        .particles
        .iter()
        .map(|p| world.add_dynamic(&p.disk()))
        .collect();
    let max_steps = ((params.time_limit / solver.dt).ceil() as usize).max(1);
    let (settled, steps) = world
        .run_until_quiet(&handles, max_steps)
        .map_err(|(i, e)| {
            Error::deposition(format!(
                "check --physics: particle {i} (draw {}) {}",
                packing.particles[i].draw,
                e.describe()
            ))
        })?;
    let displacements: Vec<Displacement> = packing
        .particles
        .iter()
        .zip(&handles)
        .enumerate()
        .map(|(i, (p, h))| {
            let (x, y) = world.position(*h);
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
        .filter(|d| d.distance > params.threshold)
        .map(|d| d.particle)
        .collect();
    Ok(PhysicsReport {
        params: *params,
        settled,
        time: steps as f64 * solver.dt,
        unstable,
        max_distance: displacements.iter().map(|d| d.distance).fold(0.0, f64::max),
        displacements,
    })
}
