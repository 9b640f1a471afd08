//! μ*, the least friction at which a pile can stand, by bisection: admissibility only grows with
//! μ (a force set admissible at μ is admissible at every larger μ), so the feasible μ form an
//! interval [μ*, ∞) and halving a bracket finds its end.

use super::admissible::{solve, Bound, Outcome};
use super::network::Network;
use crate::error::Result;

/// The resolution of μ*: the bracket [infeasible, feasible] ends narrower than this.
pub const LEAST_FRICTION_RESOLUTION: f64 = 1e-3;

/// The largest μ the search tries: a pile that needs more stands on its friction alone.
pub const MAX_LEAST_FRICTION: f64 = 1024.0;

/// Undecided solves inside the bracket count as inadmissible: the reported μ always comes with
/// a force set checked admissible, and only a problem within about the resolution of μ* is
/// numerically degenerate enough to stop the solver.
///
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
    },
    /// Not admissible even with unlimited friction; the disks of the certificate's mechanism.
    AnyMu { mechanism: Vec<usize> },
    /// Admissible with unlimited friction but not at [`MAX_LEAST_FRICTION`].
    Beyond,
}

/// Searches μ* of `network`, with the floor and walls at `wall` (`None`: the same μ as between
/// disks).
pub(crate) fn least_friction(network: &Network, wall: Option<f64>) -> Result<Search> {
    let bound = |mu: f64| Bound::Coulomb {
        particle: mu,
        wall: wall.unwrap_or(mu),
    };
    if let Outcome::Inadmissible { mechanism } = solve(network, Bound::Unlimited)?.decided()? {
        return Ok(Search::AnyMu { mechanism });
    }
    if let Outcome::Admissible { normal, tangential } = solve(network, bound(0.0))?.decided()? {
        return Ok(Search::Found {
            mu: 0.0,
            lower: 0.0,
            normal,
            tangential,
        });
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut best = loop {
        match solve(network, bound(hi))? {
            Outcome::Admissible { normal, tangential } => break (normal, tangential),
            _ if hi >= MAX_LEAST_FRICTION => return Ok(Search::Beyond),
            _ => {
                lo = hi;
                hi *= 2.0;
            }
        }
    };
    while hi - lo > LEAST_FRICTION_RESOLUTION {
        let mid = 0.5 * (lo + hi);
        match solve(network, bound(mid))? {
            Outcome::Admissible { normal, tangential } => {
                hi = mid;
                best = (normal, tangential);
            }
            _ => lo = mid,
        }
    }
    Ok(Search::Found {
        mu: hi,
        lower: lo,
        normal: best.0,
        tangential: best.1,
    })
}
