//! The packing file, `grainpack-packing/1` (JSON).

use std::path::Path;

use crate::error::Result;
use crate::packing::Packing;

/// Reads and validates a packing file.
pub fn read_packing(path: &Path) -> Result<Packing> {
    let packing: Packing = super::read_tagged_json(path, crate::packing::PACKING_FORMAT)?;
    packing.validate(path)?;
    Ok(packing)
}

/// Streams the packing as pretty JSON with a final newline, the bytes of [`packing_to_json`].
pub fn write_packing_json(packing: &Packing, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    serde_json::to_writer_pretty(&mut *w, packing)?;
    w.write_all(b"\n")
}

/// The packing as pretty JSON with a final newline. Numbers are written in their shortest exact
/// form, so the same packing gives byte-identical files.
pub fn packing_to_json(packing: &Packing) -> String {
    let mut text = serde_json::to_string_pretty(packing).expect("packings serialise");
    text.push('\n');
    text
}
