//! Reading input files, bounded: a size cap on every file, and data files (draws, packings)
//! parsed straight into their typed structs from a buffered stream, after their `format` tag.
//!
//! Memory is the parsed structs (about 40 bytes a particle, 16 a draw) and, for a regular file up
//! to [`MAX_READ_WHOLE_BYTES`], the file's bytes while they are parsed; never a JSON tree of it; a file of the wrong kind is named as such as soon as its tag is read (the
//! first field of every file grainpack writes), without parsing the rest.

use std::cell::{Cell, RefCell};
use std::fs::File;
use std::io::{BufReader, Read, Seek};
use std::path::Path;
use std::rc::Rc;

use serde::de::{DeserializeOwned, IgnoredAny, MapAccess, Visitor};

use crate::error::{Error, Result};

/// The largest draws or packing file read, bytes (8 GiB): the largest grainpack writes, a
/// 10⁷-disk packing with its contacts, is about 6 GB.
pub const MAX_DATA_FILE_BYTES: u64 = 8 << 30;

/// The largest grading or scenario file read, bytes (16 MiB): these are read whole.
pub const MAX_SMALL_FILE_BYTES: u64 = 16 << 20;

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn too_large(path: &Path, cap: u64) -> Error {
    Error::file(
        path,
        "",
        format!(
            "is larger than {} MiB, the most grainpack reads from such a file",
            cap >> 20
        ),
    )
}

/// A reader that fails once more than `left` bytes are asked of it, and says so in `exceeded`.
struct Capped<R> {
    inner: R,
    left: u64,
    exceeded: Exceeded,
}

impl<R: Read> Read for Capped<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.left == 0 {
            // One byte past the cap tells a file of exactly the cap from a longer one.
            let mut probe = [0u8; 1];
            if self.inner.read(&mut probe)? == 0 {
                return Ok(0);
            }
            self.exceeded.set(true);
            return Err(std::io::Error::other("input file too large"));
        }
        let want = buf.len().min(self.left.min(usize::MAX as u64) as usize);
        let n = self.inner.read(&mut buf[..want])?;
        self.left -= n as u64;
        Ok(n)
    }
}

/// Opens `path` for reading at most `cap` bytes; a regular file beyond it is refused at once.
/// Set once a [`Capped`] reader has been asked for more than its cap.
type Exceeded = Rc<Cell<bool>>;

fn open_capped(path: &Path, cap: u64) -> Result<(Capped<File>, Exceeded)> {
    let file = File::open(path).map_err(io_error(path))?;
    let meta = file.metadata().map_err(io_error(path))?;
    if meta.is_dir() {
        return Err(Error::file(path, "", "is a folder, not a file"));
    }
    if meta.is_file() && meta.len() > cap {
        return Err(too_large(path, cap));
    }
    let exceeded = Rc::new(Cell::new(false));
    Ok((
        Capped {
            inner: file,
            left: cap,
            exceeded: exceeded.clone(),
        },
        exceeded,
    ))
}

/// Reads a small text file (a grading, a scenario) whole, up to [`MAX_SMALL_FILE_BYTES`].
pub fn read_text(path: &Path) -> Result<String> {
    let (reader, exceeded) = open_capped(path, MAX_SMALL_FILE_BYTES)?;
    let mut text = String::new();
    match BufReader::new(reader).read_to_string(&mut text) {
        Ok(_) => Ok(text),
        Err(_) if exceeded.get() => Err(too_large(path, MAX_SMALL_FILE_BYTES)),
        Err(source) => Err(Error::Io {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// Reads a small JSON file (a grading); a parse error names the field path (`classes[3].percent`)
/// and the reason.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T> {
    parse_json(path, &read_text(path)?)
}

/// Parses JSON text read from `path` (used in messages only).
pub fn parse_json<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| field_error(path, e))?;
    de.end().map_err(|e| not_json(path, &e))?;
    Ok(value)
}

/// A stream's reader that keeps a copy of what it has read until [`Recorder::replay`], so that the
/// `format` tag can be looked at first and the stream then parsed from its start (the copy is
/// the first buffer or two: the tag is the first field of every file grainpack writes). What it
/// keeps is capped at [`MAX_TAG_OFFSET_BYTES`]: a stream with more before its tag (600 MB of
/// leading whitespace) fails there instead of filling memory. A regular file is not copied but
/// read again from its start.
struct Recorder<R> {
    inner: R,
    seen: Vec<u8>,
    /// Set once more than [`MAX_TAG_OFFSET_BYTES`] were asked for.
    too_far: bool,
}

/// How far into a stream (a FIFO, `/dev/stdin`) its `format` tag may come, bytes (16 MiB).
pub const MAX_TAG_OFFSET_BYTES: usize = 16 << 20;

impl<R: Read> Read for Recorder<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.seen.len() >= MAX_TAG_OFFSET_BYTES {
            self.too_far = true;
            return Err(std::io::Error::other("format tag too far into the stream"));
        }
        let want = buf.len().min(MAX_TAG_OFFSET_BYTES - self.seen.len());
        let n = self.inner.read(&mut buf[..want])?;
        self.seen.extend_from_slice(&buf[..n]);
        Ok(n)
    }
}

impl<R: Read> Recorder<R> {
    fn replay(self) -> impl Read {
        std::io::Cursor::new(self.seen).chain(self.inner)
    }
}

/// Reads `reader` up to the top-level object's `format` key and returns its value (`Ok(None)`:
/// no tag), skipping other values without keeping them.
fn peek_tag(
    reader: impl Read,
) -> std::result::Result<Option<serde_json::Value>, serde_json::Error> {
    let tag = RefCell::new(None);
    // serde_json reads a byte at a time: the buffer sits right under it.
    let mut de = serde_json::Deserializer::from_reader(BufReader::with_capacity(1 << 16, reader));
    match serde::Deserializer::deserialize_map(&mut de, TagPeek(&tag)) {
        Err(e) if e.is_syntax() || e.is_eof() || e.is_io() => Err(e),
        _ => Ok(tag.into_inner()),
    }
}

/// The marker a [`TagPeek`] stops the parse with once it holds the tag.
const TAG_FOUND: &str = "grainpack: format tag found";

/// Reads a top-level object's keys up to `format`, skipping other values without keeping them,
/// and stores the tag.
struct TagPeek<'a>(&'a RefCell<Option<serde_json::Value>>);

impl<'de> Visitor<'de> for TagPeek<'_> {
    type Value = ();

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON object")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<(), A::Error> {
        while let Some(key) = map.next_key::<String>()? {
            if key == "format" {
                *self.0.borrow_mut() = Some(map.next_value()?);
                return Err(serde::de::Error::custom(TAG_FOUND));
            }
            map.next_value::<IgnoredAny>()?;
        }
        Ok(())
    }
}

/// Reads a grainpack data file whose `format` must be `expected` (e.g. `grainpack-packing/1`);
/// another grainpack file, or no JSON at all, is named as such before any field is looked at.
/// The file is at most [`MAX_DATA_FILE_BYTES`].
pub fn read_tagged_json<T: DeserializeOwned>(path: &Path, expected: &str) -> Result<T> {
    read_tagged_json_with(path, expected, |_| None)
}

/// [`read_tagged_json`] that first tries `fast` on a file read whole (a parse that gives up,
/// `None`, on anything it does not know, leaving the file to serde).
pub(crate) fn read_tagged_json_with<T: DeserializeOwned>(
    path: &Path,
    expected: &str,
    fast: fn(&[u8]) -> Option<T>,
) -> Result<T> {
    let (mut reader, exceeded) = open_capped(path, MAX_DATA_FILE_BYTES)?;
    let seekable = reader.inner.metadata().is_ok_and(|m| m.is_file());
    let stream: Box<dyn Read> = if seekable {
        let peek = peek_tag(&mut reader);
        if exceeded.get() {
            return Err(too_large(path, MAX_DATA_FILE_BYTES));
        }
        check_tag(path, expected, peek.map_err(|e| not_json(path, &e))?)?;
        reader.inner.rewind().map_err(io_error(path))?;
        reader.left = MAX_DATA_FILE_BYTES;
        let size = reader.inner.metadata().map_or(u64::MAX, |m| m.len());
        let mut bytes = Vec::new();
        // Where memory is short (a data-segment limit), the stream's parse needs none of it.
        if size <= MAX_READ_WHOLE_BYTES && bytes.try_reserve_exact(size as usize).is_ok() {
            match reader.read_to_end(&mut bytes) {
                Ok(_) => return parse_tagged_slice(path, &bytes, fast),
                Err(_) if exceeded.get() => return Err(too_large(path, MAX_DATA_FILE_BYTES)),
                Err(source) => {
                    return Err(Error::Io {
                        path: path.to_path_buf(),
                        source,
                    })
                }
            }
        }
        Box::new(reader)
    } else {
        let mut recorder = Recorder {
            inner: reader,
            seen: Vec::new(),
            too_far: false,
        };
        let peek = peek_tag(&mut recorder);
        if exceeded.get() {
            return Err(too_large(path, MAX_DATA_FILE_BYTES));
        }
        if recorder.too_far {
            return Err(Error::file(
                path,
                "format",
                format!(
                    "not within the first {} MiB of the stream, the most grainpack reads before it",
                    MAX_TAG_OFFSET_BYTES >> 20
                ),
            ));
        }
        check_tag(path, expected, peek.map_err(|e| not_json(path, &e))?)?;
        Box::new(recorder.replay())
    };
    let mut de = serde_json::Deserializer::from_reader(BufReader::with_capacity(1 << 16, stream));
    let too_large_or = |e| {
        if exceeded.get() {
            too_large(path, MAX_DATA_FILE_BYTES)
        } else {
            e
        }
    };
    let parsed = serde_path_to_error::deserialize(&mut de)
        .map_err(|e| too_large_or(field_error(path, e)))?;
    de.end().map_err(|e| too_large_or(not_json(path, &e)))?;
    Ok(parsed)
}

/// [`read_tagged_json`] of whatever `reader` yields (bytes in memory, a socket), at most
/// [`MAX_DATA_FILE_BYTES`]; `name` stands for the file in messages.
pub(crate) fn read_tagged_json_from<T: DeserializeOwned>(
    reader: impl Read,
    name: &Path,
    expected: &str,
    fast: fn(&[u8]) -> Option<T>,
) -> Result<T> {
    let mut bytes = Vec::new();
    reader
        .take(MAX_DATA_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io_error(name))?;
    if bytes.len() as u64 > MAX_DATA_FILE_BYTES {
        return Err(too_large(name, MAX_DATA_FILE_BYTES));
    }
    check_tag(
        name,
        expected,
        peek_tag(&bytes[..]).map_err(|e| not_json(name, &e))?,
    )?;
    parse_tagged_slice(name, &bytes, fast)
}

/// The largest regular data file read whole before it is parsed, bytes (512 MiB, a 3·10⁶-disk
/// packing): parsing from memory takes a third of the time of parsing from a stream (1.85 s
/// against 0.75 s for a 10⁶-disk packing), for a moment's copy of the file in memory; a larger
/// file, or one whose copy cannot be allocated, is parsed from its stream, in the memory of its
/// structs alone.
const MAX_READ_WHOLE_BYTES: u64 = 512 << 20;

/// Parses a whole data file's bytes: by `fast`, else by serde. serde's first parse keeps no
/// field path; only a file that fails it is parsed again, tracked, to name the field.
fn parse_tagged_slice<T: DeserializeOwned>(
    path: &Path,
    bytes: &[u8],
    fast: fn(&[u8]) -> Option<T>,
) -> Result<T> {
    if let Some(parsed) = fast(bytes) {
        return Ok(parsed);
    }
    if let Ok(parsed) = serde_json::from_slice(bytes) {
        return Ok(parsed);
    }
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let parsed = serde_path_to_error::deserialize(&mut de).map_err(|e| field_error(path, e))?;
    de.end().map_err(|e| not_json(path, &e))?;
    Ok(parsed)
}

fn check_tag(path: &Path, expected: &str, tag: Option<serde_json::Value>) -> Result<()> {
    match tag.as_ref().and_then(serde_json::Value::as_str) {
        Some(tag) if tag == expected => Ok(()),
        Some(tag) if tag.starts_with("grainpack-") && kind(tag) != kind(expected) => Err(
            Error::file(path, "", format!("is a {tag} file, not a {expected} file")),
        ),
        Some(tag) => Err(Error::file(
            path,
            "format",
            format!("expected \"{expected}\", got \"{tag}\""),
        )),
        None => Err(Error::file(
            path,
            "format",
            format!("missing: not a grainpack file (expected \"{expected}\")"),
        )),
    }
}

/// `grainpack-packing` of `grainpack-packing/1`.
fn kind(tag: &str) -> &str {
    tag.split('/').next().unwrap_or(tag)
}

fn not_json(path: &Path, e: &serde_json::Error) -> Error {
    Error::file(path, "", format!("is not a JSON file ({e})"))
}

/// A deserialisation error as the file, the field path and the reason; serde_json's " at line L
/// column C" is kept, it helps with hand-edited files. Broken JSON is "not a JSON file".
fn field_error(path: &Path, e: serde_path_to_error::Error<serde_json::Error>) -> Error {
    let field = e.path().to_string();
    let inner = e.into_inner();
    if inner.is_syntax() || inner.is_eof() || inner.is_io() {
        return not_json(path, &inner);
    }
    // `.` is the whole document, `?` a position serde could not name (truncated input).
    let field = if field == "." || field == "?" {
        String::new()
    } else {
        field
    };
    Error::file(path, field, inner.to_string())
}
