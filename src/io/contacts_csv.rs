//! Contacts as CSV, one contact per line: `a,a_draw,b,b_draw,normal_x,normal_y,gap_mm`.
//!
//! `a` and `b` are particle indices (`b` may be `floor`, `left` or `right`, with an empty
//! `b_draw`); the unit normal points from a to b; the gap is in mm, negative for an overlap.

use std::fmt::Write;

use super::push_f64;
use crate::packing::{Contact, ContactTarget, Packing};

/// The header line of the contacts CSV.
pub const CONTACTS_CSV_HEADER: &str = "a,a_draw,b,b_draw,normal_x,normal_y,gap_mm";

/// `contacts` of `packing` as CSV.
pub fn contacts_to_csv(packing: &Packing, contacts: &[Contact]) -> String {
    let draw = |i: usize| packing.particles.get(i).map_or(i, |p| p.draw);
    let mut text = format!("{CONTACTS_CSV_HEADER}\n");
    for c in contacts {
        let (b, b_draw) = match c.b {
            ContactTarget::Particle(j) => (j.to_string(), draw(j).to_string()),
            ContactTarget::Floor => ("floor".into(), String::new()),
            ContactTarget::Left => ("left".into(), String::new()),
            ContactTarget::Right => ("right".into(), String::new()),
        };
        let _ = write!(text, "{},{},{b},{b_draw},", c.a, draw(c.a));
        for v in [c.normal[0], c.normal[1]] {
            push_f64(&mut text, v);
            text.push(',');
        }
        push_f64(&mut text, c.gap);
        text.push('\n');
    }
    text
}
