//! The contact network a statics problem is posed on: the contacts `grainpack contacts` detects,
//! each disk's weight, and the screening that turns hopeless inputs into verdicts before any
//! solver runs.

use crate::analysis::detect_contacts;
use crate::error::{num, Error, Result};
use crate::geometry::holds_up;
use crate::geometry::ByDisk;
use crate::packing::{Contact, ContactTarget, Packing};
use crate::parameter::Parameter;
use crate::Mm;

/// The least weight of a disk, N/m: the split's tolerance is 10⁻⁹ of a load, the friction
/// solver's 10⁻⁸ of the mean weight, and both must stay normal floats (weights that underflowed
/// turned standing piles into "cannot stand", and one needing a pull into "stands").
pub const MIN_WEIGHT: f64 = 1e-290;

/// The contacts and weights of a packing under self-weight.
#[derive(Clone, Debug)]
pub(crate) struct Network {
    /// Sorted by (a, b), as [`detect_contacts`] returns them.
    pub contacts: Vec<Contact>,
    /// Weight per metre of thickness, N/m, by particle.
    pub weights: Vec<f64>,
}

impl Network {
    /// The contacts of `packing` within `tolerance` (mm) and the disks' weights at `density`
    /// (kg/m³) and `gravity` (m/s²).
    pub fn new(packing: &Packing, tolerance: Mm, density: f64, gravity: f64) -> Result<Self> {
        let weight =
            |r: Mm, density: f64| density * gravity * std::f64::consts::PI * (r * 1e-3).powi(2);
        let weights: Vec<f64> = packing
            .particles
            .iter()
            .map(|p| weight(p.r, density))
            .collect();
        if let Some((i, &w)) = weights
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .filter(|(_, &w)| w < MIN_WEIGHT || w.is_nan())
        {
            let (p, label) = (&packing.particles[i], packing.label(i));
            // The problem is scale-free: the same pile at any density stands or not alike.
            return Err(if weight(p.r, super::QUARTZ_DENSITY) >= MIN_WEIGHT {
                Error::invalid(
                    Parameter::Density,
                    format!(
                        "{} kg/m³ makes {label} weigh {} N/m, below the {} N/m the solvers' tolerances need to stay normal numbers; the verdict does not depend on the density, so any ordinary one gives it",
                        num(density),
                        num(w),
                        num(MIN_WEIGHT)
                    ),
                )
            } else {
                Error::invalid(
                    Parameter::Packing,
                    format!(
                        "{label} of radius {} mm weighs {} N/m, below the {} N/m the solvers' tolerances need to stay normal numbers; the verdict does not depend on the scale, so the packing scaled up gives it",
                        num(p.r),
                        num(w),
                        num(MIN_WEIGHT)
                    ),
                )
            });
        }
        let contacts = detect_contacts(packing, tolerance)?;
        Ok(Network { contacts, weights })
    }

    pub fn len(&self) -> usize {
        self.weights.len()
    }

    /// How many contacts each disk takes part in (as `a` or as particle `b`), and the last of
    /// them: counts, not a list per disk (a Vec per disk cost a tenth of a 10⁶-disk pass).
    fn contact_counts(&self) -> (Vec<usize>, Vec<usize>) {
        let (mut count, mut last) = (vec![0; self.len()], vec![usize::MAX; self.len()]);
        for (k, c) in self.contacts.iter().enumerate() {
            count[c.a] += 1;
            last[c.a] = k;
            if let ContactTarget::Particle(b) = c.b {
                count[b] += 1;
                last[b] = k;
            }
        }
        (count, last)
    }

    /// The disks their earlier supports (earlier disks, floor, walls) cannot hold up without
    /// friction although they touch one: those resting on one side only (the envelope's lid;
    /// a disk touching no earlier one is not a lid but unsupported). The test of
    /// [`crate::validate::unsupported_disks`], on this network's contacts (O(N), not O(N²)).
    pub fn lids(&self) -> Vec<usize> {
        // The push each support gives its later disk (a unit vector; its angle from the upward
        // vertical is atan2(x, y)), grouped by that disk.
        let owned = |c: &Contact| match c.b {
            ContactTarget::Particle(b) => (b, c.normal),
            _ => (c.a, [-c.normal[0], -c.normal[1]]),
        };
        let pushes = ByDisk::new(self.len(), self.contacts.iter().map(owned));
        (0..self.len())
            .filter(|&i| {
                let mine = pushes.of(i);
                !mine.is_empty() && !clearly_held(mine) && {
                    let angles: Vec<f64> = mine.iter().map(|u| u[0].atan2(u[1])).collect();
                    !holds_up(&angles)
                }
            })
            .collect()
    }

    /// The mean weight, N/m: the force scale the solver works in.
    pub fn mean_weight(&self) -> f64 {
        self.weights.iter().sum::<f64>() / self.len().max(1) as f64
    }
}

/// Whether pushes (unit vectors) hold a disk up without friction by a clear margin: one from
/// the left and one from the right less than π − 10⁻⁶ apart through the upward vertical
/// (sin of the angle from the left one to the right one above 10⁻⁶). Implies [`holds_up`] of
/// their angles, which only the rest need: atan2 on every contact was a tenth of a 10⁶-disk
/// frictionless pass.
fn clearly_held(pushes: &[[f64; 2]]) -> bool {
    pushes.iter().filter(|l| l[0] < 0.0).any(|l| {
        pushes
            .iter()
            .filter(|r| r[0] > 0.0)
            .any(|r| r[0] * l[1] - r[1] * l[0] > 1e-6)
    })
}

/// Why a packing cannot stand whatever the friction, found without a solver.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Hopeless {
    /// Disks that touch nothing: no force can hold them.
    NoSupport(Vec<usize>),
    /// Disks with a single contact that is not straight below the centre: one contact force must
    /// pass through the centre (torque) and be vertical (weight), so no friction helps.
    OneSidedSingle(Vec<usize>),
    /// The deepest overlap beyond the contact tolerance, of two disks or of a disk and the floor
    /// or a wall (a, b, depth mm): forces are defined for bodies that touch, not for
    /// interpenetrating ones.
    Overlap(usize, ContactTarget, Mm),
}

impl Hopeless {
    /// The one-line verdict, naming the disks by particle and draw.
    pub fn verdict(&self, packing: &Packing, tolerance: Mm) -> String {
        let list = |disks: &[usize]| super::labels(packing, disks);
        match self {
            Hopeless::NoSupport(d) => format!(
                "infeasible at any μ: {} {} no support",
                list(d),
                if d.len() == 1 { "has" } else { "have" }
            ),
            Hopeless::OneSidedSingle(d) => format!(
                "infeasible at any μ: {} {} on a single contact that is not below the centre",
                list(d),
                if d.len() == 1 { "rests" } else { "rest" }
            ),
            Hopeless::Overlap(a, b, depth) => format!(
                "not a packing of touching disks: {} and {} overlap by {} mm, more than the contact tolerance {} mm",
                packing.label(*a),
                match *b {
                    ContactTarget::Particle(b) => packing.label(b),
                    ContactTarget::Floor => "the floor".into(),
                    ContactTarget::Left => "the left wall".into(),
                    ContactTarget::Right => "the right wall".into(),
                },
                num(*depth),
                num(tolerance)
            ),
        }
    }
}

/// Unit vectors closer than this to straight down count as straight down.
const VERTICAL: f64 = 1e-9;

/// The first reason in `network` why no force set can exist at any friction, if there is one:
/// an overlap deeper than `tolerance` (with a disk, the floor or a wall: a disk sunk into the
/// floor "stood" on its forces), a disk touching nothing, a disk on a single off-centre
/// contact.
pub(crate) fn hopeless(network: &Network, tolerance: Mm) -> Option<Hopeless> {
    let deepest = network
        .contacts
        .iter()
        .filter(|c| -c.gap > tolerance)
        .map(|c| (c.a, c.b, -c.gap))
        .max_by(|x, y| x.2.total_cmp(&y.2));
    if let Some((a, b, depth)) = deepest {
        return Some(Hopeless::Overlap(a, b, depth));
    }
    let (count, last) = network.contact_counts();
    let none: Vec<usize> = (0..network.len()).filter(|&i| count[i] == 0).collect();
    if !none.is_empty() {
        return Some(Hopeless::NoSupport(none));
    }
    let single: Vec<usize> = (0..network.len())
        .filter(|&i| {
            count[i] == 1 && {
                let c = &network.contacts[last[i]];
                // The direction from disk i towards its one contact.
                let down = if c.a == i {
                    c.normal
                } else {
                    [-c.normal[0], -c.normal[1]]
                };
                down[0].abs() > VERTICAL || down[1] > 0.0
            }
        })
        .collect();
    (!single.is_empty()).then_some(Hopeless::OneSidedSingle(single))
}
