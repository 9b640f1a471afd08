//! The forces file, `grainpack-forces/1` (JSON): the summary, every contact with its forces and
//! every disk with its load (see [`crate::statics::Forces`]).
//!
//! Streamed, and its two long lists (a 10⁶-disk pile has 2·10⁶ contacts and 10⁶ disks, 840 MB of
//! pretty JSON) laid out here rather than by serde_json's pretty printer, in its exact bytes (a
//! test holds them equal): the printer took 1.9 s of a 10⁶-disk `forces` run, most of it in
//! indentation and key escaping; this takes a fraction of that, in no memory but its buffer.

use std::io::{self, Write};

use crate::packing::ContactTarget;
use crate::statics::{ContactForce, DiskLoad, Forces, SplitKind};

/// Streams the forces as pretty JSON with a final newline, the bytes of [`forces_to_json`].
pub fn write_forces_json(forces: &Forces, w: &mut dyn Write) -> io::Result<()> {
    let mut out = super::chunk::chunk_buffer();
    out.push_str("{\n  \"format\": ");
    push_json(&mut out, &forces.format)?;
    out.push_str(",\n  \"method\": ");
    push_json(&mut out, &forces.method)?;
    out.push_str(",\n  \"summary\": ");
    // The summary one level in: serde's pretty text with every line indented once more (JSON
    // strings hold no raw newline, so every newline is layout).
    let summary = serde_json::to_string_pretty(&forces.summary).map_err(io::Error::other)?;
    out.push_str(&summary.replace('\n', "\n  "));
    out.push_str(",\n  \"contacts\": ");
    let mut recent = Recent::new();
    push_list(&mut out, w, &forces.contacts, |out, c| {
        push_contact(out, c, &mut recent)
    })?;
    out.push_str(",\n  \"disks\": ");
    // Each split kind's name once, from serde (a `to_string` per disk was 10⁶ allocations).
    let mut names: Vec<(SplitKind, String)> = Vec::new();
    for kind in forces.disks.iter().filter_map(|d| d.split) {
        if !names.iter().any(|(k, _)| *k == kind) {
            names.push((
                kind,
                serde_json::to_string(&kind).map_err(io::Error::other)?,
            ));
        }
    }
    push_list(&mut out, w, &forces.disks, |out, d| {
        push_disk(out, d, &names, &mut recent)
    })?;
    out.push_str("\n}\n");
    w.write_all(out.as_bytes())
}

/// The forces as pretty JSON with a final newline.
pub fn forces_to_json(forces: &Forces) -> String {
    let mut bytes = Vec::new();
    write_forces_json(forces, &mut bytes).expect("forces serialise into memory");
    String::from_utf8(bytes).expect("JSON is UTF-8")
}

fn push_json<T: serde::Serialize + ?Sized>(out: &mut String, value: &T) -> io::Result<()> {
    out.push_str(&serde_json::to_string(value).map_err(io::Error::other)?);
    Ok(())
}

/// A list of records at the file's second level, `[]` when empty, flushing `out` to `w` as it
/// fills.
fn push_list<T>(
    out: &mut String,
    w: &mut dyn Write,
    items: &[T],
    mut push: impl FnMut(&mut String, &T),
) -> io::Result<()> {
    if items.is_empty() {
        out.push_str("[]");
        return Ok(());
    }
    out.push('[');
    for (k, item) in items.iter().enumerate() {
        out.push_str(if k == 0 { "\n    {" } else { ",\n    {" });
        push(out, item);
        out.push_str("\n    }");
        super::chunk::write_if_full(out, w)?;
    }
    out.push_str("\n  ]");
    Ok(())
}

/// A field's `,\n      "name": ` (or, opening a record, without the comma) as one literal, so
/// that each is one inlined copy rather than three calls: the record's layout was half of the
/// file's writing time, in `memcpy` calls of a few bytes each.
macro_rules! key {
    (first $name:literal) => {
        concat!("\n      \"", $name, "\": ")
    };
    ($name:literal) => {
        concat!(",\n      \"", $name, "\": ")
    };
}

fn push_usize(out: &mut String, n: usize) {
    out.push_str(itoa::Buffer::new().format(n));
}

/// A float as serde_json writes it: its shortest digits, `null` when not finite. Zero, most
/// forces below a pull, skips the digit search.
fn push_float(out: &mut String, x: f64) {
    if x == 0.0 {
        out.push_str(if x.is_sign_negative() { "-0.0" } else { "0.0" });
    } else if x.is_finite() {
        out.push_str(zmij::Buffer::new().format_finite(x));
    } else {
        out.push_str("null");
    }
}

/// The text of recently written floats, by bit pattern, for the fields whose values repeat: a
/// pile's weights are those of its few disk sizes (four in grading A), most loads equal them,
/// and most gaps are one of a few rounding residues (1.4210854715202004e-14 mm), so a table of
/// 256 skips most of their digit searches. Normals and forces rarely repeat and are not kept.
struct Recent {
    slots: Vec<(u64, String)>,
}

impl Recent {
    fn new() -> Self {
        Recent {
            slots: vec![(0, String::new()); 256],
        }
    }

    /// [`push_float`], from the table where x was written lately.
    fn push(&mut self, out: &mut String, x: f64) {
        if x == 0.0 || !x.is_finite() {
            return push_float(out, x);
        }
        let bits = x.to_bits();
        // Fibonacci hashing: the top byte of the bits times 2⁶⁴/φ.
        let slot = &mut self.slots[(bits.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 56) as usize];
        if slot.0 != bits || slot.1.is_empty() {
            slot.0 = bits;
            slot.1.clear();
            push_float(&mut slot.1, x);
        }
        out.push_str(&slot.1);
    }
}

fn push_contact(out: &mut String, c: &ContactForce, recent: &mut Recent) {
    out.push_str(key!(first "a"));
    push_usize(out, c.a);
    out.push_str(key!("a_draw"));
    push_usize(out, c.a_draw);
    out.push_str(key!("b"));
    match c.b {
        ContactTarget::Particle(j) => push_usize(out, j),
        ContactTarget::Floor => out.push_str("\"floor\""),
        ContactTarget::Left => out.push_str("\"left\""),
        ContactTarget::Right => out.push_str("\"right\""),
    }
    out.push_str(key!("b_draw"));
    match c.b_draw {
        Some(d) => push_usize(out, d),
        None => out.push_str("null"),
    }
    out.push_str(concat!(key!("normal"), "[\n        "));
    push_float(out, c.normal[0]);
    out.push_str(",\n        ");
    push_float(out, c.normal[1]);
    out.push_str(concat!("\n      ]", key!("gap_mm")));
    recent.push(out, c.gap_mm);
    out.push_str(key!("normal_force"));
    push_float(out, c.normal_force);
    out.push_str(key!("tangential_force"));
    push_float(out, c.tangential_force);
    out.push_str(key!("normal_force_ratio"));
    push_float(out, c.normal_force_ratio);
    out.push_str(if c.at_limit {
        concat!(key!("at_limit"), "true")
    } else {
        concat!(key!("at_limit"), "false")
    });
}

/// A disk's record; `names` holds the JSON text of every split kind the disks have.
fn push_disk(out: &mut String, d: &DiskLoad, names: &[(SplitKind, String)], recent: &mut Recent) {
    out.push_str(key!(first "particle"));
    push_usize(out, d.particle);
    out.push_str(key!("draw"));
    push_usize(out, d.draw);
    out.push_str(key!("weight"));
    recent.push(out, d.weight);
    out.push_str(key!("load"));
    recent.push(out, d.load);
    if let Some(kind) = d.split {
        out.push_str(key!("split"));
        match names.iter().find(|(k, _)| *k == kind) {
            Some((_, name)) => out.push_str(name),
            None => {
                let _ = push_json(out, &kind);
            }
        }
    }
}
