//! The one-step cross-check: any strategy places each disk of a packing, in order, on that
//! packing's own earlier disks (held fixed), from the same drop point, and the distance to where
//! the packing has it is measured.
//!
//! Two independent runs of different strategies diverge after the first disagreement (every later
//! disk lands on a different pile); replaying one disk at a time on identical piles removes that
//! chaos and shows exactly where and why the methods disagree (for the envelope against rapier:
//! mostly the paper's Fig. 14 lid, where rapier slides a disk under an overhang the envelope
//! covers). It works in both directions through [`Deposition::settle`].
//!
//! ## References
//! Konishi (1971) §2.2 (assumption 1: deposited disks do not move, which is what makes a one-disk
//! question well posed) and Fig. 14.

use serde::{Deserialize, Serialize};

use super::{Deposition, Pile, Work};
use crate::error::Result;
use crate::packing::Packing;
use crate::Mm;

/// The `format` value of replay files.
pub const REPLAY_FORMAT: &str = "grainpack-replay/1";

/// How many of the worst disks the summary lists.
const WORST_LISTED: usize = 10;

/// One replayed disk: where the strategy put it minus where the file has it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayDisk {
    /// The disk's draw index (its `draw` in the file).
    pub draw: usize,
    /// Replayed x − file x, mm.
    pub dx: Mm,
    /// Replayed y − file y, mm.
    pub dy: Mm,
    /// Distance between the two centres, mm.
    pub distance: Mm,
    /// False when the replaying strategy gave up before the disk came to rest.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub settled: bool,
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

/// Agreement over the replayed disks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplaySummary {
    /// Disks replayed.
    pub disks: usize,
    /// Fraction of disks replayed within 0.5 mm (the paper's grid step) of the file's position.
    pub within_0_5_mm: f64,
    /// Fraction within 0.05 mm.
    pub within_0_05_mm: f64,
    /// Mean distance between a replayed rest and the file's position, mm.
    pub mean_distance: Mm,
    /// The largest such distance, mm.
    pub max_distance: Mm,
    /// Disks the replaying strategy could not settle.
    pub unsettled: usize,
    /// The disks with the largest distance, worst first.
    pub worst: Vec<ReplayDisk>,
}

/// A replay: which strategy replayed which packing, per disk and in summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayReport {
    /// `grainpack-replay/1` ([`REPLAY_FORMAT`]).
    pub format: String,
    /// The replaying strategy (`rapier`, `envelope`, ...).
    pub method: String,
    /// Its parameters.
    pub parameters: serde_json::Value,
    /// The strategy that made the replayed packing.
    pub reference_method: String,
    /// Agreement over all disks.
    pub summary: ReplaySummary,
    /// In the file's deposition order.
    pub disks: Vec<ReplayDisk>,
    /// The work of all the replayed settles (not written to replay files).
    #[serde(skip)]
    pub work: Work,
}

/// Replays every disk of `packing` with `strategy` on the packing's own earlier disks.
pub fn replay(strategy: &mut dyn Deposition, packing: &Packing) -> Result<ReplayReport> {
    packing.box_spec.validate()?;
    let mut pile = Pile::empty(packing.box_spec);
    let mut disks = Vec::with_capacity(packing.particles.len());
    let mut work = Work::default();
    for p in &packing.particles {
        let rest = strategy
            .settle(&pile, p.r, p.drop_x)
            .map_err(|e| e.with_draw(p.draw))?;
        work += rest.work;
        let (dx, dy) = (rest.centre.x - p.x, rest.centre.y - p.y);
        disks.push(ReplayDisk {
            draw: p.draw,
            dx,
            dy,
            distance: dx.hypot(dy),
            settled: rest.settled,
        });
        // The file's disk, not the replayed one, joins the pile: every question is asked on the
        // file's own pile.
        pile.push(p.disk());
    }
    Ok(ReplayReport {
        format: REPLAY_FORMAT.to_string(),
        method: strategy.name().to_string(),
        parameters: strategy.parameters(),
        reference_method: packing.method.clone(),
        summary: summarise(&disks),
        disks,
        work,
    })
}

fn summarise(disks: &[ReplayDisk]) -> ReplaySummary {
    let n = disks.len();
    let fraction = |limit: Mm| {
        if n == 0 {
            1.0
        } else {
            disks.iter().filter(|d| d.distance <= limit).count() as f64 / n as f64
        }
    };
    let mut worst = disks.to_vec();
    worst.sort_by(|a, b| b.distance.total_cmp(&a.distance).then(a.draw.cmp(&b.draw)));
    worst.truncate(WORST_LISTED);
    ReplaySummary {
        disks: n,
        within_0_5_mm: fraction(0.5),
        within_0_05_mm: fraction(0.05),
        mean_distance: if n == 0 {
            0.0
        } else {
            disks.iter().map(|d| d.distance).sum::<f64>() / n as f64
        },
        max_distance: disks.iter().map(|d| d.distance).fold(0.0, f64::max),
        unsettled: disks.iter().filter(|d| !d.settled).count(),
        worst,
    }
}

impl ReplaySummary {
    /// The one-line summary the CLI prints.
    pub fn line(&self) -> String {
        format!(
            "{} disks: {:.1} % within 0.5 mm, {:.1} % within 0.05 mm, mean {} mm, max {} mm, {} unsettled",
            self.disks,
            100.0 * self.within_0_5_mm,
            100.0 * self.within_0_05_mm,
            crate::error::fixed(self.mean_distance, 3),
            crate::error::fixed(self.max_distance, 3),
            self.unsettled
        )
    }
}
