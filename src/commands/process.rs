//! A grainpack command run as a process and measured (`wait4`: CPU time and peak memory), for
//! the scaling study's process runs: the binary spawns itself, the library only asks.

use std::path::Path;
use std::time::Instant;

use grainpack::compare::scaling::Measured;
use grainpack::error::{Error, Result};

/// Runs `exe args` and measures it, an I/O failure named by `exe`.
pub fn run_measured(exe: &Path, args: &[&str]) -> Result<Measured> {
    run_process(exe, args).map_err(|source| Error::Io {
        path: exe.to_path_buf(),
        source,
    })
}

/// Runs `exe args` with its output discarded and measures it with `wait4`.
#[cfg(unix)]
fn run_process(exe: &Path, args: &[&str]) -> std::io::Result<Measured> {
    use std::os::unix::process::ExitStatusExt;
    let start = Instant::now();
    let child = std::process::Command::new(exe)
        .args(args)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()?;
    let pid = child.id() as libc::pid_t;
    let mut status: libc::c_int = 0;
    // SAFETY: `rusage` is plain data that `wait4` fills; the child is ours and not yet waited.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let waited = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    if waited != pid {
        return Err(std::io::Error::last_os_error());
    }
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    let exit = std::process::ExitStatus::from_raw(status);
    Ok(Measured {
        cpu_seconds: seconds(usage.ru_utime) + seconds(usage.ru_stime),
        wall_seconds: start.elapsed().as_secs_f64(),
        // ru_maxrss is in KiB on Linux.
        peak_memory_mb: usage.ru_maxrss as f64 / 1024.0,
        exit_code: exit.code(),
    })
}

#[cfg(not(unix))]
fn run_process(_exe: &Path, _args: &[&str]) -> std::io::Result<Measured> {
    Err(std::io::Error::new(
        std::io::ErrorKind::Unsupported,
        "process runs of the scaling study need wait4 (unix)",
    ))
}
