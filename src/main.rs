//! `grainpack`: thin entry point. Takes SIGINT, SIGTERM and SIGHUP, parses the command line, runs
//! the command, and maps failures to a one-line `error: …` and exit status 2 (a failed check
//! exits 1, a signal 128 + its number).

/// `eprintln!` that cannot panic: a message lost to a full or closed stderr (`2>/dev/full`) must
/// not cost the run its result or its exit status.
macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = grainpack::io::command_line::write_stderr(&format!("{}\n", format_args!($($arg)*)));
    }};
}

mod cli;
mod commands;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    reuse_freed_memory();
    handle_signals();
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
                    // Written as every other output: a full or closed stdout is exit 2.
                    use std::io::IsTerminal;
                    let text = if std::io::stdout().is_terminal() {
                        e.render().ansi().to_string()
                    } else {
                        e.render().to_string()
                    };
                    return match grainpack::io::command_line::write_stdout(text.as_bytes()) {
                        Ok(()) => ExitCode::SUCCESS,
                        Err(err) => {
                            say!("error: {}", one_line(&err.to_string()));
                            ExitCode::from(2)
                        }
                    };
                }
                ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                    use clap::CommandFactory;
                    let names: Vec<String> = cli::Cli::command()
                        .get_subcommands()
                        .map(|c| c.get_name().to_string())
                        .collect();
                    say!(
                        "error: no command given; choose one of {} (grainpack --help)",
                        names.join(", ")
                    );
                    return ExitCode::from(2);
                }
                _ => {}
            }
            // clap's message spans several lines (the missing flags, tips, usage): fold what comes
            // before the usage into one line, which names the flag.
            let rendered = e.render().to_string();
            let message: Vec<&str> = rendered
                .lines()
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect();
            say!("{}", one_line(&message.join(" ")));
            return ExitCode::from(2);
        }
    };
    match commands::run(cli.command) {
        Ok(code) => code,
        Err(e) => {
            // Our errors are one-level messages that already name their cause; `{:#}` would
            // repeat an I/O error's source.
            say!("error: {}", one_line(&e.to_string()));
            ExitCode::from(2)
        }
    }
}

/// A message on one line whatever it quotes: a newline or other control character in a path or
/// value is shown escaped (`\n`), as Rust's `{:?}` would.
fn one_line(message: &str) -> String {
    message
        .chars()
        .flat_map(|c| {
            if c.is_control() {
                c.escape_default().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect()
}

/// Large buffers from the heap, and freed memory kept there for the next phase: glibc maps
/// every buffer above 32 MiB afresh and unmaps it when freed, so each phase of a 10⁶-disk
/// `forces` run (the file, the neighbour search, the contacts, their forces) faulted in new
/// zeroed pages, 231,000 minor faults and 0.44 s of system time; with the heap, 120,000 and
/// 0.25–0.30 s, at a peak 40 MB higher (docs/performance.md). A short-lived process gives its
/// memory back when it exits. Elsewhere than glibc, nothing changes.
fn reuse_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets two allocator parameters; allocations made before it are
    // unaffected.
    unsafe {
        libc::mallopt(libc::M_MMAP_MAX, 0);
        libc::mallopt(libc::M_TRIM_THRESHOLD, libc::c_int::MAX);
    }
}

/// SIGINT, SIGTERM and SIGHUP, from the start of the run: blocked in every thread (the mask is
/// set before any thread exists and threads inherit it) and taken by one thread with `sigwait`,
/// which removes the temporary files and staging folders of unfinished writes
/// ([`grainpack::io::command_line::clean_up_pending`]) and exits 128 + the signal's number (130, 143, 129), as a
/// shell reports a signal. A signal the process inherited ignored (`nohup`, `trap '' HUP`) stays
/// ignored. Child processes (the scaling study's runs) start with an empty mask (std resets it)
/// and are passed the signal, and waited for, before the clean-up.
fn handle_signals() {
    // SAFETY: sigaction with a null new action only reads the disposition; the sigset calls
    // fill a local set; pthread_sigmask changes this thread's mask before any other exists.
    let set = unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
            let mut old: libc::sigaction = std::mem::zeroed();
            let ignored = libc::sigaction(signal, std::ptr::null(), &mut old) == 0
                && old.sa_sigaction == libc::SIG_IGN;
            if !ignored {
                libc::sigaddset(&mut set, signal);
            }
        }
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return;
        }
        set
    };
    std::thread::spawn(move || loop {
        let mut signal = 0;
        // SAFETY: sigwait reads the set and writes the signal taken into a local.
        if unsafe { libc::sigwait(&set, &mut signal) } == 0 {
            // The children first: their files are in folders the clean-up removes.
            commands::stop_children(signal);
            grainpack::io::command_line::clean_up_pending();
            std::process::exit(128 + signal);
        }
    });
}
