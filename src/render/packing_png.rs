//! A packing as a bitmap (PNG): the picture of a packing too large for an SVG a viewer opens.
//!
//! Each pixel is shaded by the solid it holds: a disk wider than a pixel fills the pixels whose
//! centres it covers, a smaller one adds its area to the pixel under its centre, so a packing of
//! 10⁶ disks drawn a few pixels a disk reads as a density picture, its voids and size
//! segregation visible. Colours are the SVG's ([`fill_for`]): light for small disks, dark for
//! large ones, white for void. The file is an uncompressed PNG (stored deflate blocks, 3 bytes a
//! pixel): no codec dependency, and at most [`PNG_MAX_SIDE`]² pixels whatever the packing.

use super::radius_range;
use crate::packing::Packing;

/// The longest side of a PNG picture, px: the scale is lowered to fit (at most 12.6 MB).
pub const PNG_MAX_SIDE: u32 = 2048;

/// The packing as PNG bytes at `scale` px/mm, lowered so that neither side exceeds
/// [`PNG_MAX_SIDE`]; the picture spans the box's width and the higher of its walls and its
/// pile. Returns the bytes and the scale used.
pub fn packing_png(packing: &Packing, scale: f64) -> (Vec<u8>, f64) {
    let b = packing.box_spec;
    let top = packing
        .particles
        .iter()
        .map(|p| p.y + p.r)
        .fold(b.ceiling(), f64::max);
    let longest = b.width.max(top);
    let scale = scale.min(f64::from(PNG_MAX_SIDE) / longest);
    let (w, h) = (
        ((b.width * scale).ceil() as usize).clamp(1, PNG_MAX_SIDE as usize),
        ((top * scale).ceil() as usize).clamp(1, PNG_MAX_SIDE as usize),
    );
    let (r_min, r_max) = radius_range(packing);
    // Per pixel: the solid area it holds (in pixels, 1 = full) and that area times the shade t.
    let mut solid = vec![0f32; w * h];
    let mut shade = vec![0f32; w * h];
    let row_of = |y: f64| -> f64 { (top - y) * scale };
    for p in &packing.particles {
        let t = if r_max > r_min {
            ((p.r - r_min) / (r_max - r_min)) as f32
        } else {
            0.5
        };
        let (cx, cy, rp) = (p.x * scale, row_of(p.y), p.r * scale);
        if rp < 1.0 {
            let (i, j) = (cx.floor(), cy.floor());
            if i >= 0.0 && j >= 0.0 && (i as usize) < w && (j as usize) < h {
                let k = j as usize * w + i as usize;
                let area = (std::f64::consts::PI * rp * rp) as f32;
                solid[k] += area;
                shade[k] += area * t;
            }
            continue;
        }
        let j0 = (cy - rp).floor().max(0.0) as usize;
        let j1 = ((cy + rp).ceil().max(0.0) as usize).min(h);
        for j in j0..j1 {
            let dy = j as f64 + 0.5 - cy;
            let half = rp * rp - dy * dy;
            if half < 0.0 {
                continue;
            }
            let half = half.sqrt();
            let i0 = (cx - half - 0.5).ceil().max(0.0) as usize;
            let i1 = ((cx + half - 0.5).floor() + 1.0).clamp(0.0, w as f64) as usize;
            for i in i0..i1 {
                solid[j * w + i] += 1.0;
                shade[j * w + i] += t;
            }
        }
    }
    let mut rgb = Vec::with_capacity(h * (3 * w + 1));
    for j in 0..h {
        rgb.push(0); // PNG filter type None
        for i in 0..w {
            let k = j * w + i;
            let cover = solid[k].min(1.0);
            let colour = if solid[k] > 0.0 {
                hsl_light(shade[k] / solid[k])
            } else {
                [255.0; 3]
            };
            for c in colour {
                rgb.push((255.0 * (1.0 - cover) + c * cover).round() as u8);
            }
        }
    }
    (png_rgb(w as u32, h as u32, &rgb), scale)
}

/// RGB of [`fill_for`]'s hsl(35, 45 %, 85 − 45 t %), 0–255.
fn hsl_light(t: f32) -> [f32; 3] {
    let (hue, s, l) = (35.0 / 360.0, 0.45f32, (85.0 - 45.0 * t) / 100.0);
    let q = if l < 0.5 {
        l * (1.0 + s)
    } else {
        l + s - l * s
    };
    let p = 2.0 * l - q;
    let channel = |mut h: f32| {
        h = h.rem_euclid(1.0);
        255.0
            * if h < 1.0 / 6.0 {
                p + (q - p) * 6.0 * h
            } else if h < 0.5 {
                q
            } else if h < 2.0 / 3.0 {
                p + (q - p) * (2.0 / 3.0 - h) * 6.0
            } else {
                p
            }
    };
    [
        channel(hue + 1.0 / 3.0),
        channel(hue),
        channel(hue - 1.0 / 3.0),
    ]
}

/// A PNG of `rows` (each a filter byte then 3 bytes a pixel), its zlib stream of stored blocks.
fn png_rgb(width: u32, height: u32, rows: &[u8]) -> Vec<u8> {
    let mut zlib = vec![0x78, 0x01];
    let mut chunks = rows.chunks(65_535).peekable();
    if chunks.peek().is_none() {
        zlib.extend([1, 0, 0, 0xff, 0xff]);
    }
    while let Some(block) = chunks.next() {
        let last = chunks.peek().is_none();
        let len = block.len() as u16;
        zlib.push(u8::from(last));
        zlib.extend(len.to_le_bytes());
        zlib.extend((!len).to_le_bytes());
        zlib.extend(block);
    }
    zlib.extend(adler32(rows).to_be_bytes());
    let mut ihdr = Vec::with_capacity(13);
    ihdr.extend(width.to_be_bytes());
    ihdr.extend(height.to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]); // 8-bit RGB, deflate, adaptive filtering, no interlace
    let mut png = vec![0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    for (kind, data) in [
        (b"IHDR", &ihdr[..]),
        (b"IDAT", &zlib[..]),
        (b"IEND", &[][..]),
    ] {
        png.extend((data.len() as u32).to_be_bytes());
        let start = png.len();
        png.extend(kind);
        png.extend(data);
        let crc = crc32(&png[start..]);
        png.extend(crc.to_be_bytes());
    }
    png
}

fn adler32(data: &[u8]) -> u32 {
    let (mut a, mut b) = (1u32, 0u32);
    for chunk in data.chunks(5552) {
        for &x in chunk {
            a += u32::from(x);
            b += a;
        }
        a %= 65_521;
        b %= 65_521;
    }
    (b << 16) | a
}

fn crc32(data: &[u8]) -> u32 {
    let mut table = [0u32; 256];
    for (n, entry) in table.iter_mut().enumerate() {
        let mut c = n as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
        *entry = c;
    }
    !data.iter().fold(!0u32, |c, &x| {
        table[((c ^ u32::from(x)) & 0xff) as usize] ^ (c >> 8)
    })
}
