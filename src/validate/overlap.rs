//! Is a packing overlap-free and inside its box?
//!
//! Pairs are found through the shared neighbour search ([`crate::geometry`]), linear in the
//! number of disks whatever their sizes; a heap of overlapping disks stops it early, as a FAIL.

use std::ops::ControlFlow;

use serde::Serialize;

use crate::geometry::{try_for_each_close_pair, MAX_CANDIDATES_PER_DISK};
use crate::packing::{disk_label, Packing};
use crate::Mm;

/// The deepest disk–disk overlap and where.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WorstPair {
    /// Particle indices (positions in `particles`).
    pub a: usize,
    /// The other particle.
    pub b: usize,
    /// Overlap depth, mm (positive = overlap).
    pub overlap: Mm,
}

/// The result of [`check_geometry`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GeometryReport {
    /// Number of particles.
    pub particles: usize,
    /// Deepest disk–disk overlap, mm (0 when none overlap).
    pub max_overlap: Mm,
    /// The pair with the deepest overlap; `None` when no disks overlap.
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
    /// The disks are heaped on one another: the pair search stopped at
    /// [`MAX_CANDIDATES_PER_DISK`] candidates per disk, and `max_overlap` is only the deepest
    /// overlap it saw.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub heaped: bool,
}

impl GeometryReport {
    /// Overlap-free and inside the box within the tolerance.
    pub fn passes(&self) -> bool {
        !self.heaped && self.max_overlap <= self.tolerance && self.max_outside <= self.tolerance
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
        let heaped = if self.heaped {
            format!(
                ", the disks are heaped on one another (more than {MAX_CANDIDATES_PER_DISK} close pairs per disk; the search stopped)"
            )
        } else {
            String::new()
        };
        format!(
            "{status}: {} particles, max overlap {}{:.3e} mm (worst pair: {pair}){outside}{heaped}, tolerance {} mm",
            self.particles,
            if self.heaped { "at least " } else { "" },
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
    let search = try_for_each_close_pair(&disks, 0.0, |a, b, gap, _| {
        let overlap = -gap;
        // Ties go to the first pair in (a, b) order, whatever order the search visits them in.
        let deeper = worst_pair.map_or(overlap > 0.0, |w| {
            overlap > w.overlap || (overlap == w.overlap && (a, b) < (w.a, w.b))
        });
        if deeper {
            worst_pair = Some(WorstPair { a, b, overlap });
        }
        ControlFlow::Continue(())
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
        heaped: search.is_break(),
    }
}
