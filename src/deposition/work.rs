//! What a strategy computed to place its disks, counted where it is computed, so that a caller
//! reads a run's cost from the run instead of wrapping the strategy to count it.

use std::iter::Sum;
use std::ops::{Add, AddAssign};

use super::Rest;
use crate::packing::Packing;

/// The deterministic work behind one or more rests: each strategy fills the counts it has and
/// leaves the others 0. Unlike a time, it does not depend on the machine (the speed–accuracy
/// sweep chooses its knee on it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Work {
    /// Solver steps simulated (rigid body).
    pub steps: usize,
    /// Events walked through: falls, rolls and the rest (rolling).
    pub events: usize,
    /// Grid points at which the highest boundary line was evaluated (envelope).
    pub grid_points: usize,
    /// Crest nudges given (rigid body, see [`super::crest_nudge_direction`]).
    pub nudges: usize,
    /// Dynamic bodies × steps simulated (the moving pile): a step's cost grows with the bodies
    /// it moves, so this, not `steps`, is the moving pile's cost.
    pub body_steps: usize,
}

impl AddAssign for Work {
    fn add_assign(&mut self, other: Work) {
        self.steps += other.steps;
        self.events += other.events;
        self.grid_points += other.grid_points;
        self.nudges += other.nudges;
        self.body_steps += other.body_steps;
    }
}

impl Add for Work {
    type Output = Work;
    fn add(mut self, other: Work) -> Work {
        self += other;
        self
    }
}

impl Sum for Work {
    fn sum<I: Iterator<Item = Work>>(iter: I) -> Work {
        iter.fold(Work::default(), Add::add)
    }
}

/// One trial of [`super::deposit_with`], as its observer sees it once the driver has dealt with
/// it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trial {
    /// The draw's index.
    pub draw: usize,
    /// Where the strategy put the disk, and the work it took.
    pub rest: Rest,
    /// Whether the disk was kept (false: discarded above H + ΔH).
    pub kept: bool,
}

/// A finished run: the packing, and the work of every trial's `settle` added up (kept and
/// discarded disks alike). The work is not part of the packing: packing files stay what they are.
#[derive(Clone, Debug, PartialEq)]
pub struct Deposited {
    /// The packing formed.
    pub packing: Packing,
    /// The work of all trials, discarded ones included.
    pub work: Work,
}
