//! Hostile input: outputs and streams: no file lost through links, hard
//! links, planted temporary names or full disks; no panic on a closed stderr; signals handled by
//! the program from its start, not by the library.

use std::fs;
use std::io::{BufRead, BufReader};
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};

use tempfile::TempDir;

use crate::common::{fails_with, five_disk_packing, ok, stderr, words};

const BIN: &str = env!("CARGO_BIN_EXE_grainpack");

fn sample(count: &str, output: &str) -> Vec<String> {
    let line = format!("sample --grading A --seed 1 --count {count} -o {output}");
    words(&line).into_iter().map(String::from).collect()
}

fn run_with_stdout(dir: &Path, args: &[&str], stdout: fs::File) -> Output {
    Command::new(BIN)
        .current_dir(dir)
        .args(args)
        .stdout(stdout)
        .output()
        .unwrap()
}

/// A five-disk packing `in.json` in `dir`.
fn packing(dir: &Path) {
    five_disk_packing(dir, "in.json");
}

/// Entries of `dir` that are temporary files or staging folders.
fn debris(dir: &Path) -> Vec<String> {
    fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-") || n.contains(".old-"))
        .collect()
}

/// A PID that no process has: a child that has been waited for.
fn dead_pid() -> u32 {
    let mut child = Command::new("true").spawn().unwrap();
    let pid = child.id();
    child.wait().unwrap();
    pid
}

fn quick_scenario(extra: &str) -> String {
    format!(
        "name = \"q\"\ngradings = [\"A\"]\nseeds = {{ first = 1, count = 1 }}\nstrategies = [\"envelope\"]\nphysics_check = false\n{extra}\n[agreement]\nenabled = false\n[sweep]\nenabled = false\n[failures]\nenabled = false\n[boundary]\nenabled = false\n"
    )
}

fn is_root() -> bool {
    // SAFETY: geteuid only reads the process's credentials.
    unsafe { libc::geteuid() == 0 }
}

#[test]
fn a_symlinked_output_is_replaced_atomically_and_a_full_disk_leaves_its_target_whole() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    fs::write(d.join("real.json"), "old").unwrap();
    std::os::unix::fs::symlink("real.json", d.join("link.json")).unwrap();
    let before = fs::metadata(d.join("real.json")).unwrap().ino();
    let args = sample("3", "link.json");
    ok(d, &args.iter().map(String::as_str).collect::<Vec<_>>());
    // The link stays a link; the file it names is a new file renamed into place, not the old
    // one truncated and rewritten.
    assert!(fs::symlink_metadata(d.join("link.json"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(fs::read_to_string(d.join("real.json"))
        .unwrap()
        .contains("grainpack-draws/1"));
    assert_ne!(fs::metadata(d.join("real.json")).unwrap().ino(), before);
    assert!(debris(d).is_empty(), "{:?}", debris(d));
    // On a full disk (a 64 KiB tmpfs in a mount namespace of its own) the linked file is left
    // as it was, and no temporary file remains.
    if !is_root() {
        return;
    }
    let small = d.join("small");
    fs::create_dir(&small).unwrap();
    let script = format!(
        "mount -t tmpfs -o size=64k tmpfs small || exit 77; echo old > small/real.json; \
         ln -s small/real.json full.json; '{BIN}' sample --grading A --seed 1 --count 100000 \
         -o full.json 2>err.txt; echo $? > rc.txt; cat small/real.json > after.txt; \
         ls -a small > list.txt"
    );
    let status = Command::new("unshare")
        .current_dir(d)
        .args(["-m", "sh", "-c", &script])
        .status();
    if !status.is_ok_and(|s| s.code() != Some(77) && s.code().is_some()) {
        return; // no mount namespace here
    }
    assert_eq!(fs::read_to_string(d.join("rc.txt")).unwrap().trim(), "2");
    assert!(fs::read_to_string(d.join("err.txt"))
        .unwrap()
        .contains("No space left"));
    assert_eq!(fs::read_to_string(d.join("after.txt")).unwrap(), "old\n");
    let list = fs::read_to_string(d.join("list.txt")).unwrap();
    assert!(!list.contains(".tmp-"), "{list}");
}

#[test]
fn an_output_that_is_an_input_by_a_hard_link_a_link_to_one_or_standard_output_is_refused() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    packing(d);
    let original = fs::read(d.join("in.json")).unwrap();
    fs::hard_link(d.join("in.json"), d.join("hard.json")).unwrap();
    std::os::unix::fs::symlink("hard.json", d.join("soft.json")).unwrap();
    fails_with(
        d,
        &["contacts", "in.json", "-o", "hard.json"],
        "--output: hard.json is the input file in.json",
    );
    fails_with(
        d,
        &["contacts", "in.json", "-o", "soft.json"],
        "--output: soft.json is the input file in.json",
    );
    // Standard output appended to the input (`>>in.json`) or opened on it (`1<>in.json`).
    for append in [true, false] {
        let stdout = fs::OpenOptions::new()
            .read(!append)
            .write(true)
            .append(append)
            .open(d.join("in.json"))
            .unwrap();
        let out = run_with_stdout(d, &["contacts", "in.json"], stdout);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert!(
            stderr(&out).contains("standard output is the input file in.json"),
            "{}",
            stderr(&out)
        );
        let stdout = fs::OpenOptions::new()
            .append(true)
            .open(d.join("in.json"))
            .unwrap();
        let out = run_with_stdout(d, &["analyze", "in.json"], stdout);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    }
    assert_eq!(fs::read(d.join("in.json")).unwrap(), original);
    // Two outputs of one command that are one file: a link to a file not made yet.
    std::os::unix::fs::symlink("r.svg", d.join("l.svg")).unwrap();
    fails_with(
        d,
        &words("analyze in.json --rose r.svg --grading-plot l.svg"),
        "--grading-plot: l.svg is also the file of --rose",
    );
    assert!(!d.join("r.svg").exists());
}

#[test]
fn a_link_planted_at_the_temporary_name_does_not_redirect_the_write() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    fs::write(d.join("victim.json"), "victim").unwrap();
    // `exec` keeps the shell's PID, so the link sits at the very name the run will use.
    let script = format!(
        "ln -s victim.json .p.json.tmp-$$ && exec '{BIN}' sample --grading A --seed 1 --count 3 -o p.json"
    );
    let out = Command::new("sh")
        .current_dir(d)
        .args(["-c", &script])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(fs::read_to_string(d.join("victim.json")).unwrap(), "victim");
    let p = fs::symlink_metadata(d.join("p.json")).unwrap();
    assert!(
        p.file_type().is_file(),
        "p.json must be a file, not the planted link"
    );
    assert!(fs::read_to_string(d.join("p.json"))
        .unwrap()
        .contains("grainpack-draws/1"));
    assert!(debris(d).is_empty(), "{:?}", debris(d));
}

#[test]
fn the_scaling_study_refuses_a_grading_file_its_report_would_replace() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    fs::create_dir(d.join("out")).unwrap();
    let grading = r#"{"name": "g", "classes": [{"diameter": 20.0, "percent": 60.0}, {"diameter": 30.0, "percent": 40.0}]}"#;
    fs::write(d.join("out/report.json"), grading).unwrap();
    fs::write(
        d.join("s.toml"),
        "name = \"s\"\ntitle = \"s\"\noutput = \"out\"\n[scaling]\nseries = [{ label = \"e\", strategy = \"envelope\", grading = \"out/report.json\", width = 250.0, counts = [10] }]\n",
    )
    .unwrap();
    fails_with(
        d,
        &["compare", "s.toml"],
        "out/report.json is the input file",
    );
    assert_eq!(
        fs::read_to_string(d.join("out/report.json")).unwrap(),
        grading
    );
}

#[test]
fn the_outputs_of_one_command_are_written_all_or_none() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    packing(d);
    fs::write(d.join("real.svg"), "old").unwrap();
    std::os::unix::fs::symlink("real.svg", d.join("rose.svg")).unwrap();
    // Standard output, written last, fails: the SVGs already renamed into place are put back.
    let full = fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = run_with_stdout(
        d,
        &words("analyze in.json --rose rose.svg --grading-plot plot.svg"),
        full,
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(fs::read_to_string(d.join("real.svg")).unwrap(), "old");
    assert!(!d.join("plot.svg").exists());
    assert!(debris(d).is_empty(), "{:?}", debris(d));
    // A command that prints its verdict beside its file: the file is put back as well.
    for line in [
        "forces in.json -o f.json",
        "check --physics in.json -o f.json",
    ] {
        fs::write(d.join("f.json"), "old").unwrap();
        let full = fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = run_with_stdout(d, &words(line), full);
        assert_eq!(out.status.code(), Some(2), "{line}: {}", stderr(&out));
        assert_eq!(
            fs::read_to_string(d.join("f.json")).unwrap(),
            "old",
            "{line}"
        );
        assert!(debris(d).is_empty(), "{line}: {:?}", debris(d));
    }
    // A target that cannot be written is refused before any work, the others untouched.
    fs::create_dir(d.join("folder.svg")).unwrap();
    fails_with(
        d,
        &words("analyze in.json --rose rose.svg --grading-plot folder.svg"),
        "--grading-plot: folder.svg: is a folder",
    );
    assert_eq!(fs::read_to_string(d.join("real.svg")).unwrap(), "old");
    // Both written when everything can be.
    ok(
        d,
        &words("analyze in.json --rose rose.svg --grading-plot plot.svg"),
    );
    assert!(fs::read_to_string(d.join("real.svg"))
        .unwrap()
        .contains("<svg"));
    assert!(fs::read_to_string(d.join("plot.svg"))
        .unwrap()
        .contains("<svg"));
}

#[test]
fn a_full_standard_error_neither_panics_nor_costs_the_result() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    packing(d);
    let run = |args: &[&str]| {
        Command::new(BIN)
            .current_dir(d)
            .args(args)
            .stdout(Stdio::null())
            .stderr(
                fs::OpenOptions::new()
                    .write(true)
                    .open("/dev/full")
                    .unwrap(),
            )
            .status()
            .unwrap()
    };
    assert_eq!(run(&["check", "nope.json"]).code(), Some(2));
    // `forces` prints its verdict on stderr when its data go to stdout.
    let verdict = crate::common::grainpack(d, &["forces", "in.json"])
        .status
        .code();
    assert!(matches!(verdict, Some(0 | 1)));
    assert_eq!(run(&["forces", "in.json"]).code(), verdict);
    // The replay prints its summary line on stderr, then writes its report.
    let status = run(&words(
        "pack --replay in.json --method envelope -o replay.json",
    ));
    assert_eq!(status.code(), Some(0));
    assert!(fs::read_to_string(d.join("replay.json"))
        .unwrap()
        .contains("grainpack-replay"));
}

#[test]
fn a_command_run_in_a_removed_current_folder_is_refused_before_its_work() {
    let dir = TempDir::new().unwrap();
    for line in [
        "pack --grading A --seed 1 -o out.json",
        "sample --grading A --seed 1 --count 10 -o out.json",
    ] {
        // The shell's current folder is removed under it before grainpack starts.
        let out = Command::new("sh")
            .current_dir(dir.path())
            .args([
                "-c",
                &format!("mkdir gone && cd gone && rmdir ../gone && exec \"$0\" {line}"),
                BIN,
            ])
            .output()
            .unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{line}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{line}: {err}");
        assert!(
            err.contains("--output: out.json: the current folder has been removed"),
            "{line}: {err}"
        );
    }
}

#[test]
fn leading_whitespace_before_the_format_tag_is_skipped_not_kept() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    packing(d);
    let mut text = vec![b' '; 32 << 20];
    text.extend(fs::read(d.join("in.json")).unwrap());
    fs::write(d.join("ws.json"), &text).unwrap();
    // 32 MiB of spaces read within a 20 MiB data segment: skipped, not recorded.
    let status = Command::new("sh")
        .current_dir(d)
        .args([
            "-c",
            &format!("ulimit -d 20000 && exec '{BIN}' check ws.json"),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    // A stream cannot be read twice: its tag must come within the documented bound.
    let out = Command::new("sh")
        .current_dir(d)
        .args(["-c", &format!("cat ws.json | '{BIN}' check /dev/stdin")])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("format: not within the first 16 MiB of the stream"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_scenario_is_read_once_so_a_stream_works_and_dev_zero_stops_at_the_cap() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    // `compare <(cat s.toml)` and `compare /dev/stdin`: one read, the report in the current
    // folder.
    let out = Command::new(BIN)
        .current_dir(d)
        .args(["compare", "/dev/stdin"])
        .stdin({
            fs::write(d.join("s.toml"), quick_scenario("")).unwrap();
            Stdio::piped()
        })
        .stderr(Stdio::piped())
        .spawn()
        .and_then(|mut child| {
            use std::io::Write;
            child
                .stdin
                .take()
                .unwrap()
                .write_all(quick_scenario("").as_bytes())?;
            child.wait_with_output()
        })
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(d.join("q/report.md").is_file());
    fails_with(
        d,
        &["compare", "/dev/zero"],
        "/dev/zero: is larger than 16 MiB",
    );
    // Endless zeros through a FIFO: the run stops reading at the 16 MiB cap (the bytes it takes
    // are what it holds). Offered 64 MiB, it must refuse the stream well before their end.
    let fifo = d.join("zeros");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let mut child = Command::new(BIN)
        .current_dir(d)
        .args(["compare", "zeros"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut written = 0usize;
    {
        use std::io::Write;
        let mut pipe = fs::OpenOptions::new().write(true).open(&fifo).unwrap();
        let chunk = vec![0u8; 1 << 20];
        while written < 64 << 20 {
            match pipe.write(&chunk) {
                Ok(n) => written += n,
                Err(_) => break, // EPIPE: the reader has gone
            }
        }
    }
    if written >= 64 << 20 {
        let _ = child.kill();
    }
    let out = child.wait_with_output().unwrap();
    assert!(written < 32 << 20, "read {written} bytes of zeros");
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("zeros: is larger than 16 MiB"));
}

/// Starts `args` in `dir` with stderr piped (and `TMPDIR` set to `tmp`, if given); returns once a
/// stderr line contains `line`.
fn spawn_until(
    dir: &Path,
    args: &[&str],
    line: &str,
    ignore_hup: bool,
    tmp: Option<&Path>,
) -> Child {
    let mut command = Command::new(BIN);
    if let Some(tmp) = tmp {
        command.env("TMPDIR", tmp);
    }
    command
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    // The child starts from the default dispositions whatever this test runs under (nohup, or a
    // shell's background job, ignores HUP or INT in every process it starts), then ignores HUP
    // as nohup does when asked.
    // SAFETY: signal() in the child before exec.
    unsafe {
        command.pre_exec(move || {
            for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
                libc::signal(signal, libc::SIG_DFL);
            }
            if ignore_hup {
                libc::signal(libc::SIGHUP, libc::SIG_IGN);
            }
            Ok(())
        });
    }
    let mut child = command.spawn().unwrap();
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut text = String::new();
    loop {
        text.clear();
        assert!(
            err.read_line(&mut text).unwrap() > 0,
            "ended before '{line}'"
        );
        if text.contains(line) {
            break;
        }
    }
    // Keep reading so the child never blocks on a full pipe.
    std::thread::spawn(move || std::io::copy(&mut err, &mut std::io::sink()));
    child
}

fn signal(child: &Child, signal: i32) {
    // SAFETY: a plain kill(2) of our own child.
    assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
}

/// A comparison that runs for many minutes: it is always interrupted long before its end.
fn long_scenario(dir: &Path) {
    fs::write(
        dir.join("long.toml"),
        quick_scenario("")
            .replace("count = 1", "count = 1000")
            .replace("\"envelope\"", "\"rapier-fixed\""),
    )
    .unwrap();
}

#[test]
fn a_signal_during_the_computation_exits_128_plus_its_number_and_an_ignored_one_stays_ignored() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    long_scenario(d);
    for (sig, code) in [
        (libc::SIGINT, 130),
        (libc::SIGTERM, 143),
        (libc::SIGHUP, 129),
    ] {
        let mut child = spawn_until(d, &["compare", "long.toml"], "started", false, None);
        signal(&child, sig);
        assert_eq!(child.wait().unwrap().code(), Some(code), "signal {sig}");
    }
    // Under nohup a HUP is ignored; a TERM after it still ends the run (143, not 129).
    let mut child = spawn_until(d, &["compare", "long.toml"], "started", true, None);
    signal(&child, libc::SIGHUP);
    signal(&child, libc::SIGTERM);
    assert_eq!(child.wait().unwrap().code(), Some(143));
    assert!(!d.join("q").exists());
    assert!(debris(d).is_empty(), "{:?}", debris(d));
}

/// The processes whose parent is `parent` (from /proc/*/stat).
fn children_of(parent: u32) -> Vec<u32> {
    fs::read_dir("/proc")
        .unwrap()
        .flatten()
        .filter_map(|e| {
            let pid: u32 = e.file_name().to_str()?.parse().ok()?;
            let stat = fs::read_to_string(e.path().join("stat")).ok()?;
            // pid (comm) state ppid …: comm may hold spaces, so read after its ')'.
            let ppid: u32 = stat
                .rsplit_once(')')?
                .1
                .split_whitespace()
                .nth(1)?
                .parse()
                .ok()?;
            (ppid == parent).then_some(pid)
        })
        .collect()
}

#[test]
fn a_signal_to_the_scaling_study_stops_its_child_and_removes_its_own_scratch_folder_alone() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let tmp = d.join("tmp");
    // A folder of the user's under the old, predictable naming: never entered, never removed.
    fs::create_dir_all(tmp.join("grainpack-scaling-mine")).unwrap();
    fs::write(tmp.join("grainpack-scaling-mine/keep.txt"), "mine").unwrap();
    // A process run that takes minutes: always interrupted during its `pack`.
    fs::write(
        d.join("s.toml"),
        "name = \"s\"\ntitle = \"s\"\n[scaling]\nseries = [{ label = \"r\", strategy = \"rapier-fixed\", grading = \"A\", width = 250.0, counts = [100000], process = true }]\n",
    )
    .unwrap();
    for (sig, code) in [
        (libc::SIGTERM, 143),
        (libc::SIGINT, 130),
        (libc::SIGHUP, 129),
    ] {
        let mut study = spawn_until(
            d,
            &["compare", "s.toml"],
            "(process): started",
            false,
            Some(&tmp),
        );
        let start = std::time::Instant::now();
        let pack = loop {
            if let [pid] = children_of(study.id())[..] {
                break pid;
            }
            assert!(start.elapsed().as_secs() < 60, "no pack child");
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        let scratch: Vec<_> = fs::read_dir(&tmp)
            .unwrap()
            .flatten()
            .filter(|e| e.file_name() != "grainpack-scaling-mine")
            .collect();
        assert_eq!(scratch.len(), 1, "one scratch folder");
        let name = scratch[0].file_name().to_string_lossy().into_owned();
        // Made by mkdtemp: a name no other process can foresee, entered by its owner alone.
        assert!(
            !name.contains(&study.id().to_string()),
            "{name}: a predictable name"
        );
        assert_eq!(
            scratch[0].metadata().unwrap().permissions().mode() & 0o777,
            0o700,
            "{name}"
        );
        signal(&study, sig);
        assert_eq!(study.wait().unwrap().code(), Some(code), "signal {sig}");
        assert!(
            !Path::new(&format!("/proc/{pack}")).exists(),
            "signal {sig}: the pack child still runs"
        );
        let left: Vec<_> = fs::read_dir(&tmp)
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(left, ["grainpack-scaling-mine"], "signal {sig}");
        assert_eq!(
            fs::read_to_string(tmp.join("grainpack-scaling-mine/keep.txt")).unwrap(),
            "mine"
        );
    }
}

#[test]
fn a_hup_ignored_by_nohup_does_not_cost_the_output_during_its_write() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let mut command = Command::new(BIN);
    command
        .current_dir(d)
        .args(sample("2000000", "big.json"))
        .stderr(Stdio::null());
    // SAFETY: signal() in the child before exec, as nohup does.
    unsafe {
        command.pre_exec(|| {
            libc::signal(libc::SIGHUP, libc::SIG_IGN);
            Ok(())
        });
    }
    let mut child = command.spawn().unwrap();
    let tmp = d.join(format!(".big.json.tmp-{}", child.id()));
    while child.try_wait().unwrap().is_none() && !tmp.exists() {
        std::thread::yield_now();
    }
    if child.try_wait().unwrap().is_none() {
        signal(&child, libc::SIGHUP);
    }
    assert!(child.wait().unwrap().success());
    let text = fs::read_to_string(d.join("big.json")).unwrap();
    assert!(text.trim_end().ends_with('}'));
    assert!(debris(d).is_empty(), "{:?}", debris(d));
}

#[test]
fn writing_an_output_through_the_library_leaves_the_hosts_signals_alone() {
    let dir = TempDir::new().unwrap();
    let disposition = |signal| {
        // SAFETY: sigaction with a null new action only reads the disposition.
        unsafe {
            let mut old: libc::sigaction = std::mem::zeroed();
            assert_eq!(libc::sigaction(signal, std::ptr::null(), &mut old), 0);
            old.sa_sigaction
        }
    };
    // As the host had them, which under nohup or in a background job is not the default.
    let signals = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];
    let before = signals.map(disposition);
    let output = grainpack::io::command_line::Output::File(dir.path().join("x.txt"));
    grainpack::io::command_line::write_output(&output, b"x").unwrap();
    grainpack::io::write_folder(&dir.path().join("f"), &[("a".into(), "b".into())]).unwrap();
    assert_eq!(signals.map(disposition), before);
}

#[test]
fn temporary_files_and_staging_folders_of_dead_processes_are_removed_by_the_next_run() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let dead = dead_pid();
    let live = std::process::id();
    fs::write(d.join(format!(".d.json.tmp-{dead}")), "debris").unwrap();
    fs::write(d.join(format!(".d.json.tmp-{live}")), "a live process's").unwrap();
    fs::create_dir(d.join(format!(".q.tmp-{dead}"))).unwrap();
    fs::write(d.join(format!(".q.tmp-{dead}/report.md")), "debris").unwrap();
    let args = sample("3", "d.json");
    ok(d, &args.iter().map(String::as_str).collect::<Vec<_>>());
    fs::write(d.join("s.toml"), quick_scenario("")).unwrap();
    ok(d, &["compare", "s.toml"]);
    assert_eq!(debris(d), vec![format!(".d.json.tmp-{live}")]);
}

#[test]
fn a_read_only_report_folder_is_replaced_without_leaving_its_staging_copy() {
    // As a user without root's override of permissions (nobody), when the tests run as root.
    let dir = TempDir::new().unwrap();
    let d = dir.path().join("home");
    fs::create_dir(&d).unwrap();
    fs::write(d.join("s.toml"), quick_scenario("")).unwrap();
    // A copy of the binary nobody can run: the build's own folder may be closed to others (a
    // checkout under a 0700 folder).
    let bin = dir.path().join("grainpack");
    fs::copy(BIN, &bin).unwrap();
    let as_user = |args: &[&str]| {
        let mut command = Command::new(&bin);
        command.current_dir(&d).args(args);
        if is_root() {
            command.uid(65534).gid(65534);
        }
        command.output().unwrap()
    };
    if is_root() {
        std::os::unix::fs::chown(dir.path(), Some(65534), Some(65534)).unwrap();
        std::os::unix::fs::chown(&d, Some(65534), Some(65534)).unwrap();
        std::os::unix::fs::chown(d.join("s.toml"), Some(65534), Some(65534)).unwrap();
    }
    let out = as_user(&["compare", "s.toml"]);
    assert!(out.status.success(), "{}", stderr(&out));
    fs::set_permissions(d.join("q"), fs::Permissions::from_mode(0o555)).unwrap();
    let out = as_user(&["compare", "s.toml"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(debris(&d).is_empty(), "{:?}", debris(&d));
    assert_eq!(
        fs::metadata(d.join("q")).unwrap().permissions().mode() & 0o777,
        0o555
    );
    fs::set_permissions(d.join("q"), fs::Permissions::from_mode(0o755)).unwrap();
}

#[test]
fn an_output_name_of_255_bytes_is_written_and_a_longer_one_is_refused_before_any_work() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let longest = format!("{}.json", "a".repeat(250));
    let args = sample("3", &longest);
    ok(d, &args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(d.join(&longest).is_file());
    let too_long = format!("{}.json", "a".repeat(251));
    let args = sample("3", &too_long);
    fails_with(
        d,
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
        "the file name is 256 bytes, more than the 255",
    );
    // A report folder of 250 bytes is written; one of 256 is refused before the run starts.
    fs::write(d.join("s.toml"), quick_scenario("")).unwrap();
    let report = "r".repeat(250);
    ok(d, &["compare", "s.toml", "-o", &report]);
    assert!(d.join(&report).join("report.md").is_file());
    let err = fails_with(
        d,
        &["compare", "s.toml", "-o", &"r".repeat(256)],
        "--output: ",
    );
    assert!(err.contains("256 bytes"), "{err}");
    assert!(debris(d).is_empty(), "{:?}", debris(d));
}

#[test]
fn help_and_version_into_a_full_or_closed_standard_output_exit_2() {
    for flag in ["--help", "--version"] {
        let full = fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = run_with_stdout(Path::new("."), &[flag], full);
        assert_eq!(out.status.code(), Some(2), "{flag}: {}", stderr(&out));
        let out = Command::new("sh")
            .arg("-c")
            .arg(format!("exec '{BIN}' {flag} >&-"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{flag}: {}", stderr(&out));
        let shown = String::from_utf8(ok(Path::new("."), &[flag]).stdout).unwrap();
        assert!(shown.contains("grainpack"), "{flag}: {shown}");
    }
}
