//! Plane geometry of disks in millimetres: the disk type and overlaps, the one neighbour search
//! of the packings and the frictionless support test.

mod by_disk;
mod neighbours;
mod support;

pub(crate) use by_disk::ByDisk;
pub use neighbours::MAX_CANDIDATES_PER_DISK;
pub(crate) use neighbours::{for_each_close_pair, try_for_each_close_pair};
pub use support::holds_up;

use serde::{Deserialize, Serialize};

use crate::Mm;

/// A position in the box, mm: `x` from the left wall, `y` from the floor. The one point type of
/// the API: a rest's centre, where a strategy failed, a release point, where a freed disk ended.
/// A [`Disk`] and a [`Particle`](crate::packing::Particle) keep their centre as `x` and `y`
/// fields, the columns of their files, and give it as a point ([`Disk::centre`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Point {
    /// mm from the left wall.
    pub x: Mm,
    /// mm above the floor.
    pub y: Mm,
}

impl Point {
    /// The point (`x`, `y`), mm.
    pub const fn new(x: Mm, y: Mm) -> Self {
        Point { x, y }
    }

    /// Whether both coordinates are finite numbers.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }

    /// The distance to `other`, mm.
    pub fn distance(self, other: Point) -> Mm {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

/// A disk (the paper's circular cylinder seen end-on): centre and radius, all in mm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Disk {
    /// Centre x, mm.
    pub x: Mm,
    /// Centre y, mm.
    pub y: Mm,
    /// Radius, mm.
    pub r: Mm,
}

impl Disk {
    /// The disk centred at (x, y) with radius r, mm.
    pub fn new(x: Mm, y: Mm, r: Mm) -> Self {
        Disk { x, y, r }
    }

    /// The disk of radius `r` centred at `centre`, mm.
    pub fn at(centre: Point, r: Mm) -> Self {
        Disk::new(centre.x, centre.y, r)
    }

    /// Its centre.
    pub fn centre(&self) -> Point {
        Point::new(self.x, self.y)
    }

    /// Distance between centres.
    pub fn centre_distance(&self, other: &Disk) -> Mm {
        (self.x - other.x).hypot(self.y - other.y)
    }

    /// Gap between the two surfaces: negative when they overlap.
    pub fn gap(&self, other: &Disk) -> Mm {
        self.centre_distance(other) - self.r - other.r
    }

    /// Height of the top of the disk.
    pub fn top(&self) -> Mm {
        self.y + self.r
    }

    /// Area in mm².
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.r * self.r
    }
}
