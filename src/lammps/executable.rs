//! Finding LAMMPS and running it on a deck in a scratch folder.

use crate::parameter::Parameter;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::error::{Error, Result};

/// The environment variable that names the LAMMPS executable (a path, or a name looked up on
/// `PATH`); without it, `lmp`, `lmp_serial` and `lmp_mpi` are looked up on `PATH` in that order.
pub const LAMMPS_VARIABLE: &str = "GRAINPACK_LAMMPS";

/// The environment variable that names the MPI launcher for `--ranks` above 1 (default `mpirun`
/// on `PATH`).
pub const MPIRUN_VARIABLE: &str = "GRAINPACK_MPIRUN";

/// How to get LAMMPS, as every "not found" message says it.
const INSTALL_HINT: &str = "install it (Debian/Ubuntu: apt-get install lammps openmpi-bin) or set GRAINPACK_LAMMPS to its executable";

/// A LAMMPS installation: its executable and, for several ranks, the MPI launcher.
#[derive(Clone, Debug, PartialEq)]
pub struct Lammps {
    /// The LAMMPS executable.
    pub executable: PathBuf,
    /// `mpirun` (or [`MPIRUN_VARIABLE`]'s), found only when more than one rank is asked for.
    pub mpirun: Option<PathBuf>,
    /// MPI ranks.
    pub ranks: usize,
}

impl Lammps {
    /// Finds LAMMPS (and `mpirun` for `ranks` above 1), or says in one line how to install it.
    pub fn find(ranks: usize) -> Result<Lammps> {
        let executable = match std::env::var_os(LAMMPS_VARIABLE) {
            Some(named) if !named.is_empty() => {
                let named = PathBuf::from(named);
                executable_named(&named).ok_or_else(|| {
                    Error::Engine(format!(
                        "{LAMMPS_VARIABLE}={}: no such executable; {INSTALL_HINT}",
                        named.display()
                    ))
                })?
            }
            _ => ["lmp", "lmp_serial", "lmp_mpi"]
                .iter()
                .find_map(|name| executable_named(Path::new(name)))
                .ok_or_else(|| {
                    Error::Engine(format!(
                        "LAMMPS not found (no lmp, lmp_serial or lmp_mpi on PATH); {INSTALL_HINT}"
                    ))
                })?,
        };
        let mpirun = if ranks > 1 {
            let named = std::env::var_os(MPIRUN_VARIABLE)
                .filter(|v| !v.is_empty())
                .map_or_else(|| PathBuf::from("mpirun"), PathBuf::from);
            Some(executable_named(&named).ok_or_else(|| {
                Error::invalid(
                    Parameter::Ranks,
                    format!(
                        "{ranks} ranks need an MPI launcher, and {} was not found (apt-get install openmpi-bin, or set {MPIRUN_VARIABLE})",
                        named.display()
                    ),
                )
            })?)
        } else {
            None
        };
        Ok(Lammps {
            executable,
            mpirun,
            ranks,
        })
    }

    /// The command that starts LAMMPS (through `mpirun` for several ranks) in `folder`, killed
    /// with grainpack; the caller adds LAMMPS' own arguments and the standard streams.
    fn command(&self, folder: &Path) -> Command {
        let mut command = match &self.mpirun {
            Some(mpirun) => {
                let mut c = Command::new(mpirun);
                c.arg("-np")
                    .arg(self.ranks.to_string())
                    .arg(&self.executable);
                // Open MPI refuses root without these; other launchers ignore them.
                c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
                    .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
                c
            }
            None => Command::new(&self.executable),
        };
        command.current_dir(folder);
        #[cfg(target_os = "linux")]
        // SAFETY: prctl(2) is async-signal-safe, as the time between fork and exec requires.
        unsafe {
            use std::os::unix::process::CommandExt;
            // Killed with grainpack, whose signal thread removes the scratch folder and exits.
            command.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
                Ok(())
            });
        }
        command
    }

    /// Runs the deck `deck` (a file name in `folder`) with `folder` as the current folder; its
    /// screen output is discarded and its log kept as `log.lammps` there. A failed run is an
    /// error quoting LAMMPS' own `ERROR` line.
    pub(crate) fn run(&self, folder: &Path, deck: &str) -> Result<()> {
        let mut command = self.command(folder);
        command
            .args(["-in", deck, "-log", "log.lammps", "-screen", "none"])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let output = command.output().map_err(|e| {
            Error::Engine(format!(
                "could not start {}: {e}; {INSTALL_HINT}",
                self.executable.display()
            ))
        })?;
        if output.status.success() {
            return Ok(());
        }
        let log = std::fs::read_to_string(folder.join("log.lammps")).unwrap_or_default();
        Err(engine_failure(
            &self.executable,
            &output.status.to_string(),
            &log,
            &String::from_utf8_lossy(&output.stderr),
        ))
    }

    /// Starts LAMMPS in `folder` reading its input from grainpack, line by line as it is sent
    /// ([`Session::send`]): LAMMPS started without `-in` executes each line of its standard
    /// input as it arrives (measured with this version, 29 Sep 2021). What it says back is a
    /// marker line the input `print`s to [`MARKERS`] ([`marker`], [`Session::wait_for`]): a
    /// file, not the screen, because this LAMMPS has no `-nonbuf` and its screen output to a
    /// pipe is block-buffered, so a marker printed there arrived only when the buffer filled or
    /// LAMMPS ended; `print … append` closes the file after each line. Results are read from
    /// their own files; the log is `log.lammps` and the standard error `stderr.txt` in
    /// `folder`.
    pub(crate) fn session(&self, folder: &Path) -> Result<Session> {
        let stderr_path = folder.join("stderr.txt");
        let stderr = std::fs::File::create(&stderr_path).map_err(|source| Error::Io {
            path: stderr_path,
            source,
        })?;
        let mut command = self.command(folder);
        command
            .args(["-log", "log.lammps", "-screen", "none", "-nocite"])
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(stderr);
        let mut child = command.spawn().map_err(|e| {
            Error::Engine(format!(
                "could not start {}: {e}; {INSTALL_HINT}",
                self.executable.display()
            ))
        })?;
        let stdin = child.stdin.take().expect("piped");
        Ok(Session {
            child,
            stdin: Some(stdin),
            read: 0,
            executable: self.executable.clone(),
            folder: folder.to_path_buf(),
        })
    }
}

/// The file a [`Session`]'s markers are printed to, in its folder.
pub(crate) const MARKERS: &str = "markers.txt";

/// The LAMMPS command that prints the marker line `text` (variables in it substituted) for
/// [`Session::wait_for`].
pub(crate) fn marker(text: &str) -> String {
    format!("print \"{text}\" append {MARKERS} screen no\n")
}

/// How often [`Session::wait_for`] looks for its marker: short beside a settle (≥ 0.05 s of
/// simulated time, tens of milliseconds of LAMMPS').
const POLL: std::time::Duration = std::time::Duration::from_millis(2);

/// One LAMMPS process driven through its standard input ([`Lammps::session`]). Dropping it
/// kills the process.
pub(crate) struct Session {
    child: std::process::Child,
    stdin: Option<std::process::ChildStdin>,
    /// Bytes of [`MARKERS`] already read.
    read: usize,
    executable: PathBuf,
    folder: PathBuf,
}

impl Session {
    /// Sends `lines` (LAMMPS commands, each ending in a newline) to be executed.
    pub(crate) fn send(&mut self, lines: &str) -> Result<()> {
        use std::io::Write;
        let stdin = self.stdin.as_mut().expect("open until the session ends");
        if stdin
            .write_all(lines.as_bytes())
            .and_then(|()| stdin.flush())
            .is_err()
        {
            // LAMMPS stopped: say why.
            return Err(self.failure());
        }
        Ok(())
    }

    /// Waits for the next marker line ([`marker`]) and returns its words after `word`, which
    /// must be its first. LAMMPS ending first (an `ERROR`) is an error quoting its message.
    pub(crate) fn wait_for(&mut self, word: &str) -> Result<Vec<String>> {
        let path = self.folder.join(MARKERS);
        loop {
            let text = std::fs::read(&path).unwrap_or_default();
            // Only whole lines: LAMMPS may be writing the next.
            if let Some(end) = text[self.read.min(text.len())..]
                .iter()
                .position(|&b| b == b'\n')
            {
                let line = String::from_utf8_lossy(&text[self.read..self.read + end]).into_owned();
                self.read += end + 1;
                let mut words = line.split_whitespace();
                if words.next() != Some(word) {
                    return Err(Error::Engine(format!(
                        "LAMMPS said `{line}`, expected `{word} …`"
                    )));
                }
                return Ok(words.map(str::to_string).collect());
            }
            if !matches!(self.child.try_wait(), Ok(None)) {
                return Err(self.failure());
            }
            std::thread::sleep(POLL);
        }
    }

    /// Ends LAMMPS (`quit`) and waits for it.
    pub(crate) fn finish(mut self) -> Result<()> {
        self.send("quit\n")?;
        drop(self.stdin.take());
        match self.child.wait() {
            Ok(status) if status.success() => Ok(()),
            _ => Err(self.failure()),
        }
    }

    /// The error of a LAMMPS that stopped: the `ERROR` line of its log or standard error, or
    /// its exit status.
    fn failure(&mut self) -> Error {
        drop(self.stdin.take());
        let status = self
            .child
            .wait()
            .map_or_else(|e| e.to_string(), |s| s.to_string());
        let read = |name: &str| std::fs::read_to_string(self.folder.join(name)).unwrap_or_default();
        engine_failure(
            &self.executable,
            &status,
            &read("log.lammps"),
            &read("stderr.txt"),
        )
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        if self.stdin.is_some() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// The error of a LAMMPS run that failed with `status`: the first `ERROR` line of its `log` or
/// `stderr`, else stderr's first line.
fn engine_failure(executable: &Path, status: &str, log: &str, stderr: &str) -> Error {
    let said = log
        .lines()
        .chain(stderr.lines())
        .find(|l| l.starts_with("ERROR"))
        .map(str::trim)
        .or_else(|| stderr.lines().map(str::trim).find(|l| !l.is_empty()))
        .unwrap_or("no message");
    Error::Engine(format!(
        "LAMMPS ({}) failed ({status}): {said}",
        executable.display()
    ))
}

/// `name` as an executable file: a path as given, or a bare name looked up on `PATH`.
fn executable_named(name: &Path) -> Option<PathBuf> {
    use std::os::unix::fs::PermissionsExt;
    let is_executable = |p: &Path| {
        std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    };
    if name.components().count() > 1 || name.is_absolute() {
        return is_executable(name).then(|| name.to_path_buf());
    }
    std::env::split_paths(&std::env::var_os("PATH")?)
        .map(|dir| dir.join(name))
        .find(|p| is_executable(p))
}
