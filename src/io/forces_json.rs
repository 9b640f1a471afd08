//! The forces file, `grainpack-forces/1` (JSON): the summary, every contact with its forces and
//! every disk with its load (see [`crate::statics::Forces`]).
//!
//! Streamed, and its two long lists (a 10⁶-disk pile has 2·10⁶ contacts and 10⁶ disks, 840 MB of
//! pretty JSON) laid out here rather than by serde_json's pretty printer, in its exact bytes (a
//! test holds them equal): the printer took 1.9 s of a 10⁶-disk `forces` run, most of it in
//! indentation and key escaping; this takes a fraction of that, in no memory but its buffer.

use std::io::{self, Write};

use crate::packing::ContactTarget;
use crate::statics::{ContactForce, DiskLoad, Forces};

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
    push_list(&mut out, w, &forces.contacts, push_contact)?;
    out.push_str(",\n  \"disks\": ");
    push_list(&mut out, w, &forces.disks, push_disk)?;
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
    push: fn(&mut String, &T),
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

/// `"key": ` at a record's field level; `first` opens the record without a comma.
fn key(out: &mut String, name: &str, first: bool) {
    out.push_str(if first { "\n      \"" } else { ",\n      \"" });
    out.push_str(name);
    out.push_str("\": ");
}

fn push_usize(out: &mut String, n: usize) {
    out.push_str(itoa::Buffer::new().format(n));
}

/// A float as serde_json writes it: its shortest digits, `null` when not finite.
fn push_float(out: &mut String, x: f64) {
    if x.is_finite() {
        out.push_str(zmij::Buffer::new().format_finite(x));
    } else {
        out.push_str("null");
    }
}

fn push_contact(out: &mut String, c: &ContactForce) {
    key(out, "a", true);
    push_usize(out, c.a);
    key(out, "a_draw", false);
    push_usize(out, c.a_draw);
    key(out, "b", false);
    match c.b {
        ContactTarget::Particle(j) => push_usize(out, j),
        ContactTarget::Floor => out.push_str("\"floor\""),
        ContactTarget::Left => out.push_str("\"left\""),
        ContactTarget::Right => out.push_str("\"right\""),
    }
    key(out, "b_draw", false);
    match c.b_draw {
        Some(d) => push_usize(out, d),
        None => out.push_str("null"),
    }
    key(out, "normal", false);
    out.push_str("[\n        ");
    push_float(out, c.normal[0]);
    out.push_str(",\n        ");
    push_float(out, c.normal[1]);
    out.push_str("\n      ]");
    for (name, x) in [
        ("gap_mm", c.gap_mm),
        ("normal_force", c.normal_force),
        ("tangential_force", c.tangential_force),
        ("normal_force_ratio", c.normal_force_ratio),
    ] {
        key(out, name, false);
        push_float(out, x);
    }
    key(out, "at_limit", false);
    out.push_str(if c.at_limit { "true" } else { "false" });
}

fn push_disk(out: &mut String, d: &DiskLoad) {
    key(out, "particle", true);
    push_usize(out, d.particle);
    key(out, "draw", false);
    push_usize(out, d.draw);
    key(out, "weight", false);
    push_float(out, d.weight);
    key(out, "load", false);
    push_float(out, d.load);
    if let Some(kind) = d.split {
        key(out, "split", false);
        // A unit enum: its kebab-case name, as serde writes it.
        let _ = push_json(out, &kind);
    }
}
