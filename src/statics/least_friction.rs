//! μ*, the least friction at which a pile can stand. Admissibility only grows with μ (a force
//! set admissible at μ is admissible at every larger μ), so the feasible μ form an interval
//! [μ*, ∞), and a bracket [inadmissible, admissible] around its end is narrowed to the
//! resolution.
//!
//! The search does not bisect feasibility solves: near μ* an interior point struggles to decide
//! feasibility (40–90 iterations against 13–20 far from it). It finds where s*(μ), the least
//! violation of the always-feasible [`least_slack`] program (non-increasing), falls to the
//! residual tolerance that admissibility allows, by Newton steps from the inadmissible side on the slope the LP's duals give.
//! Each step aims a quarter of the resolution short of the predicted root, so that no probe sits
//! on the edge of admissibility; once the predicted root is within 0.7 of the resolution, one
//! probe at 0.99 of it from the lower end closes the bracket. A step that lands admissible (s* not
//! convex there) leaves a bracket that later steps bisect where Newton leaves it. The lower end
//! is always a μ whose dual objective proves s* > 0, the upper end a μ whose force set
//! [`certified`] accepts (projected onto the cones exactly, and balanced); the reported forces
//! are the least-squares set at the upper end.

use std::time::Instant;

use serde::Serialize;

use super::admissible::{
    certified, least_slack, solve, solver_tolerance, Bound, Outcome, Slack, RESIDUAL_TOLERANCE,
};
use super::network::Network;
use crate::error::{Result, StaticsLimit};

/// The longest the whole search may take, s of wall time (about ten solves).
pub const LEAST_FRICTION_TIME_LIMIT: f64 = 600.0;

/// The most probes of one search (they usually take about 10, 20 near a degenerate edge).
const MAX_PROBES: usize = 200;

/// The resolution of μ*: the bracket [infeasible, feasible] ends narrower than this, but where
/// a μ inside it could not be decided (then it is as wide as the undecided stretch).
pub const LEAST_FRICTION_RESOLUTION: f64 = 1e-3;

/// The largest μ the search tries: a pile that needs more stands on its friction alone.
pub const MAX_LEAST_FRICTION: f64 = 1024.0;

/// s*(μ) above this (in units of the mean weight, proven by the dual objective of a solve to
/// its full tolerances) is proven inadmissible: 1e-8, a thousand times the error of a solve to
/// 1e-11, and 1e-7 for the larger problems solved to 1e-8 ([`solver_tolerance`]). Between it
/// and a certified set, the least-squares solve may certify one. The bracket's lower end is a
/// proof, its upper end a certified set, and the true μ* lies between.
fn clearly_inadmissible(contacts: usize) -> f64 {
    if solver_tolerance(contacts) < 1e-8 {
        RESIDUAL_TOLERANCE
    } else {
        10.0 * RESIDUAL_TOLERANCE
    }
}

/// The most iterations of the least-squares solve for the reported set, once the bracket is
/// closed: it takes 40–60 within a resolution of μ*, and one on the very edge can run to the
/// solver's limit, where the least-slack set already in hand does instead.
const FINAL_ITERATIONS: u32 = 100;

/// μ* as printed, to the resolution: rounded up, so that the pile stands at the printed value
/// (an upper end of 0.0004 reads 0.001, not 0.000, at which the pile does not stand).
pub fn mu_star_text(mu: f64) -> String {
    format!(
        "{:.3}",
        ((mu / LEAST_FRICTION_RESOLUTION) - 1e-6).ceil().max(0.0) * LEAST_FRICTION_RESOLUTION
    )
}

/// The bracket's lower end as printed, rounded down: the pile does not stand there.
pub fn inadmissible_text(lower: f64) -> String {
    format!(
        "{:.3}",
        ((lower / LEAST_FRICTION_RESOLUTION) + 1e-6)
            .floor()
            .max(0.0)
            * LEAST_FRICTION_RESOLUTION
    )
}

/// Which program a probe solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ProbeObjective {
    /// The search's LP, s*(μ), the least slack: "least slack".
    #[serde(rename = "least slack")]
    LeastSlack,
    /// The least-squares forces (unlimited friction, the edge, and the reported set at μ*):
    /// "least squares".
    #[serde(rename = "least squares")]
    LeastSquares,
}

/// What a probe decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ProbeOutcome {
    /// A force set that the check of every cone and balance accepts: "admissible".
    Admissible,
    /// Proven not to stand at its μ: "inadmissible".
    Inadmissible,
    /// Neither, within the solver's iterations or the residual tolerance: "undecided".
    Undecided,
}

/// One solve of the search, in the order they ran.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Probe {
    /// μ between disks; `None`: unlimited friction.
    pub mu: Option<f64>,
    /// Which problem the solve minimised.
    pub objective: ProbeObjective,
    /// Whether the force set it found is admissible at `mu`.
    pub outcome: ProbeOutcome,
    /// Interior-point iterations.
    pub iterations: u32,
    /// s*(μ), the least slack, in units of the mean weight (least-slack solves only).
    pub slack: Option<f64>,
}

/// What the search found.
#[derive(Clone, Debug)]
pub(crate) enum Search {
    /// Admissible at `mu` (with these forces, N/m by contact), not at `lower`
    /// (`lower == mu == 0` when it stands without friction). `least_squares`: the forces are
    /// the least-squares set at `mu`; else (that solve did not decide) the least-slack one.
    Found {
        mu: f64,
        lower: f64,
        normal: Vec<f64>,
        tangential: Vec<f64>,
        least_squares: bool,
        probes: Vec<Probe>,
    },
    /// Not admissible even with unlimited friction between disks (the floor and walls at their
    /// given μ, if any); the disks of the certificate's mechanism.
    AnyMu { mechanism: Vec<usize> },
    /// Admissible with unlimited friction but not at [`MAX_LEAST_FRICTION`].
    Beyond,
}

/// A Newton step from the inadmissible side that lands admissible overshot (s* is concave
/// there) by about the square of its length; after one no longer than this, the bracket's upper
/// end is taken to lie within the resolution of μ*, and the next probe tries to close the
/// bracket from below (measured on rolling B seed 1: overshoots of 0.023, 0.0045 and 0.0009
/// after steps of 0.17, 0.069 and 0.032).
const SHORT_OVERSHOOT: f64 = 0.05;

/// The next μ to try from the bracket's lower end `lo`, `step` the Newton step from it
/// (infinite without a slope) and `hi` its upper end, if any, with the length of the Newton
/// step that overshot to it: a quarter of the resolution short of the predicted root, or just
/// inside the resolution from `lo` once that lies at least 0.29 of it past the root, which
/// closes the bracket if the prediction holds; when Newton leaves the bracket, just inside the
/// resolution below `hi` after a short overshoot, else the midpoint; doubling (from 1) while
/// there is neither. Also whether it is Newton's target.
fn next_mu(lo: f64, step: f64, hi: Option<(f64, Option<f64>)>) -> (f64, bool) {
    let res = LEAST_FRICTION_RESOLUTION;
    let (target, newton) = if !step.is_finite() {
        ((2.0 * lo).max(1.0), false)
    } else if step <= 0.7 * res {
        (lo + 0.99 * res, false)
    } else {
        (lo + step - 0.25 * res, true)
    };
    match hi {
        Some((hi, overshoot)) if !(target > lo && target < hi) => {
            let below = hi - 0.99 * res;
            if overshoot.is_some_and(|d| d <= SHORT_OVERSHOOT) && below > lo {
                (below, false)
            } else {
                (0.5 * (lo + hi), false)
            }
        }
        _ => (target.min(MAX_LEAST_FRICTION), newton),
    }
}

/// A least-squares solve's outcome as a probe records it.
fn probe_outcome(outcome: &Outcome) -> ProbeOutcome {
    match outcome {
        Outcome::Admissible { .. } => ProbeOutcome::Admissible,
        Outcome::Inadmissible { proven: true, .. } => ProbeOutcome::Inadmissible,
        Outcome::Inadmissible { proven: false, .. } => ProbeOutcome::Undecided,
        Outcome::Undecided(_) => ProbeOutcome::Undecided,
    }
}

/// A least-squares solve under `bound` (μ `mu` between disks; `None`: unlimited), recorded in
/// `probes`.
fn least_squares_probe(
    network: &Network,
    mu: Option<f64>,
    bound: Bound,
    max_iterations: u32,
    probes: &mut Vec<Probe>,
) -> Result<Outcome> {
    let (outcome, iterations) = solve(network, bound, max_iterations)?;
    probes.push(Probe {
        mu,
        objective: ProbeObjective::LeastSquares,
        outcome: probe_outcome(&outcome),
        iterations,
        slack: None,
    });
    Ok(outcome)
}

/// Searches μ* of `network`, with the floor and walls at `wall` (`None`: the same μ as between
/// disks), each solve in at most `max_iterations` solver iterations.
///
/// A least-slack solve that neither proves s* > 0 nor gives an accepted set counts as
/// inadmissible: the reported μ always comes with a force set checked admissible.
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
    let mut probes = Vec::new();
    // Unlimited between disks only: a floor and walls held at their μ stay there (a
    // frictionless floor under a pile that needs it rough is hopeless at every μ).
    let unlimited = least_squares_probe(
        network,
        None,
        Bound::Unlimited { wall },
        max_iterations,
        &mut probes,
    )?;
    if let Outcome::Inadmissible { mechanism, .. } = unlimited.decided()? {
        return Ok(Search::AnyMu { mechanism });
    }
    // The lower end (proven inadmissible) and the Newton step from it; the upper end with its
    // certified force set, and whether that set is the least-squares one.
    let (mut lo, mut step) = (0.0, f64::INFINITY);
    let mut hi: Option<(f64, Vec<f64>, Vec<f64>, bool)> = None;
    // The least μ above `lo` that no solve decided, and the highest one the search has stepped
    // past: neither is an end of the bracket, which holds only proofs and certified sets, so
    // that the true μ* lies inside it whatever the solver could not decide.
    let mut unknown: Option<f64> = None;
    let mut passed = f64::NEG_INFINITY;
    // Steps past undecided μ in a row double, so that a long undecided stretch costs a few.
    let (mut stride, mut stepped) = (0.5 * LEAST_FRICTION_RESOLUTION, 0);
    // The Newton step that last overshot to the upper end, and whether μ is Newton's target.
    let mut overshoot = None;
    let (mut mu, mut from_newton) = (0.0, false);
    for _ in 0..MAX_PROBES {
        if start.elapsed().as_secs_f64() > LEAST_FRICTION_TIME_LIMIT {
            return Err(StaticsLimit::SearchTime {
                seconds: LEAST_FRICTION_TIME_LIMIT,
                lower: lo,
                upper: hi.as_ref().map_or(f64::INFINITY, |h| h.0),
            }
            .into());
        }
        let (slack, iterations) = least_slack(network, mu, wall, max_iterations)?;
        let (outcome, value, newton) = match slack {
            Slack::Solved(set) if set.proven > clearly_inadmissible(network.contacts.len()) => (
                ProbeOutcome::Inadmissible,
                Some(set.slack),
                if set.slope < 0.0 {
                    set.slack / -set.slope
                } else {
                    f64::INFINITY
                },
            ),
            Slack::Solved(set) => {
                match certified(network, bound(mu), &set.normal, &set.tangential) {
                    Some((normal, tangential)) => {
                        hi = Some((mu, normal, tangential, false));
                        (ProbeOutcome::Admissible, Some(set.slack), f64::INFINITY)
                    }
                    None => (ProbeOutcome::Undecided, Some(set.slack), f64::INFINITY),
                }
            }
            Slack::Undecided(why) if mu == 0.0 => return Err(why.into()),
            Slack::Undecided(_) => (ProbeOutcome::Undecided, None, f64::INFINITY),
        };
        probes.push(Probe {
            mu: Some(mu),
            objective: ProbeObjective::LeastSlack,
            outcome,
            iterations,
            slack: value,
        });
        // Within the tolerance of the edge the least-squares solve may give a certified set;
        // its certificate of infeasibility is no lower end: it proves s* > 0, not s* above the
        // tolerance a certified set is held to (a pile with s* ≈ 1e-10 W̄ over 1.82-1.85 had
        // its μ* put at 1.852 by such certificates), so anything but a set leaves μ undecided.
        let outcome = match outcome {
            ProbeOutcome::Undecided => match least_squares_probe(
                network,
                Some(mu),
                bound(mu),
                max_iterations.min(FINAL_ITERATIONS),
                &mut probes,
            )? {
                Outcome::Admissible { normal, tangential } => {
                    hi = Some((mu, normal, tangential, true));
                    ProbeOutcome::Admissible
                }
                _ => ProbeOutcome::Undecided,
            },
            decided => decided,
        };
        match outcome {
            ProbeOutcome::Inadmissible => (lo, step) = (mu, newton),
            ProbeOutcome::Admissible if from_newton => overshoot = Some(mu - lo),
            ProbeOutcome::Admissible => {}
            ProbeOutcome::Undecided => unknown = Some(unknown.map_or(mu, |u: f64| u.min(mu))),
        }
        if outcome != ProbeOutcome::Undecided {
            (stride, stepped) = (0.5 * LEAST_FRICTION_RESOLUTION, 0);
        }
        let hi_mu = hi.as_ref().map(|h| h.0);
        if unknown.is_some_and(|u| u <= lo || hi_mu.is_some_and(|h| u >= h)) {
            unknown = None;
        }
        // Below an undecided μ, the search narrows to the resolution; past it (stepped over),
        // it ends on the certified set above.
        let floor = lo.max(passed);
        match hi_mu {
            Some(h) if h == 0.0 || h - floor <= LEAST_FRICTION_RESOLUTION => break,
            None if lo >= MAX_LEAST_FRICTION => return Ok(Search::Beyond),
            _ => {}
        }
        (mu, from_newton) = match unknown {
            Some(u) if u - floor <= LEAST_FRICTION_RESOLUTION => {
                // Nothing to decide between the proven end and an undecided μ: step past it.
                (passed, unknown) = (u, None);
                let next = u + stride;
                // Half a resolution at a time for the first few resolutions, then doubling.
                stepped += 1;
                if stepped >= 8 {
                    stride *= 2.0;
                }
                (hi_mu.map_or(next, |h| next.min(0.5 * (u + h))), false)
            }
            Some(u) => next_mu(floor, f64::INFINITY, Some((u, None))),
            None if floor > lo => next_mu(floor, f64::INFINITY, hi_mu.map(|h| (h, None))),
            None => next_mu(lo, step, hi_mu.map(|h| (h, overshoot))),
        };
    }
    let Some((mu, normal, tangential, mut least_squares)) = hi else {
        return Err(StaticsLimit::SearchProbes {
            probes: MAX_PROBES,
            lower: lo,
        }
        .into());
    };
    let lower = if mu == 0.0 { 0.0 } else { lo };
    // The reported set: the least-squares one at μ, a well-defined set (the least-slack LP's
    // optimum is not unique), when that solve confirms it.
    let (normal, tangential) = if least_squares {
        (normal, tangential)
    } else {
        let cap = max_iterations.min(FINAL_ITERATIONS);
        match least_squares_probe(network, Some(mu), bound(mu), cap, &mut probes)? {
            Outcome::Admissible { normal, tangential } => {
                least_squares = true;
                (normal, tangential)
            }
            _ => (normal, tangential),
        }
    };
    Ok(Search::Found {
        mu,
        lower,
        normal,
        tangential,
        least_squares,
        probes,
    })
}
