//! Helpers shared by the test modules.

#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

use grainpack::analysis::detect_contacts;
use grainpack::deposition::{deposit, EnvelopeDeposition, StopRule};
use grainpack::draws::DrawSource;
use grainpack::geometry::Disk;
use grainpack::grading::Grading;
use grainpack::packing::{BoxSpec, Contact, ContactTarget, Packing, Particle};
use grainpack::rng::Seed;

/// The built `grainpack` binary with `args`, run in `dir`.
pub fn grainpack(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grainpack"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the grainpack binary runs")
}

/// A command line's arguments, split at spaces (for lines none of whose arguments holds one).
pub fn words(line: &str) -> Vec<&str> {
    line.split_whitespace().collect()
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
    deposit(
        &mut EnvelopeDeposition::default(),
        &BoxSpec::default(),
        pcg_draws(preset, seed),
        &StopRule::default(),
    )
    .unwrap()
}

/// A packing recorded as made by `method`, of `disks` (x, y, r) in `box_spec`, in draw order,
/// each dropped above its centre.
pub fn hand_built(method: &str, box_spec: BoxSpec, disks: &[(f64, f64, f64)]) -> Packing {
    let mut packing = Packing::new(method, box_spec);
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

/// A packing of `disks` (x, y, r) in a box `width` × `height`, as the tests build them.
pub fn packing_in(width: f64, height: f64, disks: &[(f64, f64, f64)]) -> Packing {
    let box_spec = BoxSpec {
        width,
        height,
        overfill: 10.0,
    };
    hand_built("test", box_spec, disks)
}

/// The pcg draws of a preset for the paper's box.
pub fn pcg_draws(preset: &str, seed: u64) -> DrawSource {
    let grading = Grading::preset(preset).expect("preset exists");
    DrawSource::new(grading, Seed::Pcg(seed), BoxSpec::default().width).unwrap()
}

/// The paper's stop rule, or at most `n` disks.
pub fn up_to(n: usize) -> StopRule {
    StopRule {
        max_particles: Some(n),
        ..StopRule::default()
    }
}

/// The disk–disk pairs (a, b) of `contacts`, in their order.
pub fn particle_pairs(contacts: &[Contact]) -> Vec<(usize, usize)> {
    contacts
        .iter()
        .filter_map(|c| match c.b {
            ContactTarget::Particle(b) => Some((c.a, b)),
            _ => None,
        })
        .collect()
}

/// The disk–disk contacts `detect_contacts` finds at `tolerance`, as (a, b) in its order.
pub fn detected_pairs(packing: &Packing, tolerance: f64) -> Vec<(usize, usize)> {
    particle_pairs(&detect_contacts(packing, tolerance).unwrap())
}

/// Every pair i < j of `disks` closer than `tolerance`, by testing them all: what a neighbour
/// search must find.
pub fn close_pairs_by_brute_force(disks: &[Disk], tolerance: f64) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    for i in 0..disks.len() {
        for j in i + 1..disks.len() {
            if disks[i].gap(&disks[j]) < tolerance {
                pairs.push((i, j));
            }
        }
    }
    pairs
}

/// A five-disk envelope packing (grading A, seed 1) written to `dir/name`.
pub fn five_disk_packing(dir: &Path, name: &str) {
    let line = format!("pack --grading A --seed 1 --max-particles 5 -o {name}");
    ok(dir, &words(&line));
}

/// A box 40 mm wide: two r 10 floor disks wedged between the walls and a third in their valley.
/// Stable without friction, since the walls hold the floor disks apart.
pub fn stable_packing() -> Packing {
    let b = BoxSpec {
        width: 40.0,
        ..BoxSpec::default()
    };
    let top = 10.0 + (400.0f64 - 100.0).sqrt();
    hand_built(
        "hand-built",
        b,
        &[(10.0, 10.0, 10.0), (30.0, 10.0, 10.0), (20.0, top, 10.0)],
    )
}

/// A floor disk and a small disk on its flank at 45°, touching nothing else.
pub fn unstable_packing() -> Packing {
    let s = 30.0 * std::f64::consts::FRAC_1_SQRT_2;
    hand_built(
        "hand-built",
        BoxSpec::default(),
        &[(100.0, 20.0, 20.0), (100.0 + s, 20.0 + s, 10.0)],
    )
}
