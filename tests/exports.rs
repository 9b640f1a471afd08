//! The export formats DEM users open (`--format vtk`, `lammps`, contacts `csv`), each read back
//! by an independent parser here and compared with the packing file.

use std::fs;

use grainpack::io::read_packing;
use grainpack::packing::{ContactTarget, Packing};
use tempfile::TempDir;

use crate::common::{grainpack, stderr, words};

fn run(dir: &TempDir, args: &[&str]) {
    let out = grainpack(dir.path(), args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
}

/// An envelope packing with its contacts, A seed 1.
fn packing_with_contacts(dir: &TempDir) -> Packing {
    run(
        dir,
        &words("pack --grading A --seed 1 --contacts -o a.json"),
    );
    read_packing(&dir.path().join("a.json")).unwrap()
}

/// The disk–disk pairs of a packing's contacts.
fn pairs(packing: &Packing) -> Vec<(usize, usize)> {
    crate::common::particle_pairs(packing.contacts.as_ref().unwrap())
}

/// The numbers after a VTK section keyword, up to the next keyword line.
fn vtk_section<'a>(lines: &[&'a str], keyword: &str) -> (Vec<&'a str>, Vec<&'a str>) {
    let start = lines
        .iter()
        .position(|l| l.starts_with(keyword))
        .unwrap_or_else(|| panic!("no {keyword}"));
    let header: Vec<&str> = lines[start].split_whitespace().collect();
    let body: Vec<&str> = lines[start + 1..]
        .iter()
        .take_while(|l| {
            l.trim()
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_digit() || c == '-')
        })
        .copied()
        .collect();
    (header, body)
}

#[test]
fn pack_format_vtk_is_legacy_polydata_with_radius_and_draw_per_disk_and_contacts_as_lines() {
    let dir = TempDir::new().unwrap();
    let packing = packing_with_contacts(&dir);
    run(
        &dir,
        &words("pack --grading A --seed 1 --format vtk -o a.vtk"),
    );
    let text = fs::read_to_string(dir.path().join("a.vtk")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "# vtk DataFile Version 3.0");
    assert_eq!(lines[2], "ASCII");
    assert_eq!(lines[3], "DATASET POLYDATA");
    let n = packing.particles.len();
    let (header, points) = vtk_section(&lines, "POINTS");
    assert_eq!(header[1].parse::<usize>().unwrap(), n);
    for (line, p) in points.iter().zip(&packing.particles) {
        let xyz: Vec<f64> = line
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(xyz, vec![p.x, p.y, 0.0]);
    }
    let (header, vertices) = vtk_section(&lines, "VERTICES");
    assert_eq!(header[1..], [n.to_string(), (2 * n).to_string()]);
    assert_eq!(vertices.len(), n);
    let (header, lines_body) = vtk_section(&lines, "LINES");
    let read: Vec<(usize, usize)> = lines_body
        .iter()
        .map(|l| {
            let v: Vec<usize> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            assert_eq!(v[0], 2);
            (v[1], v[2])
        })
        .collect();
    // The same contacts as the packing file's (--contacts uses the same default tolerance).
    assert_eq!(read, pairs(&packing));
    assert_eq!(header[1].parse::<usize>().unwrap(), read.len());
    assert!(!read.is_empty());
    let (_, radii) = vtk_section(&lines, "LOOKUP_TABLE default");
    let radii: Vec<f64> = radii.iter().map(|v| v.parse().unwrap()).collect();
    assert_eq!(
        radii,
        packing.particles.iter().map(|p| p.r).collect::<Vec<_>>()
    );
    let draws_at = lines
        .iter()
        .position(|l| *l == "SCALARS draw int 1")
        .unwrap();
    let draws: Vec<usize> = lines[draws_at + 2..draws_at + 2 + n]
        .iter()
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(
        draws,
        packing.particles.iter().map(|p| p.draw).collect::<Vec<_>>()
    );
}

#[test]
fn pack_format_lammps_is_a_read_data_file_of_spheres_with_each_disks_diameter_and_centre() {
    let dir = TempDir::new().unwrap();
    let packing = packing_with_contacts(&dir);
    run(&dir, &words("contacts a.json --format lammps -o a.data"));
    let text = fs::read_to_string(dir.path().join("a.data")).unwrap();
    let line_with = |suffix: &str| {
        text.lines()
            .find(|l| l.ends_with(suffix))
            .unwrap_or_else(|| panic!("no `{suffix}` line: {text}"))
    };
    let n: usize = line_with(" atoms")
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(n, packing.particles.len());
    assert_eq!(line_with(" atom types"), "1 atom types");
    let bounds = |suffix: &str| -> Vec<f64> {
        line_with(suffix)
            .split_whitespace()
            .take(2)
            .map(|v| v.parse().unwrap())
            .collect()
    };
    assert_eq!(bounds("xlo xhi"), vec![0.0, packing.box_spec.width]);
    let y = bounds("ylo yhi");
    assert!(y[0] == 0.0 && y[1] >= packing.box_spec.ceiling());
    assert_eq!(bounds("zlo zhi"), vec![-0.5, 0.5]);
    let atoms: Vec<&str> = text
        .lines()
        .skip_while(|l| *l != "Atoms # sphere")
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .collect();
    assert_eq!(atoms.len(), n);
    for (i, (line, p)) in atoms.iter().zip(&packing.particles).enumerate() {
        // LAMMPS ignores everything after '#'.
        let fields: Vec<f64> = line
            .split('#')
            .next()
            .unwrap()
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(
            fields,
            vec![(i + 1) as f64, 1.0, 2.0 * p.r, 1.0, p.x, p.y, 0.0]
        );
        assert!(line.ends_with(&format!("draw {}", p.draw)), "{line}");
    }
}

#[test]
fn contacts_format_csv_lists_every_contact_of_the_packing_file_with_draws_normal_and_gap() {
    let dir = TempDir::new().unwrap();
    let packing = packing_with_contacts(&dir);
    run(&dir, &words("contacts a.json --format csv -o c.csv"));
    let text = fs::read_to_string(dir.path().join("c.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(grainpack::io::CONTACTS_CSV_HEADER));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let contacts = packing.contacts.as_ref().unwrap();
    assert_eq!(rows.len(), contacts.len());
    for (row, c) in rows.iter().zip(contacts) {
        assert_eq!(row.len(), 7, "{row:?}");
        assert_eq!(row[0].parse::<usize>().unwrap(), c.a);
        assert_eq!(
            row[1].parse::<usize>().unwrap(),
            packing.particles[c.a].draw
        );
        match c.b {
            ContactTarget::Particle(j) => {
                assert_eq!(row[2].parse::<usize>().unwrap(), j);
                assert_eq!(row[3].parse::<usize>().unwrap(), packing.particles[j].draw);
            }
            ContactTarget::Floor => assert_eq!((row[2], row[3]), ("floor", "")),
            ContactTarget::Left => assert_eq!((row[2], row[3]), ("left", "")),
            ContactTarget::Right => assert_eq!((row[2], row[3]), ("right", "")),
        }
        let numbers: Vec<f64> = row[4..].iter().map(|v| v.parse().unwrap()).collect();
        assert_eq!(numbers, vec![c.normal[0], c.normal[1], c.gap]);
    }
    // The vtk export of `contacts` carries the same disk–disk pairs.
    run(&dir, &words("contacts a.json --format vtk -o c.vtk"));
    let vtk = fs::read_to_string(dir.path().join("c.vtk")).unwrap();
    let header = vtk.lines().find(|l| l.starts_with("LINES ")).unwrap();
    assert_eq!(
        header,
        format!(
            "LINES {} {}",
            pairs(&packing).len(),
            3 * pairs(&packing).len()
        )
    );
}

/// The text formats write floats through `push_f64` (zmij's digits) instead of `{}`: the bytes
/// must be `{}`'s for every f64, so every file stays byte-identical.
#[test]
fn floats_are_written_byte_for_byte_as_the_standard_formatter_writes_them() {
    let mut cases = vec![
        0.0,
        -0.0,
        1.0,
        -20.0,
        0.1,
        0.3,
        2.0f64.powi(53),
        2.0f64.powi(53) + 2.0,
        1e15,
        1e16,
        1e17,
        1e21,
        1e22,
        1e300,
        f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        1e-7,
        1.5e-5,
        123456.789,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    // A reproducible spread of bit patterns (every exponent) and of packing-like coordinates.
    let mut s: u64 = 0x9e3779b97f4a7c15;
    for i in 0..200_000 {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        cases.push(f64::from_bits(s));
        let u = (s >> 11) as f64 / (1u64 << 53) as f64;
        cases.push(u * 25_000.0);
        cases.push((u * 1e6).round() / 2f64.powi(i % 40));
    }
    for x in cases {
        let mut text = String::new();
        grainpack::io::command_line::push_f64(&mut text, x);
        assert_eq!(text, format!("{x}"), "bits {:#x}", x.to_bits());
    }
}

/// The pixels of a PNG that `render` wrote, read back by an independent reader of what it
/// writes (stored deflate blocks, RGB, filter 0): width, height and the RGB rows, after checking
/// every chunk's CRC-32 (bitwise, not by table) and the zlib stream's Adler-32.
fn read_stored_png(bytes: &[u8]) -> (usize, usize, Vec<u8>) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let crc = |data: &[u8]| {
        let mut c = !0u32;
        for &b in data {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 == 1 {
                    (c >> 1) ^ 0xedb8_8320
                } else {
                    c >> 1
                };
            }
        }
        !c
    };
    let be = |b: &[u8]| u32::from_be_bytes(b.try_into().unwrap()) as usize;
    let (mut at, mut size, mut idat) = (8, (0, 0), Vec::new());
    while at < bytes.len() {
        let len = be(&bytes[at..at + 4]);
        let body = &bytes[at + 4..at + 8 + len];
        assert_eq!(crc(body) as usize, be(&bytes[at + 8 + len..at + 12 + len]));
        match &body[..4] {
            b"IHDR" => {
                size = (be(&body[4..8]), be(&body[8..12]));
                assert_eq!(&body[12..17], &[8, 2, 0, 0, 0]);
            }
            b"IDAT" => idat.extend_from_slice(&body[4..]),
            b"IEND" => assert_eq!(at + 12 + len, bytes.len()),
            other => panic!("unexpected chunk {other:?}"),
        }
        at += 12 + len;
    }
    assert_eq!(idat[0] & 0x0f, 8, "deflate");
    let (mut raw, mut i) = (Vec::new(), 2);
    loop {
        let last = idat[i] & 1 == 1;
        assert_eq!(idat[i] >> 1, 0, "stored block");
        let n = usize::from(u16::from_le_bytes([idat[i + 1], idat[i + 2]]));
        raw.extend_from_slice(&idat[i + 5..i + 5 + n]);
        i += 5 + n;
        if last {
            break;
        }
    }
    let (mut a, mut b) = (1u64, 0u64);
    for &x in &raw {
        a = (a + u64::from(x)) % 65_521;
        b = (b + a) % 65_521;
    }
    assert_eq!(((b << 16) | a) as usize, be(&idat[i..i + 4]));
    let (w, h) = size;
    assert_eq!(raw.len(), h * (3 * w + 1));
    (w, h, raw)
}

/// A packing too large for an SVG a viewer opens is drawn as a PNG: `-o FILE.png` writes a valid
/// bitmap of the box whose shaded fraction is the packing's solid fraction (the shading is the
/// solid each pixel holds), at most 2048 px a side, and the flags a PNG does not draw are refused.
#[test]
fn render_writes_a_png_whose_shaded_fraction_is_the_packings_solid_fraction() {
    let dir = TempDir::new().unwrap();
    let packing = packing_with_contacts(&dir);
    run(&dir, &words("render a.json -o a.png --scale 2"));
    let (w, h, raw) = read_stored_png(&fs::read(dir.path().join("a.png")).unwrap());
    let top = packing
        .particles
        .iter()
        .map(|p| p.y + p.r)
        .fold(packing.box_spec.ceiling(), f64::max);
    assert_eq!(
        (w, h),
        ((250.0 * 2.0) as usize, (top * 2.0).ceil() as usize)
    );
    // Shaded pixels (not white) against the disks' area in the picture's area.
    let shaded = raw
        .chunks(3 * w + 1)
        .flat_map(|row| row[1..].chunks(3))
        .filter(|px| px != &[255, 255, 255])
        .count() as f64;
    let solid: f64 = packing
        .particles
        .iter()
        .map(|p| std::f64::consts::PI * p.r * p.r)
        .sum();
    let want = solid / (250.0 * top);
    let got = shaded / (w * h) as f64;
    assert!(
        (got - want).abs() < 0.01,
        "shaded {got}, solid fraction {want}"
    );
    // A picture larger than the cap is drawn at a lower scale.
    run(&dir, &words("render a.json -o big.png --scale 1000"));
    let (w, h, _) = read_stored_png(&fs::read(dir.path().join("big.png")).unwrap());
    assert!(w.max(h) == 2048, "{w} x {h}");
    for flag in ["--contacts", "--forces"] {
        let out = grainpack(dir.path(), &["render", "a.json", "-o", "c.png", flag]);
        assert_eq!(out.status.code(), Some(2));
        assert!(stderr(&out).contains(flag), "{}", stderr(&out));
        assert!(!dir.path().join("c.png").exists());
    }
}

/// Past 200,000 disks `render` refuses an SVG (about 200 bytes a disk, more than a viewer opens)
/// and names the PNG that draws it.
#[test]
fn render_refuses_an_svg_of_more_than_200000_disks_and_draws_them_as_png() {
    let dir = TempDir::new().unwrap();
    run(
        &dir,
        &words("pack --method rolling --grading A --seed 1 --width 25000 --height 1e6 --max-particles 200001 -o big.json"),
    );
    let out = grainpack(dir.path(), &["render", "big.json", "-o", "big.svg"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("--output") && err.contains("*.png"), "{err}");
    assert!(!dir.path().join("big.svg").exists());
    run(&dir, &["render", "big.json", "-o", "big.png"]);
    let (w, h, _) = read_stored_png(&fs::read(dir.path().join("big.png")).unwrap());
    assert!(w <= 2048 && h <= 2048 && w.max(h) == 2048, "{w} x {h}");
}

#[test]
fn the_forces_file_is_serde_jsons_pretty_printing_of_the_forces_byte_for_byte() {
    use grainpack::io::{forces_to_json, write_forces_json};
    use grainpack::statics::{forces, ForceParams};
    // Every shape of record the file holds: the split's kinds and a pull, μ* with contacts at
    // the limit, a verdict without a solve (no contacts), walls and the floor as `b`.
    let frictionless = ForceParams::default();
    let least = ForceParams {
        least_friction: true,
        ..ForceParams::default()
    };
    let cases = [
        (crate::common::envelope_packing("A", 1), &frictionless),
        (crate::common::envelope_packing("B", 2), &least),
        (crate::common::stable_packing(), &frictionless),
        (crate::common::unstable_packing(), &frictionless),
        (
            crate::common::packing_in(100.0, 100.0, &[(50.0, 50.0, 10.0)]),
            &frictionless,
        ),
    ];
    let mut kinds = std::collections::BTreeSet::new();
    let mut extreme = 0;
    for (k, (packing, params)) in cases.iter().enumerate() {
        let mut result = forces(packing, params).unwrap();
        if k % 2 == 0 && !result.contacts.is_empty() {
            extreme += 1;
            // The numbers the writer lays out by itself: signed zeros, non-finite values (null),
            // the longest digits and exponents, the largest integers.
            let extremes = [
                -0.0,
                0.0,
                f64::NAN,
                f64::NEG_INFINITY,
                -1.2345678901234567e-300,
                f64::MIN_POSITIVE / 3.0,
                -f64::MAX,
                1e16,
                123456789012345680.0,
            ];
            for (i, c) in result.contacts.iter_mut().enumerate() {
                let x = |o: usize| extremes[(i + o) % extremes.len()];
                c.normal = [x(0), x(1)];
                (c.gap_mm, c.normal_force) = (x(2), x(3));
                (c.tangential_force, c.normal_force_ratio) = (x(4), x(5));
                c.at_limit = i % 2 == 0;
            }
            result.contacts[0].a = usize::MAX;
            result.contacts[0].a_draw = usize::MAX;
            result.contacts[0].b_draw = Some(usize::MAX);
            for (i, d) in result.disks.iter_mut().enumerate() {
                (d.weight, d.load) = (extremes[i % 9], extremes[(i + 4) % 9]);
            }
        }
        kinds.extend(result.disks.iter().map(|d| format!("{:?}", d.split)));
        let expected = serde_json::to_string_pretty(&result).unwrap() + "\n";
        assert_eq!(
            forces_to_json(&result),
            expected,
            "{}",
            result.summary.verdict
        );
        let mut streamed = Vec::new();
        write_forces_json(&result, &mut streamed).unwrap();
        assert_eq!(streamed, expected.as_bytes());
    }
    assert!(kinds.len() >= 3, "too few kinds of disk record: {kinds:?}");
    assert!(
        extreme > 0,
        "no case with contacts took the extreme numbers"
    );
}
