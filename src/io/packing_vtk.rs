//! Legacy VTK polydata (`.vtk`, ASCII) of a packing, for ParaView and VisIt: one point per disk
//! with its radius and draw as point data, and one line per disk–disk contact.
//!
//! In ParaView, a `Glyph` filter of type `Sphere` (or `2D Glyph` circle) scaled by `radius`
//! with scale factor 2 draws the disks; the lines are the contact network. Wall and floor
//! contacts have no second disk and are left out; the packing file and the contacts CSV keep
//! them. Coordinates are in mm, z = 0.
//!
//! ## References
//! VTK file formats, "Simple Legacy Formats" (VTK User's Guide, Kitware): `DATASET POLYDATA`
//! with `POINTS`, `VERTICES`, `LINES` and `POINT_DATA`.

use std::fmt::Write;

use super::push_f64;
use crate::packing::{Contact, ContactTarget, Packing};

/// The packing and its disk–disk `contacts` as a legacy VTK polydata file.
pub fn packing_to_vtk(packing: &Packing, contacts: &[Contact]) -> String {
    let n = packing.particles.len();
    let mut text = String::new();
    let w = &mut text;
    let _ = writeln!(w, "# vtk DataFile Version 3.0");
    // The title line: one line of at most 256 characters.
    let _ = writeln!(
        w,
        "grainpack packing: method {}, {n} disks, box {} x {} mm",
        packing.method.replace(['\n', '\r'], " "),
        packing.box_spec.width,
        packing.box_spec.height
    );
    let _ = writeln!(w, "ASCII");
    let _ = writeln!(w, "DATASET POLYDATA");
    let _ = writeln!(w, "POINTS {n} double");
    for p in &packing.particles {
        push_f64(w, p.x);
        w.push(' ');
        push_f64(w, p.y);
        w.push_str(" 0\n");
    }
    let _ = writeln!(w, "VERTICES {n} {}", 2 * n);
    for i in 0..n {
        let _ = writeln!(w, "1 {i}");
    }
    let pairs: Vec<(usize, usize)> = contacts
        .iter()
        .filter_map(|c| match c.b {
            ContactTarget::Particle(b) if b < n && c.a < n => Some((c.a, b)),
            _ => None,
        })
        .collect();
    let _ = writeln!(w, "LINES {} {}", pairs.len(), 3 * pairs.len());
    for (a, b) in &pairs {
        let _ = writeln!(w, "2 {a} {b}");
    }
    let _ = writeln!(w, "POINT_DATA {n}");
    let _ = writeln!(w, "SCALARS radius double 1");
    let _ = writeln!(w, "LOOKUP_TABLE default");
    for p in &packing.particles {
        push_f64(w, p.r);
        w.push('\n');
    }
    let _ = writeln!(w, "SCALARS draw int 1");
    let _ = writeln!(w, "LOOKUP_TABLE default");
    for p in &packing.particles {
        let _ = writeln!(w, "{}", p.draw);
    }
    text
}
