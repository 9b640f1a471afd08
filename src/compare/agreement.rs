//! One-step agreement on identical piles (report part 2): each disk of a packing is placed again
//! by the other strategy on that packing's own earlier disks, from the same drop point, so the
//! two methods answer the same question and their chaotic divergence over a whole run drops out.
//!
//! Each disagreement (rest positions more than 0.5 mm apart, the paper's grid step) is put in one
//! class, tested in this order:
//! - **under an overhang (lid)**: the rigid-body rest lies below the pile's highest boundary line
//!   at its x, in the space under an overhang that the paper's line covers with a lid (Fig. 14),
//!   or the envelope's rest is a disk its supports cannot hold up;
//! - **grid: snapped across a peak**: the drop point lands near the top of a disk, and snapping it
//!   to the grid put the envelope's start on the other side of the peak, so the walk goes
//!   downhill the other way from the fall;
//! - **grid error**: both rests touch the same supports — the same valley, apart only by the
//!   grid (or the solver's settling tolerance);
//! - **wall**: either rest touches a wall (mostly rapier balancing a disk on the top of a
//!   same-size disk at the wall: the wall rule puts both at x = r exactly, a perfect but unstable
//!   column, where the envelope's walk rolls off);
//! - **different valley**: anything else, the walk and the fall chose different rest points.

use serde::Serialize;

use super::stats::{quantile, sorted};
use crate::analysis::boundary_contacts;
use crate::deposition::{
    downhill_step, grid_limits, highest_boundary_line, replay, start_index, Deposition,
};
use crate::error::Result;
use crate::geometry::Disk;
use crate::packing::{BoxSpec, ContactTarget, Packing};
use crate::validate::{holds_up, support_angles};
use crate::Mm;

/// Disagreement: rests further apart than this, mm (the paper's grid step).
pub const AGREEMENT_DISTANCE: Mm = 0.5;

/// Supports within this gap count for the classification, mm: the envelope's second support can
/// be this far off (see `analysis::default_contact_tolerance`).
const SUPPORT_TOLERANCE: Mm = 0.5;

/// Why two rest positions differ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Disagreement {
    UnderOverhang,
    SnappedAcrossPeak,
    GridError,
    Wall,
    DifferentValley,
}

impl Disagreement {
    pub const ALL: [Disagreement; 5] = [
        Disagreement::UnderOverhang,
        Disagreement::SnappedAcrossPeak,
        Disagreement::GridError,
        Disagreement::Wall,
        Disagreement::DifferentValley,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Disagreement::UnderOverhang => "under an overhang (the paper's lid)",
            Disagreement::SnappedAcrossPeak => "grid: drop point snapped across a peak",
            Disagreement::GridError => "grid error (same valley)",
            Disagreement::Wall => "wall",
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

fn touches_wall(disk: &Disk, box_spec: &BoxSpec) -> bool {
    boundary_contacts(disk, box_spec)
        .iter()
        .any(|c| c.0 != ContactTarget::Floor && c.1 < SUPPORT_TOLERANCE)
}

/// Classifies the disagreement between the envelope's rest and the rigid body's rest of one disk
/// dropped at `drop_x` on `pile`; `dx` is the envelope's grid.
pub fn classify(
    envelope: &Disk,
    rigid: &Disk,
    pile: &[Disk],
    box_spec: &BoxSpec,
    drop_x: Mm,
    dx: Mm,
) -> Disagreement {
    let line = highest_boundary_line(pile, rigid.r, rigid.x);
    let envelope_held = holds_up(&support_angles(envelope, pile, box_spec, SUPPORT_TOLERANCE));
    if rigid.y < line - SUPPORT_TOLERANCE || !envelope_held {
        return Disagreement::UnderOverhang;
    }
    let exact = first_step(pile, box_spec, rigid.r, drop_x, None);
    let snapped = first_step(pile, box_spec, rigid.r, drop_x, Some(dx));
    if exact * snapped < 0 {
        return Disagreement::SnappedAcrossPeak;
    }
    if supports(envelope, pile, box_spec) == supports(rigid, pile, box_spec) {
        return Disagreement::GridError;
    }
    if touches_wall(envelope, box_spec) || touches_wall(rigid, box_spec) {
        return Disagreement::Wall;
    }
    Disagreement::DifferentValley
}

/// One disk of a replay with both rests.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReplayedDisk {
    pub grading_index: usize,
    pub seed: u64,
    /// Index in the reference packing.
    pub particle: usize,
    /// Its trial in the draw sequence.
    pub draw: usize,
    pub distance: Mm,
    /// The envelope's and the rigid body's rest.
    pub envelope: Disk,
    pub rigid: Disk,
    pub class: Option<Disagreement>,
}

/// The replay of one packing by the other strategy, classified disk by disk.
/// `reference_is_envelope`: the packing is the envelope's and `strategy` the rigid body; `dx` is
/// the envelope's grid spacing, whichever side it is on.
pub fn replay_classified(
    strategy: &mut dyn Deposition,
    packing: &Packing,
    reference_is_envelope: bool,
    dx: Mm,
    grading_index: usize,
    seed: u64,
) -> Result<Vec<ReplayedDisk>> {
    let report = replay(strategy, packing)?;
    let disks = packing.disks();
    Ok(report
        .disks
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let file = disks[i];
            let replayed = Disk::new(file.x + d.dx, file.y + d.dy, file.r);
            let (envelope, rigid) = if reference_is_envelope {
                (file, replayed)
            } else {
                (replayed, file)
            };
            let drop_x = packing.particles[i].drop_x;
            let class = (d.distance > AGREEMENT_DISTANCE).then(|| {
                classify(
                    &envelope,
                    &rigid,
                    &disks[..i],
                    &packing.box_spec,
                    drop_x,
                    dx,
                )
            });
            ReplayedDisk {
                grading_index,
                seed,
                particle: i,
                draw: packing.particles[i].draw,
                distance: d.distance,
                envelope,
                rigid,
                class,
            }
        })
        .collect())
}

/// Agreement over many replayed disks.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AgreementSummary {
    pub disks: usize,
    pub within_0_5_mm: f64,
    pub within_0_05_mm: f64,
    /// Distance quantiles, mm: median, 90 %, 99 %, max.
    pub median: Mm,
    pub p90: Mm,
    pub p99: Mm,
    pub max: Mm,
    /// Counts of distances in [0, 0.05], (0.05, 0.5], (0.5, 5], (5, 50], (50, ∞) mm: the same
    /// closed upper edges as the "within" fractions.
    pub histogram: [usize; 5],
    /// Disagreements per class, in [`Disagreement::ALL`] order.
    pub classes: Vec<(Disagreement, usize)>,
}

/// Upper edges of the distance histogram, mm.
pub const DISTANCE_EDGES: [Mm; 4] = [0.05, 0.5, 5.0, 50.0];

impl AgreementSummary {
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
            within_0_05_mm: d.iter().filter(|&&x| x <= 0.05).count() as f64 / n,
            median: quantile(&d, 0.5),
            p90: quantile(&d, 0.9),
            p99: quantile(&d, 0.99),
            max: d.last().copied().unwrap_or(0.0),
            histogram,
            classes,
        }
    }
}
