//! The one integration-test binary (one link of rapier instead of one per file, as parry does).

mod common;

mod analysis;
mod boundary;
mod bounds;
mod cli;
mod compare;
mod crest;
mod docs;
mod driver;
mod envelope;
mod exports;
mod friction;
mod grading_and_draws;
mod hostile;
mod hostile_io;
mod hostile_scenario;
mod lammps;
mod lammps_deposition;
mod library;
mod middle_product;
mod moving_pile;
mod phases;
mod reader;
mod rigid_body;
mod rolling;
mod statics;
mod work;
