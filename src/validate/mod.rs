//! Validation of packings: geometric (overlap-free and inside the box) in `overlap`, static
//! support of each disk by the disks before it (the lid count) in `support`, physical stability
//! under gravity (rapier2d, every disk dynamic) in `physics`.

mod neighbours;
mod overlap;
mod physics;
mod support;
mod verdict;

pub use neighbours::MAX_CANDIDATES_PER_DISK;
pub(crate) use neighbours::{for_each_close_pair, try_for_each_close_pair};
pub use overlap::{check_geometry, GeometryReport, WorstPair};
pub use physics::{
    check_physics, jams, Displacement, LeftBox, PhysicsCheckParams, PhysicsReport, JAM_ANGLE_DEG,
    MAX_TIME_LIMIT,
};
pub use support::{holds_up, support_angles, unsupported_disks, Unsupported};
pub use verdict::{check, CheckReport, DEFAULT_CHECK_TOLERANCE};
