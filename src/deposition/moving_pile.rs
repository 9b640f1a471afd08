//! The moving pile (`--method rapier --pile dynamic`): every deposited disk stays a rapier body
//! and the pile may rearrange under each new disk, the one strategy that tests the paper's
//! assumption 1 (deposited disks never move, §2.2) instead of making it.
//!
//! A type of its own, beside the fixed-pile [`RigidBodyDeposition`](super::RigidBodyDeposition),
//! so that the fixed-pile strategies cannot move the pile they are asked about. It records, per
//! disk, where it first came to rest ([`MovingPileDeposition::first_rest`]), so that a caller
//! can tell how far each disk moved after deposition
//! ([`MovingPileDeposition::displacements`]).
//!
//! ## Which disks are simulated
//! With [`RigidBodyParams::wake_threshold`] τ = 0 every disk of the pile is a body of one world
//! of the whole box and every one is simulated until the whole pile is at rest: the reference,
//! whose cost per disk grows as the pile (10³ disks took over 15 CPU minutes). With τ > 0 (the
//! default [`DEFAULT_WAKE_THRESHOLD`](crate::physics::DEFAULT_WAKE_THRESHOLD)) the pile sleeps
//! and only an **awake set** is simulated: the new disk, and the pile disks it disturbs. Each
//! stretch is a local world (as the fixed pile's, [`RigidBodyDeposition`](super::RigidBodyDeposition)):
//! a square around the awake set holding the awake disks as dynamic bodies and the sleeping
//! disks that reach into it as fixed colliders, rebuilt when an awake disk nears its edge. When
//! the awake set is quiet, each sleeping disk it touches is tested: if the normal contact forces
//! on it from awake disks have changed since the pile last came to rest by Σ|ΔF| > τ·m·g (m its
//! mass, g gravity; a contact that opened counts its whole former force), it wakes and the
//! simulation goes on, so that a disturbance spreads from disk to disk as far as it is felt. A
//! force that grew (a push, an added load) always counts; one from a woken pile disk that fell
//! counts only once the gap between the two has opened by more than `WAKE_DISTANCE` (0.005
//! mm), because a sleeping disk is a fixed body, and one resting on a woken disk no longer weighs
//! on it: the force between them falls to about 0 though the support is where it was. For the
//! same reason such a fall is not recorded as the force the sleeping disk rests under.
//! A disk that nothing disturbs is never simulated again, and a new disk costs what its awake
//! set holds, not the pile.
//!
//! ## When a settle ends
//! Every awake disk is **calm** after a settle window of tests (every 8 steps) slower than
//! [`RigidBodyParams::sleep_speed`] (default [`DEFAULT_SLEEP_SPEED`](crate::deposition::DEFAULT_SLEEP_SPEED),
//! 0.5 mm/s) with the normal forces on it from pile disks within τ·m·g of those at its first calm
//! test. A group of awake disks in contact with one another and with no other awake disk goes
//! back to sleep, where it is, once all of it is calm; the new disk's group stays awake. A
//! settle ends when the awake set is quiet (the settle test of every rigid-body strategy) or all
//! calm, and wakes no one. Without it, a wide frictionless pile that creeps as a whole at
//! 0.01–0.3 mm/s (under the quiet test's speed, over its 0.002 mm per window) held every
//! settle open, each costing the whole pile × thousands of steps. The price: a disk creeping
//! slower than the sleep speed under a steady load is stopped where it is until a later disk
//! disturbs it, a modelling choice whose measured effect `docs/moving-pile.md` gives (none on the
//! paper's box: all 120 packings there are the same with the sleep speed 0). Two things the reference does that this does not: a sleeping disk
//! does not feel a change below τ·m·g (its soft contacts would have yielded micrometres), and a
//! disk discarded by the stop rule leaves the disks it rested on as they were under its load.
//!
//! ## Carrying an added load (opt-in)
//! Most wakes on a wide pile are loads that grew: each new disk's weight is carried down its
//! force chains to the floor and wakes the sleeping disks on the way, so a disk costs what the
//! pile below it holds (150 disks in a 1 m box: 5,309 of 5,444 counted wakes). With
//! [`RigidBodyParams::carry_load`] a sleeping disk whose felt change is over τ·m·g but lost no
//! support stays asleep while it can carry the load as a rigid body where it is: the resultant
//! of its weight, the forces from awake disks (normal, along the centre lines) and those it
//! rests under from sleeping disks above its centre lies, reversed, in the cone of the normals
//! of its supports (its recorded sleeping contacts below its centre, the floor and the walls
//! within `SUPPORT_GAP`, 0.01 mm); in 2D that cone is a sector or the plane, an exact test of
//! a few angles. Normals only: a lone disk on one frictional support rolls (the friction
//! forces must cancel in its moments), so with friction the test is conservative. The cost:
//! the load passes no further, where the reference's soft contacts yield micrometres and its
//! pile below rearranges. Measured (`docs/moving-pile.md`): a 1 m box's cost per disk no
//! longer grows with the pile (10³ disks, the last tenth 0.9–1.3× the first), but on the
//! paper's box the void ratio is 0.02–0.03 higher than the reference's, outside its 95 % CI
//! in all six (grading, μ) groups: the loads that no longer pass down are what compacts the
//! reference's pile; and 10⁴ disks in a 10 m box failed (a woken floor disk pushed through the
//! floor under the column left asleep on it). So it is off by default. Passing each carried load on down, statically,
//! to the disks below (waking the path to the first disk that cannot carry it) restored the
//! paper box's figures and the cost with them (a 300-disk pile: 27 M body steps); not kept.
//!
//! ## References
//! Konishi (1971) §2.2 (assumption 1); `docs/rapier.md` (rapier2d 0.36 facts).

use std::collections::HashMap;

use rapier2d::prelude::{ColliderHandle, RigidBodyHandle};

use super::driver::RunPile;
use super::rigid_body::escaped;
use super::{Pile, Rest, Work};
use crate::error::{DepositionFailure, Error, Result};
use crate::geometry::{Disk, Point};
use crate::packing::BoxSpec;
use crate::physics::{
    PileMode, Quiet, RigidBodyParams, Stop, World, DEFAULT_SLEEP_SPEED, DEFAULT_WAKE_THRESHOLD,
    GRAVITY_MM_S2,
};
use crate::Mm;

/// The moving pile: rapier2d with every deposited disk a dynamic body (`--method rapier --pile
/// dynamic`, [`StrategyKind::RapierDynamic`](super::StrategyKind::RapierDynamic)).
///
/// ```
/// use grainpack::prelude::*;
///
/// let draws = DrawSource::new(Grading::preset("A").unwrap(), Seed::Pcg(1), 250.0)?;
/// let mut moving = MovingPileDeposition::new(RigidBodyParams::default())?;
/// let stop = StopRule { max_particles: Some(10), ..StopRule::default() };
/// let packing = deposit(&mut moving, &BoxSpec::default(), draws, &stop)?;
/// // Where each disk first came to rest, and how far it moved after.
/// assert_eq!(moving.first_rest().len(), packing.particles.len());
/// assert_eq!(moving.displacements().len(), packing.particles.len());
/// # Ok::<(), grainpack::Error>(())
/// ```
pub struct MovingPileDeposition {
    params: RigidBodyParams,
    /// The reference's world (τ = 0), every kept disk a body in it (`bodies`, in pile order).
    world: Option<World>,
    bodies: Vec<RigidBodyHandle>,
    /// The kept disks where they are now (the release height reads it).
    pile: Pile,
    /// Where the disk the last `settle` placed came to rest and what it left, until the driver
    /// keeps or discards it.
    pending: Option<(Rest, Pending)>,
    /// Where each disk of the pile first came to rest, in pile order.
    first_rest: Vec<Rest>,
    /// For the awake-set pile (τ > 0), per pile disk: the normal force on it from each pile
    /// disk it touched when it was last simulated, (other disk, force in mass·mm/s²).
    contacts: Vec<Contacts>,
    /// Per pile disk, in how many later disks' settles it was simulated again.
    wakes: Vec<usize>,
}

/// The disk the last `settle` placed.
enum Pending {
    /// Its body in the reference's world.
    Body(RigidBodyHandle),
    /// Its normal forces from the pile disks it touches (awake-set pile).
    Contacts(Vec<(usize, f64)>),
}

/// The index a new disk has before it is kept.
const NEW: usize = usize::MAX;

/// Normal contact forces on a disk: (pile index of the other disk, force in mass·mm/s²).
type Contacts = Vec<(usize, f64)>;

/// An awake disk: its pile index ([`NEW`] for the new disk), where it is, where it woke, how it
/// moves, and how many wake tests in a row it has been calm (slow under a steady load, from
/// `calm_load`).
#[derive(Clone)]
struct Awake {
    index: usize,
    disk: Disk,
    woke_at: (Mm, Mm),
    velocity: (f64, f64),
    spin: f64,
    calm: usize,
    calm_load: Contacts,
}

impl Awake {
    /// Disk `index` awake at rest at `disk`.
    fn at(index: usize, disk: Disk) -> Self {
        Awake {
            index,
            disk,
            woke_at: (disk.x, disk.y),
            velocity: (0.0, 0.0),
            spin: 0.0,
            calm: 0,
            calm_load: Vec::new(),
        }
    }

    /// Whether its gap to the sleeping disk `s` has opened since it woke by more than
    /// [`WAKE_DISTANCE`]: whether `s`'s support from it moved away.
    fn left(&self, s: &Disk) -> bool {
        let gap = |(x, y): (Mm, Mm)| (x - s.x).hypot(y - s.y);
        gap((self.disk.x, self.disk.y)) - gap(self.woke_at) > WAKE_DISTANCE
    }
}

/// How far the gap between a woken pile disk and a sleeping disk it touches must open before a
/// fall in the force between them counts as a disturbance of the sleeping one, mm: rapier's allowed contact error (0.005 mm at
/// `length_unit` 1, `docs/rapier.md`), the depth to which the solver leaves a contact
/// unresolved, so that a support that moved away less is, to the solver, where it was.
pub(crate) const WAKE_DISTANCE: Mm = 0.005;

/// A disk's weight m·g (density 1, as its body), mass·mm/s².
fn weight(r: Mm) -> f64 {
    std::f64::consts::PI * r * r * GRAVITY_MM_S2
}

/// What the awake disks do to one sleeping disk `s` in a wake test: the felt change of its
/// forces (Σ|ΔF|), whether a felt one fell (a support left), the resultant of the forces on it
/// from awake disks.
struct Touch {
    s: usize,
    change: f64,
    left: bool,
    load: (f64, f64),
}

impl Touch {
    fn new(s: usize) -> Self {
        Touch {
            s,
            change: 0.0,
            left: false,
            load: (0.0, 0.0),
        }
    }
}

/// How close a sleeping disk must be to the floor or a wall for it to count as a support in the
/// load test (`carries`), mm: twice [`WAKE_DISTANCE`], rapier's allowed contact error, the
/// floor and wall contacts not being among the recorded pile contacts.
pub(crate) const SUPPORT_GAP: Mm = 2.0 * WAKE_DISTANCE;

/// How far, rad, a direction may lie outside the cone of the generators and still count as in
/// it (a disk on the floor alone carries its own weight, exactly along the floor's normal).
const CONE_SLACK: f64 = 1e-9;

/// Whether direction `d` is a non-negative combination of the unit vectors `generators` (their
/// conic hull, in 2D the union of the cones of pairs): `d` along one of them, or between the
/// nearest on each side of it when these are less than π apart. No generators hold only 0.
pub(crate) fn within_cone(generators: &[(f64, f64)], d: (f64, f64)) -> bool {
    use std::f64::consts::PI;
    if d.0 == 0.0 && d.1 == 0.0 {
        return true;
    }
    let phi = d.1.atan2(d.0);
    let (mut left, mut right) = (f64::INFINITY, f64::NEG_INFINITY);
    for g in generators {
        // The angle from d to g in (-π, π].
        let mut delta = g.1.atan2(g.0) - phi;
        if delta > PI {
            delta -= 2.0 * PI;
        } else if delta <= -PI {
            delta += 2.0 * PI;
        }
        if delta.abs() <= CONE_SLACK {
            return true;
        }
        if delta > 0.0 {
            left = left.min(delta);
        } else {
            right = right.max(delta);
        }
    }
    left - right < PI - CONE_SLACK
}

/// The forces (other disk, force) on one disk `before` and `now`, per contact either has:
/// (other disk, force before, force now), 0 where it had no contact.
fn force_pairs<'a>(
    before: &'a [(usize, f64)],
    now: &'a [(usize, f64)],
) -> impl Iterator<Item = (usize, f64, f64)> + 'a {
    let was = |s: usize| before.iter().find(|c| c.0 == s).map_or(0.0, |c| c.1);
    let closed = now.iter().map(move |&(s, f)| (s, was(s), f));
    let opened = before
        .iter()
        .filter(|c| !now.iter().any(|n| n.0 == c.0))
        .map(|&(s, f)| (s, f, 0.0));
    closed.chain(opened)
}

/// How far the forces `now` are from `before`, Σ|ΔF| over the disks either touches.
fn load_change(before: &[(usize, f64)], now: &[(usize, f64)]) -> f64 {
    force_pairs(before, now)
        .map(|(_, f0, f1)| (f1 - f0).abs())
        .sum()
}

/// A local world of the awake-set pile: the awake disks' bodies (in the awake set's order), the
/// sleeping disks' by pile index, and each disk collider's pile index.
struct Frame {
    world: World,
    awake: Vec<RigidBodyHandle>,
    asleep: HashMap<usize, RigidBodyHandle>,
    index: HashMap<ColliderHandle, usize>,
}

/// The awake set is tested for disks it disturbs every this many steps, moving or quiet: a
/// disturbance then spreads while the disks move, as it does in the reference, instead of one
/// ring of disks per quiet window.
const WAKE_TEST_EVERY: usize = 8;

/// How far beyond its radius an awake disk must stay inside its local world, mm (as the fixed
/// pile's falling disk).
const FRAME_MARGIN: Mm = 5.0;

impl MovingPileDeposition {
    /// The moving pile with the rigid-body settings `params`; their `pile` is recorded as
    /// `dynamic` whatever it was, and their `wake_threshold` as
    /// [`DEFAULT_WAKE_THRESHOLD`](crate::physics::DEFAULT_WAKE_THRESHOLD) when not given.
    pub fn new(params: RigidBodyParams) -> Result<Self> {
        let params = RigidBodyParams {
            pile: PileMode::Dynamic,
            wake_threshold: Some(params.wake_threshold.unwrap_or(DEFAULT_WAKE_THRESHOLD)),
            sleep_speed: Some(params.sleep_speed.unwrap_or(DEFAULT_SLEEP_SPEED)),
            ..params
        };
        params.validate()?;
        Ok(MovingPileDeposition {
            params,
            world: None,
            bodies: Vec::new(),
            pile: Pile::empty(BoxSpec::default()),
            pending: None,
            first_rest: Vec::new(),
            contacts: Vec::new(),
            wakes: Vec::new(),
        })
    }

    /// Its rigid-body parameters.
    pub fn params(&self) -> &RigidBodyParams {
        &self.params
    }

    /// Its parameters, as packing files record them (`run.parameters`).
    pub fn parameters(&self) -> serde_json::Value {
        serde_json::to_value(self.params).expect("plain struct serialises")
    }

    /// The last run's disks, in pile (the packing's particles') order, where they are now.
    pub fn disks(&self) -> &[Disk] {
        self.pile.disks()
    }

    /// Where each disk of the last run's pile first came to rest (what the strategy's settle
    /// step returned for it, the position the stop rule tested), in pile order: the packing's
    /// particles' order after [`deposit`](super::deposit). The packing records where the disks
    /// ended; the two give each disk's displacement after deposition
    /// ([`MovingPileDeposition::displacements`]).
    pub fn first_rest(&self) -> &[Rest] {
        &self.first_rest
    }

    /// How far each disk of the last run's pile is now from where it first came to rest, mm,
    /// in pile order (the packing's particles' order after [`deposit`](super::deposit)).
    pub fn displacements(&self) -> Vec<Mm> {
        super::moved_since_rest(self.pile.disks(), &self.first_rest)
    }

    /// For each disk of the last run's pile, in pile order, in how many later disks' settles it
    /// was simulated again (woken): with τ = 0 every disk is, in every later settle.
    pub fn wakes(&self) -> &[usize] {
        &self.wakes
    }

    fn threshold(&self) -> f64 {
        self.params.wake_threshold.unwrap_or(DEFAULT_WAKE_THRESHOLD)
    }

    fn sleep_speed(&self) -> f64 {
        self.params.sleep_speed.unwrap_or(DEFAULT_SLEEP_SPEED)
    }

    /// Starts a run in `box_spec` on an empty pile (the driver calls it).
    pub(super) fn begin(&mut self, box_spec: BoxSpec) {
        self.world = (self.threshold() == 0.0).then(|| World::new(self.params, box_spec));
        self.bodies.clear();
        self.pile = Pile::empty(box_spec);
        self.pending = None;
        self.first_rest.clear();
        self.contacts.clear();
        self.wakes.clear();
    }

    /// The reference (τ = 0): the new disk `disk` in the world of the whole pile, every body
    /// simulated until all are quiet.
    fn settle_all(&mut self, disk: Disk, drop_x: Mm) -> Result<Rest> {
        let box_spec = self.pile.box_spec;
        let world = self
            .world
            .get_or_insert_with(|| World::new(self.params, box_spec));
        let h = world.add_dynamic(&disk);
        let mut tracked = vec![h];
        tracked.extend(self.bodies.iter().copied());
        let outcome = world.run_until_quiet(&tracked, self.params.max_steps);
        let (settled, steps) = match outcome {
            Ok(ok) => ok,
            Err((i, escape)) => {
                // The world is no longer the pile: the next run starts afresh.
                self.world = None;
                let pile_disk = (i > 0).then(|| i - 1);
                return Err(escaped(disk.r, drop_x, pile_disk, &escape));
            }
        };
        let (x, y) = world.position(h);
        let rest = rest(Point::new(x, y), settled, steps, steps * tracked.len());
        self.pending = Some((rest, Pending::Body(h)));
        self.wakes.iter_mut().for_each(|w| *w += 1);
        Ok(rest)
    }

    /// The awake-set pile (τ > 0): `disk` and the pile disks it disturbs simulated in local
    /// worlds, the rest of the pile asleep, until the awake set is quiet and wakes no one. A
    /// woken pile disk that has been slow under a steady load for a settle window goes back to
    /// sleep ([`RigidBodyParams::sleep_speed`]), so the awake set shrinks to what still moves.
    fn settle_awake(&mut self, disk: Disk, drop_x: Mm) -> Result<Rest> {
        let p = self.params;
        let mut awake = vec![Awake::at(NEW, disk)];
        let mut quiet = Quiet::new(vec![(disk.x, disk.y)]);
        let (mut steps, mut body_steps) = (0, 0);
        // Every pile disk simulated in this settle.
        let mut woken: Vec<usize> = Vec::new();
        // Tests of a settle window's length: a disk slow for this many tests sleeps.
        let calm_tests = p.settle_window.div_ceil(WAKE_TEST_EVERY);
        let (settled, forces) = 'fall: loop {
            let mut frame = self.awake_world(&awake);
            let reach = awake.iter().map(|a| a.disk.r).fold(0.0, f64::max) + FRAME_MARGIN;
            let half = frame_half_side(&awake, self.pile.r_max());
            loop {
                let chunk = WAKE_TEST_EVERY.min(p.max_steps - steps);
                let outcome = frame
                    .world
                    .run(&frame.awake, chunk, &mut quiet, Some((reach, half)))
                    .map_err(|(i, escape)| {
                        let index = awake[i].index;
                        escaped(disk.r, drop_x, (index != NEW).then_some(index), &escape)
                    })?;
                for (a, h) in awake.iter_mut().zip(&frame.awake) {
                    let (x, y) = frame.world.position(*h);
                    a.disk = Disk::new(x, y, a.disk.r);
                    (a.velocity, a.spin) = (frame.world.velocity(*h), frame.world.spin(*h));
                }
                let ran = match outcome {
                    Stop::Quiet(n) | Stop::LeftFrame(n) => n,
                    Stop::StepLimit => chunk,
                };
                steps += ran;
                body_steps += ran * frame.awake.len();
                let is_quiet = match outcome {
                    Stop::Quiet(_) => true,
                    Stop::StepLimit => false,
                    Stop::LeftFrame(_) => {
                        if steps < p.max_steps {
                            continue 'fall;
                        }
                        false
                    }
                };
                let mut forces = self.awake_forces(&frame, &awake);
                let calm = self.put_calm_to_sleep(
                    (&mut frame, &mut awake, &mut forces, &mut quiet),
                    calm_tests,
                );
                let wake = self.disturbed(&awake, &forces);
                let at_rest = (is_quiet || calm) && wake.is_empty();
                if steps >= p.max_steps || at_rest {
                    break 'fall (at_rest, forces);
                }
                if wake.is_empty() {
                    continue;
                }
                // A disk left behind outside this world (a contact that opened) needs a world
                // grown to it; the others wake in place.
                let in_frame = wake.iter().all(|s| frame.asleep.contains_key(s));
                for s in wake {
                    if in_frame {
                        let h = frame.asleep[&s];
                        frame.world.wake(h);
                        frame.awake.push(h);
                    }
                    woken.push(s);
                    awake.push(Awake::at(s, self.pile.disks()[s]));
                }
                // The quiet test afresh, every awake disk anchored where it is.
                quiet = Quiet::new(awake.iter().map(|a| (a.disk.x, a.disk.y)).collect());
                if !in_frame {
                    continue 'fall;
                }
            }
        };
        // The pile disks still awake where they ended, with the forces they rest under; the
        // new disk's wait for the driver.
        let mut new_contacts = Vec::new();
        for (a, now) in awake.iter().zip(forces) {
            if a.index == NEW {
                new_contacts = now;
                continue;
            }
            let now = self.record(a, now, |s| awake.iter().any(|b| b.index == s));
            self.pile.move_disk(a.index, a.disk.centre());
            self.set_contacts(a.index, now);
        }
        woken.sort_unstable();
        woken.dedup();
        for i in woken {
            self.wakes[i] += 1;
        }
        let d = awake[0].disk;
        let rest = rest(d.centre(), settled, steps, body_steps);
        self.pending = Some((rest, Pending::Contacts(new_contacts)));
        Ok(rest)
    }

    /// Counts each awake disk's calm tests (slower than the sleep speed, with the normal forces
    /// on it from pile disks within τ·m·g, Σ|ΔF|, of those at its first calm test), and puts
    /// back to sleep, where they are, the groups of awake disks in contact with one another
    /// and with no other awake disk that have all been calm for `calm_tests` tests: each a
    /// fixed body of `frame`, wakeable in place, with its forces recorded as those it rests
    /// under. Only a whole group sleeps: a fixed body neither weighs on nor passes a push to
    /// the awake disks it touches, which would feel their load change and wake it again. The
    /// new disk's group stays awake (its rest is what the settle returns). Returns whether every
    /// disk still awake, the new one included, has been calm for `calm_tests` tests.
    fn put_calm_to_sleep(
        &mut self,
        (frame, awake, forces, quiet): (
            &mut Frame,
            &mut Vec<Awake>,
            &mut Vec<Contacts>,
            &mut Quiet,
        ),
        calm_tests: usize,
    ) -> bool {
        let v_sleep = self.sleep_speed();
        if v_sleep == 0.0 {
            return false;
        }
        let tau = self.threshold();
        for (a, now) in awake.iter_mut().zip(forces.iter()) {
            let speed = a.velocity.0.hypot(a.velocity.1);
            if speed >= v_sleep {
                a.calm = 0;
            } else if a.calm > 0 && load_change(&a.calm_load, now) <= tau * weight(a.disk.r) {
                a.calm += 1;
            } else {
                (a.calm, a.calm_load) = (1, now.clone());
            }
        }
        // The groups: components of the contacts between awake disks (awake[0] is the new disk).
        let n = awake.len();
        let mut group: Vec<usize> = (0..n).collect();
        fn root(group: &mut [usize], mut i: usize) -> usize {
            while group[i] != i {
                group[i] = group[group[i]];
                i = group[i];
            }
            i
        }
        let at: HashMap<usize, usize> = awake
            .iter()
            .enumerate()
            .map(|(j, a)| (a.index, j))
            .collect();
        for (j, now) in forces.iter().enumerate() {
            for (k, _) in now {
                if let Some(&l) = at.get(k) {
                    let (rj, rl) = (root(&mut group, j), root(&mut group, l));
                    group[rj.max(rl)] = rj.min(rl);
                }
            }
        }
        let mut restless = vec![false; n];
        for (j, a) in awake.iter().enumerate() {
            let r = root(&mut group, j);
            restless[r] |= a.calm < calm_tests;
        }
        let new_group = root(&mut group, 0);
        for j in (1..n).rev() {
            let r = root(&mut group, j);
            if r == new_group || restless[r] {
                continue;
            }
            let a = awake.remove(j);
            let now = self.record(&a, forces.remove(j), |s| at.contains_key(&s));
            let h = frame.awake.remove(j);
            quiet.forget(j);
            frame.world.sleep(h);
            frame.asleep.insert(a.index, h);
            self.pile.move_disk(a.index, a.disk.centre());
            self.set_contacts(a.index, now);
        }
        !restless[new_group]
    }

    /// The sleeping disks the awake disks (`forces`, in `awake` order) disturb, in pile order:
    /// those whose normal forces from awake disks have changed since the pile last came to rest
    /// by more than τ·m·g (Σ|ΔF|, a contact that opened counting its whole former force; each
    /// change judged by [`Self::felt`]); with [`RigidBodyParams::carry_load`], only those that
    /// lost a support (a felt fall) or can no longer carry their load where they are
    /// ([`Self::carries`]).
    fn disturbed(&self, awake: &[Awake], forces: &[Contacts]) -> Vec<usize> {
        let tau = self.threshold();
        let is_awake = |s: usize| awake.iter().any(|a| a.index == s);
        let disks = self.pile.disks();
        let mut touched: Vec<Touch> = Vec::new();
        for (a, now) in awake.iter().zip(forces) {
            for (s, f0, f1) in force_pairs(self.before(a), now) {
                if is_awake(s) {
                    continue;
                }
                let t = match touched.iter().position(|t| t.s == s) {
                    Some(j) => &mut touched[j],
                    None => {
                        touched.push(Touch::new(s));
                        touched.last_mut().expect("just pushed")
                    }
                };
                let felt = self.felt(a, s, f0, f1);
                if felt {
                    t.change += (f1 - f0).abs();
                    t.left |= f1 < f0;
                }
                let d = &disks[s];
                let (dx, dy) = (d.x - a.disk.x, d.y - a.disk.y);
                let l = dx.hypot(dy);
                // An unfelt fall is the fixed body's (see `felt`): the load is what it was.
                let f = if felt { f1 } else { f0 };
                if l > 0.0 {
                    (t.load.0, t.load.1) = (t.load.0 + f * dx / l, t.load.1 + f * dy / l);
                }
            }
        }
        let mut wake: Vec<usize> = touched
            .into_iter()
            .filter(|t| {
                t.change > tau * weight(disks[t.s].r)
                    && (!self.params.carry_load || t.left || !self.carries(t.s, t.load, is_awake))
            })
            .map(|t| t.s)
            .collect();
        wake.sort_unstable();
        wake
    }

    /// Whether sleeping disk `s` can carry, as a rigid body where it is, its weight, the forces
    /// `load` (their resultant, mass·mm/s²) from awake disks and the forces it rests under from
    /// the sleeping disks above its centre: whether the resultant's opposite lies in the cone
    /// the normals of its supports span (the sleeping disks of its recorded contacts below its
    /// centre, and the floor and walls, within [`SUPPORT_GAP`]). Normals only: a frictional
    /// contact's n ± μ·t is no support of a lone disk, which rolls (its moments need the
    /// friction forces to cancel), so with friction the test is conservative. A sleeping disk
    /// above is a load, not a support: it only rests there, and a push lifts it.
    fn carries(&self, s: usize, load: (f64, f64), is_awake: impl Fn(usize) -> bool) -> bool {
        let disks = self.pile.disks();
        let d = disks[s];
        let width = self.pile.box_spec.width;
        let (mut rx, mut ry) = (load.0, load.1 - weight(d.r));
        let mut supports: Vec<(f64, f64)> = Vec::new();
        for &(k, f) in &self.contacts[s] {
            if is_awake(k) {
                continue;
            }
            let o = disks[k];
            let (dx, dy) = (d.x - o.x, d.y - o.y);
            let l = dx.hypot(dy);
            if l == 0.0 {
                continue;
            }
            if o.y < d.y {
                supports.push((dx / l, dy / l));
            } else {
                (rx, ry) = (rx + f * dx / l, ry + f * dy / l);
            }
        }
        if d.y - d.r <= SUPPORT_GAP {
            supports.push((0.0, 1.0));
        }
        if d.x - d.r <= SUPPORT_GAP {
            supports.push((1.0, 0.0));
        }
        if width - d.x - d.r <= SUPPORT_GAP {
            supports.push((-1.0, 0.0));
        }
        within_cone(&supports, (-rx, -ry))
    }

    /// The forces on awake disk `a` when the pile last came to rest (none for the new disk).
    fn before(&self, a: &Awake) -> &[(usize, f64)] {
        match a.index {
            NEW => &[],
            i => &self.contacts[i],
        }
    }

    /// Whether sleeping disk `s` feels the change of the force on it from awake disk `a`, from
    /// `f0` at rest to `f1` now: a force that grew (a push, an added load) always; one that fell
    /// only if `a` is the new disk or its gap to `s` has opened ([`Awake::left`]). Sleeping
    /// disks are fixed bodies: one resting on a woken disk no longer weighs on it, so the force
    /// between them falls to about 0 while the support is where it was. Counting that fall woke
    /// the disk above, whose woken support then woke the disks above it: on a 300-disk pile in
    /// a 1 m box the awake set of the last tenth was the whole pile.
    fn felt(&self, a: &Awake, s: usize, f0: f64, f1: f64) -> bool {
        f1 > f0 || a.index == NEW || a.left(&self.pile.disks()[s])
    }

    /// What to record as the forces `now` on awake disk `a` when it goes to sleep, the awake
    /// disks being `is_awake`: a fall in the force from a sleeping disk that `s` does not feel
    /// ([`Self::felt`]) is the fixed body's, not the pile's, and the force it rested under is
    /// kept. Recording the fall made it a disturbance later, when that disk woke and weighed on
    /// `a` again.
    fn record(&self, a: &Awake, now: Contacts, is_awake: impl Fn(usize) -> bool) -> Contacts {
        if a.index == NEW {
            return now;
        }
        force_pairs(self.before(a), &now)
            .filter_map(|(s, f0, f1)| {
                let kept = !is_awake(s) && !self.felt(a, s, f0, f1);
                let f = if kept { f0 } else { f1 };
                (kept || now.iter().any(|c| c.0 == s)).then_some((s, f))
            })
            .collect()
    }

    /// A local world around the awake set: its disks as dynamic bodies (with their velocities),
    /// the other pile disks that reach into the square asleep (fixed bodies that can be woken
    /// in place).
    fn awake_world(&self, awake: &[Awake]) -> Frame {
        let (x0, x1, y0, y1) = bounds(awake);
        let centre = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let half = frame_half_side(awake, self.pile.r_max());
        let mut world = World::local(self.params, self.pile.box_spec, centre, half);
        let mut index = HashMap::new();
        let mut asleep = HashMap::new();
        self.pile.for_each_near(
            centre.0 - half,
            centre.0 + half,
            centre.1 - half,
            centre.1 + half,
            |i, d| {
                if !awake.iter().any(|a| a.index == i) {
                    let h = world.add_sleeping(d);
                    index.insert(world.collider_of(h), i);
                    asleep.insert(i, h);
                }
            },
        );
        let awake = awake
            .iter()
            .map(|a| {
                let h = world.add_dynamic(&a.disk);
                world.set_velocity(h, a.velocity);
                world.set_spin(h, a.spin);
                index.insert(world.collider_of(h), a.index);
                h
            })
            .collect();
        Frame {
            world,
            awake,
            asleep,
            index,
        }
    }

    /// Each awake disk's normal forces from the pile disks it touches (awake or asleep), by
    /// pile index; the new disk's as [`NEW`].
    fn awake_forces(&self, frame: &Frame, awake: &[Awake]) -> Vec<Contacts> {
        debug_assert_eq!(frame.awake.len(), awake.len());
        frame
            .awake
            .iter()
            .map(|h| {
                frame
                    .world
                    .contact_forces(*h)
                    .into_iter()
                    // Walls and floor are not pile disks: they never wake.
                    .filter_map(|(c, f)| frame.index.get(&c).map(|&i| (i, f)))
                    .collect()
            })
            .collect()
    }

    /// Records `forces` as the forces on pile disk `i` at rest, and on each disk it touches
    /// (equal and opposite), dropping the contacts it no longer has.
    fn set_contacts(&mut self, i: usize, forces: Vec<(usize, f64)>) {
        for (k, _) in std::mem::take(&mut self.contacts[i]) {
            if k != NEW {
                self.contacts[k].retain(|c| c.0 != i);
            }
        }
        for &(k, f) in &forces {
            if k != NEW {
                self.contacts[k].retain(|c| c.0 != i);
                self.contacts[k].push((i, f));
            }
        }
        self.contacts[i] = forces.into_iter().filter(|c| c.0 != NEW).collect();
    }
}

/// The bounding box of the awake disks' centres, (x0, x1, y0, y1).
fn bounds(awake: &[Awake]) -> (Mm, Mm, Mm, Mm) {
    awake.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(x0, x1, y0, y1), a| {
            (
                x0.min(a.disk.x),
                x1.max(a.disk.x),
                y0.min(a.disk.y),
                y1.max(a.disk.y),
            )
        },
    )
}

/// The half-side of the awake set's local world, mm: its centres' extent, and room for each
/// disk to roll about four diameters (the fixed pile's falling-disk square) before a rebuild.
fn frame_half_side(awake: &[Awake], r_max: Mm) -> Mm {
    let (x0, x1, y0, y1) = bounds(awake);
    let r = awake.iter().map(|a| a.disk.r).fold(0.0, f64::max);
    (x1 - x0).max(y1 - y0) / 2.0 + 4.0 * (r + r_max) + FRAME_MARGIN
}

fn rest(centre: Point, settled: bool, steps: usize, body_steps: usize) -> Rest {
    Rest {
        centre,
        settled,
        work: Work {
            steps,
            body_steps,
            ..Work::default()
        },
    }
}

impl RunPile for MovingPileDeposition {
    fn name(&self) -> &'static str {
        super::Method::Rapier.name()
    }

    fn settle(&mut self, r: Mm, drop_x: Mm) -> Result<Rest> {
        let box_spec = self.pile.box_spec;
        if !(r.is_finite() && r > 0.0 && 2.0 * r < box_spec.width) {
            return Err(Error::deposition(DepositionFailure::DoesNotFit {
                radius: r,
                width: box_spec.width,
            }));
        }
        let disk = Disk::at(
            self.pile.release_point(r, drop_x, self.params.release_gap),
            r,
        );
        if self.threshold() == 0.0 {
            self.settle_all(disk, drop_x)
        } else {
            self.settle_awake(disk, drop_x)
        }
    }

    fn end_trial(&mut self, kept: Option<Disk>) {
        let Some((rest, pending)) = self.pending.take() else {
            return;
        };
        if let Some(disk) = kept {
            self.first_rest.push(rest);
            self.pile.push(disk);
            self.wakes.push(0);
            self.contacts.push(Vec::new());
        }
        match pending {
            Pending::Body(h) => {
                let world = self.world.as_mut().expect("a pending body has a world");
                match kept {
                    Some(_) => self.bodies.push(h),
                    None => world.remove(h),
                }
                // Every disk to where its body is now.
                let bodies = &self.bodies;
                self.pile
                    .move_disks(|i, d| (d.x, d.y) = world.position(bodies[i]));
            }
            Pending::Contacts(forces) => {
                if kept.is_some() {
                    let i = self.pile.len() - 1;
                    let forces = forces.into_iter().filter(|c| c.0 != NEW).collect();
                    self.set_contacts(i, forces);
                }
            }
        }
    }

    fn disks(&self) -> &[Disk] {
        self.pile.disks()
    }

    fn parameters(&self) -> serde_json::Value {
        MovingPileDeposition::parameters(self)
    }
}
