//! `--format csv`: one disk per line, `x,y,r` in mm, with a header, in deposition order.

use std::fmt::Write;

use crate::packing::Packing;

pub fn packing_to_csv(packing: &Packing) -> String {
    let mut text = String::from("x,y,r\n");
    for p in &packing.particles {
        writeln!(text, "{},{},{}", p.x, p.y, p.r).expect("writing to a String");
    }
    text
}
