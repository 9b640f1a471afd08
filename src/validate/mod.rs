//! Validation of packings: geometric (overlap-free and inside the box) in `overlap`, static
//! support of each disk by the disks before it (the lid count) in `support`, physical stability
//! under gravity (rapier2d, every disk dynamic) in `physics`.

mod overlap;
mod physics;
mod support;
mod verdict;

pub use overlap::{check_geometry, GeometryReport, WorstPair};
pub use physics::{
    check_physics, check_with_lammps, jams, Displacement, Engine, LeftBox, PhysicsCheckParams,
    PhysicsReport, JAM_ANGLE_DEG, MAX_TIME_LIMIT,
};
// The support test itself is geometry's (deposition and statics use it too).
pub use crate::geometry::holds_up;
pub use support::{support_angles, unsupported_disks, Unsupported};
pub use verdict::{check, CheckReport, DEFAULT_CHECK_TOLERANCE};
