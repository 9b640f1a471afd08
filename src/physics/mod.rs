//! The rapier2d harness: one world of the box and its disks with the project's measured solver
//! settings, and those settings.
//!
//! Its own module because two parts of the library simulate with it: the rigid-body deposition
//! strategies (`deposition`) and the physical validation (`validate::physics`, `check
//! --physics`). Kept in either, the other imported its sibling for the harness and the two
//! modules depended on each other. The settings' public home stays
//! [`crate::deposition`], where the strategies that record them in packing files live.
//!
//! ## References
//! `docs/rapier.md` (rapier2d 0.36 facts behind every setting).

mod params;
mod world;

pub use params::{
    PileMode, RigidBodyParams, DEFAULT_SLEEP_SPEED, DEFAULT_WAKE_THRESHOLD, GRAVITY_MM_S2,
    MAX_CONTACT_HZ, MAX_DT, MAX_STEPS, MIN_DT,
};
pub(crate) use world::{max_nudge, max_nudge_shown, nudge_speed, Escape, Quiet, Stop, World};
