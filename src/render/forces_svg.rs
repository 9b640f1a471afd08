//! The force-chain picture (`render --forces`): the packing with a line per contact from centre
//! to centre (to the touching point for the floor and walls), its width proportional to the
//! normal force; pulls in red, contacts at the friction limit at μ* in orange; a legend with the
//! force scale beside it.

use std::fmt::Write;

use super::packing_svg::{packing_panel, packing_panel_frame, panels_svg, Panel, RenderOptions};
use crate::error::fixed;
use crate::packing::{ContactTarget, Packing};
use crate::statics::Forces;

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
        let colour = if c.normal_force < 0.0 {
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
    let legend = legend(forces, largest, panel.height);
    panels_svg(&[panel, legend], 2)
}

/// The force scale (three widths), the colours and the verdict's model.
fn legend(forces: &Forces, largest: f64, height: f64) -> Panel {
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
        // A verdict reached without a solve (no support, a lid on one contact): no scale to show.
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
    for (colour, label) in [
        (PULL, "pull (frictionless split)"),
        (LIMIT, "at the friction limit (μ*)"),
    ] {
        let _ = writeln!(
            svg,
            r#"<line x1="{x0:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{colour}" stroke-width="4"/>"#,
            x0 + 40.0
        );
        text(&mut svg, x0 + 50.0, y, label);
        y += 22.0;
    }
    let s = &forces.summary;
    let model = match s.friction {
        Some(mu) if mu > 0.0 => format!("μ = {mu:.3}"),
        _ => "frictionless".to_string(),
    };
    text(&mut svg, x0, y + 6.0, &model);
    text(
        &mut svg,
        x0,
        y + 26.0,
        if s.feasible { "stands" } else { "cannot stand" },
    );
    Panel {
        body: format!(r#"<rect width="230" height="{height:.1}" fill="white"/>"#) + "\n" + &svg,
        width: 230.0,
        height,
    }
}
