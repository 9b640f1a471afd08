//! The packing file, `grainpack-packing/1` (JSON).

use std::path::Path;

use super::packing_scan::parse_packing;
use crate::error::{Error, Result};
use crate::packing::Packing;

/// Reads and validates a packing file ([`Packing::validate`]), its run's parameters typed by the
/// strategy's own parameter struct.
pub fn read_packing(path: &Path) -> Result<Packing> {
    let packing =
        super::read_tagged_json_with(path, crate::packing::PACKING_FORMAT, parse_packing)?;
    checked(packing, path)
}

/// [`read_packing`] from any reader (bytes in memory, a socket), at most
/// [`MAX_DATA_FILE_BYTES`](super::MAX_DATA_FILE_BYTES); `name` stands for the file in messages.
///
/// ```
/// use grainpack::io::{packing_to_json, read_packing_from};
/// use grainpack::prelude::*;
///
/// let mut packing = Packing::new("hand", BoxSpec::default());
/// packing.particles.push(Particle { x: 20.0, y: 10.0, r: 10.0, drop_x: 20.0, draw: 0 });
/// let text = packing_to_json(&packing);
/// assert_eq!(read_packing_from(text.as_bytes(), "in memory")?, packing);
/// let err = read_packing_from(&text.as_bytes()[..40], "cut short").unwrap_err();
/// assert!(err.to_string().starts_with("cut short: is not a JSON file"), "{err}");
/// # Ok::<(), grainpack::Error>(())
/// ```
pub fn read_packing_from(reader: impl std::io::Read, name: &str) -> Result<Packing> {
    let path = Path::new(name);
    let packing =
        super::read_tagged_json_from(reader, path, crate::packing::PACKING_FORMAT, parse_packing)?;
    checked(packing, path)
}

/// A parsed packing validated, its run's parameters checked, any complaint named by `path`.
fn checked(packing: Packing, path: &Path) -> Result<Packing> {
    packing.validate().map_err(|e| e.in_file(path))?;
    // A method grainpack does not know (a library user's own strategy) keeps its bounded tree.
    if let (Some(run), Some(method)) = (&packing.run, packing.known_method()) {
        method
            .check_parameters(&run.parameters)
            .map_err(|(field, reason)| {
                Error::file(
                    path,
                    format!("run.parameters{}", field_suffix(&field)),
                    reason,
                )
            })?;
    }
    Ok(packing)
}

/// `.field` after `run.parameters`, or nothing for the whole value (serde's path is `.` then).
fn field_suffix(path: &str) -> String {
    if path.is_empty() || path == "." {
        String::new()
    } else if path.starts_with('[') {
        path.to_string()
    } else {
        format!(".{path}")
    }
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
