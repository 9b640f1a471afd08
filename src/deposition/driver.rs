//! The driver loop: the draws in order, the strategy asked where each disk rests, the paper's
//! stop rule (§3) applied, for a fixed-pile strategy on the pile the driver holds and for the
//! moving pile on the disks it holds itself.

use super::LammpsDeposition;
use super::{
    exceeds_ceiling, Deposited, Deposition, MovingPileDeposition, Pile, Rest, StopRule, Strategy,
    Trial, Work,
};
use crate::draws::Draw;
use crate::error::{Breach, DepositionFailure, Error, Result};
use crate::geometry::{Disk, Point};
use crate::packing::{BoxSpec, Packing, Particle, RunInfo, StopReason};
use crate::parameter::{Parameter, Reason};
use crate::Mm;

/// A draw as [`deposit`] takes it: a [`Draw`] (a `Vec<Draw>` by value or by reference) or a
/// draw source's `Result<Draw>` ([`DrawSource`](crate::draws::DrawSource), a draws file).
pub trait DrawItem {
    /// The draw, or the error that ends the run.
    fn into_draw(self) -> Result<Draw>;
}

impl DrawItem for Draw {
    fn into_draw(self) -> Result<Draw> {
        Ok(self)
    }
}

impl DrawItem for &Draw {
    fn into_draw(self) -> Result<Draw> {
        Ok(*self)
    }
}

impl DrawItem for Result<Draw> {
    fn into_draw(self) -> Result<Draw> {
        self
    }
}

/// What [`deposit`] runs: any fixed-pile [`Deposition`] (a strategy of one's own included), the
/// [`MovingPileDeposition`], the [`LammpsDeposition`], or a [`Strategy`] from the registry. Sealed: a new strategy
/// implements [`Deposition`].
pub trait Depositor: sealed::Driven {}

impl<T: sealed::Driven + ?Sized> Depositor for T {}

pub(crate) mod sealed {
    use super::{Deposition, LammpsDeposition, MovingPileDeposition, Strategy};

    /// How the driver runs a strategy: on a pile it holds, or on the strategy's own (rapier's
    /// moving pile, LAMMPS').
    pub enum Engine<'a> {
        Fixed(&'a mut (dyn Deposition + 'a)),
        Moving(&'a mut MovingPileDeposition),
        Lammps(&'a mut LammpsDeposition),
    }

    pub trait Driven {
        fn engine(&mut self) -> Engine<'_>;
    }

    impl<T: Deposition> Driven for T {
        fn engine(&mut self) -> Engine<'_> {
            Engine::Fixed(self)
        }
    }

    impl Driven for dyn Deposition + '_ {
        fn engine(&mut self) -> Engine<'_> {
            Engine::Fixed(self)
        }
    }

    impl Driven for dyn Deposition + Send + '_ {
        fn engine(&mut self) -> Engine<'_> {
            Engine::Fixed(self)
        }
    }

    impl Driven for MovingPileDeposition {
        fn engine(&mut self) -> Engine<'_> {
            Engine::Moving(self)
        }
    }

    impl Driven for LammpsDeposition {
        fn engine(&mut self) -> Engine<'_> {
            Engine::Lammps(self)
        }
    }

    impl Driven for Strategy {
        fn engine(&mut self) -> Engine<'_> {
            match self {
                Strategy::FixedPile(s) => Engine::Fixed(s.as_mut()),
                Strategy::MovingPile(m) => Engine::Moving(m),
                Strategy::Lammps(l) => Engine::Lammps(l),
            }
        }
    }
}

/// One run's pile as the loop sees it: where the next disk rests, and what becomes of it.
pub(crate) trait RunPile {
    fn name(&self) -> &'static str;
    /// Where a disk of radius `r` dropped at `drop_x` comes to rest on the pile.
    fn settle(&mut self, r: Mm, drop_x: Mm) -> Result<Rest>;
    /// The last disk settled is kept (`Some`, where it rests) or discarded.
    fn end_trial(&mut self, kept: Option<Disk>);
    /// The pile's disks, in the order they were kept, where they are now.
    fn disks(&self) -> &[Disk];
    fn parameters(&self) -> serde_json::Value;
    /// How `rest`, for a disk of radius `r`, breaks the [`Deposition`] contract, if it does. An
    /// engine that owns its pile (the moving piles) is held to a finite centre: its own escape
    /// checks keep its disks in the box, and its soft contacts overlap without a fixed bound.
    fn breach(&self, _r: Mm, rest: &Rest) -> Option<Breach> {
        (!rest.centre.is_finite()).then_some(Breach::NotFinite)
    }
}

/// A fixed-pile strategy on the pile the driver holds and grows.
struct FixedPile<'a> {
    strategy: &'a mut dyn Deposition,
    pile: Pile,
}

impl RunPile for FixedPile<'_> {
    fn name(&self) -> &'static str {
        self.strategy.name()
    }

    fn settle(&mut self, r: Mm, drop_x: Mm) -> Result<Rest> {
        self.strategy.settle(&self.pile, r, drop_x)
    }

    fn end_trial(&mut self, kept: Option<Disk>) {
        if let Some(disk) = kept {
            self.pile.push(disk);
        }
    }

    fn disks(&self) -> &[Disk] {
        self.pile.disks()
    }

    fn parameters(&self) -> serde_json::Value {
        self.strategy.parameters()
    }

    fn breach(&self, r: Mm, rest: &Rest) -> Option<Breach> {
        if !rest.centre.is_finite() {
            return Some(Breach::NotFinite);
        }
        let Point { x, y } = rest.centre;
        let bound = self.strategy.overlap_bound();
        let outside = (r - x).max(x + r - self.pile.box_spec.width).max(r - y);
        // A centre outside the box breaks the contract at any bound.
        if outside > bound.min(r) {
            return Some(Breach::OutsideBox {
                depth: outside,
                bound,
            });
        }
        // The deepest overlap with a pile disk, through the index: only disks near the rest.
        let mut deepest: Option<(usize, Mm)> = None;
        self.pile.for_each_near(x - r, x + r, y - r, y + r, |k, d| {
            // Squared distances first: most neighbours are clear, and hypot is dear.
            let (dx, dy, reach) = (d.x - x, d.y - y, d.r + r - bound);
            if reach <= 0.0 || dx * dx + dy * dy >= reach * reach * (1.0 + 1e-9) {
                return;
            }
            let depth = d.r + r - dx.hypot(dy);
            if depth > bound && deepest.is_none_or(|(_, most)| depth > most) {
                deepest = Some((k, depth));
            }
        });
        deepest.map(|(pile_disk, depth)| Breach::Overlaps {
            pile_disk,
            depth,
            bound,
        })
    }
}

/// Runs `strategy` on `draws` in `box_spec` until the stop rule ends it. The packing's `run` is
/// filled except for where the draws came from, which the caller knows. A moving pile's packing
/// records where its disks ended.
///
/// Every run ends: each trial either discards a disk (at most `max_discards`) or keeps one, and
/// the disks kept cannot cover more than the box up to H + ΔH without overlapping
/// ([`Error::Overfilled`]). A draw must fit the box: a disk narrower than it, dropped inside it
/// ([`Error::DrawOutsideBox`]).
pub fn deposit<S, I>(
    strategy: &mut S,
    box_spec: &BoxSpec,
    draws: I,
    stop_rule: &StopRule,
) -> Result<Packing>
where
    S: Depositor + ?Sized,
    I: IntoIterator,
    I::Item: DrawItem,
{
    Ok(deposit_with(strategy, box_spec, draws, stop_rule, &mut |_| {})?.packing)
}

/// [`deposit`], telling `on_trial` about each trial as it ends (a progress count, a clock read
/// between trials) and returning the work of all of them with the packing.
pub fn deposit_with<S, I>(
    strategy: &mut S,
    box_spec: &BoxSpec,
    draws: I,
    stop_rule: &StopRule,
    on_trial: &mut dyn FnMut(&Trial),
) -> Result<Deposited>
where
    S: Depositor + ?Sized,
    I: IntoIterator,
    I::Item: DrawItem,
{
    box_spec.validate()?;
    stop_rule.validate()?;
    let box_spec = *box_spec;
    let draws = draws.into_iter().map(DrawItem::into_draw);
    match strategy.engine() {
        sealed::Engine::Fixed(strategy) => run(
            &mut FixedPile {
                strategy,
                pile: Pile::empty(box_spec),
            },
            box_spec,
            draws,
            stop_rule,
            on_trial,
        ),
        sealed::Engine::Moving(moving) => {
            moving.begin(box_spec);
            run(moving, box_spec, draws, stop_rule, on_trial)
        }
        sealed::Engine::Lammps(lammps) => {
            lammps.begin(box_spec)?;
            let ran = run(lammps, box_spec, draws, stop_rule, on_trial);
            lammps.end();
            ran
        }
    }
}

/// What a run holds per kept disk besides its particle, bytes: the pile's disk and index, the
/// strategy's own (measured: `pack` of 10⁷ disks peaks at about 100 bytes a disk in all, 40 of
/// them the particle; docs/performance.md), with room to spare.
const HELD_PER_DISK_BYTES: usize = 96;

/// Before the list of particles grows, the memory for as many disks again is asked for, and the
/// part of it the pile and the strategy will take given back at once: a run that would outgrow
/// the memory it may have (`ulimit -v`, a container's limit) ends with an error naming
/// `--max-particles` while there is memory left to report it, instead of an abort at some later
/// allocation of the pile's.
fn reserve_for_as_many_more(particles: &mut Vec<Particle>) -> Result<()> {
    let more = particles.len().max(1024);
    let mut held = Vec::<u8>::new();
    let enough = particles.try_reserve_exact(more).is_ok()
        && held
            .try_reserve_exact(more.saturating_mul(HELD_PER_DISK_BYTES))
            .is_ok();
    // Kept alive until here, so that the probe is not optimised away.
    std::hint::black_box(&held);
    if enough {
        return Ok(());
    }
    let per_disk = HELD_PER_DISK_BYTES + std::mem::size_of::<Particle>();
    Err(Error::invalid(
        Parameter::MaxParticles,
        Reason::from(format!(
            "out of memory at {} disks: {} more need about {} MB, more than this process may have (about {per_disk} bytes a disk); lower ",
            particles.len(),
            more,
            more * per_disk / 1_000_000
        ))
        .cite(Parameter::MaxParticles)
        .then(" or make the box smaller"),
    ))
}

/// The loop of [`deposit_with`] on one run's pile.
fn run(
    pile: &mut dyn RunPile,
    box_spec: BoxSpec,
    draws: impl Iterator<Item = Result<Draw>>,
    stop_rule: &StopRule,
    on_trial: &mut dyn FnMut(&Trial),
) -> Result<Deposited> {
    let mut packing = Packing::new(pile.name(), box_spec);
    let mut draws = draws.enumerate();
    let mut trials = 0;
    // Disks inside the box up to H + ΔH that do not overlap cover less than its area: a strategy
    // whose kept disks cover more overlaps them, and would keep them below H + ΔH for ever.
    let box_area = box_spec.width * box_spec.ceiling();
    let mut area = 0.0;
    let mut work = Work::default();
    let stop_reason = loop {
        if packing.particles.len() >= stop_rule.particle_limit() {
            break StopReason::MaxParticles;
        }
        let Some((index, draw)) = draws.next() else {
            break StopReason::DrawsExhausted;
        };
        let draw = draw?;
        trials += 1;
        let r = draw.radius();
        if draw.diameter >= box_spec.width {
            return Err(Error::deposition(DepositionFailure::DoesNotFit {
                radius: r,
                width: box_spec.width,
            })
            .with_draw(index));
        }
        if !(draw.drop_x >= 0.0 && draw.drop_x <= box_spec.width) {
            return Err(Error::DrawOutsideBox {
                draw: index,
                drop_x: draw.drop_x,
                width: box_spec.width,
            });
        }
        let rest = pile
            .settle(r, draw.drop_x)
            .map_err(|e| e.with_draw(index))?;
        if let Some(breach) = pile.breach(r, &rest) {
            return Err(Error::deposition(DepositionFailure::BrokenContract {
                strategy: pile.name(),
                radius: r,
                at: rest.centre,
                breach,
            })
            .with_draw(index));
        }
        work += rest.work;
        if exceeds_ceiling(&box_spec, rest.centre.y, r) {
            pile.end_trial(None);
            on_trial(&Trial {
                draw: index,
                rest,
                kept: false,
            });
            packing.discarded.push(index);
            if packing.discarded.len() >= stop_rule.max_discards {
                break StopReason::MaxDiscards;
            }
            continue;
        }
        if !rest.settled {
            packing.unsettled.push(index);
        }
        if packing.particles.len() == packing.particles.capacity() {
            reserve_for_as_many_more(&mut packing.particles)?;
        }
        packing.particles.push(Particle {
            x: rest.centre.x,
            y: rest.centre.y,
            r,
            drop_x: draw.drop_x,
            draw: index,
        });
        pile.end_trial(Some(Disk::at(rest.centre, r)));
        on_trial(&Trial {
            draw: index,
            rest,
            kept: true,
        });
        area += std::f64::consts::PI * r * r;
        if area > box_area {
            return Err(Error::Overfilled {
                draw: index,
                strategy: pile.name(),
                area,
                box_area,
            });
        }
    };
    // A moving pile's disks are no longer where they came to rest; a fixed pile's are.
    for (p, d) in packing.particles.iter_mut().zip(pile.disks()) {
        p.x = d.x;
        p.y = d.y;
    }
    packing.run = Some(RunInfo {
        generator: crate::generator_string(),
        draws: None,
        draws_file: None,
        // A run stopped by the limit, not a given count, records the limit it met.
        stop_rule: StopRule {
            max_particles: match stop_reason {
                StopReason::MaxParticles => Some(stop_rule.particle_limit()),
                _ => stop_rule.max_particles,
            },
            ..*stop_rule
        },
        parameters: pile.parameters(),
        stop_reason,
        trials,
    });
    Ok(Deposited { packing, work })
}
