//! The highest boundary line kept on its grid, one contiguous array per radius of new disk.
//!
//! The line the envelope walks (Konishi 1971 §3) is a function of the grid point m and of the new
//! disk's radius r only: env_r(m) = max(r, max over k of y_k + sqrt((r + r_k)² − (x_m − x_k)²)).
//! Deposited disks never move, so each deposited disk raises env_r over the grid points its
//! offset circle spans and the line is the running maximum of those values: folding the disks in
//! as they are deposited, with the very expression of [`super::offset_circle_height`], gives the full
//! scan's maximum bit for bit (a maximum does not depend on the order of its terms). A walk then
//! reads a few contiguous values instead of querying the pile's columns, whose top entries are
//! cache misses in a large pile (docs/performance.md, issue 19).
//!
//! A grading has a few sizes, so the surfaces are few: one per radius seen, made when a disk of
//! that radius first comes (from the whole pile) and kept up to date from then on (from the
//! disks deposited since, while the pile's [`Pile::lineage`] is the one seen). Memory is 8 bytes
//! per grid point per radius, bounded by [`MAX_SURFACE_POINTS`]: a radius whose surface would
//! pass the bound is walked through the pile's index instead, which gives the same line.
//!
//! ## References
//! Konishi (1971) §3 ("highest boundary line").

use super::Pile;
use crate::geometry::Disk;
use crate::Mm;

/// The most grid points all the surfaces of one envelope strategy hold together (32 MB of
/// heights): 80 radii across the widest box at the paper's Δx, or 4 radii at the finest Δx the
/// `--dx` check allows ([`super::MAX_GRID_POINTS`] across the box).
pub const MAX_SURFACE_POINTS: usize = 1 << 22;

/// The line for one radius over the grid points [lo, hi] a disk of that radius may occupy.
#[derive(Clone)]
struct Surface {
    r: Mm,
    lo: i64,
    hi: i64,
    /// env_r(m) for m in [lo, hi], at `heights[m − lo]`.
    heights: Vec<Mm>,
    /// The rises of the offset circles of the radii folded in on the grid so far (at most
    /// [`MAX_RISE_TABLES`]), found by radius.
    rises: Vec<Rises>,
}

/// [`fill_rises`] for a surface's radius plus a folded disk's radius `r`.
#[derive(Clone)]
struct Rises {
    r: Mm,
    values: Vec<Mm>,
}

/// The most rise tables a surface keeps: a grading's few sizes fit many times over; the radii
/// past it (a grading of many sizes) have their rises computed at every fold, as before.
const MAX_RISE_TABLES: usize = 64;

impl Surface {
    /// Raises the line by disk `k`'s offset circle over the grid points it spans. `ys` is a
    /// buffer reused across calls.
    ///
    /// The heights are [`super::offset_circle_height`]'s expression, written without branches
    /// so that the loops run two points per instruction: the fold is most of the strategy's
    /// cost, a disk raising some 70 % of the ~500 points its circles span in the four surfaces
    /// of a preset. On the grid their square roots come from the surface's rise tables, so a
    /// point costs an addition and a comparison.
    ///
    /// `on_grid` is [`grid_point`] of `k`.
    fn fold(&mut self, k: &Disk, dx: Mm, on_grid: Option<i64>, ys: &mut Vec<Mm>) {
        let reach = self.r + k.r;
        // On the exact grid x_m − x_k is exactly ±j·Δx at m = m_k ± j: the circle's heights
        // on either side are the same numbers, and each square root serves two points. They
        // are y_k plus a rise that depends on the two radii only, so the rises are computed
        // once per radius of folded disk and kept: y_k + rise is the very expression's value.
        if let Some(mk) = on_grid {
            let rises: &[Mm] = match self
                .rises
                .iter()
                .position(|t| t.r.to_bits() == k.r.to_bits())
            {
                Some(i) => &self.rises[i].values,
                None if self.rises.len() < MAX_RISE_TABLES => {
                    let mut values = Vec::new();
                    fill_rises(reach, dx, &mut values);
                    self.rises.push(Rises { r: k.r, values });
                    &self.rises[self.rises.len() - 1].values
                }
                None => {
                    fill_rises(reach, dx, ys);
                    ys
                }
            };
            let half = rises.len() as i64 - 1;
            let (lo, hi) = (self.lo, self.hi);
            // m = m_k + j, j in [ja, jb]; then m = m_k − j, j in [jc, jd] (m_k itself once).
            let (ja, jb) = ((lo - mk).max(0), (hi - mk).min(half));
            if ja <= jb {
                let at = (mk + ja - lo) as usize;
                let span = (jb - ja) as usize;
                let heights = &mut self.heights[at..=at + span];
                raise(
                    k.y,
                    heights.iter_mut().zip(&rises[ja as usize..=jb as usize]),
                );
            }
            let (jc, jd) = ((mk - hi).max(1), (mk - lo).min(half));
            if jc <= jd {
                let at = (mk - jd - lo) as usize;
                let span = (jd - jc) as usize;
                let heights = &mut self.heights[at..=at + span];
                raise(
                    k.y,
                    heights
                        .iter_mut()
                        .zip(rises[jc as usize..=jd as usize].iter().rev()),
                );
            }
            return;
        }
        // One point of slack each side: the exact test decides, as the full scan's does.
        let first = (((k.x - reach) / dx).floor() as i64 - 1).max(self.lo);
        let last = (((k.x + reach) / dx).ceil() as i64 + 1).min(self.hi);
        if first > last {
            return;
        }
        let heights = &mut self.heights[(first - self.lo) as usize..=(last - self.lo) as usize];
        // (Grid indices fit an i32, MAX_GRID_POINTS, which converts to f64 exactly as
        // `m as f64` does.)
        let m0 = first as i32;
        for (i, h) in heights.iter_mut().enumerate() {
            let d = f64::from(m0 + i as i32) * dx - k.x;
            let y = k.y + (reach * reach - d * d).sqrt();
            let y = if d.abs() <= reach {
                y
            } else {
                f64::NEG_INFINITY
            };
            *h = if y > *h { y } else { *h };
        }
    }
}

/// The grid point m_k disk `k` sits on, when every m·Δx is exact (Δx a power of two) and
/// x_k = m_k·Δx, as for a disk the envelope put down; `None` otherwise. Found once per disk for
/// all the surfaces it is folded into.
fn grid_point(k: &Disk, dx: Mm) -> Option<i64> {
    let exact_grid = dx.is_normal() && dx.to_bits() & ((1 << 52) - 1) == 0;
    let q = k.x / dx;
    // On the grid q is that integer exactly, so the truncating cast finds it (no libm round);
    // off it no integer passes the product's check.
    let m = q as i32;
    (exact_grid && q.abs() < f64::from(i32::MAX) && f64::from(m) * dx == k.x).then_some(m.into())
}

/// Each height raised to `y0` plus its paired rise where that is higher (every height written,
/// so the loop has no branch).
#[inline]
fn raise<'a>(y0: Mm, pairs: impl Iterator<Item = (&'a mut Mm, &'a Mm)>) {
    for (h, &rise) in pairs {
        let y = y0 + rise;
        *h = if y > *h { y } else { *h };
    }
}

/// Fills `rises` with sqrt(reach² − (j·Δx)²) for the j ≥ 0 with j·Δx ≤ reach: how far an offset
/// circle of radius `reach` rises above its centre at the grid points j from it.
fn fill_rises(reach: Mm, dx: Mm, rises: &mut Vec<Mm>) {
    // The points within reach are j·Δx ≤ reach (the quotient is exact for a power-of-two Δx;
    // the checks keep the count right if it is not, near underflow): the full scan skips the
    // others, and so does the fold. (The cast truncates, the floor of a positive quotient,
    // without a libm call.)
    let mut half = (reach / dx) as i64;
    if f64::from(half as i32) * dx > reach {
        half -= 1;
    }
    if f64::from((half + 1) as i32) * dx <= reach {
        half += 1;
    }
    rises.clear();
    rises.extend((0..=half).map(|j| {
        let d = f64::from(j as i32) * dx;
        (reach * reach - d * d).sqrt()
    }));
}

/// Asks the cache for `heights[from..=to]` (clamped to the slice) ahead of their use, one hint
/// per cache line of 8 heights: a surface is 400 KB across a 25 m box, four of them pass the L2
/// cache, and a fold or a walk reads a stretch last read some 400 disks before. A hint only:
/// nothing is read or written.
#[inline]
fn prefetch(heights: &[Mm], from: i64, to: i64) {
    let (from, to) = (from.max(0), to.min(heights.len() as i64 - 1));
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let mut i = from;
        while i <= to {
            // SAFETY: a prefetch never faults nor changes memory, and i is within the slice.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(heights.as_ptr().add(i as usize).cast()) };
            i += 8;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (heights, from, to);
}

/// The surfaces one envelope strategy keeps, and the pile (lineage, disks folded in) they are of.
#[derive(Clone, Default)]
pub(super) struct Surfaces {
    lineage: u64,
    folded: usize,
    dx: Mm,
    by_radius: Vec<Surface>,
    /// [`Surface::fold`]'s buffer.
    ys: Vec<Mm>,
}

impl std::fmt::Debug for Surfaces {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Surfaces")
            .field("folded", &self.folded)
            .field(
                "radii",
                &self.by_radius.iter().map(|s| s.r).collect::<Vec<_>>(),
            )
            .finish()
    }
}

impl Surfaces {
    fn points(&self) -> usize {
        self.by_radius.iter().map(|s| s.heights.len()).sum()
    }

    /// Hints the cache with the heights a disk of radius `r` resting at grid point `m` will raise when it
    /// is folded in (at the next [`Surfaces::line`]), so that their loads overlap the work
    /// between two walks.
    pub(super) fn prefetch_fold(&self, m: i64, r: Mm) {
        if self.dx <= 0.0 {
            return;
        }
        for s in &self.by_radius {
            let half = ((s.r + r) / self.dx) as i64 + 1;
            prefetch(&s.heights, m - half - s.lo, m + half - s.lo);
        }
    }

    /// The line env_r(m) for m in `limits` (the grid limits of a disk of radius `r`) over
    /// `pile`, at `[m − limits.0]`, for a walk from grid point `start`; `None` when holding it
    /// would pass [`MAX_SURFACE_POINTS`].
    pub(super) fn line(
        &mut self,
        pile: &Pile,
        r: Mm,
        dx: Mm,
        (lo, hi): (i64, i64),
        start: i64,
    ) -> Option<&[Mm]> {
        let disks = pile.disks();
        if pile.lineage() != self.lineage || disks.len() < self.folded || dx != self.dx {
            // Another pile, or one whose disks moved: learnt afresh.
            *self = Surfaces {
                lineage: pile.lineage(),
                dx,
                ..Surfaces::default()
            };
        }
        // Found once: folding changes the surfaces' heights, not which there are.
        let found = self
            .by_radius
            .iter()
            .position(|s| s.r.to_bits() == r.to_bits());
        if let Some(s) = found.map(|i| &self.by_radius[i]) {
            // The walk's first points, fetched while the disks since the last walk are folded.
            prefetch(&s.heights, start - 1 - s.lo, start + 1 - s.lo);
        }
        for k in &disks[self.folded..] {
            let on_grid = grid_point(k, dx);
            for s in &mut self.by_radius {
                s.fold(k, dx, on_grid, &mut self.ys);
            }
        }
        self.folded = disks.len();
        let at = match found {
            // (A box changed under the pile changes the limits.)
            Some(i) if (self.by_radius[i].lo, self.by_radius[i].hi) == (lo, hi) => i,
            found => {
                if let Some(i) = found {
                    self.by_radius.swap_remove(i);
                }
                let len = (hi - lo + 1) as usize;
                if self.points() + len > MAX_SURFACE_POINTS {
                    return None;
                }
                let mut s = Surface {
                    r,
                    lo,
                    hi,
                    heights: vec![r; len],
                    rises: Vec::new(),
                };
                for k in disks {
                    s.fold(k, dx, grid_point(k, dx), &mut self.ys);
                }
                self.by_radius.push(s);
                self.by_radius.len() - 1
            }
        };
        Some(&self.by_radius[at].heights)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deposition::{grid_limits, highest_boundary_line};
    use crate::packing::BoxSpec;

    /// A reproducible scatter of disks, their centres on the grid of `dx` or anywhere.
    fn scatter(n: usize, width: Mm, dx: Mm, on_grid: bool, seed: u64) -> Vec<Disk> {
        let mut u = crate::deposition::test_uniforms(seed);
        (0..n)
            .map(|_| {
                let r = [10.0, 15.0, 20.0, 25.0][(4.0 * u()) as usize];
                let x = r + (width - 2.0 * r) * u();
                let x = if on_grid { (x / dx).round() * dx } else { x };
                Disk::new(x, r + 300.0 * u(), r)
            })
            .collect()
    }

    /// Every grid point of `surfaces`' line for each radius is the full scan's, bit for bit.
    fn assert_full_scan_line(surfaces: &mut Surfaces, pile: &Pile, dx: Mm) {
        for r in [10.0, 25.0, 12.5] {
            let limits = grid_limits(&pile.box_spec, r, dx).unwrap();
            let line = surfaces
                .line(pile, r, dx, limits, limits.0)
                .unwrap()
                .to_vec();
            for (m, y) in (limits.0..=limits.1).zip(line) {
                let full = highest_boundary_line(pile.disks(), r, m as f64 * dx);
                assert_eq!(y.to_bits(), full.to_bits(), "r {r}, m {m}, dx {dx}");
            }
        }
    }

    #[test]
    fn the_surface_is_the_full_scan_line_at_every_grid_point_as_the_pile_grows() {
        let box_spec = BoxSpec {
            width: 600.0,
            height: 300.0,
            overfill: 10.0,
        };
        // On the grid of a power-of-two Δx (each root serving two points), off it, and an
        // odd Δx (every point computed).
        for (dx, on_grid, seed) in [
            (0.5, true, 1),
            (0.5, false, 2),
            (0.37, true, 3),
            (0.25, true, 4),
        ] {
            let disks = scatter(300, box_spec.width, dx, on_grid, seed);
            let mut surfaces = Surfaces::default();
            let mut pile = Pile::from_disks(box_spec, disks[..100].iter().copied());
            assert_full_scan_line(&mut surfaces, &pile, dx);
            for d in &disks[100..] {
                pile.push(*d);
            }
            assert_full_scan_line(&mut surfaces, &pile, dx);
        }
    }

    #[test]
    fn a_pile_whose_disks_moved_or_another_pile_is_learnt_afresh() {
        let box_spec = BoxSpec::default();
        let disks = scatter(80, box_spec.width, 0.5, true, 5);
        let mut pile = Pile::from_disks(box_spec, disks.iter().copied());
        let mut surfaces = Surfaces::default();
        assert_full_scan_line(&mut surfaces, &pile, 0.5);
        // Lowered: a line kept from before would stay above it.
        let top = (0..pile.len())
            .max_by(|&i, &j| pile.disks()[i].y.total_cmp(&pile.disks()[j].y))
            .unwrap();
        let d = pile.disks()[top];
        pile.move_disk(top, crate::geometry::Point::new(d.x, d.r));
        assert_full_scan_line(&mut surfaces, &pile, 0.5);
        // A clone grown otherwise is another pile, as is one of fewer disks.
        let mut other = pile.clone();
        other.push(Disk::new(125.0, 400.0, 25.0));
        assert_full_scan_line(&mut surfaces, &other, 0.5);
        assert_full_scan_line(&mut surfaces, &pile, 0.5);
        let fewer = Pile::from_disks(box_spec, disks[..10].iter().copied());
        assert_full_scan_line(&mut surfaces, &fewer, 0.5);
    }

    #[test]
    fn no_surface_is_kept_past_the_memory_bound() {
        let box_spec = BoxSpec {
            width: 5_000.0,
            height: 100.0,
            overfill: 10.0,
        };
        let pile = Pile::from_disks(box_spec, [Disk::new(100.0, 10.0, 10.0)]);
        let mut surfaces = Surfaces::default();
        // 2.5 million grid points: one radius fits, a second does not.
        let dx = 0.002;
        let first = grid_limits(&box_spec, 10.0, dx).unwrap();
        assert!(surfaces.line(&pile, 10.0, dx, first, first.0).is_some());
        let second = grid_limits(&box_spec, 20.0, dx).unwrap();
        assert!(surfaces.line(&pile, 20.0, dx, second, second.0).is_none());
        assert!(surfaces.points() <= MAX_SURFACE_POINTS);
    }
}
