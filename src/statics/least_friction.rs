//! μ*, the least friction at which a pile can stand, by bisection: admissibility only grows with
//! μ (a force set admissible at μ is admissible at every larger μ), so the feasible μ form an
//! interval [μ*, ∞) and halving a bracket finds its end.

use std::time::Instant;

use super::admissible::{solve, Bound, Outcome};
use super::network::Network;
use crate::error::{Error, Result};

/// The longest the whole search may take, s of wall time (about 14 solves).
pub const LEAST_FRICTION_TIME_LIMIT: f64 = 600.0;

/// The resolution of μ*: the bracket [infeasible, feasible] ends narrower than this.
pub const LEAST_FRICTION_RESOLUTION: f64 = 1e-3;

/// The largest μ the search tries: a pile that needs more stands on its friction alone.
pub const MAX_LEAST_FRICTION: f64 = 1024.0;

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
    let bound = |mu: f64| Bound::Coulomb {
        particle: mu,
        wall: wall.unwrap_or(mu),
    };
    if let Outcome::Inadmissible { mechanism } =
        solve(network, Bound::Unlimited, max_iterations)?.decided()?
    {
        return Ok(Search::AnyMu { mechanism });
    }
    if let Outcome::Admissible { normal, tangential } =
        solve(network, bound(0.0), max_iterations)?.decided()?
    {
        return Ok(Search::Found {
            mu: 0.0,
            lower: 0.0,
            normal,
            tangential,
        });
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut best = loop {
        match solve(network, bound(hi), max_iterations)? {
            Outcome::Admissible { normal, tangential } => break (normal, tangential),
            _ if hi >= MAX_LEAST_FRICTION => return Ok(Search::Beyond),
            _ => {
                lo = hi;
                hi *= 2.0;
            }
        }
    };
    while hi - lo > LEAST_FRICTION_RESOLUTION {
        if start.elapsed().as_secs_f64() > LEAST_FRICTION_TIME_LIMIT {
            return Err(Error::Statics(format!(
                "the least-friction search passed its time limit of {LEAST_FRICTION_TIME_LIMIT} s with μ* in [{lo:.4}, {hi:.4}]"
            )));
        }
        let mid = 0.5 * (lo + hi);
        match solve(network, bound(mid), max_iterations)? {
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
