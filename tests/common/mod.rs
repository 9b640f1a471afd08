//! Helpers shared by the test modules.

#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

use grainpack::deposition::{deposit, EnvelopeDeposition, StopRule};
use grainpack::draws::DrawSource;
use grainpack::grading::Grading;
use grainpack::packing::{BoxSpec, Packing, Particle};
use grainpack::rng::{RngKind, Seed};

/// The built `grainpack` binary with `args`, run in `dir`.
pub fn grainpack(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grainpack"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the grainpack binary runs")
}

/// Runs `args` in `dir` and expects success; returns the output.
pub fn ok(dir: &Path, args: &[&str]) -> Output {
    let out = grainpack(dir, args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    out
}

/// Runs `args` in `dir`, expects exit 2 and one line containing `needle` (never a panic);
/// returns the line.
pub fn fails_with(dir: &Path, args: &[&str], needle: &str) -> String {
    let out = grainpack(dir, args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?} should exit 2: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err:?}");
    assert!(
        err.contains(needle),
        "{args:?}: expected '{needle}' in {err:?}"
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    err
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// An envelope packing of a preset in the paper's box with the pcg generator.
pub fn envelope_packing(preset: &str, seed: u64) -> Packing {
    let grading = Grading::preset(preset).expect("preset exists");
    let box_spec = BoxSpec::default();
    let source = DrawSource::new(grading, RngKind::Pcg, Seed::Pcg(seed), box_spec.width).unwrap();
    deposit(
        &mut EnvelopeDeposition::default(),
        box_spec,
        source,
        &StopRule::default(),
    )
    .unwrap()
}

/// A packing of `disks` (x, y, r) in a box `width` × `height`, as the tests build them.
pub fn packing_in(width: f64, height: f64, disks: &[(f64, f64, f64)]) -> Packing {
    let mut packing = Packing::new(
        "test",
        BoxSpec {
            width,
            height,
            overfill: 10.0,
        },
    );
    packing.particles = disks
        .iter()
        .enumerate()
        .map(|(draw, &(x, y, r))| Particle {
            x,
            y,
            r,
            drop_x: x,
            draw,
        })
        .collect();
    packing
}

/// A five-disk envelope packing (grading A, seed 1) written to `dir/name`.
pub fn five_disk_packing(dir: &Path, name: &str) {
    ok(
        dir,
        &[
            "pack",
            "--grading",
            "A",
            "--seed",
            "1",
            "--max-particles",
            "5",
            "-o",
            name,
        ],
    );
}
