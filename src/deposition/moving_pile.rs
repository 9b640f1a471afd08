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
//! ## References
//! Konishi (1971) §2.2 (assumption 1); `docs/rapier.md` (rapier2d 0.36 facts).

use rapier2d::prelude::RigidBodyHandle;

use super::{Deposition, Pile, Rest, Work};
use crate::error::{Error, Result};
use crate::geometry::Disk;
use crate::physics::{PileMode, RigidBodyParams, World};
use crate::Mm;

/// Which disks of the driver's pile are already in the world.
#[derive(Default)]
struct KnownPile {
    count: usize,
    first: Option<Disk>,
    last: Option<Disk>,
}

impl KnownPile {
    fn push(&mut self, d: Disk) {
        self.first.get_or_insert(d);
        self.last = Some(d);
        self.count += 1;
    }

    /// Whether `pile` starts with the disks already known. The driver and the one-step replay
    /// only ever grow a pile, which the trait allows strategies to rely on; first and last disk
    /// and the count tell a grown pile from another one in O(1).
    fn is_prefix_of(&self, pile: &[Disk]) -> bool {
        self.count <= pile.len()
            && (self.count == 0
                || (Some(pile[0]) == self.first && Some(pile[self.count - 1]) == self.last))
    }
}

/// The moving pile: rapier2d with every deposited disk a dynamic body (`--method rapier --pile
/// dynamic`, [`StrategyKind::RapierDynamic`](super::StrategyKind::RapierDynamic)).
///
/// ```
/// use grainpack::prelude::*;
///
/// let draws = DrawSource::new(Grading::preset("A").unwrap(), RngKind::Pcg, Seed::Pcg(1), 250.0)?;
/// let mut moving = MovingPileDeposition::new(RigidBodyParams::default())?;
/// let stop = StopRule { max_particles: Some(10), ..StopRule::default() };
/// let packing = deposit(&mut moving, BoxSpec::default(), draws, &stop)?;
/// // Where each disk first came to rest, and how far it moved after.
/// assert_eq!(moving.first_rest().len(), packing.particles.len());
/// assert_eq!(moving.displacements().len(), packing.particles.len());
/// # Ok::<(), grainpack::Error>(())
/// ```
pub struct MovingPileDeposition {
    params: RigidBodyParams,
    /// The persistent world and the pile disks already in it, as bodies with their handles.
    world: Option<World>,
    in_world: KnownPile,
    bodies: Vec<RigidBodyHandle>,
    /// The body of the disk the last `settle` placed and where it came to rest, until the
    /// driver commits it.
    pending: Option<(RigidBodyHandle, Rest)>,
    /// Where each disk of the pile first came to rest, in pile order.
    first_rest: Vec<Rest>,
}

impl MovingPileDeposition {
    /// The moving pile with the rigid-body settings `params`; their `pile` is recorded as
    /// `dynamic` whatever it was.
    pub fn new(params: RigidBodyParams) -> Result<Self> {
        let params = RigidBodyParams {
            pile: PileMode::Dynamic,
            ..params
        };
        params.validate()?;
        Ok(MovingPileDeposition {
            params,
            world: None,
            in_world: KnownPile::default(),
            bodies: Vec::new(),
            pending: None,
            first_rest: Vec::new(),
        })
    }

    pub fn params(&self) -> &RigidBodyParams {
        &self.params
    }

    /// Where each disk of the pile first came to rest (what `settle` returned for it), in pile
    /// order: after [`deposit`](super::deposit), the packing's particles' order. The packing
    /// records where the disks ended; the two give each disk's displacement after deposition
    /// ([`MovingPileDeposition::displacements`]).
    pub fn first_rest(&self) -> &[Rest] {
        &self.first_rest
    }

    /// How far each disk of the pile is now from where it first came to rest, mm, in pile
    /// order (the packing's particles' order after [`deposit`](super::deposit)).
    pub fn displacements(&self) -> Vec<Mm> {
        let Some(world) = self.world.as_ref() else {
            return Vec::new();
        };
        self.bodies
            .iter()
            .zip(&self.first_rest)
            .map(|(h, rest)| {
                let (x, y) = world.position(*h);
                (x - rest.x).hypot(y - rest.y)
            })
            .collect()
    }

    /// Forgets the world: it is rebuilt from the next pile.
    fn reset(&mut self) {
        self.world = None;
        self.pending = None;
        self.in_world = KnownPile::default();
        self.bodies.clear();
        self.first_rest.clear();
    }

    /// Brings the world in line with `pile`: reuses it when the pile only grew since the last
    /// call (the driver grows it one disk at a time), rebuilds it otherwise.
    fn sync(&mut self, pile: &Pile) {
        let same_box = self
            .world
            .as_ref()
            .is_some_and(|w| w.box_spec == pile.box_spec);
        let prefix = self.in_world.is_prefix_of(pile.disks());
        if !(same_box && prefix) {
            self.reset();
            self.world = Some(World::new(self.params, pile.box_spec));
        }
        let world = self.world.as_mut().expect("built above");
        for d in &pile.disks()[self.in_world.count..] {
            self.bodies.push(world.add_dynamic(d));
            self.in_world.push(*d);
            // A disk the strategy did not place first rested where the pile has it.
            self.first_rest.push(Rest {
                x: d.x,
                y: d.y,
                settled: true,
                work: Work::default(),
            });
        }
    }
}

impl Deposition for MovingPileDeposition {
    fn name(&self) -> &'static str {
        super::Method::Rapier.name()
    }

    fn settle(&mut self, pile: &Pile, r: Mm, drop_x: Mm) -> Result<Rest> {
        if !(r.is_finite() && r > 0.0 && 2.0 * r < pile.box_spec.width) {
            return Err(Error::deposition(format!(
                "a disk of radius {} mm does not fit between the walls (--width {})",
                crate::error::num(r),
                crate::error::num(pile.box_spec.width)
            )));
        }
        if self.pending.is_some() {
            // Only a driver that commits each disk (`deposit`) can run a moving pile: a caller
            // that asks one-disk questions on its own pile (the one-step replay) would get
            // answers from a pile that moved under the last question.
            self.reset();
            return Err(Error::deposition(
                "--pile dynamic: the last disk was never committed to the pile; one-disk questions \
                 on a given pile (the one-step replay) need --pile fixed",
            ));
        }
        let x0 = pile.box_spec.clamp_to_walls(drop_x, r);
        let y0 = pile.highest_boundary_line(r, x0) + self.params.release_gap;
        let disk = Disk::new(x0, y0, r);
        self.sync(pile);
        let world = self.world.as_mut().expect("synced");
        let h = world.add_dynamic(&disk);
        let mut tracked = vec![h];
        tracked.extend(self.bodies.iter().copied());
        let outcome = world.run_until_quiet(&tracked, self.params.max_steps);
        let (settled, steps) = match outcome {
            Ok(ok) => ok,
            Err((i, escape)) => {
                let what = if i == 0 {
                    format!(
                        "the disk of radius {} mm dropped at x = {} mm {}",
                        crate::error::num(r),
                        crate::error::num(drop_x),
                        escape.describe()
                    )
                } else {
                    format!(
                        "pile disk {} {} while a disk of radius {} mm settled",
                        i - 1,
                        escape.describe(),
                        crate::error::num(r)
                    )
                };
                // The world is no longer the pile: rebuild it on the next call.
                self.reset();
                return Err(Error::deposition(what));
            }
        };
        let (x, y) = world.position(h);
        let rest = Rest {
            x,
            y,
            settled,
            work: Work {
                steps,
                ..Work::default()
            },
        };
        self.pending = Some((h, rest));
        Ok(rest)
    }

    fn commit(&mut self, kept: bool, pile: &mut Pile) {
        let Some((h, rest)) = self.pending.take() else {
            return;
        };
        let world = self.world.as_mut().expect("a pending disk has a world");
        if kept {
            self.bodies.push(h);
            self.first_rest.push(rest);
        } else {
            world.remove(h);
        }
        // The driver's pile now holds the kept disk; move every disk to where the bodies are.
        let bodies = &self.bodies;
        pile.move_disks(|i, d| (d.x, d.y) = world.position(bodies[i]));
        self.in_world = KnownPile::default();
        for d in pile.disks() {
            self.in_world.push(*d);
        }
    }

    fn parameters(&self) -> serde_json::Value {
        serde_json::to_value(self.params).expect("plain struct serialises")
    }
}
