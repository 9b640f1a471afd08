//! The rigid-body reference: each disk is dropped into a rapier2d world and falls "gently, as in
//! water" until it rests (`--method rapier`).
//!
//! The box is three fixed walls (floor, left, right). A disk is released at rest at its drop
//! point, clamped by the wall rule, just above the highest boundary line there (so it starts
//! clear of every disk and its first contact is the one straight below), with no bounce
//! (restitution 0), a strong linear damping so that inertia does not carry it past a rest point,
//! and friction 0 unless asked. It has settled when it has neither moved more than
//! [`RigidBodyParams::settle_distance`] nor been faster than [`RigidBodyParams::settle_speed`]
//! for [`RigidBodyParams::settle_window`] consecutive steps: the velocity alone is not enough,
//! because after an impact the solver pushes a disk out of overlap while `linvel()` reads 0
//! (`docs/rapier.md`). Nor is a quiet disk always at rest: frictionless, one balanced on the
//! top of a single disk (a crest) creeps off it too slowly for that test, or not at all on an
//! exact top (the wall column: a disk clamped to x = r on a same-size disk at x = r), and
//! would be accepted in an unstable balance. So a quiet disk on a crest
//! ([`crest_nudge_direction`]) is nudged sideways ([`RigidBodyParams::crest_nudge`]) and the
//! simulation goes on until it is quiet somewhere stable; the side is downhill if it creeps, else
//! away from the wall, else to the right (the tie rule of `docs/rolling.md`).
//!
//! Two piles:
//! - [`PileMode::Fixed`] (default, the paper's assumption 1, §2.2): deposited disks never move.
//!   Each fall is simulated in a **local world**: a square around the falling disk (half-side
//!   4 (r + r_max) + 5 mm, room to roll four diameters), holding as parentless (fixed) colliders
//!   only the pile disks that reach into it and the pieces of wall and floor that do, with its origin at the
//!   disk's release point. When the disk nears the square's edge the world is rebuilt around it,
//!   keeping its velocity and the settle test's state. Two reasons:
//!   - rapier's positions are single precision: in one world of the whole box, past x ≈ 8,192 mm
//!     the spacing of f32 values (0.001–0.002 mm) reaches the settle test's 0.002 mm, and disks
//!     jittered and never settled (373 of 5,053 in a 30,000 mm box; all of them at 10⁶ mm). In
//!     a local world every coordinate is within a few hundred mm of 0 (f32 spacing 3e-5 mm),
//!     whatever the box's width or the pile's height; the shift is kept in f64.
//!   - the cost of a fall depends on the square's contents only, not on the pile's size, and
//!     the answer only on the pile (no world state carries over from one disk to the next).
//! - [`PileMode::Dynamic`]: every disk stays a dynamic body and the pile may rearrange; a step ends
//!   when the new disk and the whole pile are at rest, and the driver takes the moved positions
//!   through [`Deposition::commit`].
//!
//! Rapier settings, all measured on the paper's box and presets (`docs/rapier.md` lists the
//! traps): millimetres with `length_unit` 1 (1000 scales the sleep threshold and the contact
//! recycling distance so that disks fall asleep or stall before rest), contact recycling off (its
//! distances can be stale), sleeping off for the falling disk, and contacts much stiffer than the
//! default 30/60 Hz, which leave resting disks overlapping by millimetres.
//!
//! ## References
//! Konishi (1971) §2.2 (assumptions: slow vertical descent, deposited disks fixed, slopes are
//! descended), §3 (the wall rule); `docs/rapier.md` (rapier2d 0.36 facts).

use rapier2d::prelude::{
    ColliderBuilder, ColliderHandle, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle, SharedShape,
    SpringCoefficients, Vector,
};
use serde::{Deserialize, Serialize};

use super::{Deposition, Pile, Rest, Work};
use crate::error::{Error, Result};
use crate::geometry::holds_up;
use crate::geometry::Disk;
use crate::packing::BoxSpec;
use crate::Mm;

/// Standard gravity in mm/s².
pub const GRAVITY: f64 = 9810.0;

/// Whether deposited disks stay put (`--pile`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PileMode {
    /// Deposited disks never move (the paper's assumption 1).
    Fixed,
    /// Every disk stays a dynamic body; the pile may rearrange under each new disk.
    Dynamic,
}

/// The rigid-body strategy's parameters, recorded in the packing file's `run.parameters`.
///
/// Figures quoted below were measured on sequential deposition in the paper's 250 × 125 mm box
/// (ΔH 10 mm, stop after 10 discards) with presets A, B and C, in a prototype with the same world
/// set-up and its own random draws, 60 seeds per preset, unless stated. Re-measured in grainpack
/// with the defaults (pcg seeds 1–20 per preset, `cargo bench --bench deposition`): deepest
/// disk–disk overlap 0.0018 / 0.0038 / 0.0068 mm (A / B / C), 495 / 459 / 416 steps per trial
/// (460 / 419 / 375 without the crest nudge), no disk unsettled, in local worlds (any width, see
/// the module docs; 1.5–2.3 ms per trial of wall time on a machine shared with other sessions);
/// one-step agreement with the exact rolling rests in the comparison report (README).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBodyParams {
    /// Time step, s. Default 1/480. The contact stiffness below needs it: at 1/240 s, 960 Hz
    /// contacts let one disk in 60 packings of C squeeze 0.04 mm into a floor gap 0.05 mm narrower
    /// than itself, and stiffer contacts at 1/240 s jitter and never settle. 1/480 s costs about
    /// twice the steps of 1/240 s (≈ 450–575 steps per trial).
    pub dt: f64,
    /// Solver iterations (substeps) per step. Default 4 (rapier's); 8 changed no overlap figure.
    pub substeps: usize,
    /// Natural frequency of the contact constraints, Hz, for disk–disk and disk–wall contacts.
    /// Default 960. Max disk–disk overlap after settling, fixed pile, dt 1/480 s: 240 Hz 0.037 mm,
    /// 480 Hz 0.028 mm, **960 Hz 0.0045 mm** (walls 0.0041 mm), 1200 Hz 0.0027 mm; 1440 Hz and
    /// above left disks jittering past `--max-steps`. Rapier's default is 30/60 Hz (≈ 4 mm).
    pub contact_hz: f64,
    /// Damping ratio ζ of the contact constraints. Default 10 (rapier's). ζ 1–5 gave no smaller
    /// overlaps and, at ζ 1, left disks unsettled.
    pub contact_damping_ratio: f64,
    /// Linear (and angular) damping, 1/s, applied as v ← v / (1 + dt·c): the "water". Default
    /// 300, terminal speed g/c ≈ 33 mm/s. One-step agreement with the envelope was the same at
    /// 100, 300 and 1000 (within 0.5 mm: 90–92 %), but 100 left 9 of 2,700 disks jittering
    /// unsettled and 1000 took 1.6 times the steps.
    pub linear_damping: f64,
    /// Coulomb friction coefficient of every pair (`--friction`). Default 0, as the paper's disks
    /// slide down any slope (assumption 2).
    pub friction: f64,
    /// Fixed or dynamic pile (`--pile`). Default fixed, the paper's assumption 1. Measured with a
    /// dynamic pile (A–C, seeds 1–5, 0.6–1.8 s per packing): max overlap 0.004–0.009 mm in 14 of
    /// 15 packings but 0.43 mm in one (two floor disks squeezed together under a wedge), and in 4
    /// of 15 a deposited disk was lifted up to 0.46 mm above H + ΔH by later ones (the stop rule
    /// only tests the new disk).
    pub pile: PileMode,
    /// Settled after this many consecutive quiet steps. Default 24 (0.05 s at 1/480 s); 48 changed
    /// no position.
    pub settle_window: usize,
    /// A quiet step: the disk is within this distance of where the quiet window began, mm.
    /// Default 0.002 (0.04 mm/s over the window, a slope of about 1e-6 at the default damping);
    /// 0.0005 changed the one-step agreement by less than 0.1 %.
    pub settle_distance: Mm,
    /// A quiet step: the disk's speed is below this, mm/s. Default 0.5.
    pub settle_speed: f64,
    /// Give up after this many steps and record the disk as unsettled (`--max-steps`). Default
    /// 20,000 (41.7 s); the slowest disk in 60 seeds × 3 presets took 3,600.
    pub max_steps: usize,
    /// How far above the highest boundary line at the drop point the disk is released, mm.
    /// Default 0.5.
    pub release_gap: Mm,
    /// The nudge that tips a disk off a crest, mm; 0 accepts a crest balance as rest (fixed pile
    /// only, see [`crest_nudge_direction`]). Default 0.05: a sideways speed that the damping
    /// stops after this distance of free travel, given again (up to [`MAX_CREST_NUDGES`] times)
    /// while the disk is quiet on a crest, so that a disk of any size leaves the slope on which
    /// it creeps too slowly for the settle test. Measured, pcg seeds 1–20 of A / B / C
    /// (`cargo bench --bench deposition`): rests on a crest 14 / 21 / 36 with 0, none with the
    /// default, one nudge in each of 16 / 27 / 52 trials (of 893 / 1,026 / 1,421); steps per
    /// trial 460 / 419 / 375 → 495 / 459 / 416, the deepest overlap unchanged.
    #[serde(default = "default_crest_nudge")]
    pub crest_nudge: Mm,
}

fn default_crest_nudge() -> Mm {
    RigidBodyParams::default().crest_nudge
}

/// A disk nudged off a crest this many times and still on one is recorded as unsettled.
pub const MAX_CREST_NUDGES: usize = 20;

/// Supports within this gap count for [`crest_nudge_direction`], mm: above the deepest resting
/// overlap of the soft contacts (0.0068 mm) and below any gap a disk rests across.
const CREST_CONTACT_TOLERANCE: Mm = 0.005;

/// A disk held by one disk and a wall is on a crest when its centre is within this horizontal
/// distance of that disk's centre, mm. The wall columns the settle test accepted sat 0.0001 and
/// 0.0002 mm off their support's top (single precision), the wall pushing them back; a disk
/// 0.0055 mm off is a true wedge that the exact rolling walk also keeps.
const CREST_OFFSET: Mm = 0.001;

impl Default for RigidBodyParams {
    fn default() -> Self {
        RigidBodyParams {
            dt: 1.0 / 480.0,
            substeps: 4,
            contact_hz: 960.0,
            contact_damping_ratio: 10.0,
            linear_damping: 300.0,
            friction: 0.0,
            pile: PileMode::Fixed,
            settle_window: 24,
            settle_distance: 0.002,
            settle_speed: 0.5,
            max_steps: 20_000,
            release_gap: 0.5,
            crest_nudge: 0.05,
        }
    }
}

impl RigidBodyParams {
    /// Checks every field; the message names the flag, or the field for those without one.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &'static str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::flag(
                    name,
                    format!("must be a positive number, got {}", crate::error::num(v)),
                ))
            }
        };
        let non_negative = |name: &'static str, v: f64| -> Result<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::flag(
                    name,
                    format!(
                        "must be a non-negative number, got {}",
                        crate::error::num(v)
                    ),
                ))
            }
        };
        positive("rigid-body parameter dt", self.dt)?;
        // One validator for flags and scenario fields alike: a step beyond these bounds either
        // skips whole disks per step or never lets a disk fall within the step limit.
        if !(MIN_DT..=MAX_DT).contains(&self.dt) {
            return Err(Error::flag(
                "rigid-body parameter dt",
                format!(
                    "must be within {} to 1/30 s (30 to 1e6 steps per second), got {}",
                    crate::error::num(MIN_DT),
                    crate::error::num(self.dt)
                ),
            ));
        }
        positive("rigid-body parameter contact_hz", self.contact_hz)?;
        if self.contact_hz > MAX_CONTACT_HZ {
            return Err(Error::flag(
                "rigid-body parameter contact_hz",
                format!(
                    "must be at most {} Hz (the finest time step's rate), got {}",
                    crate::error::num(MAX_CONTACT_HZ),
                    crate::error::num(self.contact_hz)
                ),
            ));
        }
        positive(
            "rigid-body parameter contact_damping_ratio",
            self.contact_damping_ratio,
        )?;
        non_negative("rigid-body parameter linear_damping", self.linear_damping)?;
        non_negative("--friction", self.friction)?;
        non_negative("rigid-body parameter settle_distance", self.settle_distance)?;
        non_negative("rigid-body parameter settle_speed", self.settle_speed)?;
        non_negative("rigid-body parameter release_gap", self.release_gap)?;
        non_negative("rigid-body parameter crest_nudge", self.crest_nudge)?;
        if self.crest_nudge > 0.0 && self.linear_damping == 0.0 {
            return Err(Error::flag(
                "rigid-body parameter crest_nudge",
                "needs a positive linear_damping, which turns the nudge into a distance",
            ));
        }
        if self.substeps == 0 {
            return Err(Error::flag(
                "rigid-body parameter substeps",
                "must be at least 1",
            ));
        }
        if self.settle_window == 0 {
            return Err(Error::flag(
                "rigid-body parameter settle_window",
                "must be at least 1",
            ));
        }
        if !(1..=MAX_STEPS).contains(&self.max_steps) {
            return Err(Error::flag(
                "--max-steps",
                format!("must be within 1-{MAX_STEPS}, got {}", self.max_steps),
            ));
        }
        Ok(())
    }
}

/// The largest step limit (`--max-steps`, the failure study's `short_max_steps`): 10⁶ steps,
/// over half an hour of simulated fall at the default time step.
pub const MAX_STEPS: usize = 1_000_000;

/// The stiffest contacts, Hz: as many as the finest time step's steps per second
/// ([`MIN_DT`]); a stiffer constraint is not resolved by any step.
pub const MAX_CONTACT_HZ: f64 = 1e6;

/// The shortest time step, s (10⁶ steps per second; a disk's fall then outlasts any step limit).
pub const MIN_DT: f64 = 1e-6;
/// The longest time step, s (30 steps per second, the failure study's coarse solver: coarser
/// steps let a falling disk pass through the pile and leave the box).
pub const MAX_DT: f64 = 1.0 / 30.0;

/// Why a simulated disk could not be placed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Escape {
    NonFinite,
    LeftBox { x: f64, y: f64 },
}

/// A rapier world holding the box and disks, in mm and seconds: the harness shared by the
/// deposition strategy and the physical validation (`validate::physics`).
pub(crate) struct World {
    physics: PhysicsWorld,
    params: RigidBodyParams,
    box_spec: BoxSpec,
    /// Where an idle body waits, above the walls and out of every disk's reach (local).
    parking: (f32, f32),
    /// The box point at the world's (0, 0), mm: rapier positions are single precision, so a
    /// world simulates near its origin and this shift is kept in f64.
    origin: (f64, f64),
}

impl World {
    /// The box's three walls as thick fixed colliders. The walls reach far above H + ΔH so that a
    /// disk released over a full pile cannot pass over them; thick, so that nothing but a
    /// grossly unstable step tunnels through.
    pub(crate) fn new(params: RigidBodyParams, box_spec: BoxSpec) -> Self {
        let mut physics = Self::physics(&params);
        let (b, top) = (
            box_spec.width as f32,
            (box_spec.ceiling() * 10.0 + 1000.0) as f32,
        );
        let t = (b / 2.0).max(50.0);
        for (hx, hy, x, y) in [
            (b / 2.0 + 2.0 * t, t, b / 2.0, -t),
            (t, top / 2.0 + t, -t, top / 2.0),
            (t, top / 2.0 + t, b + t, top / 2.0),
        ] {
            Self::add_wall(&mut physics, &params, (hx, hy), (x, y));
        }
        World {
            physics,
            params,
            box_spec,
            parking: (b / 2.0, top + 2.0 * t),
            origin: (0.0, 0.0),
        }
    }

    /// A world for one stretch of a fall: the square of half-side `half` around `frame` (a box
    /// point, mm), with the walls that reach into it as pieces around it and the origin at
    /// `frame`, so that every position rapier holds is within about 3 × `half` of 0 however large
    /// the box: at 300 mm, f32 spacing is 3e-5 mm. The caller adds the disks that reach into it.
    fn local(params: RigidBodyParams, box_spec: BoxSpec, frame: (f64, f64), half: Mm) -> Self {
        let mut physics = Self::physics(&params);
        let (b, (fx, fy), h) = (box_spec.width, frame, half);
        let (hx, hy) = (2.0 * h as f32, 2.0 * h as f32);
        if fy - h < 0.0 {
            let y = (-fy - h) as f32;
            Self::add_wall(&mut physics, &params, (hx, h as f32), (0.0, y));
        }
        if fx - h < 0.0 {
            let x = (-fx - h) as f32;
            Self::add_wall(&mut physics, &params, (h as f32, hy), (x, 0.0));
        }
        if fx + h > b {
            let x = (b - fx + h) as f32;
            Self::add_wall(&mut physics, &params, (h as f32, hy), (x, 0.0));
        }
        World {
            physics,
            params,
            box_spec,
            parking: (0.0, (4.0 * h) as f32),
            origin: frame,
        }
    }

    /// A fixed cuboid with half-extents `half` centred on `centre` (local).
    fn add_wall(
        physics: &mut PhysicsWorld,
        params: &RigidBodyParams,
        half: (f32, f32),
        centre: (f32, f32),
    ) {
        let wall = ColliderBuilder::cuboid(half.0, half.1)
            .translation(Vector::new(centre.0, centre.1))
            .friction(params.friction as f32)
            .restitution(0.0)
            .build();
        physics.insert_collider(wall, None);
    }

    /// A local position, f32, of the box point (x, y).
    fn to_local(&self, x: f64, y: f64) -> Vector {
        Vector::new((x - self.origin.0) as f32, (y - self.origin.1) as f32)
    }

    /// An empty world with the project's solver settings.
    fn physics(params: &RigidBodyParams) -> PhysicsWorld {
        let mut physics = PhysicsWorld {
            gravity: Vector::new(0.0, -GRAVITY as f32),
            ..PhysicsWorld::default()
        };
        let ip = &mut physics.integration_parameters;
        ip.dt = params.dt as f32;
        ip.num_solver_iterations = params.substeps;
        // Millimetres with length_unit 1: the tolerances become 0.005 mm (allowed error),
        // 0.02 mm (prediction) and 3 mm/s (max push-out speed); 1000 scaled the sleep threshold
        // and recycling distance too, and disks slept or stalled before rest (docs/rapier.md).
        ip.length_unit = 1.0;
        ip.contact_recycling = false;
        let soft = SpringCoefficients::new(
            params.contact_hz as f32,
            params.contact_damping_ratio as f32,
        );
        // Contacts with fixed bodies use `static_contact_softness`; in a fixed pile those are the
        // only contacts, so both get the measured stiffness.
        ip.contact_softness = soft;
        ip.static_contact_softness = soft;
        physics
    }

    /// An immovable disk: a parentless collider, so that it never enters the active set.
    pub(crate) fn add_fixed(&mut self, d: &Disk) -> ColliderHandle {
        let c = ColliderBuilder::ball(d.r as f32)
            .translation(self.to_local(d.x, d.y))
            .friction(self.params.friction as f32)
            .restitution(0.0)
            .build();
        self.physics.insert_collider(c, None)
    }

    /// Moves fixed disk `h` to the centre of `d`, or out of reach above the walls with `None`
    /// (moving it, unlike removing it, spares the broad phase a refit of its whole tree).
    pub(crate) fn move_fixed(&mut self, h: ColliderHandle, d: Option<&Disk>) {
        let at = d.map_or(Vector::new(self.parking.0, self.parking.1), |d| {
            self.to_local(d.x, d.y)
        });
        self.physics.colliders[h].set_translation(at);
    }

    /// A dynamic disk at rest at its centre; it never sleeps (the sleep threshold is a speed that
    /// a disk creeping down a gentle slope stays under, docs/rapier.md).
    pub(crate) fn add_dynamic(&mut self, d: &Disk) -> RigidBodyHandle {
        let c = self.params.linear_damping as f32;
        let mut body = RigidBodyBuilder::dynamic()
            .translation(self.to_local(d.x, d.y))
            .linear_damping(c)
            .angular_damping(c)
            .can_sleep(false);
        if self.params.friction == 0.0 {
            // Frictionless contacts between disks exert no torque; locking rotation only spares
            // the solver its angular rows.
            body = body.lock_rotations();
        }
        let body = body.build();
        let collider = ColliderBuilder::ball(d.r as f32)
            .friction(self.params.friction as f32)
            .restitution(0.0)
            .density(1.0)
            .build();
        self.physics.insert(body, collider).0
    }

    /// Moves dynamic body `h` to the centre of `d`, resized to its radius and at rest.
    ///
    /// The fixed-pile strategy drops every disk with one such body rather than inserting and
    /// removing one per disk: any collider removal makes rapier's broad phase refit its whole
    /// tree (`must_full_refit` in rapier's `broad_phase_bvh/update.rs`), measured at 100 µs per
    /// drop with 5,000 pile disks and 385 µs with 20,000, against 3 µs with none.
    pub(crate) fn reset_dynamic(&mut self, h: RigidBodyHandle, d: &Disk) {
        let collider = self.physics.bodies[h].colliders()[0];
        self.physics.colliders[collider].set_shape(SharedShape::ball(d.r as f32));
        let body = &mut self.physics.bodies[h];
        body.set_translation(
            Vector::new((d.x - self.origin.0) as f32, (d.y - self.origin.1) as f32),
            true,
        );
        body.set_linvel(Vector::ZERO, true);
        body.set_angvel(0.0, true);
        body.recompute_mass_properties_from_colliders(&self.physics.colliders);
    }

    /// Puts body `h` out of reach above the walls and steps once, so that the narrow phase drops
    /// its contact pairs: the next disk starts without warm-start impulses of the last one, as a
    /// fresh body would.
    pub(crate) fn park(&mut self, h: RigidBodyHandle) {
        let body = &mut self.physics.bodies[h];
        body.set_translation(Vector::new(self.parking.0, self.parking.1), true);
        body.set_linvel(Vector::ZERO, true);
        self.physics.step();
    }

    pub(crate) fn remove(&mut self, h: RigidBodyHandle) {
        self.physics.remove_body(h);
    }

    /// Nudges dynamic body `h` sideways: a speed that the water's damping brings to rest after
    /// `dx` mm of free travel, so the nudge injects no overlap the way moving the disk into a
    /// neighbour would (the solver meets it as a slow contact).
    pub(crate) fn nudge(&mut self, h: RigidBodyHandle, dx: Mm) {
        let v = nudge_speed(&self.params, dx);
        self.set_velocity(h, (v, 0.0));
    }

    /// Changes the settle window of later runs, steps.
    pub(crate) fn set_settle_window(&mut self, steps: usize) {
        self.params.settle_window = steps;
    }

    /// Where body `h` is in the box, mm.
    pub(crate) fn position(&self, h: RigidBodyHandle) -> (f64, f64) {
        let t = self.physics.bodies[h].translation();
        (self.origin.0 + t.x as f64, self.origin.1 + t.y as f64)
    }

    fn velocity(&self, h: RigidBodyHandle) -> (f64, f64) {
        let v = self.physics.bodies[h].linvel();
        (v.x as f64, v.y as f64)
    }

    fn set_velocity(&mut self, h: RigidBodyHandle, (vx, vy): (f64, f64)) {
        self.physics.bodies[h].set_linvel(Vector::new(vx as f32, vy as f32), true);
    }

    /// Steps until every body of `tracked` has been quiet for the settle window, or `max_steps`.
    /// Returns (settled, steps), or the index in `tracked` of a body that escaped.
    pub(crate) fn run_until_quiet(
        &mut self,
        tracked: &[RigidBodyHandle],
        max_steps: usize,
    ) -> std::result::Result<(bool, usize), (usize, Escape)> {
        let mut quiet = Quiet::new(tracked.iter().map(|h| self.position(*h)).collect());
        match self.run(tracked, max_steps, &mut quiet, None)? {
            Stop::Quiet(steps) => Ok((true, steps)),
            Stop::StepLimit | Stop::LeftFrame(_) => Ok((false, max_steps)),
        }
    }

    /// Steps at most `max_steps` times, the settle test's state in `quiet` (carried over from
    /// an earlier world of the same fall), until every body of `tracked` is quiet, or, given
    /// `frame_reach`, until the first body comes within that distance of this world's square
    /// (a local world of half-side `frame_reach.1`, the disk's radius and a margin as `.0`).
    fn run(
        &mut self,
        tracked: &[RigidBodyHandle],
        max_steps: usize,
        quiet: &mut Quiet,
        frame_reach: Option<(Mm, Mm)>,
    ) -> std::result::Result<Stop, (usize, Escape)> {
        let p = self.params;
        for step in 1..=max_steps {
            self.physics.step();
            let mut still = true;
            for (i, h) in tracked.iter().enumerate() {
                let (x, y) = self.position(*h);
                let v = self.physics.bodies[*h].linvel();
                if !(x.is_finite() && y.is_finite()) {
                    return Err((i, Escape::NonFinite));
                }
                // The centre beyond a wall or below the floor: only a disk that tunnelled.
                if x < 0.0 || x > self.box_spec.width || y < 0.0 {
                    return Err((i, Escape::LeftBox { x, y }));
                }
                let a = &mut quiet.anchors[i];
                if (x - a.0).hypot(y - a.1) > p.settle_distance {
                    *a = (x, y);
                    still = false;
                } else if (v.x as f64).hypot(v.y as f64) > p.settle_speed {
                    still = false;
                }
            }
            quiet.count = if still { quiet.count + 1 } else { 0 };
            if quiet.count >= p.settle_window {
                return Ok(Stop::Quiet(step));
            }
            if let Some((reach, half)) = frame_reach {
                let t = self.physics.bodies[tracked[0]].translation();
                if (t.x.abs().max(t.y.abs()) as f64) + reach > half {
                    return Ok(Stop::LeftFrame(step));
                }
            }
        }
        Ok(Stop::StepLimit)
    }
}

/// The settle test's state: where each tracked body's quiet window began, and how many steps
/// it has lasted.
struct Quiet {
    anchors: Vec<(f64, f64)>,
    count: usize,
}

impl Quiet {
    fn new(anchors: Vec<(f64, f64)>) -> Self {
        Quiet { anchors, count: 0 }
    }
}

/// Why [`World::run`] stopped.
enum Stop {
    /// Every tracked body quiet, after this many steps.
    Quiet(usize),
    StepLimit,
    /// The falling disk neared the edge of its local world after this many steps.
    LeftFrame(usize),
}

/// How far beyond its radius a falling disk must stay inside its local world, mm: more than
/// it moves in a step (about 0.07 mm at the default damping) and than rapier's prediction
/// distance (0.02 mm).
const FRAME_MARGIN: Mm = 5.0;

/// The half-side of a falling disk's local world, mm: room to roll about four disk diameters
/// before the world is rebuilt around it.
fn frame_half_side(r: Mm, r_max: Mm) -> Mm {
    4.0 * (r + r_max) + FRAME_MARGIN
}

/// The fixed-pile fall of `disk` (released at rest at its centre) in local worlds: each holds
/// the pile disks that reach into a square around the disk, with the origin at its centre;
/// when the disk nears the square's edge the world is rebuilt around where it is, keeping its
/// velocity and the settle test's state. A disk quiet on a crest is nudged off it and the fall
/// goes on ([`crest_nudge_direction`]). Returns (settled, steps, crest nudges, rest position).
fn fall_in_local_frames(
    params: RigidBodyParams,
    pile: &Pile,
    disk: &Disk,
) -> std::result::Result<(bool, usize, usize, (f64, f64)), Escape> {
    let half = frame_half_side(disk.r, pile.r_max());
    let reach = disk.r + FRAME_MARGIN;
    let (mut at, mut velocity) = ((disk.x, disk.y), (0.0, 0.0));
    let mut quiet = Quiet::new(vec![at]);
    let (mut steps, mut nudges) = (0, 0);
    loop {
        let mut world = World::local(params, pile.box_spec, at, half);
        pile.for_each_near(
            at.0 - half,
            at.0 + half,
            at.1 - half,
            at.1 + half,
            |_, d| {
                world.add_fixed(d);
            },
        );
        let h = world.add_dynamic(&Disk::new(at.0, at.1, disk.r));
        world.set_velocity(h, velocity);
        let outcome = world
            .run(
                &[h],
                params.max_steps - steps,
                &mut quiet,
                Some((reach, half)),
            )
            .map_err(|(_, escape)| escape)?;
        let settled = match outcome {
            Stop::Quiet(n) => {
                steps += n;
                let rest = world.position(h);
                let crest = (params.crest_nudge > 0.0)
                    .then(|| crest_nudge_direction(&Disk::new(rest.0, rest.1, disk.r), pile))
                    .flatten();
                match crest {
                    None => true,
                    Some(_) if nudges == MAX_CREST_NUDGES || steps >= params.max_steps => false,
                    Some(side) => {
                        // Off again, from where it is, with the settle test started afresh.
                        nudges += 1;
                        (at, velocity) =
                            (rest, (nudge_speed(&params, side * params.crest_nudge), 0.0));
                        quiet = Quiet::new(vec![at]);
                        continue;
                    }
                }
            }
            Stop::StepLimit => {
                steps = params.max_steps;
                false
            }
            Stop::LeftFrame(n) => {
                steps += n;
                if steps < params.max_steps {
                    (at, velocity) = (world.position(h), world.velocity(h));
                    continue;
                }
                false
            }
        };
        return Ok((settled, steps, nudges, world.position(h)));
    }
}

/// The sideways speed that the damping brings to rest after `dx` mm of free travel: each step
/// moves the disk by v·dt, then damps v by 1 / (1 + dt·c), so the travel is v·(1 + dt·c) / c
/// (measured on the floor).
fn nudge_speed(params: &RigidBodyParams, dx: Mm) -> f64 {
    let (c, dt) = (params.linear_damping, params.dt);
    dx * c / (1.0 + dt * c)
}

impl Escape {
    pub(crate) fn describe(&self) -> String {
        match self {
            Escape::NonFinite => "got a non-finite position".to_string(),
            Escape::LeftBox { x, y } => {
                format!(
                    "left the box (centre at x = {}, y = {} mm)",
                    crate::error::fixed(*x, 3),
                    crate::error::fixed(*y, 3)
                )
            }
        }
    }
}

/// Whether a disk the settle test found quiet at `disk` on `pile` is on a crest, an unstable
/// balance, and if so which way to nudge it (+1 right, −1 left).
///
/// Frictionless, a disk on a single support within about 0.07° of its top creeps more slowly than
/// the settle test sees (at the default damping, speed g·sin θ / c below 0.04 mm/s), and a disk
/// on an exact top does not move at all: in 20 packings each of A / B / C, 13 / 15 / 20 disks were
/// accepted there, all within 0.05° (`docs/rapier.md`), most of them a wall column (a disk
/// clamped to x = r on a same-size disk at x = r). Two cases, on the supports within
/// `CREST_CONTACT_TOLERANCE` (the floor holds, the walls and earlier disks are tested):
/// - the supports cannot hold the disk up ([`holds_up`]): it is creeping, nudge it downhill, to
///   the side of the support nearest the vertical (an exact top: as below);
/// - it is held only by one disk whose centre is within `CREST_OFFSET` of its own, and walls:
///   a wall column, which the soft wall contact tipped into the wall. Nudge it away from the
///   wall (on an exact top with no wall: to the right, as the envelope's walk goes).
///
/// Any other rest is accepted, narrow valleys included: the test only catches balances that are
/// ties within the solver's precision, so it does not move disks the exact geometry holds.
pub fn crest_nudge_direction(disk: &Disk, pile: &Pile) -> Option<f64> {
    let tol = CREST_CONTACT_TOLERANCE;
    let width = pile.box_spec.width;
    if disk.y - disk.r < tol {
        return None;
    }
    let (left_wall, right_wall) = (disk.x - disk.r < tol, width - disk.x - disk.r < tol);
    // Support normal angles from the upward vertical, positive to the right (`validate::support`).
    let mut supports: Vec<(f64, Mm)> = Vec::new();
    let reach = disk.r + tol;
    pile.for_each_near(
        disk.x - reach,
        disk.x + reach,
        disk.y - reach,
        disk.y + reach,
        |_, k| {
            if disk.gap(k) < tol {
                supports.push(((disk.x - k.x).atan2(disk.y - k.y), disk.x - k.x));
            }
        },
    );
    let mut angles: Vec<f64> = supports.iter().map(|s| s.0).collect();
    if left_wall {
        angles.push(std::f64::consts::FRAC_PI_2);
    }
    if right_wall {
        angles.push(-std::f64::consts::FRAC_PI_2);
    }
    let away_from_wall = if right_wall && !left_wall { -1.0 } else { 1.0 };
    if !holds_up(&angles) {
        // Creeping: downhill is the side of the support nearest the vertical.
        let nearest = supports
            .iter()
            .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))?;
        return Some(if nearest.1 == 0.0 {
            away_from_wall
        } else {
            nearest.1.signum()
        });
    }
    match supports.as_slice() {
        [(_, offset)]
            if offset.abs() < CREST_OFFSET && (left_wall || right_wall || *offset == 0.0) =>
        {
            Some(away_from_wall)
        }
        _ => None,
    }
}

/// Which disks of the driver's pile are already in the world.
#[derive(Default)]
struct KnownPile {
    count: usize,
    first: Option<Disk>,
    last: Option<Disk>,
}

impl KnownPile {
    fn push(&mut self, d: Disk) {
        self.first.get_or_insert(d);
        self.last = Some(d);
        self.count += 1;
    }

    /// Whether `pile` starts with the disks already known. The driver and the one-step replay
    /// only ever grow a pile, which the trait allows strategies to rely on; first and last disk
    /// and the count tell a grown pile from another one in O(1).
    fn is_prefix_of(&self, pile: &[Disk]) -> bool {
        self.count <= pile.len()
            && (self.count == 0
                || (Some(pile[0]) == self.first && Some(pile[self.count - 1]) == self.last))
    }
}

/// The rigid-body deposition (`--method rapier`).
///
/// ```
/// use grainpack::prelude::*;
///
/// let draws = DrawSource::new(Grading::preset("A").unwrap(), RngKind::Pcg, Seed::Pcg(1), 250.0)?;
/// let mut rapier = RigidBodyDeposition::new(RigidBodyParams::default())?; // fixed pile
/// let stop = StopRule { max_particles: Some(10), ..StopRule::default() };
/// let packing = deposit(&mut rapier, BoxSpec::default(), draws, &stop)?;
/// assert_eq!(packing.particles.len(), 10);
/// assert!(check_geometry(&packing, 0.02).max_overlap <= 0.02);
/// # Ok::<(), grainpack::Error>(())
/// ```
pub struct RigidBodyDeposition {
    params: RigidBodyParams,
    /// Dynamic pile: the persistent world and the pile disks already in it, as bodies with
    /// their handles. (A fixed pile builds a small local world per fall instead.)
    world: Option<World>,
    in_world: KnownPile,
    bodies: Vec<RigidBodyHandle>,
    /// Dynamic pile: the body of the disk the last `settle` placed, until the driver commits it.
    pending: Option<(RigidBodyHandle, Disk)>,
}

impl RigidBodyDeposition {
    pub fn new(params: RigidBodyParams) -> Result<Self> {
        params.validate()?;
        Ok(RigidBodyDeposition {
            params,
            world: None,
            in_world: KnownPile::default(),
            bodies: Vec::new(),
            pending: None,
        })
    }

    pub fn params(&self) -> &RigidBodyParams {
        &self.params
    }

    /// Brings the dynamic pile's world in line with `pile`: reuses it when the pile only grew
    /// since the last call (the driver grows it one disk at a time), rebuilds it otherwise.
    fn sync(&mut self, pile: &Pile) {
        let same_box = self
            .world
            .as_ref()
            .is_some_and(|w| w.box_spec == pile.box_spec);
        let prefix = self.in_world.is_prefix_of(pile.disks());
        if !(same_box && prefix) {
            self.world = Some(World::new(self.params, pile.box_spec));
            self.in_world = KnownPile::default();
            self.bodies.clear();
        }
        let world = self.world.as_mut().expect("built above");
        for d in &pile.disks()[self.in_world.count..] {
            self.bodies.push(world.add_dynamic(d));
            self.in_world.push(*d);
        }
    }
}

impl Deposition for RigidBodyDeposition {
    fn name(&self) -> &'static str {
        super::Method::Rapier.name()
    }

    fn settle(&mut self, pile: &Pile, r: Mm, drop_x: Mm) -> Result<Rest> {
        if !(r.is_finite() && r > 0.0 && 2.0 * r < pile.box_spec.width) {
            return Err(Error::deposition(format!(
                "a disk of radius {} mm does not fit between the walls (--width {})",
                crate::error::num(r),
                crate::error::num(pile.box_spec.width)
            )));
        }
        if self.pending.is_some() {
            // Only a driver that commits each disk (`deposit`) can run a moving pile: a caller
            // that asks one-disk questions on its own pile (the one-step replay) would get
            // answers from a pile that moved under the last question.
            self.world = None;
            self.pending = None;
            self.in_world = KnownPile::default();
            self.bodies.clear();
            return Err(Error::deposition(
                "--pile dynamic: the last disk was never committed to the pile; one-disk questions \
                 on a given pile (the one-step replay) need --pile fixed",
            ));
        }
        let x0 = pile.box_spec.clamp_to_walls(drop_x, r);
        let y0 = pile.highest_boundary_line(r, x0) + self.params.release_gap;
        let disk = Disk::new(x0, y0, r);
        if self.params.pile == PileMode::Fixed {
            let (settled, steps, nudges, (x, y)) = fall_in_local_frames(self.params, pile, &disk)
                .map_err(|escape| {
                Error::deposition(format!(
                    "the disk of radius {} mm dropped at x = {} mm {}",
                    crate::error::num(r),
                    crate::error::num(drop_x),
                    escape.describe()
                ))
            })?;
            return Ok(Rest {
                x,
                y,
                settled,
                work: Work {
                    steps,
                    nudges,
                    ..Work::default()
                },
            });
        }
        self.sync(pile);
        let world = self.world.as_mut().expect("synced");
        let h = world.add_dynamic(&disk);
        let mut tracked = vec![h];
        tracked.extend(self.bodies.iter().copied());
        let outcome = world.run_until_quiet(&tracked, self.params.max_steps);
        let (settled, steps) = match outcome {
            Ok(ok) => ok,
            Err((i, escape)) => {
                let what = if i == 0 {
                    format!(
                        "the disk of radius {} mm dropped at x = {} mm {}",
                        crate::error::num(r),
                        crate::error::num(drop_x),
                        escape.describe()
                    )
                } else {
                    format!(
                        "pile disk {} {} while a disk of radius {} mm settled",
                        i - 1,
                        escape.describe(),
                        crate::error::num(r)
                    )
                };
                // The world is no longer the pile: rebuild it on the next call.
                self.world = None;
                self.in_world = KnownPile::default();
                self.bodies.clear();
                return Err(Error::deposition(what));
            }
        };
        let (x, y) = world.position(h);
        self.pending = Some((h, Disk::new(x, y, r)));
        Ok(Rest {
            x,
            y,
            settled,
            work: Work {
                steps,
                ..Work::default()
            },
        })
    }

    fn commit(&mut self, kept: bool, pile: &mut Pile) {
        let Some((h, _)) = self.pending.take() else {
            return;
        };
        let world = self.world.as_mut().expect("a pending disk has a world");
        if kept {
            self.bodies.push(h);
        } else {
            world.remove(h);
        }
        // The driver's pile now holds the kept disk; move every disk to where the bodies are.
        let bodies = &self.bodies;
        pile.move_disks(|i, d| (d.x, d.y) = world.position(bodies[i]));
        self.in_world = KnownPile::default();
        for d in pile.disks() {
            self.in_world.push(*d);
        }
    }

    fn parameters(&self) -> serde_json::Value {
        serde_json::to_value(self.params).expect("plain struct serialises")
    }
}
