//! `report.md`: the comparison report a user reads and cites.

use std::fmt::Write;

use crate::compare::agreement::{Disagreement, DISTANCE_EDGES};
use crate::compare::stats::Summary;
use crate::compare::sweep::{SweepPoint, ERROR_TARGET, OVERLAP_BOUND};
use crate::compare::{ComparisonReport, StrategyName, Timings};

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

fn pct(f: f64) -> String {
    format!("{:.1} %", 100.0 * f)
}

/// The report as Markdown. With `timings` the machine-dependent section is appended; without,
/// the text depends on the scenario and the code alone (the snapshot tests use that).
pub fn report_markdown(report: &ComparisonReport, timings: Option<&Timings>) -> String {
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
        s.strategies.iter().map(|x| format!("`{}`", x.label())).collect::<Vec<_>>().join(", "),
    );
    let _ = writeln!(md, "Gradings: {}.\n", s.gradings.join("; "));
    let _ = writeln!(
        md,
        "Every strategy runs on the identical particle draws of each (grading, seed): the same sizes, drop points and order. `envelope` is Konishi's (1971) highest boundary line on a 0.5 mm grid; `rapier-fixed` drops each disk gently into the same box with rapier2d, deposited disks held fixed (the paper's assumption); `rapier-dynamic` lets the pile move.\n"
    );

    section_ensemble(&mut md, report);
    section_agreement(&mut md, report);
    section_figures(&mut md, report);
    section_sweep(&mut md, report);
    section_failures(&mut md, report);
    section_boundary(&mut md, report);
    if let Some(t) = timings {
        section_timings(&mut md, t);
    }
    md
}

fn section_ensemble(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(md, "## 1. Packings per grading and strategy\n");
    let _ = writeln!(
        md,
        "Void ratio e = (window − solid) / solid in the box [0, B] × [0, H] (disks clipped at H), mean ± sd with the 95 % confidence interval of the mean. Coordination number = 2 × disk–disk contacts / disks, contacts within the method's tolerance (envelope: Δx, its grid leaves second supports up to about slope × Δx apart; rapier: 0.05 mm). Fabric: Satake's tensor of contact normals, anisotropy a = 2(λ1 − λ2)/(λ1 + λ2), principal direction of the normals (90° = vertical), averaged over the packings as axial directions, with R the length of the mean resultant (1: all packings agree, 0: no common direction). Unstable: disks that moved more than 0.5 mm under `check --physics --pile fixed`, each disk freed alone on the others held fixed, frictionless (the paper's assumption 1; with every disk freed at once, any packing made on a fixed pile spreads, because frictionless floor disks slide apart under the disks they carry). Unsupported: disks the disks before them cannot hold up without friction — for the envelope the paper's Fig. 14 lid; for rapier-fixed disks left balanced on the very top of a single disk (mostly at a wall, where the wall rule puts a disk exactly above the same-size disk below it), an equilibrium no physics check disturbs; not counted for the moving pile.\n"
    );
    let _ = writeln!(md, "| grading | strategy | particles (min–max) | paper | void ratio e | 95 % CI | coordination | anisotropy | principal dir. | max overlap | unsettled | unstable | unsupported |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &report.ensemble {
        let _ = writeln!(
            md,
            "| {} | {} | {:.1} ({:.0}–{:.0}) | {} | {} | {} | {} | {} | {} | {:.2e} | {} | {} | {} |",
            r.grading,
            r.strategy.label(),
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
            r.principal_direction_deg
                .map_or("—".into(), |d| format!("{:.0}° (R {:.2})", d.mean_deg, d.resultant)),
            r.max_overlap,
            r.unsettled,
            r.unstable.map_or("—".into(), |u| u.to_string()),
            r.unsupported.map_or("—".into(), |u| u.to_string()),
        );
    }
    let _ = writeln!(md);
}

fn section_agreement(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(md, "## 2. One-step agreement on identical piles\n");
    let Some(a) = &report.agreement else {
        let _ = writeln!(
            md,
            "Not run (the scenario needs both `envelope` and `rapier-fixed`).\n"
        );
        return;
    };
    let _ = writeln!(
        md,
        "Each disk of a packing is placed again by the other method on that packing's own earlier disks (held fixed), from the same drop point; the distance between the two rest positions removes the chaotic divergence of two independent runs.\n"
    );
    let _ = writeln!(md, "| direction | grading | disks | within 0.5 mm | within 0.05 mm | median | 90 % | 99 % | max |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for row in &a.rows {
        let s = &row.summary;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.2} | {:.1} |",
            row.direction,
            row.grading,
            s.disks,
            pct(s.within_0_5_mm),
            pct(s.within_0_05_mm),
            s.median,
            s.p90,
            s.p99,
            s.max
        );
    }
    let _ = writeln!(md, "\nDistribution of distances (all gradings):\n");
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
    let _ = writeln!(md, "| direction | {} |", edges.join(" | "));
    let _ = writeln!(md, "|---|{}", "---|".repeat(edges.len()));
    for row in a.rows.iter().filter(|r| r.grading == "all") {
        let counts: Vec<String> = row
            .summary
            .histogram
            .iter()
            .map(|c| c.to_string())
            .collect();
        let _ = writeln!(md, "| {} | {} |", row.direction, counts.join(" | "));
    }
    let _ = writeln!(
        md,
        "\nDisagreements (more than 0.5 mm apart) by cause, all gradings:\n"
    );
    let _ = writeln!(
        md,
        "| direction | {} |",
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
        let _ = writeln!(md, "| {} | {} |", row.direction, counts.join(" | "));
    }
    let _ = writeln!(
        md,
        "\nUnder an overhang: the rigid body came to rest below the pile's highest boundary line, in a space the paper's line covers with a lid (Fig. 14), or the envelope's rest cannot be held up by its supports. Snapped across a peak: the drop point fell near the top of a disk and snapping it to the 0.5 mm grid put the envelope's start on the other side of the peak, so the walk went downhill the other way. Grid error: both rests touch the same supports (same valley). Wall: either rest touches a wall — mostly rapier balancing a disk on top of a same-size disk at the wall, where the wall rule puts both centres at x = r exactly (a perfect, unstable column) and the envelope's walk rolls off. Different valley: the walk and the fall chose different rest points.\n"
    );
    if !a.worst.is_empty() {
        let _ = writeln!(md, "The worst disagreements of rapier replaying the envelope ([{GALLERY_FIGURE}]({GALLERY_FIGURE}), envelope rest blue, rapier rest red):\n");
        let _ = writeln!(md, "| grading | seed | particle | distance | cause |");
        let _ = writeln!(md, "|---|---|---|---|---|");
        for d in &a.worst {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {:.1} | {} |",
                report.scenario.gradings[d.grading_index]
                    .split(' ')
                    .next()
                    .unwrap_or(""),
                d.seed,
                d.particle,
                d.distance,
                d.class.map_or("—", |c| c.label())
            );
        }
        let _ = writeln!(md, "\n![worst disagreements]({GALLERY_FIGURE})\n");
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
        "Each setting replays the same envelope piles one disk at a time; its error is the distance of its rests to those of a converged reference of the same method (envelope Δx = 0.01 mm; rapier at the finest setting), and its deepest overlap with the pile. Cost: grid points per mm (envelope) or solver steps per disk (rapier), deterministic; measured time per disk is in the timings section and on the chart ([{SPEED_ACCURACY_FIGURE}]({SPEED_ACCURACY_FIGURE})). The knee is the point furthest below the chord of the log–log curve.\n"
    );
    let _ = writeln!(md, "| method | setting | cost | median error | 95 % error | max error | max overlap | unsettled | |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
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
            "| {} | {} | {} | {:.4} | {:.4} | {:.3} | {:.2e} | {} | {} |",
            p.method,
            p.setting,
            format_cost(p.cost),
            p.median_error,
            p.p95_error,
            p.max_error,
            p.max_overlap,
            p.unsettled,
            marks.join(", ")
        );
    }
    let _ = writeln!(
        md,
        "\nTarget: 95 % of rests within {ERROR_TARGET} mm of the converged reference, deepest overlap at most {OVERLAP_BOUND} mm, nothing unsettled."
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
    let _ = writeln!(
        md,
        "| strategy | width | particles | interior e | whole-box e | wall effect | negligible |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    for r in &b.rows {
        let _ = writeln!(
            md,
            "| {} | {} | {:.0} | {} | {} | {:.3} | {} |",
            r.strategy.label(),
            r.width,
            r.particles.mean,
            mean_sd(&r.interior, 3),
            mean_sd(&r.whole_box, 3),
            r.wall_effect,
            if r.negligible { "yes" } else { "no" }
        );
    }
    for (strategy, width, particles) in &b.threshold {
        let text = match (width, particles) {
            (Some(w), Some(n)) => format!("the wall effect on the void ratio stays below the seed-to-seed scatter from a {w} mm wide box on, about {n:.0} particles."),
            _ => "the wall effect does not drop below the scatter before the widest box.".into(),
        };
        let _ = writeln!(md, "\n- **{}**: {text}", strategy.label());
    }
    let _ = writeln!(md, "\n![boundary effect]({BOUNDARY_FIGURE})\n");
}

fn section_timings(md: &mut String, t: &Timings) {
    let _ = writeln!(md, "## Timings (machine-dependent)\n");
    let _ = writeln!(
        md,
        "{} threads, {:.1} s in all. Also in `timings.json`.\n",
        t.threads, t.total_seconds
    );
    let _ = writeln!(md, "| strategy | s per packing | ms per disk |");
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
    let per_disk = |name: StrategyName| {
        t.strategies
            .iter()
            .find(|s| s.strategy == name)
            .map(|s| s.seconds_per_disk)
    };
    if let (Some(e), Some(r)) = (
        per_disk(StrategyName::Envelope),
        per_disk(StrategyName::RapierFixed),
    ) {
        let _ = writeln!(
            md,
            "\nSpeed ratio envelope : rapier-fixed = 1 : {:.0} per disk.",
            r / e
        );
    }
    if !t.sweep_seconds_per_disk.is_empty() {
        let list: Vec<String> = t
            .sweep_seconds_per_disk
            .iter()
            .map(|s| format!("{:.1}", s * 1e6))
            .collect();
        let _ = writeln!(
            md,
            "\nSweep, µs per disk in the order of part 4: {}.",
            list.join(", ")
        );
    }
    let _ = writeln!(md);
}
