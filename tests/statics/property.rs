//! μ* held to an independent bisection on many piles of every strategy: the truth here is a
//! least-violation linear program written apart from the library (its own rows, its own
//! scaling, clarabel called directly), bisected to 1e-4.

use grainpack::analysis::{default_contact_tolerance, detect_contacts};
use grainpack::compare::ensemble::make_packing;
use grainpack::deposition::{StopRule, StrategyKind};
use grainpack::grading::Grading;
use grainpack::packing::{BoxSpec, ContactTarget, Packing};
use grainpack::rng::Seed;
use grainpack::statics::{
    forces, ForceParams, Forces, LEAST_FRICTION_RESOLUTION, MAX_LEAST_FRICTION,
};

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};

/// s* at μ: the least s ≥ 0 with every disk balanced (forces and torque), n ≥ 0 and
/// |t| ≤ μ n + s W̄ at every contact; in units of the mean weight W̄ (infinite when no force set
/// balances the pile), and whether the solver reached its tolerances (not only its reduced ones).
fn least_violation(p: &Packing, mu: f64, tolerance: f64) -> (f64, bool) {
    let contacts = detect_contacts(p, default_contact_tolerance(p)).unwrap();
    let area: Vec<f64> = p.particles.iter().map(|d| d.r * d.r).collect();
    let mean = area.iter().sum::<f64>() / area.len() as f64;
    let k = contacts.len();
    let (nvar, s) = (2 * k + 1, 2 * k);
    let mut rows: Vec<(usize, usize, f64)> = Vec::new();
    let mut rhs = vec![0.0; 3 * p.particles.len()];
    // Disk i's rows: 3i (x), 3i + 1 (y), 3i + 2 (torque over its radius); weights on the right.
    for (i, a) in area.iter().enumerate() {
        rhs[3 * i + 1] = a / mean;
    }
    for (c, contact) in contacts.iter().enumerate() {
        let [nx, ny] = contact.normal;
        // The force on a: n pushes it back along the normal, t along the normal turned +90°.
        for (disk, sign) in std::iter::once((contact.a, 1.0)).chain(match contact.b {
            ContactTarget::Particle(b) => Some((b, -1.0)),
            _ => None,
        }) {
            rows.push((3 * disk, c, -sign * nx));
            rows.push((3 * disk + 1, c, -sign * ny));
            rows.push((3 * disk, k + c, -sign * ny));
            rows.push((3 * disk + 1, k + c, sign * nx));
            // Lever arm r along ±normal, force t along the tangent: torque r·t on both disks.
            rows.push((3 * disk + 2, k + c, 1.0));
        }
    }
    let m_eq = rhs.len();
    let mut m = m_eq;
    for c in 0..k {
        rows.push((m, c, -1.0)); // n ≥ 0
        rows.push((m + 1, k + c, 1.0)); // t − μn − s ≤ 0
        rows.push((m + 1, c, -mu));
        rows.push((m + 1, s, -1.0));
        rows.push((m + 2, k + c, -1.0)); // −t − μn − s ≤ 0
        rows.push((m + 2, c, -mu));
        rows.push((m + 2, s, -1.0));
        m += 3;
    }
    rows.push((m, s, -1.0)); // s ≥ 0
    m += 1;
    rhs.resize(m, 0.0);
    let (ri, ci, v): (Vec<_>, Vec<_>, Vec<_>) = rows.into_iter().fold(
        (vec![], vec![], vec![]),
        |(mut r, mut c, mut v), (a, b, x)| {
            r.push(a);
            c.push(b);
            v.push(x);
            (r, c, v)
        },
    );
    let a = CscMatrix::new_from_triplets(m, nvar, ri, ci, v);
    let mut q = vec![0.0; nvar];
    q[s] = 1.0;
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_feas(tolerance)
        .tol_gap_abs(tolerance)
        .tol_gap_rel(tolerance)
        .max_iter(500)
        .build()
        .unwrap();
    let cones = [ZeroConeT(m_eq), NonnegativeConeT(m - m_eq)];
    let mut solver = DefaultSolver::new(
        &CscMatrix::zeros((nvar, nvar)),
        &q,
        &a,
        &rhs,
        &cones,
        settings,
    )
    .unwrap();
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved => (sol.x[s], true),
        // No force set balances the pile, whatever the friction.
        SolverStatus::PrimalInfeasible => (f64::INFINITY, true),
        // Solved to the reduced tolerances only (seen: s* = 1.3e-8 at μ = 0.5 on a pile that
        // stands from μ = 0.0068 on).
        SolverStatus::AlmostSolved => (sol.x[s], false),
        // Seen on moving piles at an occasional μ; a hair away it solves.
        SolverStatus::NumericalError | SolverStatus::InsufficientProgress => (f64::NAN, false),
        status => panic!("{status:?}"),
    }
}

/// Whether the search's force set balances every disk of `p` within 1e-8 of the mean weight
/// (and 1e-10 of the largest force on the disk, floating point's share) with every normal force
/// non-negative and every tangential one within μ times it: the set itself proves μ* ≤ μ.
fn verified(p: &Packing, f: &Forces, mu: f64) -> bool {
    let n = p.particles.len();
    let mut force = vec![[0.0f64; 2]; n];
    let mut torque = vec![0.0f64; n];
    let mut largest: Vec<f64> = f.disks.iter().map(|d| d.weight).collect();
    for (i, d) in f.disks.iter().enumerate() {
        force[i][1] -= d.weight;
    }
    let mean = f.disks.iter().map(|d| d.weight).sum::<f64>() / n as f64;
    for c in &f.contacts {
        let (nf, t) = (c.normal_force, c.tangential_force);
        if nf < 0.0 || t.abs() > mu * nf * (1.0 + 1e-12) {
            return false;
        }
        let [nx, ny] = c.normal;
        let on_a = [-nf * nx - t * ny, -nf * ny + t * nx];
        let mut add = |i: usize, sign: f64| {
            force[i][0] += sign * on_a[0];
            force[i][1] += sign * on_a[1];
            torque[i] += t;
            largest[i] = largest[i].max(nf.abs()).max(t.abs());
        };
        add(c.a, 1.0);
        if let ContactTarget::Particle(b) = c.b {
            add(b, -1.0);
        }
    }
    (0..n).all(|i| {
        let miss = force[i][0]
            .abs()
            .max(force[i][1].abs())
            .max(torque[i].abs());
        miss <= 1e-8 * mean + 1e-10 * largest[i]
    })
}

/// The truth's bracket [lo, hi] of μ* to 1e-4 (s* above 1e-8 at lo, not at hi), or `None`
/// when the pile does not stand at the search's cap.
fn bisected(p: &Packing) -> Option<(f64, f64)> {
    // s* does not increase with μ: where the solver reaches only its reduced tolerances, the
    // next tries are a hair above μ, and the last answer stands.
    let stands = |mu: f64| {
        let mut value = f64::NAN;
        // To 1e-10 first, then to clarabel's own 1e-8 where that fails (near μ* of a moving
        // pile, numerical errors at every shift).
        'tries: for tolerance in [1e-10, 1e-8] {
            for k in 0..4 {
                let solved;
                (value, solved) = least_violation(p, mu + k as f64 * 1e-5, tolerance);
                if solved {
                    break 'tries;
                }
            }
        }
        assert!(!value.is_nan(), "no solve near μ = {mu}");
        value <= 1e-8
    };
    if stands(0.0) {
        return Some((0.0, 0.0));
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    while !stands(hi) {
        if hi >= MAX_LEAST_FRICTION {
            return None;
        }
        (lo, hi) = (hi, 2.0 * hi);
    }
    while hi - lo > 1e-4 {
        let mid = 0.5 * (lo + hi);
        if stands(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some((lo, hi))
}

/// Holds the search's μ* to the truth on the first 100 piles of `kind` (gradings A, B, C in
/// turn, seeds from 1) that are packings of touching disks, and returns what it compared.
fn holds_on_100_piles(kind: StrategyKind) {
    let params = ForceParams {
        least_friction: true,
        ..ForceParams::default()
    };
    let (mut compared, mut failures, mut none) = (0, Vec::new(), 0);
    let mut truth_missed = Vec::new();
    for seed in 1..=200u64 {
        if compared == 100 {
            break;
        }
        let preset = ["A", "B", "C"][(seed % 3) as usize];
        let grading = Grading::preset(preset).unwrap();
        let mut strategy = kind.build_default().unwrap();
        let p = make_packing(
            &mut strategy,
            &grading,
            Seed::Pcg(seed),
            &BoxSpec::default(),
            &StopRule::default(),
        )
        .unwrap();
        let f = forces(&p, &params).unwrap();
        // A verdict before any solve (an overlap beyond the tolerance, a disk on one off-centre
        // contact) poses no μ* question.
        if f.contacts.is_empty() {
            continue;
        }
        compared += 1;
        let search = f.summary.least_friction.as_ref().map(|l| (l.lower, l.mu));
        let what = format!(
            "{} {preset} seed {seed}: {}",
            kind.label(),
            f.summary.verdict
        );
        match (search, bisected(&p)) {
            (None, None) => none += 1,
            (Some((lower, mu)), Some((lo, hi))) => {
                // Never below the truth, and within the resolution above it. Below it, the
                // search's own set decides: checked here, it proves μ* ≤ its μ, and the
                // truth's solve missed (forces of 10⁵ W̄ in a wedge put its s* at noise).
                let below = mu < lo - 1e-6;
                if below && verified(&p, &f, mu) {
                    truth_missed.push(format!("{what}: search {mu}, truth [{lo}, {hi}]"));
                } else if below || mu > hi + LEAST_FRICTION_RESOLUTION + 1e-6 || lower > hi {
                    failures.push(format!(
                        "{what}: bracket [{lower}, {mu}], truth [{lo}, {hi}]"
                    ));
                }
            }
            (s, t) => failures.push(format!("{what}: search {s:?}, truth {t:?}")),
        }
    }
    assert_eq!(
        compared,
        100,
        "{}: only {compared} piles posed μ*",
        kind.label()
    );
    // The truth's own misses are counted, and few.
    assert!(truth_missed.len() <= 2, "{truth_missed:#?}");
    if !truth_missed.is_empty() {
        eprintln!(
            "{}: the independent solve missed {truth_missed:#?}",
            kind.label()
        );
    }
    assert!(
        failures.is_empty(),
        "{} of 100 {} piles ({none} stand at no μ): {failures:#?}",
        failures.len(),
        kind.label()
    );
}

#[test]
fn mu_star_is_never_below_the_truth_and_within_its_resolution_on_100_rolling_piles() {
    holds_on_100_piles(StrategyKind::Rolling);
}

#[test]
fn mu_star_is_never_below_the_truth_and_within_its_resolution_on_100_envelope_piles() {
    holds_on_100_piles(StrategyKind::Envelope);
}

#[test]
fn mu_star_is_never_below_the_truth_and_within_its_resolution_on_100_rapier_fixed_piles() {
    holds_on_100_piles(StrategyKind::RapierFixed);
}

#[test]
fn mu_star_is_never_below_the_truth_and_within_its_resolution_on_100_rapier_moving_piles() {
    holds_on_100_piles(StrategyKind::RapierDynamic);
}
