//! Contact forces as CSV, one contact per line, the columns of [`FORCES_CSV_HEADER`].
//!
//! `b` is a particle index or `floor`, `left`, `right` (with an empty `b_draw`); the normal
//! points from a to b; forces in N per metre of thickness; `ratio` is f / ⟨f⟩; `at_limit` is 1 for
//! the contacts at the friction limit at μ* (`--least-friction`), `tension` 1 for a pull.

use std::fmt::Write;

use super::push_f64;

use crate::packing::ContactTarget;
use crate::statics::Forces;

/// The header line of the forces CSV.
pub const FORCES_CSV_HEADER: &str =
    "a,a_draw,b,b_draw,normal_x,normal_y,gap_mm,normal_force_n_per_m,tangential_force_n_per_m,ratio,at_limit,tension";

/// The contacts of `forces` as CSV.
pub fn forces_to_csv(forces: &Forces) -> String {
    let mut text = format!("{FORCES_CSV_HEADER}\n");
    for c in &forces.contacts {
        let b = match c.b {
            ContactTarget::Particle(j) => j.to_string(),
            ContactTarget::Floor => "floor".into(),
            ContactTarget::Left => "left".into(),
            ContactTarget::Right => "right".into(),
        };
        let b_draw = c.b_draw.map(|d| d.to_string()).unwrap_or_default();
        let _ = write!(text, "{},{},{b},{b_draw}", c.a, c.a_draw);
        for x in [
            c.normal[0],
            c.normal[1],
            c.gap_mm,
            c.normal_force,
            c.tangential_force,
            c.normal_force_ratio,
        ] {
            text.push(',');
            push_f64(&mut text, x);
        }
        let _ = writeln!(
            text,
            ",{},{}",
            u8::from(c.at_limit),
            u8::from(c.normal_force < 0.0)
        );
    }
    text
}
