//! Static support: could a disk stay where it is, frictionless under gravity, on the disks
//! deposited before it (held fixed, the paper's assumption 1) and the box?
//!
//! The support normals come from the disks before it and the box; the test on their angles is
//! [`holds_up`].
//!
//! A disk that fails this test rests against nothing on one side. For envelope packings that is
//! the paper's Fig. 14 artifact: a disk stopped against the imaginary wall that the highest
//! boundary line hangs down from an overhanging disk (the "lid"). This is the quick geometric
//! count; `check --physics` confirms it with rapier.
//!
//! ## References
//! Konishi (1971) §2.2 (stable positions), Fig. 14 (the unrealistic packing).

use serde::Serialize;

use crate::analysis::boundary_contacts;
use crate::geometry::{for_each_close_pair, holds_up, Disk};
use crate::packing::{BoxSpec, Packing};
use crate::Mm;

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
