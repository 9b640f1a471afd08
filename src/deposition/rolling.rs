//! Exact frictionless quasi-static deposition in closed form: the disk falls and rolls on the
//! fixed pile, event by event, to a stable equilibrium (`--method rolling`).
//!
//! Under the paper's assumptions (§2.2: very slow, deposited disks fixed; frictionless, as the
//! other strategies are by default) the centre p of a new disk of radius r moves on three kinds
//! of closed-form path:
//! - a **fall**: straight down from the drop point (after the wall rule,
//!   [`BoxSpec::clamp_to_walls`]) or from wherever it left a support; a disk touching a wall
//!   falls along it (the wall's normal is horizontal), which is the paper's slide down the wall;
//! - a **roll** on disk k: p = c_k + ρ (sin φ, cos φ) on the arc of radius ρ = r + r_k, φ measured
//!   from the upward vertical (positive to the right), always downhill (|φ| growing);
//! - a **rest**, when no motion is allowed.
//!
//! Each motion ends at the first **event** along it, found in closed form as an advance of the
//! fall's height or of the roll's angle: touching a disk (circle–circle; on any part of it, its
//! underside included, which is how a disk gets under an overhang), the floor or a wall
//! (circle–line), or, for a roll, reaching k's equator (φ = ±90°), where the support falls away.
//!
//! At every event the walk gathers **every** obstacle within the contact tolerance δ and decides
//! the next motion once for the whole set (so three disks touched at once, as in the lattice
//! regions of equal disks, are one decision, not three). With n_j the unit contact normals (from
//! each obstacle towards p) a direction v is allowed when v·n_j ≥ −δ_a for every j, or when the
//! motion's whole path stays within δ of obstacle j (so a slot as wide as the disk up to rounding,
//! common in piles of equal or commensurate disks, lets it through instead of jamming it). The candidate
//! motions are the fall and, for every disk touched on its upper half, the downhill roll on it;
//! the walk takes the allowed one that descends fastest (the fall, or the roll with the largest
//! |n_x|). This is gravity projected on the cone of allowed directions, and by Farkas' lemma no
//! allowed descent is exactly frictionless static equilibrium: the floor; two supports on either
//! side of the vertical through the centre; a wall and a support; a support and a disk above
//! (a wedge under an overhang).
//!
//! **Unstable balance.** A single support straight below the centre (|n_x| ≤ δ_a: a disk
//! dropped on another's crest, or the wall column, a disk clamped to x = r on a same-size disk
//! at x = r) has no descent at first order but a roll either way descends at second order, so
//! it is not a rest: the disk rolls off to the side [`RollingParams::roll_off`] names (right by
//! default, like the envelope's walk when both neighbours are equal) unless that side is blocked
//! (a wall or another contact), then to the other side; only when both are blocked does it stay.
//! So a wall column rolls off away from the wall.
//!
//! **Termination.** Every path is monotone downhill and every event point is computed as an
//! exact contact (snapped: the floor at y = r, a wall at x = r, circle–circle intersections), so
//! rounding cannot leave the disk inside an obstacle it has met. An event that lowers the centre
//! by less than η ([`RollingParams::min_drop`]) from the last committed height is not committed:
//! the obstacle it met is kept in the contact set until a move lowers the centre by η, and
//! obstacles in the contact set never stop a motion within η of where it started (they are being
//! left or grazed). Each uncommitted event adds an obstacle (or ends a roll at its disk's equator,
//! from where that disk is never rolled on again), so between two committed moves there are at
//! most twice as many events as obstacles near the disk, and committed moves lower the centre by
//! η each: the walk ends. [`RollingParams::max_events`] is the loud backstop, an error naming the
//! draw, and a last check refuses a rest overlapping the pile by more than 100 δ.
//!
//! The cost of a trial does not grow with the pile: falls query the shared [`Pile`] index
//! ([`Pile::first_contact_below`]; the drop from above, [`Pile::first_contact_within`], also
//! proves where no second disk can be touched at the landing point, which spares almost every
//! landing its query for touches), rolls and contact gathering only the disks near the arc
//! ([`Pile::for_each_near`]).
//!
//! ## References
//! - Konishi (1971) §2.2 (assumptions: slow vertical descent, deposited disks fixed, stable
//!   positions in concave places), §3 (drop point, wall rule), Fig. 14 (the lid this method does
//!   not have).
//! - W. M. Visscher, M. Bolsterli (1972), Random packing of equal and unequal spheres in two and
//!   three dimensions, Nature 239, 504–507 (the method).
//! - K. Topic, T. Pöschel (2016), Dense packing of spheres by sequential deposition (SALTED),
//!   J. Comput. Phys. 308, 421–437 (event-driven, gather-every-contact decisions).
//! - `docs/rolling.md` (design notes and how a published implementation fails).

use crate::parameter::Parameter;
use std::cmp::Ordering;

use serde::{Deserialize, Serialize};

use super::{Deposition, Pile, Rest, Work};
use crate::error::{num, DepositionFailure, Error, Result};
use crate::geometry::{Disk, Point};
use crate::Mm;

/// The side an unstable balance (one support straight below) rolls off to when both are free.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RollOff {
    /// Towards +x (the default, like the envelope's walk when both neighbours are equal).
    Right,
    /// Towards −x.
    Left,
}

/// Parameters of the rolling strategy, recorded in the packing file's `run.parameters`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RollingParams {
    /// δ: obstacles whose surface is within this gap of the disk's count as touching at an event,
    /// mm (default 1e-10; raised internally to 1e-14 of the box width plus the height, so it
    /// stays above the rounding of coordinates in very wide boxes). The largest overlap a disk can
    /// get from grazing a contact it leaves.
    pub contact_tolerance: Mm,
    /// δ_a: a direction v is allowed against a contact normal n when v·n ≥ −δ_a; a normal with
    /// |n_x| ≤ δ_a is straight below (an unstable balance) and one with n_y ≤ δ_a at or below its
    /// disk's equator (dimensionless, default 1e-9).
    pub angle_tolerance: f64,
    /// η: the least drop of the centre that commits a move, mm (default 1e-12; raised internally
    /// to 4 ulp of the height, so rounding can never undo it).
    pub min_drop: Mm,
    /// Events (falls, rolls, contacts) per disk after which the walk fails with an error naming
    /// the draw (default 10,000; a disk of the paper's gradings needs fewer than 20).
    pub max_events: usize,
    /// Where an unstable balance rolls off when neither side is blocked (default `right`); a side
    /// blocked by a wall or another contact is never taken, so the wall column rolls away from
    /// the wall.
    pub roll_off: RollOff,
}

impl Default for RollingParams {
    fn default() -> Self {
        RollingParams {
            contact_tolerance: 1e-10,
            angle_tolerance: 1e-9,
            min_drop: 1e-12,
            max_events: 10_000,
            roll_off: RollOff::Right,
        }
    }
}

impl RollingParams {
    /// Checks the event limit (parameter `max_events`).
    pub fn validate(&self) -> Result<()> {
        let tiny = |name: Parameter, v: f64, max: f64| {
            if v.is_finite() && v > 0.0 && v <= max {
                Ok(())
            } else {
                Err(Error::invalid(
                    name,
                    format!("must be in (0, {}], got {}", num(max), num(v)),
                ))
            }
        };
        tiny(
            Parameter::RollingContactTolerance,
            self.contact_tolerance,
            1e-3,
        )?;
        tiny(Parameter::AngleTolerance, self.angle_tolerance, 1e-3)?;
        tiny(Parameter::MinDrop, self.min_drop, 1e-3)?;
        if self.max_events == 0 {
            return Err(Error::invalid(Parameter::MaxEvents, "must be at least 1"));
        }
        Ok(())
    }
}

/// Exact frictionless deposition (`--method rolling`).
///
/// ```
/// use grainpack::prelude::*;
///
/// let draws = DrawSource::new(Grading::preset("A").unwrap(), Seed::Pcg(1), 250.0)?;
/// let mut rolling = RollingDeposition::new(RollingParams::default())?;
/// let packing = deposit(&mut rolling, &BoxSpec::default(), draws, &StopRule::default())?;
/// assert!(packing.unsettled.is_empty() && check_geometry(&packing, 1e-9).passes());
/// # Ok::<(), grainpack::Error>(())
/// ```
#[derive(Clone, Debug, Default)]
pub struct RollingDeposition {
    /// Its walk's limits.
    pub params: RollingParams,
    /// The walk's buffers, kept from disk to disk so that a disk allocates nothing.
    scratch: Scratch,
}

/// [`RollingDeposition`]'s buffers: the obstacles kept since the last committed move, and the
/// touches at the current point.
#[derive(Clone, Debug, Default)]
struct Scratch {
    kept: Vec<Obstacle>,
    touches: Vec<Touch>,
    near: Near,
}

impl RollingDeposition {
    /// The rolling walk with `params`, checked ([`RollingParams::validate`]).
    pub fn new(params: RollingParams) -> Result<Self> {
        params.validate()?;
        Ok(RollingDeposition {
            params,
            scratch: Scratch::default(),
        })
    }
}

/// Something the disk can touch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Obstacle {
    /// A pile disk, by index in [`Pile::disks`].
    Disk(usize),
    Floor,
    LeftWall,
    RightWall,
}

/// An obstacle touched at the current point, with its unit normal towards the disk's centre.
#[derive(Clone, Copy, Debug)]
struct Touch {
    obstacle: Obstacle,
    n: [f64; 2],
    /// |p − c|, the distance from the disk's centre to the pile disk's, mm (0 for the floor and
    /// walls): the radius of a roll on it, computed once.
    dist: Mm,
    /// The pile disk touched (for [`Obstacle::Disk`]; the floor and walls leave a point disk at
    /// the origin), as the index gave it: the decision and the roll read it here, where the
    /// pile's own array would be a cache miss in a large pile.
    disk: Disk,
}

/// Where [`Walk::touches`] reads the pile disks near a point.
#[derive(Clone, Copy, Debug)]
enum Source<'a> {
    /// The pile's index.
    Pile,
    /// The disks a roll just gathered from the pile ([`Near`]): read instead of the pile when
    /// their rectangle holds the query's, with the pile query's own filter, so the same disks
    /// come in the same order.
    Near(&'a Near),
    /// Pile disk k, which is that disk: the only pile disk within δ of the point, as the drop
    /// that landed on it there proved ([`Walk::drop_from_above`]).
    Alone(usize, Disk),
}

/// The next motion.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Motion {
    Fall,
    /// Roll on pile disk `k` (that is `c`, at distance `rho` from the disk's centre) towards
    /// `side` (+1: φ growing, to the right; −1: to the left).
    Roll {
        k: usize,
        c: Disk,
        side: f64,
        rho: Mm,
    },
    Rest,
}

/// Where a motion ends, and what it met there (`None`: a roll reached its disk's equator).
#[derive(Clone, Copy, Debug)]
struct Event {
    p: [Mm; 2],
    met: Option<Obstacle>,
}

/// One disk's walk on one pile.
struct Walk<'a> {
    pile: &'a Pile,
    r: Mm,
    /// The lowest and highest centre abscissa between the walls.
    x_min: Mm,
    x_max: Mm,
    delta: Mm,
    delta_a: f64,
    eta: Mm,
    roll_off: f64,
}

impl Walk<'_> {
    /// η at height `y`: never below 4 ulp of y, so rounding cannot undo a committed drop.
    fn eta_at(&self, y: Mm) -> Mm {
        // A comparison, not `f64::max` (neither side is NaN; its NaN handling costs on every
        // event).
        let floor = 4.0 * f64::EPSILON * y.abs();
        if floor > self.eta {
            floor
        } else {
            self.eta
        }
    }

    /// Every obstacle within δ of the disk at `p`, and the `kept` ones (met by uncommitted
    /// events), with their normals, into `out` (a buffer reused across the walk's events).
    /// Returns the pile disk the disk at `p` overlaps most and by how much, mm (negative: a
    /// gap), among those within δ: every disk that overlaps it is, so at a rest this is the
    /// check of [`check_rest`] without a second query.
    ///
    /// `source`: where the pile disks near `p` are read ([`Source`]).
    fn touches(
        &self,
        p: [Mm; 2],
        kept: &[Obstacle],
        source: Source,
        out: &mut Vec<Touch>,
    ) -> Option<(Mm, usize)> {
        let (r, d) = (self.r, self.delta);
        out.clear();
        let mut deepest: Option<(Mm, usize)> = None;
        let unit = |dx: f64, dy: f64, len: f64| {
            if len > 0.0 {
                [dx / len, dy / len]
            } else {
                [0.0, 1.0]
            }
        };
        // Each pile disk is visited once (it lies in one column), so only the floor, the walls
        // and the kept obstacles can repeat one already found.
        let mut visit = |k: usize, c: &Disk| {
            let (dx, dy) = (p[0] - c.x, p[1] - c.y);
            let reach = r + c.r + d;
            if outside_squared(dx * dx + dy * dy, reach) {
                return;
            }
            let len = norm(dx, dy);
            let overlap = r + c.r - len;
            if deepest.is_none_or(|(o, _)| overlap > o) {
                deepest = Some((overlap, k));
            }
            if len - (r + c.r) <= d {
                out.push(Touch {
                    obstacle: Obstacle::Disk(k),
                    n: unit(dx, dy, len),
                    dist: len,
                    disk: *c,
                });
            }
        };
        let rect = [p[0] - r - d, p[0] + r + d, p[1] - r - d, p[1] + r + d];
        match source {
            Source::Near(near) if near.holds(rect) => {
                near.for_each_near(rect, self.pile.r_max(), visit)
            }
            Source::Alone(k, c) => visit(k, &c),
            _ => self
                .pile
                .for_each_near(rect[0], rect[1], rect[2], rect[3], visit),
        }
        let mut add = |o: Obstacle, n: [f64; 2], dist: Mm, disk: Disk| {
            if !out.iter().any(|t| t.obstacle == o) {
                out.push(Touch {
                    obstacle: o,
                    n,
                    dist,
                    disk,
                });
            }
        };
        let no_disk = Disk::new(0.0, 0.0, 0.0);
        if p[1] - r <= d {
            add(Obstacle::Floor, [0.0, 1.0], 0.0, no_disk);
        }
        if p[0] - self.x_min <= d {
            add(Obstacle::LeftWall, [1.0, 0.0], 0.0, no_disk);
        }
        if self.x_max - p[0] <= d {
            add(Obstacle::RightWall, [-1.0, 0.0], 0.0, no_disk);
        }
        let disks = self.pile.disks();
        for &o in kept {
            let (n, dist, disk) = match o {
                Obstacle::Disk(k) => {
                    let (dx, dy) = (p[0] - disks[k].x, p[1] - disks[k].y);
                    let len = norm(dx, dy);
                    (unit(dx, dy, len), len, disks[k])
                }
                Obstacle::Floor => ([0.0, 1.0], 0.0, no_disk),
                Obstacle::LeftWall => ([1.0, 0.0], 0.0, no_disk),
                Obstacle::RightWall => ([-1.0, 0.0], 0.0, no_disk),
            };
            add(o, n, dist, disk);
        }
        deepest
    }

    /// The steepest allowed descent from `p`, touching `touches`, or rest.
    fn decide(&self, p: [Mm; 2], touches: &[Touch]) -> Motion {
        // The fall descends fastest of all (rate 1).
        if touches.iter().all(|t| self.passes(p, t, [0.0, -1.0], None)) {
            return Motion::Fall;
        }
        let allowed = |v: [f64; 2], on: &Touch| self.allowed(p, touches, v, on);
        let da = self.delta_a;
        let mut best: Option<(f64, Motion)> = None;
        let mut balance: Option<(usize, &Touch)> = None;
        for t in touches {
            let Obstacle::Disk(k) = t.obstacle else {
                continue;
            };
            if t.n[1] <= da {
                continue; // at or below its equator: it does not hold the disk up
            }
            let rate = t.n[0].abs();
            if rate <= da {
                balance = Some((k, t));
                continue;
            }
            // |n_x| > δ_a here, so the side is its sign.
            let side = if t.n[0] > 0.0 { 1.0 } else { -1.0 };
            // The tangent of a roll towards `side`: d p / d φ · side.
            let v = [side * t.n[1], -side * t.n[0]];
            if best.is_none_or(|(b, _)| rate > b) && allowed(v, t) {
                let (c, rho) = (t.disk, t.dist);
                best = Some((rate, Motion::Roll { k, c, side, rho }));
            }
        }
        if let Some((_, m)) = best {
            return m;
        }
        // An unstable balance: straight on top of k, both rolls descend at second order.
        if let Some((k, t)) = balance {
            for side in [self.roll_off, -self.roll_off] {
                if allowed([side, 0.0], t) {
                    let (c, rho) = (t.disk, t.dist);
                    return Motion::Roll { k, c, side, rho };
                }
            }
        }
        Motion::Rest
    }

    /// Whether the roll on the touched pile disk `on` from `p`, in direction `v`, passes every
    /// other touch. Inlined into [`Walk::decide`] (a call per candidate roll cost a fifth of its
    /// instructions).
    #[inline(always)]
    fn allowed(&self, p: [Mm; 2], touches: &[Touch], v: [f64; 2], on: &Touch) -> bool {
        touches
            .iter()
            .all(|t| t.obstacle == on.obstacle || self.passes(p, t, v, Some(on)))
    }

    /// Whether a motion from `p` in direction `v` may go on past the touched `t`: it moves away
    /// from t or along it (v·n ≥ −δ_a), or its whole path (the fall down x = p_x, or the arc
    /// about disk `arc`, of radius ρ = |p − c|) stays within δ of t's surface, so that a slot
    /// exactly as wide as the disk, up to rounding, lets it through rather than jamming it. ρ is
    /// computed only where a touch is not left by the direction alone. Inlined but for the
    /// arc's depth, which few decisions reach.
    #[inline(always)]
    fn passes(&self, p: [Mm; 2], t: &Touch, v: [f64; 2], arc: Option<&Touch>) -> bool {
        if v[0] * t.n[0] + v[1] * t.n[1] >= -self.delta_a {
            return true;
        }
        // The deepest the path reaches into t.
        let depth = match arc {
            None => match t.obstacle {
                Obstacle::Disk(_) => {
                    let d = t.disk;
                    self.r + d.r - (p[0] - d.x).abs()
                }
                Obstacle::Floor => f64::INFINITY,
                Obstacle::LeftWall | Obstacle::RightWall => 0.0,
            },
            Some(on) => self.arc_depth(t, on.disk, on.dist),
        };
        depth <= self.delta
    }

    /// How deep the arc about pile disk `k`, of radius `rho` (|p − k|, the touch's distance),
    /// reaches into the touched `t`, mm.
    #[inline(never)]
    fn arc_depth(&self, t: &Touch, k: Disk, rho: Mm) -> Mm {
        let r = self.r;
        match t.obstacle {
            Obstacle::Disk(_) => {
                let d = t.disk;
                rho + r + d.r - norm(d.x - k.x, d.y - k.y)
            }
            // The arc ends at k's equator.
            Obstacle::Floor => r - k.y,
            Obstacle::LeftWall => self.x_min - (k.x - rho),
            Obstacle::RightWall => k.x + rho - self.x_max,
        }
    }

    /// The window of [`Pile::first_contact_within`] within which a drop landing at `p` would
    /// see any other pile disk it touches there (see [`Walk::drop_from_above`]), mm.
    ///
    /// Landing at p = (x, y) on a disk, any other pile disk j within δ of touching (|p − c_j| ≤
    /// R + δ, R = r + r_j) has its top at y_j + R ≥ y − δ, so it is read (the window exceeds δ),
    /// and its offset height at x, or its centre's height where its offset circle misses x
    /// (|x − x_j| ≤ R + δ), lies within sqrt((2R + δ) δ) of y: a circle through p leaves the
    /// vertical through p no faster than that. δ is widened by the rounding of the coordinates
    /// (1e-12 of their size, far above it), the offset height's own rounding near the circle's
    /// side (sqrt(ε) R) is added, and the whole doubled.
    fn landing_window(&self, p: [Mm; 2]) -> Mm {
        let d = self.delta + 1e-12 * (1.0 + p[0].abs() + p[1].abs());
        let big = self.r + self.pile.r_max();
        2.0 * (((2.0 * big + d) * d).sqrt() + d + 4.0 * f64::EPSILON.sqrt() * big)
    }

    /// The drop from above the pile at `x`: where the disk lands (on the floor when it meets no
    /// disk), and, when no other pile disk comes within [`Walk::landing_window`] of the height
    /// it lands at, the disk it landed on, for [`Source::Alone`]: the touches there then need no
    /// query of the pile, which cost a tenth of a rolling deposition.
    fn drop_from_above(&self, x: Mm) -> ([Mm; 2], Option<(usize, Disk)>) {
        // The window above the highest point a landing can have bounds it at the landing point.
        let top = self.pile.box_spec.ceiling() + 2.0 * (self.pile.r_max() + self.r);
        let window = self.landing_window([x, top]);
        match self
            .pile
            .first_contact_within(self.r, x, f64::INFINITY, window)
        {
            Some(c) if c.y > self.r => {
                let alone = c.runner_up < c.y - window;
                ([x, c.y], alone.then_some((c.index, c.disk)))
            }
            _ => ([x, self.r], None),
        }
    }

    /// The first event of a fall from `p`: the first disk met below p (ignoring those met within
    /// η, the contacts being left), or the floor.
    fn fall(&self, p: [Mm; 2]) -> Event {
        let floor = Event {
            p: [p[0], self.r],
            met: Some(Obstacle::Floor),
        };
        match self
            .pile
            .first_contact_below(self.r, p[0], p[1] - self.eta_at(p[1]))
        {
            Some((y, k)) if y > self.r => Event {
                p: [p[0], y],
                met: Some(Obstacle::Disk(k)),
            },
            _ => floor,
        }
    }

    /// The first event of a roll on disk `k` (that is `c`, at distance `na` from `p`) towards
    /// `side` from `p`.
    ///
    /// Advances are compared as directions about c, by cross products ([`Arc::order`]), not as
    /// angles: no `atan2` (54 ns) per candidate, and two advances however close (below 1e-8 rad,
    /// where a cosine cannot tell them apart) are ordered to the rounding of one product.
    ///
    /// The disks read from the pile are left in `near`, for the touches at the event point.
    fn roll(
        &self,
        p: [Mm; 2],
        (k, c, side, na): (usize, Disk, f64, Mm),
        touches: &[Touch],
        near: &mut Near,
    ) -> Event {
        let (r, s) = (self.r, side);
        // Roll at the current distance `na` (|p − c|, the touch's; never inside k): the snap
        // onto k is outward only.
        let (ax, ay) = (p[0] - c.x, p[1] - c.y);
        let rho = if na > r + c.r { na } else { r + c.r };
        // A centre on k's own (never met) starts from the upward vertical, as atan2(0, 0) did.
        let arc = if na > 0.0 {
            Arc::new([ax, ay], s)
        } else {
            Arc::new([0.0, 1.0], s)
        };
        // The roll ends at k's equator, unless something is met first (at the same advance, the
        // obstacle: it is what the disk then touches).
        let mut best = Event {
            p: [c.x + s * rho, c.y],
            met: None,
        };
        let mut best_at = Advance {
            b: [s * rho, 0.0],
            mark: Mark::Equator,
        };
        let touching = |o: Obstacle| touches.iter().any(|t| t.obstacle == o);
        // An obstacle being touched is left or grazed: it only stops the roll beyond η.
        let mut consider = |at: Advance, q: [Mm; 2], o: Obstacle| {
            if touching(o) && q[1] > p[1] - self.eta_at(p[1]) {
                return;
            }
            let order = arc.order(at, best_at);
            if order == Ordering::Less || (order == Ordering::Equal && best.met.is_none()) {
                best_at = at;
                best = Event { p: q, met: Some(o) };
            }
        };
        // The floor, where the arc reaches y = r above k's equator (k smaller than the disk).
        let cos_f = (r - c.y) / rho;
        if (0.0..=1.0).contains(&cos_f) {
            let bx = s * (rho * rho - (r - c.y).powi(2)).max(0.0).sqrt();
            let at = Advance {
                b: [bx, r - c.y],
                mark: Mark::Floor { cos: cos_f },
            };
            if arc.ahead(at) {
                consider(at, [c.x + bx, r], Obstacle::Floor);
            }
        }
        // The wall ahead.
        let (wall_x, wall) = if s > 0.0 {
            (self.x_max, Obstacle::RightWall)
        } else {
            (self.x_min, Obstacle::LeftWall)
        };
        let sin_w = (wall_x - c.x) / rho;
        if (-1.0..=1.0).contains(&sin_w) {
            let by = (rho * rho - (wall_x - c.x).powi(2)).max(0.0).sqrt();
            let at = Advance {
                b: [wall_x - c.x, by],
                mark: Mark::Wall { sin: sin_w },
            };
            if arc.ahead(at) {
                consider(at, [wall_x, c.y + by], wall);
            }
        }
        // Other disks: where the arc enters the circle of radius r + r_j about c_j.
        let x_end = c.x + s * rho;
        let (x0, x1) = if s > 0.0 {
            (p[0], x_end)
        } else {
            (x_end, p[0])
        };
        // The rectangle holds the disk wherever on the arc it stops (the margin covers the
        // rounding of a point computed on the arc), so the touches there read `near`.
        let reach = r + self.delta + NEAR_MARGIN;
        near.rect = [x0 - reach, x1 + reach, c.y - reach, p[1] + reach];
        near.disks.clear();
        let [qx0, qx1, qy0, qy1] = near.rect;
        let gathered = &mut near.disks;
        self.pile.for_each_near(qx0, qx1, qy0, qy1, |j, d| {
            gathered.push((j, *d));
            if j == k {
                return;
            }
            let big = r + d.r;
            let (ux, uy) = (d.x - c.x, d.y - c.y);
            // Most disks near the arc do not cross it: rejected by squared distances before
            // the exact intersection.
            let s2 = ux * ux + uy * uy;
            if outside_squared(s2, rho + big) || inside_squared(s2, rho - big) {
                return;
            }
            // A disk centred below c's equator whose circle keeps off the arc's upper half by
            // 1e-6 ρ (for a centre below the diameter the nearest point of the half is the end
            // on its side) is entered at least 1e-6 rad past the equator, where the roll has
            // already ended (or behind the start): never met, so its square root and divisions
            // are spared (a third of the disks that cross the circle).
            if uy < 0.0 {
                let (ex, off) = (ux.abs() - rho, big + 1e-6 * rho);
                if ex * ex + uy * uy > off * off {
                    return;
                }
            }
            let dist = norm(ux, uy);
            if dist == 0.0 || dist >= rho + big || dist <= (rho - big).abs() {
                return;
            }
            let (ux, uy) = (ux / dist, uy / dist);
            let a = (dist * dist + rho * rho - big * big) / (2.0 * dist);
            let h2 = rho * rho - a * a;
            let h = if h2 > 0.0 { h2.sqrt() } else { 0.0 };
            // Entering point for a roll towards `side`: rotate u by −side·α in φ.
            let q = [c.x + a * ux - s * h * uy, c.y + a * uy + s * h * ux];
            let b = [q[0] - c.x, q[1] - c.y];
            // A disk entered just behind the start (by rounding) is met at once.
            let mark = Mark::Disk { b };
            match arc.ahead_or_at_start(b) {
                Some(true) => consider(Advance { b, mark }, q, Obstacle::Disk(j)),
                Some(false) => consider(Advance { b: arc.start, mark }, q, Obstacle::Disk(j)),
                None => {}
            }
        });
        best
    }
}

/// The directions about a roll's disk, compared by how far the roll must turn to reach them:
/// sin and cos of the angle from the start, up to a positive factor, by cross and dot products.
/// Every advance the roll considers lies in [0, π) (it ends at the equator, at most about π/2
/// on), where the order of two directions is the sign of their cross product. Within 1e-12 of a
/// tie (a turn below 1e-12 rad, far above the products' rounding, far below any gap the walk
/// resolves), the angles are compared as the walk computed them before (`atan2`, `acos`,
/// `asin` from the start's angle), so that ties, common among equal disks, resolve as they did.
#[derive(Clone, Debug)]
struct Arc {
    /// The start direction, from the disk's centre to the rolling disk's.
    start: [f64; 2],
    /// +1: φ growing (clockwise, to the right); −1: to the left.
    side: f64,
    /// φ of the start, computed at the first near-tie.
    phi0: std::cell::Cell<Option<f64>>,
}

/// Where on a roll an obstacle is met (or the roll ends): `b`, the direction compared (from
/// the roll's disk's centre), and what gives its angle for a near-tie.
#[derive(Clone, Copy, Debug)]
struct Advance {
    b: [f64; 2],
    mark: Mark,
}

/// How [`Arc::angle`] computes an advance's angle.
#[derive(Clone, Copy, Debug)]
enum Mark {
    /// The roll's disk's equator.
    Equator,
    /// The floor, met where cos φ is `cos`.
    Floor { cos: f64 },
    /// The wall, met where sin φ is `sin`.
    Wall { sin: f64 },
    /// A disk, entered at direction `b` (met at once when just behind the start).
    Disk { b: [f64; 2] },
}

/// Whether a turn `t` (a cross product of `u` and `v`) is within 1e-12 of a tie: |t| ≤ 1e-12
/// |u| |v|, the norms bounded above by their sums of absolute values (no square root).
#[inline]
fn near_tie(t: f64, u: [f64; 2], v: [f64; 2]) -> bool {
    t.abs() <= 1e-12 * (u[0].abs() + u[1].abs()) * (v[0].abs() + v[1].abs())
}

impl Arc {
    fn new(start: [f64; 2], side: f64) -> Self {
        Arc {
            start,
            side,
            phi0: std::cell::Cell::new(None),
        }
    }

    /// The sine of the turn from `u` to `v` in the roll's sense, times |u| |v|.
    #[inline]
    fn turn(&self, u: [f64; 2], v: [f64; 2]) -> f64 {
        self.side * (u[1] * v[0] - u[0] * v[1])
    }

    /// The advance to `mark` as an angle from the start, rad, as the walk computed it before
    /// cross products: for near-ties only.
    fn angle(&self, mark: Mark) -> f64 {
        let s = self.side;
        let phi0 = match self.phi0.get() {
            Some(phi0) => phi0,
            None => {
                let phi0 = self.start[0].atan2(self.start[1]);
                self.phi0.set(Some(phi0));
                phi0
            }
        };
        match mark {
            Mark::Equator => std::f64::consts::FRAC_PI_2 - s * phi0,
            Mark::Floor { cos } => s * (s * cos.acos() - phi0),
            Mark::Wall { sin } => s * (sin.asin() - phi0),
            Mark::Disk { b } => {
                let mut adv = s * (b[0].atan2(b[1]) - phi0);
                if adv < -1e-12 {
                    adv += std::f64::consts::TAU;
                }
                adv.max(0.0)
            }
        }
    }

    /// Whether the roll reaches the floor's or a wall's `at` within [0, π): at the start or
    /// ahead of it.
    #[inline]
    fn ahead(&self, at: Advance) -> bool {
        let sin = self.turn(self.start, at.b);
        if near_tie(sin, self.start, at.b) {
            self.angle(at.mark) >= 0.0
        } else {
            sin > 0.0
        }
    }

    /// Whether the roll reaches a disk entered at direction `b`: ahead of the start or at it
    /// (`Some(true)`), behind it by at most 1e-12 rad, rounding of a point computed on the arc
    /// (`Some(false)`: it is met at the start), or neither (`None`).
    #[inline]
    fn ahead_or_at_start(&self, b: [f64; 2]) -> Option<bool> {
        let (sin, cos) = (
            self.turn(self.start, b),
            self.start[0] * b[0] + self.start[1] * b[1],
        );
        if sin > 0.0 || (sin == 0.0 && cos > 0.0) {
            return Some(true);
        }
        let scale = norm(self.start[0], self.start[1]) * norm(b[0], b[1]);
        (cos > 0.0 && sin >= -1e-12 * scale).then_some(false)
    }

    /// The order of the advances to `u` and to `v` (both reached, [`Arc::ahead`]): `Less` when
    /// the roll reaches `u` first; near a tie, the order of their angles ([`Arc::angle`]),
    /// `Equal` when those are equal.
    #[inline]
    fn order(&self, u: Advance, v: Advance) -> Ordering {
        // The turn from u to v: positive when v lies beyond u.
        let t = self.turn(u.b, v.b);
        if !near_tie(t, u.b, v.b) {
            return if t > 0.0 {
                Ordering::Less
            } else {
                Ordering::Greater
            };
        }
        self.angle(u.mark)
            .partial_cmp(&self.angle(v.mark))
            .unwrap_or(Ordering::Greater)
    }
}

/// The widening of a roll's query rectangle beyond its arc, mm: far above the rounding of a point
/// computed on the arc (coordinates are at most 1e6 mm, an ulp 1.2e-10 there; a start is taken
/// back by at most 1e-12 rad of a radius of at most 1e6 mm), far below a disk.
const NEAR_MARGIN: Mm = 1e-5;

/// The pile disks a roll read ([`Pile::for_each_near`] over `rect`), in the order it gave them.
#[derive(Clone, Debug, Default)]
struct Near {
    /// [x0, x1, y0, y1], mm.
    rect: [Mm; 4],
    disks: Vec<(usize, Disk)>,
}

impl Near {
    /// Whether the query over `rect` is answered by these disks: its rectangle lies in theirs.
    fn holds(&self, rect: [Mm; 4]) -> bool {
        self.rect[0] <= rect[0]
            && rect[1] <= self.rect[1]
            && self.rect[2] <= rect[2]
            && rect[3] <= self.rect[3]
    }

    /// [`Pile::for_each_near`] over `rect` (held, [`Near::holds`]) answered from these disks,
    /// with its filter: a disk whose column it reads (implied by the bounding square), whose top
    /// is between its row bounds, and whose bounding square reaches the rectangle; `r_max` is
    /// the pile's largest radius.
    fn for_each_near(&self, rect: [Mm; 4], r_max: Mm, mut f: impl FnMut(usize, &Disk)) {
        let [x0, x1, y0, y1] = rect;
        let top_max = y1 + 2.0 * r_max;
        for (k, d) in &self.disks {
            let top = d.top();
            if top >= y0 && top <= top_max && d.x + d.r >= x0 && d.x - d.r <= x1 && d.y - d.r <= y1
            {
                f(*k, d);
            }
        }
    }
}

impl Deposition for RollingDeposition {
    fn name(&self) -> &'static str {
        super::Method::Rolling.name()
    }

    fn settle(&mut self, pile: &Pile, r: Mm, drop_x: Mm) -> Result<Rest> {
        let b = pile.box_spec;
        if !(r.is_finite() && r > 0.0 && 2.0 * r < b.width) {
            return Err(Error::deposition(DepositionFailure::DoesNotFit {
                radius: r,
                width: b.width,
            }));
        }
        if !drop_x.is_finite() {
            return Err(Error::deposition(DepositionFailure::DropNotFinite {
                drop_x,
            }));
        }
        let params = &self.params;
        let scale_delta = 1e-14 * (b.width + b.ceiling());
        let walk = Walk {
            pile,
            r,
            x_min: r,
            x_max: b.width - r,
            delta: params.contact_tolerance.max(scale_delta),
            delta_a: params.angle_tolerance,
            eta: params.min_drop,
            roll_off: match params.roll_off {
                RollOff::Right => 1.0,
                RollOff::Left => -1.0,
            },
        };
        let (mut p, mut alone) = walk.drop_from_above(b.clamp_to_walls(drop_x, r));
        // The height of the last committed move, and the obstacles met since.
        let mut y_ref = p[1];
        let Scratch {
            kept,
            touches,
            near,
        } = &mut self.scratch;
        kept.clear();
        // Whether `near` holds what the last motion (a roll) read of the pile.
        let mut rolled = false;
        for events in 1..=params.max_events {
            let eta = walk.eta_at(p[1]);
            let source = match alone.take() {
                Some((k, c)) => Source::Alone(k, c),
                None if rolled => Source::Near(near),
                None => Source::Pile,
            };
            let deepest = walk.touches(p, kept, source, touches);
            let event = match walk.decide(p, touches) {
                Motion::Rest => {
                    check_rest(&walk, p, deepest)?;
                    return Ok(Rest {
                        centre: Point::new(p[0], p[1]),
                        settled: true,
                        work: Work {
                            events,
                            ..Work::default()
                        },
                    });
                }
                Motion::Fall => {
                    rolled = false;
                    walk.fall(p)
                }
                Motion::Roll { k, c, side, rho } => {
                    rolled = true;
                    walk.roll(p, (k, c, side, rho), touches, near)
                }
            };
            p = event.p;
            if p[1] <= y_ref - eta {
                y_ref = p[1];
                kept.clear();
            } else if let Some(o) = event.met {
                if !kept.contains(&o) {
                    kept.push(o);
                }
            }
        }
        Err(Error::deposition(DepositionFailure::NoRest {
            radius: r,
            drop_x,
            max_events: params.max_events,
            last: Point::new(p[0], p[1]),
        }))
    }

    fn parameters(&self) -> serde_json::Value {
        serde_json::to_value(self.params).expect("plain struct serialises")
    }
}

/// |(dx, dy)|: sqrt(dx² + dy²), several times cheaper than `hypot` and as exact to an ulp for the
/// bounded coordinates of a box (at most 1e6 mm, so no overflow); `hypot` only where the squares
/// would underflow.
#[inline]
fn norm(dx: f64, dy: f64) -> f64 {
    let s = dx * dx + dy * dy;
    if s >= f64::MIN_POSITIVE {
        s.sqrt()
    } else {
        dx.hypot(dy)
    }
}

/// Whether a squared distance `s2` is certainly beyond `reach` (≥ 0): a margin of 1e-9, far above
/// the rounding of either side, so the exact test after it never loses a disk to the shortcut.
#[inline]
fn outside_squared(s2: f64, reach: f64) -> bool {
    s2 > reach * reach * (1.0 + 1e-9)
}

/// Whether a squared distance `s2` is certainly within |`inner`|, with the same margin.
#[inline]
fn inside_squared(s2: f64, inner: f64) -> bool {
    s2 < inner * inner * (1.0 - 1e-9)
}

/// Refuses a rest that overlaps a pile disk, the floor or a wall by more than 100 δ: a broken
/// invariant, reported rather than written into a packing. `deepest` is the pile disk overlapped
/// most at `p` ([`Walk::touches`] there).
fn check_rest(walk: &Walk, p: [Mm; 2], deepest: Option<(Mm, usize)>) -> Result<()> {
    let r = walk.r;
    let limit = 100.0 * walk.delta;
    let the_box = (r - p[1]).max(walk.x_min - p[0]).max(p[0] - walk.x_max);
    let (worst, pile_disk) = match deepest {
        Some((overlap, k)) if overlap > the_box => (overlap, Some(k)),
        _ => (the_box, None),
    };
    if worst > limit {
        return Err(Error::deposition(DepositionFailure::RestOverlaps {
            at: Point::new(p[0], p[1]),
            pile_disk,
            depth: worst,
        }));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The direction at φ (from the upward vertical, positive to the right), of length ρ.
    fn at(phi: f64, rho: f64) -> [f64; 2] {
        [rho * phi.sin(), rho * phi.cos()]
    }

    fn disk_at(phi: f64, rho: f64) -> Advance {
        let b = at(phi, rho);
        Advance {
            b,
            mark: Mark::Disk { b },
        }
    }

    #[test]
    fn advances_1e_9_rad_apart_are_ordered_by_their_cross_product_either_way_round() {
        for side in [1.0, -1.0] {
            for phi0 in [-0.3, 0.0, 0.7] {
                let arc = Arc::new(at(phi0, 35.0), side);
                // From the start itself (where a cosine cannot tell 1e-9 rad apart) to the
                // equator; the second direction a little longer, as a point computed elsewhere.
                for adv in [0.0, 1e-9, 0.1, 1.0, 1.5] {
                    let u = disk_at(phi0 + side * adv, 35.0);
                    let v = disk_at(phi0 + side * (adv + 1e-9), 35.000001);
                    assert_eq!(arc.order(u, v), Ordering::Less, "{side} {phi0} {adv}");
                    assert_eq!(arc.order(v, u), Ordering::Greater, "{side} {phi0} {adv}");
                    assert!(arc.ahead(v), "{side} {phi0} {adv}");
                }
                // Decided by the products alone: no angle computed.
                assert!(arc.phi0.get().is_none());
                // Behind the start by 1e-9 rad: not reached; by rounding (1e-13): met at once.
                let behind = |d: f64| at(phi0 - side * d, 35.0);
                assert!(!arc.ahead(disk_at(phi0 - side * 1e-9, 35.0)));
                assert_eq!(arc.ahead_or_at_start(behind(1e-9)), None);
                assert_eq!(arc.ahead_or_at_start(behind(1e-13)), Some(false));
                assert_eq!(
                    arc.ahead_or_at_start(at(phi0 + side * 1e-9, 35.0)),
                    Some(true)
                );
            }
        }
    }

    #[test]
    fn advances_within_1e_12_of_a_tie_are_ordered_by_the_angles_the_walk_computed_before() {
        // A disk on the floor rolling on an equal one that rests on the floor meets the floor
        // exactly at the equator: a tie, which the walk gives to the floor (`Equal`).
        let arc = Arc::new(at(0.5, 20.0), 1.0);
        let equator = Advance {
            b: [20.0, 0.0],
            mark: Mark::Equator,
        };
        let floor = Advance {
            b: [20.0, 0.0],
            mark: Mark::Floor { cos: 0.0 },
        };
        assert_eq!(arc.order(floor, equator), Ordering::Equal);
        assert!(arc.phi0.get().is_some());
        // 1e-14 rad apart: the angles (atan2 resolves 1e-16 rad there) order them.
        for side in [1.0, -1.0] {
            let arc = Arc::new(at(0.2, 30.0), side);
            let u = disk_at(0.2 + side * 0.8, 30.0);
            let v = disk_at(0.2 + side * (0.8 + 1e-14), 30.0);
            assert_eq!(arc.order(u, v), Ordering::Less, "{side}");
            assert_eq!(arc.order(v, u), Ordering::Greater, "{side}");
            assert_eq!(arc.order(u, u), Ordering::Equal, "{side}");
        }
    }

    #[test]
    fn a_drop_skips_the_touch_query_only_where_no_second_disk_can_be_touched() {
        use crate::packing::BoxSpec;
        // Two equal disks on the floor with a gap of 1 mm between them, and a third apart.
        let pile = Pile::from_disks(
            BoxSpec::default(),
            [
                Disk::new(100.0, 10.0, 10.0),
                Disk::new(121.0, 10.0, 10.0),
                Disk::new(160.0, 10.0, 10.0),
            ],
        );
        let walk = Walk {
            pile: &pile,
            r: 10.0,
            x_min: 10.0,
            x_max: 240.0,
            delta: 1e-10,
            delta_a: 1e-9,
            eta: 1e-12,
            roll_off: 1.0,
        };
        let touched = |p: [Mm; 2], source: Source| {
            let mut out = Vec::new();
            walk.touches(p, &[], source, &mut out);
            out.iter().map(|t| t.obstacle).collect::<Vec<_>>()
        };
        // Over one disk: landed alone, and the touches are what the pile's query gives.
        let (p, alone) = walk.drop_from_above(95.0);
        let (k, c) = alone.expect("one disk within reach");
        assert_eq!((k, c), (0, pile.disks()[0]));
        assert_eq!(touched(p, Source::Alone(k, c)), touched(p, Source::Pile));
        // Midway over the gap: both disks are touched at once, so the pile is queried.
        let (p, alone) = walk.drop_from_above(110.5);
        assert!(alone.is_none());
        assert_eq!(
            touched(p, Source::Pile),
            [Obstacle::Disk(0), Obstacle::Disk(1)]
        );
        // Off centre by 1e-7 mm, a second disk comes within 1e-10 mm of touching only by the
        // gap the window allows for: still queried.
        let (_, alone) = walk.drop_from_above(110.5 + 1e-7);
        assert!(alone.is_none());
        // On the floor, nothing is proved.
        let (p, alone) = walk.drop_from_above(200.0);
        assert_eq!((p, alone), ([200.0, 10.0], None));
    }
}
