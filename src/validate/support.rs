//! Static support: could a disk stay where it is, frictionless under gravity, on the disks
//! deposited before it (held fixed, the paper's assumption 1) and the box?
//!
//! Frictionless contacts push along their normals, from the contact towards the disk's centre.
//! The disk is in equilibrium under its weight iff the upward direction lies in the cone of those
//! normals. Measuring each normal's angle α from the upward vertical (positive to the right), that
//! holds iff one normal points straight up, or the closest normal on the left (α < 0) and the
//! closest on the right (α > 0) are at most 180° apart.
//!
//! A disk that fails this test rests against nothing on one side. For envelope packings that is
//! the paper's Fig. 14 artifact: a disk stopped against the imaginary wall that the highest
//! boundary line hangs down from an overhanging disk (the "lid"). This is the quick geometric
//! count; `check --physics` confirms it with rapier.
//!
//! ## References
//! Konishi (1971) §2.2 (stable positions), Fig. 14 (the unrealistic packing).

use serde::Serialize;

use super::for_each_close_pair;
use crate::analysis::boundary_contacts;
use crate::geometry::Disk;
use crate::packing::{BoxSpec, Packing};
use crate::Mm;

/// Normals within this angle of the vertical count as straight up (rad): a disk on the floor, or
/// balanced exactly on a single disk's top.
const VERTICAL_TOLERANCE: f64 = 1e-9;

/// The angles (from the upward vertical, positive to the right, radians) of the support normals
/// of `disk`: every disk of `pile`, the floor and the walls within `tolerance` of touching it.
pub fn support_angles(disk: &Disk, pile: &[Disk], box_spec: &BoxSpec, tolerance: Mm) -> Vec<f64> {
    let mut angles: Vec<f64> = pile
        .iter()
        .filter(|k| disk.gap(k) < tolerance)
        .map(|k| (disk.x - k.x).atan2(disk.y - k.y))
        .collect();
    angles.extend(boundary_angles(disk, box_spec, tolerance));
    angles
}

/// The support angles of the floor and walls within `tolerance` of `disk`: they push against
/// their outward normal (the floor straight up: 0).
fn boundary_angles(disk: &Disk, box_spec: &BoxSpec, tolerance: Mm) -> impl Iterator<Item = f64> {
    boundary_contacts(disk, box_spec)
        .into_iter()
        .filter(move |c| c.1 < tolerance)
        .map(|(_, _, n)| (-n[0]).atan2(-n[1]))
}

/// Whether support normals at `angles` can hold a disk up without friction.
pub fn holds_up(angles: &[f64]) -> bool {
    if angles.iter().any(|a| a.abs() <= VERTICAL_TOLERANCE) {
        return true;
    }
    let left = angles.iter().copied().filter(|&a| a < 0.0).reduce(f64::max);
    let right = angles.iter().copied().filter(|&a| a > 0.0).reduce(f64::min);
    match (left, right) {
        (Some(l), Some(r)) => r - l <= std::f64::consts::PI + VERTICAL_TOLERANCE,
        _ => false,
    }
}

/// A disk its earlier neighbours cannot hold up.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Unsupported {
    /// Index in `particles`.
    pub particle: usize,
    /// How many supports it has within the tolerance (0 = floating; 1 = on a slope).
    pub supports: usize,
}

/// Every disk of `packing` that the disks before it and the box cannot hold up (within contact
/// `tolerance`, mm), in deposition order. The supports come from the shared neighbour search,
/// so the count is linear in the disks (a scan of every earlier disk took 5.4 s at 2·10⁴).
pub fn unsupported_disks(packing: &Packing, tolerance: Mm) -> Vec<Unsupported> {
    let disks = packing.disks();
    // The support angles of each disk from the disks before it, as `support_angles` gives them.
    let mut angles: Vec<Vec<f64>> = vec![Vec::new(); disks.len()];
    for_each_close_pair(&disks, tolerance, |earlier, later, _| {
        let (d, k) = (&disks[later], &disks[earlier]);
        angles[later].push((d.x - k.x).atan2(d.y - k.y));
    });
    disks
        .iter()
        .zip(angles)
        .enumerate()
        .filter_map(|(i, (d, mut angles))| {
            angles.extend(boundary_angles(d, &packing.box_spec, tolerance));
            (!holds_up(&angles)).then_some(Unsupported {
                particle: i,
                supports: angles.len(),
            })
        })
        .collect()
}
