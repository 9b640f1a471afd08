//! SVG drawing of a packing. Hand-written: it is a handful of circles and lines in the packing's
//! own millimetre coordinates (y flipped), which a plotting crate would only get in the way of.

use std::fmt::Write;

use crate::geometry::Disk;
use crate::packing::{ContactTarget, Packing};
use crate::Mm;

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
    /// Drop points to mark: a triangle above the box and a dotted line down to the floor at each
    /// x, mm (default none).
    pub drop_points: Vec<Mm>,
    /// The radius range the size shading spans (default: the packing's own), so that several
    /// panels shade one diameter alike.
    pub size_range: Option<(Mm, Mm)>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            contacts: false,
            scale: 3.0,
            title: None,
            highlight: Vec::new(),
            outlines: Vec::new(),
            drop_points: Vec::new(),
            size_range: None,
        }
    }
}

/// The ring around a lid disk, one its earlier disks and the box cannot hold up (Fig. 14): a
/// magenta no strategy's colour or the size shading uses, the same in `render` and the report.
pub const LID_RING: &str = "#d6007c";

/// The legend entry of [`LID_RING`], one name for those disks wherever they are drawn.
pub const LID_LEGEND: &str = "lid disk: the disks before it and the box cannot hold it up";

/// A fill colour per diameter class, from small (light) to large (dark), so size segregation is
/// visible at a glance.
pub fn fill_for(r: f64, r_min: f64, r_max: f64) -> String {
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
    /// The SVG elements of the drawing, in the panel's own px coordinates.
    pub body: String,
    /// px.
    pub width: f64,
    /// Height, px.
    pub height: f64,
}

/// Where a panel puts the packing's millimetres, px (for drawings over [`packing_panel`]).
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub margin: f64,
    pub title_h: f64,
    /// The highest y drawn, mm.
    pub top: Mm,
    /// px per mm.
    pub scale: f64,
}

impl Frame {
    pub fn px(&self, x: Mm) -> f64 {
        self.margin + x * self.scale
    }
    pub fn py(&self, y: Mm) -> f64 {
        self.title_h + self.margin + (self.top - y) * self.scale
    }
}

/// The packing drawn as a [`Panel`].
pub fn packing_panel(packing: &Packing, options: &RenderOptions) -> Panel {
    let b = &packing.box_spec;
    let s = options.scale;
    let title_lines: Vec<&str> = options
        .title
        .as_deref()
        .map_or(Vec::new(), |t| t.lines().collect());
    // Room above the box for whatever reaches past it: disks, outlines, drop-point marks.
    let frame = packing_panel_frame(packing, options);
    let (margin, title_h, top) = (frame.margin, frame.title_h, frame.top);
    let (w, h) = (b.width * s + 2.0 * margin, top * s + 2.0 * margin + title_h);
    let px = |x: f64| frame.px(x);
    let py = |y: f64| frame.py(y);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<rect width="{w:.1}" height="{h:.1}" fill="white"/>"#
    );
    for (i, line) in title_lines.iter().enumerate() {
        let _ = writeln!(
            svg,
            r#"<text x="{margin}" y="{:.0}" font-family="sans-serif" font-size="14">{}</text>"#,
            18.0 + 18.0 * i as f64,
            xml_escape(line)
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
    let (r_min, r_max) = options.size_range.unwrap_or_else(|| radius_range(packing));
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
                // The tolerance `analyze` uses, so the picture shows the contacts it counts; it is
                // within the detection's bound, so this never fails, and an impossible failure
                // draws no contact lines rather than panicking.
                detected = crate::analysis::detect_contacts(
                    packing,
                    crate::analysis::default_contact_tolerance(packing)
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
    for &x in &options.drop_points {
        let (x, y_top) = (px(x), py(top) - 2.0);
        let _ = writeln!(
            svg,
            r##"<line x1="{x:.2}" y1="{y_top:.2}" x2="{x:.2}" y2="{:.2}" stroke="#333" stroke-width="1" stroke-dasharray="2 3"/>"##,
            py(0.0)
        );
        let _ = writeln!(
            svg,
            r##"<polygon points="{:.2},{:.2} {:.2},{:.2} {x:.2},{y_top:.2}" fill="#333"/>"##,
            x - 6.0,
            y_top - 10.0,
            x + 6.0,
            y_top - 10.0
        );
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

/// The `Frame` (scale and origin) of [`packing_panel`] for `packing` and `options`.
pub fn packing_panel_frame(packing: &Packing, options: &RenderOptions) -> Frame {
    let s = options.scale;
    let lines = options.title.as_deref().map_or(0, |t| t.lines().count());
    let title_h = if lines == 0 {
        0.0
    } else {
        6.0 + 18.0 * lines as f64
    };
    let top = packing
        .particles
        .iter()
        .map(|p| p.y + p.r)
        .chain(options.outlines.iter().map(|(d, _)| d.y + d.r))
        .fold(packing.box_spec.ceiling(), f64::max)
        + if options.drop_points.is_empty() {
            0.0
        } else {
            14.0 / s
        };
    Frame {
        margin: 20.0,
        title_h,
        top,
        scale: s,
    }
}

/// The smallest and largest radius of a packing, mm.
pub fn radius_range(packing: &Packing) -> (Mm, Mm) {
    packing
        .particles
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.r), hi.max(p.r))
        })
}

/// One entry of a figure's legend panel.
#[derive(Clone, Debug)]
pub enum LegendItem {
    /// A scale bar of this many mm at the figure's px per mm.
    ScaleBar(Mm),
    /// One swatch per diameter, mm, shaded as the packings shade it, over this radius range.
    Sizes(Vec<Mm>, (Mm, Mm)),
    /// A line of this colour and dash pattern (`""`: solid).
    Line(&'static str, &'static str, String),
    /// A disk outline of this colour.
    Ring(&'static str, String),
    /// The drop-point triangle.
    DropPoint(String),
}

/// A legend as a panel of `width` px, to be placed beside or under pictures drawn at `scale` px
/// per mm.
pub fn legend_panel(items: &[LegendItem], width: f64, scale: f64) -> Panel {
    let mut svg = String::new();
    let (x0, mut y) = (24.0, 30.0);
    let text = |svg: &mut String, x: f64, y: f64, t: &str| {
        let _ = writeln!(
            svg,
            r#"<text x="{x:.1}" y="{:.1}" font-family="sans-serif" font-size="13">{}</text>"#,
            y + 4.5,
            xml_escape(t)
        );
    };
    let _ = writeln!(
        svg,
        r#"<rect width="{width:.1}" height="{{H}}" fill="white"/>"#
    );
    for item in items {
        match item {
            LegendItem::ScaleBar(mm) => {
                let len = mm * scale;
                let _ = writeln!(
                    svg,
                    r#"<path d="M{x0:.1},{:.1} v6 h{len:.1} v-6" fill="none" stroke="black" stroke-width="1.5"/>"#,
                    y - 3.0
                );
                text(
                    &mut svg,
                    x0 + len + 10.0,
                    y,
                    &format!("{} mm (scale)", crate::error::num(*mm)),
                );
                y += 26.0;
            }
            LegendItem::Sizes(diameters, (r_min, r_max)) => {
                text(&mut svg, x0, y, "disk diameter (shading):");
                y += 24.0;
                let mut x = x0 + 10.0;
                for &d in diameters {
                    let label = format!("{} mm", crate::error::num(d));
                    let _ = writeln!(
                        svg,
                        r#"<circle cx="{x:.1}" cy="{y:.1}" r="9" fill="{}" stroke="black" stroke-width="0.8"/>"#,
                        fill_for(d / 2.0, *r_min, *r_max)
                    );
                    text(&mut svg, x + 14.0, y, &label);
                    x += 44.0 + 8.0 * label.chars().count() as f64;
                    if x > width - 60.0 {
                        x = x0 + 10.0;
                        y += 24.0;
                    }
                }
                y += 28.0;
            }
            LegendItem::Line(colour, dash, label) => {
                let _ = writeln!(
                    svg,
                    r#"<line x1="{x0:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{colour}" stroke-width="1.5" stroke-dasharray="{dash}"/>"#,
                    x0 + 30.0
                );
                text(&mut svg, x0 + 40.0, y, label);
                y += 24.0;
            }
            LegendItem::Ring(colour, label) => {
                let _ = writeln!(
                    svg,
                    r#"<circle cx="{:.1}" cy="{y:.1}" r="9" fill="none" stroke="{colour}" stroke-width="2.5"/>"#,
                    x0 + 15.0
                );
                text(&mut svg, x0 + 40.0, y, label);
                y += 24.0;
            }
            LegendItem::DropPoint(label) => {
                let _ = writeln!(
                    svg,
                    r##"<polygon points="{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}" fill="#333"/>"##,
                    x0 + 9.0,
                    y - 6.0,
                    x0 + 21.0,
                    y - 6.0,
                    x0 + 15.0,
                    y + 4.0
                );
                text(&mut svg, x0 + 40.0, y, label);
                y += 24.0;
            }
        }
    }
    let height = y + 10.0;
    Panel {
        body: svg.replace("{H}", &format!("{height:.1}")),
        width,
        height,
    }
}

fn xml_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
