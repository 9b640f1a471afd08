//! A grainpack command run as a process and measured (`wait4`: CPU time and peak memory), for
//! the scaling study's process runs: the binary spawns itself, the library only asks.
//!
//! A signal to the study reaches its running child too ([`stop_children`]): a `kill -TERM` to
//! the parent alone would otherwise leave the child writing its packing into a folder nobody
//! removes.

use std::path::Path;
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use grainpack::compare::scaling::Measured;
use grainpack::error::{Error, Result};

/// Runs `exe args` and measures it, an I/O failure named by `exe`.
pub fn run_measured(exe: &Path, args: &[&str]) -> Result<Measured> {
    run_process(exe, args).map_err(|source| Error::Io {
        path: exe.to_path_buf(),
        source,
    })
}

/// The children running now, and the signal that stopped the program, once one has.
struct Children {
    running: Vec<u32>,
    stopped_by: Option<i32>,
}

static CHILDREN: Mutex<Children> = Mutex::new(Children {
    running: Vec::new(),
    stopped_by: None,
});

fn children() -> MutexGuard<'static, Children> {
    CHILDREN.lock().unwrap_or_else(|e| e.into_inner())
}

/// How long a signalled child may take to clean up and exit before it is killed.
const CHILD_GRACE: Duration = Duration::from_secs(10);

/// Passes `signal` on to every running child, starts no more, and returns once they have exited
/// (killed after [`CHILD_GRACE`]): for the program's signal thread, before it removes the
/// temporary folders the children write in.
pub fn stop_children(signal: i32) {
    let signalled = {
        let mut children = children();
        children.stopped_by = Some(signal);
        for &pid in &children.running {
            // SAFETY: kill(2) of a child not yet reaped (`run_process` reaps it and takes it off
            // the list under this lock), so the PID is still the child's.
            unsafe { libc::kill(pid as libc::pid_t, signal) };
        }
        Instant::now()
    };
    let mut killed = false;
    loop {
        let children = children();
        if children.running.is_empty() {
            return;
        }
        if !killed && signalled.elapsed() > CHILD_GRACE {
            for &pid in &children.running {
                // SAFETY: as above.
                unsafe { libc::kill(pid as libc::pid_t, libc::SIGKILL) };
            }
            killed = true;
        }
        drop(children);
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Waits for the signal thread, which owns the exit once a signal came (128 + the signal, after
/// its clean-up): this thread must neither start another child nor report an error of its own.
fn await_exit() -> ! {
    loop {
        std::thread::park();
    }
}

/// Runs `exe args` with its output discarded and measures it with `wait4`.
#[cfg(unix)]
fn run_process(exe: &Path, args: &[&str]) -> std::io::Result<Measured> {
    use std::os::unix::process::ExitStatusExt;
    let start = Instant::now();
    let pid = {
        // Spawned and listed under the lock, so that a signal cannot slip between the two.
        let mut children = children();
        if children.stopped_by.is_some() {
            drop(children);
            await_exit();
        }
        let mut command = std::process::Command::new(exe);
        command
            .args(args)
            .stdin(std::process::Stdio::null())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null());
        // A study killed outright (SIGKILL: no signal thread runs) still ends its child, which
        // removes its own temporary file on the SIGTERM the kernel sends it.
        #[cfg(target_os = "linux")]
        // SAFETY: prctl(2) is async-signal-safe, as the time between fork and exec requires.
        unsafe {
            use std::os::unix::process::CommandExt;
            command.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
                Ok(())
            });
        }
        let child = command.spawn()?;
        children.running.push(child.id());
        child.id()
    };
    // Wait for the exit without reaping it (WNOWAIT), then reap it and take it off the list in
    // one step: its PID cannot be reused while [`stop_children`] may still signal it.
    loop {
        // SAFETY: `siginfo_t` is plain data that waitid fills; the child is ours.
        let mut info: libc::siginfo_t = unsafe { std::mem::zeroed() };
        let rc = unsafe {
            libc::waitid(
                libc::P_PID,
                pid as libc::id_t,
                &mut info,
                libc::WEXITED | libc::WNOWAIT,
            )
        };
        if rc == 0 {
            break;
        }
        let e = std::io::Error::last_os_error();
        if e.kind() != std::io::ErrorKind::Interrupted {
            children().running.retain(|&p| p != pid);
            return Err(e);
        }
    }
    let mut status: libc::c_int = 0;
    // SAFETY: `rusage` is plain data that `wait4` fills; the child is ours, exited, not reaped.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let waited = {
        // Reaped under the lock: [`stop_children`] returns only once no child is left unreaped.
        let mut children = children();
        let waited = unsafe { libc::wait4(pid as libc::pid_t, &mut status, 0, &mut usage) };
        children.running.retain(|&p| p != pid);
        if children.stopped_by.is_some() {
            // The child was stopped by the signal: what it measured means nothing.
            drop(children);
            await_exit();
        }
        waited
    };
    if waited != pid as libc::pid_t {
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
