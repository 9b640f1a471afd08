//! The key of a drawn packing — a scale bar and the shading of each diameter present — shared by
//! `grainpack render` and the report's packing figures, so that both read alike.

use crate::packing::Packing;
use crate::Mm;

/// The diameters present in `packings`, ascending, and their common radius range (the range
/// [`super::fill_for`] shades over), mm.
pub fn diameters_present(packings: &[&Packing]) -> (Vec<Mm>, (Mm, Mm)) {
    let mut diameters: Vec<f64> = packings
        .iter()
        .flat_map(|p| p.particles.iter().map(|q| 2.0 * q.r))
        .collect();
    diameters.sort_by(f64::total_cmp);
    diameters.dedup();
    let range = (
        diameters.first().copied().unwrap_or(1.0) / 2.0,
        diameters.last().copied().unwrap_or(1.0) / 2.0,
    );
    (diameters, range)
}

/// A scale bar about a fifth of a box `width` mm wide: 1, 2 or 5 × 10^k mm.
pub fn scale_bar_mm(width: Mm) -> Mm {
    let raw = (width / 5.0).max(1e-9);
    let magnitude = 10f64.powf(raw.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|&s| s <= raw)
        .unwrap_or(magnitude)
}
