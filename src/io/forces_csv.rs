//! Contact forces as CSV, one contact per line, the columns of [`FORCES_CSV_HEADER`].
//!
//! `b` is a particle index or `floor`, `left`, `right` (with an empty `b_draw`); the normal
//! points from a to b; forces in N per metre of thickness; `ratio` is f / ⟨f⟩; `at_limit` is 1 for
//! the contacts at the friction limit at μ* (`--least-friction`), `tension` 1 for a pull.

use std::io::{self, Write};

use super::push_f64;

use crate::packing::ContactTarget;
use crate::statics::Forces;

/// The header line of the forces CSV.
pub const FORCES_CSV_HEADER: &str =
    "a,a_draw,b,b_draw,normal_x,normal_y,gap_mm,normal_force_n_per_m,tangential_force_n_per_m,ratio,at_limit,tension";

/// Streams the contacts of `forces` as CSV, the bytes of [`forces_to_csv`].
pub fn write_forces_csv(forces: &Forces, w: &mut dyn Write) -> io::Result<()> {
    let mut out = super::chunk::chunk_buffer();
    out.push_str(FORCES_CSV_HEADER);
    out.push('\n');
    let mut digits = itoa::Buffer::new();
    for c in &forces.contacts {
        out.push_str(digits.format(c.a));
        out.push(',');
        out.push_str(digits.format(c.a_draw));
        out.push(',');
        match c.b {
            ContactTarget::Particle(j) => out.push_str(digits.format(j)),
            ContactTarget::Floor => out.push_str("floor"),
            ContactTarget::Left => out.push_str("left"),
            ContactTarget::Right => out.push_str("right"),
        }
        out.push(',');
        if let Some(d) = c.b_draw {
            out.push_str(digits.format(d));
        }
        for x in [
            c.normal[0],
            c.normal[1],
            c.gap_mm,
            c.normal_force,
            c.tangential_force,
            c.normal_force_ratio,
        ] {
            out.push(',');
            push_f64(&mut out, x);
        }
        out.push_str(if c.at_limit { ",1" } else { ",0" });
        out.push_str(if c.normal_force < 0.0 { ",1\n" } else { ",0\n" });
        super::chunk::write_if_full(&mut out, w)?;
    }
    w.write_all(out.as_bytes())
}

/// The contacts of `forces` as CSV.
pub fn forces_to_csv(forces: &Forces) -> String {
    let mut bytes = Vec::new();
    write_forces_csv(forces, &mut bytes).expect("CSV written into memory");
    String::from_utf8(bytes).expect("CSV is UTF-8")
}
