//! `report.md`: the comparison report a user reads and cites.

use std::fmt::Write;

use crate::compare::agreement::{Disagreement, ACCURACY_DISTANCE, DISTANCE_EDGES};
use crate::compare::stats::{Summary, DIRECTION_MIN_RAYLEIGH_Z};
use crate::compare::sweep::{SweepPoint, ERROR_TARGET, OVERLAP_BOUND, TIMING_REPEATS};
use crate::compare::{ComparisonReport, Timings};
use crate::deposition::{EnvelopeParams, Method, StrategyKind};
use crate::error::fixed;
use crate::Mm;

/// Names of the figure files the Markdown links to (written by [`super::figures`]).
pub(crate) fn packings_figure(grading: &str) -> String {
    format!("packings_{}.svg", file_stem(grading))
}
pub(crate) fn rose_figure(grading: &str) -> String {
    format!("rose_{}.svg", file_stem(grading))
}
pub(crate) fn grading_figure(grading: &str) -> String {
    format!("grading_{}.svg", file_stem(grading))
}
pub(crate) const VOID_RATIO_FIGURE: &str = "void_ratio_per_seed.svg";
pub(crate) const SPEED_ACCURACY_FIGURE: &str = "speed_accuracy.svg";
pub(crate) const GALLERY_FIGURE: &str = "disagreements.svg";
pub(crate) const BOUNDARY_FIGURE: &str = "boundary.svg";
/// The speed chart against measured time per disk: every method on one axis.
/// Machine-dependent like `timings.md`, hence its name: git ignores `compare/*/timings_*`.
pub(crate) const SPEED_TIME_FIGURE: &str = "timings_speed_accuracy.svg";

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

/// A whole number with its thousands grouped by commas (200,000), as the prose writes them.
fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A share of `n` disks with its sample and Wilson 95 % interval: "99.1 % of the 2742 disks
/// (95 % CI 98.7–99.4 %)". Disks of one pile are not independent, so the interval is the least
/// the uncertainty can be, not all of it.
fn share_of_disks(fraction: f64, n: usize) -> String {
    let k = (fraction * n as f64).round() as usize;
    let (lo, hi) = crate::compare::stats::wilson_interval(k, n);
    format!(
        "{} of the {n} disks (95 % CI {:.1}–{:.1} %)",
        pct(fraction),
        100.0 * lo,
        100.0 * hi
    )
}

fn pct(f: f64) -> String {
    format!("{:.1} %", 100.0 * f)
}

/// The report as Markdown: what the scenario and the code alone decide, identical on every
/// machine and thread count, so that a checkout stays clean after the main job. The measured
/// times go to `timings.md` and its figure, which git ignores.
pub fn report_markdown(report: &ComparisonReport) -> String {
    let mut md = String::new();
    let s = &report.scenario;
    let _ = writeln!(md, "# {}\n", s.title);
    section_summary(&mut md, report);
    let _ = writeln!(md, "## How it was made\n");
    let _ = writeln!(
        md,
        "Made by {} from scenario `{}`: box {} × {} mm (ΔH {} mm), stop after {} discards, {} seeds {}–{}, strategies {}. Regenerate with `cargo run --release -- compare`. All lengths in mm.\n",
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
        "Every strategy runs on the identical particle draws of each (grading, seed): the same sizes, drop points and order. `envelope` is Konishi's (1971) highest boundary line on a grid of Δx = {dx} mm (its default); `rapier-fixed` drops each disk gently into the same box with rapier2d, deposited disks held fixed (the paper's assumption); `rapier-dynamic` lets the pile move; `rolling` is exact frictionless deposition in closed form (each disk falls and rolls on the fixed pile to a stable rest: no lid, no soft contacts), the ground truth the others are measured against.\n",
        dx = crate::error::num(EnvelopeParams::default().dx),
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

/// A time per disk with three significant figures, in µs below 1 ms.
fn per_disk(seconds: f64) -> String {
    if seconds >= 1e-3 {
        format!("{} ms", format_cost(seconds * 1e3))
    } else {
        format!("{} µs", format_cost(seconds * 1e6))
    }
}

/// The smallest and largest of `values` as `a` or `a–b` at `digits` decimals.
fn range(values: &[f64], digits: usize) -> String {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (a, b) = (format!("{lo:.digits$}"), format!("{hi:.digits$}"));
    if a == b {
        a
    } else {
        format!("{a}–{b}")
    }
}

/// The number of the statics part, when the scenario runs it (after the six fixed parts).
pub(crate) const STATICS_PART: usize = 7;

/// The number of the friction part: after the statics part when that runs.
pub(crate) fn friction_part(report: &ComparisonReport) -> usize {
    STATICS_PART + usize::from(report.statics.is_some())
}

/// The first screen: what the run found and which method to use for what, each statement with
/// the part and the number it rests on, every number from this run.
fn section_summary(md: &mut String, report: &ComparisonReport) {
    let mut found: Vec<String> = Vec::new();
    let row = |g: &str, k: StrategyKind| {
        report
            .ensemble
            .iter()
            .find(|r| r.grading == g && r.strategy == k)
    };
    let gradings = report.grading_names();
    // Per grading, a strategy's mean void ratio less rolling's.
    let excess = |k: StrategyKind| -> Vec<(&str, f64)> {
        gradings
            .iter()
            .filter_map(|&g| {
                let d = row(g, k)?.void_ratio.mean - row(g, StrategyKind::Rolling)?.void_ratio.mean;
                Some((g, d))
            })
            .collect()
    };
    // "A +0.013, B −0.002": each grading's difference, signed.
    let per_grading = |e: &[(&str, f64)]| {
        e.iter()
            .map(|(g, d)| format!("{g} {}{:.3}", if *d < 0.0 { "−" } else { "+" }, d.abs()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let accuracy = |k: StrategyKind| {
        report
            .agreement
            .as_ref()
            .and_then(|a| a.rows.iter().find(|r| r.method == k && r.grading == "all"))
            .map(|r| &r.summary)
    };
    let default_point = |method: &str| {
        report
            .sweep
            .as_deref()
            .and_then(|p| p.iter().find(|p| p.method == method && p.default))
    };
    let has = |k| report.scenario.strategies.contains(&k);
    let friction = report.friction.as_ref();
    let friction_part = friction_part(report);
    // The void ratio's mean over the seeds at each μ of one strategy of the friction part.
    let friction_means = |k: StrategyKind| -> Vec<f64> {
        friction
            .map(|f| {
                f.rows
                    .iter()
                    .filter(|r| r.strategy == k && r.friction.is_some())
                    .map(|r| r.void_ratio.mean)
                    .collect()
            })
            .unwrap_or_default()
    };

    if has(StrategyKind::Rolling) {
        let unstable: usize = report
            .ensemble
            .iter()
            .filter(|r| r.strategy == StrategyKind::Rolling)
            .filter_map(|r| r.unstable)
            .sum();
        let disks: usize = report
            .runs
            .iter()
            .filter(|r| r.strategy == StrategyKind::Rolling)
            .map(|r| r.particles)
            .sum();
        let (_, hi) = crate::compare::stats::wilson_interval(unstable, disks);
        let mut text = format!("**rolling**, the ground truth: the exact frictionless rest of every disk, in closed form; {unstable} of its {disks} disks move under `check --physics` (95 % CI up to {:.1} %; part 1b)", 100.0 * hi);
        if let Some(p) = default_point(Method::Rolling.name()) {
            let _ = write!(text, "; {} events per disk (part 4)", format_cost(p.cost));
        }
        text.push_str(". Use it for frictionless deposition on a fixed pile.");
        found.push(text);
    }
    if let Some(a) = accuracy(StrategyKind::RapierFixed) {
        let mut text = format!(
            "**rapier-fixed**, rigid bodies on a fixed pile: within {ACCURACY_DISTANCE} mm of the exact rest for {}, within 0.5 mm for {} (part 2)",
            share_of_disks(a.within_0_05_mm, a.disks),
            pct(a.within_0_5_mm)
        );
        if let Some(p) = default_point(Method::Rapier.name()) {
            let _ = write!(
                text,
                ", at {} solver steps per disk (part 4)",
                format_cost(p.cost)
            );
        }
        let e = excess(StrategyKind::RapierFixed);
        if !e.is_empty() {
            let _ = write!(
                text,
                "; its void ratio is rolling's within {:.3} per grading (part 1a)",
                e.iter().map(|x| x.1.abs()).fold(0.0, f64::max)
            );
        }
        let means = friction_means(StrategyKind::RapierFixed);
        if let (Some(f), false) = (friction, means.is_empty()) {
            let _ = write!(
                text,
                "; friction does not change it: e {} at every μ from {} to {} (part {friction_part}), since on supports that never move a disk rolls whatever μ",
                range(&means, 3),
                crate::error::num(f.frictions[0]),
                crate::error::num(*f.frictions.last().expect("a friction study has a μ")),
            );
        }
        text.push_str(
            ". Use it as an independent rigid-body check of the exact rests, not for friction.",
        );
        found.push(text);
    }
    if let Some(a) = accuracy(StrategyKind::Envelope) {
        let lids: Vec<f64> = gradings
            .iter()
            .filter_map(|g| {
                let r = row(g, StrategyKind::Envelope)?;
                Some(
                    100.0 * r.unsupported? as f64
                        / (r.particles.mean * r.particles.n as f64).max(1.0),
                )
            })
            .collect();
        let mut text = format!(
            "**envelope**, the paper's method: within {ACCURACY_DISTANCE} mm of the exact rest for {}, within 0.5 mm for {} (part 2; the rest of its errors are the grid and the lid)",
            share_of_disks(a.within_0_05_mm, a.disks),
            pct(a.within_0_5_mm)
        );
        if !lids.is_empty() {
            let _ = write!(
                text,
                "; lid disks are {} % of its disks (part 1b)",
                range(&lids, 1)
            );
        }
        let e = excess(StrategyKind::Envelope);
        if !e.is_empty() {
            let mean = e.iter().map(|x| x.1).sum::<f64>() / e.len() as f64;
            let _ = write!(
                text,
                "; void ratio {} than the exact rests' by {:.3} on average (per grading {}; part 1a)",
                if mean >= 0.0 { "higher" } else { "lower" },
                mean.abs(),
                per_grading(&e)
            );
        }
        text.push_str(". Use it to reproduce the paper.");
        found.push(text);
    }
    let moving = excess(StrategyKind::RapierDynamic);
    if !moving.is_empty() {
        let mean = moving.iter().map(|x| x.1).sum::<f64>() / moving.len() as f64;
        let mut text = format!(
            "**rapier-dynamic**, a moving pile, is a different process: frictionless, its void ratio is {} than the exact fixed pile's by {:.3} on average (per grading {}; part 1a), the pile rearranging under each new disk",
            if mean <= 0.0 { "lower" } else { "higher" },
            mean.abs(),
            per_grading(&moving)
        );
        let means = friction_means(StrategyKind::RapierDynamic);
        if let (Some(f), false) = (friction, means.is_empty()) {
            let _ = write!(
                text,
                "; with friction its void ratio moves (e {} over μ {}–{}, grading {}; part {friction_part})",
                range(&means, 3),
                crate::error::num(f.frictions[0]),
                crate::error::num(*f.frictions.last().expect("a friction study has a μ")),
                f.grading.split(' ').next().unwrap_or(""),
            );
        }
        text.push_str(". Use it for friction and for a pile that may rearrange.");
        found.push(text);
    }
    if let Some(b) = &report.boundary {
        let widths: Vec<f64> = b.threshold.iter().filter_map(|t| t.1).collect();
        let particles: Vec<f64> = b.threshold.iter().filter_map(|t| t.2).collect();
        if widths.len() == b.threshold.len() && !widths.is_empty() {
            found.push(format!(
                "**Walls** (part 6, grading {}): they change the void ratio by more than its seed-to-seed scatter below a box about {} mm wide ({} disks).",
                b.grading.split(' ').next().unwrap_or(""),
                range(&widths, 0),
                range(&particles, 0)
            ));
        } else if !b.threshold.is_empty() {
            found.push(format!(
                "**Walls** (part 6, grading {}): for {} the wall effect stays above the seed-to-seed scatter up to the widest box studied.",
                b.grading.split(' ').next().unwrap_or(""),
                b.threshold
                    .iter()
                    .filter(|t| t.1.is_none())
                    .map(|t| t.0.label())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }
    if let Some(s) = super::statics::summary_sentence(report) {
        found.push(format!(
            "**Would the pile stand?** (part {STATICS_PART}): {s}"
        ));
    }
    if let Some(s) = friction.and_then(super::friction::summary_sentence) {
        found.push(format!("**Friction** (part {friction_part}): {s}"));
    }
    if found.is_empty() {
        return;
    }
    let _ = writeln!(md, "## What the run found\n");
    for line in &found {
        let _ = writeln!(md, "- {line}");
    }
    let _ = writeln!(md);
    if report.sweep.is_some() {
        let _ = writeln!(md, "Costs here are machine-independent counts (part 4); the measured CPU times per disk are in `{TIMINGS_MARKDOWN}` beside this report, which git ignores. Everything in this report is the same on any machine.\n");
    }
}

fn section_ensemble(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(md, "## 1. Packings per grading and strategy\n");
    let physics = crate::validate::PhysicsCheckParams::default();
    let moving: Vec<f64> = {
        let mut v: Vec<f64> = report
            .runs
            .iter()
            .filter(|r| r.strategy == StrategyKind::RapierDynamic)
            .map(|r| r.max_overlap)
            .collect();
        v.sort_by(|a, b| b.total_cmp(a));
        v
    };
    let moving_overlap = match moving.as_slice() {
        [] => String::new(),
        [only] => format!(" (here {} mm in its one packing)", overlap_mm(*only)),
        [deepest, next, ..] => format!(
            " (here at most {} mm, the next deepest of its {} packings {} mm)",
            overlap_mm(*deepest),
            moving.len(),
            overlap_mm(*next)
        ),
    };
    let _ = writeln!(md, "What each column means (lengths in mm):\n");
    for line in [
        "**packings**: seeds run for this strategy; **particles**: disks deposited, mean (min–max), beside the counts the paper reports (it plots its void ratios, Fig. 16, but states none).".to_string(),
        "**void ratio e** = (window − solid) / solid in the box [0, B] × [0, H], disks clipped at H; mean ± sd over the packings, then the 95 % confidence interval of the mean. Part 6 measures it in an interior window too.".to_string(),
        format!("**coordination** = 2 × disk–disk contacts / disks, contacts within the method's tolerance: envelope Δx (its grid leaves second supports up to about slope × Δx apart), otherwise {} mm.", crate::error::num(crate::analysis::DEFAULT_CONTACT_TOLERANCE)),
        "**anisotropy** a = 2(λ1 − λ2)/(λ1 + λ2) of Satake's fabric tensor of contact normals (0: isotropic).".to_string(),
        format!("**principal dir.**: the major axis of the fabric tensor, a direction of contact *normals*, in [0°, 180°) as `analyze` gives it: 90° is vertical, so 84° and 96° lie 6° either side of vertical. Averaged over the packings as axes; R is the length of the mean resultant (1: every packing agrees, 0: no common direction). Shown only where n R² ≥ {} over the n packings (Rayleigh's test, about 5 %: a shorter resultant is what directions with no common axis give by chance); otherwise —, with R.", crate::error::num(DIRECTION_MIN_RAYLEIGH_Z)),
        format!("**max overlap**: the deepest disk–disk overlap over all packings. A fixed pile stays below {OVERLAP_BOUND} mm (the envelope's 0 is exact but for rounding, below 1e-13 mm). A moving pile has no such bound: loads add up down the pile and squeeze disks into each other{moving_overlap}."),
        "**unsettled**: disks the rigid body gave up on after `max_steps`.".to_string(),
        format!("**unstable**: disks that moved more than {threshold} mm under `check --physics --pile fixed`, each disk freed alone on the others held fixed, frictionless: the paper's assumption 1. Each is let go from where it is and nudged {nudge} mm to either side, so that a disk balanced on a crest rolls off; a disk jammed between two nearly opposite side contacts, which rapier's soft contacts squeeze through, is not counted. With every disk freed at once, any packing made on a fixed pile spreads, because frictionless floor disks slide apart under the disks they carry.", threshold = crate::error::num(physics.threshold), nudge = crate::error::num(physics.nudge)),
        "**lid**: lid disks, those the disks before them cannot hold up without friction: the paper's Fig. 14 lid for the envelope, ringed in part 3's pictures; for rapier-fixed, a disk balanced on the very top of a single disk, which its settle test nudges off; for rolling, none by construction. Not counted for a moving pile.".to_string(),
    ] {
        let _ = writeln!(md, "- {line}");
    }
    let _ = writeln!(md, "\n### 1a. Particles and void ratio\n");
    let _ = writeln!(md, "| grading | strategy | packings | particles (min–max) | paper's count | void ratio e | 95 % CI |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    for r in &report.ensemble {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.1} ({:.0}–{:.0}) | {} | {} | {} |",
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
        );
    }
    let _ = writeln!(md, "\n### 1b. Contacts, fabric and soundness\n");
    let _ = writeln!(md, "| grading | strategy | coordination | anisotropy | principal dir. | max overlap | unsettled | unstable | lid |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for r in &report.ensemble {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.grading,
            r.strategy.label(),
            mean_sd(&r.coordination_number, 2),
            mean_sd(&r.anisotropy, 2),
            r.principal_direction_deg
                .map_or("—".into(), |d| if d.is_directed() {
                    format!("{:.0}° (R {:.2})", d.mean_deg, d.resultant)
                } else {
                    format!("— (R {:.2})", d.resultant)
                }),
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
        "\nLid: the rolling disk came to rest below the pile's highest boundary line, in a space under an overhang that the paper's line covers with a lid (Fig. 14), or the envelope's rest cannot be held up by its supports (envelope only). Unstable balance (rapier): the method left the disk on the very top of a single support, a balance any disturbance topples, or the disk reached the top of a support, a tie, and the two rolled off it to opposite sides (the exact walk by its rule, rapier by single-precision rounding). Grid snap (crest tie or same valley): the drop point fell near the top of a disk and snapping it to the grid (Δx {dx} mm) put the walk's start on the other side of the peak, or both rests touch the same supports and differ by the grid (envelope). Soft contact (rapier): the exact rest is jammed between two nearly opposite side contacts, a slot rapier's soft contacts let the disk squeeze through, or both rests touch the same supports and differ by the soft contacts and the settle tolerance. Different valley: the method and the exact walk chose different rest points.\n",
        dx = crate::error::num(EnvelopeParams::default().dx),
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
    let _ = writeln!(md, "The same draws packed by each strategy (first seed; like the paper's Figs. 5–13; lid disks ringed), the contact-plane rose of all seeds (Figs. 17–19), the grading of the result against the target (Fig. 15), and the void ratio per seed (Fig. 16).\n");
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
        "{}Each setting replays the same rolling piles one disk at a time; its error is the distance of its rests from the rolling rests, the exact answer on those piles. Self-convergence (the 95 % distance to a converged reference of the same method: {}) is the second error column: it shows what a finer setting can still change, not how right it is — the envelope converges as Δx → 0, but to a packing that keeps its lids. Also the deepest overlap with the pile. Two costs: the deterministic one — grid points per mm (envelope), solver steps per disk (rapier) or events per disk (rolling), the x axis of [{SPEED_ACCURACY_FIGURE}]({SPEED_ACCURACY_FIGURE}), one panel per method with settings to sweep (rolling has one setting, at error 0), and what the knee is chosen on — and the measured CPU time per disk, which differs from machine to machine and so is not in this report: every run writes it to `{TIMINGS_MARKDOWN}` and `{SPEED_TIME_FIGURE}` (every method on one axis) beside the report, files git ignores. The knee is the point furthest below the chord of the log–log curve of error against deterministic cost.\n",
        report.scenario.sweep_piles.as_ref().map_or(String::new(), |(g, [a, b])| {
            let seeds = if a == b { format!("seed {a}") } else { format!("seeds {a}–{b}") };
            format!("The piles: the rolling packings of grading {g}, {seeds}, a subset of part 2's, which replays every rolling packing of every grading; so the default settings' rows here differ from part 2's. ")
        }),
        {
            let mut seen: Vec<String> = Vec::new();
            for p in points {
                if let Some(r) = &p.self_reference {
                    let r = format!("{} at {r}", p.method);
                    if !seen.contains(&r) {
                        seen.push(r);
                    }
                }
            }
            seen.join("; ")
        },
    );
    let _ = writeln!(md, "| method | setting | cost | median error | 95 % error | max error | within 0.05 mm | 95 % self-convergence | max overlap | unsettled | mark |");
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
    for method in [Method::Envelope.name(), Method::Rapier.name()] {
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
        let why = if method == Method::Envelope.name() {
            format!("the default, {default}, is the paper's grid, kept so that the method stays the paper's; a finer Δx costs little (the envelope is cheap at any Δx) and is one flag away, `--dx`")
        } else if find(|p| p.default) == find(|p| p.cheapest_on_target) {
            format!("the default is that setting, {default}")
        } else {
            // Whole packings load contacts more deeply than a few one-step replays.
            format!("the default, {default}, also keeps whole packings within the overlap bound, which one-step replays load less deeply (see `RigidBodyParams`)")
        };
        let _ = writeln!(md, "\n- **{method}**: {knee}; {target}; {why}.");
    }
    let _ = writeln!(
        md,
        "\n![speed against accuracy, deterministic costs]({SPEED_ACCURACY_FIGURE})\n"
    );
}

fn section_failures(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(md, "## 5. Where methods fail\n");
    let Some(f) = &report.failures else {
        let _ = writeln!(md, "Not run.\n");
        return;
    };
    let _ = writeln!(md, "Each mode is provoked on purpose and detected.\n");
    let _ = writeln!(
        md,
        "| failure mode | provoked by | what happens | detected by |"
    );
    let _ = writeln!(md, "|---|---|---|---|");
    for lid in &f.lids {
        let confirmed = match (lid.confirmed_by_physics, lid.unstable_envelope) {
            (Some(c), Some(u)) => format!(
                "; `check --physics --pile fixed` moves {c} of them ({} in all{})",
                super::counted(u, "envelope disk moves", "envelope disks move"),
                lid.unstable_rapier_fixed.map_or(String::new(), |r| format!(
                    ", against {r} in the rapier-fixed packings"
                ))
            ),
            _ => String::new(),
        };
        let _ = writeln!(
            md,
            "| envelope lid (Fig. 14) | grading {}, {} packings | {} of {} disks ({}) are lid disks{} | static support check; `check --physics --pile fixed` |",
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
            format!(
                "; {} stopped: {}",
                super::counted(p.errors.len(), "run", "runs"),
                p.errors.join("; ")
            )
        };
        let _ = writeln!(
            md,
            "| {mode} | {}, {} packings | {} disks: max overlap {:.2} mm, {} pairs deeper than {deep} mm, {} pairs passed into each other (deeper than half the smaller radius), {} unsettled{errors} | `check --tolerance`; the centre-outside-the-box guard; `unsettled` in the packing file |",
            p.setting, p.packings, p.disks, p.max_overlap, p.deep_overlaps, p.interpenetrations, p.unsettled,
            deep = crate::error::num(crate::compare::failures::DEEP_OVERLAP),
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
        "| middle-product generator degenerates | {} random seed pairs | {} fall to 0 and {} enter a cycle within {} numbers (median life {}); {} degenerate within the {} numbers a packing needs | every pair state remembered, the first repeat caught; `pack` stops: “{}” |",
        g.seed_pairs, g.fell_to_zero, g.cycled, grouped(crate::compare::failures::KONISHI_LIFE_LIMIT), g.median_life.map_or("—".into(), |m| m.to_string()), g.degenerate_early, g.numbers_needed,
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
        "Grading {}. Void ratio in the whole box and in its interior (less a {} mm band at each wall, full height H) against box width, the stop rule's discard count scaled with the width ({} × B / {} mm, so that wide boxes fill as the paper's does). The interior of the widest box is the bulk value; the wall effect at width B is the distance of the whole box's mean from it, negligible once below the seed-to-seed standard deviation of the whole box at B ([{BOUNDARY_FIGURE}]({BOUNDARY_FIGURE})).\n",
        b.grading,
        b.wall_band,
        report.scenario.max_discards,
        report.scenario.box_spec.width
    );
    if let Some(solver) = &b.solver {
        // What part 4 measured at this setting, when it swept it.
        let measured = report.sweep.as_deref().and_then(|points| {
            let at = points.iter().find(|p| &p.setting == solver)?;
            let default = points.iter().find(|p| p.method == at.method && p.default)?;
            Some(format!(
                " (part 4: 95 % of rests within {:.3} mm of the exact rest, at {:.0} % of the default's solver steps)",
                at.p95_error,
                100.0 * at.cost / default.cost.max(1e-12)
            ))
        });
        let _ = writeln!(
            md,
            "The rigid-body runs here use {solver}{}: a void ratio needs no more, so their rows differ from part 1's by the chaos of independent runs, not by method.\n",
            measured.unwrap_or_default()
        );
    }
    let _ = writeln!(
        md,
        "This interior keeps the full height, ragged top included. A window that also leaves out the top layer, the loosest (`analyze --window`), gives a lower void ratio for the same packings; compare void ratios only within one window.\n"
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
            "\n- **{}**: run up to {width} mm wide only, so it has no bulk value and no wall effect of its own; its rows read beside the others' at the same widths, on the same draws.",
            strategy.label()
        );
    }
    let _ = writeln!(md, "\n![boundary effect]({BOUNDARY_FIGURE})\n");
}

/// What each phase runs, in counts that do not depend on the machine; the seconds go to
/// `timings.md`.
fn section_cost(md: &mut String, report: &ComparisonReport) {
    let _ = writeln!(
        md,
        "## {}. What each phase costs\n",
        // The statics and friction parts, when the scenario runs them, come before this one.
        friction_part(report) + usize::from(report.friction.is_some())
    );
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
pub(crate) const TIMINGS_MARKDOWN: &str = "timings.md";

/// `timings.md`: wall-clock time of each phase and strategy of one run, on the machine it names.
pub fn timings_markdown(report: &ComparisonReport, t: &Timings) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Timings of `{}` (machine-dependent)\n",
        report.scenario.name
    );
    let _ = writeln!(
        md,
        "{}; {} threads, {:.1} s in all, by {}. Written by every run beside [report.md](report.md) (which holds nothing machine-dependent) and ignored by git. Also in `timings.json`.\n",
        t.machine, t.threads, t.total_seconds, report.generator
    );
    let _ = writeln!(md, "| phase | tasks | seconds | share | budget, s |");
    let _ = writeln!(md, "|---|---|---|---|---|");
    for p in &t.phases {
        let budget = match t.budget_seconds.get(&p.phase) {
            Some(&b) if p.seconds > b => format!("{} (over)", fixed(b, 1)),
            Some(&b) => fixed(b, 1),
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
            let _ = writeln!(md, "| {phase} | not run | — | — | {} |", fixed(*b, 1));
        }
    }
    if !t.budget_seconds.is_empty() {
        let _ = writeln!(
            md,
            "\nBudgets (the scenario's `budget_seconds`) are for an idle 2-core machine on 2 threads, {} s in all; a loaded or slower machine exceeds them in proportion.",
            fixed(t.budget_seconds.values().sum::<f64>(), 1)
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
    let strategy_per_disk = |name: StrategyKind| {
        t.strategies
            .iter()
            .find(|s| s.strategy == name)
            .map(|s| s.seconds_per_disk)
    };
    if let (Some(e), Some(r)) = (
        strategy_per_disk(StrategyKind::Envelope),
        strategy_per_disk(StrategyKind::RapierFixed),
    ) {
        let _ = writeln!(
            md,
            "\nSpeed ratio envelope : rapier-fixed = 1 : {:.0} per disk.",
            r / e
        );
    }
    if let Some(o) = strategy_per_disk(StrategyKind::Rolling) {
        let _ = writeln!(
            md,
            "\nRolling: {:.0} disks per second in the paper's box (whole packings, analysis excluded).",
            1.0 / o
        );
    }
    if let Some(points) = &report.sweep {
        if !t.sweep_seconds_per_disk.is_empty() {
            let _ = writeln!(md, "\nSweep of report part 4: CPU time per disk of the deposition alone on the first pile, the least of {TIMING_REPEATS} repetitions taken in turn across the settings ([{SPEED_TIME_FIGURE}]({SPEED_TIME_FIGURE})):\n");
            let _ = writeln!(
                md,
                "| method | setting | deterministic cost | time per disk |"
            );
            let _ = writeln!(md, "|---|---|---|---|");
            for (p, s) in points.iter().zip(&t.sweep_seconds_per_disk) {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} |",
                    p.method,
                    p.setting,
                    format_cost(p.cost),
                    per_disk(*s)
                );
            }
        }
    }
    md
}
