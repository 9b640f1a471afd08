//! Reading and writing files: JSON with field-naming errors, atomic writes, one file per format.
//!
//! Every writer goes through [`write_output`]: the content is rendered in memory first and then
//! written to a temporary file beside the target that is renamed over it, so a failed run never
//! leaves a truncated file behind.

mod contacts_csv;
mod draws_json;
mod packing_csv;
mod packing_json;
mod packing_lammps;
mod packing_vtk;

pub use contacts_csv::{contacts_to_csv, CONTACTS_CSV_HEADER};
pub use draws_json::{draws_to_json, read_draws};
pub use packing_csv::packing_to_csv;
pub use packing_json::{packing_to_json, read_packing};
pub use packing_lammps::packing_to_lammps;
pub use packing_vtk::packing_to_vtk;

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use crate::error::{Error, Result};

/// `grainpack <version>`, recorded in every file written.
pub fn generator_string() -> String {
    format!("grainpack {}", env!("CARGO_PKG_VERSION"))
}

/// Reads a JSON file; a parse error names the field path (`particles[3].r`) and the reason.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T> {
    parse_json(path, &read_text(path)?)
}

/// Reads a grainpack JSON file whose `format` must be `expected` (e.g. `grainpack-packing/1`);
/// another grainpack file, or no JSON at all, is named as such before any field is looked at.
pub fn read_tagged_json<T: DeserializeOwned>(path: &Path, expected: &str) -> Result<T> {
    let value: serde_json::Value = serde_json::from_str(&read_text(path)?)
        .map_err(|e| Error::file(path, "", format!("is not a JSON file ({e})")))?;
    match value.get("format").and_then(serde_json::Value::as_str) {
        Some(tag) if tag == expected => {}
        Some(tag) if tag.starts_with("grainpack-") && kind(tag) != kind(expected) => {
            return Err(Error::file(
                path,
                "",
                format!("is a {tag} file, not a {expected} file"),
            ))
        }
        Some(tag) => {
            return Err(Error::file(
                path,
                "format",
                format!("expected \"{expected}\", got \"{tag}\""),
            ))
        }
        None => {
            return Err(Error::file(
                path,
                "format",
                format!("missing: not a grainpack file (expected \"{expected}\")"),
            ))
        }
    }
    serde_path_to_error::deserialize(value).map_err(|e| field_error(path, e))
}

/// `grainpack-packing` of `grainpack-packing/1`.
fn kind(tag: &str) -> &str {
    tag.split('/').next().unwrap_or(tag)
}

fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Parses JSON text read from `path` (used in messages only).
pub fn parse_json<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| field_error(path, e))
}

/// A deserialisation error as the file, the field path and the reason; serde_json's " at line L
/// column C" is kept, it helps with hand-edited files.
fn field_error(path: &Path, e: serde_path_to_error::Error<serde_json::Error>) -> Error {
    let field = e.path().to_string();
    // `.` is the whole document, `?` a position serde could not name (truncated input).
    let field = if field == "." || field == "?" {
        String::new()
    } else {
        field
    };
    Error::file(path, field, e.into_inner().to_string())
}

/// Where a command's output goes: `-o FILE` or standard output.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Output {
    Stdout,
    File(PathBuf),
}

impl Output {
    pub fn from_option(path: Option<PathBuf>) -> Self {
        match path {
            Some(p) if p.as_os_str() != "-" => Output::File(p),
            _ => Output::Stdout,
        }
    }
}

/// Writes `content` to `output`; a file is replaced atomically (temporary file + rename).
pub fn write_output(output: &Output, content: &[u8]) -> Result<()> {
    match output {
        Output::Stdout => {
            let mut out = std::io::stdout().lock();
            out.write_all(content)
                .and_then(|_| out.flush())
                .map_err(|source| Error::Io {
                    path: PathBuf::from("<stdout>"),
                    source,
                })
        }
        Output::File(path) => write_atomically(path, content),
    }
}

/// Writes `content` to a temporary file in `path`'s folder and renames it over `path`.
pub fn write_atomically(path: &Path, content: &[u8]) -> Result<()> {
    stage(path, content)?.commit()
}

/// Content written to a temporary file beside its target, not yet in place: [`Staged::commit`]
/// renames it over the target; dropped uncommitted, the temporary file is removed. Staging every
/// output of a command before committing any keeps a failure from leaving some written.
#[derive(Debug)]
pub struct Staged {
    tmp: PathBuf,
    path: PathBuf,
    committed: bool,
}

/// Writes `content` to a temporary file in `path`'s folder (see [`Staged`]).
pub fn stage(path: &Path, content: &[u8]) -> Result<Staged> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| Error::file(path, "", "is not a file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let staged = Staged {
        tmp: dir.join(tmp_name),
        path: path.to_path_buf(),
        committed: false,
    };
    std::fs::File::create(&staged.tmp)
        .and_then(|mut f| f.write_all(content).and_then(|_| f.sync_all()))
        .map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
    Ok(staged)
}

impl Staged {
    /// Renames the temporary file over the target.
    pub fn commit(mut self) -> Result<()> {
        std::fs::rename(&self.tmp, &self.path).map_err(|source| Error::Io {
            path: self.path.clone(),
            source,
        })?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
