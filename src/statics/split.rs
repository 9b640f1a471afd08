//! The frictionless split in deposition order: from the last disk deposited to the first, each
//! disk's weight plus what the disks resting on it push is split onto its own supports (the
//! floor, the walls, earlier disks) along their normals. Each contact between two disks is a
//! support of the later one, so every contact force is settled once, and the whole pass is O(N).
//!
//! With at most two supports spanning the plane the split is the only one (the pile is
//! statically determinate). A disk with more supports than that (lattice ties, a disk wedged
//! between both walls) gets the least-norm non-negative split; it is reported as indeterminate.
//! A disk whose load cannot be carried by pushes gets the least-norm split without the sign
//! condition, whose negative entries are the pulls it needs.

use serde::Serialize;

use super::network::Network;
use crate::geometry::ByDisk;
use crate::packing::ContactTarget;

/// How a disk's load was split onto its supports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SplitKind {
    /// The only split: its supports are not more than the load needs.
    Exact,
    /// More supports than the load needs: the least-norm non-negative split, one of many.
    LeastNorm,
    /// No non-negative split exists: the least-norm split, with a pull.
    Tension,
    /// Its supports push along one line (the floor alone, or one support straight below) and
    /// its load has a part across it: pushes balance the rest, but that part needs a sideways
    /// force no frictionless support gives (friction, not a pull). The least-norm split, with
    /// the remainder unbalanced.
    Sideways,
    /// No support among the floor, the walls and earlier disks.
    Unsupported,
    /// Below a disk the split cannot balance (a pull, a sideways force or no support): its load
    /// holds that disk's unbalanced forces, which pass on down and multiply layer by layer
    /// (10¹⁰⁴ N/m under a 10⁶-disk pile), so the split says nothing of it. Its supports are
    /// reported with no force, and are undefined in turn.
    Undefined,
}

/// The result of [`split`]: a normal force per contact and how each disk was split.
#[derive(Clone, Debug)]
pub(crate) struct Split {
    /// N/m by contact; negative = a pull.
    pub normal: Vec<f64>,
    pub kinds: Vec<SplitKind>,
}

/// Splits every disk's load onto its supports, last deposited first.
pub(crate) fn split(network: &Network) -> Split {
    let n = network.len();
    // Each disk's supports, (contact, unit vector from the disk towards the support), grouped
    // by disk.
    let owner = |c: &crate::packing::Contact| match c.b {
        ContactTarget::Particle(b) => (b, [-c.normal[0], -c.normal[1]]),
        _ => (c.a, c.normal),
    };
    let supports = ByDisk::new(
        n,
        network.contacts.iter().enumerate().map(|(k, c)| {
            let (i, u) = owner(c);
            (i, (k, u))
        }),
    );
    let mut loads: Vec<[f64; 2]> = network.weights.iter().map(|&w| [0.0, -w]).collect();
    let mut normal = vec![0.0; network.contacts.len()];
    let mut kinds = vec![SplitKind::Exact; n];
    // Disks under an unbalanced one: their loads are no force of the pile.
    let mut undefined = vec![false; n];
    let mut us = Vec::new();
    for i in (0..n).rev() {
        let mine = supports.of(i);
        if undefined[i] {
            kinds[i] = SplitKind::Undefined;
            for &(k, _) in mine {
                if let ContactTarget::Particle(_) = network.contacts[k].b {
                    undefined[network.contacts[k].a] = true;
                }
            }
            continue;
        }
        us.clear();
        us.extend(mine.iter().map(|s| s.1));
        let (forces, kind) = split_load(&us, loads[i]);
        kinds[i] = kind;
        let unbalanced = matches!(
            kind,
            SplitKind::Tension | SplitKind::Sideways | SplitKind::Unsupported
        );
        for (&(k, _), f) in mine.iter().zip(forces) {
            normal[k] = f;
            let c = &network.contacts[k];
            if let ContactTarget::Particle(b) = c.b {
                debug_assert_eq!(b, i);
                // The support a is pushed away from i: along −normal (normal points a → i).
                loads[c.a][0] -= f * c.normal[0];
                loads[c.a][1] -= f * c.normal[1];
                undefined[c.a] |= unbalanced;
            }
        }
    }
    Split { normal, kinds }
}

/// Relative tolerance of the sign and balance tests (in units of the load).
const EPS: f64 = 1e-9;

/// Non-negative n with Σ n_k u_k = f and the least |n|, when one exists; else the least-norm
/// n without the sign condition, marked [`SplitKind::Tension`].
///
/// By the KKT conditions the least-norm non-negative split is n_k = max(0, u_k · λ) for some λ:
/// the active supports are those within 90° of λ. So only the at most 2k arcs of directions
/// between the lines perpendicular to the u_k need trying, each a 2 × 2 least-norm solve.
pub(crate) fn split_load(us: &[[f64; 2]], f: [f64; 2]) -> (Vec<f64>, SplitKind) {
    let k = us.len();
    if k == 0 {
        return (Vec::new(), SplitKind::Unsupported);
    }
    let scale = f[0].hypot(f[1]);
    if scale == 0.0 {
        return (vec![0.0; k], SplitKind::Exact);
    }
    let eps = EPS * scale;
    let all: Vec<bool> = vec![true; k];
    let determinate = rank(us, &all) >= k;
    if determinate {
        // At most two independent supports: the one split there is, pushes or not (the arcs
        // below would find the same).
        let lambda = least_norm_multiplier(us, &all, f);
        let n: Vec<f64> = us
            .iter()
            .map(|u| u[0] * lambda[0] + u[1] * lambda[1])
            .collect();
        if n.iter().all(|&x| x >= -eps) && residual(us, &n, f) <= eps {
            return (
                n.into_iter().map(|x| x.max(0.0)).collect(),
                SplitKind::Exact,
            );
        }
        let kind = unbalanced_kind(&n, eps);
        return (n, kind);
    }
    let mut breaks: Vec<f64> = us
        .iter()
        .flat_map(|u| {
            let phi = u[1].atan2(u[0]);
            [
                phi + std::f64::consts::FRAC_PI_2,
                phi - std::f64::consts::FRAC_PI_2,
            ]
        })
        .map(|a| a.rem_euclid(std::f64::consts::TAU))
        .collect();
    breaks.sort_by(f64::total_cmp);
    let mut active = vec![false; k];
    for (j, &lo) in breaks.iter().enumerate() {
        let hi = breaks
            .get(j + 1)
            .copied()
            .unwrap_or(breaks[0] + std::f64::consts::TAU);
        let mid = 0.5 * (lo + hi);
        let d = [mid.cos(), mid.sin()];
        for (a, u) in active.iter_mut().zip(us) {
            *a = u[0] * d[0] + u[1] * d[1] > 0.0;
        }
        let lambda = least_norm_multiplier(us, &active, f);
        let dot = |u: &[f64; 2]| u[0] * lambda[0] + u[1] * lambda[1];
        let n: Vec<f64> = us
            .iter()
            .zip(&active)
            .map(|(u, &a)| if a { dot(u) } else { 0.0 })
            .collect();
        let signs = us
            .iter()
            .zip(&active)
            .all(|(u, &a)| if a { dot(u) >= -eps } else { dot(u) <= eps });
        if signs && residual(us, &n, f) <= eps {
            let n = n.into_iter().map(|x| x.max(0.0)).collect();
            let kind = if determinate {
                SplitKind::Exact
            } else {
                SplitKind::LeastNorm
            };
            return (n, kind);
        }
    }
    let lambda = least_norm_multiplier(us, &all, f);
    let n: Vec<f64> = us
        .iter()
        .map(|u| u[0] * lambda[0] + u[1] * lambda[1])
        .collect();
    let kind = unbalanced_kind(&n, eps);
    (n, kind)
}

/// What a least-norm split `n` that does not balance its load lacks: a pull where one of its
/// forces is negative, else a force across its supports' line ([`SplitKind::Sideways`]).
fn unbalanced_kind(n: &[f64], eps: f64) -> SplitKind {
    if n.iter().any(|&x| x < -eps) {
        SplitKind::Tension
    } else {
        SplitKind::Sideways
    }
}

/// λ = M⁺ f with M = Σ_{active} u uᵀ (pseudo-inverse: a rank-1 M gets its one direction).
fn least_norm_multiplier(us: &[[f64; 2]], active: &[bool], f: [f64; 2]) -> [f64; 2] {
    let m = gram(us, active);
    let (trace, det) = (m[0] + m[2], m[0] * m[2] - m[1] * m[1]);
    if trace <= 0.0 {
        return [0.0, 0.0];
    }
    if det > 1e-12 * trace * trace {
        return [
            (m[2] * f[0] - m[1] * f[1]) / det,
            (m[0] * f[1] - m[1] * f[0]) / det,
        ];
    }
    // Rank 1: M ≈ trace · v vᵀ with v the direction of M's larger column.
    let (cx, cy) = if m[0] >= m[2] {
        (m[0], m[1])
    } else {
        (m[1], m[2])
    };
    let len = cx.hypot(cy);
    let v = [cx / len, cy / len];
    let p = (v[0] * f[0] + v[1] * f[1]) / trace;
    [p * v[0], p * v[1]]
}

/// Σ_{active} u uᵀ as [xx, xy, yy].
fn gram(us: &[[f64; 2]], active: &[bool]) -> [f64; 3] {
    us.iter()
        .zip(active)
        .filter(|(_, &a)| a)
        .fold([0.0; 3], |m, (u, _)| {
            [m[0] + u[0] * u[0], m[1] + u[0] * u[1], m[2] + u[1] * u[1]]
        })
}

/// The rank (0, 1 or 2) of the active u's.
fn rank(us: &[[f64; 2]], active: &[bool]) -> usize {
    let m = gram(us, active);
    let (trace, det) = (m[0] + m[2], m[0] * m[2] - m[1] * m[1]);
    if trace <= 0.0 {
        0
    } else if det > 1e-12 * trace * trace {
        2
    } else {
        1
    }
}

/// |Σ n_k u_k − f|.
fn residual(us: &[[f64; 2]], n: &[f64], f: [f64; 2]) -> f64 {
    let (x, y) = us.iter().zip(n).fold((-f[0], -f[1]), |(x, y), (u, &n)| {
        (x + n * u[0], y + n * u[1])
    });
    x.hypot(y)
}
