//! The grading of a packing by mass, against the grading its draws came from.
//!
//! ## References
//! Konishi (1971) §5, Fig. 15: the result holds more small particles than the target, because
//! there are few particles and because near the end large disks are discarded while small ones
//! still fit. As in §2.1, a disk's mass is proportional to d² (disks of equal length).

use serde::Serialize;

use crate::grading::Grading;
use crate::packing::Packing;
use crate::Mm;

/// Diameters closer than this are one size class, mm (files store radii in shortest f64 form, so
/// 2r of one class can differ in the last bits between strategies).
pub const DIAMETER_RESOLUTION: Mm = 1e-6;

/// One diameter of the comparison.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GradingPoint {
    /// Diameter, mm.
    pub diameter_mm: Mm,
    /// Particles of this diameter in the packing.
    pub count: usize,
    /// Percent of the packing's mass in disks of this diameter or smaller.
    pub result_percent_finer: f64,
    /// The same for the target grading; `None` (null) when the packing does not record it.
    pub target_percent_finer: Option<f64>,
}

/// The grading of the result next to the target's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GradingComparison {
    /// The target grading's name with its provenance (presets are labelled reconstructions), or
    /// `None` when the packing does not record the grading its draws came from.
    pub target: Option<String>,
    /// Ascending diameter: every target class and every diameter found in the packing.
    pub points: Vec<GradingPoint>,
}

/// The result's percent finer by mass at each diameter, next to the target's (the packing's own
/// record of its draws' grading when `target` is `None`).
pub fn grading_comparison(packing: &Packing, target: Option<&Grading>) -> GradingComparison {
    let recorded = packing
        .run
        .as_ref()
        .and_then(|run| run.draws.as_ref())
        .map(|origin| &origin.grading);
    let target = target.or(recorded);
    let mut diameters: Vec<Mm> = packing.particles.iter().map(|p| 2.0 * p.r).collect();
    if let Some(g) = target {
        diameters.extend(g.classes.iter().map(|c| c.diameter));
    }
    diameters.sort_by(f64::total_cmp);
    diameters.dedup_by(|a, b| (*a - *b).abs() < DIAMETER_RESOLUTION);
    let total_mass: f64 = packing.particles.iter().map(|p| p.r * p.r).sum();
    let target_curve = target.map(Grading::percent_finer);
    let points = diameters
        .into_iter()
        .map(|d| {
            let finer = |x: Mm| x <= d + DIAMETER_RESOLUTION;
            let mass: f64 = packing
                .particles
                .iter()
                .filter(|p| finer(2.0 * p.r))
                .map(|p| p.r * p.r)
                .sum();
            GradingPoint {
                diameter_mm: d,
                count: packing
                    .particles
                    .iter()
                    .filter(|p| (2.0 * p.r - d).abs() < DIAMETER_RESOLUTION)
                    .count(),
                result_percent_finer: if total_mass > 0.0 {
                    100.0 * mass / total_mass
                } else {
                    0.0
                },
                target_percent_finer: target_curve.as_ref().map(|curve| {
                    curve
                        .iter()
                        .rev()
                        .find(|(cd, _)| finer(*cd))
                        .map_or(0.0, |&(_, p)| p)
                }),
            }
        })
        .collect();
    GradingComparison {
        target: target.map(Grading::label),
        points,
    }
}
