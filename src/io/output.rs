//! Writing outputs without destroying anything: a regular file (or a new path) is replaced
//! atomically, a device or FIFO is written in place, standard output reports every failed write,
//! and the outputs of one command are written all or none.
//!
//! The one rule for `-o PATH`: its symlinks are followed to the file they name, and that file is
//! replaced by a temporary file beside it and a rename, so a full disk or a kill mid-write leaves
//! it whole. Only what a rename cannot replace is written in place: a device (renaming over
//! `/dev/null` as root would turn it into a regular file), a FIFO, and `/proc`'s descriptor links
//! (`/dev/stdout` names an open descriptor, not a path).
//!
//! Temporary files are `.NAME.tmp-PID`, created exclusively and never through a symlink; those of
//! a process that is gone (a SIGKILL) are removed by the next write of the same target. Signals
//! belong to the program: [`clean_up_pending`] is what its handler calls before exiting.

use std::ffi::{OsStr, OsString};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::os::fd::AsFd;
use std::os::unix::ffi::{OsStrExt, OsStringExt};
use std::os::unix::fs::{MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

use crate::error::{Error, Result};

/// The longest name a folder entry holds, bytes (Linux `NAME_MAX`): the longest output name.
pub const MAX_NAME_BYTES: usize = 255;

/// The longest path the system takes, bytes (Linux `PATH_MAX` less its NUL).
const MAX_PATH_BYTES: usize = 4095;

/// Symlinks followed from an output path before giving up (the kernel's own limit).
const MAX_LINKS: usize = 40;

/// Where a command's output goes: `-o FILE` or standard output.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Output {
    /// Standard output.
    Stdout,
    /// A file (replaced atomically), or a device or FIFO (written in place).
    File(PathBuf),
}

impl Output {
    /// `-o FILE` when given, else standard output (`-o -` is standard output too).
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
    /// The bytes, rendered.
    Bytes(&'a [u8]),
    /// A function that writes them to the writer it is given.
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

/// Writes a diagnostic (a warning, a progress line, an error message) to standard error. The
/// result is for callers that care; `eprintln!` would panic on a full or closed stderr
/// (`2>/dev/full`), turning a lost message into a lost result.
pub fn write_stderr(text: &str) -> std::io::Result<()> {
    let mut err = std::io::stderr().lock();
    err.write_all(text.as_bytes())?;
    err.flush()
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
    match fstat(1) {
        None => true,
        Some(st) => {
            let is_null_device =
                (st.st_mode & libc::S_IFMT) == libc::S_IFCHR && st.st_rdev == libc::makedev(1, 3);
            // SAFETY: fcntl(F_GETFL) on descriptor 1 only reads its flags.
            let flags = unsafe { libc::fcntl(1, libc::F_GETFL) };
            is_null_device && flags >= 0 && (flags & libc::O_ACCMODE) == libc::O_RDWR
        }
    }
}

fn fstat(fd: i32) -> Option<libc::stat> {
    // SAFETY: fstat writes into a local struct of the right type.
    unsafe {
        let mut st: libc::stat = std::mem::zeroed();
        (libc::fstat(fd, &mut st) == 0).then_some(st)
    }
}

/// Writes `content` to `output` (see the module doc for how a file is written).
pub fn write_output(output: &Output, content: &[u8]) -> Result<()> {
    write_output_content(output, Content::Bytes(content))
}

/// [`write_output`] of any [`Content`].
pub fn write_output_content(output: &Output, content: Content) -> Result<()> {
    write_outputs(&[(output, content)])
}

/// Writes `content` to `path` (see the module doc).
pub fn write_atomically(path: &Path, content: &[u8]) -> Result<()> {
    write_output_content(&Output::File(path.to_path_buf()), Content::Bytes(content))
}

/// The folder a file is in (`.` for a bare name).
pub fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Where an output path lands once its symlinks are followed.
#[derive(Clone, Debug)]
enum Target {
    /// A regular file or a new path: replaced by renaming a temporary file beside it.
    Rename(PathBuf),
    /// A device, FIFO or socket, or a `/proc` descriptor link: written in place (the path as
    /// given, opened through its links).
    InPlace(PathBuf),
}

/// Follows `path`'s symlinks to the file they name (see [`Target`]); a folder is refused.
fn resolve(path: &Path) -> std::io::Result<Target> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        let meta = match std::fs::symlink_metadata(&p) {
            Ok(meta) => meta,
            // A name too long for any folder is refused by name (check_name) with its length.
            Err(e)
                if e.kind() == std::io::ErrorKind::NotFound
                    || e.raw_os_error() == Some(libc::ENAMETOOLONG) =>
            {
                return Ok(Target::Rename(p))
            }
            Err(e) => return Err(e),
        };
        let kind = meta.file_type();
        if kind.is_symlink() {
            if is_on_procfs(&folder_of(&p)) {
                return Ok(Target::InPlace(path.to_path_buf()));
            }
            let link = std::fs::read_link(&p)?;
            // A relative link is relative to its own folder; an absolute one replaces the path.
            p = match p.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.join(link),
                _ => link,
            };
            continue;
        }
        if kind.is_dir() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "is a folder, not a file",
            ));
        }
        return Ok(if kind.is_file() {
            Target::Rename(p)
        } else {
            Target::InPlace(path.to_path_buf())
        });
    }
    Err(std::io::Error::from_raw_os_error(libc::ELOOP))
}

/// Whether `dir` is on `/proc`, whose fd links (`/proc/self/fd/1`, behind `/dev/stdout`) name
/// open descriptors: following one by its text would name a different file or none.
fn is_on_procfs(dir: &Path) -> bool {
    #[cfg(target_os = "linux")]
    {
        const PROC_SUPER_MAGIC: i64 = 0x9fa0;
        let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_bytes()) else {
            return false;
        };
        // SAFETY: statfs reads a valid NUL-terminated path into a local struct.
        unsafe {
            let mut st: libc::statfs = std::mem::zeroed();
            libc::statfs(c.as_ptr(), &mut st) == 0 && st.f_type as i64 == PROC_SUPER_MAGIC
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        dir.starts_with("/proc") || dir.starts_with("/dev/fd")
    }
}

/// What makes two outputs, or an output and an input, the same file: a file by its device and
/// inode (whatever links or names lead to it), a new path by its folder's and its name.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Identity {
    Inode(u64, u64),
    New(u64, u64, OsString),
}

/// The identity of a file that holds data; devices and FIFOs hold none an output could destroy
/// (`--rose /dev/null --grading-plot /dev/null` is fine).
fn identity_of_meta(meta: &std::fs::Metadata) -> Option<Identity> {
    meta.is_file()
        .then(|| Identity::Inode(meta.dev(), meta.ino()))
}

fn identity_of_target(target: &Target) -> Option<Identity> {
    match target {
        Target::Rename(p) => match std::fs::metadata(p) {
            Ok(meta) => identity_of_meta(&meta),
            Err(_) => {
                let dir = std::fs::metadata(folder_of(p)).ok()?;
                Some(Identity::New(dir.dev(), dir.ino(), p.file_name()?.into()))
            }
        },
        Target::InPlace(p) => identity_of_meta(&std::fs::metadata(p).ok()?),
    }
}

/// Standard output's file, as the shell opened it (`>>in.json`, `1<>in.json`).
fn identity_of_stdout() -> Option<Identity> {
    let st = fstat(1)?;
    ((st.st_mode & libc::S_IFMT) == libc::S_IFREG).then_some(Identity::Inode(st.st_dev, st.st_ino))
}

/// `.NAME.tmp-PID` (`tag` `tmp`) beside `path`. A name too long to take the suffix within
/// [`MAX_NAME_BYTES`] is cut, with a hash of the whole name so that two long names sharing
/// their start keep apart; the cut does not depend on the PID, so a stale file's name is known.
pub(crate) fn temp_beside(path: &Path) -> Result<PathBuf> {
    temp_path(path, "tmp", std::process::id())
}

fn temp_path(path: &Path, tag: &str, pid: u32) -> Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::file(path, "", "is not a file name"))?;
    let mut tmp_name = OsString::from(".");
    tmp_name.push(temp_stem(name));
    tmp_name.push(format!(".{tag}-{pid}"));
    Ok(folder_of(path).join(tmp_name))
}

/// The part of a temporary name that comes from the target's name.
fn temp_stem(name: &OsStr) -> OsString {
    // ".", then the stem, then ".tmp-" and at most 10 digits of PID.
    const ROOM: usize = MAX_NAME_BYTES - 1 - 15;
    let bytes = name.as_bytes();
    if bytes.len() <= ROOM {
        return name.to_os_string();
    }
    use std::hash::{Hash, Hasher};
    // DefaultHasher::new() has fixed keys: the same name gives the same stem in every run.
    let mut h = std::collections::hash_map::DefaultHasher::new();
    bytes.hash(&mut h);
    let hash = format!("~{:08x}", h.finish() as u32);
    let mut stem = bytes[..ROOM - hash.len()].to_vec();
    stem.extend_from_slice(hash.as_bytes());
    OsString::from_vec(stem)
}

/// The PID of `name` if it is a temporary name (`tag`) of `target`'s.
fn temp_pid(name: &OsStr, target: &Path, tag: &str) -> Option<u32> {
    let mut prefix = OsString::from(".");
    prefix.push(temp_stem(target.file_name()?));
    prefix.push(format!(".{tag}-"));
    let digits = name.as_bytes().strip_prefix(prefix.as_bytes())?;
    if digits.is_empty() || !digits.iter().all(u8::is_ascii_digit) {
        return None;
    }
    std::str::from_utf8(digits).ok()?.parse().ok()
}

/// Whether no process `pid` exists (kill(pid, 0) fails with ESRCH): its temporary files are
/// debris. A live process of that PID, ours or not, keeps them.
fn is_dead(pid: u32) -> bool {
    let Ok(pid) = i32::try_from(pid) else {
        return false;
    };
    // SAFETY: signal 0 only asks whether the process exists.
    pid > 0
        && unsafe { libc::kill(pid, 0) } != 0
        && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH)
}

/// Removes the temporary files or staging folders (`.NAME.tmp-PID`, `.NAME.old-PID`) that a
/// process now gone (a SIGKILL, a power cut) left beside `target`.
pub(crate) fn remove_stale(target: &Path) {
    let Ok(entries) = std::fs::read_dir(folder_of(target)) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let stale = ["tmp", "old"]
            .iter()
            .filter_map(|tag| temp_pid(&name, target, tag))
            .any(is_dead);
        if stale {
            remove_any(&entry.path());
        }
    }
}

/// Removes a file, a symlink (not what it names) or a folder tree; a read-only folder of ours
/// (a report folder copied at 0555) is made writable first, or it could not be emptied.
pub(crate) fn remove_any(path: &Path) {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.is_dir() => {
            make_tree_writable(path);
            let _ = std::fs::remove_dir_all(path);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(path);
        }
        Err(_) => {}
    }
}

fn make_tree_writable(dir: &Path) {
    let _ = std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o700));
    if let Ok(entries) = std::fs::read_dir(dir) {
        for entry in entries.flatten() {
            if entry.file_type().is_ok_and(|t| t.is_dir()) {
                make_tree_writable(&entry.path());
            }
        }
    }
}

/// Checks every output before any work is done: each file's name fits a folder entry, its folder
/// exists and is writable, it is not a folder, and it is none of the `inputs` nor another output
/// (by device and inode: hard links, symlinks and standard output's redirection included).
/// Inputs that do not exist are ignored (reading them fails with its own message).
pub fn check_outputs(outputs: &[(&'static str, &Output)], inputs: &[&Path]) -> Result<()> {
    check(outputs, inputs, true)
}

/// [`check_outputs`]' identity part alone: for files whose folder is made later (a report's).
pub fn check_not_inputs(outputs: &[(&'static str, &Output)], inputs: &[&Path]) -> Result<()> {
    check(outputs, inputs, false)
}

fn check(outputs: &[(&'static str, &Output)], inputs: &[&Path], folders: bool) -> Result<()> {
    let inputs: Vec<(&Path, Identity)> = inputs
        .iter()
        .filter_map(|p| Some((*p, identity_of_meta(&std::fs::metadata(p).ok()?)?)))
        .collect();
    let mut seen: Vec<(&'static str, Identity)> = Vec::new();
    for (k, &(flag, output)) in outputs.iter().enumerate() {
        // Several writes to standard output (`check --physics -o -` and its verdict) are one
        // stream, by design.
        if *output == Output::Stdout && outputs[..k].iter().any(|(_, o)| **o == Output::Stdout) {
            continue;
        }
        let (name, identity) = match output {
            // "standard output: is the input file a.json", not "standard output: standard …".
            Output::Stdout if flag == "standard output" => (String::new(), identity_of_stdout()),
            Output::Stdout => ("standard output ".to_string(), identity_of_stdout()),
            Output::File(path) => {
                let target = check_target(flag, path, folders)?;
                (format!("{} ", path.display()), identity_of_target(&target))
            }
        };
        let Some(identity) = identity else {
            continue;
        };
        if let Some((input, _)) = inputs.iter().find(|(_, id)| *id == identity) {
            let same_name = name.trim_end() == input.display().to_string();
            let input = if same_name {
                String::new()
            } else {
                format!(" {}", input.display())
            };
            return Err(Error::command_line(
                flag,
                format!(
                    "{name}is the input file{input}; writing it would destroy the input, choose another file"
                ),
            ));
        }
        if let Some((other, _)) = seen.iter().find(|(_, id)| *id == identity) {
            return Err(Error::command_line(
                flag,
                format!("{name}is also the file of {other}"),
            ));
        }
        seen.push((flag, identity));
    }
    Ok(())
}

/// Where `-o path` lands, refused now if it cannot be written there later.
fn check_target(flag: &'static str, path: &Path, folders: bool) -> Result<Target> {
    let shown = path.display();
    if path.file_name().is_none() {
        return Err(Error::command_line(
            flag,
            format!("{shown} is not a file name"),
        ));
    }
    let target = resolve(path).map_err(|e| Error::command_line(flag, format!("{shown}: {e}")))?;
    let Target::Rename(real) = &target else {
        return Ok(target);
    };
    check_name(flag, path, real)?;
    if folders {
        check_writable_folder(flag, path, &folder_of(real))?;
    }
    Ok(target)
}

/// `real`'s name (`path` followed through its links) fits a folder entry, and its temporary
/// file's path the system's path limit.
pub(crate) fn check_name(flag: &'static str, path: &Path, real: &Path) -> Result<()> {
    let shown = path.display();
    let Some(name) = real.file_name() else {
        return Err(Error::command_line(
            flag,
            format!("{shown} is not a file name"),
        ));
    };
    if name.len() > MAX_NAME_BYTES {
        return Err(Error::command_line(
            flag,
            format!(
                "{shown}: the file name is {} bytes, more than the {MAX_NAME_BYTES} a folder entry holds",
                name.len()
            ),
        ));
    }
    let tmp = temp_beside(real)?;
    if tmp.as_os_str().len() > MAX_PATH_BYTES {
        return Err(Error::command_line(
            flag,
            format!("{shown}: the path is longer than the {MAX_PATH_BYTES} bytes the system takes"),
        ));
    }
    Ok(())
}

/// `dir` exists, is a folder, and this process may create files in it.
pub(crate) fn check_writable_folder(flag: &'static str, path: &Path, dir: &Path) -> Result<()> {
    let shown = path.display();
    if !dir.is_dir() {
        return Err(Error::command_line(
            flag,
            format!("{shown}: the folder {} does not exist", dir.display()),
        ));
    }
    // A removed folder (a shell's current folder deleted under it) still answers `stat`, with no
    // links left: nothing can be made in it.
    if std::fs::metadata(dir).is_ok_and(|m| m.nlink() == 0) {
        let which = if dir == Path::new(".") || dir.as_os_str().is_empty() {
            "the current folder".to_string()
        } else {
            format!("the folder {}", dir.display())
        };
        return Err(Error::command_line(
            flag,
            format!("{shown}: {which} has been removed"),
        ));
    }
    let writable = std::ffi::CString::new(dir.as_os_str().as_bytes()).is_ok_and(|c| {
        // SAFETY: access reads a valid NUL-terminated path.
        unsafe { libc::access(c.as_ptr(), libc::W_OK | libc::X_OK) == 0 }
    });
    if !writable {
        return Err(Error::command_line(
            flag,
            format!("{shown}: the folder {} is not writable", dir.display()),
        ));
    }
    Ok(())
}

/// Writes every output, all or none of the files: each file that a rename replaces is written
/// to its temporary file first; then they are renamed into place (each rename undoable: the old
/// file is kept aside until the end), then devices and FIFOs are written, then standard output.
/// A failure at any step puts back every file already renamed. (What a device, FIFO or standard
/// output received before a later failure cannot be taken back.)
pub fn write_outputs(outputs: &[(&Output, Content)]) -> Result<()> {
    let mut staged = Vec::new();
    let mut in_place = Vec::new();
    for (output, content) in outputs {
        if let Output::File(path) = output {
            match resolve(path).map_err(io_error(path))? {
                Target::Rename(real) => staged.push(stage(path, real, *content)?),
                Target::InPlace(p) => in_place.push((p, *content)),
            }
        }
    }
    let mut committed = Vec::new();
    let result = (|| {
        for s in staged {
            committed.push(s.commit()?);
        }
        for (path, content) in &in_place {
            OpenOptions::new()
                .write(true)
                .truncate(true)
                .open(path)
                .and_then(|f| content.write_to(f))
                .map_err(io_error(path))?;
        }
        for (output, content) in outputs {
            if **output == Output::Stdout {
                write_stdout_content(*content)?;
            }
        }
        Ok(())
    })();
    let mut pending = lock_pending();
    for c in committed.into_iter().rev() {
        if result.is_ok() {
            pending.finish(&c);
        } else {
            pending.undo(&c);
        }
    }
    result
}

/// A file written to its temporary file beside its target; dropped uncommitted, the temporary
/// file is removed.
#[derive(Debug)]
struct Staged {
    /// The path as the user gave it, for messages.
    path: PathBuf,
    /// The file the rename replaces (symlinks followed).
    real: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

/// Writes `content` to a new temporary file beside `real`, the file `path` names.
fn stage(path: &Path, real: PathBuf, content: Content) -> Result<Staged> {
    remove_stale(&real);
    let tmp = temp_beside(&real)?;
    // A replaced file keeps its permissions; a new one gets the usual 0666 less the umask.
    let mode = std::fs::metadata(&real).map_or(0o666, |m| m.permissions().mode() & 0o777);
    let file = lock_pending()
        .create(&tmp, |tmp| create_exclusive(tmp, mode))
        .map_err(io_error(path))?;
    let staged = Staged {
        path: path.to_path_buf(),
        real,
        tmp,
        committed: false,
    };
    if std::fs::metadata(&staged.real).is_ok() {
        file.set_permissions(std::fs::Permissions::from_mode(mode))
            .map_err(io_error(path))?;
    }
    content
        .write_to(&file)
        .and_then(|_| file.sync_all())
        .map_err(io_error(path))?;
    Ok(staged)
}

/// Creates `tmp` for writing, only if nothing is there and not through a symlink: a link
/// planted at the name must not redirect the write. Anything at this process's own temporary
/// name is debris or planted, and is removed (the link, not what it names) before one retry.
fn create_exclusive(tmp: &Path, mode: u32) -> std::io::Result<File> {
    let open = || {
        OpenOptions::new()
            .write(true)
            .create_new(true)
            .custom_flags(libc::O_NOFOLLOW)
            .mode(mode)
            .open(tmp)
    };
    match open() {
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            std::fs::remove_file(tmp)?;
            open()
        }
        other => other,
    }
}

impl Staged {
    /// Renames the temporary file over its target; the old target, if any, is kept at the
    /// temporary name (the two swapped) until [`Pending::finish`] or [`Pending::undo`].
    fn commit(mut self) -> Result<Committed> {
        let mut pending = lock_pending();
        pending.check_open().map_err(io_error(&self.path))?;
        let replaced = std::fs::symlink_metadata(&self.real).is_ok();
        if replaced {
            exchange(&self.tmp, &self.real).map_err(io_error(&self.path))?;
        } else {
            rename_noreplace(&self.tmp, &self.real).map_err(io_error(&self.path))?;
        }
        self.committed = true;
        let c = Committed {
            real: self.real.clone(),
            old: replaced.then(|| self.tmp.clone()),
        };
        pending.forget(&self.tmp);
        pending.entries.push(Entry::Committed(c.clone()));
        Ok(c)
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let mut pending = lock_pending();
            let _ = std::fs::remove_file(&self.tmp);
            pending.forget(&self.tmp);
        }
    }
}

/// A target renamed into place: `old` holds the file it replaced (none: it was new).
#[derive(Clone, Debug, PartialEq)]
struct Committed {
    real: PathBuf,
    old: Option<PathBuf>,
}

/// Renames `from` to `to` unless `to` exists (Linux `renameat2(RENAME_NOREPLACE)`; elsewhere a
/// plain rename).
fn rename_noreplace(from: &Path, to: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        match renameat2(from, to, libc::RENAME_NOREPLACE) {
            Err(e) if matches!(e.raw_os_error(), Some(libc::EINVAL) | Some(libc::ENOSYS)) => {}
            other => return other,
        }
    }
    std::fs::rename(from, to)
}

#[cfg(target_os = "linux")]
fn renameat2(a: &Path, b: &Path, flags: libc::c_uint) -> std::io::Result<()> {
    use std::ffi::CString;
    let ca = CString::new(a.as_os_str().as_bytes())?;
    let cb = CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: both are valid NUL-terminated paths that live across the call.
    let rc = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            flags,
        )
    };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Swaps two files or folders in one step (Linux `renameat2(RENAME_EXCHANGE)`); where the call
/// is not available, two renames with `b` parked beside itself in between.
pub(crate) fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        match renameat2(a, b, libc::RENAME_EXCHANGE) {
            Err(e)
                if matches!(
                    e.raw_os_error(),
                    Some(libc::EINVAL) | Some(libc::ENOSYS) | Some(libc::EOPNOTSUPP)
                ) => {}
            other => return other,
        }
    }
    let parked = temp_path(b, "old", std::process::id()).map_err(std::io::Error::other)?;
    std::fs::rename(b, &parked)?;
    if let Err(e) = std::fs::rename(a, b) {
        let _ = std::fs::rename(&parked, b);
        return Err(e);
    }
    std::fs::rename(&parked, a)
}

/// What an interruption must undo: temporary files and staging folders not yet in place, and
/// targets renamed into place by a command whose other outputs are not written yet.
#[derive(Debug)]
enum Entry {
    Remove(PathBuf),
    Committed(Committed),
}

#[derive(Debug)]
pub(crate) struct Pending {
    entries: Vec<Entry>,
    /// Set by [`clean_up_pending`]: nothing more may be created or renamed into place.
    closed: bool,
}

static PENDING: Mutex<Pending> = Mutex::new(Pending {
    entries: Vec::new(),
    closed: false,
});

pub(crate) fn lock_pending() -> MutexGuard<'static, Pending> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

impl Pending {
    fn check_open(&self) -> std::io::Result<()> {
        if self.closed {
            return Err(std::io::Error::new(
                std::io::ErrorKind::Interrupted,
                "interrupted",
            ));
        }
        Ok(())
    }

    /// Creates a temporary file or staging folder with `make`, registered for removal; under
    /// the lock, so that an interruption cannot slip between the two.
    pub(crate) fn create<T>(
        &mut self,
        path: &Path,
        make: impl FnOnce(&Path) -> std::io::Result<T>,
    ) -> std::io::Result<T> {
        self.check_open()?;
        let made = make(path)?;
        self.entries.push(Entry::Remove(path.to_path_buf()));
        Ok(made)
    }

    /// Runs `step` (a file created inside a staging folder, a swap) unless interrupted.
    pub(crate) fn unless_closed<T>(
        &mut self,
        step: impl FnOnce() -> std::io::Result<T>,
    ) -> std::io::Result<T> {
        self.check_open()?;
        step()
    }

    /// The path is gone or in place: an interruption must leave it alone.
    pub(crate) fn forget(&mut self, path: &Path) {
        self.entries
            .retain(|e| !matches!(e, Entry::Remove(p) if p == path));
    }

    /// The command's outputs are all in place: drop the old files kept aside.
    fn finish(&mut self, c: &Committed) {
        if let Some(old) = &c.old {
            remove_any(old);
        }
        self.entries
            .retain(|e| !matches!(e, Entry::Committed(x) if x == c));
    }

    /// A later output failed: put back what `c` replaced.
    fn undo(&mut self, c: &Committed) {
        undo(c);
        self.entries
            .retain(|e| !matches!(e, Entry::Committed(x) if x == c));
    }
}

fn undo(c: &Committed) {
    match &c.old {
        Some(old) => {
            if exchange(old, &c.real).is_ok() {
                remove_any(old);
            }
        }
        None => {
            let _ = std::fs::remove_file(&c.real);
        }
    }
}

/// Removes every temporary file and staging folder this process has not put in place yet, and
/// puts back the files of a command interrupted between its outputs; afterwards nothing more is
/// created or renamed into place by this process. For a program's SIGINT/SIGTERM/SIGHUP
/// handler, called on an ordinary thread (it takes a lock and removes files, which a bare
/// signal handler may not) just before the program exits.
pub fn clean_up_pending() {
    // Scratch folders first: they hold no user file, and after this none is made.
    crate::scratch::clean_up();
    let mut pending = lock_pending();
    pending.closed = true;
    for entry in std::mem::take(&mut pending.entries).iter().rev() {
        match entry {
            Entry::Remove(path) => remove_any(path),
            Entry::Committed(c) => undo(c),
        }
    }
}
