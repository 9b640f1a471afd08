//! Writes a finished comparison into its folder: report.md, report.json and the SVG figures,
//! which depend on the scenario and the code alone (a checkout stays clean after the main job);
//! and timings.md, timings.json and timings_speed_accuracy.svg, which depend on the machine and
//! which git ignores; all drawn before the first is written, the folder swapped in as a whole ([`crate::io::write_folder`]).

use std::path::Path;

use super::figures::{
    boundary_svg, gallery_svg, side_by_side_svg, speed_accuracy_svg, speed_accuracy_timed_svg,
    strategy_colour, void_ratio_per_seed_svg,
};
use super::markdown::{
    grading_figure, packings_figure, report_markdown, rose_figure, timings_markdown,
    BOUNDARY_FIGURE, GALLERY_FIGURE, SPEED_ACCURACY_FIGURE, SPEED_TIME_FIGURE, TIMINGS_MARKDOWN,
    VOID_RATIO_FIGURE,
};
use super::{
    grading_plot_svg, rose_svg, GradingPlotOptions, GradingSeries, RoseOptions, RoseSeries,
};
use crate::analysis::{grading_comparison, AngleHistogram};
use crate::compare::{Comparison, Scenario};
use crate::deposition::StrategyKind;
use crate::error::Result;
use crate::io::write_folder;

/// The names of the files a comparison of `scenario` writes, known before it runs (so that no
/// output can be an input, checked before any work).
pub fn comparison_files(scenario: &Scenario) -> Vec<String> {
    let mut names = Vec::new();
    for g in &scenario.gradings {
        names.extend([packings_figure(g), rose_figure(g), grading_figure(g)]);
    }
    names.push(VOID_RATIO_FIGURE.into());
    if scenario.sweep.enabled {
        names.extend([SPEED_ACCURACY_FIGURE, SPEED_TIME_FIGURE].map(String::from));
    }
    let has = |s| scenario.strategies.contains(&s);
    if scenario.agreement.enabled && has(StrategyKind::Envelope) && has(StrategyKind::RapierFixed) {
        names.push(GALLERY_FIGURE.into());
    }
    if scenario.boundary.enabled {
        names.push(BOUNDARY_FIGURE.into());
    }
    if scenario.statics.enabled {
        names.push(super::statics::FORCE_DISTRIBUTION_FIGURE.into());
        names.extend(
            scenario
                .strategies
                .iter()
                .map(|&s| super::statics::force_chain_figure(s)),
        );
    }
    if !scenario.friction.is_empty() {
        names.push(super::FRICTION_FIGURE.into());
    }
    names.extend(["report.json", "timings.json", "report.md", TIMINGS_MARKDOWN].map(String::from));
    names
}

/// Writes every file of the report as the folder `dir` (created if missing), all or nothing.
pub fn write_comparison(comparison: &Comparison, dir: &Path) -> Result<()> {
    let report = &comparison.report;
    let ensemble = &comparison.ensemble;
    // Everything is drawn first and written last, so a failure while drawing leaves no report
    // half-written.
    let mut files: Vec<(String, String)> = Vec::new();
    let mut write = |name: &str, text: String| files.push((name.to_string(), text));

    let gradings = report.grading_names();
    let first_seed = report.scenario.seeds[0];
    for g in &gradings {
        let panels: Vec<(String, &crate::packing::Packing)> = report
            .scenario
            .strategies
            .iter()
            .filter_map(|&s| {
                let title = format!("{g}, seed {first_seed}, {}", s.label());
                ensemble.packing(g, first_seed, s).map(|p| (title, p))
            })
            .collect();
        write(&packings_figure(g), side_by_side_svg(&panels));

        let mut histograms = Vec::new();
        let mut pooled = Vec::new();
        for &s in &report.scenario.strategies {
            let records: Vec<usize> = (0..ensemble.records.len())
                .filter(|&i| &ensemble.records[i].grading == g && ensemble.records[i].strategy == s)
                .collect();
            let mut sum = AngleHistogram::empty();
            for &i in &records {
                for (total, bin) in sum
                    .bins
                    .iter_mut()
                    .zip(&ensemble.records[i].contact_angles.bins)
                {
                    total.count += bin.count;
                }
            }
            histograms.push((
                format!("{} ({} contacts)", s.label(), sum.total()),
                sum,
                strategy_colour(s),
            ));
            // All seeds' particles together: the grading of the ensemble's result.
            if let Some(&first) = records.first() {
                let mut all = ensemble.packings[first].clone();
                for &i in &records[1..] {
                    all.particles
                        .extend(ensemble.packings[i].particles.iter().copied());
                }
                pooled.push((
                    format!("result, {} ({} packings)", s.label(), records.len()),
                    grading_comparison(&all, None),
                    strategy_colour(s),
                ));
            }
        }
        let series: Vec<RoseSeries<'_>> = histograms
            .iter()
            .map(|(label, h, colour)| RoseSeries {
                label,
                histogram: h,
                colour: Some(*colour),
            })
            .collect();
        write(
            &rose_figure(g),
            rose_svg(
                &series,
                &RoseOptions {
                    title: format!("Contact plane angles, grading {g}"),
                    ..RoseOptions::default()
                },
            ),
        );
        let series: Vec<GradingSeries<'_>> = pooled
            .iter()
            .map(|(label, grading, colour)| GradingSeries {
                label,
                grading,
                colour: Some(*colour),
            })
            .collect();
        write(
            &grading_figure(g),
            grading_plot_svg(
                &series,
                &GradingPlotOptions {
                    title: format!("Grading by mass, {g}: target and result"),
                    note: Some(
                        "Finer than the target: the stop rule discards disks reaching past H + ΔH, \
                         mostly large ones (the draws follow it)."
                            .into(),
                    ),
                    ..GradingPlotOptions::default()
                },
            ),
        );
    }
    write(VOID_RATIO_FIGURE, void_ratio_per_seed_svg(report));
    if let Some(points) = &report.sweep {
        write(SPEED_ACCURACY_FIGURE, speed_accuracy_svg(points));
        write(
            SPEED_TIME_FIGURE,
            speed_accuracy_timed_svg(
                points,
                &comparison.timings.sweep_seconds_per_disk,
                &comparison.timings.machine,
            ),
        );
    }
    if let Some(agreement) = &report.agreement {
        let worst: Vec<_> = agreement
            .worst
            .iter()
            .filter_map(|d| {
                let g = &gradings[d.grading_index];
                let packing = ensemble.packing(g, d.seed, StrategyKind::Rolling)?;
                let cause = d.class.map_or("agrees", |c| c.label());
                Some((
                    format!(
                        "{}: {g}, seed {}, {}\n{:.2} mm from the rolling rest: {cause}",
                        d.method.label(),
                        d.seed,
                        crate::packing::disk_label(d.particle, d.draw),
                        d.distance
                    ),
                    packing,
                    d,
                ))
            })
            .collect();
        write(GALLERY_FIGURE, gallery_svg(&worst));
    }
    if let Some(boundary) = &report.boundary {
        write(BOUNDARY_FIGURE, boundary_svg(boundary));
    }
    if let Some(statics) = &report.statics {
        write(
            super::statics::FORCE_DISTRIBUTION_FIGURE,
            super::statics::force_distribution_svg(&statics.distribution),
        );
        for figure in crate::compare::statics::force_figures(report, ensemble)? {
            let packing = ensemble
                .packing(
                    report.grading_names()[0],
                    report.scenario.seeds[0],
                    figure.strategy,
                )
                .expect("the figure's packing is in the ensemble");
            // Lid disks ringed as in the packing figures: they are why a pile has no force set.
            let outlines = if packing.pile_moved() {
                Vec::new()
            } else {
                crate::validate::unsupported_disks(
                    packing,
                    crate::analysis::default_contact_tolerance(packing),
                )
                .iter()
                .map(|u| {
                    (
                        packing.particles[u.particle].disk(),
                        crate::render::LID_RING,
                    )
                })
                .collect()
            };
            // The picture, its 40 px of margins and the legend fill a page's width, so that its
            // text reads at the size of the other figures' (12 px and more at 900 px).
            let scale = (super::figures::PAGE_WIDTH - 40.0 - crate::render::FORCES_LEGEND_PX)
                / packing.box_spec.width;
            let options = crate::render::RenderOptions {
                title: Some(figure.title),
                outlines,
                scale: scale.min(crate::render::RenderOptions::default().scale),
                ..crate::render::RenderOptions::default()
            };
            write(
                &super::statics::force_chain_figure(figure.strategy),
                crate::render::forces_svg(packing, &figure.forces, &options),
            );
        }
    }
    if let Some(friction) = &report.friction {
        write(super::FRICTION_FIGURE, super::friction_svg(friction));
    }
    write("report.json", super::json::report_json(report));
    write("report.md", report_markdown(report));
    // Machine-dependent, apart from the report (ignored by git: `/compare/*/timings.*`).
    write(
        "timings.json",
        super::json::timings_json(&comparison.timings),
    );
    write(
        TIMINGS_MARKDOWN,
        timings_markdown(report, &comparison.timings),
    );
    write_folder(dir, &files)
}
