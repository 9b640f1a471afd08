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
//! ([`PhysicsCheckParams::nudge`], default 0.03 mm) to the right and to the left, and its
//! displacement is the largest of the three (`Displacement::nudge` says which run). The nudge is a
//! sideways speed that the damping stops after ε of free travel, not a jump, so it pushes into no
//! neighbour: a disk in a valley climbs back to its bottom, one on the floor (neutral) stays ε
//! away, one on a crest rolls off. In `dynamic` mode, where one run per disk would cost N runs of
//! the whole pile, all disks are nudged at once, alternately right and left by index, and then
//! the mirror of that: each disk is nudged both ways, and away from its neighbours.
//!
//! Why 0.03 mm, measured with `--pile fixed` on packings of presets A–C (pcg seeds 1–20 each:
//! 2,742 rapier disks made before its settle test learned to reject crests, 2,711 envelope
//! disks, and the rolling packings; then rolling packings of seeds 1–200):
//! - it must beat the settle test: a disk nudged x off a crest of radius R = r + r_k creeps at
//!   g·x / (c·R) (damping c = 300 /s). A nudged run is only quiet after four settle windows
//!   (creep below 0.01 mm/s), so ε = 0.03 mm sees crests up to R ≈ 100 mm (the presets reach
//!   50), and within the 4 s time limit a disk on the crest of R = 50 mm leaves by 1.1 mm
//!   (the wall column and a mid-box column of two 50 mm disks, `tests/crest.rs`; 0.02 mm: 0.74 mm,
//!   close to the 0.5 mm threshold). With 0.05 mm it found the same 15 crest disks of the old
//!   rapier packings (3 / 6 / 6; the other crest balances are caged by later disks) as 0.1 and
//!   0.2 mm did with the plain window and 2 s; 0.05 mm with those missed two (R = 30 and 40 mm).
//! - it must not move stable disks. An exact rest can lie very near a crest: in rolling packings
//!   of seeds 1–200, four disks (A 56, B 66, B 138, C 191) rest 0.06–0.09° off the top of the disk
//!   below, held by a side support, and a 0.05 mm nudge (as much arc as 0.06° at R = 50 mm) pushed
//!   each over that crest; 0.03 mm flags none of them. The envelope's counts are the same with and
//!   without the nudge, and no disk of the crest-free rapier packings is flagged. At 0.07 mm a
//!   valley disk 0.046 mm from the top of one support is (C seed 17).
//!   The nudge reads as "unstable to a sideways nudge of ε"; `--nudge 0` turns it off.
//! - a shift of the disk's start by ε instead (a jump into its neighbours) made a disk wedged
//!   between two disks at ±88° squeeze through them: the speed form does not.
//!
//! **Jammed disks.** A disk held between two nearly opposite side contacts (at least
//! [`JAM_ANGLE_DEG`] apart; the rolling packings' were 176.6–179.7°, in slots 0.0004–0.019 mm
//! narrower than the disk) is carried by many times its weight, and rapier's soft contacts let
//! it squeeze through where rigid disks cannot pass. It is listed in `jammed`, not as unstable:
//! over the packings above, 4 envelope disks (51 / 55 / 72 unstable became 50 / 54 / 70) and one
//! rolling disk (C seed 20).
//!
//! It costs three runs per stable disk, the nudged ones at least four settle windows long.
//!
//! ## References
//! Konishi (1971) Fig. 14 (unrealistic packings); `docs/rapier.md`.

use crate::parameter::{Parameter, Reason};
use serde::{Serialize, Serializer};

use super::{holds_up, support_angles};
use crate::error::{num, Error, Result};
use crate::geometry::{Disk, Point};
use crate::lammps::{free_disks, ContactModel, FreeRequest, Lammps, LammpsParams};
use crate::packing::{Packing, Particle};
use crate::physics::{PileMode, RigidBodyParams, World};
use crate::Mm;

/// The physics engine that frees the disks (`--engine`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Engine {
    /// rapier2d, the project's own rigid-body harness: soft contacts, a coarse time step.
    #[default]
    Rapier,
    /// LAMMPS (an external program, found as [`crate::lammps::Lammps::find`] says): stiff Hooke
    /// contacts with history, a fine time step ([`crate::lammps`]).
    Lammps,
}

/// Settings of [`check_physics`]. A report records the settings of its engine only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhysicsCheckParams {
    /// Which engine frees the disks (`--engine`, default rapier).
    pub engine: Engine,
    /// Friction coefficient of every pair (`--friction`, default 0 like the deposition).
    pub friction: f64,
    /// Friction of the floor and walls (`--wall-friction`, default `None`: [`Self::friction`]).
    pub wall_friction: Option<f64>,
    /// A disk that moved more than this is unstable, mm (`--threshold`, default 0.5, the paper's
    /// grid step: far above the ≈ 0.01 mm that stable disks settle by under load).
    pub threshold: Mm,
    /// Simulated time limit, s (`--time-limit`, default 4: at the damping of 300 /s a disk on a
    /// 5° slope moves 10 mm in that time, and one nudged 0.03 mm off a crest of R = r + r_k =
    /// 50 mm, the presets' largest, leaves it by 1.1 mm).
    pub time_limit: f64,
    /// The sideways nudge ε, mm (`--nudge`, default 0.03; 0 turns it off): besides the run from
    /// where it was recorded, each disk is let go with a sideways speed that carries it ε to the
    /// right, then ε to the left, so that a disk balanced on a crest rolls off (module doc). Less
    /// than the threshold, which a neutral disk on the floor would otherwise pass.
    pub nudge: Mm,
    /// One disk at a time on the others held fixed (`--pile fixed`, default: the paper's own
    /// question) or all disks free at once (`dynamic`).
    pub pile: PileMode,
    /// rapier's settings (time step, contact stiffness, damping, settle window), for the rapier
    /// engine.
    pub solver: RigidBodyParams,
    /// LAMMPS' settings (overlap target, damping, drag, ranks); in a report only with the LAMMPS
    /// engine, whose derived contact model [`PhysicsReport::lammps_model`] gives.
    pub lammps: LammpsParams,
}

impl Serialize for PhysicsCheckParams {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("PhysicsCheckParams", 8)?;
        s.serialize_field("engine", &self.engine)?;
        s.serialize_field("friction", &self.friction)?;
        if let Some(w) = self.wall_friction {
            s.serialize_field("wall_friction", &w)?;
        }
        s.serialize_field("threshold", &self.threshold)?;
        s.serialize_field("time_limit", &self.time_limit)?;
        s.serialize_field("nudge", &self.nudge)?;
        s.serialize_field("pile", &self.pile)?;
        match self.engine {
            Engine::Rapier => s.serialize_field("solver", &self.solver)?,
            Engine::Lammps => s.serialize_field("lammps", &self.lammps)?,
        }
        s.end()
    }
}

impl Default for PhysicsCheckParams {
    fn default() -> Self {
        PhysicsCheckParams {
            engine: Engine::Rapier,
            friction: 0.0,
            wall_friction: None,
            threshold: 0.5,
            time_limit: 4.0,
            nudge: 0.03,
            pile: PileMode::Fixed,
            solver: RigidBodyParams::default(),
            lammps: LammpsParams::default(),
        }
    }
}

/// The longest simulated time of `check --physics`, s: a loose pile settles or shows its unstable
/// disks within a few seconds (the default is 2), and each second costs a pass over every disk
/// per time step.
pub const MAX_TIME_LIMIT: f64 = 60.0;

impl PhysicsCheckParams {
    /// Checks every setting, naming the flag that is wrong.
    pub fn validate(&self) -> Result<()> {
        Error::check_non_negative(Parameter::Friction, self.friction)?;
        if let Some(reason) = crate::error::length_problem(self.threshold, false) {
            return Err(Error::invalid(Parameter::Threshold, reason));
        }
        if !(self.time_limit.is_finite()
            && self.time_limit > 0.0
            && self.time_limit <= MAX_TIME_LIMIT)
        {
            return Err(Error::invalid(
                Parameter::TimeLimit,
                format!(
                    "must be a positive number of s up to {MAX_TIME_LIMIT}, got {}",
                    num(self.time_limit)
                ),
            ));
        }
        if !(self.nudge.is_finite() && self.nudge >= 0.0 && self.nudge < self.threshold) {
            return Err(Error::invalid(
                Parameter::Nudge,
                Reason::from("must be a non-negative number of mm below ")
                    .cite(Parameter::Threshold)
                    .then(format!(
                        " ({}), got {}",
                        num(self.threshold),
                        num(self.nudge)
                    )),
            ));
        }
        if self.nudge > 0.0 && self.solver.linear_damping <= 0.0 {
            return Err(Error::invalid(
                Parameter::Nudge,
                "needs a positive linear damping, which turns the nudge into a distance",
            ));
        }
        if let Some(w) = self.wall_friction {
            Error::check_non_negative(Parameter::WallFriction, w)?;
        }
        if self.engine == Engine::Lammps {
            return self.lammps.validate();
        }
        self.solver.validate()?;
        // A nudge is a speed; past rapier's speed cap it would carry the disk no farther.
        if self.nudge > crate::physics::max_nudge(&self.solver) {
            return Err(Error::invalid(
                Parameter::Nudge,
                format!(
                    "at most {} mm: a nudge is a speed, and rapier's cap of 400 mm/s carries a disk no farther; got {}",
                    crate::physics::max_nudge_shown(&self.solver),
                    num(self.nudge)
                ),
            ));
        }
        Ok(())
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
    /// Displacement in y, mm.
    pub dy: Mm,
    /// Length of the displacement, mm.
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
        // A run that ends nowhere (NaN) is kept: it is never dropped as "not farther".
        if nudge == 0.0 || distance > self.distance || distance.is_nan() {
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
    /// The settings of the check.
    pub params: PhysicsCheckParams,
    /// The contact model LAMMPS ran with (kn, damping, time step), with the LAMMPS engine.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lammps_model: Option<ContactModel>,
    /// Whether every disk came to rest before the time limit.
    pub settled: bool,
    /// Simulated time, s (with `--pile fixed`: the longest of the one-disk runs).
    pub time: f64,
    /// Indices (in `particles`) of the disks that moved more than the threshold.
    pub unstable: Vec<usize>,
    /// The largest displacement of any disk, mm (runs that ended nowhere left out).
    pub max_distance: Mm,
    /// Every disk, in file order.
    pub displacements: Vec<Displacement>,
    /// Disks that moved more than the threshold but are jammed where the file has them: held
    /// between two nearly opposite contacts, which rigid disks cannot pass, and squeezed through
    /// by the soft contacts ([`JAM_ANGLE_DEG`]). Not counted as unstable.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub jammed: Vec<usize>,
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
    /// Its draw index.
    pub draw: usize,
    /// Where it went, e.g. `left the box (centre at x = 12.000, y = -0.001 mm)`.
    pub how: String,
}

impl PhysicsReport {
    /// Whether no disk is unstable.
    pub fn passes(&self) -> bool {
        self.unstable.is_empty()
    }

    /// The one-line verdict `check --physics` prints.
    pub fn verdict(&self) -> String {
        let status = if self.passes() { "ok" } else { "FAIL" };
        let labels = |disks: &[usize]| -> String {
            disks
                .iter()
                .map(|&i| {
                    let draw = self.displacements.get(i).map_or(i, |d| d.draw);
                    crate::packing::disk_label(i, draw)
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        let unstable = if self.unstable.is_empty() {
            "none".to_string()
        } else {
            labels(&self.unstable)
        };
        format!(
            "{status}: {} particles, {} unstable (moved more than {} mm): {unstable}; max displacement {} mm after {:.2} s{}{}{}",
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
            },
            if self.jammed.is_empty() {
                String::new()
            } else {
                format!(
                    "; not counted: {} jammed between nearly opposite contacts, squeezed through by the soft contacts: {}",
                    self.jammed.len(),
                    labels(&self.jammed)
                )
            },
            match &self.lammps_model {
                Some(m) => format!(
                    " (LAMMPS: Hooke contacts kn {:.3e}, time step {:.3e} s)",
                    m.kn, m.dt
                ),
                None => String::new(),
            }
        )
    }
}

/// Runs the packing under gravity with every disk dynamic and reports each disk's displacement,
/// in the engine [`PhysicsCheckParams::engine`] names.
pub fn check_physics(packing: &Packing, params: &PhysicsCheckParams) -> Result<PhysicsReport> {
    params.validate()?;
    packing.box_spec.validate()?;
    match params.engine {
        Engine::Rapier => check_with_rapier(packing, params),
        Engine::Lammps => check_with_lammps(packing, params, &Lammps::find(params.lammps.ranks)?),
    }
}

/// [`check_physics`] in LAMMPS, found as `lammps`.
pub fn check_with_lammps(
    packing: &Packing,
    params: &PhysicsCheckParams,
    lammps: &Lammps,
) -> Result<PhysicsReport> {
    params.validate()?;
    packing.box_spec.validate()?;
    let request = FreeRequest {
        pile: params.pile,
        friction: params.friction,
        wall_friction: params.wall_friction.unwrap_or(params.friction),
        time_limit: params.time_limit,
        nudge: params.nudge,
        threshold: params.threshold,
    };
    let lammps_params = LammpsParams {
        ranks: lammps.ranks,
        ..params.lammps
    };
    let runs = free_disks(packing, &request, &lammps_params, lammps)?;
    let mut displacements = at_rest(packing);
    let mut left_box: Vec<(usize, String)> = Vec::new();
    let b = packing.box_spec;
    let mut last_run = None;
    for end in &runs.ends {
        // As rapier's whole-pile check stops at a disk that left the box, later runs count not.
        if params.pile == PileMode::Dynamic
            && !left_box.is_empty()
            && last_run.is_some_and(|r| r < end.run)
        {
            break;
        }
        last_run = Some(end.run);
        let p = &packing.particles[end.particle];
        match end.centre {
            None => left_box.push((end.particle, "left the box (lost by LAMMPS)".to_string())),
            Some(Point { x, y }) => {
                if !(x.is_finite() && y.is_finite()) {
                    left_box.push((end.particle, "got a non-finite position".to_string()));
                } else if x < 0.0 || x > b.width || y < 0.0 {
                    left_box.push((
                        end.particle,
                        format!(
                            "left the box (centre at x = {}, y = {} mm)",
                            crate::error::fixed(x, 3),
                            crate::error::fixed(y, 3)
                        ),
                    ));
                }
                displacements[end.particle].keep_larger(p, end.nudge, (x, y));
            }
        }
    }
    Ok(finish(
        packing,
        PhysicsCheckParams {
            lammps: lammps_params,
            ..*params
        },
        displacements,
        left_box,
        runs.settled,
        runs.time,
        Some(runs.model),
    ))
}

/// Every disk where the file has it, before any run.
fn at_rest(packing: &Packing) -> Vec<Displacement> {
    packing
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
        .collect()
}

/// [`check_physics`] in rapier.
fn check_with_rapier(packing: &Packing, params: &PhysicsCheckParams) -> Result<PhysicsReport> {
    // The check's own friction and pile mode rule; the solver records them too, so the report
    // does not carry two contradicting values.
    let mut solver = params.solver;
    solver.friction = params.friction;
    solver.wall_friction = params.wall_friction;
    solver.pile = params.pile;
    let mut world = World::new(solver, packing.box_spec);
    let max_steps = ((params.time_limit / solver.dt).ceil() as usize).max(1);
    // A disk that leaves the box (through the floor of a deep pile of small disks, or tunnelling
    // past a wall) is a verdict on the packing, not a failed run: it is unstable.
    let mut left_box = Vec::new();
    // Runs: every disk as recorded, then nudged sideways by +ε and by −ε; a disk's displacement
    // is the largest over the runs that free it.
    let offsets = params.nudge_offsets();
    let mut displacements = at_rest(packing);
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
                let own = |j: usize| if j.is_multiple_of(2) { offset } else { -offset };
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
                    world.set_settle_window(if offset == 0.0 {
                        solver.settle_window
                    } else {
                        NUDGED_SETTLE_WINDOW_FACTOR * solver.settle_window
                    });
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
    let left_box = left_box
        .into_iter()
        .map(|(i, escape)| (i, escape.describe()))
        .collect();
    Ok(finish(
        packing,
        PhysicsCheckParams { solver, ..*params },
        displacements,
        left_box,
        settled,
        steps as f64 * solver.dt,
        None,
    ))
}

/// The report from each disk's largest displacement and the disks that left the box: the
/// unstable disks (moved past the threshold, or left, or ended nowhere) but for the jammed ones.
fn finish(
    packing: &Packing,
    params: PhysicsCheckParams,
    displacements: Vec<Displacement>,
    left_box: Vec<(usize, String)>,
    settled: bool,
    time: f64,
    lammps_model: Option<ContactModel>,
) -> PhysicsReport {
    // A non-finite displacement (a run that blew up) is unstable, never silently fine.
    let moved: Vec<usize> = displacements
        .iter()
        .filter(|d| d.distance.is_nan() || d.distance > params.threshold)
        .map(|d| d.particle)
        .collect();
    // Only rapier's soft contacts let a jammed disk through; LAMMPS' stiff ones do not, so there
    // a jammed disk that moved counts.
    let (jammed, moved): (Vec<usize>, Vec<usize>) = moved
        .into_iter()
        .partition(|&i| lammps_model.is_none() && is_jammed(packing, i));
    let mut unstable: Vec<usize> = moved;
    unstable.extend(left_box.iter().map(|(i, _)| *i));
    unstable.sort_unstable();
    unstable.dedup();
    let left_box = left_box
        .into_iter()
        .map(|(i, how)| LeftBox {
            particle: i,
            draw: packing.particles[i].draw,
            how,
        })
        .collect();
    PhysicsReport {
        params,
        lammps_model,
        jammed,
        settled,
        time,
        unstable,
        max_distance: displacements
            .iter()
            .map(|d| d.distance)
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max),
        displacements,
        left_box,
    }
}

/// A nudged run is quiet only after this many times the settle window: a disk nudged x off a
/// crest creeps at g·x / (c·R), and the longer window sees creep down to a quarter of the
/// speed (0.01 mm/s at the defaults), so a 0.03 mm nudge shows crests up to R ≈ 100 mm.
const NUDGED_SETTLE_WINDOW_FACTOR: usize = 4;

/// Contacts closer than this count for the jam test, mm: rapier packings rest within 0.004 mm of
/// their supports, exact ones within 1e-9 mm, and no disk rests across a larger gap.
const JAM_CONTACT_TOLERANCE: Mm = 0.005;

/// Two contacts whose normals are at least this far apart jam a disk, degrees: they squeeze it
/// with at least 1 / (2 cos(θ/2)) = 5.8 times the force a single support would carry, and the
/// soft contacts give way by that much more.
pub const JAM_ANGLE_DEG: f64 = 170.0;

/// Whether particle `i` of `packing` is held where the file has it (frictionless, by all the
/// other disks and the box) with two nearly opposite side contacts: rigid disks cannot squeeze
/// through such a slot, rapier's soft contacts let them (the rolling strategy's jammed disks
/// were 176.6–179.7° apart, in slots 0.0004–0.019 mm narrower than the disk, and went through).
fn is_jammed(packing: &Packing, i: usize) -> bool {
    let disk = packing.particles[i].disk();
    let others: Vec<Disk> = packing
        .particles
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != i)
        .map(|(_, p)| p.disk())
        .collect();
    jams(&support_angles(
        &disk,
        &others,
        &packing.box_spec,
        JAM_CONTACT_TOLERANCE,
    ))
}

/// Whether support normals at `angles` (as [`support_angles`] gives them) hold a disk up and
/// jam it: two side contacts (within 45° of horizontal) at least [`JAM_ANGLE_DEG`] apart. A
/// disk between one below and one on top is a column, not a jam.
pub fn jams(angles: &[f64]) -> bool {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, TAU};
    let opposite = JAM_ANGLE_DEG.to_radians();
    let side: Vec<f64> = angles
        .iter()
        .copied()
        .filter(|a| (a.abs() - FRAC_PI_2).abs() <= FRAC_PI_4)
        .collect();
    holds_up(angles)
        && side.iter().enumerate().any(|(k, a)| {
            side[k + 1..].iter().any(|b| {
                let apart = (a - b).abs() % TAU;
                apart.min(TAU - apart) >= opposite
            })
        })
}
