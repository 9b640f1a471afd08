//! The moving pile's deepest overlap, void ratio and cost under other contact settings, on the
//! paper's box: A, B and C, seeds 1–20, μ = 0, 0.2 and 0.5 (the table of `docs/rapier.md`,
//! "The moving pile's overlaps").
//!
//! `cargo run --release --example moving_pile_contacts [SETTING…]` with settings among
//! `default` (dt 1/480 s, 4 substeps, contacts 960 Hz), `substeps8`, `hz1920` and
//! `dt960-hz1920`, all four by default (about 20 minutes on one core), or `hz3840-substeps8`. Prints one line a pile,
//! then one a setting and μ.

use grainpack::prelude::*;
use grainpack::validate::check;

/// CPU seconds of this thread: load on the other core moves it far less than wall time.
fn thread_cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes the time into the local timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

fn main() -> Result<()> {
    let mut settings: Vec<String> = std::env::args().skip(1).collect();
    if settings.is_empty() {
        settings = ["default", "substeps8", "hz1920", "dt960-hz1920"]
            .map(String::from)
            .to_vec();
    }
    let box_spec = BoxSpec::default();
    // Void ratio below 100 mm: the top layer, whose disk count varies, left out.
    let window = Window {
        x0: 0.0,
        y0: 0.0,
        x1: box_spec.width,
        y1: 100.0,
    };
    println!("setting\tmu\tgrading\tseed\tdisks\tdeepest_overlap_mm\tvoid_ratio\tcpu_s");
    let mut summary = Vec::new();
    for setting in &settings {
        for mu in [0.0, 0.2, 0.5] {
            let mut params = StrategyParams::default();
            params.rigid_body.friction = mu;
            match setting.as_str() {
                "default" => {}
                "substeps8" => params.rigid_body.substeps = 8,
                "hz1920" => params.rigid_body.contact_hz = 1920.0,
                "dt960-hz1920" => {
                    params.rigid_body.dt = 1.0 / 960.0;
                    params.rigid_body.contact_hz = 1920.0;
                }
                "hz3840-substeps8" => {
                    params.rigid_body.contact_hz = 3840.0;
                    params.rigid_body.substeps = 8;
                }
                other => {
                    eprintln!("error: unknown setting {other:?}");
                    std::process::exit(2);
                }
            }
            let (mut deepest, mut over, mut voids, mut cpu) = (0.0f64, 0, Vec::new(), 0.0);
            for grading in ["A", "B", "C"] {
                for seed in 1..=20 {
                    let mut strategy = StrategyKind::RapierDynamic.build(&params)?;
                    let draws = DrawSource::new(
                        Grading::preset(grading).expect("a preset"),
                        Seed::Pcg(seed),
                        box_spec.width,
                    )?;
                    let start = thread_cpu_seconds();
                    let packing = deposit(&mut strategy, &box_spec, draws, &StopRule::default())?;
                    let seconds = thread_cpu_seconds() - start;
                    let overlap = check(&packing, 0.0)?.geometry.max_overlap;
                    let e = analyze(&packing, &window, 0.05)?.void_ratio;
                    println!(
                        "{setting}\t{mu}\t{grading}\t{seed}\t{}\t{overlap:.6}\t{e:.5}\t{seconds:.3}",
                        packing.particles.len()
                    );
                    deepest = deepest.max(overlap);
                    over += usize::from(overlap > 0.05);
                    voids.push(e);
                    cpu += seconds;
                }
            }
            let n = voids.len() as f64;
            let mean = voids.iter().sum::<f64>() / n;
            summary.push(format!(
                "{setting:<13} μ {mu:<3}: deepest overlap {deepest:.4} mm, {over} of {n} piles above 0.05 mm, mean void ratio {mean:.4}, {:.2} s CPU a pile",
                cpu / n
            ));
        }
    }
    for line in summary {
        println!("{line}");
    }
    Ok(())
}
