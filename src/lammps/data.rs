//! A LAMMPS data file (`read_data`) of a packing, atom style `sphere`, for follow-up runs in
//! LAMMPS or LIGGGHTS (`dimension 2`, `atom_style sphere`, `read_data FILE`).
//!
//! One atom per disk, ID = particle index + 1, type 1, its diameter, density 1 (set your own with
//! `set type 1 density`; in 2d LAMMPS takes it per area), x y and z = 0; each line ends with a
//! comment naming the particle and its draw. The box is [0, B] × [0, top], top the higher of
//! H + ΔH and the highest disk's top, and z spans [−0.5, 0.5] as a 2d run needs. Lengths are in
//! mm: with `units si` scale them, or read 1 length unit as 1 mm.
//!
//! ## References
//! LAMMPS documentation, `read_data` (header keywords `atoms`, `atom types`, `xlo xhi`, …;
//! the `Atoms # sphere` section: atom-ID atom-type diameter density x y z).

use std::fmt::Write;

use crate::float_text::push_f64;
use crate::packing::Packing;

/// The packing as a LAMMPS data file, atom style sphere, 2d.
pub fn packing_to_lammps(packing: &Packing) -> String {
    let b = &packing.box_spec;
    let top = packing
        .particles
        .iter()
        .map(|p| p.y + p.r)
        .fold(b.ceiling(), f64::max);
    let mut text = String::new();
    let w = &mut text;
    let _ = writeln!(
        w,
        "LAMMPS data file from grainpack: method {}, {} disks, lengths in mm, atom_style sphere, 2d",
        packing.method.replace(['\n', '\r'], " "),
        packing.particles.len()
    );
    let _ = writeln!(w);
    let _ = writeln!(w, "{} atoms", packing.particles.len());
    let _ = writeln!(w, "1 atom types");
    let _ = writeln!(w);
    let _ = writeln!(w, "0 {} xlo xhi", b.width);
    let _ = writeln!(w, "0 {top} ylo yhi");
    let _ = writeln!(w, "-0.5 0.5 zlo zhi");
    let _ = writeln!(w);
    let _ = writeln!(w, "Atoms # sphere");
    let _ = writeln!(w);
    for (i, p) in packing.particles.iter().enumerate() {
        let _ = write!(w, "{} 1 ", i + 1);
        push_f64(w, 2.0 * p.r);
        w.push_str(" 1 ");
        push_f64(w, p.x);
        w.push(' ');
        push_f64(w, p.y);
        let _ = writeln!(w, " 0 # particle {i} draw {}", p.draw);
    }
    text
}
