//! `--format csv`: one disk per line, `x,y,r` in mm, with a header, in deposition order.

use super::push_f64;
use crate::packing::Packing;

/// The packing as CSV: the header `x,y,r`, then one disk per line in mm, in deposition order.
pub fn packing_to_csv(packing: &Packing) -> String {
    let mut text = String::from("x,y,r\n");
    for p in &packing.particles {
        push_line(&mut text, p.x, p.y, p.r);
    }
    text
}

/// Streams the CSV, the bytes of [`packing_to_csv`].
pub fn write_packing_csv(packing: &Packing, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    w.write_all(b"x,y,r\n")?;
    let mut line = String::with_capacity(80);
    for p in &packing.particles {
        line.clear();
        push_line(&mut line, p.x, p.y, p.r);
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}

/// `x,y,r\n`, each number as `{}` writes it.
fn push_line(out: &mut String, x: f64, y: f64, r: f64) {
    push_f64(out, x);
    out.push(',');
    push_f64(out, y);
    out.push(',');
    push_f64(out, r);
    out.push('\n');
}
