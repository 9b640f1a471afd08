//! The buffer the streamed text formats fill before each write: one write per 64 KiB, not per
//! line, and never the whole file in memory.

use std::io::{self, Write};

/// Bytes gathered before each write to the output.
const CHUNK_BYTES: usize = 1 << 16;

/// An empty buffer with room for a chunk and the line that overfills it.
pub(crate) fn chunk_buffer() -> String {
    String::with_capacity(2 * CHUNK_BYTES)
}

/// Writes `out` to `w` and empties it once it holds a chunk.
pub(crate) fn write_if_full(out: &mut String, w: &mut dyn Write) -> io::Result<()> {
    if out.len() >= CHUNK_BYTES {
        w.write_all(out.as_bytes())?;
        out.clear();
    }
    Ok(())
}
