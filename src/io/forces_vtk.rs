//! Legacy VTK polydata (`.vtk`, ASCII) of the contact network with its forces, for force chains
//! in ParaView: one point per disk centre (point data: radius, weight and load), one more point
//! per floor or wall contact (where it touches, radius 0), and one line per contact with its
//! forces as cell data.
//!
//! In ParaView, `Tube` on the lines with "Vary radius: by scalar" `normal_force` draws the force
//! chains; coordinates are in mm, z = 0, forces in N per metre of thickness.
//!
//! ## References
//! VTK file formats, "Simple Legacy Formats" (VTK User's Guide, Kitware): `DATASET POLYDATA`
//! with `POINTS`, `LINES`, `POINT_DATA` and `CELL_DATA`.

use std::fmt::Write;

use super::push_f64;
use crate::packing::{ContactTarget, Packing};
use crate::statics::Forces;

/// The contact network of `packing` with `forces` as a legacy VTK polydata file.
pub fn forces_to_vtk(packing: &Packing, forces: &Forces) -> String {
    let n = packing.particles.len();
    // Floor and wall contacts end at the touching point on the boundary.
    let ends: Vec<[f64; 2]> = forces
        .contacts
        .iter()
        .filter(|c| !matches!(c.b, ContactTarget::Particle(_)))
        .map(|c| {
            let p = &packing.particles[c.a];
            [
                p.x + c.normal[0] * (p.r + c.gap_mm),
                p.y + c.normal[1] * (p.r + c.gap_mm),
            ]
        })
        .collect();
    let points = n + ends.len();
    let lines = forces.contacts.len();
    let mut text = String::new();
    let w = &mut text;
    let _ = writeln!(w, "# vtk DataFile Version 3.0");
    let _ = writeln!(
        w,
        "grainpack forces: method {}, {n} disks, {lines} contacts, N per m of thickness",
        packing.method.replace(['\n', '\r'], " ")
    );
    let _ = writeln!(w, "ASCII");
    let _ = writeln!(w, "DATASET POLYDATA");
    let _ = writeln!(w, "POINTS {points} double");
    // Floats through push_f64: `{}`'s bytes at a fraction of its cost.
    for [x, y] in packing
        .particles
        .iter()
        .map(|p| [p.x, p.y])
        .chain(ends.iter().copied())
    {
        push_f64(w, x);
        w.push(' ');
        push_f64(w, y);
        w.push_str(" 0\n");
    }
    let _ = writeln!(w, "LINES {lines} {}", 3 * lines);
    let mut next_end = n;
    for c in &forces.contacts {
        let b = match c.b {
            ContactTarget::Particle(j) => j,
            _ => {
                next_end += 1;
                next_end - 1
            }
        };
        let _ = writeln!(w, "2 {} {b}", c.a);
    }
    let _ = writeln!(w, "POINT_DATA {points}");
    let mut point_scalars = |name: &str, values: &dyn Fn(usize) -> f64| {
        let _ = writeln!(w, "SCALARS {name} double 1");
        let _ = writeln!(w, "LOOKUP_TABLE default");
        for i in 0..points {
            push_f64(w, if i < n { values(i) } else { 0.0 });
            w.push('\n');
        }
    };
    point_scalars("radius", &|i| packing.particles[i].r);
    point_scalars("weight", &|i| forces.disks[i].weight);
    point_scalars("load", &|i| forces.disks[i].load);
    let _ = writeln!(w, "CELL_DATA {lines}");
    let mut cell_scalars = |name: &str, ty: &str, values: &dyn Fn(usize) -> String| {
        let _ = writeln!(w, "SCALARS {name} {ty} 1");
        let _ = writeln!(w, "LOOKUP_TABLE default");
        for k in 0..lines {
            let _ = writeln!(w, "{}", values(k));
        }
    };
    let c = &forces.contacts;
    let float = |x: f64| {
        let mut s = String::new();
        push_f64(&mut s, x);
        s
    };
    cell_scalars("normal_force", "double", &|k| float(c[k].normal_force));
    cell_scalars("tangential_force", "double", &|k| {
        float(c[k].tangential_force)
    });
    cell_scalars("ratio", "double", &|k| float(c[k].normal_force_ratio));
    cell_scalars("at_limit", "int", &|k| u8::from(c[k].at_limit).to_string());
    cell_scalars("tension", "int", &|k| {
        u8::from(c[k].normal_force < 0.0).to_string()
    });
    text
}
