//! Static admissibility with Coulomb friction: is there a set of contact forces that balances
//! every disk (both force components and the torque about its centre) with every normal force
//! non-negative and every tangential force within μ times it?
//!
//! In 2D the friction cone |t| ≤ μ n is the pair of half-planes μn − t ≥ 0, μn + t ≥ 0, so the
//! problem is a linear program. It is solved with `clarabel`'s sparse interior point, with the
//! least-squares objective ½ Σ (n² + t²) (a strictly convex QP: its solution is unique, and it
//! is the admissible set that spreads the load most evenly). Every answer the solver calls
//! feasible is checked here again, equation by equation, before it is believed.

use crate::parameter::{Parameter, Reason};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};

use super::network::Network;
use crate::error::{Error, Result, StaticsLimit};
use crate::packing::ContactTarget;

/// The friction that bounds the tangential forces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Bound {
    /// Coulomb: |t| ≤ μ n, with μ between disks and μ_wall with the floor and the walls.
    Coulomb { particle: f64, wall: f64 },
    /// Any tangential force between disks (rough, non-slipping contacts), and μ `wall` with the
    /// floor and the walls (`None`: any force there too): whether the pile can stand at all.
    Unlimited { wall: Option<f64> },
}

impl Bound {
    /// The bound of contact `c` (`None`: unlimited).
    fn mu(&self, c: &crate::packing::Contact) -> Option<f64> {
        match *self {
            Bound::Coulomb { particle, wall } => Some(match c.b {
                ContactTarget::Particle(_) => particle,
                _ => wall,
            }),
            Bound::Unlimited { wall } => match c.b {
                ContactTarget::Particle(_) => None,
                _ => wall,
            },
        }
    }
}

/// What the solver found.
#[derive(Clone, Debug)]
pub(crate) enum Outcome {
    /// An admissible set, N/m by contact.
    Admissible {
        normal: Vec<f64>,
        tangential: Vec<f64>,
    },
    /// None exists; the disks the infeasibility certificate moves (a mechanism), largest first
    /// (none when the solver's "solved" was not believed). `proven`: the solver's certificate
    /// met its full tolerances (`PrimalInfeasible`); a set not believed, or a certificate to
    /// the reduced tolerances only, is no proof (seen: "almost infeasible" at μ = 1.825 on a
    /// pile that stands from 1.820).
    Inadmissible { mechanism: Vec<usize>, proven: bool },
    /// The solver stopped at its iteration limit or without progress: a problem on the edge of
    /// admissibility (μ within about 1e-3 of μ*) is numerically degenerate.
    Undecided(StaticsLimit),
}

impl Outcome {
    /// The forces, or the error that names the solver's limit when it did not decide.
    pub(crate) fn decided(self) -> Result<Outcome> {
        match self {
            Outcome::Undecided(why) => Err(why.into()),
            other => Ok(other),
        }
    }
}

/// The most contacts a friction problem may have: 10⁴ disks have about 2.5 × 10⁴; the limit
/// keeps the factorisation's memory in the hundreds of MB.
pub const MAX_LP_CONTACTS: usize = 250_000;

/// The most interior-point iterations per solve (they usually take 15–40).
pub const MAX_SOLVER_ITERATIONS: u32 = 200;

/// The longest one solve may take, s of wall time (clarabel's clock): a 10⁴-disk solve takes
/// about 1 s of CPU, but a shared machine can stretch wall time sevenfold.
pub const SOLVER_TIME_LIMIT: f64 = 120.0;

/// The most contacts of a problem solved to 1e-11 (about 2,000 disks); larger ones are solved
/// to clarabel's own 1e-8, which solves of 10⁴ disks reach and 1e-11 they stop short of (a μ*
/// search of 10⁴ disks then proved nothing and ran past 600 s).
pub(crate) const TIGHT_SOLVE_CONTACTS: usize = 5_000;

/// The interior point's feasibility and gap tolerances for a problem of `contacts` contacts:
/// 1e-11 where it reaches them, so that wedged small piles (forces of 10⁹ W̄) certify and prove
/// at the residual tolerance; clarabel's default 1e-8 past [`TIGHT_SOLVE_CONTACTS`].
pub(crate) fn solver_tolerance(contacts: usize) -> f64 {
    if contacts <= TIGHT_SOLVE_CONTACTS {
        1e-11
    } else {
        1e-8
    }
}

/// The balance a solve reaches relative to the largest force on a disk (the interior point's
/// relative tolerance), beyond [`RESIDUAL_TOLERANCE`].
const ROUNDING: f64 = 1e-10;

/// How far, relative to the mean weight, a returned force set, projected onto its friction
/// cones, may miss a disk's balance and still count as admissible (every cone is then met
/// exactly).
pub const RESIDUAL_TOLERANCE: f64 = 1e-8;

/// Refuses a problem larger than [`MAX_LP_CONTACTS`], naming the limit.
pub(crate) fn check_size(network: &Network) -> Result<()> {
    if network.contacts.len() > MAX_LP_CONTACTS {
        return Err(Error::invalid(
            Parameter::Friction,
            Reason::from(format!(
                "the packing has {} contacts, more than the {MAX_LP_CONTACTS} contacts the friction solver takes (about 10^5 disks); use ",
                network.contacts.len()
            ))
            .cite(Parameter::Friction)
            .then(" 0 (the frictionless split has no limit)"),
        ));
    }
    Ok(())
}

/// What a solve minimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Objective {
    /// ½ xᵀ x.
    LeastSquares,
    /// The last variable (the cones' common slack), a linear program.
    LastVariable,
}

/// The balance of every disk as sparse rows A x = b: variables n_k for every contact, then t_k
/// for the contacts with a tangential force; rows fx, fy of each disk, then the torque of those
/// with a tangential force. Forces are in units of the mean weight, which keeps them near 1.
struct Balance {
    t_index: Vec<usize>,
    torque_row: Vec<usize>,
    /// Variables and equality rows.
    vars: usize,
    rows: usize,
    triplets: (Vec<usize>, Vec<usize>, Vec<f64>),
    rhs: Vec<f64>,
    scale: f64,
}

impl Balance {
    fn new(network: &Network, tangential: impl Fn(&crate::packing::Contact) -> bool) -> Balance {
        let nc = network.contacts.len();
        let nd = network.len();
        let scale = network.mean_weight();
        let mut t_index = vec![usize::MAX; nc];
        let mut nv = nc;
        for (k, c) in network.contacts.iter().enumerate() {
            if tangential(c) {
                t_index[k] = nv;
                nv += 1;
            }
        }
        let mut has_torque = vec![false; nd];
        for (k, c) in network.contacts.iter().enumerate() {
            if t_index[k] != usize::MAX {
                has_torque[c.a] = true;
                if let ContactTarget::Particle(b) = c.b {
                    has_torque[b] = true;
                }
            }
        }
        let mut torque_row = vec![usize::MAX; nd];
        let mut rows = 2 * nd;
        for i in 0..nd {
            if has_torque[i] {
                torque_row[i] = rows;
                rows += 1;
            }
        }
        let mut balance = Balance {
            t_index,
            torque_row,
            vars: nv,
            rows,
            triplets: (Vec::new(), Vec::new(), Vec::new()),
            rhs: vec![0.0; rows],
            scale,
        };
        for (k, c) in network.contacts.iter().enumerate() {
            let [nx, ny] = c.normal;
            let tau = [-ny, nx];
            let t = balance.t_index[k];
            // On a: −n ν + t τ; on b: +n ν − t τ. Torque / r: +t on both (the rows are written
            // as A x = b with the weight on the right, so the entries are the forces themselves).
            balance.push(2 * c.a, k, -nx);
            balance.push(2 * c.a + 1, k, -ny);
            if t != usize::MAX {
                balance.push(2 * c.a, t, tau[0]);
                balance.push(2 * c.a + 1, t, tau[1]);
                balance.push(balance.torque_row[c.a], t, 1.0);
            }
            if let ContactTarget::Particle(b) = c.b {
                balance.push(2 * b, k, nx);
                balance.push(2 * b + 1, k, ny);
                if t != usize::MAX {
                    balance.push(2 * b, t, -tau[0]);
                    balance.push(2 * b + 1, t, -tau[1]);
                    balance.push(balance.torque_row[b], t, 1.0);
                }
            }
        }
        for (i, w) in network.weights.iter().enumerate() {
            balance.rhs[2 * i + 1] = w / scale;
        }
        balance
    }

    fn push(&mut self, row: usize, column: usize, value: f64) {
        self.triplets.0.push(row);
        self.triplets.1.push(column);
        self.triplets.2.push(value);
    }

    /// The contact forces of solution `x`, N/m by contact: normal, then tangential (0 where a
    /// contact has none). n ≥ 0 holds to the solver's tolerance: a normal force of −1e-8 N/m
    /// is its rounding, not a pull, and is reported as none.
    fn forces(&self, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let normal = x[..self.t_index.len()]
            .iter()
            .map(|n| (n * self.scale).max(0.0))
            .collect();
        let tangential = self
            .t_index
            .iter()
            .map(|&t| {
                if t == usize::MAX {
                    0.0
                } else {
                    x[t] * self.scale
                }
            })
            .collect();
        (normal, tangential)
    }

    /// Solves with the inequality rows pushed after the equalities (`m` rows in all, A x + s =
    /// b with s ≥ 0) for `objective`; the rows are used up.
    fn solve(
        &mut self,
        m: usize,
        objective: Objective,
        max_iterations: u32,
    ) -> Result<clarabel::solver::DefaultSolution<f64>> {
        let (ri, ci, vals) = std::mem::take(&mut self.triplets);
        let mut rhs = std::mem::take(&mut self.rhs);
        rhs.resize(m, 0.0);
        let (p, q) = match objective {
            Objective::LeastSquares => (CscMatrix::identity(self.vars), vec![0.0; self.vars]),
            Objective::LastVariable => {
                let mut q = vec![0.0; self.vars];
                q[self.vars - 1] = 1.0;
                (CscMatrix::zeros((self.vars, self.vars)), q)
            }
        };
        let a = CscMatrix::new_from_triplets(m, self.vars, ri, ci, vals);
        let cones = [ZeroConeT(self.rows), NonnegativeConeT(m - self.rows)];
        let tolerance = solver_tolerance(self.t_index.len());
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_feas(tolerance)
            .tol_gap_abs(tolerance)
            .tol_gap_rel(tolerance)
            .max_iter(max_iterations)
            .time_limit(SOLVER_TIME_LIMIT)
            .build()
            .expect("the settings are valid");
        let mut solver = DefaultSolver::new(&p, &q, &a, &rhs, &cones, settings)
            .map_err(|e| StaticsLimit::Refused(e.to_string()))?;
        solver.solve();
        Ok(solver.solution)
    }
}

/// Solves the admissibility problem of `network` under `bound`, in at most `max_iterations`
/// interior-point iterations; also returns the iterations taken.
pub(crate) fn solve(
    network: &Network,
    bound: Bound,
    max_iterations: u32,
) -> Result<(Outcome, u32)> {
    check_size(network)?;
    let nc = network.contacts.len();
    let nd = network.len();
    let mut balance = Balance::new(network, |c| bound.mu(c).is_none_or(|mu| mu > 0.0));
    let m_eq = balance.rows;
    // Inequalities (A x + s = 0, s ≥ 0): −n ≥ … for frictionless contacts, the two cone
    // half-planes for Coulomb ones, n ≥ 0 alone for unlimited ones.
    let mut row = m_eq;
    for (k, c) in network.contacts.iter().enumerate() {
        let t = balance.t_index[k];
        match bound.mu(c) {
            Some(mu) if t != usize::MAX => {
                balance.push(row, k, -mu);
                balance.push(row, t, 1.0);
                balance.push(row + 1, k, -mu);
                balance.push(row + 1, t, -1.0);
                row += 2;
            }
            _ => {
                balance.push(row, k, -1.0);
                row += 1;
            }
        }
    }
    let solution = &balance.solve(row, Objective::LeastSquares, max_iterations)?;
    let outcome = match solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let (normal, tangential) = balance.forces(&solution.x);
            match certified(network, bound, &normal, &tangential) {
                Some((normal, tangential)) => Outcome::Admissible { normal, tangential },
                // Near μ*, the solver's "solved" may be only nearly admissible: not believed.
                None => Outcome::Inadmissible {
                    mechanism: Vec::new(),
                    proven: false,
                },
            }
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Outcome::Inadmissible {
                mechanism: mechanism(&solution.z[..m_eq], nd, &balance.torque_row),
                proven: solution.status == SolverStatus::PrimalInfeasible,
            }
        }
        status => Outcome::Undecided(stopped(status, max_iterations, nc)?),
    };
    Ok((outcome, solution.iterations))
}

/// A solve that stopped without an answer (`status`, neither solved nor infeasible): past
/// [`SOLVER_TIME_LIMIT`], an error; else undecided, at most `max_iterations` iterations.
fn stopped(status: SolverStatus, max_iterations: u32, contacts: usize) -> Result<StaticsLimit> {
    match status {
        SolverStatus::MaxTime => Err(StaticsLimit::SolveTime {
            seconds: SOLVER_TIME_LIMIT,
            contacts,
        }
        .into()),
        status => Ok(StaticsLimit::Undecided {
            status: format!("{status:?}"),
            max_iterations,
            contacts,
        }),
    }
}

/// What the least-slack linear program found at one μ.
#[derive(Clone, Debug)]
pub(crate) enum Slack {
    Solved(SlackSet),
    /// The solver stopped at its iteration limit or without progress.
    Undecided(StaticsLimit),
}

/// The optimum of LP(μ), [`least_slack`].
#[derive(Clone, Debug)]
pub(crate) struct SlackSet {
    /// s*, the solver's primal value, in units of the mean weight.
    pub slack: f64,
    /// The dual objective, a lower bound on s* (weak duality): well above the residual
    /// tolerance, it proves the pile inadmissible at this μ.
    pub proven: f64,
    /// ds*/dμ (≤ 0): −Σ (z⁺ + z⁻) n over the contacts whose μ is the searched one, z± the duals
    /// of their two cone rows (the derivative of the Lagrangian in μ at the optimum).
    pub slope: f64,
    /// The optimal force set, N/m by contact: within s* W̄ of every cone.
    pub normal: Vec<f64>,
    pub tangential: Vec<f64>,
}

/// LP(μ), the relaxation that is always feasible when the pile stands with unlimited friction:
/// minimise s subject to every disk's balance, n ≥ 0, |t| ≤ μ_c n + s W̄ at every contact
/// (μ_c = `particle` between disks, `wall` with the floor and walls, or `particle` too when
/// `None`; W̄ the mean weight, the solver's force scale) and s ≥ 0, which keeps a self-stress
/// from driving s below zero. s*(μ) = 0 iff the pile is admissible at μ, and it never increases
/// with μ; the solver never has to prove infeasibility, the problem that makes solves near μ*
/// slow. Also returns the iterations taken.
///
/// The balance is exact here: a contact that may carry next to no normal force but must carry a
/// tangential one of 10⁻⁶ W̄ holds s* at that level over a range of μ, where the pile is not
/// admissible however small that force ([`certified`] holds every cone exactly; an absolute
/// margin of 10⁻⁶ W̄ once let such piles pass, below their μ*). Relaxing the balance too (s*
/// the least violation of any kind) was tried: near the tolerance
/// the solver's answers were noise at 10⁻⁷ (its residuals scale with the forces, ~100 W̄ deep
/// in a pile) and cost 30–40 iterations a solve.
pub(crate) fn least_slack(
    network: &Network,
    particle: f64,
    wall: Option<f64>,
    max_iterations: u32,
) -> Result<(Slack, u32)> {
    check_size(network)?;
    let nc = network.contacts.len();
    let bound = Bound::Coulomb {
        particle,
        wall: wall.unwrap_or(particle),
    };
    let mut balance = Balance::new(network, |_| true);
    let m_eq = balance.rows;
    let s = balance.vars;
    balance.vars += 1;
    // A x + slack = 0: −n ≥ 0, then μ n ∓ t + s ≥ 0, then s ≥ 0 (pushed after the cones).
    let mut row = m_eq;
    for k in 0..nc {
        balance.push(row, k, -1.0);
        row += 1;
    }
    let cones = row;
    for (k, c) in network.contacts.iter().enumerate() {
        let (t, mu) = (balance.t_index[k], bound.mu(c).expect("a Coulomb bound"));
        for sign in [1.0, -1.0] {
            balance.push(row, k, -mu);
            balance.push(row, t, sign);
            balance.push(row, s, -1.0);
            row += 1;
        }
    }
    balance.push(row, s, -1.0);
    row += 1;
    let solution = balance.solve(row, Objective::LastVariable, max_iterations)?;
    let outcome = match solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let x = &solution.x;
            let searched = |c: &crate::packing::Contact| {
                wall.is_none() || matches!(c.b, ContactTarget::Particle(_))
            };
            let slope = -network
                .contacts
                .iter()
                .enumerate()
                .filter(|(_, c)| searched(c))
                .map(|(k, _)| (solution.z[cones + 2 * k] + solution.z[cones + 2 * k + 1]) * x[k])
                .sum::<f64>();
            let (normal, tangential) = balance.forces(x);
            Slack::Solved(SlackSet {
                slack: x[s],
                // Only a solve to the full tolerances bounds s* by its dual: one that reached
                // only the reduced ones returned s* = 0.99 where the pile stands (envelope C
                // seed 83 at μ = 1.82), a false proof.
                proven: if solution.status == SolverStatus::Solved {
                    solution.obj_val_dual
                } else {
                    0.0
                },
                slope,
                normal,
                tangential,
            })
        }
        status => Slack::Undecided(stopped(status, max_iterations, nc)?),
    };
    Ok((outcome, solution.iterations))
}

/// The disks an infeasibility certificate moves: y on the equilibrium rows is a virtual motion
/// of the disks that every admissible force set would have to do negative work along. Disks with
/// at least a tenth of the largest motion, largest first.
fn mechanism(y: &[f64], disks: usize, torque_row: &[usize]) -> Vec<usize> {
    let size: Vec<f64> = (0..disks)
        .map(|i| {
            let r = torque_row[i];
            let spin = if r == usize::MAX { 0.0 } else { y[r] };
            y[2 * i].hypot(y[2 * i + 1]).hypot(spin)
        })
        .collect();
    let most = size.iter().copied().fold(0.0, f64::max);
    if most <= 0.0 {
        return Vec::new();
    }
    let mut moved: Vec<usize> = (0..disks).filter(|&i| size[i] >= 0.1 * most).collect();
    moved.sort_by(|&a, &b| size[b].total_cmp(&size[a]));
    moved
}

/// The force set projected onto the cones of `bound` (n ≥ 0, |t| ≤ μ n, each met exactly), if
/// that set still balances every disk within [`RESIDUAL_TOLERANCE`] of the mean weight; `None`
/// otherwise. An accepted set is admissible at its μ with no margin on any cone: a margin
/// absolute in force let contacts carrying next to no normal force exceed their cone by any
/// ratio (|t|/n = 1.97 at μ = 0.864), and put μ* below the truth. Projecting moves a set off
/// balance by as much as it missed its cones, which the balance check then sees.
pub(crate) fn certified(
    network: &Network,
    bound: Bound,
    normal: &[f64],
    tangential: &[f64],
) -> Option<(Vec<f64>, Vec<f64>)> {
    let n: Vec<f64> = normal.iter().map(|&n| n.max(0.0)).collect();
    let mut t = tangential.to_vec();
    for (k, c) in network.contacts.iter().enumerate() {
        if let Some(mu) = bound.mu(c) {
            let limit = mu * n[k];
            t[k] = t[k].clamp(-limit, limit);
        }
    }
    balanced(network, &n, &t).then_some((n, t))
}

/// Whether `normal` and `tangential` balance every disk (force and torque / radius) within
/// [`RESIDUAL_TOLERANCE`] of the mean weight, and [`ROUNDING`] of the largest force on that disk
/// besides: the solver misses balance by about that much, and a wedged disk may carry 10⁹ W̄
/// while its neighbours carry W̄. Written apart from the solver's matrices, so that it checks
/// them too.
fn balanced(network: &Network, normal: &[f64], tangential: &[f64]) -> bool {
    let nd = network.len();
    let mut force: Vec<[f64; 2]> = network.weights.iter().map(|&w| [0.0, -w]).collect();
    let mut torque = vec![0.0; nd];
    let mut largest = network.weights.clone();
    for (k, c) in network.contacts.iter().enumerate() {
        let (n, t) = (normal[k], tangential[k]);
        let [nx, ny] = c.normal;
        let f = [-n * nx - t * ny, -n * ny + t * nx];
        let size = n.abs().max(t.abs());
        force[c.a][0] += f[0];
        force[c.a][1] += f[1];
        torque[c.a] += t;
        largest[c.a] = largest[c.a].max(size);
        if let ContactTarget::Particle(b) = c.b {
            force[b][0] -= f[0];
            force[b][1] -= f[1];
            torque[b] += t;
            largest[b] = largest[b].max(size);
        }
    }
    let tolerance = RESIDUAL_TOLERANCE * network.mean_weight();
    (0..nd).all(|i| {
        let miss = force[i][0]
            .abs()
            .max(force[i][1].abs())
            .max(torque[i].abs());
        miss <= tolerance + ROUNDING * largest[i]
    })
}
