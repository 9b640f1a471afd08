//! A multi-file output (the comparison report) written all or nothing: every file goes into a
//! staging folder beside the target, which is then swapped in with one rename. A full disk, a
//! failed write or a kill before the swap leaves the old folder whole; after it, the new one.
//!
//! Files already in the target folder that the new report does not write (notes, an old figure,
//! an input) are carried over as hard links, so the swap loses nothing. A folder that holds
//! folders is refused: they cannot be linked, and a report has none.

use std::path::{Path, PathBuf};

use super::output::{folder_of, forget_on_signal, remove_on_signal, temp_beside};
use crate::error::{Error, Result};

/// Checks that `dir` can take a report: it does not exist yet, or is a folder of files only.
/// Call it before any work; [`write_folder`] checks again.
pub fn check_report_folder(flag: &'static str, dir: &Path) -> Result<()> {
    let dir = resolve(dir);
    let meta = match std::fs::metadata(&dir) {
        Ok(meta) => meta,
        Err(_) => return Ok(()),
    };
    if !meta.is_dir() {
        return Err(Error::flag(
            flag,
            format!("{} exists and is not a folder", dir.display()),
        ));
    }
    let entries = std::fs::read_dir(&dir).map_err(|source| Error::Io {
        path: dir.clone(),
        source,
    })?;
    for entry in entries.flatten() {
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir {
            return Err(Error::flag(
                flag,
                format!(
                    "{} holds the folder {}; the report replaces its folder as a whole, so give it a folder of its own",
                    dir.display(),
                    entry.file_name().to_string_lossy()
                ),
            ));
        }
    }
    Ok(())
}

/// A symlinked report folder is written where the link points, keeping the link.
fn resolve(dir: &Path) -> PathBuf {
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.file_type().is_symlink() => dir.canonicalize().unwrap_or_else(|_| dir.into()),
        _ => dir.to_path_buf(),
    }
}

/// Writes `files` (name, content) as the folder `dir`, all or nothing (see the module doc).
pub fn write_folder(dir: &Path, files: &[(String, String)]) -> Result<()> {
    check_report_folder("report folder", dir)?;
    let dir = resolve(dir);
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    let parent = folder_of(&dir);
    std::fs::create_dir_all(&parent).map_err(io(&parent))?;
    let staging = temp_beside(&dir)?;
    if staging.exists() {
        std::fs::remove_dir_all(&staging).map_err(io(&staging))?;
    }
    remove_on_signal(&staging);
    let result = fill_and_swap(&dir, &staging, files);
    // After a swap the staging path holds the old folder; after a failure, the partial new one.
    let _ = std::fs::remove_dir_all(&staging);
    forget_on_signal(&staging);
    result
}

fn fill_and_swap(dir: &Path, staging: &Path, files: &[(String, String)]) -> Result<()> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    std::fs::create_dir(staging).map_err(io(staging))?;
    for (name, text) in files {
        let path = staging.join(name);
        std::fs::File::create(&path)
            .and_then(|mut f| {
                use std::io::Write;
                f.write_all(text.as_bytes()).and_then(|_| f.sync_all())
            })
            .map_err(io(&dir.join(name)))?;
    }
    let exists = dir.is_dir();
    if exists {
        let meta = std::fs::metadata(dir).map_err(io(dir))?;
        let _ = std::fs::set_permissions(staging, meta.permissions());
        for entry in std::fs::read_dir(dir).map_err(io(dir))? {
            let entry = entry.map_err(io(dir))?;
            let name = entry.file_name();
            if files.iter().any(|(n, _)| std::ffi::OsStr::new(n) == name) {
                continue;
            }
            std::fs::hard_link(entry.path(), staging.join(&name)).map_err(io(&entry.path()))?;
        }
    }
    // The staging folder's entries must be on disk before it replaces the report.
    if let Ok(handle) = std::fs::File::open(staging) {
        let _ = handle.sync_all();
    }
    if !exists {
        return std::fs::rename(staging, dir).map_err(io(dir));
    }
    exchange(staging, dir).map_err(io(dir))
}

/// Swaps two folders in one step (Linux `renameat2(RENAME_EXCHANGE)`); where the call is not
/// available, two renames with the old folder parked beside the target in between.
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use std::ffi::CString;
        use std::os::unix::ffi::OsStrExt;
        let ca = CString::new(a.as_os_str().as_bytes())?;
        let cb = CString::new(b.as_os_str().as_bytes())?;
        // SAFETY: both are valid NUL-terminated paths that live across the call.
        let rc = unsafe {
            libc::renameat2(
                libc::AT_FDCWD,
                ca.as_ptr(),
                libc::AT_FDCWD,
                cb.as_ptr(),
                libc::RENAME_EXCHANGE,
            )
        };
        if rc == 0 {
            return Ok(());
        }
        let err = std::io::Error::last_os_error();
        if !matches!(
            err.raw_os_error(),
            Some(libc::EINVAL) | Some(libc::ENOSYS) | Some(libc::EOPNOTSUPP)
        ) {
            return Err(err);
        }
    }
    let mut parked = b.as_os_str().to_os_string();
    parked.push(format!(".old-{}", std::process::id()));
    let parked = PathBuf::from(parked);
    std::fs::rename(b, &parked)?;
    if let Err(e) = std::fs::rename(a, b) {
        let _ = std::fs::rename(&parked, b);
        return Err(e);
    }
    std::fs::rename(&parked, a)
}
