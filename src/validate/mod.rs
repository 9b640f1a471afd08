//! Validation of packings: geometric (overlap-free and inside the box) in `overlap`, physical
//! stability under gravity (rapier2d, every disk dynamic) in `physics`.

mod overlap;
mod physics;

pub(crate) use overlap::for_each_close_pair;
pub use overlap::{check_geometry, GeometryReport, WorstPair};
pub use physics::{check_physics, Displacement, PhysicsCheckParams, PhysicsReport};
