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

use std::fmt::Write as _;
use std::io::{self, Write};

use super::push_f64;
use crate::packing::{ContactTarget, Packing};
use crate::statics::Forces;

/// Streams the contact network of `packing` with `forces` as a legacy VTK polydata file, the
/// bytes of [`forces_to_vtk`].
pub fn write_forces_vtk(packing: &Packing, forces: &Forces, w: &mut dyn Write) -> io::Result<()> {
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
    let mut out = super::chunk::chunk_buffer();
    let mut flush = |out: &mut String| super::chunk::write_if_full(out, w);
    let _ = writeln!(out, "# vtk DataFile Version 3.0");
    let _ = writeln!(
        out,
        "grainpack forces: method {}, {n} disks, {lines} contacts, N per m of thickness",
        packing.method.replace(['\n', '\r'], " ")
    );
    let _ = writeln!(out, "ASCII");
    let _ = writeln!(out, "DATASET POLYDATA");
    let _ = writeln!(out, "POINTS {points} double");
    // Floats through push_f64: `{}`'s bytes at a fraction of its cost.
    for [x, y] in packing
        .particles
        .iter()
        .map(|p| [p.x, p.y])
        .chain(ends.iter().copied())
    {
        push_f64(&mut out, x);
        out.push(' ');
        push_f64(&mut out, y);
        out.push_str(" 0\n");
        flush(&mut out)?;
    }
    let _ = writeln!(out, "LINES {lines} {}", 3 * lines);
    let mut digits = itoa::Buffer::new();
    let mut next_end = n;
    for c in &forces.contacts {
        let b = match c.b {
            ContactTarget::Particle(j) => j,
            _ => {
                next_end += 1;
                next_end - 1
            }
        };
        out.push_str("2 ");
        out.push_str(digits.format(c.a));
        out.push(' ');
        out.push_str(digits.format(b));
        out.push('\n');
        flush(&mut out)?;
    }
    let _ = writeln!(out, "POINT_DATA {points}");
    let point_scalars: [(&str, &dyn Fn(usize) -> f64); 3] = [
        ("radius", &|i| packing.particles[i].r),
        ("weight", &|i| forces.disks[i].weight),
        ("load", &|i| forces.disks[i].load),
    ];
    for (name, value) in point_scalars {
        let _ = writeln!(out, "SCALARS {name} double 1");
        let _ = writeln!(out, "LOOKUP_TABLE default");
        for i in 0..points {
            push_f64(&mut out, if i < n { value(i) } else { 0.0 });
            out.push('\n');
            flush(&mut out)?;
        }
    }
    let _ = writeln!(out, "CELL_DATA {lines}");
    let c = &forces.contacts;
    // Every cell scalar as a float; the flags are written as the integers they are.
    type CellScalar<'a> = (&'a str, &'a str, &'a dyn Fn(usize) -> f64);
    let cell_scalars: [CellScalar; 5] = [
        ("normal_force", "double", &|k| c[k].normal_force),
        ("tangential_force", "double", &|k| c[k].tangential_force),
        ("ratio", "double", &|k| c[k].normal_force_ratio),
        ("at_limit", "int", &|k| f64::from(u8::from(c[k].at_limit))),
        ("tension", "int", &|k| {
            f64::from(u8::from(c[k].normal_force < 0.0))
        }),
    ];
    for (name, ty, value) in cell_scalars {
        let _ = writeln!(out, "SCALARS {name} {ty} 1");
        let _ = writeln!(out, "LOOKUP_TABLE default");
        for k in 0..lines {
            push_f64(&mut out, value(k));
            out.push('\n');
            flush(&mut out)?;
        }
    }
    w.write_all(out.as_bytes())
}

/// The contact network of `packing` with `forces` as a legacy VTK polydata file.
pub fn forces_to_vtk(packing: &Packing, forces: &Forces) -> String {
    let mut bytes = Vec::new();
    write_forces_vtk(packing, forces, &mut bytes).expect("VTK written into memory");
    String::from_utf8(bytes).expect("VTK is UTF-8")
}
