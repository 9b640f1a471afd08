//! μ*, the least friction at which a pile can stand. Admissibility only grows with μ (a force
//! set admissible at μ is admissible at every larger μ), so the feasible μ form an interval
//! [μ*, ∞), and a bracket [inadmissible, admissible] around its end is narrowed to the
//! resolution.
//!
//! Every solve gives more than its verdict: an admissible force set is admissible down to the
//! largest ratio |t| / n it uses, which tightens the upper end at no cost (the unlimited-friction
//! solve, needed anyway to rule out a mechanism, gives the first); an infeasibility certificate
//! proves inadmissibility up to its reach ([`Certificate::reach`]), which moves the next probe
//! past what is already proven. The bracket's lower end is always a μ a solve found
//! inadmissible, and its upper end comes with a force set checked admissible.

use std::time::Instant;

use serde::Serialize;

use super::admissible::{solve, worst_violation, Bound, Outcome, RESIDUAL_TOLERANCE};
use super::network::Network;
use crate::error::{Result, StaticsLimit};
use crate::packing::ContactTarget;

/// The longest the whole search may take, s of wall time (about ten solves).
pub const LEAST_FRICTION_TIME_LIMIT: f64 = 600.0;

/// The resolution of μ*: the bracket [infeasible, feasible] ends narrower than this.
pub const LEAST_FRICTION_RESOLUTION: f64 = 1e-3;

/// The largest μ the search tries: a pile that needs more stands on its friction alone.
pub const MAX_LEAST_FRICTION: f64 = 1024.0;

/// One solve of the search, in the order they ran.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Probe {
    /// μ between disks; `None`: unlimited friction.
    pub mu: Option<f64>,
    /// "admissible", "inadmissible" or "undecided".
    pub outcome: &'static str,
    /// Interior-point iterations.
    pub iterations: u32,
    /// What the solve proved beyond its own μ: the friction its force set uses (admissible), or
    /// the reach of its infeasibility certificate (inadmissible); `None` when neither held.
    pub bound: Option<f64>,
}

/// What the search found.
#[derive(Clone, Debug)]
pub(crate) enum Search {
    /// Admissible at `mu` (with these forces, N/m by contact), not at `lower`
    /// (`lower == mu == 0` when it stands without friction).
    Found {
        mu: f64,
        lower: f64,
        normal: Vec<f64>,
        tangential: Vec<f64>,
        probes: Vec<Probe>,
    },
    /// Not admissible even with unlimited friction; the disks of the certificate's mechanism.
    AnyMu { mechanism: Vec<usize> },
    /// Admissible with unlimited friction but not at [`MAX_LEAST_FRICTION`].
    Beyond,
}

/// The least μ (between disks; the walls at `wall`, or at μ too when `None`) at which `normal`
/// and `tangential` are admissible: the largest |t| / n they use (between disks only, when the
/// walls keep their own μ), when they balance the pile within the residual tolerance. Exactly
/// the ratio, not less the tolerance, so that it never falls below the μ* of a set on the
/// cones' very edge; contacts whose tangential force is within half the tolerance of zero
/// need none.
fn used_friction(
    network: &Network,
    wall: Option<f64>,
    normal: &[f64],
    tangential: &[f64],
) -> Option<f64> {
    let slack = 0.5 * RESIDUAL_TOLERANCE * network.mean_weight();
    let mut used: f64 = 0.0;
    for (k, c) in network.contacts.iter().enumerate() {
        let (n, t) = (normal[k], tangential[k].abs());
        let own_mu = wall.is_some() && !matches!(c.b, ContactTarget::Particle(_));
        if !own_mu && t > slack {
            used = used.max(if n > 0.0 { t / n } else { f64::INFINITY });
        }
    }
    let bound = Bound::Coulomb {
        particle: used,
        wall: wall.unwrap_or(used),
    };
    (used.is_finite()
        && worst_violation(network, bound, normal, tangential)
            <= RESIDUAL_TOLERANCE * network.mean_weight())
    .then_some(used)
}

/// Searches μ* of `network`, with the floor and walls at `wall` (`None`: the same μ as between
/// disks), each solve in at most `max_iterations` solver iterations.
///
/// Undecided solves inside the bracket count as inadmissible: the reported μ always comes with
/// a force set checked admissible, and only a problem within about the resolution of μ* is
/// numerically degenerate enough to stop the solver.
pub(crate) fn least_friction(
    network: &Network,
    wall: Option<f64>,
    max_iterations: u32,
) -> Result<Search> {
    let start = Instant::now();
    let mut probes = Vec::new();
    // One solve, recorded with what it proved beyond its μ.
    let mut probe = |mu: Option<f64>| -> Result<(Outcome, Option<f64>)> {
        let bound = mu.map_or(Bound::Unlimited, |mu| Bound::Coulomb {
            particle: mu,
            wall: wall.unwrap_or(mu),
        });
        let (outcome, iterations) = solve(network, bound, max_iterations)?;
        let (name, proved) = match &outcome {
            Outcome::Admissible { normal, tangential } => (
                "admissible",
                used_friction(network, wall, normal, tangential),
            ),
            Outcome::Inadmissible { certificate, .. } => (
                "inadmissible",
                certificate
                    .as_ref()
                    .filter(|_| mu.is_some())
                    .map(|c| c.reach(network, wall))
                    .filter(|&reach| reach > 0.0),
            ),
            Outcome::Undecided(_) => ("undecided", None),
        };
        probes.push(Probe {
            mu,
            outcome: name,
            iterations,
            bound: proved,
        });
        Ok((outcome, proved))
    };
    let (unlimited, used) = probe(None)?;
    let mut best = match unlimited.decided()? {
        Outcome::Inadmissible { mechanism, .. } => return Ok(Search::AnyMu { mechanism }),
        Outcome::Admissible { normal, tangential } => (normal, tangential),
        Outcome::Undecided(_) => unreachable!("decided() turns undecided into an error"),
    };
    let (frictionless, reach) = probe(Some(0.0))?;
    // The largest μ a certificate proves inadmissible: only ever a hint for the next probe.
    let mut hint = reach.unwrap_or(0.0);
    match frictionless.decided()? {
        Outcome::Admissible { normal, tangential } => {
            return Ok(Search::Found {
                mu: 0.0,
                lower: 0.0,
                normal,
                tangential,
                probes,
            })
        }
        Outcome::Inadmissible { .. } => {}
        Outcome::Undecided(_) => unreachable!("decided() turns undecided into an error"),
    }
    let (mut lo, mut hi) = match used {
        Some(used) if used > 0.0 && used <= MAX_LEAST_FRICTION => (0.0, used),
        _ => (0.0, f64::INFINITY),
    };
    while hi - lo > LEAST_FRICTION_RESOLUTION {
        if start.elapsed().as_secs_f64() > LEAST_FRICTION_TIME_LIMIT {
            return Err(StaticsLimit::SearchTime {
                seconds: LEAST_FRICTION_TIME_LIMIT,
                lower: lo,
                upper: hi,
            }
            .into());
        }
        if hint >= hi {
            // A certificate the solves contradict is dropped.
            hint = lo;
        }
        let floor = lo.max(hint);
        // Without a first admissible set, double; then bisect what is not yet proven, and
        // once a certificate leaves less than the resolution, close the bracket with one solve
        // just inside it.
        let mu = if hi.is_infinite() {
            (2.0 * floor).clamp(1.0, MAX_LEAST_FRICTION)
        } else if hi - floor > LEAST_FRICTION_RESOLUTION {
            0.5 * (floor + hi)
        } else {
            hi - 0.99 * LEAST_FRICTION_RESOLUTION
        };
        match probe(Some(mu))? {
            (Outcome::Admissible { normal, tangential }, used) => {
                hi = used.filter(|&u| u > lo).unwrap_or(mu).min(mu);
                best = (normal, tangential);
            }
            _ if mu >= MAX_LEAST_FRICTION => return Ok(Search::Beyond),
            (_, reach) => {
                lo = mu;
                hint = hint.max(reach.unwrap_or(0.0));
            }
        }
    }
    Ok(Search::Found {
        mu: hi,
        lower: lo,
        normal: best.0,
        tangential: best.1,
        probes,
    })
}
