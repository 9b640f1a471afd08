//! Validation of packings: geometric (overlap-free and inside the box), static support of each
//! disk by the disks before it (the lid count), and physical stability under gravity.

mod overlap;
mod support;

pub(crate) use overlap::for_each_close_pair;
pub use overlap::{check_geometry, GeometryReport, WorstPair};
pub use support::{holds_up, support_angles, unsupported_disks, Unsupported};
