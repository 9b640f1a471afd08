//! Finding LAMMPS and running it on a deck in a scratch folder.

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
                Error::flag(
                    "--ranks",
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

    /// Runs the deck `deck` (a file name in `folder`) with `folder` as the current folder; its
    /// screen output is discarded and its log kept as `log.lammps` there. A failed run is an
    /// error quoting LAMMPS' own `ERROR` line.
    pub(crate) fn run(&self, folder: &Path, deck: &str) -> Result<()> {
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
        command
            .args(["-in", deck, "-log", "log.lammps", "-screen", "none"])
            .current_dir(folder)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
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
        let stderr = String::from_utf8_lossy(&output.stderr);
        let said = log
            .lines()
            .chain(stderr.lines())
            .find(|l| l.starts_with("ERROR"))
            .map(str::trim)
            .or_else(|| stderr.lines().map(str::trim).find(|l| !l.is_empty()))
            .unwrap_or("no message");
        Err(Error::Engine(format!(
            "LAMMPS ({}) failed ({}): {said}",
            self.executable.display(),
            output.status
        )))
    }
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
