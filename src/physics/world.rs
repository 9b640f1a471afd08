//! A rapier2d world of the box and its disks, in mm and seconds, with the project's measured
//! solver settings (`docs/rapier.md`).

use rapier2d::prelude::{
    CoefficientCombineRule, ColliderBuilder, ColliderHandle, PhysicsWorld, RigidBodyBuilder,
    RigidBodyHandle, RigidBodyType, SharedShape, SpringCoefficients, Vector,
};

use super::{RigidBodyParams, GRAVITY_MM_S2};
use crate::geometry::Disk;
use crate::packing::BoxSpec;
use crate::Mm;

/// Why a simulated disk could not be placed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Escape {
    NonFinite,
    LeftBox { x: f64, y: f64 },
}

/// A rapier world holding the box and disks, in mm and seconds: the harness shared by the
/// deposition strategy and the physical validation (`validate::physics`).
pub(crate) struct World {
    physics: PhysicsWorld,
    params: RigidBodyParams,
    pub(crate) box_spec: BoxSpec,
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
    pub(crate) fn local(
        params: RigidBodyParams,
        box_spec: BoxSpec,
        frame: (f64, f64),
        half: Mm,
    ) -> Self {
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
        // rapier combines two colliders' friction by the higher-priority rule of the two; the
        // walls' rule makes the pair's μ the wall friction whatever the disk's.
        let (friction, rule) = match params.wall_friction {
            None => (params.friction, CoefficientCombineRule::Average),
            Some(w) if params.friction > 0.0 => {
                (w / params.friction, CoefficientCombineRule::Multiply)
            }
            Some(w) => (w, CoefficientCombineRule::Max),
        };
        let wall = ColliderBuilder::cuboid(half.0, half.1)
            .translation(Vector::new(centre.0, centre.1))
            .friction(friction as f32)
            .friction_combine_rule(rule)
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
            gravity: Vector::new(0.0, -GRAVITY_MM_S2 as f32),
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
        self.add_body(d, RigidBodyBuilder::dynamic())
    }

    /// A disk of the moving pile asleep: a fixed body, never in the active set, that
    /// [`World::wake`] makes the dynamic disk [`World::add_dynamic`] would have made.
    pub(crate) fn add_sleeping(&mut self, d: &Disk) -> RigidBodyHandle {
        self.add_body(d, RigidBodyBuilder::fixed())
    }

    /// Sleeping body `h` becomes dynamic, at rest where it is.
    pub(crate) fn wake(&mut self, h: RigidBodyHandle) {
        let body = &mut self.physics.bodies[h];
        body.set_body_type(RigidBodyType::Dynamic, true);
        body.set_linvel(Vector::ZERO, true);
        body.set_angvel(0.0, true);
    }

    /// Dynamic body `h` goes to sleep where it is: a fixed body again, that [`World::wake`]
    /// makes dynamic.
    pub(crate) fn sleep(&mut self, h: RigidBodyHandle) {
        let body = &mut self.physics.bodies[h];
        body.set_linvel(Vector::ZERO, false);
        body.set_angvel(0.0, false);
        body.set_body_type(RigidBodyType::Fixed, true);
    }

    fn add_body(&mut self, d: &Disk, builder: RigidBodyBuilder) -> RigidBodyHandle {
        let c = self.params.linear_damping as f32;
        let mut body = builder
            .translation(self.to_local(d.x, d.y))
            .linear_damping(c)
            .angular_damping(c)
            .can_sleep(false);
        if self.params.friction == 0.0 && self.params.wall_friction.is_none_or(|w| w == 0.0) {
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

    pub(crate) fn velocity(&self, h: RigidBodyHandle) -> (f64, f64) {
        let v = self.physics.bodies[h].linvel();
        (v.x as f64, v.y as f64)
    }

    pub(crate) fn set_velocity(&mut self, h: RigidBodyHandle, (vx, vy): (f64, f64)) {
        self.physics.bodies[h].set_linvel(Vector::new(vx as f32, vy as f32), true);
    }

    /// Body `h`'s angular velocity, rad/s.
    pub(crate) fn spin(&self, h: RigidBodyHandle) -> f64 {
        self.physics.bodies[h].angvel() as f64
    }

    pub(crate) fn set_spin(&mut self, h: RigidBodyHandle, w: f64) {
        self.physics.bodies[h].set_angvel(w as f32, true);
    }

    /// The collider of dynamic body `h`.
    pub(crate) fn collider_of(&self, h: RigidBodyHandle) -> ColliderHandle {
        self.physics.bodies[h].colliders()[0]
    }

    /// The normal contact force of the last step between dynamic body `h` and each collider it
    /// touches, in mass·mm/s² (rapier's impulse over the step, divided by the step).
    pub(crate) fn contact_forces(&self, h: RigidBodyHandle) -> Vec<(ColliderHandle, f64)> {
        let c = self.collider_of(h);
        let dt = self.params.dt;
        self.physics
            .contact_pairs_with(c)
            .filter(|pair| pair.has_any_active_contact())
            .map(|pair| {
                let other = if pair.collider1 == c {
                    pair.collider2
                } else {
                    pair.collider1
                };
                (other, pair.total_impulse_magnitude() as f64 / dt)
            })
            .collect()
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
    /// `frame_reach`, until a body comes within that distance of this world's square (a local
    /// world of half-side `frame_reach.1`, the largest tracked radius and a margin as `.0`).
    pub(crate) fn run(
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
                let near_edge = tracked.iter().any(|h| {
                    let t = self.physics.bodies[*h].translation();
                    (t.x.abs().max(t.y.abs()) as f64) + reach > half
                });
                if near_edge {
                    return Ok(Stop::LeftFrame(step));
                }
            }
        }
        Ok(Stop::StepLimit)
    }
}

/// The settle test's state: where each tracked body's quiet window began, and how many steps
/// it has lasted.
pub(crate) struct Quiet {
    anchors: Vec<(f64, f64)>,
    count: usize,
}

impl Quiet {
    pub(crate) fn new(anchors: Vec<(f64, f64)>) -> Self {
        Quiet { anchors, count: 0 }
    }

    /// Stops tracking body `i` (of the tracked bodies, in order): the others' window goes on.
    pub(crate) fn forget(&mut self, i: usize) {
        self.anchors.remove(i);
    }
}

/// Why [`World::run`] stopped.
pub(crate) enum Stop {
    /// Every tracked body quiet, after this many steps.
    Quiet(usize),
    StepLimit,
    /// The falling disk neared the edge of its local world after this many steps.
    LeftFrame(usize),
}

/// The sideways speed that the damping brings to rest after `dx` mm of free travel: each step
/// moves the disk by v·dt, then damps v by 1 / (1 + dt·c), so the travel is v·(1 + dt·c) / c
/// (measured on the floor).
pub(crate) fn nudge_speed(params: &RigidBodyParams, dx: Mm) -> f64 {
    let (c, dt) = (params.linear_damping, params.dt);
    dx * c / (1.0 + dt * c)
}

/// The farthest a nudge carries a disk, mm: rapier caps a body's speed (400 length units per
/// second, mm/s with `length_unit` 1), and the damping brings that speed to rest after this much
/// free travel ([`nudge_speed`] inverted). A longer nudge would move the disk no farther.
pub(crate) fn max_nudge(params: &RigidBodyParams) -> Mm {
    let (c, dt) = (params.linear_damping, params.dt);
    let ip = rapier2d::prelude::IntegrationParameters {
        length_unit: 1.0, // as `World::physics` sets it
        ..Default::default()
    };
    ip.max_linear_velocity() as f64 * (1.0 + dt * c) / c
}

/// The nudge limit as a message shows it: rounded down, so that the value shown is accepted.
pub(crate) fn max_nudge_shown(params: &RigidBodyParams) -> String {
    crate::error::num((max_nudge(params) * 1000.0).floor() / 1000.0)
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
