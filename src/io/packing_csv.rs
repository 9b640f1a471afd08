//! `--format csv`: one disk per line, `x,y,r` in mm, with a header, in deposition order.

use crate::packing::Packing;

pub fn packing_to_csv(packing: &Packing) -> String {
    let mut text = String::from("x,y,r\n");
    for p in &packing.particles {
        std::fmt::Write::write_fmt(&mut text, format_args!("{},{},{}\n", p.x, p.y, p.r))
            .expect("writing to a String");
    }
    text
}

/// Streams the CSV, the bytes of [`packing_to_csv`].
pub fn write_packing_csv(packing: &Packing, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    w.write_all(b"x,y,r\n")?;
    for p in &packing.particles {
        writeln!(w, "{},{},{}", p.x, p.y, p.r)?;
    }
    Ok(())
}
