//! Whole-pile statics: the contact forces of a packing under its own weight, whether the pile as
//! a whole can carry itself, and the least friction it needs.
//!
//! Every other check frees one disk at a time with the rest held; here all disks are balanced
//! together, on the contacts [`detect_contacts`](crate::analysis::detect_contacts) finds at the
//! method's tolerance:
//!
//! - frictionless ([`ForceParams::friction`] 0, the default): the deposition-order split, exact
//!   and O(N) (`split`); disks that would need a pulling support force are listed;
//! - with Coulomb friction μ: static admissibility of the whole pile, a sparse linear program
//!   solved by `clarabel` (`admissible`);
//! - [`ForceParams::least_friction`]: μ*, the least μ at which it can stand (its forces
//!   admissible: necessary, not sufficient), to 1e-3 (`least_friction`), and the contacts at
//!   the friction limit there.
//!
//! Forces are in newtons per metre of thickness (the disks are cylinders of unit length) at
//! [`ForceParams::density`] and g = [`GRAVITY_M_S2`], and also as f / ⟨f⟩ with ⟨f⟩ the mean normal
//! force of the disk–disk contacts.
//!
//! ## References
//! F. Radjai, M. Jean, J.-J. Moreau, S. Roux (1996), *Force distributions in dense
//! two-dimensional granular systems*, PRL 77, 274: normal forces of 2D disk piles, f / ⟨f⟩.
//! C.-h. Liu et al. (1995), *Force fluctuations in bead packs*, Science 269, 513.

mod admissible;
mod least_friction;
mod network;
mod split;

pub use admissible::{
    MAX_LP_CONTACTS, MAX_SOLVER_ITERATIONS, RESIDUAL_TOLERANCE, SOLVER_TIME_LIMIT,
};
pub use least_friction::{
    inadmissible_text, mu_star_text, Probe, ProbeObjective, ProbeOutcome,
    LEAST_FRICTION_RESOLUTION, LEAST_FRICTION_TIME_LIMIT, MAX_LEAST_FRICTION,
};
pub use split::SplitKind;

use crate::parameter::Parameter;
use serde::Serialize;

use crate::analysis::default_contact_tolerance;
use crate::error::{num, Error, Result};
use crate::packing::{ContactTarget, Packing};
use crate::Mm;
use admissible::{solve, Bound, Outcome};
use least_friction::Search;
pub use network::MIN_WEIGHT;
use network::{hopeless, Network};

/// `summary.objective` at μ* when the least-squares solve there did not decide: the search's
/// own admissible set, the interior-point optimum of its least-slack program.
pub const LEAST_SLACK_OBJECTIVE: &str =
    "least slack: the interior-point optimum of the μ* search's linear program (the least-squares solve at μ* did not decide)";

/// Why a friction solve decided nothing although it ended: its force set, projected onto the
/// cones, misses balance, or its certificate of infeasibility is not to the full tolerances.
const UNPROVEN: &str = "the friction solver's answer could not be certified (a force set off balance once held to its cones, or infeasibility to reduced tolerances only): μ is on the edge of admissibility; the least-friction search brackets μ*";

/// The `format` value of forces files.
pub const FORCES_FORMAT: &str = "grainpack-forces/1";

/// Quartz, kg/m³: the default density.
pub const QUARTZ_DENSITY: f64 = 2650.0;

/// g, m/s².
pub const GRAVITY_M_S2: f64 = 9.81;

/// The largest density accepted, kg/m³ (osmium is 22,590).
pub const MAX_DENSITY: f64 = 1e5;

/// What [`forces`] computes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceParams {
    /// Coulomb friction between disks (default 0: frictionless, the deposition-order split).
    pub friction: f64,
    /// Friction with the floor and the walls (default `None`: the same as [`Self::friction`]).
    pub wall_friction: Option<f64>,
    /// Search μ*, the least friction at which the pile can stand (default false); with
    /// [`Self::wall_friction`] the floor and walls keep that μ, else they share the searched one.
    pub least_friction: bool,
    /// Density of the disks, kg/m³ (default 2650, quartz).
    pub density: f64,
    /// Contact tolerance, mm (default `None`: the method's, [`default_contact_tolerance`]).
    pub tolerance: Option<Mm>,
    /// The most interior-point iterations per friction solve, 1 to [`MAX_SOLVER_ITERATIONS`]
    /// (default [`MAX_SOLVER_ITERATIONS`], 200): a solver that stops there is undecided.
    pub max_iterations: u32,
}

impl Default for ForceParams {
    fn default() -> Self {
        ForceParams {
            friction: 0.0,
            wall_friction: None,
            least_friction: false,
            density: QUARTZ_DENSITY,
            tolerance: None,
            max_iterations: MAX_SOLVER_ITERATIONS,
        }
    }
}

impl ForceParams {
    /// Checks every value; the error names the field ([`Parameter`]).
    pub fn validate(&self) -> Result<()> {
        check_friction(Parameter::Friction, self.friction)?;
        if let Some(mu) = self.wall_friction {
            check_friction(Parameter::WallFriction, mu)?;
        }
        if !(self.density.is_finite() && self.density > 0.0 && self.density <= MAX_DENSITY) {
            return Err(Error::invalid(
                Parameter::Density,
                format!(
                    "must be a positive number of kg/m³ up to {}, got {}",
                    num(MAX_DENSITY),
                    num(self.density)
                ),
            ));
        }
        if let Some(t) = self.tolerance {
            Error::check_non_negative_mm(Parameter::Tolerance, t)?;
        }
        if !(1..=MAX_SOLVER_ITERATIONS).contains(&self.max_iterations) {
            return Err(Error::invalid(
                Parameter::MaxIterations,
                format!(
                    "must be from 1 to {MAX_SOLVER_ITERATIONS} solver iterations, got {}",
                    self.max_iterations
                ),
            ));
        }
        Ok(())
    }
}

fn check_friction(parameter: Parameter, mu: f64) -> Result<()> {
    if mu.is_finite() && (0.0..=MAX_LEAST_FRICTION).contains(&mu) {
        Ok(())
    } else {
        Err(Error::invalid(
            parameter,
            format!(
                "must be a friction coefficient from 0 to {}, got {}",
                num(MAX_LEAST_FRICTION),
                num(mu)
            ),
        ))
    }
}

/// Which problem was solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Model {
    /// Frictionless, each disk's load split onto its earlier supports.
    FrictionlessSplit,
    /// Frictionless, the whole pile at once (the linear program at μ = 0): for a pile whose
    /// disks moved after deposition, where the split found a pull.
    FrictionlessWholePile,
    /// Coulomb friction at the given μ, the whole pile at once.
    Coulomb,
    /// Coulomb friction at μ*.
    LeastFriction,
}

/// The forces of one contact.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactForce {
    /// Particle index.
    pub a: usize,
    /// Its draw index.
    pub a_draw: usize,
    /// A particle index, `floor`, `left` or `right`.
    pub b: ContactTarget,
    /// The draw of `b` when it is a particle.
    pub b_draw: Option<usize>,
    /// Unit normal from a towards b.
    pub normal: [f64; 2],
    /// mm; negative = overlap.
    pub gap_mm: Mm,
    /// N/m, compressive positive (negative: a pull, frictionless split only). It pushes a along
    /// −normal and b along +normal.
    pub normal_force: f64,
    /// N/m, along (−normal_y, normal_x) on a and the opposite on b.
    pub tangential_force: f64,
    /// normal_force / ⟨f⟩.
    pub normal_force_ratio: f64,
    /// At the friction limit at μ* (|t| > μ_lower · n), with `--least-friction`.
    pub at_limit: bool,
}

/// One disk's weight and load.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DiskLoad {
    /// Particle index.
    pub particle: usize,
    /// Its draw index.
    pub draw: usize,
    /// N/m.
    pub weight: f64,
    /// The force its supports carry, N/m: |its weight + the forces of the later disks resting
    /// on it|.
    pub load: f64,
    /// How the frictionless split treated it (frictionless only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub split: Option<SplitKind>,
}

/// μ* and the weak spots.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LeastFriction {
    /// The least μ found admissible (the forces are this μ's).
    pub mu: f64,
    /// The largest μ found inadmissible (μ − lower ≤ the resolution; 0 when μ = 0).
    pub lower: f64,
    /// The resolution μ* was searched to, [`LEAST_FRICTION_RESOLUTION`].
    pub resolution: f64,
    /// Indices in `contacts` of those beyond `lower`'s friction cone: the contacts at the limit.
    pub limit_contacts: Vec<usize>,
    /// The search's solves, in order: the work it took, counted independently of the machine.
    pub probes: Vec<Probe>,
}

/// The verdict and the figures of a forces run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// An admissible force set was found (frictionless: the split needs no pull).
    pub feasible: bool,
    /// One line, naming disks by particle and draw.
    pub verdict: String,
    /// The problem that was solved.
    pub model: Model,
    /// Which force set is reported, of the many admissible ones.
    pub objective: &'static str,
    /// μ between disks (μ* with least friction); null when no μ was solved.
    pub friction: Option<f64>,
    /// μ with the floor and the walls.
    pub wall_friction: Option<f64>,
    /// Density of the disks, kg/m³.
    pub density_kg_m3: f64,
    /// g, m/s².
    pub gravity_m_s2: f64,
    /// The contact tolerance used, mm: surfaces closer than this are in contact.
    pub tolerance_mm: Mm,
    /// Number of particles.
    pub particles: usize,
    /// Number of contacts, disk–disk and with the floor and walls.
    pub contacts: usize,
    /// Particles whose frictionless split needs a pull (or has no earlier support).
    pub tension: Vec<usize>,
    /// Particles whose frictionless split needs a sideways force their supports cannot give (a
    /// floor disk pushed sideways: friction, not a pull; [`SplitKind::Sideways`]).
    pub sideways: Vec<usize>,
    /// Particles below one the frictionless split cannot balance (in `tension`, `sideways` or
    /// `unsupported`, or below such a one): their loads hold its unbalanced forces, which
    /// multiply down the pile, so the split gives them none ([`SplitKind::Undefined`]); their
    /// supports' contacts are listed with no force and left out of ⟨f⟩.
    pub undefined: Vec<usize>,
    /// Particles no earlier disk, floor or wall touches (frictionless split).
    pub unsupported: Vec<usize>,
    /// Particles their earlier supports cannot hold up without friction (one-sided: the lid).
    pub lids: Vec<usize>,
    /// Particles with more supports than their load needs (frictionless: least-norm split).
    pub indeterminate: Vec<usize>,
    /// When infeasible with friction: the particles the solver's certificate moves.
    pub mechanism: Vec<usize>,
    /// μ* and the weak spots, when the `--least-friction` search found μ* (`None` otherwise).
    pub least_friction: Option<LeastFriction>,
    /// With `--least-friction`, when the pile stands with unlimited friction but not at the
    /// search's cap: μ* > this ([`MAX_LEAST_FRICTION`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub least_friction_above: Option<f64>,
    /// N/m.
    pub largest_normal_force: f64,
    /// The largest |tangential force| of any contact, N/m.
    pub largest_tangential_force: f64,
    /// ⟨f⟩: the mean normal force of the disk–disk contacts, N/m.
    pub mean_normal_force: f64,
}

/// Everything `grainpack forces` writes (`grainpack-forces/1`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Forces {
    /// The format tag, [`FORCES_FORMAT`].
    pub format: &'static str,
    /// The strategy that made the packing.
    pub method: String,
    /// What the verdict and the figures are about.
    pub summary: Summary,
    /// Every contact with its forces; empty when the verdict needed no solve (no support,
    /// overlap).
    pub contacts: Vec<ContactForce>,
    /// Every disk's weight and load, in particle order.
    pub disks: Vec<DiskLoad>,
}

/// The contact forces of `packing` under its own weight (see the module docs).
///
/// Fails, naming the flag, on bad parameters, an empty packing (`FILE`), and a friction problem
/// past the solver's limits ([`MAX_LP_CONTACTS`], [`SOLVER_TIME_LIMIT`],
/// [`MAX_SOLVER_ITERATIONS`]). A pile that cannot stand is not an error: it is the verdict.
pub fn forces(packing: &Packing, params: &ForceParams) -> Result<Forces> {
    params.validate()?;
    if packing.particles.is_empty() {
        return Err(Error::invalid(
            Parameter::Packing,
            "the packing has no particles; there are no forces to compute",
        ));
    }
    let tolerance = params
        .tolerance
        .unwrap_or_else(|| default_contact_tolerance(packing));
    let network = Network::new(packing, tolerance, params.density, GRAVITY_M_S2)?;
    // A rough floor or walls under frictionless disks is a friction problem, not the split
    // (which has no tangential force anywhere).
    let frictionless = params.friction == 0.0
        && !params.least_friction
        && params.wall_friction.is_none_or(|w| w == 0.0);
    let wall = if frictionless {
        Some(0.0)
    } else {
        params.wall_friction
    };
    let lids = network.lids();
    let mut summary = Summary {
        feasible: false,
        verdict: String::new(),
        model: if params.least_friction {
            Model::LeastFriction
        } else if frictionless {
            Model::FrictionlessSplit
        } else {
            Model::Coulomb
        },
        objective: if frictionless {
            "deposition-order split (least-norm where indeterminate)"
        } else {
            "least squares of the contact forces"
        },
        friction: (!params.least_friction).then_some(params.friction),
        wall_friction: if params.least_friction {
            params.wall_friction
        } else {
            Some(wall.unwrap_or(params.friction))
        },
        density_kg_m3: params.density,
        gravity_m_s2: GRAVITY_M_S2,
        tolerance_mm: tolerance,
        particles: network.len(),
        contacts: network.contacts.len(),
        tension: Vec::new(),
        sideways: Vec::new(),
        undefined: Vec::new(),
        unsupported: Vec::new(),
        lids,
        indeterminate: Vec::new(),
        mechanism: Vec::new(),
        least_friction: None,
        least_friction_above: None,
        largest_normal_force: 0.0,
        largest_tangential_force: 0.0,
        mean_normal_force: 0.0,
    };
    let mut disks: Vec<DiskLoad> = packing
        .particles
        .iter()
        .enumerate()
        .map(|(i, p)| DiskLoad {
            particle: i,
            draw: p.draw,
            weight: network.weights[i],
            load: network.weights[i],
            split: None,
        })
        .collect();
    if let Some(reason) = hopeless(&network, tolerance) {
        summary.verdict = reason.verdict(packing, tolerance) + &lid_note(packing, &summary.lids);
        return Ok(Forces {
            format: FORCES_FORMAT,
            method: packing.method.clone(),
            summary,
            contacts: Vec::new(),
            disks,
        });
    }
    let nc = network.contacts.len();
    let (normal, tangential) = if frictionless {
        let s = split::split(&network);
        for (d, &kind) in disks.iter_mut().zip(&s.kinds) {
            d.split = Some(kind);
        }
        let with = |k: SplitKind| -> Vec<usize> {
            (0..network.len()).filter(|&i| s.kinds[i] == k).collect()
        };
        summary.unsupported = with(SplitKind::Unsupported);
        summary.indeterminate = with(SplitKind::LeastNorm);
        summary.tension = (0..network.len())
            .filter(|&i| matches!(s.kinds[i], SplitKind::Tension | SplitKind::Unsupported))
            .collect();
        summary.sideways = with(SplitKind::Sideways);
        summary.undefined = with(SplitKind::Undefined);
        summary.feasible = summary.tension.is_empty() && summary.sideways.is_empty();
        summary.verdict = split_verdict(packing, &summary);
        if !summary.feasible && packing.pile_moved() {
            whole_pile_without_friction(&network, packing, params, &mut summary, &mut disks)?
                .unwrap_or((s.normal, vec![0.0; nc]))
        } else {
            (s.normal, vec![0.0; nc])
        }
    } else if params.least_friction {
        match least_friction::least_friction(&network, params.wall_friction, params.max_iterations)?
        {
            Search::Found {
                mu,
                lower,
                normal,
                tangential,
                least_squares,
                probes,
            } => {
                if !least_squares {
                    summary.objective = LEAST_SLACK_OBJECTIVE;
                }
                let limit_contacts: Vec<usize> = (0..nc)
                    .filter(|&k| mu > 0.0 && tangential[k].abs() > lower * normal[k])
                    .collect();
                summary.feasible = true;
                summary.friction = Some(mu);
                summary.verdict = if mu == 0.0 {
                    // No bracket to print: "μ* = 0.000 (inadmissible at 0.000)" read as both.
                    format!(
                        "admissible without friction between disks (μ* = 0{}): a necessary condition for standing",
                        wall_note(params.wall_friction)
                    )
                } else {
                    format!(
                        "admissible from μ* = {} on (inadmissible at {}{}), a necessary condition for standing; {} contact{} at the friction limit",
                        mu_star_text(mu),
                        inadmissible_text(lower),
                        wall_note(params.wall_friction),
                        limit_contacts.len(),
                        if limit_contacts.len() == 1 { "" } else { "s" }
                    )
                };
                summary.least_friction = Some(LeastFriction {
                    mu,
                    lower,
                    resolution: LEAST_FRICTION_RESOLUTION,
                    limit_contacts,
                    probes,
                });
                (normal, tangential)
            }
            Search::AnyMu { mechanism } => cannot_stand(
                &mut summary,
                packing,
                match params.wall_friction {
                    None => "infeasible at any μ: no force set balances the pile even with unlimited friction".into(),
                    Some(w) => format!(
                        "infeasible at any μ between disks with the floor and walls at μ = {}: no force set balances the pile even with unlimited friction between disks",
                        num(w)
                    ),
                },
                mechanism,
            ),
            Search::Beyond => {
                summary.least_friction_above = Some(MAX_LEAST_FRICTION);
                summary.verdict = format!(
                    "admissible only above μ = {} (with unlimited friction)",
                    num(MAX_LEAST_FRICTION)
                );
                (vec![0.0; nc], vec![0.0; nc])
            }
        }
    } else {
        let wall_mu = params.wall_friction.unwrap_or(params.friction);
        let bound = Bound::Coulomb {
            particle: params.friction,
            wall: wall_mu,
        };
        let at = format!(
            "μ = {}{}",
            num(params.friction),
            wall_note(params.wall_friction)
        );
        match solve(&network, bound, params.max_iterations)?.0 {
            Outcome::Admissible { normal, tangential } => {
                summary.feasible = true;
                summary.verdict = format!("admissible at {at}: a necessary condition for standing");
                (normal, tangential)
            }
            Outcome::Inadmissible {
                mechanism,
                proven: true,
            } => cannot_stand(
                &mut summary,
                packing,
                format!("cannot stand at {at}: no admissible force set"),
                mechanism,
            ),
            Outcome::Inadmissible { proven: false, .. } => {
                summary.verdict = format!("undecided at {at}: {UNPROVEN}");
                (vec![0.0; nc], vec![0.0; nc])
            }
            Outcome::Undecided(why) => {
                summary.verdict = format!("undecided at {at}: {why}");
                (vec![0.0; nc], vec![0.0; nc])
            }
        }
    };
    let contacts = contact_forces(packing, &network, &normal, &tangential, &mut summary);
    let mut resultant: Vec<[f64; 2]> = network.weights.iter().map(|&w| [0.0, -w]).collect();
    for c in &contacts {
        if let ContactTarget::Particle(_) = c.b {
            // The force of the later disk b on a.
            let [nx, ny] = c.normal;
            let (n, t) = (c.normal_force, c.tangential_force);
            resultant[c.a][0] += -n * nx - t * ny;
            resultant[c.a][1] += -n * ny + t * nx;
        }
    }
    for (d, r) in disks.iter_mut().zip(&resultant) {
        d.load = r[0].hypot(r[1]);
    }
    summary.largest_normal_force = contacts.iter().map(|c| c.normal_force).fold(0.0, f64::max);
    summary.largest_tangential_force = contacts
        .iter()
        .map(|c| c.tangential_force.abs())
        .fold(0.0, f64::max);
    Ok(Forces {
        format: FORCES_FORMAT,
        method: packing.method.clone(),
        summary,
        contacts,
        disks,
    })
}

/// The frictionless verdict of a pile whose disks moved after deposition, where the split found
/// a pull: the split takes the deposition order for the order in which the disks hold each
/// other up, which only a fixed pile guarantees (rapier's moving pile "needed a pull at 9 of 30
/// disks" and stood at μ = 10⁻⁹). Decided by the linear program at μ = 0, one verdict for the
/// pile; the forces when it stands, `None` to keep the split's when the program cannot run
/// (past [`MAX_LP_CONTACTS`]) or does not decide, which the verdict then says.
fn whole_pile_without_friction(
    network: &Network,
    packing: &Packing,
    params: &ForceParams,
    summary: &mut Summary,
    disks: &mut [DiskLoad],
) -> Result<Option<(Vec<f64>, Vec<f64>)>> {
    let split = format!(
        "its disks moved after deposition, so the deposition-order split, which left {} of {} disks unbalanced, does not apply",
        summary.tension.len() + summary.sideways.len(),
        summary.particles
    );
    if network.contacts.len() > MAX_LP_CONTACTS {
        summary.verdict = format!(
            "{}; not decided by the whole pile at μ = 0: more than {MAX_LP_CONTACTS} contacts",
            summary.verdict
        );
        return Ok(None);
    }
    let frictionless = Bound::Coulomb {
        particle: 0.0,
        wall: 0.0,
    };
    let (outcome, _) = solve(network, frictionless, params.max_iterations)?;
    // One verdict: the split's lists describe a force field the pile does not have.
    let forget_split = |summary: &mut Summary, disks: &mut [DiskLoad]| {
        summary.model = Model::FrictionlessWholePile;
        summary.objective = "least squares of the contact forces, without friction";
        summary.tension.clear();
        summary.sideways.clear();
        summary.undefined.clear();
        summary.indeterminate.clear();
        for d in disks.iter_mut() {
            d.split = None;
        }
    };
    Ok(match outcome {
        Outcome::Admissible { normal, tangential } => {
            forget_split(summary, disks);
            summary.feasible = true;
            summary.verdict = format!(
                "admissible without friction: a frictionless force set balances the whole pile ({split}), a necessary condition for standing"
            );
            Some((normal, tangential))
        }
        Outcome::Inadmissible { proven: false, .. } => {
            summary.verdict = format!(
                "{}; not decided by the whole pile at μ = 0: {UNPROVEN}",
                summary.verdict
            );
            None
        }
        Outcome::Inadmissible { mechanism, .. } => {
            forget_split(summary, disks);
            Some(cannot_stand(
                summary,
                packing,
                format!("cannot stand without friction: no frictionless force set balances the whole pile ({split})"),
                mechanism,
            ))
        }
        Outcome::Undecided(why) => {
            summary.verdict = format!(
                "{}; not decided by the whole pile at μ = 0: {why}",
                summary.verdict
            );
            None
        }
    })
}

/// The contacts with their forces, f / ⟨f⟩ and the limit flags; sets ⟨f⟩ in `summary`.
fn contact_forces(
    packing: &Packing,
    network: &Network,
    normal: &[f64],
    tangential: &[f64],
    summary: &mut Summary,
) -> Vec<ContactForce> {
    // A contact's force is set by the disk it supports, the later one; an undefined disk's are
    // no forces of the pile.
    let mut undefined = vec![false; network.len()];
    for &i in &summary.undefined {
        undefined[i] = true;
    }
    let between: Vec<f64> = network
        .contacts
        .iter()
        .zip(normal)
        .filter_map(|(c, &n)| match c.b {
            ContactTarget::Particle(b) if !undefined[b] => Some(n),
            _ => None,
        })
        .collect();
    let mean = if between.is_empty() {
        0.0
    } else {
        between.iter().sum::<f64>() / between.len() as f64
    };
    summary.mean_normal_force = mean;
    let limit = summary
        .least_friction
        .as_ref()
        .map(|l| &l.limit_contacts[..])
        .unwrap_or(&[]);
    network
        .contacts
        .iter()
        .enumerate()
        .map(|(k, c)| ContactForce {
            a: c.a,
            a_draw: packing.particles[c.a].draw,
            b: c.b,
            b_draw: match c.b {
                ContactTarget::Particle(j) => Some(packing.particles[j].draw),
                _ => None,
            },
            normal: c.normal,
            gap_mm: c.gap,
            normal_force: normal[k],
            tangential_force: tangential[k],
            normal_force_ratio: if mean > 0.0 { normal[k] / mean } else { 0.0 },
            at_limit: limit.binary_search(&k).is_ok(),
        })
        .collect()
}

/// Records a pile that cannot stand: `verdict` with the disks the solver's certificate moves;
/// no forces (zero at every contact).
fn cannot_stand(
    summary: &mut Summary,
    packing: &Packing,
    verdict: String,
    mechanism: Vec<usize>,
) -> (Vec<f64>, Vec<f64>) {
    summary.verdict = verdict + &mechanism_note(packing, &mechanism);
    summary.mechanism = mechanism;
    (vec![0.0; summary.contacts], vec![0.0; summary.contacts])
}

fn wall_note(wall: Option<f64>) -> String {
    wall.map(|w| format!(", floor and walls μ = {}", num(w)))
        .unwrap_or_default()
}

/// `; the certificate moves particle 3 (draw 4), …`.
fn mechanism_note(packing: &Packing, mechanism: &[usize]) -> String {
    if mechanism.is_empty() {
        return String::new();
    }
    format!("; it would move {}", labels(packing, mechanism))
}

/// Up to three disk labels and how many more.
fn labels(packing: &Packing, disks: &[usize]) -> String {
    let mut text = disks
        .iter()
        .take(3)
        .map(|&i| packing.label(i))
        .collect::<Vec<_>>()
        .join(", ");
    if disks.len() > 3 {
        text.push_str(&format!(" and {} more", disks.len() - 3));
    }
    text
}

/// `; 2 lids (resting on one side only): particle …`, or nothing.
fn lid_note(packing: &Packing, lids: &[usize]) -> String {
    if lids.is_empty() {
        return String::new();
    }
    format!(
        "; {} lid{} (resting on one side only): {}",
        lids.len(),
        if lids.len() == 1 { "" } else { "s" },
        labels(packing, lids)
    )
}

fn split_verdict(packing: &Packing, summary: &Summary) -> String {
    let ties = if summary.indeterminate.is_empty() {
        String::new()
    } else {
        format!(
            "; {} disk{} with more supports than needed got the least-norm split",
            summary.indeterminate.len(),
            if summary.indeterminate.len() == 1 {
                ""
            } else {
                "s"
            }
        )
    };
    if summary.feasible {
        return format!(
            "admissible without friction: the deposition-order split needs no pull{ties}"
        );
    }
    let lids = lid_note(packing, &summary.lids);
    let sideways =
        |lead: &str| {
            format!(
            "{lead}{} of {} disks {} a sideways force {} supports cannot give without friction: {}",
            summary.sideways.len(),
            summary.particles,
            if summary.sideways.len() == 1 { "needs" } else { "need" },
            if summary.sideways.len() == 1 { "its" } else { "their" },
            labels(packing, &summary.sideways)
        )
        };
    if summary.tension.is_empty() {
        return format!(
            "cannot stand without friction: {}{}{lids}{ties}",
            sideways(""),
            undefined_note(summary)
        );
    }
    let more = if summary.sideways.is_empty() {
        String::new()
    } else {
        sideways("; ")
    };
    format!(
        "needs a pull without friction at {} of {} disks: {}{more}{}{lids}{ties}",
        summary.tension.len(),
        summary.particles,
        labels(packing, &summary.tension),
        undefined_note(summary)
    )
}

/// `; the split is undefined below them, at 12 disks`, or nothing.
fn undefined_note(summary: &Summary) -> String {
    match summary.undefined.len() {
        0 => String::new(),
        n => format!(
            "; the split is undefined below them, at {n} disk{}",
            if n == 1 { "" } else { "s" }
        ),
    }
}
