//! Is a packing overlap-free and inside its box?
//!
//! Pairs are found through a uniform grid of cells as wide as the largest disk, so the check is
//! linear in the number of disks for the wide boxes of the benchmarks.

use std::collections::HashMap;
use std::ops::ControlFlow;

use serde::Serialize;

use crate::geometry::Disk;
use crate::packing::{disk_label, Packing};
use crate::Mm;

/// The deepest disk–disk overlap and where.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WorstPair {
    /// Particle indices (positions in `particles`).
    pub a: usize,
    pub b: usize,
    /// Overlap depth, mm (positive = overlap).
    pub overlap: Mm,
}

/// The result of [`check_geometry`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GeometryReport {
    pub particles: usize,
    /// Deepest disk–disk overlap, mm (0 when none overlap).
    pub max_overlap: Mm,
    pub worst_pair: Option<WorstPair>,
    /// The draw of each particle, to name disks as every command does.
    #[serde(skip)]
    pub draws: Vec<usize>,
    /// Deepest reach past the floor, a wall or H + ΔH, mm (0 when all are inside).
    pub max_outside: Mm,
    /// The particle that reaches furthest outside, if any does.
    pub worst_outside: Option<usize>,
    /// The tolerance the verdict used, mm.
    pub tolerance: Mm,
}

impl GeometryReport {
    /// Overlap-free and inside the box within the tolerance.
    pub fn passes(&self) -> bool {
        self.max_overlap <= self.tolerance && self.max_outside <= self.tolerance
    }

    /// The one-line verdict `check` prints.
    pub fn verdict(&self) -> String {
        let status = if self.passes() { "ok" } else { "FAIL" };
        let label = |i: usize| disk_label(i, self.draws.get(i).copied().unwrap_or(i));
        let pair = match self.worst_pair {
            Some(w) => format!("{} and {}", label(w.a), label(w.b)),
            None => "none".to_string(),
        };
        let outside = match self.worst_outside {
            Some(i) => format!(
                ", {} outside the box by {:.3e} mm",
                label(i),
                self.max_outside
            ),
            None => String::new(),
        };
        format!(
            "{status}: {} particles, max overlap {:.3e} mm (worst pair: {pair}){outside}, tolerance {} mm",
            self.particles,
            self.max_overlap,
            crate::error::num(self.tolerance)
        )
    }
}

/// Checks every pair for overlap and every disk against floor, walls and H + ΔH.
pub fn check_geometry(packing: &Packing, tolerance: Mm) -> GeometryReport {
    let disks = packing.disks();
    let b = &packing.box_spec;
    let mut max_outside = 0.0;
    let mut worst_outside = None;
    for (i, d) in disks.iter().enumerate() {
        let outside = [
            -(d.x - d.r),
            d.x + d.r - b.width,
            -(d.y - d.r),
            d.top() - b.ceiling(),
        ]
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
        if outside > max_outside {
            max_outside = outside;
            worst_outside = Some(i);
        }
    }
    let mut worst_pair: Option<WorstPair> = None;
    for_each_close_pair(&disks, 0.0, |a, b, gap| {
        let overlap = -gap;
        if overlap > worst_pair.map_or(0.0, |w| w.overlap) {
            worst_pair = Some(WorstPair { a, b, overlap });
        }
    });
    GeometryReport {
        particles: disks.len(),
        draws: packing.particles.iter().map(|p| p.draw).collect(),
        max_overlap: worst_pair.map_or(0.0, |w| w.overlap),
        worst_pair,
        max_outside,
        worst_outside: if max_outside > 0.0 {
            worst_outside
        } else {
            None
        },
        tolerance,
    }
}

/// Calls `f(i, j, gap)` for every pair i < j whose surfaces are closer than `max_gap` (mm),
/// through a uniform grid of cells as wide as the largest disk plus `max_gap`.
pub(crate) fn for_each_close_pair(
    disks: &[Disk],
    max_gap: Mm,
    mut f: impl FnMut(usize, usize, Mm),
) {
    let _ = try_for_each_close_pair(disks, max_gap, |i, j, gap| {
        f(i, j, gap);
        ControlFlow::Continue(())
    });
}

/// [`for_each_close_pair`] that stops as soon as `f` breaks (a search with a bounded output
/// need not visit the N² pairs of a heap of overlapping disks).
pub(crate) fn try_for_each_close_pair(
    disks: &[Disk],
    max_gap: Mm,
    mut f: impl FnMut(usize, usize, Mm) -> ControlFlow<()>,
) -> ControlFlow<()> {
    let Some(r_max) = disks.iter().map(|d| d.r).reduce(f64::max) else {
        return ControlFlow::Continue(());
    };
    let cell = 2.0 * r_max + max_gap.max(0.0);
    let key = |d: &Disk| ((d.x / cell).floor() as i64, (d.y / cell).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, d) in disks.iter().enumerate() {
        grid.entry(key(d)).or_default().push(i);
    }
    for (i, d) in disks.iter().enumerate() {
        let (cx, cy) = key(d);
        for gx in cx - 1..=cx + 1 {
            for gy in cy - 1..=cy + 1 {
                for &j in grid.get(&(gx, gy)).into_iter().flatten() {
                    if j > i {
                        let gap = d.gap(&disks[j]);
                        if gap < max_gap {
                            f(i, j, gap)?;
                        }
                    }
                }
            }
        }
    }
    ControlFlow::Continue(())
}
