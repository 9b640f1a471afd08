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
//! ## The nudge: unstable balances
//! A disk exactly on the top of a single support (a crest; for instance the wall column, a disk
//! clamped to x = r on a same-size disk at x = r) is in equilibrium, but an unstable one: any real
//! disturbance topples it, yet let go from where it is it never moves. So besides the run from
//! where the file has it, each disk is let go twice more, nudged sideways by ε
//! ([`PhysicsCheckParams::nudge`], default 0.1 mm) to the right and to the left, and its
//! displacement is the largest of the three (`Displacement::nudge` says which run). The nudge is a
//! sideways speed that the damping stops after ε of free travel, not a jump, so it pushes into no
//! neighbour: a disk in a valley climbs back to its bottom, one on the floor (neutral) stays ε
//! away, one on a crest rolls off. In `dynamic` mode, where one run per disk would cost N runs of
//! the whole pile, all disks are nudged at once, alternately right and left by index, and then
//! the mirror of that: each disk is nudged both ways, and away from its neighbours.
//!
//! Why 0.1 mm, measured with `--pile fixed` on packings of presets A–C (pcg seeds 1–20 each: 2,742
//! rapier disks, made before its settle test learned to reject crests, and 2,711 envelope disks):
//! - it must beat the settle test: a disk nudged x off a crest of radius R = r + r_k creeps at
//!   g·x / (c·R) (damping c = 300 /s), and the run stops as quiet below 0.04 mm/s, so a crest is
//!   only seen for R < 82 mm at ε = 0.1 (the presets' largest R is 50 mm). At 0.05 two of the 15
//!   crest disks found at 0.1 (R = 30 and 40 mm) were missed; 0.15 and 0.2 found no more crests.
//! - it must not move stable disks: the envelope's unstable disks stay 51 / 55 / 72 with and
//!   without the nudge, and of the rapier disks only one in a valley is flagged beside the 15
//!   crests (3 / 6 / 6): its centre is 0.046 mm from the crest of one support, wedged there by
//!   a side contact, so a 0.1 mm nudge does tip it (0.15 mm adds one at 0.12 mm, 0.2 mm one at
//!   0.15 mm).
//!   The nudge therefore reads as "unstable to a sideways nudge of ε"; `--nudge 0` turns it off.
//! - a shift of the disk's start by ε instead (a jump into its neighbours) made a disk wedged
//!   between two disks at ±88° squeeze through them: the speed form does not.
//!
//! It costs three runs per stable disk (a packing of C: 8 ms without, 27 ms with).
//!
//! ## References
//! Konishi (1971) Fig. 14 (unrealistic packings); `shared/RAPIER.md`.

use serde::Serialize;

use crate::deposition::{PileMode, RigidBodyParams, World};
use crate::error::{num, Error, Result};
use crate::geometry::Disk;
use crate::packing::{Packing, Particle};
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
    /// The sideways nudge ε, mm (`--nudge`, default 0.1; 0 turns it off): besides the run from
    /// where it was recorded, each disk is let go with a sideways speed that carries it ε to the
    /// right, then ε to the left, so that a disk balanced on a crest rolls off (module doc). Less
    /// than the threshold, which a neutral disk on the floor would otherwise pass.
    pub nudge: Mm,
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
            nudge: 0.1,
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
        if !(self.nudge.is_finite() && self.nudge >= 0.0 && self.nudge < self.threshold) {
            return Err(Error::flag(
                "--nudge",
                format!(
                    "must be a non-negative number of mm below --threshold ({}), got {}",
                    num(self.threshold),
                    num(self.nudge)
                ),
            ));
        }
        if self.nudge > 0.0 && self.solver.linear_damping <= 0.0 {
            return Err(Error::flag(
                "--nudge",
                "needs a positive linear damping, which turns the nudge into a distance",
            ));
        }
        self.solver.validate()
    }

    /// The nudged runs' offsets of a disk's start in x: +ε and −ε, none with ε = 0.
    fn nudge_offsets(&self) -> Vec<Mm> {
        if self.nudge > 0.0 {
            vec![self.nudge, -self.nudge]
        } else {
            Vec::new()
        }
    }
}

/// How far one disk moved.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Displacement {
    /// Index in `particles`.
    pub particle: usize,
    /// Its draw index.
    pub draw: usize,
    /// Displacement in the run that moved it most, mm.
    pub dx: Mm,
    pub dy: Mm,
    pub distance: Mm,
    /// That run's sideways nudge of the disk, mm: 0 as recorded, +ε or −ε.
    pub nudge: Mm,
}

impl Displacement {
    /// Takes the run that ended at `(x, y)` from a start nudged by `nudge` if it moved the disk
    /// farther than the runs before (the un-nudged run comes first and is always taken).
    fn keep_larger(&mut self, p: &Particle, nudge: Mm, (x, y): (f64, f64)) {
        let (dx, dy) = (x - p.x, y - p.y);
        let distance = dx.hypot(dy);
        if nudge == 0.0 || distance > self.distance {
            *self = Displacement {
                dx,
                dy,
                distance,
                nudge,
                ..*self
            };
        }
    }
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
        let listed: Vec<String> = self.unstable.iter().map(|i| i.to_string()).collect();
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
    // Runs: every disk as recorded, then nudged sideways by +ε and by −ε; a disk's displacement
    // is the largest over the runs that free it.
    let offsets = params.nudge_offsets();
    let mut displacements: Vec<Displacement> = packing
        .particles
        .iter()
        .enumerate()
        .map(|(i, p)| Displacement {
            particle: i,
            draw: p.draw,
            dx: 0.0,
            dy: 0.0,
            distance: 0.0,
            nudge: 0.0,
        })
        .collect();
    let (mut settled, mut steps) = (true, 0);
    match params.pile {
        PileMode::Dynamic => {
            let handles: Vec<_> = packing
                .particles
                .iter()
                .map(|p| world.add_dynamic(&p.disk()))
                .collect();
            // All free, one run per nudged disk would cost N runs of the whole pile: instead
            // every disk is nudged at once, alternately right and left by its index, then the
            // mirror of that, so that each is nudged both ways and against its neighbours.
            for offset in std::iter::once(0.0).chain(offsets.iter().copied()) {
                for (p, h) in packing.particles.iter().zip(&handles) {
                    world.reset_dynamic(*h, &p.disk());
                }
                let own = |j: usize| if j % 2 == 0 { offset } else { -offset };
                for (j, h) in handles.iter().enumerate() {
                    world.nudge(*h, own(j));
                }
                let (run_settled, run_steps) = match world.run_until_quiet(&handles, max_steps) {
                    Ok(outcome) => outcome,
                    Err((i, escape)) => {
                        left_box.push((i, escape));
                        (false, max_steps)
                    }
                };
                settled &= run_settled;
                steps = steps.max(run_steps);
                for (j, h) in handles.iter().enumerate() {
                    displacements[j].keep_larger(&packing.particles[j], own(j), world.position(*h));
                }
                if !left_box.is_empty() {
                    break; // the run stopped; the nudged ones would stop the same way
                }
            }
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
                    .map_or(Disk::new(0.0, 0.0, 1.0), |p| p.disk()),
            );
            world.park(probe);
            for (i, p) in packing.particles.iter().enumerate() {
                world.move_fixed(fixed[i], None);
                for offset in std::iter::once(0.0).chain(offsets.iter().copied()) {
                    world.reset_dynamic(probe, &p.disk());
                    world.nudge(probe, offset);
                    let (run_settled, run_steps) = match world.run_until_quiet(&[probe], max_steps)
                    {
                        Ok(outcome) => outcome,
                        Err((_, escape)) => {
                            left_box.push((i, escape));
                            (false, max_steps)
                        }
                    };
                    settled &= run_settled;
                    steps = steps.max(run_steps);
                    displacements[i].keep_larger(p, offset, world.position(probe));
                    // The next run starts without this one's contact pairs.
                    world.park(probe);
                    if displacements[i].distance > params.threshold
                        || left_box.last().is_some_and(|(j, _)| *j == i)
                    {
                        break; // unstable already: a nudge cannot say more
                    }
                }
                world.move_fixed(fixed[i], Some(&p.disk()));
            }
        }
    }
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
