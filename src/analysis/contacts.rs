//! Contact detection: which disks touch each other, the floor or a wall.
//!
//! Two surfaces count as touching when their gap is below a tolerance. The envelope's grid puts a
//! disk's centre on x_m = m·Δx, so a disk resting in a valley touches the support it stopped on
//! exactly but its second support only to within about slope × Δx; the tolerance absorbs that.
//! Geometry is evaluated in f64 (the packings carry 1e-9 mm resolution; parry2d's ball–ball
//! contact is the same formula in f32).

use crate::packing::{Contact, ContactTarget, Packing};
use crate::validate::for_each_close_pair;
use crate::Mm;

/// Default contact tolerance, mm: one grid step of the paper's envelope (Δx = 0.5 mm) on a
/// support sloped at most 45° leaves a gap below 0.05 mm in practice (measured over presets
/// A–C); 0.05 mm is also above the rigid-body overlap bound.
pub const DEFAULT_CONTACT_TOLERANCE: Mm = 0.05;

/// Every contact with a gap below `tolerance`: particle pairs (a < b), then floor and walls, each
/// with the unit normal from `a` towards `b` and the gap (negative: overlap). Sorted by (a, b).
pub fn detect_contacts(packing: &Packing, tolerance: Mm) -> Vec<Contact> {
    let disks = packing.disks();
    let mut contacts = Vec::new();
    for_each_close_pair(&disks, tolerance, |a, b, gap| {
        let (da, db) = (&disks[a], &disks[b]);
        let d = da.centre_distance(db);
        let normal = if d > 0.0 {
            [(db.x - da.x) / d, (db.y - da.y) / d]
        } else {
            [0.0, 1.0]
        };
        contacts.push(Contact {
            a,
            b: ContactTarget::Particle(b),
            normal,
            gap,
        });
    });
    let width = packing.box_spec.width;
    for (a, d) in disks.iter().enumerate() {
        let walls: [(ContactTarget, Mm, [f64; 2]); 3] = [
            (ContactTarget::Floor, d.y - d.r, [0.0, -1.0]),
            (ContactTarget::Left, d.x - d.r, [-1.0, 0.0]),
            (ContactTarget::Right, width - d.x - d.r, [1.0, 0.0]),
        ];
        for (b, gap, normal) in walls {
            if gap < tolerance {
                contacts.push(Contact { a, b, normal, gap });
            }
        }
    }
    contacts.sort_by_key(|c| (c.a, c.b));
    contacts
}
