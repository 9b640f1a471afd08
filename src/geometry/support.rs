//! The frictionless support test: can contact normals at given angles hold a disk up under its
//! weight? Shared by the support count (validate), the rigid body's crest test (deposition) and
//! the force network (statics).
//!
//! Frictionless contacts push along their normals, from the contact towards the disk's centre.
//! The disk is in equilibrium under its weight iff the upward direction lies in the cone of those
//! normals. Measuring each normal's angle α from the upward vertical (positive to the right), that
//! holds iff one normal points straight up, or the closest normal on the left (α < 0) and the
//! closest on the right (α > 0) are at most 180° apart.

/// Normals within this angle of the vertical count as straight up (rad): a disk on the floor, or
/// balanced exactly on a single disk's top.
const VERTICAL_TOLERANCE: f64 = 1e-9;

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
