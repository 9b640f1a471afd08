//! Whole-pile statics (`grainpack forces`): hand-worked piles with their forces and μ* derived
//! on paper, the verdicts of hopeless inputs, and μ* of rolling packings checked by a second
//! route.

mod cli;
mod phase;
mod property;

use grainpack::io::command_line::flag_message;
use std::f64::consts::PI;

use grainpack::deposition::{deposit, RollingDeposition, StopRule};
use grainpack::draws::DrawSource;
use grainpack::grading::Grading;
use grainpack::packing::{BoxSpec, ContactTarget, Packing};
use grainpack::rng::Seed;
use grainpack::statics::{
    forces, ContactForce, ForceParams, Forces, ProbeObjective, ProbeOutcome, SplitKind,
    GRAVITY_M_S2, LEAST_FRICTION_RESOLUTION, QUARTZ_DENSITY,
};

/// A packing of `disks` (x, y, r) in a box `width` × 200 mm.
pub fn packing_of(width: f64, disks: &[(f64, f64, f64)]) -> Packing {
    crate::common::packing_in(width, 200.0, disks)
}

/// The weight of a quartz disk of radius `r` mm, N per metre of thickness.
fn weight(r: f64) -> f64 {
    QUARTZ_DENSITY * GRAVITY_M_S2 * PI * (r * 1e-3).powi(2)
}

fn assert_close(actual: f64, expected: f64, what: &str) {
    let tolerance = 1e-6 * expected.abs().max(1e-3);
    assert!(
        (actual - expected).abs() <= tolerance,
        "{what}: {actual}, expected {expected}"
    );
}

/// The contact between `a` and `b`.
fn contact(f: &Forces, a: usize, b: ContactTarget) -> &ContactForce {
    f.contacts
        .iter()
        .find(|c| c.a == a && c.b == b)
        .unwrap_or_else(|| panic!("no contact {a}–{b:?} in {:?}", f.contacts))
}

fn frictionless(packing: &Packing) -> Forces {
    forces(packing, &ForceParams::default()).unwrap()
}

fn with_friction(packing: &Packing, mu: f64) -> Forces {
    let params = ForceParams {
        friction: mu,
        ..ForceParams::default()
    };
    forces(packing, &params).unwrap()
}

fn least_friction(packing: &Packing, wall: Option<f64>) -> Forces {
    let params = ForceParams {
        least_friction: true,
        wall_friction: wall,
        ..ForceParams::default()
    };
    forces(packing, &params).unwrap()
}

fn mu_star(f: &Forces) -> f64 {
    f.summary.least_friction.as_ref().expect("μ* searched").mu
}

/// Checks, apart from the library, that `f` balances every disk of `packing` (forces and the
/// torque of the tangential forces) with n ≥ 0 and |t| ≤ μ n: the JSON's own numbers.
fn assert_admissible(packing: &Packing, f: &Forces, mu: f64, wall_mu: f64) {
    let n = packing.particles.len();
    let mut force = vec![[0.0, 0.0]; n];
    let mut torque = vec![0.0; n];
    for (i, d) in f.disks.iter().enumerate() {
        force[i][1] -= d.weight;
    }
    let scale = f.disks.iter().map(|d| d.weight).sum::<f64>() / n as f64;
    for c in &f.contacts {
        let pa = &packing.particles[c.a];
        // The contact point and the total force on a.
        let point = [c.normal[0] * pa.r, c.normal[1] * pa.r];
        let tangent = [-c.normal[1], c.normal[0]];
        let on_a = [
            -c.normal_force * c.normal[0] + c.tangential_force * tangent[0],
            -c.normal_force * c.normal[1] + c.tangential_force * tangent[1],
        ];
        force[c.a][0] += on_a[0];
        force[c.a][1] += on_a[1];
        torque[c.a] += point[0] * on_a[1] - point[1] * on_a[0];
        let limit = match c.b {
            ContactTarget::Particle(b) => {
                let pb = &packing.particles[b];
                let point = [-c.normal[0] * pb.r, -c.normal[1] * pb.r];
                force[b][0] -= on_a[0];
                force[b][1] -= on_a[1];
                torque[b] += point[0] * -on_a[1] - point[1] * -on_a[0];
                mu
            }
            _ => wall_mu,
        };
        assert!(c.normal_force >= -1e-6 * scale, "a pull: {c:?}");
        assert!(
            c.tangential_force.abs() <= limit * c.normal_force + 1e-6 * scale,
            "outside the friction cone μ = {limit}: {c:?}"
        );
    }
    for i in 0..n {
        let r = packing.particles[i].r;
        assert!(
            force[i][0].abs() < 1e-5 * scale
                && force[i][1].abs() < 1e-5 * scale
                && torque[i].abs() < 1e-5 * scale * r,
            "particle {i} is not balanced: force {:?}, torque {}",
            force[i],
            torque[i]
        );
    }
}

#[test]
fn a_disk_on_the_floor_carries_its_weight_on_the_floor_with_and_without_friction() {
    let p = packing_of(100.0, &[(50.0, 10.0, 10.0)]);
    let w = weight(10.0);
    let f = frictionless(&p);
    assert!(f.summary.feasible, "{}", f.summary.verdict);
    assert_close(
        contact(&f, 0, ContactTarget::Floor).normal_force,
        w,
        "floor",
    );
    assert_eq!(f.disks[0].split, Some(SplitKind::Exact));
    assert_close(f.disks[0].load, w, "load");
    let f = with_friction(&p, 0.3);
    assert!(f.summary.feasible);
    let c = contact(&f, 0, ContactTarget::Floor);
    assert_close(c.normal_force, w, "floor at μ 0.3");
    assert!(c.tangential_force.abs() < 1e-9 * w);
    assert_eq!(mu_star(&least_friction(&p, None)), 0.0);
}

/// Two floor disks against the walls, a larger disk on both at 30° from the vertical.
fn symmetric_supports() -> (Packing, f64) {
    let theta = PI / 6.0;
    let (r, big) = (10.0, 20.0);
    let x = (r + big) * theta.sin();
    let y = r + (r + big) * theta.cos();
    let p = packing_of(
        2.0 * r + 2.0 * x,
        &[(r, r, r), (r + 2.0 * x, r, r), (r + x, y, big)],
    );
    (p, theta)
}

#[test]
fn a_disk_on_two_symmetric_supports_pushes_each_with_its_weight_over_twice_the_cosine() {
    let (p, theta) = symmetric_supports();
    let (w, wb) = (weight(20.0), weight(10.0));
    let f = frictionless(&p);
    assert!(f.summary.feasible, "{}", f.summary.verdict);
    for support in [0, 1] {
        let c = contact(&f, support, ContactTarget::Particle(2));
        assert_close(c.normal_force, w / (2.0 * theta.cos()), "on a support");
        assert_close(
            contact(&f, support, ContactTarget::Floor).normal_force,
            wb + w / 2.0,
            "floor",
        );
    }
    for wall in [(0, ContactTarget::Left), (1, ContactTarget::Right)] {
        let c = contact(&f, wall.0, wall.1);
        assert_close(c.normal_force, w * theta.tan() / 2.0, "wall");
    }
    assert!(f.disks.iter().all(|d| d.split == Some(SplitKind::Exact)));
    // The LP route at μ = 0 has the same, unique, answer.
    let params = ForceParams {
        least_friction: true,
        ..ForceParams::default()
    };
    let lp = forces(&p, &params).unwrap();
    assert_eq!(mu_star(&lp), 0.0);
    for (a, b) in f.contacts.iter().zip(&lp.contacts) {
        assert!(
            (a.normal_force - b.normal_force).abs() < 1e-5 * w,
            "{a:?} {b:?}"
        );
    }
}

/// Three equal disks, two touching on the floor and one on both (no walls near).
fn pyramid() -> Packing {
    let r = 10.0;
    packing_of(
        100.0,
        &[
            (40.0, r, r),
            (60.0, r, r),
            (50.0, r + 2.0 * r * (PI / 3.0).sin(), r),
        ],
    )
}

#[test]
fn a_three_disk_pyramid_needs_a_pull_without_friction_and_stands_from_two_minus_root_three() {
    // By hand (docs of the test module's helpers): symmetry leaves the top contacts' normal P
    // and tangential T, the bottom pair's normal Q, the floor's N and F. Balance gives
    // √3 P + T = W, N = 3W/2, F = −T (torque of a bottom disk) and Q = T(1 + √3/2) − P/2 ≥ 0, so
    // T ≥ W(2 − √3)/2 and T/P ≥ 2 − √3 = tan 15°, the least friction (the floor needs less).
    let p = pyramid();
    let f = frictionless(&p);
    assert!(!f.summary.feasible);
    // The second bottom disk needs the first to pull it in; with that pull the first balances.
    assert_eq!(f.summary.tension, vec![1], "{}", f.summary.verdict);
    assert!(f.summary.verdict.contains("needs a pull"));
    let f = least_friction(&p, None);
    let mu = mu_star(&f);
    let expected = 2.0 - 3f64.sqrt();
    assert!(
        mu >= expected - 1e-6 && mu <= expected + LEAST_FRICTION_RESOLUTION + 1e-6,
        "μ* {mu}, expected {expected}"
    );
    assert_admissible(&p, &f, mu, mu);
    // The weak spots are the top's two contacts.
    let limit = &f.summary.least_friction.as_ref().unwrap().limit_contacts;
    assert!(!limit.is_empty());
    for &k in limit {
        assert_eq!(
            f.contacts[k].b,
            ContactTarget::Particle(2),
            "{:?}",
            f.contacts[k]
        );
    }
    assert!(with_friction(&p, 0.28).summary.feasible);
    let low = with_friction(&p, 0.25);
    assert!(!low.summary.feasible);
    assert!(low.summary.verdict.contains("cannot stand at μ = 0.25"));
}

/// A against the left wall on the floor, B against the right wall resting on A at `theta` from
/// the vertical (equal disks); `left_wall: false` moves the box's left wall away.
fn leaning(theta: f64, left_wall: bool) -> Packing {
    let r = 10.0;
    let x0 = if left_wall { r } else { 40.0 };
    let xb = x0 + 2.0 * r * theta.sin();
    packing_of(xb + r, &[(x0, r, r), (xb, r + 2.0 * r * theta.cos(), r)])
}

#[test]
fn a_disk_leaning_on_a_wall_pushes_it_with_its_weight_times_the_tangent() {
    let theta = PI / 6.0;
    let p = leaning(theta, true);
    let w = weight(10.0);
    let f = frictionless(&p);
    assert!(f.summary.feasible, "{}", f.summary.verdict);
    assert_close(
        contact(&f, 0, ContactTarget::Particle(1)).normal_force,
        w / theta.cos(),
        "B on A",
    );
    assert_close(
        contact(&f, 1, ContactTarget::Right).normal_force,
        w * theta.tan(),
        "B on the wall",
    );
    assert_close(
        contact(&f, 0, ContactTarget::Left).normal_force,
        w * theta.tan(),
        "A on the wall",
    );
    assert_close(
        contact(&f, 0, ContactTarget::Floor).normal_force,
        2.0 * w,
        "A on the floor",
    );
    assert_close(
        f.disks[0].load,
        (4.0 * w * w + (w * theta.tan()).powi(2)).sqrt(),
        "A's load",
    );
}

#[test]
fn an_asymmetric_pile_needs_the_friction_derived_by_hand() {
    // B leans on the right wall and rests on A, which stands free on the floor. Three contacts,
    // six unknowns, six equations: the forces are unique. A's torque and horizontal balance give
    // T = −P tan(θ/2) at A–B; B's torque Tw = −T and horizontal balance Nw = P sin θ + T cos θ =
    // P tan(θ/2): the wall contact sits on |t| = n whatever θ, so μ* = 1 with one μ, and
    // μ* = tan(θ/2) between the disks when the wall is rougher (the floor needs less).
    let theta = 40f64.to_radians();
    let p = leaning(theta, false);
    assert!(!frictionless(&p).summary.feasible);
    let f = least_friction(&p, None);
    let mu = mu_star(&f);
    assert!(
        (1.0..=1.0 + LEAST_FRICTION_RESOLUTION + 1e-6).contains(&mu),
        "μ* {mu}"
    );
    assert_admissible(&p, &f, mu, mu);
    let f = least_friction(&p, Some(1.5));
    let mu = mu_star(&f);
    let expected = (theta / 2.0).tan();
    assert!(
        mu >= expected - 1e-6 && mu <= expected + LEAST_FRICTION_RESOLUTION + 1e-6,
        "μ* {mu}, expected tan 20° = {expected}"
    );
    assert_admissible(&p, &f, mu, 1.5);
}

#[test]
fn the_search_finds_the_least_slack_derived_by_hand_and_needs_few_solves_where_it_is_linear() {
    // The asymmetric pile's forces are unique (above), so s*(μ), the least slack by which the
    // cones |t| ≤ μ n + s W miss, is the largest miss of that one set: with h = tan(θ/2) and
    // P = W / (cos θ + h (1 + sin θ)) from B's vertical balance, the wall misses by P h (1 − μ),
    // A–B by P (h − μ), the floor (n = W + P (cos θ + h sin θ), |t| = P h) by less. So
    // s*(μ) = P h (1 − μ) / W with one μ, and P (h − μ) / W between the disks with the wall at
    // 1.5: both linear, so Newton's first step from μ = 0 lands on μ*.
    let theta = 40f64.to_radians();
    let p = leaning(theta, false);
    let h = (theta / 2.0).tan();
    let load = 1.0 / (theta.cos() + h * (1.0 + theta.sin()));
    type Slack = Box<dyn Fn(f64) -> f64>;
    // At μ = 0 with one μ all three contacts miss by P h, a kink where the LP's duals give a
    // slope of the three lines together: one Newton step more.
    let cases: [(Option<f64>, Slack, f64, usize); 2] = [
        (
            None,
            Box::new(move |mu| (load * h * (1.0 - mu)).max(0.0)),
            1.0,
            4,
        ),
        (
            Some(1.5),
            Box::new(move |mu| (load * (h - mu)).max(0.0)),
            h,
            3,
        ),
    ];
    for (wall, slack, expected, solves) in cases {
        let f = least_friction(&p, wall);
        let lf = f.summary.least_friction.as_ref().unwrap();
        let what = format!("walls {wall:?}: {:?}", lf.probes);
        let lp: Vec<_> = lf.probes.iter().filter(|p| p.slack.is_some()).collect();
        for probe in &lp {
            let mu = probe.mu.unwrap();
            let s = probe.slack.unwrap();
            assert!(
                (s - slack(mu)).abs() < 1e-6,
                "s*({mu}) = {s}, by hand {}: {what}",
                slack(mu)
            );
            assert_eq!(
                probe.outcome == ProbeOutcome::Admissible,
                mu >= expected,
                "{what}"
            );
        }
        assert!(
            lf.mu >= expected && lf.mu - LEAST_FRICTION_RESOLUTION <= expected,
            "{what}"
        );
        // μ = 0, Newton's step a quarter resolution short of μ*, the closing probe past it;
        // then the least-squares set at the upper end.
        assert_eq!(lp.len(), solves, "{what}");
        let last = lf.probes.last().unwrap();
        assert_eq!(
            (last.mu, last.objective, last.outcome),
            (
                Some(lf.mu),
                ProbeObjective::LeastSquares,
                ProbeOutcome::Admissible
            ),
            "{what}"
        );
        assert_eq!(f.summary.objective, "least squares of the contact forces");
    }
}

#[test]
fn a_floor_disk_pushed_sideways_needs_friction_not_a_pull() {
    // A stands on the floor alone; B leans on it and on the right wall, pushing A sideways.
    // No pull helps A: its one support pushes straight up, and the push it lacks is sideways.
    let p = leaning(40f64.to_radians(), false);
    let f = frictionless(&p);
    assert!(!f.summary.feasible);
    assert_eq!(f.summary.sideways, vec![0], "{}", f.summary.verdict);
    assert!(f.summary.tension.is_empty(), "{}", f.summary.verdict);
    assert_eq!(f.disks[0].split, Some(SplitKind::Sideways));
    assert_eq!(
        f.summary.verdict,
        "cannot stand without friction: 1 of 2 disks needs a sideways force its supports cannot give without friction: particle 0 (draw 0)"
    );
    // The pyramid's bottom disk is pulled in by its neighbour: a pull, not a sideways force.
    let f = frictionless(&pyramid());
    assert_eq!(f.summary.tension, vec![1]);
    assert!(f.summary.sideways.is_empty());
}

#[test]
fn the_frictionless_split_gives_no_force_below_a_disk_it_cannot_balance() {
    // The pyramid's second bottom disk needs the first to pull it in: the first's load holds
    // that pull, and its floor contact no force of the pile.
    let f = frictionless(&pyramid());
    assert_eq!(f.summary.undefined, vec![0], "{}", f.summary.verdict);
    assert_eq!(f.disks[0].split, Some(SplitKind::Undefined));
    assert_eq!(contact(&f, 0, ContactTarget::Floor).normal_force, 0.0);
    assert!(
        f.summary
            .verdict
            .ends_with("; the split is undefined below them, at 1 disk"),
        "{}",
        f.summary.verdict
    );
    // A deep pile: pulls passed down multiplied layer by layer, to 1.2e22 N/m (the pile weighs
    // 5.8e5) in this one of 3·10⁴ disks, with 20,412 disks "in tension". What the split gives
    // now comes from balanced disks only (measured: 49 in tension, 29,096 below them undefined,
    // the largest force 498 N/m).
    let box_spec = BoxSpec {
        width: 4000.0,
        height: 1e6,
        overfill: 10.0,
    };
    let source =
        DrawSource::new(Grading::preset("A").unwrap(), Seed::Pcg(1), box_spec.width).unwrap();
    let stop = StopRule {
        max_particles: Some(30_000),
        ..StopRule::default()
    };
    let p = deposit(&mut RollingDeposition::default(), &box_spec, source, &stop).unwrap();
    assert_eq!(p.particles.len(), 30_000);
    let f = frictionless(&p);
    let pile: f64 = f.disks.iter().map(|d| d.weight).sum();
    assert!(
        f.summary.largest_normal_force <= 0.01 * pile,
        "{} N/m against the pile's {pile} N/m: {}",
        f.summary.largest_normal_force,
        f.summary.verdict
    );
    assert!(f.summary.tension.len() < 100, "{}", f.summary.verdict);
    assert!(!f.summary.undefined.is_empty());
    for c in &f.contacts {
        let owner = match c.b {
            ContactTarget::Particle(b) => b,
            _ => c.a,
        };
        if f.disks[owner].split == Some(SplitKind::Undefined) {
            assert_eq!(c.normal_force, 0.0, "{c:?}");
        }
    }
}

#[test]
fn a_fixed_wall_friction_holds_in_the_unlimited_probe_of_the_least_friction_search() {
    // A on a frictionless floor has no torque but the A-B contact's tangential force, so that
    // force is 0, and B's push on A has a sideways part nothing balances: no μ between disks
    // holds the pile. With the floor and walls free to take any friction, the probe said it
    // stood, and the search ran to "needs a friction coefficient above 1024".
    let p = leaning(40f64.to_radians(), false);
    let f = least_friction(&p, Some(0.0));
    assert!(!f.summary.feasible);
    assert!(
        f.summary
            .verdict
            .starts_with("infeasible at any μ between disks with the floor and walls at μ = 0: "),
        "{}",
        f.summary.verdict
    );
    assert_eq!(f.summary.least_friction_above, None);
    // A rough floor and walls hold it from tan 20° between the disks on (the hand-derived test).
    assert!(least_friction(&p, Some(1.5)).summary.feasible);
}

#[test]
fn a_wall_friction_without_disk_friction_is_honoured_and_a_pile_standing_without_friction_says_so()
{
    // `--wall-friction 0.5` alone used to run the frictionless split and report 0 at the walls.
    let p = leaning(40f64.to_radians(), false);
    let params = ForceParams {
        wall_friction: Some(0.5),
        ..ForceParams::default()
    };
    let f = forces(&p, &params).unwrap();
    assert_eq!(f.summary.model, grainpack::statics::Model::Coulomb);
    assert_eq!(f.summary.wall_friction, Some(0.5));
    assert_eq!(f.summary.friction, Some(0.0));
    // A's torque still leaves the floor's tangential force 0 (the disks are frictionless).
    assert!(
        f.summary
            .verdict
            .starts_with("cannot stand at μ = 0, floor and walls μ = 0.5"),
        "{}",
        f.summary.verdict
    );
    // A disk on the floor stands without friction: said so, with no bracket "0.000 (inadmissible
    // at 0.000)".
    let one = packing_of(100.0, &[(50.0, 10.0, 10.0)]);
    let f = least_friction(&one, None);
    assert!(f.summary.feasible);
    assert_eq!(
        f.summary.verdict,
        "admissible without friction between disks (μ* = 0): a necessary condition for standing"
    );
    let f = least_friction(&one, Some(0.3));
    assert_eq!(
        f.summary.verdict,
        "admissible without friction between disks (μ* = 0, floor and walls μ = 0.3): a necessary condition for standing"
    );
}

#[test]
fn a_disk_sunk_into_the_floor_or_through_a_wall_gets_the_overlap_verdict_not_forces() {
    for (disks, body, depth) in [
        (vec![(50.0, 5.0, 10.0)], "the floor", "5"),
        (vec![(-5.0, 10.0, 10.0)], "the left wall", "15"),
        (vec![(105.0, 10.0, 10.0)], "the right wall", "15"),
    ] {
        let p = packing_of(100.0, &disks);
        for f in [
            frictionless(&p),
            with_friction(&p, 0.5),
            least_friction(&p, None),
        ] {
            assert!(!f.summary.feasible, "{}", f.summary.verdict);
            let said = format!(
                "not a packing of touching disks: particle 0 (draw 0) and {body} overlap by {depth} mm, more than the contact tolerance "
            );
            assert!(
                f.summary.verdict.starts_with(&said),
                "{}",
                f.summary.verdict
            );
        }
    }
}

#[test]
fn weights_too_small_for_the_solvers_are_refused_naming_the_density_or_the_radius() {
    // 1e-320 kg/m³ made standing piles "cannot stand"; 5e-324 made one that needs a pull
    // "stand". The problem is scale-free: refused, with what gives the verdict instead.
    for density in [1e-320, 5e-324, 1e-300] {
        let params = ForceParams {
            density,
            ..ForceParams::default()
        };
        for p in [pyramid(), leaning(PI / 6.0, true)] {
            let e = flag_message(&forces(&p, &params).unwrap_err());
            assert!(e.starts_with("--density: "), "{density}: {e}");
            assert!(e.contains("any ordinary one gives it"), "{e}");
        }
    }
    // An extreme density whose weights stay normal numbers still runs.
    let params = ForceParams {
        density: 1e-200,
        ..ForceParams::default()
    };
    assert!(forces(&packing_of(100.0, &[(50.0, 1e-3, 1e-3)]), &params).is_ok());
    // Radii of 1e-160 mm weigh 1e-322 N/m at quartz's density: the file is named.
    let tiny = packing_of(1e-158, &[(5e-161, 1e-160, 1e-160)]);
    let e = flag_message(&forces(&tiny, &ForceParams::default()).unwrap_err());
    assert!(
        e.starts_with("FILE: particle 0 (draw 0) of radius 1e-160 mm weighs "),
        "{e}"
    );
}

#[test]
fn a_disk_touching_nothing_is_infeasible_at_any_friction_and_named() {
    let p = packing_of(100.0, &[(30.0, 10.0, 10.0), (70.0, 50.0, 10.0)]);
    for f in [
        frictionless(&p),
        with_friction(&p, 0.5),
        least_friction(&p, None),
    ] {
        assert!(!f.summary.feasible);
        assert_eq!(
            f.summary.verdict,
            "infeasible at any μ: particle 1 (draw 1) has no support"
        );
        assert!(f.contacts.is_empty());
    }
}

#[test]
fn a_disk_on_one_contact_beside_its_centre_is_infeasible_at_any_friction() {
    // On the shoulder of a floor disk, 60° from its top: one force cannot balance weight and
    // torque.
    let a = 60f64.to_radians();
    let p = packing_of(
        100.0,
        &[
            (50.0, 10.0, 10.0),
            (50.0 + 20.0 * a.sin(), 10.0 + 20.0 * a.cos(), 10.0),
        ],
    );
    let f = least_friction(&p, None);
    assert!(!f.summary.feasible);
    assert!(
        f.summary
            .verdict
            .starts_with("infeasible at any μ: particle 1 (draw 1) rests on a single contact"),
        "{}",
        f.summary.verdict
    );
}

#[test]
fn disks_overlapping_beyond_the_tolerance_get_a_verdict_not_forces() {
    let p = packing_of(100.0, &[(50.0, 10.0, 10.0), (50.0, 29.0, 10.0)]);
    let f = with_friction(&p, 0.5);
    assert!(!f.summary.feasible);
    assert!(
        f.summary
            .verdict
            .contains("particle 0 (draw 0) and particle 1 (draw 1) overlap by 1 mm"),
        "{}",
        f.summary.verdict
    );
    assert!(f.summary.largest_normal_force.is_finite());
}

#[test]
fn envelope_lids_resting_on_one_side_only_are_named_as_the_support_check_names_them() {
    let (seed, p, lids) = (1..=20)
        .map(|seed| {
            let p = crate::common::envelope_packing("A", seed);
            let tolerance = grainpack::analysis::default_contact_tolerance(&p);
            let lids: Vec<usize> = grainpack::validate::unsupported_disks(&p, tolerance)
                .iter()
                .filter(|u| u.supports > 0)
                .map(|u| u.particle)
                .collect();
            (seed, p, lids)
        })
        .find(|(_, _, lids)| !lids.is_empty())
        .expect("an envelope packing of A seeds 1-20 has a lid");
    let f = frictionless(&p);
    assert_eq!(f.summary.lids, lids, "A seed {seed}");
    assert!(!f.summary.feasible);
    // A lid on a single contact is hopeless at any μ; one on two is a lid in the split's verdict.
    assert!(
        f.summary.verdict.contains(&p.label(lids[0])),
        "A seed {seed}: {}",
        f.summary.verdict
    );
    assert!(f.summary.verdict.contains("(resting on one side only)"));
    if !f.contacts.is_empty() {
        for &i in &lids {
            // A lid below another unbalanced disk has no split of its own (undefined).
            assert!(
                f.summary.tension.contains(&i) || f.summary.undefined.contains(&i),
                "A seed {seed}: lid {i} not in tension"
            );
        }
    }
}

#[test]
fn a_disk_with_more_supports_than_it_needs_gets_the_least_norm_split_and_says_so() {
    // A floor disk touching both walls: the walls' forces are any equal pair; the least-norm one
    // is zero.
    let p = packing_of(20.0, &[(10.0, 10.0, 10.0)]);
    let f = frictionless(&p);
    assert!(f.summary.feasible);
    assert_eq!(f.summary.indeterminate, vec![0]);
    assert!(
        f.summary.verdict.contains("least-norm split"),
        "{}",
        f.summary.verdict
    );
    assert_close(
        contact(&f, 0, ContactTarget::Floor).normal_force,
        weight(10.0),
        "floor",
    );
    assert_eq!(contact(&f, 0, ContactTarget::Left).normal_force, 0.0);
}

#[test]
fn bad_friction_density_tolerance_and_an_empty_packing_are_refused_naming_the_flag() {
    let p = packing_of(100.0, &[(50.0, 10.0, 10.0)]);
    let cases: [(ForceParams, &str); 6] = [
        (
            ForceParams {
                friction: -0.1,
                ..ForceParams::default()
            },
            "--friction",
        ),
        (
            ForceParams {
                friction: f64::NAN,
                ..ForceParams::default()
            },
            "--friction",
        ),
        (
            ForceParams {
                wall_friction: Some(f64::INFINITY),
                ..ForceParams::default()
            },
            "--wall-friction",
        ),
        (
            ForceParams {
                density: -2650.0,
                ..ForceParams::default()
            },
            "--density",
        ),
        (
            ForceParams {
                density: f64::NAN,
                ..ForceParams::default()
            },
            "--density",
        ),
        (
            ForceParams {
                tolerance: Some(-1.0),
                ..ForceParams::default()
            },
            "--tolerance",
        ),
    ];
    for (params, flag) in cases {
        // The library names the parameter; `flag_message` is what the command line prints.
        let e = flag_message(&forces(&p, &params).unwrap_err());
        assert!(e.starts_with(&format!("{flag}: ")), "{e}");
    }
    let e = flag_message(&forces(&packing_of(100.0, &[]), &ForceParams::default()).unwrap_err());
    assert!(e.contains("the packing has no particles"), "{e}");
}

#[test]
fn a_friction_problem_past_the_solver_limit_is_refused_naming_it_and_frictionless_still_runs() {
    // A square lattice of 360 × 360 touching disks: about 2.6 × 10⁵ contacts.
    let (r, side) = (1.0, 360);
    let disks: Vec<(f64, f64, f64)> = (0..side * side)
        .map(|k| ((k % side) as f64 * 2.0 + r, (k / side) as f64 * 2.0 + r, r))
        .collect();
    let mut p = packing_of(side as f64 * 2.0, &disks);
    p.box_spec.height = side as f64 * 2.0;
    let e = forces(
        &p,
        &ForceParams {
            friction: 0.5,
            ..ForceParams::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(&format!(
            "more than the {} contacts",
            grainpack::statics::MAX_LP_CONTACTS
        )),
        "{e}"
    );
    assert!(frictionless(&p).summary.feasible);
}

#[test]
fn a_solver_stopped_undecided_reports_no_mu_star_but_a_verdict_that_says_so() {
    // One interior-point iteration decides nothing: clarabel stops at its iteration limit,
    // neither solved nor certified infeasible.
    let p = pyramid();
    let params = ForceParams {
        friction: 0.5,
        max_iterations: 1,
        ..ForceParams::default()
    };
    let f = forces(&p, &params).unwrap();
    assert!(!f.summary.feasible, "{}", f.summary.verdict);
    assert!(f.summary.least_friction.is_none());
    assert!(
        f.summary.verdict.starts_with("undecided at μ = 0.5")
            && f.summary.verdict.contains("at most 1 iterations"),
        "{}",
        f.summary.verdict
    );
    assert!(f.contacts.iter().all(|c| c.normal_force == 0.0));
    // The μ* search cannot bracket anything: an error naming the limit from the library, and in
    // the report part a packing without μ* whose verdict says it was undecided.
    let params = ForceParams {
        least_friction: true,
        max_iterations: 1,
        ..ForceParams::default()
    };
    let e = forces(&p, &params).unwrap_err();
    // Typed: the variant names the limit that stopped it, with the limit's value.
    assert!(
        matches!(
            e,
            grainpack::error::Error::Statics(grainpack::error::StaticsLimit::Undecided {
                max_iterations: 1,
                ..
            })
        ),
        "{e}"
    );
    let (least, verdict) =
        grainpack::compare::statics::least_friction_verdict(&p, &params).unwrap();
    assert!(least.is_none());
    assert!(
        verdict.starts_with("undecided: the friction solver stopped undecided"),
        "{verdict}"
    );
    // With its iterations the same search decides.
    let params = ForceParams {
        max_iterations: grainpack::statics::MAX_SOLVER_ITERATIONS,
        ..params
    };
    let (least, _) = grainpack::compare::statics::least_friction_verdict(&p, &params).unwrap();
    assert!(least.unwrap().summary.least_friction.is_some());
    let e = forces(
        &p,
        &ForceParams {
            max_iterations: 0,
            ..ForceParams::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("max_iterations"), "{e}");
}

pub fn rolling_packing(seed: u64) -> Packing {
    rolling_packing_of("A", seed)
}

fn rolling_packing_of(preset: &str, seed: u64) -> Packing {
    let box_spec = BoxSpec::default();
    let grading = Grading::preset(preset).unwrap();
    let source = DrawSource::new(grading, Seed::Pcg(seed), box_spec.width).unwrap();
    deposit(
        &mut RollingDeposition::default(),
        &box_spec,
        source,
        &StopRule::default(),
    )
    .unwrap()
}

#[test]
fn mu_star_of_rolling_packings_of_a_seeds_1_to_6_agrees_with_the_frictionless_split_and_is_admissible(
) {
    for seed in 1..=6 {
        let p = rolling_packing(seed);
        let split = frictionless(&p);
        let f = least_friction(&p, None);
        let what = format!("A seed {seed}: {}", f.summary.verdict);
        assert!(f.summary.feasible, "{what}");
        let lf = f.summary.least_friction.as_ref().unwrap();
        // Route 2: the split needs no pull iff μ* = 0, when every split is the only one.
        if split.summary.indeterminate.is_empty() {
            assert_eq!(
                split.summary.feasible,
                lf.mu == 0.0,
                "{what}; {}",
                split.summary.verdict
            );
        } else if split.summary.feasible {
            assert_eq!(lf.mu, 0.0, "{what}");
        }
        assert!(lf.mu - lf.lower <= LEAST_FRICTION_RESOLUTION, "{what}");
        // The forces at μ* balance every disk inside the cones, checked here from the numbers.
        assert_admissible(&p, &f, lf.mu, lf.mu);
        // And at the lower end they would not: some contact is beyond its cone.
        if lf.mu > 0.0 {
            assert!(!lf.limit_contacts.is_empty(), "{what}");
            let params = ForceParams {
                friction: lf.lower,
                ..ForceParams::default()
            };
            assert!(!forces(&p, &params).unwrap().summary.feasible, "{what}");
        }
    }
}

/// μ* by plain bisection on the fixed-μ admissibility check alone (`--friction μ`): doubling
/// from 1 until it stands, then halving to the resolution; `None` past μ = 1024. Also the
/// number of solves it made.
fn bisected_mu_star(p: &Packing, wall: Option<f64>) -> Option<(f64, usize)> {
    let solves = std::cell::Cell::new(0);
    let stands = |mu: f64| {
        solves.set(solves.get() + 1);
        let params = ForceParams {
            friction: mu,
            wall_friction: wall,
            ..ForceParams::default()
        };
        forces(p, &params).unwrap().summary.feasible
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    while !stands(hi) {
        if hi >= 1024.0 {
            return None;
        }
        (lo, hi) = (hi, 2.0 * hi);
    }
    while hi - lo > LEAST_FRICTION_RESOLUTION {
        let mid = 0.5 * (lo + hi);
        if stands(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some((hi, solves.get()))
}

#[test]
fn the_least_friction_search_finds_the_mu_star_plain_bisection_finds_on_random_piles() {
    // Rolling piles of the three gradings (none stands without friction), walls at μ too or
    // at their own μ; both routes end on brackets of the resolution around the same μ*.
    for (preset, seed, wall) in [
        ("A", 7, None),
        ("A", 8, Some(0.3)),
        ("B", 1, None),
        ("B", 2, Some(0.0)),
        ("C", 1, None),
        ("C", 3, Some(1.0)),
    ] {
        let p = rolling_packing_of(preset, seed);
        let f = least_friction(&p, wall);
        let what = format!(
            "{preset} seed {seed}, walls {wall:?}: {}",
            f.summary.verdict
        );
        let lf = f.summary.least_friction.as_ref().expect(&what);
        let (plain, solves) = bisected_mu_star(&p, wall).expect(&what);
        assert!(lf.mu > 0.0, "{what}");
        assert!(
            (lf.mu - plain).abs() < LEAST_FRICTION_RESOLUTION,
            "{what}: μ* {} by the search, {plain} by plain bisection",
            lf.mu
        );
        assert_admissible(&p, &f, lf.mu, wall.unwrap_or(lf.mu));
        // The probes it reports are the solves it made: no more than plain bisection's and the
        // two it makes first (unlimited friction, none), and one admissible at μ* or above.
        assert!(
            lf.probes.len() <= solves + 2,
            "{what}: {solves}, {:?}",
            lf.probes
        );
        assert!(
            lf.probes.iter().any(
                |p| p.outcome == ProbeOutcome::Admissible && p.mu.is_some_and(|mu| mu >= lf.mu)
            ),
            "{what}: {:?}",
            lf.probes
        );
    }
}

#[test]
fn a_force_set_at_least_friction_marks_no_pull_for_a_normal_force_rounded_below_zero() {
    // The interior point holds n ≥ 0 to its tolerance: a set at μ* may carry a normal force a
    // few 1e-8 N/m below zero (rapier-dynamic A seed 1 of the paper box has one), which is
    // rounding, not the frictionless split's pull.
    let r = 10.0;
    let p = packing_of(
        100.0,
        &[
            (40.0, r, r),
            (60.0, r, r),
            (50.0, r + 2.0 * r * (PI / 3.0).sin(), r),
        ],
    );
    let mut f = least_friction(&p, None);
    f.contacts[0].normal_force = -2e-8;
    let options = grainpack::render::RenderOptions::default();
    let svg = grainpack::render::forces_svg(&p, &f, &options);
    assert!(!svg.contains(r##"stroke="#d22""##), "{svg}");
    assert!(!svg.contains("pull"), "{svg}");
    // The frictionless split's own pulls stay marked.
    let split = frictionless(&p);
    assert!(split.contacts.iter().any(|c| c.normal_force < 0.0));
    assert!(grainpack::render::forces_svg(&p, &split, &options).contains("pull"));
}

#[test]
fn mu_star_is_printed_rounded_up_to_the_resolution_and_the_lower_end_rounded_down() {
    use grainpack::statics::{inadmissible_text, mu_star_text};
    // The pile stands at the printed μ*: an upper end of 0.0004 is not "0.000".
    for (mu, text) in [
        (0.0, "0.000"),
        (0.0004, "0.001"),
        (0.026, "0.026"),
        (1.4282, "1.429"),
    ] {
        assert_eq!(mu_star_text(mu), text, "{mu}");
    }
    for (lower, text) in [(0.0, "0.000"), (0.0259, "0.025"), (0.026, "0.026")] {
        assert_eq!(inadmissible_text(lower), text, "{lower}");
    }
}

#[test]
fn mu_star_of_rolling_a_seed_15_at_a_fine_tolerance_is_not_below_the_least_friction_it_needs() {
    // At --tolerance 1e-7 the search reported μ* = 0.864 on a set that broke three cones
    // (|t|/n = 1.97 on a contact with next to no normal force); the least slack is 7.5e-7 W̄ at
    // 0.8639 and 0 only from 0.8662 on (an independent LP). Its bracket now holds that μ*.
    let p = rolling_packing_of("A", 15);
    let params = ForceParams {
        least_friction: true,
        tolerance: Some(1e-7),
        ..ForceParams::default()
    };
    let f = forces(&p, &params).unwrap();
    let lf = f.summary.least_friction.as_ref().expect("μ* found");
    assert!(
        lf.lower <= 0.8662 && lf.mu >= 0.8661,
        "[{}, {}]: {}",
        lf.lower,
        lf.mu,
        f.summary.verdict
    );
    assert!(lf.mu - lf.lower <= LEAST_FRICTION_RESOLUTION);
    // Every reported contact within its cone exactly: the set was projected onto the cones.
    for c in &f.contacts {
        assert!(c.tangential_force.abs() <= lf.mu * c.normal_force, "{c:?}");
    }
}
