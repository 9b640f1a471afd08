//! `report.md`: the comparison report a user reads and cites.

use std::fmt::Write;

use crate::compare::agreement::{Disagreement, ACCURACY_DISTANCE, DISTANCE_EDGES};
use crate::compare::stats::Summary;
use crate::compare::sweep::{SweepPoint, ERROR_TARGET, OVERLAP_BOUND};
use crate::compare::{ComparisonReport, Timings};
use crate::deposition::StrategyKind;
use crate::Mm;

/// Names of the figure files the Markdown links to (written by [`super::figures`]).
pub fn packings_figure(grading: &str) -> String {
    format!("packings_{}.svg", file_stem(grading))
}
pub fn rose_figure(grading: &str) -> String {
    format!("rose_{}.svg", file_stem(grading))
}
pub fn grading_figure(grading: &str) -> String {
    format!("grading_{}.svg", file_stem(grading))
}
pub const VOID_RATIO_FIGURE: &str = "void_ratio_per_seed.svg";
pub const SPEED_ACCURACY_FIGURE: &str = "speed_accuracy.svg";
pub const GALLERY_FIGURE: &str = "disagreements.svg";
pub const BOUNDARY_FIGURE: &str = "boundary.svg";
/// The speed chart against measured time, a companion of `timings.md` (machine-dependent).
pub const TIMINGS_SPEED_FIGURE: &str = "timings_speed_accuracy.svg";

/// A grading name fit for a file name (grading files are named by their path).
fn file_stem(grading: &str) -> String {
    let stem = std::path::Path::new(grading)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    stem.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

fn mean_sd(s: &Summary, digits: usize) -> String {
    format!("{:.*} ± {:.*}", digits, s.mean, digits, s.sd)
}

/// Three significant figures, without a trailing ".0" for whole numbers.
fn format_cost(c: f64) -> String {
    if c >= 100.0 {
        format!("{c:.0}")
    } else if c >= 10.0 {
        format!("{c:.1}")
    } else {
        format!("{c:.2}")
    }
}

/// An axial direction in (−90°, 90°] shown in [0°, 180°), where the near-vertical directions of
/// a deposited packing read as neighbours (−84° is 96°, next to 85°).
fn half_turn(deg: f64) -> f64 {
    let d = deg.rem_euclid(180.0);
    if d.round() >= 180.0 {
        0.0
    } else {
        d
    }
}

/// An overlap in plain mm with two significant figures (`0.0018`, `1.99`), and rounding-level
/// values (below 1e-9 mm) as `0`.
fn overlap_mm(v: f64) -> String {
    if v < 1e-9 {
        "0".into()
    } else if v >= 1.0 {
        format!("{v:.2}")
    } else {
        let digits = (-v.log10()).floor() as usize + 2;
        format!("{v:.digits$}")
    }
}

fn pct(f: f64) -> String {
    format!("{:.1} %", 100.0 * f)
}

/// The report as Markdown. It depends on the scenario and the code alone, never on the machine:
/// times go to [`timings_markdown`], so a regenerated report differs from a committed one only
/// where the results do.
pub fn report_markdown(report: &ComparisonReport) -> String {
    let mut md = String::new();
    let s = &report.scenario;
    let _ = writeln!(md, "# {}\n", s.title);
    let _ = writeln!(
        md,
        "Made by {} from scenario `{}`: box {} × {} mm (ΔH {} mm), stop after {} discards, {} seeds {}–{}, strategies {}. Regenerate with `cargo run --release -- compare` (see README.md). All lengths in mm.\n",
        report.generator,
        s.name,
        s.box_spec.width,
        s.box_spec.height,
        s.box_spec.overfill,
        s.max_discards,
        format!("{:?}", s.rng).to_lowercase(),
        s.seeds[0],
        s.seeds[1],
        s.strategies
            .iter()
            .map(|x| match s.strategy_seeds.get(x) {
                Some(1) => format!("`{}` (the first seed only)", x.label()),
                Some(n) => format!("`{}` (the first {n} seeds)", x.label()),
                None => format!("`{}`", x.label()),
            })
            .collect::<Vec<_>>()
            .join(", "),
    );
    let _ = writeln!(md, "Gradings: {}.\n", s.gradings.join("; "));
    let _ = writeln!(
        md,
        "Every strategy runs on the identical particle draws of each (grading, seed): the same sizes, drop points and order. `envelope` is Konishi's (1971) highest boundary line on a 0.5 mm grid; `rapier-fixed` drops each disk gently into the same box with rapier2d, deposited disks held fixed (the paper's assumption); `rapier-dynamic` lets the pile move; `rolling` is exact frictionless deposition in closed form (each disk falls and rolls on the fixed pile to a stable rest: no lid, no soft contacts), the ground truth the others are measured against.\n"
    );

    section_ensemble(&mut md, report);
    section_agreement(&mut md, report);
    section_figures(&mut md, report);
    section_sweep(&mut md, report);
    section_failures(&mut md, report);
    section_boundary(&mut md, report);
    super::statics::section_statics(&mut md, report);
    super::friction::section(&mut md, report);
    section_cost(&mut md, report);
    md
}

fn section_ensemble(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(md, "## 1. Packings per grading and strategy\n");
    let unstable = format!(
        "**unstable**: disks that moved more than 0.5 mm under `check --physics --pile fixed`, each disk freed alone on the others held fixed, frictionless: the paper's assumption 1. Each is let go from where it is and nudged {nudge} mm to either side, so that a disk balanced on a crest rolls off; a disk jammed between two nearly opposite side contacts, which rapier's soft contacts squeeze through, is not counted. With every disk freed at once, any packing made on a fixed pile spreads, because frictionless floor disks slide apart under the disks they carry",
        nudge = crate::error::num(crate::validate::PhysicsCheckParams::default().nudge),
    );
    let _ = writeln!(md, "What each column means (lengths in mm):\n");
    for line in [
        "**packings**: seeds run for this strategy; **particles**: disks deposited, mean (min–max), beside the counts the paper reports.",
        "**void ratio e** = (window − solid) / solid in the box [0, B] × [0, H], disks clipped at H; mean ± sd over the packings, then the 95 % confidence interval of the mean. Part 6 measures it in an interior window too.",
        "**coordination** = 2 × disk–disk contacts / disks, contacts within the method's tolerance: envelope Δx (its grid leaves second supports up to about slope × Δx apart), rapier 0.05 mm.",
        "**anisotropy** a = 2(λ1 − λ2)/(λ1 + λ2) of Satake's fabric tensor of contact normals (0: isotropic).",
        "**principal dir.**: the major axis of the fabric tensor, a direction of contact *normals*, in [0°, 180°): 90° is vertical, 0° and 180° are the same horizontal axis, so 84° and 96° lie 6° either side of vertical. Averaged over the packings as axial directions; R is the length of the mean resultant (1: every packing agrees, 0: no common direction).",
        "**max overlap**: the deepest disk–disk overlap over all packings. A fixed pile stays far below 0.02 mm (the envelope's 0 is exact but for rounding, below 1e-13 mm). A moving pile has no such bound: loads add up down the pile and squeeze disks into each other, by tenths of a millimetre and up to about 2 mm in the paper's box (0.43 mm in 1 of 15 packings and at most 0.009 mm in the others, README `--pile dynamic`; 1.99 mm in 1 of 60 packings of an earlier 20-seed run).",
        "**unsettled**: disks the rigid body gave up on after `max_steps`.",
        &unstable,
        "**unsupported**: disks the disks before them cannot hold up without friction. For the envelope these are the paper's Fig. 14 lid; for rapier-fixed, a disk balanced on the very top of a single disk, which its settle test now nudges off; for rolling, none by construction. Not counted for a moving pile.",
    ] {
        let _ = writeln!(md, "- {line}");
    }
    let _ = writeln!(md);
    let _ = writeln!(md, "| grading | strategy | packings | particles (min–max) | paper | void ratio e | 95 % CI | coordination | anisotropy | principal dir. | max overlap | unsettled | unstable | unsupported |");
    let _ = writeln!(
        md,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &report.ensemble {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.1} ({:.0}–{:.0}) | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.grading,
            r.strategy.label(),
            r.particles.n,
            r.particles.mean,
            r.particles.min,
            r.particles.max,
            r.paper_particles.unwrap_or("—"),
            mean_sd(&r.void_ratio, 3),
            r.void_ratio.ci95.map_or("—".into(), |h| format!(
                "{:.3}–{:.3}",
                r.void_ratio.mean - h,
                r.void_ratio.mean + h
            )),
            mean_sd(&r.coordination_number, 2),
            mean_sd(&r.anisotropy, 2),
            r.principal_direction_deg.map_or("—".into(), |d| format!(
                "{:.0}° (R {:.2})",
                half_turn(d.mean_deg),
                d.resultant
            )),
            overlap_mm(r.max_overlap),
            r.unsettled,
            r.unstable.map_or("—".into(), |u| u.to_string()),
            r.unsupported.map_or("—".into(), |u| u.to_string()),
        );
    }
    let _ = writeln!(md);
}

fn section_agreement(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(md, "## 2. Accuracy against the exact rest (rolling)\n");
    let Some(a) = &report.agreement else {
        let _ = writeln!(
            md,
            "Not run (the scenario needs `rolling` and `envelope` or `rapier-fixed`).\n"
        );
        return;
    };
    let _ = writeln!(
        md,
        "`rolling` places each disk exactly where a frictionless disk falling and rolling on the fixed pile comes to stable rest, in closed form: the ground truth under the paper's assumptions. Each disk of every rolling packing is placed again by each other method on that packing's own earlier disks, from the same drop point; its distance from the rolling rest is the method's error on that disk (the chaotic divergence of two independent runs drops out).\n"
    );
    let _ = writeln!(
        md,
        "| method | grading | disks | within 0.05 mm | within 0.5 mm | median | 95 % | 99 % | max |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for row in &a.rows {
        let s = &row.summary;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {:.4} | {:.3} | {:.2} | {:.1} |",
            row.method.label(),
            row.grading,
            s.disks,
            pct(s.within_0_05_mm),
            pct(s.within_0_5_mm),
            s.median,
            s.p95,
            s.p99,
            s.max
        );
    }
    let _ = writeln!(md, "\nDistribution of errors (all gradings), disks:\n");
    let edges: Vec<String> = std::iter::once(0.0)
        .chain(DISTANCE_EDGES)
        .zip(
            DISTANCE_EDGES
                .iter()
                .map(|e| e.to_string())
                .chain(["∞".to_string()]),
        )
        .enumerate()
        .map(|(i, (lo, hi))| match (i, hi.as_str()) {
            (0, _) => format!("≤ {hi} mm"),
            (_, "∞") => format!("> {lo}"),
            _ => format!("({lo}, {hi}]"),
        })
        .collect();
    let _ = writeln!(md, "| method | {} |", edges.join(" | "));
    let _ = writeln!(md, "|---|{}", "---|".repeat(edges.len()));
    for row in a.rows.iter().filter(|r| r.grading == "all") {
        let counts: Vec<String> = row
            .summary
            .histogram
            .iter()
            .map(|c| c.to_string())
            .collect();
        let _ = writeln!(md, "| {} | {} |", row.method.label(), counts.join(" | "));
    }
    let _ = writeln!(
        md,
        "\nErrors above {ACCURACY_DISTANCE} mm by cause, all gradings (disks):\n"
    );
    let _ = writeln!(
        md,
        "| method | {} |",
        Disagreement::ALL
            .iter()
            .map(|c| c.label())
            .collect::<Vec<_>>()
            .join(" | ")
    );
    let _ = writeln!(md, "|---|{}", "---|".repeat(Disagreement::ALL.len()));
    for row in a.rows.iter().filter(|r| r.grading == "all") {
        let counts: Vec<String> = row
            .summary
            .classes
            .iter()
            .map(|(_, n)| n.to_string())
            .collect();
        let _ = writeln!(md, "| {} | {} |", row.method.label(), counts.join(" | "));
    }
    let _ = writeln!(
        md,
        "\nLid: the rolling disk came to rest below the pile's highest boundary line, in a space under an overhang that the paper's line covers with a lid (Fig. 14), or the envelope's rest cannot be held up by its supports (envelope only). Unstable balance (rapier): the method left the disk on the very top of a single support, a balance any disturbance topples, or the disk reached the top of a support, a tie, and the two rolled off it to opposite sides (the exact walk by its rule, rapier by single-precision rounding). Grid snap (crest tie or same valley): the drop point fell near the top of a disk and snapping it to the 0.5 mm grid put the walk's start on the other side of the peak, or both rests touch the same supports and differ by the grid (envelope). Soft contact (rapier): the exact rest is jammed between two nearly opposite side contacts, a slot rapier's soft contacts let the disk squeeze through, or both rests touch the same supports and differ by the soft contacts and the settle tolerance. Different valley: the method and the exact walk chose different rest points.\n"
    );
    if !a.worst.is_empty() {
        let _ = writeln!(md, "The worst errors of each method ([{GALLERY_FIGURE}]({GALLERY_FIGURE}): the method's rest outlined in its colour, the rolling rest in rolling's):\n");
        let _ = writeln!(md, "| method | grading | seed | disk | error, mm | cause |");
        let _ = writeln!(md, "|---|---|---|---|---|---|");
        for d in &a.worst {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {:.2} | {} |",
                d.method.label(),
                report.scenario.gradings[d.grading_index]
                    .split(' ')
                    .next()
                    .unwrap_or(""),
                d.seed,
                crate::packing::disk_label(d.particle, d.draw),
                d.distance,
                d.class.map_or("—", |c| c.label())
            );
        }
        let _ = writeln!(md, "\n![worst errors against rolling]({GALLERY_FIGURE})\n");
    }
}

fn section_figures(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(md, "## 3. Figures\n");
    let _ = writeln!(md, "The same draws packed by each strategy (first seed; like the paper's Figs. 5–13), the contact-plane rose of all seeds (Figs. 17–19), the grading of the result against the target (Fig. 15), and the void ratio per seed (Fig. 16).\n");
    let names = report.grading_names();
    for g in names {
        let _ = writeln!(md, "### Grading {g}\n");
        let _ = writeln!(md, "![packings {g}]({})\n", packings_figure(g));
        let _ = writeln!(
            md,
            "![rose {g}]({}) ![grading {g}]({})\n",
            rose_figure(g),
            grading_figure(g)
        );
    }
    let _ = writeln!(md, "![void ratio per seed]({VOID_RATIO_FIGURE})\n");
}

fn section_sweep(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(md, "## 4. Speed against accuracy\n");
    let Some(points) = &report.sweep else {
        let _ = writeln!(md, "Not run.\n");
        return;
    };
    let _ = writeln!(
        md,
        "Each setting replays the same rolling piles one disk at a time; its error is the distance of its rests from the rolling rests, the exact answer on those piles, so the chart shows on one axis what each method costs and how far from the exact answer it lands. Self-convergence (the 95 % distance to a converged reference of the same method: envelope Δx = 0.01 mm; rapier at the finest setting) is the second error column: it shows what a finer setting can still change, not how right it is — the envelope converges as Δx → 0, but to a packing that keeps its lids. Also the deepest overlap with the pile. Cost: grid points per mm (envelope), solver steps per disk (rapier) or events per disk (rolling), deterministic, and the x axis of the chart ([{SPEED_ACCURACY_FIGURE}]({SPEED_ACCURACY_FIGURE}), one panel per method, rolling's a single point at error 0); measured time per disk, which puts all methods on one axis, is in `{TIMINGS_MARKDOWN}`. The knee is the point furthest below the chord of the log–log curve.\n"
    );
    let _ = writeln!(md, "| method | setting | cost | median error | 95 % error | max error | within 0.05 mm | 95 % self-convergence | max overlap | unsettled | |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|");
    for p in points {
        let mut marks = Vec::new();
        if p.knee {
            marks.push("knee");
        }
        if p.cheapest_on_target {
            marks.push("cheapest on target");
        }
        if p.default {
            marks.push("default");
        }
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.4} | {:.4} | {:.3} | {} | {} | {} | {} | {} |",
            p.method,
            p.setting,
            format_cost(p.cost),
            p.median_error,
            p.p95_error,
            p.max_error,
            pct(p.within_0_05_mm),
            p.p95_self_error.map_or("—".into(), |e| format!("{e:.4}")),
            overlap_mm(p.max_overlap),
            p.unsettled,
            marks.join(", ")
        );
    }
    let _ = writeln!(
        md,
        "\nTarget: 95 % of rests within {ERROR_TARGET} mm of the rolling rests, deepest overlap at most {OVERLAP_BOUND} mm, nothing unsettled."
    );
    for method in ["envelope", "rapier"] {
        let find = |pick: fn(&SweepPoint) -> bool| {
            points
                .iter()
                .find(|p| p.method == method && pick(p))
                .map(|p| p.setting.as_str())
        };
        let knee = find(|p| p.knee).map_or(
            "no knee (the error keeps falling as fast as the cost rises)".to_string(),
            |k| format!("the knee is {k}"),
        );
        let target = find(|p| p.cheapest_on_target)
            .map_or("no setting meets the target".to_string(), |t| {
                format!("the cheapest setting on target is {t}")
            });
        let default = find(|p| p.default).unwrap_or("not in the sweep");
        let why = if method == "envelope" {
            "the default is the paper's grid, kept so that the method stays the paper's; a finer Δx costs little (the envelope is cheap at any Δx) and is one flag away (`--dx`)"
        } else if find(|p| p.default) == find(|p| p.cheapest_on_target) {
            "the default is that setting"
        } else {
            // Whole packings load contacts more deeply than a few one-step replays.
            "the default also keeps whole packings within the overlap bound (at 480 Hz contacts the deepest overlap over 60 packings per preset reached 0.028 mm; see `RigidBodyParams`)"
        };
        let _ = writeln!(md, "\n- **{method}**: {knee}; {target}; {why} ({default}).");
    }
    let _ = writeln!(md, "\n![speed against accuracy]({SPEED_ACCURACY_FIGURE})\n");
}

fn section_failures(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(md, "## 5. Where methods fail\n");
    let Some(f) = &report.failures else {
        let _ = writeln!(md, "Not run.\n");
        return;
    };
    let _ = writeln!(
        md,
        "Each mode is provoked on purpose, detected, and has a test (`tests/compare.rs`).\n"
    );
    let _ = writeln!(
        md,
        "| failure mode | provoked by | what happens | detected by |"
    );
    let _ = writeln!(md, "|---|---|---|---|");
    for lid in &f.lids {
        let confirmed = match (lid.confirmed_by_physics, lid.unstable_envelope) {
            (Some(c), Some(u)) => format!(
                "; `check --physics --pile fixed` moves {c} of them ({u} envelope disks move in all{})",
                lid.unstable_rapier_fixed.map_or(String::new(), |r| format!(
                    ", against {r} in the rapier-fixed packings"
                ))
            ),
            _ => String::new(),
        };
        let _ = writeln!(
            md,
            "| envelope lid (Fig. 14) | grading {}, {} packings | {} of {} disks ({}) rest against an imaginary wall{} | static support check; `check --physics --pile fixed` |",
            lid.grading, lid.packings, lid.lids, lid.disks, pct(lid.lids as f64 / lid.disks.max(1) as f64), confirmed
        );
    }
    for (mode, p) in [
        (
            "rapier, too coarse a step and too soft contacts",
            &f.coarse_solver,
        ),
        ("rapier, too small a step limit", &f.short_step_limit),
    ] {
        let errors = if p.errors.is_empty() {
            String::new()
        } else {
            format!("; {} runs stopped: {}", p.errors.len(), p.errors.join("; "))
        };
        let _ = writeln!(
            md,
            "| {mode} | {}, {} packings | {} disks: max overlap {:.2} mm, {} pairs deeper than 0.1 mm, {} pairs passed into each other (deeper than half the smaller radius), {} unsettled{errors} | `check --tolerance`; the centre-outside-the-box guard; `unsettled` in the packing file |",
            p.setting, p.packings, p.disks, p.max_overlap, p.deep_overlaps, p.interpenetrations, p.unsettled
        );
    }
    let e = &f.extreme;
    let _ = writeln!(
        md,
        "| extreme size ratio ({:.0}:1) | {} | envelope: {} disks, {} lids; rapier: {} disks, max overlap {:.3} mm, {} unsettled; one-step agreement within 0.5 mm {} (median {:.3} mm) | lid count, overlap check, replay |",
        e.size_ratio, e.grading, e.envelope_disks, e.envelope_lids, e.rapier_disks, e.rapier_max_overlap, e.rapier_unsettled, pct(e.agreement.within_0_5_mm), e.agreement.median
    );
    let g = &f.generator;
    let _ = writeln!(
        md,
        "| middle-product generator degenerates | {} random seed pairs | {} fall to 0 and {} enter a cycle within 200,000 numbers (median life {}); {} degenerate within the {} numbers a packing needs | every pair state remembered, the first repeat caught; `pack` stops: “{}” |",
        g.seed_pairs, g.fell_to_zero, g.cycled, g.median_life.map_or("—".into(), |m| m.to_string()), g.degenerate_early, g.numbers_needed,
        g.example_error.as_deref().unwrap_or("—")
    );
    let _ = writeln!(md);
}

fn section_boundary(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(md, "## 6. Boundary effect\n");
    let Some(b) = &report.boundary else {
        let _ = writeln!(md, "Not run.\n");
        return;
    };
    let _ = writeln!(
        md,
        "Grading {}. Void ratio in the whole box and in its interior (less a {} mm band at each wall, full height H) against box width, the stop rule's discard count scaled with the width (10 × B / 250 mm, so that wide boxes fill as the paper's does). The interior of the widest box is the bulk value; the wall effect at width B is the distance of the whole box's mean from it, negligible once below the seed-to-seed standard deviation of the whole box at B ([{BOUNDARY_FIGURE}]({BOUNDARY_FIGURE})).\n",
        b.grading, b.wall_band
    );
    if let Some(solver) = &b.solver {
        let _ = writeln!(
            md,
            "The rigid-body runs here use {solver} (part 4: 95 % of rests within about 0.05 mm of the converged one, for under half the steps of the default): a void ratio needs no more, so their rows differ from part 1's by the chaos of independent runs, not by method.\n"
        );
    }
    let _ = writeln!(
        md,
        "This interior keeps the full height, ragged top included. The README's `analyze --window 25,0,225,100` also leaves out the 25 mm below H, where the top layer is loosest, so it gives a lower void ratio for the same packings; compare void ratios only within one window.\n"
    );
    let _ = writeln!(
        md,
        "| strategy | width | packings | particles | interior e | whole-box e | wall effect | negligible |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    for r in &b.rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.0} | {} | {} | {} | {} |",
            r.strategy.label(),
            r.width,
            r.particles.n,
            r.particles.mean,
            mean_sd(&r.interior, 3),
            mean_sd(&r.whole_box, 3),
            r.wall_effect.map_or("—".into(), |e| format!("{e:.3}")),
            match r.negligible {
                Some(true) => "yes",
                Some(false) => "no",
                None => "—",
            }
        );
    }
    for (strategy, width, particles) in &b.threshold {
        let text = match (width, particles) {
            (Some(w), Some(n)) => format!("the wall effect on the void ratio stays below the seed-to-seed scatter from a {w} mm wide box on, about {n:.0} particles."),
            _ => "the wall effect does not drop below the scatter before the widest box.".into(),
        };
        let _ = writeln!(md, "\n- **{}**: {text}", strategy.label());
    }
    // A strategy run at the narrower widths only has no bulk value: its rows read beside the
    // others' at the same widths.
    let mut partial: Vec<(StrategyKind, Mm)> = Vec::new();
    for r in &b.rows {
        if r.wall_effect.is_none() {
            match partial.iter_mut().find(|(s, _)| *s == r.strategy) {
                Some(p) => p.1 = r.width,
                None => partial.push((r.strategy, r.width)),
            }
        }
    }
    for (strategy, width) in partial {
        let _ = writeln!(
            md,
            "\n- **{}**: run up to {width} mm wide only (`strategy_widths`), so it has no bulk value and no wall effect of its own; its rows read beside the others' at the same widths, on the same draws.",
            strategy.label()
        );
    }
    let _ = writeln!(md, "\n![boundary effect]({BOUNDARY_FIGURE})\n");
}

/// What each phase runs, in counts that do not depend on the machine; the seconds go to
/// `timings.md`.
fn section_cost(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(md, "## 7. What each phase costs\n");
    let _ = writeln!(
        md,
        "The work of each phase, in counts that do not depend on the machine. Its wall-clock time is in `{TIMINGS_MARKDOWN}` and `timings.json`, which every run writes beside this report and which are not committed (they change from run to run).\n"
    );
    let _ = writeln!(md, "| phase | work |");
    let _ = writeln!(md, "|---|---|");
    let mut per_strategy = Vec::new();
    for &strategy in &report.scenario.strategies {
        let runs: Vec<_> = report
            .runs
            .iter()
            .filter(|r| r.strategy == strategy)
            .collect();
        let disks: usize = runs.iter().map(|r| r.particles).sum();
        per_strategy.push(format!(
            "{} {} packings ({disks} disks)",
            strategy.label(),
            runs.len()
        ));
    }
    let _ = writeln!(
        md,
        "| ensemble | {}, each analysed{} |",
        per_strategy.join(", "),
        if report.runs.iter().any(|r| r.unstable.is_some()) {
            " and freed disk by disk under `check --physics`"
        } else {
            ""
        }
    );
    if let Some(a) = &report.agreement {
        let replays: Vec<String> = a
            .rows
            .iter()
            .filter(|r| r.grading == "all")
            .map(|r| format!("{} disks replayed by {}", r.summary.disks, r.method.label()))
            .collect();
        let _ = writeln!(md, "| replays | {} |", replays.join("; "));
    }
    if let Some(points) = &report.sweep {
        let _ = writeln!(
            md,
            "| sweeps | {} settings (rolling's one among them) and a converged reference per method, each replaying the sweep's rolling piles |",
            points.len()
        );
    }
    if let Some(f) = &report.failures {
        let _ = writeln!(
            md,
            "| failures | {} + {} rapier packings with bad settings, {} + {} disks of the extreme grading, {} seed pairs of the generator |",
            f.coarse_solver.packings,
            f.short_step_limit.packings,
            f.extreme.envelope_disks,
            f.extreme.rapier_disks,
            f.generator.seed_pairs
        );
    }
    if let Some(b) = &report.boundary {
        let mut per_strategy: Vec<(StrategyKind, usize, f64)> = Vec::new();
        for r in &b.rows {
            let disks = r.particles.mean * r.particles.n as f64;
            match per_strategy.iter_mut().find(|s| s.0 == r.strategy) {
                Some(s) => {
                    s.1 += r.particles.n;
                    s.2 += disks;
                }
                None => per_strategy.push((r.strategy, r.particles.n, disks)),
            }
        }
        let list: Vec<String> = per_strategy
            .iter()
            .map(|(s, n, d)| format!("{} {n} packings ({d:.0} disks)", s.label()))
            .collect();
        let _ = writeln!(md, "| boundary | {} |", list.join(", "));
    }
    if let Some(row) = super::friction::cost_row(report) {
        let _ = writeln!(md, "{row}");
    }
    let _ = writeln!(md);
}

/// The machine-dependent companion of the report: `timings.md`.
pub const TIMINGS_MARKDOWN: &str = "timings.md";

/// `timings.md`: wall-clock time of each phase and strategy of one run, on this machine.
pub fn timings_markdown(report: &ComparisonReport, t: &Timings) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Timings of `{}` (machine-dependent)\n",
        report.scenario.name
    );
    let _ = writeln!(
        md,
        "{} threads, {:.1} s in all, by {}. Written by every run beside [report.md](report.md) (which holds no time) and not committed. Also in `timings.json`.\n",
        t.threads, t.total_seconds, report.generator
    );
    let _ = writeln!(md, "| phase | tasks | seconds | share | budget, s |");
    let _ = writeln!(md, "|---|---|---|---|---|");
    for p in &t.phases {
        let budget = match t.budget_seconds.get(&p.phase) {
            Some(&b) if p.seconds > b => format!("{b:.1} (over)"),
            Some(&b) => format!("{b:.1}"),
            None => "—".into(),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {:.1} | {:.0} % | {budget} |",
            p.phase,
            p.tasks,
            p.seconds,
            100.0 * p.seconds / t.total_seconds.max(1e-9)
        );
    }
    for (phase, b) in &t.budget_seconds {
        if !t.phases.iter().any(|p| &p.phase == phase) {
            let _ = writeln!(md, "| {phase} | not run | — | — | {b:.1} |");
        }
    }
    if !t.budget_seconds.is_empty() {
        let _ = writeln!(
            md,
            "\nBudgets (the scenario's `budget_seconds`) are for an idle 2-core machine on 2 threads, {:.1} s in all; a loaded or slower machine exceeds them in proportion.",
            t.budget_seconds.values().sum::<f64>()
        );
    }
    let _ = writeln!(md, "\n| strategy | s per packing | ms per disk |");
    let _ = writeln!(md, "|---|---|---|");
    for s in &t.strategies {
        let _ = writeln!(
            md,
            "| {} | {:.4} | {:.3} |",
            s.strategy.label(),
            s.seconds_per_packing,
            1e3 * s.seconds_per_disk
        );
    }
    let per_disk = |name: StrategyKind| {
        t.strategies
            .iter()
            .find(|s| s.strategy == name)
            .map(|s| s.seconds_per_disk)
    };
    if let (Some(e), Some(r)) = (
        per_disk(StrategyKind::Envelope),
        per_disk(StrategyKind::RapierFixed),
    ) {
        let _ = writeln!(
            md,
            "\nSpeed ratio envelope : rapier-fixed = 1 : {:.0} per disk.",
            r / e
        );
    }
    if let Some(o) = per_disk(StrategyKind::Rolling) {
        let _ = writeln!(
            md,
            "\nRolling: {:.0} disks per second in the paper's box (whole packings, analysis excluded).",
            1.0 / o
        );
    }
    if let Some(points) = &report.sweep {
        if !t.sweep_seconds_per_disk.is_empty() {
            let _ = writeln!(md, "\nSweep of report part 4, time per disk ([{TIMINGS_SPEED_FIGURE}]({TIMINGS_SPEED_FIGURE})):\n");
            let _ = writeln!(md, "| method | setting | µs per disk |");
            let _ = writeln!(md, "|---|---|---|");
            for (p, s) in points.iter().zip(&t.sweep_seconds_per_disk) {
                let _ = writeln!(md, "| {} | {} | {:.1} |", p.method, p.setting, s * 1e6);
            }
        }
    }
    md
}
