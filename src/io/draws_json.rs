//! The draws file, `grainpack-draws/1` (JSON): the particle draws alone, so that every strategy
//! can be run on the identical sequence.

use std::path::Path;

use crate::draws::DrawsFile;
use crate::error::Result;

/// Reads and validates a draws file.
pub fn read_draws(path: &Path) -> Result<DrawsFile> {
    let file: DrawsFile = super::read_tagged_json(path, crate::draws::DRAWS_FORMAT)?;
    file.validate(path)?;
    Ok(file)
}

/// Streams the draws file as pretty JSON with a final newline, the bytes of [`draws_to_json`].
pub fn write_draws_json(file: &DrawsFile, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    serde_json::to_writer_pretty(&mut *w, file)?;
    w.write_all(b"\n")
}

/// The draws file as pretty JSON with a final newline.
pub fn draws_to_json(file: &DrawsFile) -> String {
    let mut text = serde_json::to_string_pretty(file).expect("draws serialise");
    text.push('\n');
    text
}
