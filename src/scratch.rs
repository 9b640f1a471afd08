//! Scratch folders of this process's own (the scaling study's process runs write their packing
//! there, LAMMPS runs its decks there), removed on drop and by an interruption's clean-up
//! ([`crate::io::command_line::clean_up_pending`] calls [`clean_up`]).
//!
//! A leaf module, apart from the output staging in `io`, so that the engine layers (LAMMPS)
//! that the strategies use need nothing of the file formats, which know the strategies.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

use crate::error::{Error, Result};

/// The live scratch folders, and whether an interruption has closed the registry.
struct Registry {
    folders: Vec<PathBuf>,
    closed: bool,
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry {
    folders: Vec::new(),
    closed: false,
});

fn registry() -> MutexGuard<'static, Registry> {
    REGISTRY.lock().unwrap_or_else(|e| e.into_inner())
}

/// A folder made by `mkdtemp` (the `tempfile` crate), so its name cannot be predicted, it is new
/// (never a folder of the user's or a link planted at the name) and only its owner may enter it
/// (0700). An interruption removes it with everything in it, as dropping it does.
#[derive(Debug)]
pub(crate) struct ScratchFolder {
    path: PathBuf,
}

impl ScratchFolder {
    /// A new folder named `PREFIX` and random characters in the system's temporary folder.
    pub(crate) fn new(prefix: &str) -> Result<ScratchFolder> {
        let parent = std::env::temp_dir();
        let mut registry = registry();
        // Made under the lock, so that an interruption cannot slip between making and registering.
        if registry.closed {
            return Err(Error::Io {
                path: parent,
                source: std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted"),
            });
        }
        use std::os::unix::fs::PermissionsExt;
        let path = tempfile::Builder::new()
            .prefix(prefix)
            .permissions(std::fs::Permissions::from_mode(0o700))
            .tempdir_in(&parent)
            .map_err(|source| Error::Io {
                path: parent.clone(),
                source,
            })?
            .keep();
        registry.folders.push(path.clone());
        Ok(ScratchFolder { path })
    }

    pub(crate) fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for ScratchFolder {
    fn drop(&mut self) {
        let mut registry = registry();
        let _ = std::fs::remove_dir_all(&self.path);
        registry.folders.retain(|p| p != &self.path);
    }
}

/// Removes every scratch folder; afterwards none can be made.
pub(crate) fn clean_up() {
    let mut registry = registry();
    registry.closed = true;
    for path in std::mem::take(&mut registry.folders) {
        let _ = std::fs::remove_dir_all(path);
    }
}
