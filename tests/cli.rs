//! The command line end to end: outputs, determinism, and every class of bad input (exit 2 with a
//! one-line message naming the flag or field, no file left behind).

use std::fs;

use grainpack::io::read_packing;
use tempfile::TempDir;

use crate::common::{grainpack, stderr, stdout, words};

fn ok(dir: &TempDir, args: &[&str]) -> String {
    let out = grainpack(dir.path(), args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    stdout(&out)
}

/// Runs `args`, expects exit 2 and a one-line message containing `needle`.
fn fails_with(dir: &TempDir, args: &[&str], needle: &str) {
    let out = grainpack(dir.path(), args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?} should exit 2: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: one line, got {err:?}"
    );
    assert!(
        err.contains(needle),
        "{args:?}: expected '{needle}' in {err:?}"
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}

#[test]
fn pack_then_check_succeeds_on_the_papers_default_scenario() {
    let dir = TempDir::new().unwrap();
    ok(
        &dir,
        &words("pack --method envelope --grading A --seed 1 -o a.json"),
    );
    let verdict = ok(&dir, &["check", "a.json"]);
    assert!(verdict.starts_with("ok: "), "{verdict}");
    let packing = read_packing(&dir.path().join("a.json")).unwrap();
    assert_eq!(packing.method, "envelope");
    assert!((25..=45).contains(&packing.particles.len()));
    let text = fs::read_to_string(dir.path().join("a.json")).unwrap();
    for key in [
        "\"format\": \"grainpack-packing/1\"",
        "\"box\"",
        "\"width\": 250.0",
        "\"drop_x\"",
        "\"draw\"",
        "\"discarded\"",
        "\"dx\": 0.5",
        "\"seed\": \"1\"",
    ] {
        assert!(text.contains(key), "missing {key}");
    }
}

#[test]
fn the_same_inputs_give_byte_identical_packing_files() {
    let dir = TempDir::new().unwrap();
    for name in ["1.json", "2.json"] {
        ok(
            &dir,
            &["pack", "--grading", "C", "--seed", "42", "-o", name],
        );
    }
    let (a, b) = (
        fs::read(dir.path().join("1.json")).unwrap(),
        fs::read(dir.path().join("2.json")).unwrap(),
    );
    assert_eq!(a, b);
    let stdout_run = ok(&dir, &words("pack --grading C --seed 42"));
    assert_eq!(stdout_run.as_bytes(), a.as_slice(), "stdout and -o agree");
    let reference = ok(&dir, &words("pack --grading C --seed 42 --reference"));
    assert_eq!(
        reference.as_bytes(),
        a.as_slice(),
        "pack --reference, the full-scan specification, writes the same file"
    );
}

#[test]
fn a_draws_file_reproduces_the_packing_drawn_on_the_fly() {
    let dir = TempDir::new().unwrap();
    fails_with(
        &dir,
        &words("sample --grading B --seed 5 --rng konishi --count 5"),
        "--seed",
    );
    ok(
        &dir,
        &words("sample --grading B --seed 123456,654321 --rng konishi --count 500 -o d.json"),
    );
    let draws: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.path().join("d.json")).unwrap()).unwrap();
    assert_eq!(draws["format"], "grainpack-draws/1");
    assert_eq!(draws["draws"].as_array().unwrap().len(), 500);
    ok(&dir, &words("pack --draws d.json -o from_file.json"));
    ok(
        &dir,
        &words("pack --grading B --seed 123456,654321 --rng konishi -o direct.json"),
    );
    let a = read_packing(&dir.path().join("from_file.json")).unwrap();
    let b = read_packing(&dir.path().join("direct.json")).unwrap();
    assert_eq!(a.particles, b.particles);
    assert_eq!(a.discarded, b.discarded);
    assert_eq!(
        a.run.unwrap().draws,
        b.run.unwrap().draws,
        "the draws' origin travels with them"
    );
}

#[test]
fn csv_output_has_a_header_and_one_disk_per_line() {
    let dir = TempDir::new().unwrap();
    let csv = ok(&dir, &words("pack --grading A --seed 3 --format csv"));
    let json = ok(&dir, &words("pack --grading A --seed 3"));
    let packing: grainpack::packing::Packing = serde_json::from_str(&json).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "x,y,r");
    assert_eq!(lines.len(), packing.particles.len() + 1);
    let first: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
    let p = packing.particles[0];
    assert_eq!(first, [p.x, p.y, p.r]);
}

#[test]
fn check_exits_1_with_the_worst_pair_when_disks_overlap() {
    let dir = TempDir::new().unwrap();
    ok(&dir, &words("pack --grading A --seed 1 -o a.json"));
    let mut packing = read_packing(&dir.path().join("a.json")).unwrap();
    packing.particles[1].x = packing.particles[0].x + 0.5;
    packing.particles[1].y = packing.particles[0].y;
    fs::write(
        dir.path().join("bad.json"),
        grainpack::io::packing_to_json(&packing),
    )
    .unwrap();
    let out = grainpack(dir.path(), &["check", "bad.json"]);
    assert_eq!(out.status.code(), Some(1));
    let verdict = stdout(&out);
    assert!(
        verdict.starts_with("FAIL")
            && verdict.contains("particle 0 (draw 0) and particle 1 (draw 1)"),
        "{verdict}"
    );
}

#[test]
fn render_writes_an_svg_with_one_circle_per_disk() {
    let dir = TempDir::new().unwrap();
    ok(&dir, &words("pack --grading A --seed 1 -o a.json"));
    ok(&dir, &words("render a.json -o a.svg --contacts"));
    let svg = fs::read_to_string(dir.path().join("a.svg")).unwrap();
    let packing = read_packing(&dir.path().join("a.json")).unwrap();
    assert!(svg.starts_with("<svg"));
    // Each disk's circle carries its tooltip; the legend's swatches and rings do not.
    assert_eq!(
        svg.matches("<title>particle ").count(),
        packing.particles.len()
    );
    assert!(
        svg.matches("<line").count() > packing.particles.len(),
        "the H line and contacts"
    );
}

#[test]
fn bad_flag_values_exit_2_naming_the_flag() {
    let dir = TempDir::new().unwrap();
    let pack = |extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = ["pack", "--grading", "A", "--seed", "1"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (pack(&["--dx", "0"]), "--dx"),
        (pack(&["--dx", "-0.5"]), "--dx"),
        (pack(&["--dx", "NaN"]), "--dx"),
        (pack(&["--width", "-1"]), "--width"),
        (pack(&["--height", "0"]), "--height"),
        (pack(&["--overfill", "-1"]), "--overfill"),
        (pack(&["--max-discards", "0"]), "--max-discards"),
        (pack(&["--max-particles", "0"]), "--max-particles"),
        (pack(&["--width", "40"]), "--width 40"),
        (pack(&["--dx", "abc"]), "--dx"),
        (pack(&["--method", "magic"]), "--method"),
        (pack(&["--rng", "dice"]), "--rng"),
        (pack(&["--bogus"]), "--bogus"),
        (
            vec![
                "pack".into(),
                "--grading".into(),
                "Z".into(),
                "--seed".into(),
                "1".into(),
            ],
            "--grading",
        ),
        (
            vec![
                "pack".into(),
                "--grading".into(),
                "A".into(),
                "--seed".into(),
                "x".into(),
            ],
            "--seed",
        ),
        (
            vec!["pack".into(), "--grading".into(), "A".into()],
            "--seed",
        ),
        (
            vec![
                "pack".into(),
                "--grading".into(),
                "A".into(),
                "--seed".into(),
                "1000000,1".into(),
                "--rng".into(),
                "konishi".into(),
            ],
            "--seed",
        ),
        (
            vec![
                "sample".into(),
                "--grading".into(),
                "A".into(),
                "--seed".into(),
                "1".into(),
                "--count".into(),
                "0".into(),
            ],
            "--count",
        ),
        (vec!["check".into(), "missing.json".into()], "missing.json"),
        (
            vec![
                "check".into(),
                "x.json".into(),
                "--tolerance".into(),
                "-1".into(),
            ],
            "--tolerance",
        ),
        (
            vec![
                "render".into(),
                "x.json".into(),
                "-o".into(),
                "x.svg".into(),
                "--scale".into(),
                "0".into(),
            ],
            "--scale",
        ),
    ];
    for (args, needle) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        fails_with(&dir, &args, needle);
    }
}

#[test]
fn a_degenerate_middle_product_seed_is_an_error_and_leaves_no_file() {
    let dir = TempDir::new().unwrap();
    let args = [
        "pack",
        "--grading",
        "A",
        "--rng",
        "konishi",
        "--seed",
        "775114,922652",
        "-o",
        "p.json",
    ];
    fails_with(&dir, &args, "degenerated after 18 numbers");
    assert!(
        !dir.path().join("p.json").exists(),
        "no half-written output"
    );
    assert_eq!(
        fs::read_dir(dir.path()).unwrap().count(),
        0,
        "no temporary file either"
    );
}

#[test]
fn malformed_grading_draws_and_packing_files_exit_2_naming_the_field() {
    let dir = TempDir::new().unwrap();
    let write = |name: &str, text: &str| fs::write(dir.path().join(name), text).unwrap();
    write("notjson.json", "{ not json");
    write(
        "g_order.json",
        r#"{"name": "g", "classes": [{"diameter": 30, "percent": 50}, {"diameter": 20, "percent": 50}]}"#,
    );
    write(
        "g_sum.json",
        r#"{"name": "g", "classes": [{"diameter": 20, "percent": 50}, {"diameter": 30, "percent": 40}]}"#,
    );
    write(
        "g_neg.json",
        r#"{"name": "g", "classes": [{"diameter": 20, "percent": 110}, {"diameter": 30, "percent": -10}]}"#,
    );
    write(
        "g_wide.json",
        r#"{"name": "g", "classes": [{"diameter": 20, "percent": 50}, {"diameter": 300, "percent": 50}]}"#,
    );
    write(
        "g_type.json",
        r#"{"name": "g", "classes": [{"diameter": "big", "percent": 100}]}"#,
    );
    write(
        "g_ok.json",
        r#"{"name": "mine", "classes": [{"diameter": 20, "percent": 60}, {"diameter": 30, "percent": 40}]}"#,
    );
    write("d_format.json", r#"{"format": "other/1", "draws": []}"#);
    write(
        "d_drop.json",
        r#"{"format": "grainpack-draws/1", "draws": [{"diameter": 20, "drop_x": -3}]}"#,
    );
    write(
        "d_diam.json",
        r#"{"format": "grainpack-draws/1", "draws": [{"diameter": 0, "drop_x": 3}]}"#,
    );
    write(
        "d_ok.json",
        r#"{"format": "grainpack-draws/1", "draws": [{"diameter": 20, "drop_x": 30}]}"#,
    );
    let packing_with = |particles: &str| {
        format!(
            r#"{{"format": "grainpack-packing/1", "method": "envelope", "box": {{"width": 250.0, "height": 125.0, "overfill": 10.0}}, "particles": [{particles}], "discarded": []}}"#
        )
    };
    write(
        "p_r.json",
        &packing_with(r#"{"x": 10, "y": 10, "r": -1, "drop_x": 3, "draw": 0}"#),
    );
    write(
        "p_missing.json",
        &packing_with(r#"{"x": 10, "y": 10, "drop_x": 3, "draw": 0}"#),
    );
    write(
        "p_draw.json",
        &packing_with(
            r#"{"x": 10, "y": 10, "r": 10, "drop_x": 3, "draw": 0}, {"x": 40, "y": 10, "r": 10, "drop_x": 3, "draw": 0}"#,
        ),
    );
    let cases: [(&[&str], &str); 13] = [
        (
            &words("pack --grading notjson.json --seed 1"),
            "notjson.json",
        ),
        (
            &words("pack --grading g_order.json --seed 1"),
            "classes[1].diameter",
        ),
        (&words("pack --grading g_sum.json --seed 1"), "sum to 100"),
        (
            &words("pack --grading g_neg.json --seed 1"),
            "classes[1].percent",
        ),
        (
            &words("pack --grading g_wide.json --seed 1"),
            "classes[1].diameter",
        ),
        (
            &words("pack --grading g_type.json --seed 1"),
            "classes[0].diameter",
        ),
        (&["pack", "--draws", "d_format.json"], "format"),
        (&["pack", "--draws", "d_drop.json"], "draws[0].drop_x"),
        (&["pack", "--draws", "d_diam.json"], "draws[0].diameter"),
        (&words("pack --draws d_ok.json --seed 1"), "--seed"),
        (&["check", "p_r.json"], "particles[0].r"),
        (&["check", "p_missing.json"], "particles[0]"),
        (&["check", "p_draw.json"], "particles[1].draw"),
    ];
    for (args, needle) in cases {
        fails_with(&dir, args, needle);
    }
    ok(
        &dir,
        &words("pack --grading g_ok.json --seed 1 -o mine.json"),
    );
    ok(&dir, &words("pack --draws d_ok.json -o one.json"));
    assert_eq!(
        read_packing(&dir.path().join("one.json"))
            .unwrap()
            .particles
            .len(),
        1
    );
}

#[test]
fn a_file_of_the_wrong_kind_is_named_as_such() {
    let dir = TempDir::new().unwrap();
    ok(
        &dir,
        &words("sample --grading A --seed 1 --count 3 -o d.json"),
    );
    ok(&dir, &words("pack --grading A --seed 1 -o p.json"));
    fs::write(dir.path().join("x.svg"), "<svg/>").unwrap();
    fails_with(
        &dir,
        &["check", "d.json"],
        "is a grainpack-draws/1 file, not a grainpack-packing/1 file",
    );
    fails_with(
        &dir,
        &["pack", "--draws", "p.json"],
        "is a grainpack-packing/1 file, not a grainpack-draws/1 file",
    );
    fails_with(&dir, &["check", "x.svg"], "x.svg: is not a JSON file");
    fails_with(&dir, &["check", "nope.json"], "nope.json: No such file");
    let err = stderr(&grainpack(dir.path(), &["check", "nope.json"]));
    assert_eq!(
        err.matches("No such file").count(),
        1,
        "the cause once: {err}"
    );
}

#[test]
fn flags_that_would_be_ignored_or_mislabel_the_output_are_errors() {
    let dir = TempDir::new().unwrap();
    ok(&dir, &words("pack --grading A --seed 1 -o p.json"));
    fails_with(
        &dir,
        &words("check --physics p.json --tolerance 0.02"),
        "--tolerance",
    );
    fails_with(&dir, &["render", "p.json", "-o", "p.gif"], "--output");
    fails_with(
        &dir,
        &words("pack --method rapier --grading A --seed 1 --reference"),
        "--reference: applies to --method envelope only",
    );
    assert!(!dir.path().join("p.png").exists());
}

/// Writes `name`: the JSON file `source` in `dir` after `change`.
fn write_edited(dir: &TempDir, source: &str, name: &str, change: &dyn Fn(&mut serde_json::Value)) {
    let text = fs::read_to_string(dir.path().join(source)).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    change(&mut value);
    fs::write(dir.path().join(name), value.to_string()).unwrap();
}

/// `base` followed by `extra`.
fn with(base: &[&'static str], extra: &[&'static str]) -> Vec<&'static str> {
    [base, extra].concat()
}

/// `pack --grading A --seed 1` followed by `extra`.
fn pack_a(extra: &[&'static str]) -> Vec<&'static str> {
    with(&words("pack --grading A --seed 1"), extra)
}

/// `sample --grading A --seed 1` followed by `extra`.
fn sample_a(extra: &[&'static str]) -> Vec<&'static str> {
    with(&words("sample --grading A --seed 1"), extra)
}

#[test]
fn absurd_sizes_and_counts_are_refused_before_any_work_naming_the_flag() {
    let dir = TempDir::new().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (pack_a(&["--width", "1e300"]), "--width"),
        (pack_a(&["--height", "2e6"]), "--height"),
        (pack_a(&["--overfill", "1e7"]), "--overfill"),
        (pack_a(&["--max-discards", "1000001"]), "--max-discards"),
        (pack_a(&["--max-particles", "10000001"]), "--max-particles"),
        (pack_a(&["--dx", "1e-9"]), "--dx"),
        (
            pack_a(&["--method", "rapier", "--max-steps", "1000001"]),
            "--max-steps",
        ),
        (sample_a(&["--count", "10000001"]), "--count"),
        (sample_a(&["--count", "2", "--width", "1e7"]), "--width"),
        (vec!["compare", "--threads", "0"], "--threads"),
        (vec!["compare", "--threads", "257"], "--threads"),
        (
            vec!["render", "x.json", "-o", "x.svg", "--scale", "1001"],
            "--scale",
        ),
    ];
    for (args, needle) in cases {
        fails_with(&dir, &args, needle);
    }
    ok(
        &dir,
        &pack_a(&["--max-discards", "1000000", "--max-particles", "3"]),
    );
}

#[test]
fn a_number_too_large_or_too_small_is_shown_in_exponent_form() {
    let dir = TempDir::new().unwrap();
    fs::write(
        dir.path().join("g_tiny.json"),
        r#"{"name": "g", "classes": [{"diameter": 1e-200, "percent": 50}, {"diameter": 20, "percent": 50}]}"#,
    )
    .unwrap();
    fails_with(&dir, &pack_a(&["--width", "1e300"]), "got 1e300");
    fails_with(
        &dir,
        &words("pack --grading g_tiny.json --seed 1"),
        "got 1e-200",
    );
    let err = stderr(&grainpack(dir.path(), &pack_a(&["--width", "1e300"])));
    assert!(err.len() < 120, "no 300 digits: {err}");
}

#[test]
fn grading_diameters_must_lie_between_a_micrometre_and_a_kilometre() {
    let dir = TempDir::new().unwrap();
    for (name, diameters) in [
        ("g_tiny.json", ["1e-200", "20"]),
        ("g_huge.json", ["20", "2e6"]),
    ] {
        fs::write(
            dir.path().join(name),
            format!(
                r#"{{"name": "g", "classes": [{{"diameter": {}, "percent": 50}}, {{"diameter": {}, "percent": 50}}]}}"#,
                diameters[0], diameters[1]
            ),
        )
        .unwrap();
    }
    fails_with(
        &dir,
        &words("pack --grading g_tiny.json --seed 1"),
        "classes[0].diameter",
    );
    fails_with(
        &dir,
        &words("sample --grading g_huge.json --seed 1 --count 3"),
        "classes[1].diameter",
    );
}

#[test]
fn an_output_that_is_one_of_the_inputs_is_refused_and_the_input_survives() {
    let dir = TempDir::new().unwrap();
    ok(&dir, &pack_a(&["-o", "p.json"]));
    ok(&dir, &sample_a(&["--count", "50", "-o", "d.json"]));
    fs::write(
        dir.path().join("g.json"),
        r#"{"name": "g", "classes": [{"diameter": 20, "percent": 60}, {"diameter": 30, "percent": 40}]}"#,
    )
    .unwrap();
    let before: Vec<Vec<u8>> = ["p.json", "d.json", "g.json"]
        .iter()
        .map(|f| fs::read(dir.path().join(f)).unwrap())
        .collect();
    let cases: [(&[&str], &str); 10] = [
        (&["render", "p.json", "-o", "p.json"], "--output"),
        (&words("pack --draws d.json -o d.json"), "--output"),
        (&words("pack --replay p.json -o ./p.json"), "--output"),
        (&["contacts", "p.json", "-o", "p.json"], "--output"),
        (&words("check --physics p.json -o p.json"), "--output"),
        (&["analyze", "p.json", "--rose", "p.json"], "--rose"),
        (
            &["analyze", "./p.json", "--grading-plot", "p.json"],
            "--grading-plot",
        ),
        (
            &words("analyze p.json --rose a.svg --grading-plot ./a.svg"),
            "--grading-plot",
        ),
        (
            &words("pack --grading g.json --seed 1 -o g.json"),
            "--output",
        ),
        (
            &words("sample --grading g.json --seed 1 --count 3 -o g.json"),
            "--output",
        ),
    ];
    for (args, needle) in cases {
        fails_with(&dir, args, needle);
    }
    let after: Vec<Vec<u8>> = ["p.json", "d.json", "g.json"]
        .iter()
        .map(|f| fs::read(dir.path().join(f)).unwrap())
        .collect();
    assert!(before == after, "the inputs are untouched");
    assert!(!dir.path().join("a.svg").exists());
}

#[test]
fn a_missing_output_folder_fails_before_any_output_is_written() {
    let dir = TempDir::new().unwrap();
    ok(&dir, &pack_a(&["-o", "p.json"]));
    let analyze = |plot: &'static str| {
        with(
            &words("analyze p.json --rose ok.svg --grading-plot"),
            &[plot],
        )
    };
    fails_with(&dir, &analyze("nope/g.svg"), "--grading-plot");
    fails_with(&dir, &pack_a(&["-o", "nope/p.json"]), "--output");
    fails_with(&dir, &["render", "p.json", "-o", "nope/p.svg"], "--output");
    let left: Vec<_> = fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["p.json"], "no partial output, no temporary file");
    ok(&dir, &analyze("g.svg"));
    assert!(dir.path().join("ok.svg").exists() && dir.path().join("g.svg").exists());
}

#[test]
fn draws_files_without_draws_or_with_a_bad_origin_or_drop_point_are_refused_naming_the_field() {
    let dir = TempDir::new().unwrap();
    ok(&dir, &sample_a(&["--count", "5", "-o", "d.json"]));
    let write_with = |name: &str, change: &dyn Fn(&mut serde_json::Value)| {
        write_edited(&dir, "d.json", name, change)
    };
    write_with("empty.json", &|v| v["draws"] = serde_json::json!([]));
    write_with("width.json", &|v| {
        v["origin"]["width"] = serde_json::json!(0)
    });
    write_with("grading.json", &|v| {
        v["origin"]["grading"]["classes"][0]["percent"] = serde_json::json!(90)
    });
    write_with("no_origin.json", &|v| {
        v.as_object_mut().unwrap().remove("origin");
        v["draws"][0]["drop_x"] = serde_json::json!(300.0);
    });
    let cases: [(&[&str], &str); 5] = [
        (
            &["pack", "--draws", "empty.json"],
            "draws: the file has no draws",
        ),
        (&["pack", "--draws", "width.json"], "origin.width"),
        (
            &["pack", "--draws", "grading.json"],
            "origin.grading.classes[].percent",
        ),
        (&["pack", "--draws", "no_origin.json"], "draws[0].drop_x"),
        (
            &words("pack --draws no_origin.json --width 280"),
            "draws[0].drop_x",
        ),
    ];
    for (args, needle) in cases {
        fails_with(&dir, args, needle);
    }
    ok(&dir, &words("pack --draws no_origin.json --width 300"));
}

#[test]
fn packing_files_with_a_bad_dx_normal_or_unsettled_draw_are_refused_naming_the_field() {
    let dir = TempDir::new().unwrap();
    ok(&dir, &pack_a(&["--contacts", "-o", "p.json"]));
    let write_with = |name: &str, change: &dyn Fn(&mut serde_json::Value)| {
        write_edited(&dir, "p.json", name, change)
    };
    write_with("dx0.json", &|v| {
        v["run"]["parameters"]["dx"] = serde_json::json!(0)
    });
    write_with("dx_text.json", &|v| {
        v["run"]["parameters"]["dx"] = serde_json::json!("fine")
    });
    write_with("normal.json", &|v| {
        v["contacts"][1]["normal"] = serde_json::json!([2.0, 0.0])
    });
    write_with("unsettled.json", &|v| {
        v["unsettled"] = serde_json::json!([9999])
    });
    let cases: [(&[&str], &str); 5] = [
        (&["check", "dx0.json"], "run.parameters.dx"),
        (&["analyze", "dx_text.json"], "run.parameters.dx"),
        (&["contacts", "dx0.json"], "run.parameters.dx"),
        (&["analyze", "normal.json"], "contacts[1].normal"),
        (&["check", "unsettled.json"], "unsettled[0]"),
    ];
    for (args, needle) in cases {
        fails_with(&dir, args, needle);
    }
}

#[test]
fn negative_values_reach_the_validator_which_names_the_flag() {
    let dir = TempDir::new().unwrap();
    ok(&dir, &pack_a(&["-o", "p.json"]));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["contacts", "p.json", "--tolerance", "-1"],
            "--tolerance: must be",
        ),
        (
            vec!["analyze", "p.json", "--contact-tolerance", "-1"],
            "--contact-tolerance: must be",
        ),
        (pack_a(&["--width", "-inf"]), "--width: must be"),
        (pack_a(&["--dx", "-inf"]), "--dx: must be"),
        (pack_a(&["--max-discards", "-1"]), "'--max-discards <N>'"),
        (
            pack_a(&["--method", "rapier", "--friction", "-1"]),
            "--friction: must be",
        ),
        (
            vec!["check", "p.json", "--physics", "--threshold", "-1"],
            "--threshold: must be",
        ),
        (
            vec!["render", "p.json", "-o", "p.svg", "--scale", "-1"],
            "--scale: must be",
        ),
        (
            sample_a(&["--count", "2", "--width", "-1"]),
            "--width: must be",
        ),
    ];
    for (args, needle) in cases {
        fails_with(&dir, &args, needle);
    }
}

#[test]
fn compare_off_a_terminal_prints_each_phase_start_and_end_with_its_duration_on_stderr() {
    let dir = TempDir::new().unwrap();
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/compare/tiny.toml");
    let out_dir = dir.path().join("tiny");
    let out = grainpack(
        dir.path(),
        &["compare", scenario, "-o", out_dir.to_str().unwrap()],
    );
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    for phase in ["ensemble", "replays", "sweeps", "failures", "boundary"] {
        assert!(
            err.contains(&format!("grainpack: {phase}: started (")),
            "{phase} start: {err}"
        );
        let done = err
            .lines()
            .find(|l| l.starts_with(&format!("grainpack: {phase}: done, ")))
            .unwrap_or_else(|| panic!("{phase} end: {err}"));
        assert!(done.ends_with(" s"), "{done}");
    }
    assert!(stdout(&out).is_empty(), "progress goes to stderr only");
}

#[test]
fn check_physics_asks_the_papers_fixed_pile_question_by_default_and_names_disks_by_particle_and_draw(
) {
    let dir = TempDir::new().unwrap();
    ok(&dir, &words("pack --grading A --seed 1 -o a.json"));
    let out = grainpack(dir.path(), &words("check --physics a.json -o phys.json"));
    let verdict = stdout(&out);
    let report: serde_json::Value =
        serde_json::from_slice(&fs::read(dir.path().join("phys.json")).unwrap()).unwrap();
    assert_eq!(report["params"]["pile"], "fixed", "{report}");
    // The envelope's lid disks fall when freed alone; the rest stay.
    assert_eq!(out.status.code(), Some(1), "{verdict}");
    let packing = read_packing(&dir.path().join("a.json")).unwrap();
    for i in report["unstable"].as_array().unwrap() {
        let i = i.as_u64().unwrap() as usize;
        let label = format!("particle {i} (draw {})", packing.particles[i].draw);
        assert!(verdict.contains(&label), "{label}: {verdict}");
    }
    let help = stdout(&grainpack(dir.path(), &["check", "--help"]));
    assert!(help.contains("the others held fixed"), "{help}");
}

#[test]
fn pack_in_a_box_wider_than_the_papers_scales_the_discard_count_with_the_width() {
    let dir = TempDir::new().unwrap();
    for (width, discards) in [("250", 10), ("150", 10), ("1000", 40)] {
        let file = format!("w{width}.json");
        ok(
            &dir,
            &[
                "pack",
                "--grading",
                "B",
                "--seed",
                "2",
                "--width",
                width,
                "-o",
                &file,
            ],
        );
        let packing = read_packing(&dir.path().join(&file)).unwrap();
        let run = packing.run.unwrap();
        assert_eq!(run.stop_rule.max_discards, discards, "--width {width}");
    }
    ok(
        &dir,
        &words("pack --grading B --seed 2 --width 1000 --max-discards 10 -o f.json"),
    );
    let fixed = read_packing(&dir.path().join("f.json")).unwrap();
    assert_eq!(fixed.run.unwrap().stop_rule.max_discards, 10);
}

#[test]
fn compare_without_threads_takes_its_pool_size_from_rayon_num_threads_and_refuses_a_bad_one() {
    let dir = TempDir::new().unwrap();
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/compare/tiny.toml");
    let out_dir = dir.path().join("tiny");
    let run = |value: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_grainpack"))
            .current_dir(dir.path())
            .args(["compare", scenario, "-o", out_dir.to_str().unwrap()])
            .env("RAYON_NUM_THREADS", value)
            .output()
            .unwrap()
    };
    let out = run("1");
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(err.contains(" on 1 thread)"), "{err}");
    // Set but empty (or blank) reads as unset, as rayon's own pool reads it: every core.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let out = run("");
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(err.contains(&format!(" on {cores} thread")), "{err}");
    for bad in ["x", "-1", "257"] {
        let out = run(bad);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        let err = stderr(&out);
        assert!(
            err.starts_with("error: RAYON_NUM_THREADS: "),
            "{bad:?}: {err}"
        );
    }
}
