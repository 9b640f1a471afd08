//! The force-chain picture (`render --forces`): the packing with a line per contact from centre
//! to centre (to the touching point for the floor and walls), its width proportional to the
//! normal force; pulls in red, contacts at the friction limit at μ* in orange; a legend beside it
//! with the force scale, the marks drawn, the model, the disk shading and the H line.

use std::fmt::Write;

use super::key::diameters_present;
use super::packing_svg::{
    legend_panel, packing_panel, packing_panel_frame, panels_svg, LegendItem, Panel, RenderOptions,
};
use crate::error::fixed;
use crate::packing::{ContactTarget, Packing};
use crate::statics::{Forces, Model};

/// The widest force line, px: the largest |normal force| of the picture.
const MAX_LINE_PX: f64 = 8.0;

const COMPRESSION: &str = "#036";
const PULL: &str = "#d22";
const LIMIT: &str = "#f80";

/// The packing with its force chains and a legend, as an SVG document.
pub fn forces_svg(packing: &Packing, forces: &Forces, options: &RenderOptions) -> String {
    let options = RenderOptions {
        contacts: false,
        ..options.clone()
    };
    let mut panel = packing_panel(packing, &options);
    let frame = packing_panel_frame(packing, &options);
    let largest = forces
        .contacts
        .iter()
        .map(|c| c.normal_force.abs())
        .fold(0.0, f64::max);
    let width = |f: f64| {
        if largest > 0.0 {
            MAX_LINE_PX * f.abs() / largest
        } else {
            0.0
        }
    };
    let body = &mut panel.body;
    for c in &forces.contacts {
        if c.normal_force == 0.0 && !c.at_limit {
            continue;
        }
        let a = &packing.particles[c.a];
        let (x2, y2) = match c.b {
            ContactTarget::Particle(j) => (packing.particles[j].x, packing.particles[j].y),
            _ => (
                a.x + c.normal[0] * (a.r + c.gap_mm),
                a.y + c.normal[1] * (a.r + c.gap_mm),
            ),
        };
        let colour = if is_pull(forces, c) {
            PULL
        } else if c.at_limit {
            LIMIT
        } else {
            COMPRESSION
        };
        let _ = writeln!(
            body,
            r#"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{colour}" stroke-width="{:.2}" stroke-linecap="round"><title>{} N/m</title></line>"#,
            frame.px(a.x),
            frame.py(a.y),
            frame.px(x2),
            frame.py(y2),
            width(c.normal_force).max(0.6),
            fixed(c.normal_force, 3)
        );
    }
    let legend = legend(packing, forces, largest, &options, panel.height);
    panels_svg(&[panel, legend], 2)
}

/// Whether `c` is a pull: only the frictionless split has them. The force sets of the friction
/// models hold n ≥ 0 to the solver's tolerance, so a normal force a few 1e-8 N/m below zero
/// there is rounding, not a pull to mark.
fn is_pull(forces: &Forces, c: &crate::statics::ContactForce) -> bool {
    forces.summary.model == Model::FrictionlessSplit && c.normal_force < 0.0
}

/// Width of the legend panel, px.
pub(crate) const LEGEND_PX: f64 = 260.0;

/// The force scale (three widths), the colours of the marks drawn, the model, and the key of the
/// packing's own marks (disk shading, the H line): only what the picture draws.
fn legend(
    packing: &Packing,
    forces: &Forces,
    largest: f64,
    options: &RenderOptions,
    height: f64,
) -> Panel {
    let mut svg = String::new();
    let (x0, mut y) = (16.0, 30.0);
    let text = |svg: &mut String, x: f64, y: f64, t: &str| {
        let _ = writeln!(
            svg,
            r#"<text x="{x:.1}" y="{:.1}" font-family="sans-serif" font-size="13">{t}</text>"#,
            y + 4.5
        );
    };
    text(&mut svg, x0, y, "normal force, N/m");
    y += 22.0;
    if largest == 0.0 {
        // No force set (no support, a lid, inadmissible at every μ tried): no lines drawn.
        text(&mut svg, x0, y, "none: no force set");
        y += 22.0;
    }
    for share in [1.0, 0.5, 0.25].into_iter().filter(|_| largest > 0.0) {
        let _ = writeln!(
            svg,
            r#"<line x1="{x0:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{COMPRESSION}" stroke-width="{:.2}"/>"#,
            x0 + 40.0,
            (MAX_LINE_PX * share).max(0.6)
        );
        text(&mut svg, x0 + 50.0, y, &fixed(largest * share, 2));
        y += 22.0;
    }
    let drawn = |c: &&crate::statics::ContactForce| c.normal_force != 0.0 || c.at_limit;
    let pulls = forces
        .contacts
        .iter()
        .filter(drawn)
        .any(|c| is_pull(forces, c));
    let limits = forces
        .contacts
        .iter()
        .filter(drawn)
        .any(|c| c.normal_force >= 0.0 && c.at_limit);
    for (colour, label, shown) in [
        (PULL, "pull (frictionless split)", pulls),
        (LIMIT, "at the friction limit (μ*)", limits),
    ] {
        if !shown {
            continue;
        }
        let _ = writeln!(
            svg,
            r#"<line x1="{x0:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{colour}" stroke-width="4"/>"#,
            x0 + 40.0
        );
        text(&mut svg, x0 + 50.0, y, label);
        y += 22.0;
    }
    let s = &forces.summary;
    let model = match (s.model, &s.least_friction) {
        (Model::FrictionlessSplit, _) => "frictionless split".to_string(),
        (Model::FrictionlessWholePile, _) => "frictionless, whole pile".to_string(),
        (Model::Coulomb, _) => format!("μ = {}", crate::error::num(s.friction.unwrap_or(0.0))),
        (Model::LeastFriction, Some(l)) => {
            format!("at μ* = {}", crate::statics::mu_star_text(l.mu))
        }
        (Model::LeastFriction, None) => "μ* searched: none found".to_string(),
    };
    text(&mut svg, x0, y + 6.0, &model);
    // A force set proves only a necessary condition: the verdict `forces` prints, shortened.
    let verdict: &[&str] = match (s.feasible, s.model) {
        (true, _) => &["admissible: necessary,", "not sufficient, to stand"],
        (false, Model::LeastFriction) => &["cannot stand at any μ tried"],
        (false, _) => &["cannot stand"],
    };
    for line in verdict {
        text(&mut svg, x0, y + 26.0, line);
        y += 18.0;
    }
    y += 26.0;
    // The packing's marks, keyed as the report's packing figures key them.
    let range = options
        .size_range
        .unwrap_or_else(|| super::packing_svg::radius_range(packing));
    let mut items = vec![
        LegendItem::Sizes(diameters_present(&[packing]).0, range),
        LegendItem::Line("#c03", "6 4", "H, the box height".into()),
    ];
    // Outlines over a force picture are the lid disks its caller rings (`render`, the report).
    if options.outlines.iter().any(|o| o.1 == super::LID_RING) {
        items.push(LegendItem::Ring(super::LID_RING, "lid disk".into()));
    }
    let key = legend_panel(&items, LEGEND_PX, options.scale);
    let _ = writeln!(
        svg,
        r#"<g transform="translate(0,{y:.1})">{}</g>"#,
        key.body
    );
    let height = height.max(y + key.height);
    Panel {
        body: format!(r#"<rect width="{LEGEND_PX}" height="{height:.1}" fill="white"/>"#)
            + "\n"
            + &svg,
        width: LEGEND_PX,
        height,
    }
}
