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
//! The pile is fixed (the paper's assumption 1, §2.2): deposited disks never move, and this type
//! cannot move them (a moving pile is [`MovingPileDeposition`](super::MovingPileDeposition)'s).
//! Each fall is simulated in a **local world**: a square around the falling disk (half-side
//! 4 (r + r_max) + 5 mm, room to roll four diameters), holding as parentless (fixed) colliders
//! only the pile disks that reach into it and the pieces of wall and floor that do, with its
//! origin at the disk's release point. When the disk nears the square's edge the world is rebuilt
//! around it, keeping its velocity and the settle test's state. Two reasons:
//! - rapier's positions are single precision: in one world of the whole box, past x ≈ 8,192 mm
//!   the spacing of f32 values (0.001–0.002 mm) reaches the settle test's 0.002 mm, and disks
//!   jittered and never settled (373 of 5,053 in a 30,000 mm box; all of them at 10⁶ mm). In
//!   a local world every coordinate is within a few hundred mm of 0 (f32 spacing 3e-5 mm),
//!   whatever the box's width or the pile's height; the shift is kept in f64.
//! - the cost of a fall depends on the square's contents only, not on the pile's size, and
//!   the answer only on the pile (no world state carries over from one disk to the next).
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

use super::{Deposition, Pile, Rest, Work};
use crate::error::{DepositionFailure, Error, Result};
use crate::geometry::{holds_up, Disk, Point};
use crate::parameter::Parameter;
use crate::physics::{nudge_speed, Escape, PileMode, Quiet, RigidBodyParams, Stop, World};
use crate::Mm;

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

/// The rigid-body deposition (`--method rapier`).
///
/// ```
/// use grainpack::prelude::*;
///
/// let draws = DrawSource::new(Grading::preset("A").unwrap(), Seed::Pcg(1), 250.0)?;
/// let mut rapier = RigidBodyDeposition::new(RigidBodyParams::default())?; // fixed pile
/// let stop = StopRule { max_particles: Some(10), ..StopRule::default() };
/// let packing = deposit(&mut rapier, &BoxSpec::default(), draws, &stop)?;
/// assert_eq!(packing.particles.len(), 10);
/// assert!(check_geometry(&packing, 0.02).max_overlap <= 0.02);
/// # Ok::<(), grainpack::Error>(())
/// ```
pub struct RigidBodyDeposition {
    params: RigidBodyParams,
}

impl RigidBodyDeposition {
    /// The strategy with `params`, whose `pile` must be fixed: a moving pile is
    /// [`MovingPileDeposition`](super::MovingPileDeposition), a type of its own, so that this
    /// one cannot move the pile it is asked about.
    pub fn new(params: RigidBodyParams) -> Result<Self> {
        params.validate()?;
        if params.pile != PileMode::Fixed {
            return Err(Error::invalid(
                Parameter::Pile,
                "a moving pile is MovingPileDeposition's (StrategyKind::RapierDynamic); \
                 RigidBodyDeposition holds its pile fixed",
            ));
        }
        Ok(RigidBodyDeposition { params })
    }

    /// Its rigid-body parameters.
    pub fn params(&self) -> &RigidBodyParams {
        &self.params
    }
}

/// [`DepositionFailure::Escaped`]: the disk of radius `r` dropped at `drop_x` (`pile_disk`
/// `None`), or pile disk `pile_disk` while it settled, escaped as `escape` says.
pub(crate) fn escaped(r: Mm, drop_x: Mm, pile_disk: Option<usize>, escape: &Escape) -> Error {
    Error::deposition(DepositionFailure::Escaped {
        radius: r,
        drop_x,
        pile_disk,
        centre: match *escape {
            Escape::LeftBox { x, y } => Some(Point::new(x, y)),
            Escape::NonFinite => None,
        },
    })
}

impl Deposition for RigidBodyDeposition {
    fn name(&self) -> &'static str {
        super::Method::Rapier.name()
    }

    fn settle(&mut self, pile: &Pile, r: Mm, drop_x: Mm) -> Result<Rest> {
        if !(r.is_finite() && r > 0.0 && 2.0 * r < pile.box_spec.width) {
            return Err(Error::deposition(DepositionFailure::DoesNotFit {
                radius: r,
                width: pile.box_spec.width,
            }));
        }
        let disk = Disk::at(pile.release_point(r, drop_x, self.params.release_gap), r);
        let (settled, steps, nudges, (x, y)) = fall_in_local_frames(self.params, pile, &disk)
            .map_err(|escape| escaped(r, drop_x, None, &escape))?;
        let rest = Rest::at(Point::new(x, y)).with_work(Work {
            steps,
            nudges,
            ..Work::default()
        });
        Ok(if settled { rest } else { rest.unsettled() })
    }

    fn parameters(&self) -> serde_json::Value {
        serde_json::to_value(self.params).expect("plain struct serialises")
    }

    /// With the default settings [`RIGID_BODY_OVERLAP_BOUND`](super::RIGID_BODY_OVERLAP_BOUND),
    /// the contacts' allowed error with room for the settle test (the tests hold it). Other
    /// settings (coarser steps, softer contacts) are run to measure the overlaps they give
    /// (`compare`'s failure probes), so nothing bounds them but the box and a finite centre.
    fn overlap_bound(&self) -> Mm {
        if self.params == RigidBodyParams::default() {
            super::RIGID_BODY_OVERLAP_BOUND
        } else {
            f64::INFINITY
        }
    }
}
