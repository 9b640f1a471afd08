//! The forces file, `grainpack-forces/1` (JSON): the summary, every contact with its forces and
//! every disk with its load (see [`crate::statics::Forces`]).

use crate::statics::Forces;

/// The forces as pretty JSON with a final newline.
pub fn forces_to_json(forces: &Forces) -> String {
    let mut text = serde_json::to_string_pretty(forces).expect("forces serialise");
    text.push('\n');
    text
}
