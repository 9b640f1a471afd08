//! The contact model LAMMPS runs with, derived from the scene: stiffness from the pile's depth,
//! damping about critical, the time step from the stiffness (`docs/lammps.md`).

use crate::parameter::Parameter;
use serde::{Deserialize, Serialize};

use crate::error::{num, Error, Result};
use crate::physics::GRAVITY_MM_S2;
use crate::Mm;

/// Settings of the LAMMPS engine. The contact stiffness, damping and time step are not set
/// directly: [`ContactModel::for_scene`] derives them from these and from the scene, so that a
/// deeper pile gets stiffer contacts and a finer time step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LammpsParams {
    /// The largest elastic overlap the pile's own weight may cause, mm. Default 1e-3: a fifth of
    /// rapier's 0.0045 mm, and 1/500 of the 0.5 mm the check calls a move. Sets the normal
    /// stiffness kn to the weight of a solid column as high as the pile and as wide as its
    /// largest disk, divided by this.
    pub overlap: Mm,
    /// Damping ratio of the normal contact between the two lightest disks. Default 1 (critical:
    /// a contact comes to rest in one contact time without bouncing); heavier pairs are damped
    /// more.
    pub damping_ratio: f64,
    /// Time steps per contact time π / ω of the lightest pair (ω² = kn / m_eff). Default 25;
    /// DEM practice takes 10–50.
    pub steps_per_contact: f64,
    /// Drag on every disk's speed and spin, 1/s: a force −c·m·v (LAMMPS `fix langevin` at zero
    /// temperature). Default 300, rapier's linear damping, so that both engines let a disk fall
    /// and roll "as in water" at the same terminal speed g / c ≈ 33 mm/s.
    pub drag: f64,
    /// The settle window, s: a run is quiet when, over one window, no free disk moved more than
    /// [`Self::settle_distance`] and at its end none is faster than [`Self::settle_speed`].
    /// Default 0.05, rapier's (24 steps of 1/480 s); a nudged run's window is four times as long,
    /// as rapier's is.
    pub settle_window: f64,
    /// See [`Self::settle_window`], mm. Default 0.002 (rapier's).
    pub settle_distance: Mm,
    /// See [`Self::settle_window`], mm/s. Default 0.5 (rapier's).
    pub settle_speed: f64,
    /// MPI ranks (`--ranks`). Default 1, LAMMPS run directly; more run it through `mpirun`.
    pub ranks: usize,
}

impl Default for LammpsParams {
    fn default() -> Self {
        LammpsParams {
            overlap: 1e-3,
            damping_ratio: 1.0,
            steps_per_contact: 25.0,
            drag: 300.0,
            settle_window: 0.05,
            settle_distance: 0.002,
            settle_speed: 0.5,
            ranks: 1,
        }
    }
}

/// The most MPI ranks `--ranks` takes: far more than one pile's disks could use, and a bound on
/// what one command starts.
pub const MAX_RANKS: usize = 1024;

/// The most time steps one LAMMPS run may take (every run of a check together): at about
/// 0.2–3 µs per disk and step, more would run for hours.
pub const MAX_LAMMPS_STEPS: f64 = 2e9;

impl LammpsParams {
    /// Checks every setting is in range, naming the parameter it is wrong in ([`Parameter`]).
    pub fn validate(&self) -> Result<()> {
        let positive = |parameter: Parameter, v: f64, what: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(
                    parameter,
                    format!("must be a positive number{what}, got {}", num(v)),
                ))
            }
        };
        positive(Parameter::LammpsOverlap, self.overlap, " of mm")?;
        positive(Parameter::LammpsDampingRatio, self.damping_ratio, "")?;
        positive(Parameter::LammpsDrag, self.drag, " of 1/s")?;
        positive(Parameter::LammpsSettleWindow, self.settle_window, " of s")?;
        positive(
            Parameter::LammpsSettleDistance,
            self.settle_distance,
            " of mm",
        )?;
        positive(Parameter::LammpsSettleSpeed, self.settle_speed, " of mm/s")?;
        if !(self.steps_per_contact.is_finite() && (5.0..=1000.0).contains(&self.steps_per_contact))
        {
            return Err(Error::invalid(
                Parameter::LammpsStepsPerContact,
                format!(
                    "must be a number from 5 to 1000, got {}",
                    num(self.steps_per_contact)
                ),
            ));
        }
        if !(1..=MAX_RANKS).contains(&self.ranks) {
            return Err(Error::invalid(
                Parameter::Ranks,
                format!("must be from 1 to {MAX_RANKS}, got {}", self.ranks),
            ));
        }
        Ok(())
    }
}

/// The contact law of one LAMMPS run (`pair_style gran/hooke/history` and `fix wall/gran`):
/// mass, length and time in the units below.
///
/// Units: mm, s, and a mass unit of one mm² of disk (density 1 per area, so a disk of radius r
/// has mass π r²); forces are in that mass times mm/s². Only ratios reach the motion, so the
/// displacements do not depend on the density.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactModel {
    /// Normal stiffness kn, force per mm.
    pub kn: f64,
    /// Tangential stiffness kt = 2/7 kn (LAMMPS' default for Hooke contacts).
    pub kt: f64,
    /// Normal damping γn, 1/s (the damping force is m_eff γn v_n).
    pub gamma_n: f64,
    /// Tangential damping γt = γn / 2 (LAMMPS' default).
    pub gamma_t: f64,
    /// Time step, s.
    pub dt: f64,
    /// Gravity, mm/s².
    pub gravity: f64,
}

impl ContactModel {
    /// The model for a scene whose highest disk top is `depth` mm above the floor, with radii
    /// from `r_min` to `r_max` mm: kn so that a solid column of height `depth` and width
    /// `2 r_max` presses a contact by [`LammpsParams::overlap`], γn for the damping ratio of the
    /// two lightest disks, dt a [`LammpsParams::steps_per_contact`]-th of their contact time.
    pub fn for_scene(params: &LammpsParams, depth: Mm, r_min: Mm, r_max: Mm) -> ContactModel {
        let column_weight = GRAVITY_MM_S2 * depth.max(2.0 * r_max) * 2.0 * r_max;
        let kn = column_weight / params.overlap;
        let lightest = std::f64::consts::PI * r_min * r_min;
        let m_eff = lightest / 2.0;
        let omega = (kn / m_eff).sqrt();
        let gamma_n = 2.0 * params.damping_ratio * omega;
        let contact_time = std::f64::consts::PI / omega;
        ContactModel {
            kn,
            kt: 2.0 / 7.0 * kn,
            gamma_n,
            gamma_t: gamma_n / 2.0,
            dt: contact_time / params.steps_per_contact,
            gravity: GRAVITY_MM_S2,
        }
    }

    /// Time steps in `seconds`, at least one.
    pub fn steps(&self, seconds: f64) -> u64 {
        ((seconds / self.dt).ceil() as u64).max(1)
    }
}
