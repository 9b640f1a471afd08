//! Validation of packings: geometric (overlap-free and inside the box) here; physical stability
//! under gravity lives beside it.

mod overlap;

pub(crate) use overlap::for_each_close_pair;
pub use overlap::{check_geometry, GeometryReport, WorstPair};
