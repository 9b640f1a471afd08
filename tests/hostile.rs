//! Hostile input and faults: no panic, no memory blow-up, no input or device destroyed.
//! One test per class of defect; each names what it guards.

use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};

use tempfile::TempDir;

use crate::common::{fails_with, five_disk_packing, grainpack, ok, stderr, stdout, words};

/// A small envelope packing `a.json` in `dir`, returned as JSON for editing.
fn packing_json(dir: &Path) -> serde_json::Value {
    five_disk_packing(dir, "a.json");
    serde_json::from_str(&fs::read_to_string(dir.join("a.json")).unwrap()).unwrap()
}

fn write_json(dir: &Path, name: &str, value: &serde_json::Value) {
    fs::write(dir.join(name), value.to_string()).unwrap();
}

fn is_root() -> bool {
    // The tests run as the owner of their temp dir; root owns /root.
    fs::metadata("/root").is_ok_and(|m| {
        use std::os::unix::fs::MetadataExt;
        m.uid() == 0
    }) && fs::read_dir("/root").is_ok()
}

#[test]
fn an_output_that_is_a_fifo_or_a_device_is_written_in_place_and_a_symlink_stays_a_link() {
    use std::os::unix::fs::FileTypeExt;
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    // A FIFO with a reader: the draws arrive through it and it stays a FIFO.
    let fifo = d.join("pipe");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || fs::read_to_string(fifo).unwrap())
    };
    ok(d, &words("sample --grading A --seed 1 --count 3 -o pipe"));
    let got = reader.join().unwrap();
    assert!(got.contains("grainpack-draws/1"), "{got}");
    assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    // A symlink stays a link; the file it names gets the content (replaced atomically, see
    // hostile_io).
    fs::write(d.join("real.json"), "old").unwrap();
    std::os::unix::fs::symlink("real.json", d.join("link.json")).unwrap();
    ok(
        d,
        &words("sample --grading A --seed 1 --count 3 -o link.json"),
    );
    assert!(fs::symlink_metadata(d.join("link.json"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(fs::read_to_string(d.join("real.json"))
        .unwrap()
        .contains("grainpack-draws/1"));
    // `-o /dev/stdout` (a link to /proc/self/fd/1) goes to standard output; the link stays.
    let out = ok(
        d,
        &words("sample --grading A --seed 1 --count 3 -o /dev/stdout"),
    );
    assert!(stdout(&out).contains("grainpack-draws/1"));
    assert!(fs::symlink_metadata("/dev/stdout")
        .unwrap()
        .file_type()
        .is_symlink());
    // A null device of our own (root can make one): written, still a character device.
    let null = d.join("null");
    let made = is_root()
        && Command::new("mknod")
            .arg(&null)
            .args(["c", "1", "3"])
            .status()
            .is_ok_and(|s| s.success());
    if made {
        ok(d, &words("sample --grading A --seed 1 --count 3 -o null"));
        assert!(fs::symlink_metadata(&null)
            .unwrap()
            .file_type()
            .is_char_device());
        // With the fix proven on our own node, the real one too.
        ok(
            d,
            &words("sample --grading A --seed 1 --count 3 -o /dev/null"),
        );
        assert!(fs::symlink_metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device());
    }
}

/// The scenario of a quick envelope-only comparison, with the given extra lines.
fn quick_scenario(extra: &str) -> String {
    format!(
        "name = \"q\"\ngradings = [\"A\"]\nseeds = {{ first = 1, count = 1 }}\nstrategies = [\"envelope\"]\nphysics_check = false\n{extra}\n[agreement]\nenabled = false\n[sweep]\nenabled = false\n[failures]\nenabled = false\n[boundary]\nenabled = false\n"
    )
}

#[test]
fn compare_refuses_a_report_file_that_is_its_scenario_or_a_grading_before_any_work() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    // A grading file named report.json in the report folder.
    let grading = r#"{"name": "g", "classes": [{"diameter": 20.0, "percent": 60.0}, {"diameter": 30.0, "percent": 40.0}]}"#;
    fs::write(d.join("report.json"), grading).unwrap();
    let scenario = quick_scenario("output = \".\"").replace("[\"A\"]", "[\"report.json\"]");
    fs::write(d.join("s.toml"), &scenario).unwrap();
    fails_with(d, &["compare", "s.toml"], "report.json is the input file");
    assert_eq!(fs::read_to_string(d.join("report.json")).unwrap(), grading);
    // A scenario file named report.md.
    fs::write(d.join("report.md"), quick_scenario("output = \".\"")).unwrap();
    fails_with(d, &["compare", "report.md"], "report.md is the input file");
    assert!(fs::read_to_string(d.join("report.md"))
        .unwrap()
        .starts_with("name = \"q\""));
}

#[test]
fn a_report_is_swapped_in_whole_and_a_failed_write_leaves_the_old_one_whole() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    fs::write(d.join("s.toml"), quick_scenario("")).unwrap();
    ok(d, &["compare", "s.toml"]);
    let report = d.join("q");
    fs::write(report.join("notes.txt"), "mine").unwrap();
    // The report without its wall-clock section, the same on every run.
    let deterministic = |text: String| text.split("## Timings").next().unwrap().to_string();
    let old_md = deterministic(fs::read_to_string(report.join("report.md")).unwrap());
    // The next run swaps in a whole new folder and keeps the file it does not write.
    fs::write(report.join("report.md"), "stale").unwrap();
    ok(d, &["compare", "s.toml"]);
    assert_eq!(
        deterministic(fs::read_to_string(report.join("report.md")).unwrap()),
        old_md
    );
    assert_eq!(
        fs::read_to_string(report.join("notes.txt")).unwrap(),
        "mine"
    );
    let leftovers: Vec<_> = fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // A write that fails half-way (a file name the staging folder cannot hold) leaves the old
    // report exactly as it was and no staging folder.
    let before = fs::read_to_string(report.join("report.md")).unwrap();
    let files = vec![
        ("report.md".to_string(), "new".to_string()),
        ("no/such/folder.svg".to_string(), "x".to_string()),
    ];
    assert!(grainpack::io::write_folder(&report, &files).is_err());
    assert_eq!(
        fs::read_to_string(report.join("report.md")).unwrap(),
        before
    );
    assert_eq!(fs::read_dir(d).unwrap().count(), 2, "only s.toml and q/");
    // A folder holding folders is refused before any work.
    fs::create_dir(report.join("sub")).unwrap();
    fails_with(d, &["compare", "s.toml"], "holds the folder sub");
}

#[test]
fn sigterm_during_a_large_write_removes_the_temporary_file() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let mut child = Command::new(env!("CARGO_BIN_EXE_grainpack"))
        .current_dir(d)
        .args(words("sample --grading A --seed 1 --count 2000000"))
        .args(["-o", "big.json"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let tmp = d.join(format!(".big.json.tmp-{}", child.id()));
    // Wait (no time limit asserted) until the write has begun, or the run has ended.
    let mut seen = false;
    while child.try_wait().unwrap().is_none() {
        if tmp.exists() {
            seen = true;
            break;
        }
        std::thread::yield_now();
    }
    if seen {
        // SAFETY: a plain kill(2) of our own child.
        unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    }
    let status = child.wait().unwrap();
    assert!(!tmp.exists(), "the temporary file is left behind");
    if seen && !status.success() {
        assert_eq!(status.code(), Some(128 + libc::SIGTERM));
        assert!(!d.join("big.json").exists());
    }
}

#[test]
fn a_closed_or_full_standard_output_is_exit_2_not_success() {
    let bin = env!("CARGO_BIN_EXE_grainpack");
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "exec '{bin}' sample --grading A --seed 1 --count 3 >&-"
        ))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("standard output is closed"));
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "exec '{bin}' sample --grading A --seed 1 --count 3 > /dev/full"
        ))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    // `> /dev/null` is an ordinary output.
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "exec '{bin}' sample --grading A --seed 1 --count 3 > /dev/null"
        ))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn coordinates_and_radii_beyond_a_kilometre_are_refused_on_read_by_every_command() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let base = packing_json(d);
    for (field, value) in [("x", 1e308), ("x", 1e10), ("y", -1e20), ("r", 1e38)] {
        let mut p = base.clone();
        p["particles"][0][field] = serde_json::json!(value);
        write_json(d, "far.json", &p);
        for args in [
            vec!["check", "far.json"],
            vec!["check", "--physics", "far.json"],
            vec!["render", "far.json", "-o", "far.svg"],
            vec!["contacts", "far.json"],
            vec!["analyze", "far.json"],
            vec!["pack", "--replay", "far.json", "--method", "rapier"],
        ] {
            fails_with(d, &args, &format!("far.json: particles[0].{field}"));
        }
    }
    assert!(!d.join("far.svg").exists());
}

#[test]
fn a_contact_tolerance_beyond_a_diameter_or_a_pile_of_overlaps_is_refused_not_an_abort() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let base = packing_json(d);
    fails_with(
        d,
        &["contacts", "a.json", "--tolerance", "1e6"],
        "--tolerance: 1000000 mm is more than the largest diameter",
    );
    fails_with(
        d,
        &["analyze", "a.json", "--contact-tolerance", "1e6"],
        "--contact-tolerance: 1000000 mm is more than the largest diameter",
    );
    // 200 disks on one spot: 19,900 pairs, more than 32 per disk.
    let mut p = base.clone();
    let one = p["particles"][0].clone();
    p["particles"] = serde_json::Value::Array(
        (0..200)
            .map(|i| {
                let mut q = one.clone();
                q["draw"] = serde_json::json!(i);
                q
            })
            .collect(),
    );
    p["discarded"] = serde_json::json!([]);
    write_json(d, "heap.json", &p);
    fails_with(
        d,
        &["contacts", "heap.json"],
        "more than 32 contacts per disk",
    );
}

#[test]
fn input_files_are_read_up_to_a_documented_size_and_dev_zero_fails_at_once() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    fails_with(d, &["check", "/dev/zero"], "/dev/zero: is not a JSON file");
    // Sparse files: their size is refused before a byte is read.
    let big = fs::File::create(d.join("big.json")).unwrap();
    big.set_len(grainpack::io::MAX_DATA_FILE_BYTES + 1).unwrap();
    fails_with(
        d,
        &["check", "big.json"],
        "big.json: is larger than 8192 MiB",
    );
    let grading = fs::File::create(d.join("g.json")).unwrap();
    grading
        .set_len(grainpack::io::MAX_SMALL_FILE_BYTES + 1)
        .unwrap();
    fails_with(
        d,
        &words("sample --grading g.json --seed 1 --count 1"),
        "g.json: is larger than 16 MiB",
    );
}

/// Runs `args` in `dir` with its data segment (heap and anonymous maps, RLIMIT_DATA) limited to
/// `kib`, and returns the exit code: an allocation beyond the limit aborts the run.
fn code_within_memory(dir: &Path, kib: u64, args: &str) -> Option<i32> {
    let bin = env!("CARGO_BIN_EXE_grainpack");
    Command::new("sh")
        .current_dir(dir)
        .arg("-c")
        .arg(format!("ulimit -d {kib} && exec '{bin}' {args}"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap()
        .code()
}

#[test]
fn a_large_file_is_read_and_written_in_a_fraction_of_its_size_and_a_wrong_kind_is_named_from_its_tag(
) {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    ok(
        d,
        &words("sample --grading A --seed 1 --count 200000 -o d.json"),
    );
    fails_with(
        d,
        &["check", "d.json"],
        "d.json: is a grainpack-draws/1 file, not a grainpack-packing/1 file",
    );
    // A JSON tree of the file took about 11 times its size (162 MB for this 14 MB file);
    // typed parsing keeps the draws alone (16 bytes each, a fifth of the text): both runs fit
    // in less memory than the file's size.
    let file_kib = fs::metadata(d.join("d.json")).unwrap().len() / 1024;
    assert_eq!(code_within_memory(d, file_kib, "check d.json"), Some(2));
    // Written as streamed, the same file needs less memory than its size too.
    assert_eq!(
        code_within_memory(
            d,
            file_kib,
            "sample --grading A --seed 1 --count 200000 -o again.json"
        ),
        Some(0)
    );
    assert_eq!(
        fs::read(d.join("again.json")).unwrap(),
        fs::read(d.join("d.json")).unwrap()
    );
    assert_eq!(
        code_within_memory(d, file_kib, "pack --draws d.json --max-particles 1"),
        Some(0)
    );
    // A hand-made file with its tag last reads the same as one with it first.
    let mut p = packing_json(d);
    let tag = p.as_object_mut().unwrap().remove("format").unwrap();
    let mut text = p.to_string();
    text.pop();
    text.push_str(&format!(",\"format\":{tag}}}"));
    fs::write(d.join("late.json"), text).unwrap();
    let a = grainpack::io::read_packing(&d.join("a.json")).unwrap();
    let late = grainpack::io::read_packing(&d.join("late.json")).unwrap();
    assert_eq!(a, late);
    // Truncated: not JSON, with the position.
    let full = fs::read_to_string(d.join("a.json")).unwrap();
    fs::write(d.join("cut.json"), &full[..full.len() / 2]).unwrap();
    fails_with(
        d,
        &["check", "cut.json"],
        "cut.json: is not a JSON file (EOF",
    );
}

#[test]
fn scenario_sweep_values_meet_the_flags_limits_and_errors_name_the_file_and_field() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let scenario = |sweep: &str| {
        quick_scenario("").replace(
            "[sweep]\nenabled = false\n",
            &format!("[sweep]\nseeds = {{ first = 1, count = 1 }}\n{sweep}\n"),
        )
    };
    fs::write(d.join("dx.toml"), scenario("dx = [1e-9]")).unwrap();
    let err = fails_with(d, &["compare", "dx.toml"], "dx.toml: sweep.dx[0]");
    assert!(err.contains("grid points"), "{err}");
    fs::write(
        d.join("dt.toml"),
        scenario("rapier = [{ steps_per_second = 1e-3, contact_hz = 120.0 }]"),
    )
    .unwrap();
    fails_with(d, &["compare", "dt.toml"], "dt.toml: sweep.rapier[0]");
}

#[test]
fn check_physics_time_limit_has_an_upper_bound() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    packing_json(d);
    fails_with(
        d,
        &words("check --physics a.json --time-limit 1e9"),
        "--time-limit: must be a positive number of s up to 60, got 1e9",
    );
}

#[test]
fn a_pack_run_shows_its_progress_on_a_terminal() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let bin = env!("CARGO_BIN_EXE_grainpack");
    // `script` gives the run a terminal; where it is missing there is nothing to test with.
    let Ok(out) = Command::new("script")
        .current_dir(d)
        .args(["-qec"])
        .arg(format!(
            "'{bin}' pack --grading A --seed 1 --max-particles 20 -o p.json"
        ))
        .arg("/dev/null")
        .output()
    else {
        return;
    };
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("packing"), "{:?}", stdout(&out));
    // It counts disks, all 20 of them.
    assert!(stdout(&out).contains("20 disks"), "{:?}", stdout(&out));
    assert!(!stdout(&out).contains("tasks"), "{:?}", stdout(&out));
}

#[test]
fn every_error_is_one_line_even_for_a_path_with_a_newline_and_a_bare_command() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let err = fails_with(d, &["check", "a\nb.json"], "a\\nb.json");
    assert!(err.starts_with("error: "), "{err}");
    let err = fails_with(d, &[], "error: no command given");
    assert!(err.contains("pack"), "{err}");
}

#[test]
fn a_contact_of_a_particle_with_itself_is_named_as_such() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let mut p = packing_json(d);
    p["contacts"] = serde_json::json!([{"a": 0, "b": 0, "normal": [0.0, 1.0], "gap": 0.0}]);
    write_json(d, "self.json", &p);
    fails_with(
        d,
        &["check", "self.json"],
        "self.json: contacts[0]: is a contact of particle 0 with itself",
    );
}

#[test]
fn a_contact_listed_twice_in_either_order_is_refused_naming_both_entries() {
    // A hand-edited file with its 58 particle contacts listed twice read as 116 (coordination
    // 5.95 for 2.97).
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    ok(d, &words("pack --grading A --seed 1 -o p.json"));
    ok(d, &words("contacts p.json -o c.json"));
    let p: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.join("c.json")).unwrap()).unwrap();
    let contacts = p["contacts"].as_array().unwrap().clone();
    let n = contacts.len();
    let pair = contacts.iter().position(|c| c["b"].is_u64()).unwrap();
    let wall = contacts.iter().position(|c| c["b"].is_string()).unwrap();
    // The same pair the other way round (b–a, the normal flipped), and the same wall contact.
    let c = &contacts[pair];
    let flipped = serde_json::json!({
        "a": c["b"], "b": c["a"], "gap": c["gap"],
        "normal": [-c["normal"][0].as_f64().unwrap(), -c["normal"][1].as_f64().unwrap()],
    });
    for (name, extra, first) in [
        ("flipped.json", flipped, pair),
        ("wall.json", contacts[wall].clone(), wall),
        ("same.json", contacts[pair].clone(), pair),
    ] {
        let mut twice = p.clone();
        twice["contacts"].as_array_mut().unwrap().push(extra);
        write_json(d, name, &twice);
        for command in ["analyze", "check", "forces"] {
            fails_with(
                d,
                &[command, name],
                &format!("{name}: contacts[{n}]: duplicates contacts[{first}]"),
            );
        }
    }
    // The whole list twice: the first repeat is named.
    let mut doubled = p.clone();
    doubled["contacts"] = serde_json::Value::Array([contacts.clone(), contacts].concat());
    write_json(d, "doubled.json", &doubled);
    fails_with(
        d,
        &["analyze", "doubled.json"],
        &format!("doubled.json: contacts[{n}]: duplicates contacts[0]"),
    );
}

#[test]
fn a_files_contacts_between_particles_are_bounded_as_the_detector_bounds_them() {
    // Distinct pairs, but more than the detector's 32 a disk: a list growing as N².
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let mut p = packing_json(d);
    let disk = p["particles"][0].clone();
    let n = 70;
    p["particles"] = (0..n)
        .map(|i| {
            let mut q = disk.clone();
            q["x"] = serde_json::json!(1.0 + 0.001 * i as f64);
            q["draw"] = serde_json::json!(i);
            q
        })
        .collect();
    p["discarded"] = serde_json::json!([]);
    let pairs: Vec<_> = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .map(|(a, b)| serde_json::json!({"a": a, "b": b, "normal": [1.0, 0.0], "gap": -1.0}))
        .collect();
    assert_eq!(pairs.len(), 2415);
    p["contacts"] = serde_json::Value::Array(pairs);
    write_json(d, "heap.json", &p);
    fails_with(
        d,
        &["analyze", "heap.json"],
        "heap.json: contacts: 2415 contacts between particles, more than 32 per particle (70 particles)",
    );
}

#[test]
fn a_negative_contact_tolerance_in_a_packing_file_is_refused() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let mut p = packing_json(d);
    p["contact_tolerance"] = serde_json::json!(-1.0);
    write_json(d, "neg.json", &p);
    fails_with(d, &["analyze", "neg.json"], "neg.json: contact_tolerance");
}

#[test]
fn csv_output_with_contacts_is_refused_rather_than_dropping_them() {
    let dir = TempDir::new().unwrap();
    fails_with(
        dir.path(),
        &words("pack --grading A --seed 1 --format csv --contacts"),
        "--contacts",
    );
}

#[test]
fn percents_summing_to_100_01_are_within_the_documented_tolerance() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let grading = |a: f64, b: f64| {
        format!(
            r#"{{"name": "g", "classes": [{{"diameter": 20.0, "percent": {a}}}, {{"diameter": 30.0, "percent": {b}}}]}}"#
        )
    };
    fs::write(d.join("edge.json"), grading(60.005, 40.005)).unwrap();
    ok(d, &words("sample --grading edge.json --seed 1 --count 1"));
    fs::write(d.join("over.json"), grading(60.006, 40.005)).unwrap();
    fails_with(
        d,
        &words("sample --grading over.json --seed 1 --count 1"),
        "percents must sum to 100",
    );
}

#[test]
fn analyze_warns_when_disks_overlap_and_check_refuses_an_empty_packing_as_analyze_does() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let base = packing_json(d);
    let mut p = base.clone();
    p["particles"][1]["x"] = p["particles"][0]["x"].clone();
    p["particles"][1]["y"] = p["particles"][0]["y"].clone();
    write_json(d, "overlap.json", &p);
    let out = ok(d, &["analyze", "overlap.json"]);
    assert!(
        stderr(&out).contains("warning: disks overlap by up to"),
        "{}",
        stderr(&out)
    );
    // Disks are named as every command names them: particle index and draw.
    assert!(
        stderr(&out).contains("particle 0 (draw 0) and particle 1 (draw 1)"),
        "{}",
        stderr(&out)
    );
    let out = ok(d, &["analyze", "a.json"]);
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
    let mut empty = base.clone();
    empty["particles"] = serde_json::json!([]);
    write_json(d, "empty.json", &empty);
    for command in ["check", "analyze"] {
        fails_with(
            d,
            &[command, "empty.json"],
            "empty.json: particles: the packing has no particles",
        );
    }
}

#[test]
fn unknown_fields_are_refused_at_the_top_level_as_they_are_nested() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let mut p = packing_json(d);
    p["colour"] = serde_json::json!("red");
    write_json(d, "extra.json", &p);
    fails_with(d, &["check", "extra.json"], "unknown field `colour`");
    ok(d, &words("sample --grading A --seed 1 --count 2 -o d.json"));
    let mut draws: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.join("d.json")).unwrap()).unwrap();
    draws["colour"] = serde_json::json!("red");
    write_json(d, "extra-draws.json", &draws);
    fails_with(
        d,
        &["pack", "--draws", "extra-draws.json"],
        "unknown field `colour`",
    );
}

#[test]
fn a_scenario_without_a_title_takes_its_name() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    fs::write(d.join("s.toml"), quick_scenario("")).unwrap();
    ok(d, &["compare", "s.toml"]);
    let report = fs::read_to_string(d.join("q/report.md")).unwrap();
    assert!(
        report.starts_with("# q"),
        "{}",
        &report[..80.min(report.len())]
    );
}

#[test]
fn numbers_in_messages_are_short_whatever_their_magnitude() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    packing_json(d);
    let err = fails_with(
        d,
        &["analyze", "a.json", "--window", "0,0,1e-300,1e-300"],
        "1e-300",
    );
    assert!(err.len() < 200, "{} characters: {err}", err.len());
    let out = grainpack(d, &["check", "a.json", "--tolerance", "1e-300"]);
    let verdict = stdout(&out);
    assert!(verdict.contains("tolerance 1e-300 mm"), "{verdict}");
    assert_eq!(grainpack::error::fixed(1e300, 3), "1.000e300");
    assert_eq!(grainpack::error::fixed(0.5, 3), "0.500");
}
