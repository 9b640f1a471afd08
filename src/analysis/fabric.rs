//! Contact fabric: contact-plane angles, their 15° histogram, and the fabric tensor.
//!
//! ## References
//! Konishi (1971) §5, Figs. 17–19: the frequency of the **contact angle**, the inclination to the
//! x axis of the contact plane (the tangent plane between two particles, perpendicular to the line
//! of centres), in 15° bins centred on 0°, ±15°, … (−7.5°…7.5° counts as 0°), drawn as a rose.
//! A disk resting straight on top of another has a 0° contact plane; two disks side by side a 90°
//! one. Only particle–particle contacts count, as in the paper.
//!
//! The fabric tensor is Satake's (1978): F = (1/N) Σ n ⊗ n over the N contact normals n, with
//! eigenvalues l1 ≥ l2 (l1 + l2 = 1 for unit normals) and anisotropy a = 2 (l1 − l2) / (l1 + l2),
//! the a of the second-order Fourier fit E(θ) = (1 + a cos 2(θ − θ_a)) / 2π of the normal density.
//!
//! ## Bin convention
//! Angles are folded into (−90°, 90°] (a plane at θ is the plane at θ ± 180°). Bin c holds
//! (c − 7.5°, c + 7.5°]: upper edges belong to the bin below them, the same side as the fold's
//! closed end, so 7.5° is in the 0° bin, 90° in the 90° bin, and −82.5° (≡ 97.5°, the upper edge
//! of the 90° bin) in the 90° bin, which spans (82.5°, 90°] ∪ (−90°, −82.5°].

use nalgebra::{Matrix2, SymmetricEigen};
use serde::Serialize;

use crate::packing::{Contact, ContactTarget};

/// Width of a histogram bin, degrees (the paper's).
pub const BIN_WIDTH_DEG: f64 = 15.0;

/// Number of bins over 180°.
pub const BIN_COUNT: usize = 12;

/// Folds an axial angle (a direction without sense) into (−90°, 90°]: the paper's range for the
/// contact plane, where 0° is a flat plane (a disk straight on top of another).
pub fn fold_axial_deg(angle_deg: f64) -> f64 {
    let folded = (angle_deg + 90.0).rem_euclid(180.0) - 90.0;
    // rem_euclid maps the open end −90 to −90; the convention keeps 90 instead.
    if folded <= -90.0 {
        folded + 180.0
    } else {
        folded
    }
}

/// Folds an axial direction of contact **normals** into [0°, 180°), where 90° is vertical, so
/// that the near-vertical principal directions of a deposited packing read as neighbours (84°
/// and 96°, not 84° and −84°). A normal's range is the contact plane's (−90°, 90°] turned by 90°,
/// less its one boundary point; the CLI and the report both use it.
pub fn fold_normal_deg(angle_deg: f64) -> f64 {
    let d = angle_deg.rem_euclid(180.0);
    // rem_euclid of a value just below a multiple of 180 may round up to 180 itself.
    if d >= 180.0 {
        0.0
    } else {
        d
    }
}

/// The inclination to the x axis of the contact plane whose unit normal (line of centres) is
/// `normal`, degrees in (−90°, 90°]: the normal's direction turned by 90°.
pub fn contact_plane_angle_deg(normal: [f64; 2]) -> f64 {
    fold_axial_deg(normal[1].atan2(normal[0]).to_degrees() - 90.0)
}

/// The centre of the bin an angle (any value; folded first) falls in: −75, −60, …, 75, 90.
pub fn bin_center_deg(angle_deg: f64) -> f64 {
    let folded = fold_axial_deg(angle_deg);
    // Bin k holds (15k − 7.5, 15k + 7.5]; k = −6 is the 90° bin seen from below.
    let k = ((folded - 0.5 * BIN_WIDTH_DEG) / BIN_WIDTH_DEG).ceil() as i64;
    let k = if k <= -6 { k + 12 } else { k };
    k as f64 * BIN_WIDTH_DEG
}

/// One bin of the contact-angle histogram.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AngleBin {
    /// −75, −60, …, 75, 90.
    pub center_deg: f64,
    /// Contacts whose contact-plane angle falls in this bin.
    pub count: usize,
}

/// The contact-plane angle histogram: 12 bins of 15°, centres −75° … 90° in ascending order.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct AngleHistogram {
    /// The 12 bins, centres −75° … 90° ascending.
    pub bins: Vec<AngleBin>,
}

impl AngleHistogram {
    /// All 12 bins, empty.
    pub fn empty() -> Self {
        let bins = (0..BIN_COUNT)
            .map(|i| AngleBin {
                center_deg: (i as f64 - 5.0) * BIN_WIDTH_DEG,
                count: 0,
            })
            .collect();
        AngleHistogram { bins }
    }

    /// The histogram of contact-plane angles (degrees, any range; folded first).
    pub fn from_angles(angles_deg: impl IntoIterator<Item = f64>) -> Self {
        let mut histogram = AngleHistogram::empty();
        for angle in angles_deg {
            let k = (bin_center_deg(angle) / BIN_WIDTH_DEG).round() as i64;
            histogram.bins[(k + 5) as usize].count += 1;
        }
        histogram
    }

    /// Sum of the counts.
    pub fn total(&self) -> usize {
        self.bins.iter().map(|b| b.count).sum()
    }

    /// The count of the bin centred on `center_deg` (after folding), 0 if it is not a centre.
    pub fn count_at(&self, center_deg: f64) -> usize {
        let c = fold_axial_deg(center_deg);
        self.bins
            .iter()
            .find(|b| (b.center_deg - c).abs() < 1e-9)
            .map_or(0, |b| b.count)
    }
}

/// Satake's fabric tensor of the contact normals, reduced to what it says.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Fabric {
    /// l1 ≥ l2; both 0 when there are no contacts.
    pub eigenvalues: [f64; 2],
    /// a = 2 (l1 − l2) / (l1 + l2); 0 when there are no contacts.
    pub anisotropy: f64,
    /// Inclination to the x axis of the major principal axis, degrees in [0°, 180°)
    /// ([`fold_normal_deg`]). It is a
    /// direction of contact **normals** (90° = mostly vertical normals, i.e. mostly 0° contact
    /// planes). `None` (JSON null) when the tensor is isotropic (a < [`ISOTROPY_TOLERANCE`]) or
    /// there are no contacts, since then no direction is principal.
    pub principal_direction_deg: Option<f64>,
}

/// Below this anisotropy the fabric has no principal direction.
pub const ISOTROPY_TOLERANCE: f64 = 1e-9;

impl Fabric {
    /// The fabric of unit normals (each is a contact; the sign of a normal does not matter).
    ///
    /// ```
    /// use grainpack::analysis::Fabric;
    ///
    /// // Only vertical normals (flat contact planes): a = 2, principal direction 90°.
    /// let fabric = Fabric::from_normals([[0.0, 1.0], [0.0, -1.0]]);
    /// assert!((fabric.anisotropy - 2.0).abs() < 1e-12);
    /// assert!((fabric.principal_direction_deg.unwrap() - 90.0).abs() < 1e-9);
    /// // As many horizontal ones: isotropic, no principal direction.
    /// let fabric = Fabric::from_normals([[0.0, 1.0], [1.0, 0.0]]);
    /// assert_eq!(fabric.principal_direction_deg, None);
    /// ```
    pub fn from_normals(normals: impl IntoIterator<Item = [f64; 2]>) -> Self {
        let mut sum = Matrix2::zeros();
        let mut n = 0usize;
        for [nx, ny] in normals {
            sum += Matrix2::new(nx * nx, nx * ny, nx * ny, ny * ny);
            n += 1;
        }
        if n == 0 {
            return Fabric {
                eigenvalues: [0.0, 0.0],
                anisotropy: 0.0,
                principal_direction_deg: None,
            };
        }
        let tensor = sum / n as f64;
        let eigen = SymmetricEigen::new(tensor);
        let major = if eigen.eigenvalues[0] >= eigen.eigenvalues[1] {
            0
        } else {
            1
        };
        let (l1, l2) = (eigen.eigenvalues[major], eigen.eigenvalues[1 - major]);
        let anisotropy = 2.0 * (l1 - l2) / (l1 + l2);
        let v = eigen.eigenvectors.column(major);
        Fabric {
            eigenvalues: [l1, l2],
            anisotropy,
            principal_direction_deg: (anisotropy >= ISOTROPY_TOLERANCE)
                .then(|| fold_normal_deg(v[1].atan2(v[0]).to_degrees())),
        }
    }
}

/// The normals of the particle–particle contacts among `contacts` (wall and floor contacts are
/// left out, as in the paper's Figs. 17–19).
pub fn particle_normals(contacts: &[Contact]) -> impl Iterator<Item = [f64; 2]> + '_ {
    contacts
        .iter()
        .filter(|c| matches!(c.b, ContactTarget::Particle(_)))
        .map(|c| c.normal)
}
