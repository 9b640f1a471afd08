//! Contact detection: which disks touch each other, the floor or a wall.
//!
//! Two surfaces count as touching when their gap is below a tolerance. The envelope's grid puts a
//! disk's centre on x_m = m·Δx, so a disk resting in a valley touches the support it stopped on
//! exactly but its second support only to within about slope × Δx; the tolerance absorbs that.
//! Geometry is evaluated in f64 (the packings carry 1e-9 mm resolution; parry2d's ball–ball
//! contact is the same formula in f32).

use crate::error::{num, Error, Result};
use crate::geometry::Disk;
use crate::geometry::{try_for_each_close_pair, ByDisk};
use crate::packing::{BoxSpec, Contact, ContactTarget, Packing};
use crate::parameter::Parameter;
use crate::Mm;

pub use crate::deposition::DEFAULT_CONTACT_TOLERANCE;

/// The tolerance a packing's contacts are best detected with, mm.
///
/// For the envelope it is the grid spacing Δx: a disk stops on the grid point next to the true
/// valley, touching one support exactly and the other only to within about slope × Δx. Measured
/// on 60 envelope packings (presets A–C, seeds 1–20, Δx = 0.5 mm), the gap to the second-nearest
/// support had median 0.145 mm, 75th percentile 0.33 mm, and 84.5 % of disks had it within
/// 0.5 mm, after which the distribution flattens (89 % within 1 mm; the rest rest on the floor,
/// a wall or a lid). At Δx = 0.1 mm the median fell to 0.033 mm and the plateau began at 0.1 mm,
/// so the gap scales with Δx. Δx also separates supports from chance neighbours: over the same
/// 60 packings, of the disk pairs with a gap in (0, 0.5) mm 97 % were a first or second support
/// of the later disk, against 66 % in [0.5, 1) mm and 19 % in [1, 3) mm. With 0.05 mm instead,
/// 64 % of the second supports of disks off the floor are missed and the coordination number
/// falls from about 3 to about 2. Other methods get [`DEFAULT_CONTACT_TOLERANCE`]: on rapier
/// packings (fixed pile, friction 0, presets A–C, seeds 1–20) raising it to 0.5 mm adds only
/// about 0.1 to the coordination number (A: 3.01 → 3.12), so their contacts are tight.
///
/// It is never more than [`max_contact_tolerance`], so detection with it always runs.
pub fn default_contact_tolerance(packing: &Packing) -> Mm {
    let parameters = packing.run.as_ref().map(|run| &run.parameters);
    let tolerance = packing
        .known_method()
        .map_or(DEFAULT_CONTACT_TOLERANCE, |m| {
            m.contact_tolerance(parameters.unwrap_or(&serde_json::Value::Null))
        });
    tolerance.min(max_contact_tolerance(packing))
}

/// The largest contact tolerance, mm: the largest diameter in the packing (surfaces a whole disk
/// apart do not touch). It keeps the search local: each disk has a bounded number of candidates.
pub fn max_contact_tolerance(packing: &Packing) -> Mm {
    2.0 * packing.particles.iter().map(|p| p.r).fold(0.0, f64::max)
}

pub use crate::packing::MAX_CONTACTS_PER_DISK;

/// Every contact with a gap below `tolerance`: particle pairs (a < b), then floor and walls, each
/// with the unit normal from `a` towards `b` and the gap (negative: overlap). Sorted by (a, b).
///
/// Fails, naming `--tolerance`, on a tolerance that is negative, non-finite or above
/// [`max_contact_tolerance`], and when the packing has more than [`MAX_CONTACTS_PER_DISK`]
/// contacts per disk (memory stays linear in the disks).
///
/// ```
/// use grainpack::analysis::detect_contacts;
/// use grainpack::prelude::*;
///
/// // Two disks side by side on the floor: each touches the floor and the other.
/// let packing = Packing {
///     particles: vec![
///         Particle { x: 20.0, y: 10.0, r: 10.0, drop_x: 20.0, draw: 0 },
///         Particle { x: 40.0, y: 10.0, r: 10.0, drop_x: 40.0, draw: 1 },
///     ],
///     ..Packing::new("hand", BoxSpec::default())
/// };
/// assert_eq!(detect_contacts(&packing, 0.05)?.len(), 3);
/// # Ok::<(), grainpack::Error>(())
/// ```
pub fn detect_contacts(packing: &Packing, tolerance: Mm) -> Result<Vec<Contact>> {
    Error::check_non_negative_mm(Parameter::Tolerance, tolerance)?;
    let most = max_contact_tolerance(packing);
    if tolerance > most && !packing.particles.is_empty() {
        return Err(Error::invalid(
            Parameter::Tolerance,
            format!(
                "{} mm is more than the largest diameter in the packing ({} mm); surfaces that far apart do not touch",
                num(tolerance),
                num(most)
            ),
        ));
    }
    let disks = packing.disks();
    let limit = MAX_CONTACTS_PER_DISK * disks.len().max(1);
    let mut contacts = Vec::new();
    let search = try_for_each_close_pair(&disks, tolerance, |a, b, gap, d| {
        if contacts.len() >= limit {
            return std::ops::ControlFlow::Break(());
        }
        let (da, db) = (&disks[a], &disks[b]);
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
        std::ops::ControlFlow::Continue(())
    });
    if search.is_break() {
        return Err(Error::invalid(
            Parameter::Tolerance,
            format!(
                "more than {MAX_CONTACTS_PER_DISK} contacts per disk within {} mm: the packing overlaps heavily; use a smaller tolerance or `check` it",
                num(tolerance)
            ),
        ));
    }
    for (a, d) in disks.iter().enumerate() {
        for (b, gap, normal) in boundary_contacts(d, &packing.box_spec) {
            if gap < tolerance {
                contacts.push(Contact { a, b, normal, gap });
            }
        }
    }
    Ok(sorted_by_pair(contacts, disks.len()))
}

/// `contacts` in (a, b) order: grouped by a ([`ByDisk`]), then each disk's few contacts by b.
/// Each (a, b) is found once, so this is the one order; one sort of them all cost a tenth of a
/// 10⁶-disk frictionless forces pass.
fn sorted_by_pair(contacts: Vec<Contact>, disks: usize) -> Vec<Contact> {
    let mut by_a = ByDisk::new(disks, contacts.iter().map(|c| (c.a, *c)));
    for i in 0..disks {
        by_a.of_mut(i).sort_unstable_by_key(|c| c.b);
    }
    by_a.into_items()
}

/// The floor and the two walls as seen from `disk`: each with the gap to it (mm, negative =
/// overlap) and the unit normal from the disk towards it.
pub fn boundary_contacts(disk: &Disk, box_spec: &BoxSpec) -> [(ContactTarget, Mm, [f64; 2]); 3] {
    [
        (ContactTarget::Floor, disk.y - disk.r, [0.0, -1.0]),
        (ContactTarget::Left, disk.x - disk.r, [-1.0, 0.0]),
        (
            ContactTarget::Right,
            box_spec.width - disk.x - disk.r,
            [1.0, 0.0],
        ),
    ]
}
