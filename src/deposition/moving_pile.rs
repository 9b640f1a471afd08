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

use super::driver::RunPile;
use super::{Pile, Rest, Work};
use crate::error::{DepositionFailure, Error, Result};
use crate::geometry::Disk;
use crate::packing::BoxSpec;
use crate::physics::{PileMode, RigidBodyParams, World};
use crate::Mm;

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
    /// The run's world, every kept disk a body in it (`bodies`, in pile order).
    world: Option<World>,
    bodies: Vec<RigidBodyHandle>,
    /// The kept disks where they are now (the release height reads it).
    pile: Pile,
    /// The body of the disk the last `settle` placed and where it came to rest, until the
    /// driver keeps or discards it.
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
            bodies: Vec::new(),
            pile: Pile::empty(BoxSpec::default()),
            pending: None,
            first_rest: Vec::new(),
        })
    }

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
        self.pile
            .disks()
            .iter()
            .zip(&self.first_rest)
            .map(|(d, rest)| (d.x - rest.x).hypot(d.y - rest.y))
            .collect()
    }

    /// Starts a run in `box_spec` on an empty pile (the driver calls it).
    pub(super) fn begin(&mut self, box_spec: BoxSpec) {
        self.world = Some(World::new(self.params, box_spec));
        self.bodies.clear();
        self.pile = Pile::empty(box_spec);
        self.pending = None;
        self.first_rest.clear();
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
        let x0 = box_spec.clamp_to_walls(drop_x, r);
        let y0 = self.pile.highest_boundary_line(r, x0) + self.params.release_gap;
        let disk = Disk::new(x0, y0, r);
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
                return Err(super::rigid_body::escaped(
                    r,
                    drop_x,
                    i.checked_sub(1),
                    &escape,
                ));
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

    fn end_trial(&mut self, kept: Option<Disk>) {
        let Some((h, rest)) = self.pending.take() else {
            return;
        };
        let world = self.world.as_mut().expect("a pending disk has a world");
        match kept {
            Some(disk) => {
                self.bodies.push(h);
                self.first_rest.push(rest);
                self.pile.push(disk);
            }
            None => world.remove(h),
        }
        // Every disk to where its body is now.
        let bodies = &self.bodies;
        self.pile
            .move_disks(|i, d| (d.x, d.y) = world.position(bodies[i]));
    }

    fn disks(&self) -> &[Disk] {
        self.pile.disks()
    }

    fn parameters(&self) -> serde_json::Value {
        MovingPileDeposition::parameters(self)
    }
}
