//! Writing outputs without destroying anything: a regular file (or a new path) is replaced
//! atomically, a device, FIFO or symlink is written in place, standard output reports every failed
//! write, and an interrupted run removes its temporary files.
//!
//! The one rule for `-o PATH`: temp file + rename only where a rename is what the user means.
//! Renaming over `/dev/null` (as root) would turn the device into a regular file; renaming over
//! `/dev/stdout` would replace the link; both are written in place instead.

use std::fs::File;
use std::io::Write;
use std::os::fd::AsFd;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, Once};

use crate::error::{Error, Result};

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

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// What an output holds: bytes already rendered, or a writer that streams them (a 10⁷-draw file
/// is 715 MB of text that need not be held in memory).
#[derive(Clone, Copy)]
pub enum Content<'a> {
    Bytes(&'a [u8]),
    Streamed(&'a (dyn Fn(&mut dyn Write) -> std::io::Result<()> + Sync)),
}

impl std::fmt::Debug for Content<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Content::Bytes(b) => write!(f, "Bytes({} bytes)", b.len()),
            Content::Streamed(_) => f.write_str("Streamed"),
        }
    }
}

impl Content<'_> {
    /// Writes the content to `w` through a buffer, and flushes it.
    fn write_to(&self, w: impl Write) -> std::io::Result<()> {
        let mut w = std::io::BufWriter::with_capacity(1 << 16, w);
        match self {
            Content::Bytes(b) => w.write_all(b)?,
            Content::Streamed(f) => f(&mut w)?,
        }
        w.flush()
    }
}

/// Writes `content` to standard output through a duplicate of descriptor 1, so that a closed
/// stdout (`>&-`, where Rust's own `stdout()` silently drops the bytes) or a full disk is an
/// error, not a success with the output lost.
pub fn write_stdout(content: &[u8]) -> Result<()> {
    write_stdout_content(Content::Bytes(content))
}

/// [`write_stdout`] of any [`Content`].
pub fn write_stdout_content(content: Content) -> Result<()> {
    let stdout_path = Path::new("<stdout>");
    if stdout_was_closed() {
        return Err(Error::Io {
            path: stdout_path.into(),
            source: std::io::Error::new(
                std::io::ErrorKind::BrokenPipe,
                "standard output is closed; give -o FILE or redirect it",
            ),
        });
    }
    let fd = std::io::stdout()
        .as_fd()
        .try_clone_to_owned()
        .map_err(io_error(stdout_path))?;
    content
        .write_to(File::from(fd))
        .map_err(io_error(stdout_path))
}

/// Whether the process started with descriptor 1 closed (`>&-`). Rust's runtime reopens a closed
/// standard descriptor on `/dev/null` read-write before `main`, so the writes would vanish
/// without an error; a shell's `>/dev/null` opens it write-only, which stays a valid output.
fn stdout_was_closed() -> bool {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: fstat and fcntl on descriptor 1 only read its state into a local struct.
        unsafe {
            let mut st: libc::stat = std::mem::zeroed();
            if libc::fstat(1, &mut st) != 0 {
                return true;
            }
            let is_null_device =
                (st.st_mode & libc::S_IFMT) == libc::S_IFCHR && st.st_rdev == libc::makedev(1, 3);
            let flags = libc::fcntl(1, libc::F_GETFL);
            is_null_device && flags >= 0 && (flags & libc::O_ACCMODE) == libc::O_RDWR
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        false
    }
}

/// Writes `content` to `output` (see [`stage`] for how a file is written).
pub fn write_output(output: &Output, content: &[u8]) -> Result<()> {
    write_output_content(output, Content::Bytes(content))
}

/// [`write_output`] of any [`Content`].
pub fn write_output_content(output: &Output, content: Content) -> Result<()> {
    match output {
        Output::Stdout => write_stdout_content(content),
        Output::File(path) => stage(path, content)?.commit(),
    }
}

/// Writes `content` to `path`: atomically for a regular file or a new path, in place for a
/// device, FIFO or symlink.
pub fn write_atomically(path: &Path, content: &[u8]) -> Result<()> {
    stage(path, Content::Bytes(content))?.commit()
}

/// Whether `path` is replaced by a rename: it does not exist yet, or is a regular file (not a
/// symlink: renaming over a link would replace the link, not the file it names).
pub fn is_replaced_by_rename(path: &Path) -> bool {
    match std::fs::symlink_metadata(path) {
        Ok(meta) => meta.file_type().is_file(),
        Err(_) => true,
    }
}

/// Content ready to be put in place: written to a temporary file beside its target (a regular
/// file or a new path), or held for an in-place write (a device, FIFO or symlink).
/// [`Staged::commit`] puts it in place; dropped uncommitted, the temporary file is removed.
/// Staging every output of a command before committing any keeps a failure from leaving some
/// written.
#[derive(Debug)]
pub struct Staged<'a> {
    path: PathBuf,
    how: How<'a>,
}

#[derive(Debug)]
enum How<'a> {
    Rename { tmp: PathBuf, committed: bool },
    InPlace { content: Content<'a> },
}

/// The folder a file is in (`.` for a bare name).
pub fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// `.NAME.tmp-PID` beside `path`.
pub(crate) fn temp_beside(path: &Path) -> Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::file(path, "", "is not a file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    Ok(folder_of(path).join(tmp_name))
}

/// Stages `content` for `path` (see [`Staged`]).
pub fn stage<'a>(path: &Path, content: Content<'a>) -> Result<Staged<'a>> {
    if !is_replaced_by_rename(path) {
        return Ok(Staged {
            path: path.to_path_buf(),
            how: How::InPlace { content },
        });
    }
    let tmp = temp_beside(path)?;
    let staged = Staged {
        path: path.to_path_buf(),
        how: How::Rename {
            tmp: tmp.clone(),
            committed: false,
        },
    };
    remove_on_signal(&tmp);
    File::create(&tmp)
        .and_then(|f| {
            content.write_to(&f)?;
            f.sync_all()
        })
        .map_err(io_error(path))?;
    Ok(staged)
}

impl Staged<'_> {
    /// Whether committing renames a temporary file (rather than writing in place).
    pub fn is_rename(&self) -> bool {
        matches!(self.how, How::Rename { .. })
    }

    /// Puts the content in place: renames the temporary file over the target, or writes the
    /// device, FIFO or symlink target in place.
    pub fn commit(mut self) -> Result<()> {
        match &mut self.how {
            How::Rename { tmp, committed } => {
                std::fs::rename(&*tmp, &self.path).map_err(io_error(&self.path))?;
                *committed = true;
                forget_on_signal(tmp);
                Ok(())
            }
            How::InPlace { content } => std::fs::OpenOptions::new()
                .write(true)
                .truncate(true)
                .open(&self.path)
                .and_then(|f| content.write_to(f))
                .map_err(io_error(&self.path)),
        }
    }
}

impl Drop for Staged<'_> {
    fn drop(&mut self) {
        if let How::Rename {
            tmp,
            committed: false,
        } = &self.how
        {
            let _ = std::fs::remove_file(tmp);
            forget_on_signal(tmp);
        }
    }
}

/// Temporary files and staging folders that SIGINT, SIGTERM or SIGHUP must remove.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static HANDLER: Once = Once::new();

/// Registers a temporary file or folder for removal if the process is interrupted; the handler
/// is installed on first use, so a run that writes nothing keeps the default signal behaviour.
pub(crate) fn remove_on_signal(path: &Path) {
    HANDLER.call_once(|| {
        // ctrlc runs the handler on its own thread, where taking the lock and removing files is
        // safe (a bare signal handler may do neither); exit status 130 as a shell reports SIGINT.
        let _ = ctrlc::set_handler(|| {
            let pending = PENDING.lock().unwrap_or_else(|e| e.into_inner());
            for path in pending.iter() {
                if path.is_dir() {
                    let _ = std::fs::remove_dir_all(path);
                } else {
                    let _ = std::fs::remove_file(path);
                }
            }
            std::process::exit(130);
        });
    });
    PENDING
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push(path.to_path_buf());
}

/// The path is gone or in place: an interruption must leave it alone.
pub(crate) fn forget_on_signal(path: &Path) {
    PENDING
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .retain(|p| p != path);
}
