//! Speed and exactness of the rolling strategy (`cargo bench --bench rolling`).
//!
//! Against commit 3e2ea81, side by side (README, Performance: the scaling scenario there, least of
//! three interleaved runs on a shared 2-core AMD EPYC): rolling 1.78× faster at 10⁵ disks and
//! 1.80× at 10⁶ (2.57 → 1.43 µs per disk of CPU), 10⁶ against 10⁵ 1.03×; the rests are those of
//! 3e2ea81 within 1e-9 mm on the paper's presets (a test against a recorded fixture).
//!
//! The figures, measured rather than asserted (timings do not belong in tests):
//! 1. speed in a wide box (20,000 disks of grading A in a box 10,000 mm wide), disks per second on
//!    one core, and the cost of the last 10 % of the disks against the first 10 %;
//! 2. over many seeds of every preset in the paper's box and in wide boxes: the largest overlap,
//!    disks outside the box, disks the earlier disks cannot hold up (contact tolerance 1e-9 mm),
//!    disks balanced on a single support, and events per disk;
//! 3. equal disks (d = 20 mm in a 500 × 300 mm box, the public toolbox's set-up): coincident or
//!    overlapping disks, termination, and the solid fraction of an interior window beside the
//!    published ≈ 0.82 for 2D sequential deposition.
//!
//! Plain `Instant` timing: the whole run's wall-clock time counts whatever else the machine runs,
//! each disk's least time over five runs hardly does. Pass `quick`
//! (`cargo bench --bench rolling -- quick`) for fewer seeds; `ROLLING_N` and `ROLLING_WIDTH`
//! change the speed run's disk count (default 20,000) and box width (default 10,000 mm).

use std::time::{Duration, Instant};

use grainpack::analysis::{analyze_detected, void_ratio, Window};
use grainpack::deposition::{deposit, deposit_with, RollingDeposition, StopRule, Trial};
use grainpack::draws::DrawSource;
use grainpack::geometry::Disk;
use grainpack::grading::{Grading, SizeClass, PRESETS};
use grainpack::packing::{BoxSpec, Packing};
use grainpack::rng::Seed;
use grainpack::validate::{check_geometry, holds_up, support_angles, unsupported_disks};
use grainpack::Mm;

/// Each trial's time (the clock read as the driver ends each one) and events.
#[derive(Default)]
struct TrialClock {
    per_disk: Vec<(Duration, usize)>,
}

impl TrialClock {
    /// Runs the rolling strategy through the driver, timing each trial from the end of the one
    /// before.
    fn deposit(&mut self, box_spec: BoxSpec, draws: DrawSource, stop: &StopRule) -> Packing {
        let mut last = Instant::now();
        let mut on_trial = |trial: &Trial| {
            let now = Instant::now();
            self.per_disk.push((now - last, trial.rest.work.events));
            last = now;
        };
        deposit_with(
            &mut RollingDeposition::default(),
            &box_spec,
            draws,
            stop,
            &mut on_trial,
        )
        .expect("every run terminates")
        .packing
    }
}

fn draws(grading: Grading, seed: u64, width: Mm) -> DrawSource {
    DrawSource::new(grading, Seed::Pcg(seed), width).expect("valid draws")
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    wide_box_speed();
    exactness(if quick { 20 } else { 200 });
    monodisperse(if quick { 10 } else { 100 });
}

/// Each disk's cost is the least over five identical runs (the runs are deterministic), which
/// filters out the other work on a shared machine; the throughput is the best run's.
fn wide_box_speed() {
    let n: usize = std::env::var("ROLLING_N")
        .ok()
        .and_then(|w| w.parse().ok())
        .unwrap_or(20_000);
    let width: f64 = std::env::var("ROLLING_WIDTH")
        .ok()
        .and_then(|w| w.parse().ok())
        .unwrap_or(10_000.0);
    let box_spec = BoxSpec {
        width,
        height: 1e6,
        overfill: 10.0,
    };
    let stop = StopRule {
        max_discards: 10,
        max_particles: Some(n),
    };
    // The whole run, untimed inside (reading the clock per disk costs as much as a disk here).
    let mut best_total = f64::INFINITY;
    for _ in 0..5 {
        let start = Instant::now();
        let packing = deposit(
            &mut RollingDeposition::default(),
            &box_spec,
            draws(Grading::preset("A").unwrap(), 1, box_spec.width),
            &stop,
        )
        .expect("deposition runs");
        best_total = best_total.min(start.elapsed().as_secs_f64());
        assert_eq!(packing.particles.len(), n, "the box is tall enough");
    }
    // Each disk's least time over five identical runs.
    let mut least: Vec<(f64, usize)> = Vec::new();
    for _ in 0..5 {
        let mut timed = TrialClock::default();
        timed.deposit(
            box_spec,
            draws(Grading::preset("A").unwrap(), 1, box_spec.width),
            &stop,
        );
        if least.is_empty() {
            least = timed
                .per_disk
                .iter()
                .map(|(t, e)| (t.as_secs_f64(), *e))
                .collect();
        }
        for (l, (t, _)) in least.iter_mut().zip(&timed.per_disk) {
            l.0 = l.0.min(t.as_secs_f64());
        }
    }
    let tenth = n / 10;
    let slice = |b: usize| {
        let s = &least[b * tenth..(b + 1) * tenth];
        let t: f64 = s.iter().map(|(t, _)| t).sum();
        let e: usize = s.iter().map(|(_, e)| *e).sum();
        (t / s.len() as f64, e as f64 / s.len() as f64)
    };
    let tenths: Vec<(f64, f64)> = (0..10).map(slice).collect();
    let settle: f64 = least.iter().map(|(t, _)| t).sum();
    println!(
        "rolling, wide box {} x {} mm, grading A, seed 1: {n} disks in {:.3} s (best of 5 runs) = {:.0} disks/s; {:.0} disks/s in the trials alone",
        box_spec.width,
        box_spec.height,
        best_total,
        n as f64 / best_total,
        n as f64 / settle,
    );
    println!(
        "  per disk in each tenth (least of 5 runs): {}",
        tenths
            .iter()
            .map(|(t, e)| format!("{:.2} µs ({:.2} events)", t * 1e6, e))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "  last 10 % / first 10 %: {:.2} per disk, {:.2} per event",
        tenths[9].0 / tenths[0].0,
        (tenths[9].0 / tenths[9].1) / (tenths[0].0 / tenths[0].1)
    );
}

/// Disks off the floor that the supports beside a support straight below would not hold up: an
/// unstable balance on a crest (or no support at all, which `unsupported_disks` counts too).
fn crest_balanced(packing: &Packing, tolerance: Mm) -> usize {
    let disks = packing.disks();
    disks
        .iter()
        .enumerate()
        .filter(|(i, d)| {
            let mut angles = support_angles(d, &disks[..*i], &packing.box_spec, tolerance);
            // Straight below, as `holds_up` counts it.
            angles.retain(|a| a.abs() > 1e-9);
            d.y - d.r > tolerance && !holds_up(&angles)
        })
        .count()
}

#[derive(Default)]
struct Tally {
    packings: usize,
    disks: usize,
    max_overlap: f64,
    outside: usize,
    unsupported: usize,
    crest: usize,
    events: usize,
    max_events: usize,
}

impl Tally {
    fn add(&mut self, packing: &Packing, timed: &TrialClock, from: usize) {
        let g = check_geometry(packing, 1e-9);
        self.packings += 1;
        self.disks += packing.particles.len();
        self.max_overlap = self.max_overlap.max(g.max_overlap);
        self.outside += usize::from(g.max_outside > 1e-9);
        self.unsupported += unsupported_disks(packing, 1e-9).len();
        self.crest += crest_balanced(packing, 1e-9);
        for (_, e) in &timed.per_disk[from..] {
            self.events += e;
            self.max_events = self.max_events.max(*e);
        }
    }

    fn line(&self, label: &str) -> String {
        format!(
            "rolling, {label}: {} packings, {} disks; max overlap {:.2e} mm; {} packings with a disk outside the box; \
             {} unsupported (1e-9 mm); {} balanced on one support; {:.2} events per trial, at most {}",
            self.packings,
            self.disks,
            self.max_overlap,
            self.outside,
            self.unsupported,
            self.crest,
            self.events as f64 / self.disks.max(1) as f64,
            self.max_events
        )
    }
}

fn exactness(seeds: u64) {
    let paper = BoxSpec::default();
    let wide = BoxSpec {
        width: 5_000.0,
        height: 500.0,
        overfill: 10.0,
    };
    for (label, box_spec, seeds) in [
        ("paper box", paper, seeds),
        ("5000 x 500 mm box", wide, (seeds / 20).max(2)),
    ] {
        for preset in PRESETS {
            let mut tally = Tally::default();
            let mut timed = TrialClock::default();
            for seed in 1..=seeds {
                let from = timed.per_disk.len();
                let packing = timed.deposit(
                    box_spec,
                    draws(Grading::preset(preset).unwrap(), seed, box_spec.width),
                    &StopRule::default(),
                );
                tally.add(&packing, &timed, from);
            }
            println!("{}", tally.line(&format!("{label}, preset {preset}")));
        }
    }
}

fn monodisperse(seeds: u64) {
    let grading = Grading {
        name: "d20".into(),
        description: Some("equal disks, d = 20 mm".into()),
        classes: vec![SizeClass {
            diameter: 20.0,
            percent: 100.0,
        }],
    };
    let box_spec = BoxSpec {
        width: 500.0,
        height: 300.0,
        overfill: 10.0,
    };
    // Two diameters from the walls and the floor, two below H.
    let window = Window {
        x0: 40.0,
        y0: 40.0,
        x1: 460.0,
        y1: 260.0,
    };
    let mut tally = Tally::default();
    let mut timed = TrialClock::default();
    let (mut sum, mut sum2, mut coincident, mut closest) = (0.0, 0.0, 0, f64::INFINITY);
    let mut coordination = 0.0;
    for seed in 1..=seeds {
        let from = timed.per_disk.len();
        let packing = timed.deposit(
            box_spec,
            draws(grading.clone(), seed, box_spec.width),
            &StopRule::default(),
        );
        tally.add(&packing, &timed, from);
        let disks: Vec<Disk> = packing.disks();
        for (i, a) in disks.iter().enumerate() {
            for b in &disks[..i] {
                let d = a.centre_distance(b);
                closest = closest.min(d);
                coincident += usize::from(d < 1e-6);
            }
        }
        coordination += analyze_detected(&packing, &window, 1e-9)
            .expect("window holds disks")
            .coordination_number;
        let phi = void_ratio(&packing, &window).expect("window holds disks");
        let solid = phi.solid_area / phi.window_area;
        sum += solid;
        sum2 += solid * solid;
    }
    let k = seeds as f64;
    let mean = sum / k;
    let sd = (sum2 / k - mean * mean).max(0.0).sqrt();
    println!("{}", tally.line("equal disks d = 20 mm, 500 x 300 mm box"));
    println!(
        "rolling, equal disks: {coincident} coincident pairs, closest centres {closest:.12} mm (a diameter is 20); \
         solid fraction of the window [40, 460] x [40, 260] mm: {mean:.4} ± {sd:.4} (sd over {seeds} seeds; published ≈ 0.82); \
         coordination number (contacts within 1e-9 mm) {:.3}",
        coordination / k
    );
}
