//! μ*, the least friction at which a pile can stand: admissibility only grows with μ (a force
//! set admissible at μ is admissible at every larger μ), so the feasible μ form an interval
//! [μ*, ∞), whose end a safeguarded Newton search on the cone excess θ(μ) brackets.

use std::time::Instant;

use super::admissible::{excess, solve, Bound, Outcome};
use super::network::Network;
use crate::error::{Error, Result};

/// The longest the whole search may take, s of wall time (it takes 5 to 15 solves).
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

/// θ (mean weights) at or below which a μ looks admissible and the least-squares solve decides:
/// ten times [`super::RESIDUAL_TOLERANCE`], so that a μ kept as the lower end is one no force set
/// comes near.
const THETA_EDGE: f64 = 1e-5;

/// The most Newton steps before the search only halves its bracket: a safeguard where θ(μ) is
/// not convex and its steps fall short.
const MAX_NEWTON_STEPS: usize = 16;

/// Searches μ* of `network`, with the floor and walls at `wall` (`None`: the same μ as between
/// disks), each solve in at most `max_iterations` solver iterations.
///
/// Each μ tried is first a θ problem ([`excess`]): θ(μ) > 0 keeps it as the lower end and gives
/// the Newton step towards θ = 0 (θ falls as μ grows), which takes the search to μ* in a few
/// solves instead of a bisection's ten or more; a μ that looks admissible is decided by the
/// least-squares solve, whose forces are the ones reported. Where a step does not land inside
/// the bracket, the bracket is halved (or doubled, before any μ stood).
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
    let resolution = LEAST_FRICTION_RESOLUTION;
    // Inadmissible at lo; admissible at hi with `best` (infinite: none found yet).
    let (mut lo, mut hi) = (0.0, f64::INFINITY);
    let mut best = (Vec::new(), Vec::new());
    let (mut mu, mut newton_steps, mut any_checked) = (0.0, 0, false);
    loop {
        if start.elapsed().as_secs_f64() > LEAST_FRICTION_TIME_LIMIT {
            return Err(Error::Statics(format!(
                "the least-friction search passed its time limit of {LEAST_FRICTION_TIME_LIMIT} s with μ* in [{lo:.4}, {hi:.4}]"
            )));
        }
        // A μ the resolution above lo goes straight to the least-squares solve: admissible, it
        // closes the bracket with the forces reported.
        let excess = if (mu - lo - resolution).abs() < 1e-12 {
            None
        } else {
            excess(network, mu, wall, max_iterations)?
        };
        let mut step = None;
        let mut edge = false;
        let least_squares = match excess {
            Some(e) if e.theta > THETA_EDGE => {
                lo = mu;
                step = (e.slope > 0.0).then(|| e.theta / e.slope);
                false
            }
            // θ ≈ 0 above μ = 0: μ* is about here, but a force set on the very edge (a contact
            // with n ≈ 0 or on its cone) is neither reported nor taken as the lower end: the
            // search steps back below it and then closes the bracket above.
            Some(e) if mu > 0.0 && e.theta >= -THETA_EDGE => {
                edge = true;
                false
            }
            // It looks admissible (at μ = 0, θ = 0 is admissible), or θ was undecided.
            _ => true,
        };
        if least_squares {
            let outcome = solve(network, bound(mu), max_iterations)?;
            // Frictionless, an undecided solve is an error: no μ* can be bracketed from it.
            let outcome = if mu == 0.0 {
                outcome.decided()?
            } else {
                outcome
            };
            match outcome {
                Outcome::Admissible { normal, tangential } => {
                    hi = mu;
                    best = (normal, tangential);
                }
                // On the edge, or undecided there: counts as inadmissible.
                _ => lo = mu,
            }
        }
        if hi == 0.0 {
            return Ok(Search::Found {
                mu: 0.0,
                lower: 0.0,
                normal: best.0,
                tangential: best.1,
            });
        }
        if hi - lo <= resolution {
            break;
        }
        if hi.is_infinite() && lo >= 2.0 && !any_checked {
            // Not standing at μ = 2: does it stand at all?
            any_checked = true;
            if let Outcome::Inadmissible { mechanism } =
                solve(network, Bound::Unlimited, max_iterations)?.decided()?
            {
                return Ok(Search::AnyMu { mechanism });
            }
        }
        if hi.is_infinite() && lo >= MAX_LEAST_FRICTION {
            return Ok(Search::Beyond);
        }
        let halve = if hi.is_finite() {
            0.5 * (lo + hi)
        } else {
            (2.0 * lo).clamp(1.0, MAX_LEAST_FRICTION)
        };
        let top = lo + resolution < hi;
        mu = match step {
            _ if edge && mu - 0.5 * resolution > lo => mu - 0.5 * resolution,
            _ if edge && top => lo + resolution,
            // Within most of the resolution of θ = 0: try the top of a bracket of the resolution
            // (a Newton step from below falls short of μ* where θ is convex).
            Some(step) if step <= 0.75 * resolution && top => lo + resolution,
            Some(step) if newton_steps < MAX_NEWTON_STEPS && lo + step < hi => {
                newton_steps += 1;
                (lo + step).min(MAX_LEAST_FRICTION)
            }
            _ => halve,
        };
    }
    Ok(Search::Found {
        mu: hi,
        lower: lo,
        normal: best.0,
        tangential: best.1,
    })
}
