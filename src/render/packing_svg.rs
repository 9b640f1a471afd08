//! SVG drawing of a packing. Hand-written: it is a handful of circles and lines in the packing's
//! own millimetre coordinates (y flipped), which a plotting crate would only get in the way of.

use std::fmt::Write;

use crate::geometry::Disk;
use crate::packing::{ContactTarget, Packing};

/// What to draw besides the box and the disks.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Draw a line between the centres of touching disks, and a tick to the wall for wall contacts
    /// (default false).
    pub contacts: bool,
    /// Pixels per mm (default 3).
    pub scale: f64,
    /// A caption above the box (default none).
    pub title: Option<String>,
    /// Particle indices to draw in a highlight colour (default none).
    pub highlight: Vec<usize>,
    /// Extra disks drawn as coloured outlines over the packing, e.g. two methods' rest positions
    /// of one disk (default none).
    pub outlines: Vec<(Disk, &'static str)>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            contacts: false,
            scale: 3.0,
            title: None,
            highlight: Vec::new(),
            outlines: Vec::new(),
        }
    }
}

/// A fill colour per diameter class, from small (light) to large (dark), so size segregation is
/// visible at a glance.
fn fill_for(r: f64, r_min: f64, r_max: f64) -> String {
    let t = if r_max > r_min {
        (r - r_min) / (r_max - r_min)
    } else {
        0.5
    };
    let light = 85.0 - 45.0 * t;
    format!("hsl(35, 45%, {light:.0}%)")
}

/// The packing as an SVG document. Contacts are taken from the file when it has them, otherwise
/// detected geometrically with the packing's default tolerance.
pub fn packing_svg(packing: &Packing, options: &RenderOptions) -> String {
    let panel = packing_panel(packing, options);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.1} {h:.1}">"#,
        w = panel.width,
        h = panel.height
    );
    svg.push_str(&panel.body);
    svg.push_str("</svg>\n");
    svg
}

/// Panels side by side, in rows of `per_row`, as one SVG document.
pub fn panels_svg(panels: &[Panel], per_row: usize) -> String {
    let per_row = per_row.max(1);
    let rows: Vec<&[Panel]> = panels.chunks(per_row).collect();
    let width = rows
        .iter()
        .map(|r| r.iter().map(|p| p.width).sum::<f64>())
        .fold(0.0, f64::max);
    let height: f64 = rows
        .iter()
        .map(|r| r.iter().map(|p| p.height).fold(0.0, f64::max))
        .sum();
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.1} {height:.1}">"#
    );
    let mut y = 0.0;
    for row in rows {
        let mut x = 0.0;
        for p in row {
            let _ = writeln!(svg, r#"<g transform="translate({x:.1},{y:.1})">"#);
            svg.push_str(&p.body);
            svg.push_str("</g>\n");
            x += p.width;
        }
        y += row.iter().map(|p| p.height).fold(0.0, f64::max);
    }
    svg.push_str("</svg>\n");
    svg
}

/// A drawn packing without the document around it, to be placed beside others.
#[derive(Clone, Debug)]
pub struct Panel {
    pub body: String,
    /// px.
    pub width: f64,
    pub height: f64,
}

/// The packing drawn as a [`Panel`].
pub fn packing_panel(packing: &Packing, options: &RenderOptions) -> Panel {
    let b = &packing.box_spec;
    let s = options.scale;
    let margin = 20.0;
    let title_h = if options.title.is_some() { 24.0 } else { 0.0 };
    let top = packing
        .particles
        .iter()
        .map(|p| p.y + p.r)
        .fold(b.ceiling(), f64::max);
    let (w, h) = (b.width * s + 2.0 * margin, top * s + 2.0 * margin + title_h);
    let px = |x: f64| margin + x * s;
    let py = |y: f64| title_h + margin + (top - y) * s;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<rect width="{w:.1}" height="{h:.1}" fill="white"/>"#
    );
    if let Some(title) = &options.title {
        let _ = writeln!(
            svg,
            r#"<text x="{margin}" y="18" font-family="sans-serif" font-size="14">{}</text>"#,
            xml_escape(title)
        );
    }
    // The box: floor and walls drawn up to H + ΔH, H as a dashed line.
    let _ = writeln!(
        svg,
        r#"<polyline points="{:.2},{:.2} {:.2},{:.2} {:.2},{:.2} {:.2},{:.2}" fill="none" stroke="black" stroke-width="2"/>"#,
        px(0.0),
        py(b.ceiling()),
        px(0.0),
        py(0.0),
        px(b.width),
        py(0.0),
        px(b.width),
        py(b.ceiling())
    );
    let _ = writeln!(
        svg,
        r##"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#c03" stroke-dasharray="6 4"/>"##,
        px(0.0),
        py(b.height),
        px(b.width),
        py(b.height)
    );
    let (r_min, r_max) = packing
        .particles
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.r), hi.max(p.r))
        });
    for (i, p) in packing.particles.iter().enumerate() {
        let fill = if options.highlight.contains(&i) {
            "#e55".to_string()
        } else {
            fill_for(p.r, r_min, r_max)
        };
        let _ = writeln!(
            svg,
            r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="{fill}" stroke="black" stroke-width="0.8"><title>particle {i} (draw {}): x {} y {} r {}</title></circle>"#,
            px(p.x),
            py(p.y),
            p.r * s,
            p.draw,
            p.x,
            p.y,
            p.r
        );
    }
    if options.contacts {
        let detected;
        let contacts = match &packing.contacts {
            Some(c) => c,
            None => {
                // The default tolerance is within the detection's bound, so this never fails;
                // an impossible failure draws no contact lines rather than panicking.
                detected = crate::analysis::detect_contacts(
                    packing,
                    crate::analysis::DEFAULT_CONTACT_TOLERANCE
                        .min(crate::analysis::max_contact_tolerance(packing)),
                )
                .unwrap_or_default();
                &detected
            }
        };
        for c in contacts {
            let a = &packing.particles[c.a];
            let (x2, y2) = match c.b {
                ContactTarget::Particle(j) => (packing.particles[j].x, packing.particles[j].y),
                _ => (a.x + c.normal[0] * a.r, a.y + c.normal[1] * a.r),
            };
            let _ = writeln!(
                svg,
                r##"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#036" stroke-width="1.5"/>"##,
                px(a.x),
                py(a.y),
                px(x2),
                py(y2)
            );
        }
    }
    for (d, colour) in &options.outlines {
        let _ = writeln!(
            svg,
            r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="none" stroke="{colour}" stroke-width="2.5"/>"#,
            px(d.x),
            py(d.y),
            d.r * s
        );
    }
    Panel {
        body: svg,
        width: w,
        height: h,
    }
}

fn xml_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
