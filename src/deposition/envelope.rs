//! The paper's method: the highest boundary line on a grid, and the walk along it.
//!
//! Every boundary (floor, walls) and every deposited disk k is offset outward by the new disk's
//! radius r; for each grid point x_m = m·Δx the highest of these offset curves is kept:
//!
//! env(m) = max(r, max over k with |x_m − x_k| ≤ r + r_k of y_k + sqrt((r + r_k)² − (x_m − x_k)²)).
//!
//! The disk starts at the grid point nearest its drop point (halves up), after the wall rule
//! clamps it to [ceil(r/Δx), floor((B − r)/Δx)], and walks downhill one grid point at a time: to
//! the strictly lower neighbour; to the lower one when both are lower (to the right when they are
//! equal); it stops where neither is, a neighbour beyond the wall limit counting as +∞. Its centre
//! is then (x_m, env(m)). Deposited disks never move.
//!
//! Because the line keeps only the highest point of each offset circle, a disk's offset curve acts
//! as a vertical wall hanging down from its widest point: the space under an overhang is covered
//! by a "lid" and a disk can stop against that imaginary wall. This is the paper's own Fig. 14
//! artifact, reproduced here on purpose.
//!
//! Two implementations of the same walk, giving bit-identical packings:
//! - the **reference** ([`EnvelopeDeposition::reference`], `pack --reference`) is the readable
//!   specification: each value of the line is evaluated from scratch by a full scan of the pile
//!   ([`highest_boundary_line`]), both neighbours anew at every step; O(N) per grid point.
//! - the default keeps the line itself on the grid, one contiguous array per radius of new disk,
//!   raised by each deposited disk over the points its offset circle spans (`surface.rs`:
//!   bit-identical to the full scan because the maximum over disks does not depend on the order
//!   they are visited in), and evaluates each grid point of a walk once: after a step the old
//!   point and its height become the new neighbour, so a step costs one new value, one read of
//!   an array. A radius whose array would pass [`super::MAX_SURFACE_POINTS`] reads the line through
//!   the pile's index instead ([`Pile::highest_boundary_line`], the same values), the top
//!   surface of the few columns within reach, whatever N.
//!
//! ## References
//! Konishi (1971) §3 ("highest boundary line", the walk, the wall rule) and Fig. 14 (the lid);
//! `docs/paper.md` for the grid reading of "rises / falls to the right".

use crate::parameter::{Parameter, Reason};
use std::cell::Cell;

use serde::{Deserialize, Serialize};

use super::surface::Surfaces;
use super::{highest_boundary_line, offset_circle_height, Deposition, Pile, Rest, Work};
use crate::error::{num, DepositionFailure, Error, Result};
use crate::geometry::{Disk, Point};
use crate::packing::BoxSpec;
use crate::Mm;

/// The paper's grid spacing, mm (500 intervals over 250 mm).
pub const DEFAULT_DX: Mm = 0.5;

/// Parameters of the envelope strategy.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeParams {
    /// Grid spacing Δx, mm (`--dx`, default 0.5, the paper's).
    pub dx: Mm,
}

impl Default for EnvelopeParams {
    fn default() -> Self {
        EnvelopeParams { dx: DEFAULT_DX }
    }
}

impl EnvelopeParams {
    /// Checks that Δx is a positive number of mm (parameter `dx`).
    pub fn validate(&self) -> Result<()> {
        if !(self.dx.is_finite() && self.dx > 0.0) {
            return Err(Error::invalid(
                Parameter::Dx,
                format!("must be a positive number of mm, got {}", num(self.dx)),
            ));
        }
        Ok(())
    }

    /// Checks that Δx puts at most [`MAX_GRID_POINTS`] across a box of `width`: each disk scans
    /// the grid, so a tiny Δx would run for hours. Used by `--dx` and the scenario's `sweep.dx`.
    pub fn check_grid(&self, width: Mm) -> Result<()> {
        self.validate()?;
        // Counted in integers, as the walk indexes them (m = floor(x / Δx)): 150 / 0.00015 is
        // 1000000.0000000001 in floating point but exactly 10⁶ grid points.
        // (An infinite quotient saturates to u64::MAX.)
        let points = (width / self.dx).floor() as u64;
        if points > MAX_GRID_POINTS {
            return Err(Error::invalid(
                Parameter::Dx,
                Reason::from(format!(
                    "{} mm puts more than {MAX_GRID_POINTS} grid points across the {} mm box; use ",
                    num(self.dx),
                    num(width),
                ))
                .cite(Parameter::Dx)
                .then(format!(" {} or more", num(width / MAX_GRID_POINTS as f64))),
            ));
        }
        Ok(())
    }
}

/// The most grid points the envelope may have across the box.
pub const MAX_GRID_POINTS: u64 = 1_000_000;

/// The paper's envelope deposition (`--method envelope`).
///
/// ```
/// use grainpack::prelude::*;
///
/// let draws = DrawSource::new(Grading::preset("A").unwrap(), Seed::Pcg(1), 250.0)?;
/// let mut envelope = EnvelopeDeposition::new(EnvelopeParams { dx: 0.25 })?;
/// let packing = deposit(&mut envelope, &BoxSpec::default(), draws, &StopRule::default())?;
/// assert_eq!(packing.method, "envelope");
/// assert!(check_geometry(&packing, 1e-9).passes());
/// # Ok::<(), grainpack::Error>(())
/// ```
#[derive(Clone, Debug, Default)]
pub struct EnvelopeDeposition {
    /// Its grid.
    pub params: EnvelopeParams,
    /// Walk by the readable full-scan specification instead of the pile's index (`pack
    /// --reference`). Default false. The packing is the same, bit for bit; only the time differs,
    /// so it is not recorded in the packing file.
    pub full_scan: bool,
    /// The line on the grid, per radius, of the pile last settled on.
    surfaces: Surfaces,
}

impl EnvelopeDeposition {
    /// The envelope on the grid of `params`, checked ([`EnvelopeParams::validate`]).
    pub fn new(params: EnvelopeParams) -> Result<Self> {
        params.validate()?;
        Ok(EnvelopeDeposition {
            params,
            full_scan: false,
            surfaces: Surfaces::default(),
        })
    }

    /// The readable full-scan specification (`pack --reference`), O(N) per grid point.
    pub fn reference(params: EnvelopeParams) -> Result<Self> {
        Ok(EnvelopeDeposition {
            full_scan: true,
            ..EnvelopeDeposition::new(params)?
        })
    }
}

/// The grid indices a disk of radius `r` may occupy between the walls:
/// [ceil(r/Δx), floor((B − r)/Δx)]. `None` when no grid point fits.
pub fn grid_limits(box_spec: &BoxSpec, r: Mm, dx: Mm) -> Option<(i64, i64)> {
    let lo = (r / dx).ceil() as i64;
    let hi = ((box_spec.width - r) / dx).floor() as i64;
    (lo <= hi).then_some((lo, hi))
}

/// Where the walk starts: the grid point nearest the drop point (halves up), clamped by the wall
/// rule to `limits` (from [`grid_limits`]).
pub fn start_index(drop_x: Mm, dx: Mm, limits: (i64, i64)) -> i64 {
    ((drop_x / dx + 0.5).floor() as i64).clamp(limits.0, limits.1)
}

/// The walk's rule at one point, from the line's heights there and at the two neighbours (a wall
/// counting as +∞): −1 or +1 to step to the strictly lower neighbour (the lower one if both are,
/// to the right when they are equal), 0 to stop.
pub fn downhill_step(left: Mm, here: Mm, right: Mm) -> i64 {
    match (left < here, right < here) {
        (true, true) if right <= left => 1,
        (true, _) => -1,
        (false, true) => 1,
        (false, false) => 0,
    }
}

/// The specification of the walk: from grid point `start`, evaluate the line from scratch over
/// the whole pile at the point and both neighbours, step downhill, repeat. Returns the grid index
/// and height where it stops, and the grid points evaluated.
fn walk_by_full_scan(
    pile: &Pile,
    r: Mm,
    dx: Mm,
    (lo, hi): (i64, i64),
    start: i64,
) -> (i64, Mm, usize) {
    // Counted through a Cell: the walk reads the count while it still holds `env`.
    let points = Cell::new(0);
    let env = |m: i64| -> Mm {
        if (lo..=hi).contains(&m) {
            points.set(points.get() + 1);
            highest_boundary_line(pile.disks(), r, m as f64 * dx)
        } else {
            f64::INFINITY
        }
    };
    let mut m = start;
    let mut here = env(m);
    loop {
        let (left, right) = (env(m - 1), env(m + 1));
        let step = downhill_step(left, here, right);
        if step == 0 {
            return (m, here, points.get());
        }
        m += step;
        here = if step < 0 { left } else { right };
    }
}

/// The same walk on the line kept on the grid (`line[m − lo]`), each grid point evaluated once
/// as in [`walk_by_index`].
fn walk_on_surface(line: &[Mm], (lo, hi): (i64, i64), start: i64) -> (i64, Mm, usize) {
    let mut points = 0;
    let mut at = |m: i64| -> Mm {
        if (lo..=hi).contains(&m) {
            points += 1;
            line[(m - lo) as usize]
        } else {
            f64::INFINITY
        }
    };
    let mut m = start;
    let (mut left, mut here, mut right) = (at(m - 1), at(m), at(m + 1));
    loop {
        match downhill_step(left, here, right) {
            0 => return (m, here, points),
            -1 => {
                m -= 1;
                (right, here) = (here, left);
                left = at(m - 1);
            }
            _ => {
                m += 1;
                (left, here) = (here, right);
                right = at(m + 1);
            }
        }
    }
}

/// The same walk through the pile's index, each grid point evaluated once: a step makes the
/// point it leaves the neighbour on the other side, so only the point ahead is new.
///
/// The walk is monotone (a step leaves a higher point behind, so it never turns back), and along
/// it the line is mostly one disk's offset circle: the disk that gave the line at the last point
/// is proved highest over a run of the points ahead at once ([`Pile::offset_circle_is_highest_over`]),
/// and the line there is that circle's height, the very value the full scan takes as its
/// maximum. Where the proof fails (a valley, where another circle takes over), points are read
/// from the index one by one and the runs tried shorter.
fn walk_by_index(pile: &Pile, r: Mm, dx: Mm, (lo, hi): (i64, i64), start: i64) -> (i64, Mm, usize) {
    let mut line = IndexedLine {
        pile,
        r,
        dx,
        limits: (lo, hi),
        points: 0,
        run: None,
        run_length: 8,
    };
    let mut m = start;
    let here = line.at(m, (m, m), None);
    let around = (m - line.run_length, m + line.run_length);
    let (mut left, mut here, mut right) = (
        line.at(m - 1, around, here.1),
        here,
        line.at(m + 1, around, here.1),
    );
    loop {
        match downhill_step(left.0, here.0, right.0) {
            0 => return (m, here.0, line.points),
            -1 => {
                m -= 1;
                (right, here) = (here, left);
                left = line.at(m - 1, (m - line.run_length, m - 1), here.1);
            }
            _ => {
                m += 1;
                (left, here) = (here, right);
                right = line.at(m + 1, (m + 1, m + line.run_length), here.1);
            }
        }
    }
}

/// The line read through the pile's index by one walk, with the run of grid points where one
/// disk's offset circle is proved to give it.
struct IndexedLine<'a> {
    pile: &'a Pile,
    r: Mm,
    dx: Mm,
    limits: (i64, i64),
    /// Grid points evaluated.
    points: usize,
    /// Grid points [a, b] where disk k (that is the disk given) is the line.
    run: Option<(i64, i64, usize, Disk)>,
    /// How many points the next proof covers: doubled after a proof, halved after a failure.
    run_length: i64,
}

impl IndexedLine<'_> {
    /// The line's height at grid point `m` (+∞ beyond the wall limits) and the pile disk giving
    /// it; `from` gave it at the point before, and `span` (holding m) is the run to prove for it
    /// when m lies in no proved run.
    #[inline]
    fn at(&mut self, m: i64, span: (i64, i64), from: Option<usize>) -> (Mm, Option<usize>) {
        let (lo, hi) = self.limits;
        if !(lo..=hi).contains(&m) {
            return (f64::INFINITY, None);
        }
        self.points += 1;
        let x = |m: i64| m as f64 * self.dx;
        // (A proved run lies within its disk's reach: the height is there.)
        let on_run = |k: usize, disk: &Disk| {
            let y = offset_circle_height(disk, self.r, x(m)).unwrap_or(f64::NAN);
            (y, Some(k))
        };
        match (&self.run, from) {
            (Some((a, b, k, disk)), _) if (*a..=*b).contains(&m) => on_run(*k, disk),
            (_, Some(k)) if self.run_length > 1 => {
                let (a, b) = (span.0.max(lo), span.1.min(hi));
                if self
                    .pile
                    .offset_circle_is_highest_over(k, self.r, x(a), x(b))
                {
                    let disk = self.pile.disks()[k];
                    self.run = Some((a, b, k, disk));
                    self.run_length = (2 * self.run_length).min(MAX_RUN);
                    on_run(k, &disk)
                } else {
                    self.run_length /= 2;
                    self.pile.highest_boundary_line_by(self.r, x(m))
                }
            }
            _ => {
                // After a point read alone, the next is tried again.
                self.run_length = self.run_length.max(2);
                self.pile.highest_boundary_line_by(self.r, x(m))
            }
        }
    }
}

/// The most grid points one proof of [`IndexedLine`] covers: a walk is a few dozen points, and
/// a longer run reads more of the pile than the points it spares.
const MAX_RUN: i64 = 32;

impl Deposition for EnvelopeDeposition {
    fn name(&self) -> &'static str {
        super::Method::Envelope.name()
    }

    fn settle(&mut self, pile: &Pile, r: Mm, drop_x: Mm) -> Result<Rest> {
        let dx = self.params.dx;
        let (lo, hi) = grid_limits(&pile.box_spec, r, dx).ok_or_else(|| {
            Error::deposition(DepositionFailure::NoGridPoint {
                radius: r,
                width: pile.box_spec.width,
                dx,
            })
        })?;
        let start = start_index(drop_x, dx, (lo, hi));
        let (m, y, grid_points) = if self.full_scan {
            walk_by_full_scan(pile, r, dx, (lo, hi), start)
        } else if let Some(line) = self.surfaces.line(pile, r, dx, (lo, hi), start) {
            let rest = walk_on_surface(line, (lo, hi), start);
            self.surfaces.prefetch_fold(rest.0, r);
            rest
        } else {
            walk_by_index(pile, r, dx, (lo, hi), start)
        };
        Ok(Rest {
            centre: Point::new(m as f64 * dx, y),
            settled: true,
            work: Work {
                grid_points,
                ..Work::default()
            },
        })
    }

    fn parameters(&self) -> serde_json::Value {
        serde_json::to_value(self.params).expect("plain struct serialises")
    }
}
