//! The boundary effect (report part 6), the paper's open question: how many particles make the
//! walls negligible?
//!
//! For each box width the void ratio is measured in the whole box and in its interior (the box
//! less a band at each wall, full height H). The interior of the widest box is the bulk value,
//! free of side walls but with the same floor and top as every box. The wall effect at width B
//! is the distance of the whole box's mean void ratio from the bulk value; it is negligible once
//! it falls below the seed-to-seed standard deviation of the whole box's void ratio at B, and the
//! report gives the particle count from which on it stays so.
//!
//! The rigid-body runs may use a cheaper solver setting than the ensemble (`boundary.solver`):
//! a void ratio does not need the 0.02 mm one-step accuracy of the defaults.
//!
//! The paper's stop rule (10 discards) is scaled with the width (10 × B / 250 mm): with a fixed
//! count a wide box stops as soon as a few local heaps reach H + ΔH, half empty elsewhere, and
//! the study would measure that instead of the walls.
//!
//! ## References
//! Konishi (1971) §5 (the boundary effect and the number of particles it asks for).

use rayon::prelude::*;
use serde::Serialize;

use super::ensemble::make_packing;
use super::progress::Progress;
use super::scenario::{Scenario, SolverSetting};
use super::stats::Summary;
use crate::analysis::{void_ratio, Window};
use crate::deposition::StopRule;
use crate::deposition::StrategyKind;
use crate::error::Result;
use crate::packing::{scaled_discards, BoxSpec};
use crate::rng::Seed;
use crate::Mm;

/// One width of the study, for one strategy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoundaryRow {
    /// The strategy that made the packings.
    pub strategy: StrategyKind,
    /// Box width B, mm.
    pub width: Mm,
    /// Particles per packing, over the seeds.
    pub particles: Summary,
    /// Void ratio of the interior [band, B − band] × [0, H].
    pub interior: Summary,
    /// Void ratio of the whole box [0, B] × [0, H].
    pub whole_box: Summary,
    /// |mean whole-box void ratio − the bulk value (interior of the widest box)|; `None` for a
    /// strategy not run at the widest width (`strategy_widths`), which has no bulk value.
    pub wall_effect: Option<f64>,
    /// wall_effect below the whole box's standard deviation.
    pub negligible: Option<bool>,
}

/// The study, and per strategy the first width (and its mean particle count) at which the wall
/// effect is negligible.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoundaryStudy {
    /// The study's grading label.
    pub grading: String,
    /// Width of the band left out at each wall for the interior window, mm.
    pub wall_band: Mm,
    /// The rigid-body runs' time step and contact stiffness, when not the strategies' defaults.
    pub solver: Option<String>,
    /// One row per strategy and width, widths ascending within each strategy.
    pub rows: Vec<BoundaryRow>,
    /// (strategy, width, mean particles) for each strategy run at the widest width: the narrowest
    /// width from which on every wider box's wall effect is negligible (the widest itself may be
    /// it); `None` when not even the widest is.
    pub threshold: Vec<(StrategyKind, Option<Mm>, Option<f64>)>,
}

/// Runs the study as the progress phase `boundary` (one unit per packing).
pub fn run_boundary(scenario: &Scenario, progress: &Progress) -> Result<BoundaryStudy> {
    let settings = &scenario.boundary;
    let grading = scenario.grading(&settings.grading)?;
    let stop_rule = |width: Mm| StopRule {
        max_discards: scaled_discards(scenario.max_discards, scenario.box_spec.width, width),
        max_particles: None,
    };
    let tasks: Vec<(StrategyKind, Mm, u64)> = settings
        .strategies
        .iter()
        .flat_map(|&s| {
            scenario
                .boundary_widths(s)
                .iter()
                .flat_map(move |&w| settings.seeds.seeds().map(move |seed| (s, w, seed)))
        })
        .collect();
    progress.start("boundary", tasks.len());
    let measured: Vec<(usize, f64, f64)> = tasks
        .par_iter()
        .map(|&(strategy, width, seed)| {
            let box_spec = BoxSpec {
                width,
                ..scenario.box_spec
            };
            let packing = make_packing(
                &mut strategy.build(&SolverSetting::strategy_params(settings.solver.as_ref()))?,
                &grading,
                Seed::Pcg(seed),
                &box_spec,
                &stop_rule(width),
            )?;
            let interior = Window {
                x0: settings.wall_band,
                y0: 0.0,
                x1: width - settings.wall_band,
                y1: box_spec.height,
            };
            let e_interior = void_ratio(&packing, &interior)?.void_ratio;
            let e_box = void_ratio(&packing, &Window::of_box(&box_spec))?.void_ratio;
            progress.tick();
            Ok((packing.particles.len(), e_interior, e_box))
        })
        .collect::<Result<_>>()?;
    progress.finish();
    let per_width = settings.seeds.count;
    let widest = settings.widths.last().copied();
    let mut rows = Vec::new();
    let mut threshold = Vec::new();
    // The tasks' order: strategy, then width, then seed.
    let mut chunks = measured.chunks(per_width);
    for &strategy in &settings.strategies {
        let widths = scenario.boundary_widths(strategy);
        let mut strategy_rows: Vec<BoundaryRow> = widths
            .iter()
            .zip(chunks.by_ref().take(widths.len()))
            .map(|(&width, chunk)| {
                let pick = |f: fn(&(usize, f64, f64)) -> f64| {
                    Summary::of(&chunk.iter().map(f).collect::<Vec<_>>()).expect("seeds ≥ 2")
                };
                BoundaryRow {
                    strategy,
                    width,
                    particles: pick(|m| m.0 as f64),
                    interior: pick(|m| m.1),
                    whole_box: pick(|m| m.2),
                    wall_effect: None,
                    negligible: None,
                }
            })
            .collect();
        let last = strategy_rows.last().expect("widths non-empty");
        if Some(last.width) == widest {
            let bulk = last.interior.mean;
            for row in &mut strategy_rows {
                let effect = (row.whole_box.mean - bulk).abs();
                row.wall_effect = Some(effect);
                row.negligible = Some(effect < row.whole_box.sd);
            }
            // The first width from which on every wider box is negligible too.
            let first = (0..strategy_rows.len())
                .find(|&i| {
                    strategy_rows[i..]
                        .iter()
                        .all(|r| r.negligible == Some(true))
                })
                .map(|i| (strategy_rows[i].width, strategy_rows[i].particles.mean));
            threshold.push((strategy, first.map(|f| f.0), first.map(|f| f.1)));
        }
        rows.extend(strategy_rows);
    }
    Ok(BoundaryStudy {
        grading: grading.label(),
        wall_band: settings.wall_band,
        solver: settings
            .solver
            .as_ref()
            .filter(|_| {
                settings
                    .strategies
                    .iter()
                    .any(|&s| s != StrategyKind::Envelope)
            })
            .map(|s| s.label()),
        rows,
        threshold,
    })
}
