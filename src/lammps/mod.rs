//! LAMMPS, an established DEM engine, as a second opinion on whole-pile physics: grainpack
//! writes the data file and the input deck, runs the engine (`lmp`, through `mpirun` for several
//! ranks), and reads its dumps back.
//!
//! The model (`docs/lammps.md` gives the reasons and the measurements):
//! - `pair_style gran/hooke/history` between disks and `fix wall/gran hooke/history` with the
//!   floor (y = 0) and walls (x = 0, B): Hooke normal springs with viscous damping, tangential
//!   springs with history capped by Coulomb friction μ ([`ContactModel`]);
//! - the normal stiffness from the scene's depth, so that the pile's own weight presses a contact
//!   by at most [`LammpsParams::overlap`] (1e-3 mm), the damping critical for the lightest pair,
//!   the time step a 25th of its contact time;
//! - 2D discs (`enforce2d`, `nve/sphere disc`: the inertia of a disc), mass π r² per disk;
//! - a drag of 300 /s on speed and spin, rapier's linear damping (`fix langevin` at zero
//!   temperature);
//! - the settle test and the nudges of rapier's check, in windows of 0.05 s.
//!
//! The moving pile in LAMMPS (`pack --method lammps`,
//! [`LammpsDeposition`](crate::deposition::LammpsDeposition)) runs on this layer: one disk at a
//! time in one LAMMPS process, the reference rapier's moving pile is held to.
//!
//! It is a checker and a reference, not a deposition engine for large scenes: a step costs
//! about 0.2–3 µs per free disk, and the time step is some 300 times finer than rapier's.
//!
//! ## References
//! LAMMPS documentation: `pair_style gran/hooke/history`, `fix wall/gran`, `fix nve/sphere`
//! (`disc`), `fix langevin`, `fix store/state`, `write_dump`; Cundall & Strack (1979), A
//! discrete numerical model for granular assemblies, Géotechnique 29(1).

mod check;
mod data;
mod deck;
mod dump;
mod executable;
mod model;

pub use check::{centres_as_read, free_disks, FreeRequest, FreedRuns, RunEnd};
pub use data::packing_to_lammps;
pub(crate) use deck::{lammps_number, set_up, Friction, SETTLE_LOOP};
pub(crate) use dump::read_centres;
pub(crate) use executable::{marker, Session};
pub use executable::{Lammps, LAMMPS_VARIABLE, MPIRUN_VARIABLE};
pub use model::{ContactModel, LammpsParams, MAX_LAMMPS_STEPS, MAX_RANKS};
