//! Speed against accuracy (report part 4): each strategy over its resolution settings, on the
//! same replayed piles, each setting a (cost, error) point.
//!
//! The piles are `rolling` packings and the error of a setting is the one-step distance of its
//! rests from the rolling rests, the exact answer on those piles: what a method costs and how far
//! from the truth it lands. Beside it, the self-convergence error (the distance to a converged
//! reference of the same method: the envelope at a much finer Δx, rapier at a much smaller time
//! step and stiffer contacts) shows what a finer setting can still change; an envelope at Δx → 0
//! converges, but to a packing that keeps its lids. Also the deepest overlap of its rests with
//! their piles. Rolling itself is one point, at error 0. The knee is
//! chosen on a deterministic cost (grid points per mm for the envelope, solver steps per disk for
//! rapier), so that the choice does not depend on the machine; the chart plots measured time.

use serde::Serialize;

use super::agreement::ACCURACY_DISTANCE;
use super::ensemble::make_packing;
use super::progress::Progress;
use super::scaling::thread_cpu_seconds;
use super::scenario::{Scenario, SolverSetting};
use super::stats::{quantile, sorted};
use crate::deposition::{
    replay, Deposition, EnvelopeDeposition, EnvelopeParams, Method, RigidBodyDeposition,
    RigidBodyParams, RollingDeposition, Work,
};
use crate::error::Result;
use crate::geometry::Disk;
use crate::packing::Packing;
use crate::rng::Seed;
use crate::Mm;

/// One setting of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepPoint {
    /// `envelope` or `rapier`.
    pub method: String,
    /// e.g. `dx 0.5 mm` or `1/480 s, 960 Hz`.
    pub setting: String,
    /// The deterministic cost the knee is chosen on.
    pub cost: f64,
    /// Median, 95 % and max one-step distance from the rolling rests, mm.
    pub median_error: Mm,
    /// 95 % quantile of that distance, mm.
    pub p95_error: Mm,
    /// Largest of that distance, mm.
    pub max_error: Mm,
    /// Share of rests within 0.05 mm of the rolling rests.
    pub within_0_05_mm: f64,
    /// 95 % one-step distance to the converged reference of the same method, mm (self-convergence;
    /// `None` for rolling).
    pub p95_self_error: Option<Mm>,
    /// The converged reference's setting (`dx 0.01 mm`); `None` for rolling.
    pub self_reference: Option<String>,
    /// Deepest overlap of a replayed disk with its pile, mm.
    pub max_overlap: Mm,
    /// Disks the setting could not settle.
    pub unsettled: usize,
    /// Whether this point is the knee of its curve.
    pub knee: bool,
    /// Whether this is the cheapest setting of its method that meets [`ERROR_TARGET`] and
    /// [`OVERLAP_BOUND`].
    pub cheapest_on_target: bool,
    /// Whether this is the strategy's default setting.
    pub default: bool,
}

/// How many times each setting's deposition is timed, in turn across the settings so that a burst
/// of load on the machine falls on all of them alike; the least time counts.
pub const TIMING_REPEATS: usize = 3;

/// A sweep's points and the time per disk of each (kept apart: machine-dependent): CPU time of
/// the depositing thread replaying the first pile, the least of [`TIMING_REPEATS`].
pub struct Sweep {
    /// One point per setting, in the report's sweep order.
    pub points: Vec<SweepPoint>,
    /// CPU seconds per disk of each point, in the order of `points`.
    pub seconds_per_disk: Vec<f64>,
}

/// Builds a fresh strategy of one sweep setting, for a timing repetition.
type Build<'a> = Box<dyn Fn() -> Result<Box<dyn Deposition>> + 'a>;

/// A setting's replay of the piles.
struct Run {
    rests: Vec<Disk>,
    /// CPU time of the replay per disk of the first pile, s.
    seconds_per_disk: f64,
    unsettled: usize,
    work: Work,
}

/// CPU time per disk of `strategy` depositing `pile` again, s.
fn time_per_disk(strategy: &mut dyn Deposition, pile: &Packing) -> Result<f64> {
    let start = thread_cpu_seconds();
    replay(strategy, pile)?;
    Ok((thread_cpu_seconds() - start) / pile.particles.len().max(1) as f64)
}

/// The rests of a replay of `piles` by `strategy`, with the time per disk on the first, the
/// unsettled count and the work.
fn rests(strategy: &mut dyn Deposition, piles: &[Packing], progress: &Progress) -> Result<Run> {
    let mut out = Vec::new();
    let mut unsettled = 0;
    let mut work = Work::default();
    let mut seconds_per_disk = f64::INFINITY;
    for (i, packing) in piles.iter().enumerate() {
        // The calling thread's CPU time, so that other threads' load stays out of the figure;
        // the replay's own bookkeeping (a pile push per disk) is the driver's too.
        let start = thread_cpu_seconds();
        let report = replay(strategy, packing)?;
        if i == 0 {
            seconds_per_disk =
                (thread_cpu_seconds() - start) / packing.particles.len().max(1) as f64;
        }
        unsettled += report.summary.unsettled;
        work += report.work;
        for (p, d) in packing.particles.iter().zip(&report.disks) {
            out.push(Disk::new(p.x + d.dx, p.y + d.dy, p.r));
        }
        progress.tick();
    }
    Ok(Run {
        rests: out,
        seconds_per_disk,
        unsettled,
        work,
    })
}

/// Deepest overlap of each replayed disk with the pile it was replayed on.
fn max_overlap(rests: &[Disk], piles: &[Packing]) -> Mm {
    let mut k = 0;
    let mut deepest: Mm = 0.0;
    for packing in piles {
        let disks = packing.disks();
        for i in 0..disks.len() {
            for pile_disk in &disks[..i] {
                deepest = deepest.max(-rests[k].gap(pile_disk));
            }
            k += 1;
        }
    }
    deepest
}

/// Median, 95 %, max distance of `rests` from `reference`, and the share within 0.05 mm.
fn errors(rests: &[Disk], reference: &[Disk]) -> (Mm, Mm, Mm, f64) {
    let d = sorted(
        rests
            .iter()
            .zip(reference)
            .map(|(a, b)| a.centre_distance(b)),
    );
    let within = d.iter().filter(|&&x| x <= ACCURACY_DISTANCE).count() as f64;
    (
        quantile(&d, 0.5),
        quantile(&d, 0.95),
        d.last().copied().unwrap_or(0.0),
        within / d.len().max(1) as f64,
    )
}

/// What a method's `cost` counts, for axis labels.
pub(crate) fn cost_unit(method: &str) -> &'static str {
    match method.parse::<Method>().ok() {
        Some(Method::Envelope) => "grid points per mm (1 / Δx)",
        Some(Method::Rapier) => "solver steps per disk",
        Some(Method::Rolling) => "events per disk",
        _ => "cost",
    }
}

/// The accuracy a setting should reach: 95 % of one-step rests within 0.05 mm of the rolling
/// rests (a tenth of the paper's grid step, the report's finer agreement threshold).
pub const ERROR_TARGET: Mm = ACCURACY_DISTANCE;

/// The deepest overlap a setting may leave, mm: the fixed pile's bound.
pub const OVERLAP_BOUND: Mm = crate::deposition::RIGID_BODY_OVERLAP_BOUND;

/// Marks the cheapest point that meets the error target and the overlap bound.
pub(crate) fn mark_cheapest_on_target(points: &mut [SweepPoint]) {
    let best = points
        .iter()
        .enumerate()
        .filter(|(_, p)| {
            p.p95_error <= ERROR_TARGET && p.max_overlap <= OVERLAP_BOUND && p.unsettled == 0
        })
        .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
        .map(|(i, _)| i);
    if let Some(i) = best {
        points[i].cheapest_on_target = true;
    }
}

/// Marks the knee of a curve of (cost, error) points: the point furthest below the chord from
/// the cheapest to the dearest point in log–log coordinates (the "kneedle" construction), if any
/// lies below it.
pub(crate) fn mark_knee(points: &mut [SweepPoint]) {
    let floor = 1e-6;
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a].cost.total_cmp(&points[b].cost));
    let xy: Vec<(f64, f64)> = order
        .iter()
        .map(|&i| {
            (
                points[i].cost.max(floor).ln(),
                points[i].p95_error.max(floor).ln(),
            )
        })
        .collect();
    if xy.len() < 3 {
        return;
    }
    let (first, last) = (xy[0], xy[xy.len() - 1]);
    let (dx, dy) = (last.0 - first.0, last.1 - first.1);
    let norm = dx.hypot(dy);
    if norm == 0.0 {
        return;
    }
    // Signed distance below the chord (positive: the curve bends towards low cost and error).
    let below = |(x, y): (f64, f64)| ((x - first.0) * dy - (y - first.1) * dx) / norm;
    let (knee, best) = xy.iter().enumerate().map(|(i, &p)| (i, below(p))).fold(
        (0, f64::NEG_INFINITY),
        |acc, (i, d)| if d > acc.1 { (i, d) } else { acc },
    );
    if best > 0.0 {
        points[order[knee]].knee = true;
    }
}

/// Runs both sweeps, and rolling, on the rolling packings of the sweep's grading and seeds, as
/// the progress phase `sweeps` (one unit per setting and pile, the references included).
pub(crate) fn run_sweep(scenario: &Scenario, progress: &Progress) -> Result<Sweep> {
    let settings = &scenario.sweep;
    let timed_settings = settings.dx.len() + settings.rapier.len() + 1;
    progress.start(
        "sweeps",
        (timed_settings + 2) * settings.seeds.count + (TIMING_REPEATS - 1) * timed_settings,
    );
    let grading = scenario.grading(&settings.grading)?;
    let stop_rule = scenario.stop_rule();
    let piles: Vec<Packing> = settings
        .seeds
        .seeds()
        .map(|seed| {
            make_packing(
                &mut RollingDeposition::default(),
                &grading,
                Seed::Pcg(seed),
                &scenario.box_spec,
                &stop_rule,
            )
        })
        .collect::<Result<_>>()?;
    // The exact answer on each pile is the rolling packing's own rest.
    let truth: Vec<Disk> = piles.iter().flat_map(|p| p.disks()).collect();
    let disks = truth.len().max(1);
    let mut points = Vec::new();
    let mut seconds_per_disk = Vec::new();

    // One point: the setting's rests against the rolling rests and against its own converged
    // reference, on the same piles.
    let mut point = |method: &str,
                     setting: String,
                     cost: f64,
                     default: bool,
                     run: Run,
                     converged: Option<(&[Disk], &str)>| {
        let (median_error, p95_error, max_error, within_0_05_mm) = errors(&run.rests, &truth);
        seconds_per_disk.push(run.seconds_per_disk);
        SweepPoint {
            method: method.into(),
            setting,
            cost,
            median_error,
            p95_error,
            max_error,
            within_0_05_mm,
            p95_self_error: converged.map(|(c, _)| errors(&run.rests, c).1),
            self_reference: converged.map(|(_, label)| label.to_string()),
            max_overlap: max_overlap(&run.rests, &piles),
            unsettled: run.unsettled,
            knee: false,
            cheapest_on_target: false,
            default,
        }
    };
    let finish = |mut curve: Vec<SweepPoint>| {
        mark_knee(&mut curve);
        mark_cheapest_on_target(&mut curve);
        curve
    };

    let envelope = |dx: Mm| EnvelopeDeposition::new(EnvelopeParams { dx });
    let reference = rests(&mut envelope(settings.dx_reference)?, &piles, progress)?.rests;
    let reference_label = format!("dx {} mm", crate::error::num(settings.dx_reference));
    let mut curve = Vec::new();
    for &dx in &settings.dx {
        let run = rests(&mut envelope(dx)?, &piles, progress)?;
        let default = dx == EnvelopeParams::default().dx;
        curve.push(point(
            Method::Envelope.name(),
            format!("dx {} mm", crate::error::num(dx)),
            1.0 / dx,
            default,
            run,
            Some((&reference, &reference_label)),
        ));
    }
    points.extend(finish(curve));

    let rigid = |s: &SolverSetting| RigidBodyDeposition::new(s.params());
    let reference = rests(&mut rigid(&settings.rapier_reference)?, &piles, progress)?.rests;
    let reference_label = settings.rapier_reference.label();
    let defaults = RigidBodyParams::default();
    let mut curve = Vec::new();
    for s in &settings.rapier {
        let run = rests(&mut rigid(s)?, &piles, progress)?;
        let p = s.params();
        let default = (p.dt - defaults.dt).abs() < 1e-12 && p.contact_hz == defaults.contact_hz;
        let cost = run.work.steps as f64 / disks as f64;
        curve.push(point(
            Method::Rapier.name(),
            s.label(),
            cost,
            default,
            run,
            Some((&reference, &reference_label)),
        ));
    }
    points.extend(finish(curve));

    // Rolling on its own piles: the reference itself, timed; its cost is events per disk.
    let run = rests(&mut RollingDeposition::default(), &piles, progress)?;
    let cost = run.work.events as f64 / disks as f64;
    points.push(point(
        Method::Rolling.name(),
        "exact".into(),
        cost,
        true,
        run,
        None,
    ));

    // The accuracy pass timed each setting once; the further repetitions go round the settings
    // in turn on the first pile, each from a fresh strategy, and the least time stands.
    let builders: Vec<Build<'_>> =
        settings
            .dx
            .iter()
            .map(|&dx| {
                Box::new(move || Ok(Box::new(envelope(dx)?) as Box<dyn Deposition>)) as Build<'_>
            })
            .chain(settings.rapier.iter().map(|s| {
                Box::new(move || Ok(Box::new(rigid(s)?) as Box<dyn Deposition>)) as Build<'_>
            }))
            .chain(std::iter::once(Box::new(|| {
                Ok(Box::new(RollingDeposition::default()) as Box<dyn Deposition>)
            }) as Build<'_>))
            .collect();
    debug_assert_eq!(builders.len(), seconds_per_disk.len());
    if let Some(first) = piles.first() {
        for _ in 1..TIMING_REPEATS {
            for (build, best) in builders.iter().zip(seconds_per_disk.iter_mut()) {
                *best = best.min(time_per_disk(build()?.as_mut(), first)?);
                progress.tick();
            }
        }
    }
    progress.finish();
    Ok(Sweep {
        points,
        seconds_per_disk,
    })
}
