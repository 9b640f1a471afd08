//! Accuracy on identical piles (report part 2): each disk of a `rolling` packing — exact
//! frictionless deposition, the ground truth — is placed again by another method on that
//! packing's own earlier disks, from the same drop point, and its distance from the rolling rest
//! is that method's error on that disk. Replaying on one pile makes the two methods answer the
//! same question, so the chaotic divergence of two whole runs drops out.
//!
//! Each error above [`ACCURACY_DISTANCE`] (a tenth of the paper's grid step) is put in one class,
//! tested in this order:
//! - **lid** (the envelope only): the rolling rest lies below the pile's highest boundary line at
//!   its x, in the space under an overhang that the paper's line covers with a lid (Fig. 14), or
//!   the envelope's rest is a disk its supports cannot hold up;
//! - **unstable balance** (rapier): the method's rest is on a crest, a balance any disturbance
//!   topples ([`crest_nudge_direction`]), or the disk reached the top of a disk, a tie that the
//!   exact walk breaks by its rule and the solver by rounding, so the two rolled off it to
//!   opposite sides (both rests touch it, one either side; or it landed within 0.05 mm of that
//!   top); the envelope's walk never stops on a peak of its line;
//! - **grid** (the envelope): the drop point lands near the top of a disk and snapping it to the
//!   grid put the walk's start on the other side of the peak, or both rests touch the same
//!   supports (the same valley, apart by the grid);
//! - **soft contact** (rapier): the exact rest is jammed between two nearly opposite side
//!   contacts, a slot the soft contacts let the disk squeeze through, or both rests touch the same
//!   supports (the same valley, apart by the solver's soft contacts and settle tolerance);
//! - **different valley**: anything else, the method and the exact walk chose different rest
//!   points.

use serde::Serialize;

use super::stats::{quantile, sorted};
use crate::analysis::boundary_contacts;
use crate::deposition::{
    crest_nudge_direction, downhill_step, grid_limits, highest_boundary_line, replay, start_index,
    Deposition, Method, Pile, StrategyKind,
};
use crate::error::Result;
use crate::geometry::Disk;
use crate::packing::{BoxSpec, ContactTarget, Packing};
use crate::validate::{holds_up, jams, support_angles};
use crate::Mm;

/// Agreement within the paper's grid step, mm: the coarser of the two shares reported.
pub(crate) const AGREEMENT_DISTANCE: Mm = 0.5;

/// Accurate: within this distance of the rolling rest, mm (a tenth of the grid step); every
/// larger error is classified.
pub const ACCURACY_DISTANCE: Mm = 0.05;

/// Supports within this gap count for the classification, mm: the envelope's second support can
/// be this far off (see `analysis::default_contact_tolerance`).
const SUPPORT_TOLERANCE: Mm = 0.5;

/// Why a method's rest differs from the rolling rest.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Disagreement {
    /// Under the highest boundary line, in the space the paper's lid covers (Fig. 14), or an
    /// envelope rest its supports cannot hold up.
    Lid,
    /// On a crest or a disk's top, a balance the method and the exact walk broke to opposite
    /// sides (rapier).
    UnstableBalance,
    /// The envelope's grid snap moved the walk's start past a peak, or the two rests share
    /// their supports.
    Grid,
    /// Rapier's soft contacts let the disk squeeze through a jam, or the two rests share their
    /// supports.
    SoftContact,
    /// Anything else: the method and the exact walk chose different rest points.
    DifferentValley,
}

impl Disagreement {
    /// Every class, in the order they are tested.
    pub const ALL: [Disagreement; 5] = [
        Disagreement::Lid,
        Disagreement::UnstableBalance,
        Disagreement::Grid,
        Disagreement::SoftContact,
        Disagreement::DifferentValley,
    ];

    /// The class as the report and its gallery name it, phrased so that a reader can guess the
    /// cause (the JSON keeps the kebab-case key).
    pub fn label(self) -> &'static str {
        match self {
            Disagreement::Lid => "lid (under an overhang, Fig. 14)",
            Disagreement::UnstableBalance => "unstable balance",
            Disagreement::Grid => "grid snap (crest tie or same valley)",
            Disagreement::SoftContact => "soft contact",
            Disagreement::DifferentValley => "different valley",
        }
    }
}

/// Which way is downhill at the start, −1 (left), +1 (right) or 0 (neither), for the exact drop
/// point (`None`) or the envelope's snapped grid start (`Some(dx)`), a wall counting as uphill.
fn first_step(pile: &[Disk], box_spec: &BoxSpec, r: Mm, drop_x: Mm, grid: Option<Mm>) -> i64 {
    let (x, h, lo, hi) = match grid {
        Some(dx) => match grid_limits(box_spec, r, dx) {
            Some(limits) => (
                start_index(drop_x, dx, limits) as f64 * dx,
                dx,
                limits.0 as f64 * dx,
                limits.1 as f64 * dx,
            ),
            None => return 0,
        },
        None => (
            box_spec.clamp_to_walls(drop_x, r),
            1e-6,
            r,
            box_spec.width - r,
        ),
    };
    let line = |x: Mm| {
        if x < lo - 1e-12 || x > hi + 1e-12 {
            f64::INFINITY
        } else {
            highest_boundary_line(pile, r, x)
        }
    };
    downhill_step(line(x - h), line(x), line(x + h))
}

/// Contacts of the exact rest within this gap count for the jam test, mm.
const JAM_TOLERANCE: Mm = 1e-6;

/// Whether the two rests touch one pile disk below both of them on opposite sides of its top:
/// the disk reached that support's crest, a tie, and the two methods rolled off it to different
/// sides.
fn rolled_off_opposite_sides(rest: &Disk, rolling: &Disk, pile: &[Disk]) -> bool {
    pile.iter().any(|k| {
        rest.gap(k) < SUPPORT_TOLERANCE
            && rolling.gap(k) < SUPPORT_TOLERANCE
            && k.y < rest.y.min(rolling.y)
            && (rest.x - k.x) * (rolling.x - k.x) < 0.0
    })
}

/// Whether a disk of radius `r` dropped at `drop_x` first lands within [`ACCURACY_DISTANCE`] of
/// the top of a pile disk: a tie (the balance on a crest) that the exact walk breaks by its rule
/// and a solver by its rounding and soft contacts, so the two may roll off to different sides.
fn dropped_on_a_crest(pile: &Pile, r: Mm, drop_x: Mm) -> bool {
    let x = pile.box_spec.clamp_to_walls(drop_x, r);
    pile.first_contact_below(r, x, f64::INFINITY)
        .is_some_and(|(_, k)| (pile.disks()[k].x - x).abs() < ACCURACY_DISTANCE)
}

/// Which supports touch `disk` within the tolerance: pile indices, then the box's.
fn supports(disk: &Disk, pile: &[Disk], box_spec: &BoxSpec) -> Vec<ContactTarget> {
    let disks = pile
        .iter()
        .enumerate()
        .filter(|(_, k)| disk.gap(k) < SUPPORT_TOLERANCE)
        .map(|(i, _)| ContactTarget::Particle(i));
    let walls = boundary_contacts(disk, box_spec)
        .into_iter()
        .filter(|c| c.1 < SUPPORT_TOLERANCE)
        .map(|c| c.0);
    disks.chain(walls).collect()
}

/// Classifies the error of `method`'s rest of one disk dropped at `drop_x` on `pile` against the
/// rolling rest; `dx` is the envelope's grid.
pub(crate) fn classify(
    method: StrategyKind,
    rest: &Disk,
    rolling: &Disk,
    pile: &Pile,
    drop_x: Mm,
    dx: Mm,
) -> Disagreement {
    let (disks, box_spec) = (pile.disks(), &pile.box_spec);
    let envelope = method.method() == Method::Envelope;
    if envelope {
        let line = highest_boundary_line(disks, rolling.r, rolling.x);
        let held = holds_up(&support_angles(rest, disks, box_spec, SUPPORT_TOLERANCE));
        if rolling.y < line - SUPPORT_TOLERANCE || !held {
            return Disagreement::Lid;
        }
    }
    // The envelope's walk never stops on a crest (a peak of its line); its rests have a
    // second support only within the grid, which the crest test would read as creeping.
    if !envelope
        && (crest_nudge_direction(rest, pile).is_some() || dropped_on_a_crest(pile, rest.r, drop_x))
    {
        return Disagreement::UnstableBalance;
    }
    if envelope {
        let exact = first_step(disks, box_spec, rolling.r, drop_x, None);
        let snapped = first_step(disks, box_spec, rolling.r, drop_x, Some(dx));
        if exact * snapped < 0 {
            return Disagreement::Grid;
        }
    }
    if !envelope && rolled_off_opposite_sides(rest, rolling, disks) {
        return Disagreement::UnstableBalance;
    }
    if !envelope && jams(&support_angles(rolling, disks, box_spec, JAM_TOLERANCE)) {
        // The exact rest is jammed in a slot the soft contacts let the disk squeeze through.
        return Disagreement::SoftContact;
    }
    if supports(rest, disks, box_spec) == supports(rolling, disks, box_spec) {
        return if envelope {
            Disagreement::Grid
        } else {
            Disagreement::SoftContact
        };
    }
    Disagreement::DifferentValley
}

/// One disk of a replay: the method's rest and the reference's (the file's).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReplayedDisk {
    /// The method that replayed the disk.
    pub method: StrategyKind,
    /// Position of the packing's grading in the scenario's list.
    pub grading_index: usize,
    /// The pcg seed of the packing.
    pub seed: u64,
    /// Index in the reference packing.
    pub particle: usize,
    /// Its trial in the draw sequence.
    pub draw: usize,
    /// Distance between the method's rest and the reference's, mm.
    pub distance: Mm,
    /// The method's rest and the reference's (the rolling rest when classified).
    pub rest: Disk,
    /// The disk where the reference packing has it.
    pub reference: Disk,
    /// Why the method missed the rolling rest by more than [`ACCURACY_DISTANCE`]; `None` when it
    /// did not, or when the reference is not a rolling packing.
    pub class: Option<Disagreement>,
}

/// The replay of `packing` (the reference) by `strategy` (which is `method`), disk by disk; with
/// `classify_errors` (a rolling reference) each error is classified. `dx` is the envelope's grid.
pub(crate) fn replay_classified(
    strategy: &mut dyn Deposition,
    method: StrategyKind,
    packing: &Packing,
    classify_errors: bool,
    dx: Mm,
    grading_index: usize,
    seed: u64,
) -> Result<Vec<ReplayedDisk>> {
    let report = replay(strategy, packing)?;
    let disks = packing.disks();
    let mut pile = Pile::empty(packing.box_spec);
    let mut out = Vec::with_capacity(disks.len());
    for (i, d) in report.disks.iter().enumerate() {
        let reference = disks[i];
        let rest = Disk::new(reference.x + d.dx, reference.y + d.dy, reference.r);
        let drop_x = packing.particles[i].drop_x;
        let class = (classify_errors && d.distance > ACCURACY_DISTANCE)
            .then(|| classify(method, &rest, &reference, &pile, drop_x, dx));
        out.push(ReplayedDisk {
            method,
            grading_index,
            seed,
            particle: i,
            draw: packing.particles[i].draw,
            distance: d.distance,
            rest,
            reference,
            class,
        });
        pile.push(reference);
    }
    Ok(out)
}

/// Agreement over many replayed disks.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AgreementSummary {
    /// Number of disks replayed.
    pub disks: usize,
    /// Share of them within 0.5 mm (the paper's grid step) of the reference rest, 0–1.
    pub within_0_5_mm: f64,
    /// Share of them within [`ACCURACY_DISTANCE`] (0.05 mm) of the reference rest, 0–1.
    pub within_0_05_mm: f64,
    /// Distance quantiles, mm: median, 95 %, 99 %, max.
    pub median: Mm,
    /// 95 % quantile of the distance, mm.
    pub p95: Mm,
    /// 99 % quantile of the distance, mm.
    pub p99: Mm,
    /// Largest distance, mm.
    pub max: Mm,
    /// Counts of distances in [0, 0.05], (0.05, 0.5], (0.5, 5], (5, 50], (50, ∞) mm: the same
    /// closed upper edges as the "within" fractions.
    pub histogram: [usize; 5],
    /// Disagreements per class, in [`Disagreement::ALL`] order.
    pub classes: Vec<(Disagreement, usize)>,
}

/// Upper edges of the distance histogram, mm.
pub(crate) const DISTANCE_EDGES: [Mm; 4] = [0.05, 0.5, 5.0, 50.0];

impl AgreementSummary {
    /// The agreement of `disks`: the shares, quantiles, histogram and class counts.
    pub fn of(disks: &[ReplayedDisk]) -> AgreementSummary {
        let n = disks.len().max(1) as f64;
        let d = sorted(disks.iter().map(|d| d.distance));
        let mut histogram = [0; 5];
        for &x in &d {
            histogram[DISTANCE_EDGES.iter().take_while(|&&e| x > e).count()] += 1;
        }
        let classes = Disagreement::ALL
            .iter()
            .map(|&c| (c, disks.iter().filter(|d| d.class == Some(c)).count()))
            .collect();
        AgreementSummary {
            disks: disks.len(),
            within_0_5_mm: d.iter().filter(|&&x| x <= AGREEMENT_DISTANCE).count() as f64 / n,
            within_0_05_mm: d.iter().filter(|&&x| x <= ACCURACY_DISTANCE).count() as f64 / n,
            median: quantile(&d, 0.5),
            p95: quantile(&d, 0.95),
            p99: quantile(&d, 0.99),
            max: d.last().copied().unwrap_or(0.0),
            histogram,
            classes,
        }
    }
}
