//! A multi-file output (the comparison report) written all or nothing: every file goes into a
//! staging folder beside the target, which is then swapped in with one rename. A full disk, a
//! failed write or a kill before the swap leaves the old folder whole; after it, the new one.
//!
//! Files already in the target folder that the new report does not write (notes, an old figure,
//! an input) are carried over as hard links, so the swap loses nothing. A folder that holds
//! folders is refused: they cannot be linked, and a report has none.

use std::path::{Path, PathBuf};

use super::output::{
    check_name, check_writable_folder, exchange, folder_of, lock_pending, remove_any, remove_stale,
    temp_beside,
};
use crate::error::{Error, Result};

/// Checks that `dir` can take a report: its name fits a folder entry with the staging suffix,
/// the folder it goes in exists (or is made) where this process may write, and it does not exist
/// yet or is a folder of files only. Call it before any work; [`write_folder`] checks again.
pub fn check_report_folder(flag: &'static str, dir: &Path) -> Result<()> {
    let real = resolve(dir);
    check_name(flag, dir, &real)?;
    let mut parent = folder_of(&real);
    // The report's parent folders are made as needed: the nearest existing one must be writable.
    while !parent.exists() {
        match parent.parent() {
            Some(p) if !p.as_os_str().is_empty() => parent = p.to_path_buf(),
            _ => {
                parent = PathBuf::from(".");
                break;
            }
        }
    }
    check_writable_folder(flag, dir, &parent)?;
    let meta = match std::fs::metadata(&real) {
        Ok(meta) => meta,
        Err(_) => return Ok(()),
    };
    if !meta.is_dir() {
        return Err(Error::command_line(
            flag,
            format!("{} exists and is not a folder", real.display()),
        ));
    }
    let entries = std::fs::read_dir(&real).map_err(|source| Error::Io {
        path: real.clone(),
        source,
    })?;
    for entry in entries.flatten() {
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir {
            return Err(Error::command_line(
                flag,
                format!(
                    "{} holds the folder {}; the report replaces its folder as a whole, so give it a folder of its own",
                    real.display(),
                    entry.file_name().to_string_lossy()
                ),
            ));
        }
    }
    Ok(())
}

/// A symlinked report folder is written where the link points, keeping the link; `.` or `..`
/// is the folder it names, staged beside it.
fn resolve(dir: &Path) -> PathBuf {
    let named = dir.file_name().is_some_and(|n| n != "." && n != "..");
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.file_type().is_symlink() || !named => {
            dir.canonicalize().unwrap_or_else(|_| dir.into())
        }
        _ => dir.to_path_buf(),
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> Error {
    let path = path.to_path_buf();
    move |source| Error::Io { path, source }
}

/// Writes `files` (name, content) as the folder `dir`, all or nothing (see the module doc).
pub fn write_folder(dir: &Path, files: &[(String, String)]) -> Result<()> {
    check_report_folder("report folder", dir)?;
    let dir = resolve(dir);
    let parent = folder_of(&dir);
    std::fs::create_dir_all(&parent).map_err(io(&parent))?;
    remove_stale(&dir);
    let staging = temp_beside(&dir)?;
    // Anything at this process's own staging name is debris or planted (a link is removed, not
    // followed); the folder is then made exclusively.
    remove_any(&staging);
    lock_pending()
        .create(&staging, |p| std::fs::create_dir(p))
        .map_err(io(&staging))?;
    let result = fill_and_swap(&dir, &staging, files);
    // After a swap the staging path holds the old folder; after a failure, the partial new one.
    let mut pending = lock_pending();
    remove_any(&staging);
    pending.forget(&staging);
    result
}

fn fill_and_swap(dir: &Path, staging: &Path, files: &[(String, String)]) -> Result<()> {
    for (name, text) in files {
        let path = staging.join(name);
        lock_pending()
            .unless_closed(|| {
                std::fs::OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .open(&path)
            })
            .and_then(|mut f| {
                use std::io::Write;
                f.write_all(text.as_bytes()).and_then(|_| f.sync_all())
            })
            .map_err(io(&dir.join(name)))?;
    }
    let old = dir
        .is_dir()
        .then(|| std::fs::metadata(dir))
        .transpose()
        .map_err(io(dir))?;
    if let Some(meta) = &old {
        for entry in std::fs::read_dir(dir).map_err(io(dir))? {
            let entry = entry.map_err(io(dir))?;
            let name = entry.file_name();
            if files.iter().any(|(n, _)| std::ffi::OsStr::new(n) == name) {
                continue;
            }
            std::fs::hard_link(entry.path(), staging.join(&name)).map_err(io(&entry.path()))?;
        }
        // The old folder's permissions, once the staging folder is full (a 0555 folder would
        // refuse the links).
        let _ = std::fs::set_permissions(staging, meta.permissions());
    }
    // The staging folder's entries must be on disk before it replaces the report.
    if let Ok(handle) = std::fs::File::open(staging) {
        let _ = handle.sync_all();
    }
    let mut pending = lock_pending();
    if old.is_none() {
        return pending
            .unless_closed(|| std::fs::rename(staging, dir))
            .map_err(io(dir));
    }
    pending
        .unless_closed(|| exchange(staging, dir))
        .map_err(io(dir))
}
