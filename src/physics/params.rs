//! The rapier settings of the rigid-body strategies and of `check --physics`, with their bounds.

use crate::parameter::Parameter;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::Mm;

/// Standard gravity in mm/s².
pub const GRAVITY_MM_S2: f64 = 9810.0;

/// Whether deposited disks stay put (`--pile`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PileMode {
    /// Deposited disks never move (the paper's assumption 1).
    Fixed,
    /// Every disk stays a dynamic body; the pile may rearrange under each new disk.
    Dynamic,
}

/// The rigid-body strategy's parameters, recorded in the packing file's `run.parameters`.
///
/// Figures quoted below were measured on sequential deposition in the paper's 250 × 125 mm box
/// (ΔH 10 mm, stop after 10 discards) with presets A, B and C, in a prototype with the same world
/// set-up and its own random draws, 60 seeds per preset, unless stated. Re-measured in grainpack
/// with the defaults (pcg seeds 1–20 per preset, `cargo bench --bench deposition`): deepest
/// disk–disk overlap 0.0018 / 0.0038 / 0.0068 mm (A / B / C), 495 / 459 / 416 steps per trial
/// (460 / 419 / 375 without the crest nudge), no disk unsettled, in local worlds (any width, see
/// the module docs; 1.5–2.3 ms per trial of wall time on a machine shared with other sessions);
/// one-step agreement with the exact rolling rests in the comparison report (compare/paper/report.md, part 4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBodyParams {
    /// Time step, s. Default 1/480. The contact stiffness below needs it: at 1/240 s, 960 Hz
    /// contacts let one disk in 60 packings of C squeeze 0.04 mm into a floor gap 0.05 mm narrower
    /// than itself, and stiffer contacts at 1/240 s jitter and never settle. 1/480 s costs about
    /// twice the steps of 1/240 s (≈ 450–575 steps per trial).
    pub dt: f64,
    /// Solver iterations (substeps) per step. Default 4 (rapier's); 8 changed no overlap figure.
    pub substeps: usize,
    /// Natural frequency of the contact constraints, Hz, for disk–disk and disk–wall contacts.
    /// Default 960. Max disk–disk overlap after settling, fixed pile, dt 1/480 s: 240 Hz 0.037 mm,
    /// 480 Hz 0.028 mm, **960 Hz 0.0045 mm** (walls 0.0041 mm), 1200 Hz 0.0027 mm; 1440 Hz and
    /// above left disks jittering past `--max-steps`. Rapier's default is 30/60 Hz (≈ 4 mm).
    pub contact_hz: f64,
    /// Damping ratio ζ of the contact constraints. Default 10 (rapier's). ζ 1–5 gave no smaller
    /// overlaps and, at ζ 1, left disks unsettled.
    pub contact_damping_ratio: f64,
    /// Linear (and angular) damping, 1/s, applied as v ← v / (1 + dt·c): the "water". Default
    /// 300, terminal speed g/c ≈ 33 mm/s. One-step agreement with the envelope was the same at
    /// 100, 300 and 1000 (within 0.5 mm: 90–92 %), but 100 left 9 of 2,700 disks jittering
    /// unsettled and 1000 took 1.6 times the steps.
    pub linear_damping: f64,
    /// Coulomb friction coefficient of every pair (`--friction`). Default 0, as the paper's disks
    /// slide down any slope (assumption 2).
    pub friction: f64,
    /// Coulomb friction of the floor and walls, when it differs from [`Self::friction`]
    /// (`check --physics --wall-friction`). Default `None`: the walls have the disks' μ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_friction: Option<f64>,
    /// Fixed or dynamic pile (`--pile`). Default fixed, the paper's assumption 1. Measured with a
    /// dynamic pile (A–C, seeds 1–5, 0.6–1.8 s per packing): max overlap 0.004–0.009 mm in 14 of
    /// 15 packings but 0.43 mm in one (two floor disks squeezed together under a wedge), and in 4
    /// of 15 a deposited disk was lifted up to 0.46 mm above H + ΔH by later ones (the stop rule
    /// only tests the new disk).
    pub pile: PileMode,
    /// Settled after this many consecutive quiet steps. Default 24 (0.05 s at 1/480 s); 48 changed
    /// no position.
    pub settle_window: usize,
    /// A quiet step: the disk is within this distance of where the quiet window began, mm.
    /// Default 0.002 (0.04 mm/s over the window, a slope of about 1e-6 at the default damping);
    /// 0.0005 changed the one-step agreement by less than 0.1 %.
    pub settle_distance: Mm,
    /// A quiet step: the disk's speed is below this, mm/s. Default 0.5.
    pub settle_speed: f64,
    /// Give up after this many steps and record the disk as unsettled (`--max-steps`). Default
    /// 20,000 (41.7 s); the slowest disk in 60 seeds × 3 presets took 3,600.
    pub max_steps: usize,
    /// How far above the highest boundary line at the drop point the disk is released, mm.
    /// Default 0.5.
    pub release_gap: Mm,
    /// The nudge that tips a disk off a crest, mm; 0 accepts a crest balance as rest (fixed pile
    /// only, see [`crest_nudge_direction`](crate::deposition::crest_nudge_direction)). Default 0.05: a sideways speed that the damping
    /// stops after this distance of free travel, given again (up to [`MAX_CREST_NUDGES`](crate::deposition::MAX_CREST_NUDGES) times)
    /// while the disk is quiet on a crest, so that a disk of any size leaves the slope on which
    /// it creeps too slowly for the settle test. Measured, pcg seeds 1–20 of A / B / C
    /// (`cargo bench --bench deposition`): rests on a crest 14 / 21 / 36 with 0, none with the
    /// default, one nudge in each of 16 / 27 / 52 trials (of 893 / 1,026 / 1,421); steps per
    /// trial 460 / 419 / 375 → 495 / 459 / 416, the deepest overlap unchanged.
    #[serde(default = "default_crest_nudge")]
    pub crest_nudge: Mm,
    /// The moving pile's wake threshold τ: a sleeping disk of mass m is simulated again when the
    /// normal contact forces on it from the simulated disks have changed by Σ|ΔF| > τ·m·g since
    /// the pile last came to rest, a fall in the force from a woken pile disk counting only once
    /// their gap has opened by more than 0.005 mm (see [`MovingPileDeposition`](crate::deposition::MovingPileDeposition)).
    /// 0 simulates every disk of the pile for every new disk (the reference). `None` (the
    /// default) is a fixed pile's, which records none; the moving pile makes it
    /// [`DEFAULT_WAKE_THRESHOLD`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wake_threshold: Option<f64>,
    /// The moving pile's sleep speed, mm/s (awake-set pile, τ > 0, only): a woken pile disk
    /// goes back to sleep, a fixed body again, once it has been slower than this, with the
    /// normal forces on it from pile disks within τ·m·g of where they were, for a settle window
    /// (tested every 8 steps), so that a slow disk far from the new one cannot hold its settle
    /// open. 0 keeps every woken disk awake until the whole awake set is quiet (the engine
    /// before it). `None` (the default) is a fixed pile's; the moving pile makes it
    /// [`DEFAULT_SLEEP_SPEED`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleep_speed: Option<f64>,
    /// The moving pile's load test (awake-set pile, τ > 0, only; library only, no flag): a
    /// sleeping disk whose forces from awake disks grew past τ·m·g stays asleep while it can
    /// carry them as a rigid body where it is (their resultant with its weight in the cone of
    /// its supports' normals). Default false. The cost per disk no longer grows with the pile
    /// (10³ disks in a 1 m box: the last tenth 0.9–1.3× the first, against 24–94× at 100
    /// without), but the pile stays looser than the reference's: on the paper's box the void
    /// ratio is 0.02–0.03 higher, outside the reference's 95 % CI in all six (grading, μ)
    /// groups, the loads no longer compacting the pile below; and 10⁴ disks in a 10 m box
    /// failed at draw 7,404, a woken floor disk pushed through the floor (`docs/moving-pile.md`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub carry_load: bool,
}

/// The moving pile's default wake threshold τ ([`RigidBodyParams::wake_threshold`]): the one
/// that kept void ratio, coordination and anisotropy within the 95 % CI of the whole-pile
/// reference (τ = 0) on the paper's box, 20 seeds of A, B and C at μ = 0 and 0.5, re-simulating
/// about half the disks the reference does; τ = 1 re-simulated a fifth but left the void ratio
/// 0.01–0.02 higher (`docs/moving-pile.md`).
pub const DEFAULT_WAKE_THRESHOLD: f64 = 0.5;

/// The moving pile's default sleep speed, mm/s ([`RigidBodyParams::sleep_speed`]): the settle
/// test's speed ([`RigidBodyParams::settle_speed`]), at the default damping a net force of
/// c·v/g = 1.5 % of the disk's weight. A disk put to sleep at that speed stops there: it is the
/// modelling choice of the awake-set pile, whose measured effect `docs/moving-pile.md` gives.
pub const DEFAULT_SLEEP_SPEED: f64 = 0.5;

fn default_crest_nudge() -> Mm {
    RigidBodyParams::default().crest_nudge
}

impl Default for RigidBodyParams {
    fn default() -> Self {
        RigidBodyParams {
            dt: 1.0 / 480.0,
            substeps: 4,
            contact_hz: 960.0,
            contact_damping_ratio: 10.0,
            linear_damping: 300.0,
            friction: 0.0,
            wall_friction: None,
            pile: PileMode::Fixed,
            settle_window: 24,
            settle_distance: 0.002,
            settle_speed: 0.5,
            max_steps: 20_000,
            release_gap: 0.5,
            crest_nudge: 0.05,
            wake_threshold: None,
            sleep_speed: None,
            carry_load: false,
        }
    }
}

impl RigidBodyParams {
    /// Checks every field; the error names the field ([`Parameter`]).
    pub fn validate(&self) -> Result<()> {
        let positive = |name: Parameter, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(
                    name,
                    format!("must be a positive number, got {}", crate::error::num(v)),
                ))
            }
        };
        let non_negative = |name: Parameter, v: f64| -> Result<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(
                    name,
                    format!(
                        "must be a non-negative number, got {}",
                        crate::error::num(v)
                    ),
                ))
            }
        };
        positive(Parameter::Dt, self.dt)?;
        // One validator for flags and scenario fields alike: a step beyond these bounds either
        // skips whole disks per step or never lets a disk fall within the step limit.
        if !(MIN_DT..=MAX_DT).contains(&self.dt) {
            return Err(Error::invalid(
                Parameter::Dt,
                format!(
                    "must be within {} to 1/30 s (30 to 1e6 steps per second), got {}",
                    crate::error::num(MIN_DT),
                    crate::error::num(self.dt)
                ),
            ));
        }
        positive(Parameter::ContactHz, self.contact_hz)?;
        if self.contact_hz > MAX_CONTACT_HZ {
            return Err(Error::invalid(
                Parameter::ContactHz,
                format!(
                    "must be at most {} Hz (the finest time step's rate), got {}",
                    crate::error::num(MAX_CONTACT_HZ),
                    crate::error::num(self.contact_hz)
                ),
            ));
        }
        positive(Parameter::ContactDampingRatio, self.contact_damping_ratio)?;
        non_negative(Parameter::LinearDamping, self.linear_damping)?;
        non_negative(Parameter::Friction, self.friction)?;
        if let Some(w) = self.wall_friction {
            non_negative(Parameter::WallFriction, w)?;
        }
        non_negative(Parameter::SettleDistance, self.settle_distance)?;
        non_negative(Parameter::SettleSpeed, self.settle_speed)?;
        non_negative(Parameter::ReleaseGap, self.release_gap)?;
        non_negative(Parameter::CrestNudge, self.crest_nudge)?;
        if let Some(tau) = self.wake_threshold {
            non_negative(Parameter::WakeThreshold, tau)?;
        }
        if let Some(v) = self.sleep_speed {
            non_negative(Parameter::SleepSpeed, v)?;
        }
        if self.crest_nudge > 0.0 && self.linear_damping == 0.0 {
            return Err(Error::invalid(
                Parameter::CrestNudge,
                "needs a positive linear_damping, which turns the nudge into a distance",
            ));
        }
        if self.crest_nudge > 0.0 && self.crest_nudge > super::max_nudge(self) {
            return Err(Error::invalid(
                Parameter::CrestNudge,
                format!(
                    "at most {} mm: a nudge is a speed, and rapier's cap of 400 mm/s carries a disk no farther; got {}",
                    super::max_nudge_shown(self),
                    crate::error::num(self.crest_nudge)
                ),
            ));
        }
        if self.substeps == 0 {
            return Err(Error::invalid(Parameter::Substeps, "must be at least 1"));
        }
        if self.settle_window == 0 {
            return Err(Error::invalid(
                Parameter::SettleWindow,
                "must be at least 1",
            ));
        }
        if !(1..=MAX_STEPS).contains(&self.max_steps) {
            return Err(Error::invalid(
                Parameter::MaxSteps,
                format!("must be within 1-{MAX_STEPS}, got {}", self.max_steps),
            ));
        }
        Ok(())
    }
}

/// The largest step limit (`--max-steps`, the failure study's `short_max_steps`): 10⁶ steps,
/// over half an hour of simulated fall at the default time step.
pub const MAX_STEPS: usize = 1_000_000;

/// The stiffest contacts, Hz: as many as the finest time step's steps per second
/// ([`MIN_DT`]); a stiffer constraint is not resolved by any step.
pub const MAX_CONTACT_HZ: f64 = 1e6;

/// The shortest time step, s (10⁶ steps per second; a disk's fall then outlasts any step limit).
pub const MIN_DT: f64 = 1e-6;
/// The longest time step, s (30 steps per second, the failure study's coarse solver: coarser
/// steps let a falling disk pass through the pile and leave the box).
pub const MAX_DT: f64 = 1.0 / 30.0;
