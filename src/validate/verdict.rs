//! `grainpack check`'s whole verdict as a library call: the geometry, and whether every disk came
//! to rest.

use crate::parameter::Parameter;
use serde::Serialize;

use super::{check_geometry, GeometryReport};
use crate::error::{Error, Result};
use crate::packing::Packing;
use crate::Mm;

/// The largest overlap (and reach outside the box) [`check`] accepts by default, mm (`check
/// --tolerance`, default 1e-6: rounding, not solver error).
pub const DEFAULT_CHECK_TOLERANCE: Mm = 1e-6;

/// What [`check`] found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckReport {
    /// Overlaps and reach outside the box.
    pub geometry: GeometryReport,
    /// Draws of the disks a rigid-body strategy gave up on (the packing's `unsettled`).
    pub unsettled: Vec<usize>,
    /// Their labels as every command names disks (`particle 3 (draw 4)`), joined by commas.
    #[serde(skip)]
    unsettled_labels: String,
}

impl CheckReport {
    /// Whether the packing is overlap-free, inside its box and finished (no unsettled disk).
    pub fn passes(&self) -> bool {
        self.geometry.passes() && self.unsettled.is_empty()
    }

    /// The lines `check` prints, each ending in a newline.
    pub fn verdict(&self) -> String {
        let mut text = format!("{}\n", self.geometry.verdict());
        if !self.unsettled.is_empty() {
            text.push_str(&format!(
                "FAIL: {} disk(s) did not come to rest (unsettled): {}\n",
                self.unsettled.len(),
                self.unsettled_labels
            ));
        }
        text
    }
}

/// `grainpack check FILE --tolerance TOLERANCE`: the geometric check, and a disk that a
/// rigid-body strategy gave up on fails it too, as it is not at rest where the file has it.
///
/// ```
/// use grainpack::prelude::*;
/// use grainpack::validate::{check, DEFAULT_CHECK_TOLERANCE};
///
/// let mut strategy = StrategyKind::Rolling.build_default()?;
/// let draws = DrawSource::new(Grading::preset("B").unwrap(), Seed::Pcg(2), 250.0)?;
/// let packing = deposit(&mut strategy, &BoxSpec::default(), draws, &StopRule::default())?;
/// let report = check(&packing, DEFAULT_CHECK_TOLERANCE)?;
/// assert!(report.passes(), "{}", report.verdict());
/// # Ok::<(), grainpack::Error>(())
/// ```
pub fn check(packing: &Packing, tolerance: Mm) -> Result<CheckReport> {
    Error::check_non_negative_mm(Parameter::Tolerance, tolerance)?;
    Ok(CheckReport {
        geometry: check_geometry(packing, tolerance),
        unsettled: packing.unsettled.clone(),
        unsettled_labels: packing.labels_of_draws(&packing.unsettled),
    })
}
