//! `--method lammps`: the moving pile deposited in LAMMPS, one disk at a time, the reference
//! rapier's moving pile ([`MovingPileDeposition`](crate::deposition::MovingPileDeposition),
//! `--method rapier --pile dynamic`) is held to.
//!
//! The driver ([`deposit`](crate::deposition::deposit)) applies the draws and the paper's stop
//! rule as for every strategy. Each disk is released where rapier's moving pile releases it
//! ([`Pile::release_point`]: between the walls, [`LammpsDepositionParams::release_gap`] above
//! the highest boundary line of the pile as it is now), and the whole pile is free: every disk
//! is integrated (the group `mobile` is all of them) until one settle window is quiet
//! ([`LammpsParams::settle_window`]), or for [`LammpsDepositionParams::time_limit`] simulated
//! seconds, after which the disk is recorded unsettled. A disk that comes to rest above H + ΔH
//! is deleted, and the pile keeps what it did to it (as rapier's moving pile: the disks stay
//! where its load moved them). The contact model ([`ContactModel::for_scene`]) is the one of the
//! deepest pile the box holds (H + ΔH) and of the run's radii
//! ([`LammpsDepositionParams::r_min`], `r_max`), fixed for the whole run.
//!
//! One LAMMPS process per packing, driven through its standard input: after each settle it
//! writes every disk's centre to a dump (`write_dump … id x y`, 17 digits) and prints a marker
//! line that grainpack waits for (to a file: this LAMMPS buffers its screen output to a pipe,
//! see `Lammps::session`); the dump is what is read.
//!
//! ## Cost
//! Every disk is integrated in every settle, so a packing of N disks costs about N²/2 disk-steps
//! times the steps of a settle (a time step of 6.1e-6 s for the presets' 20–50 mm disks in the
//! paper's box, 8,170 steps a settle window of 0.05 s). Measured on the paper's box: 8–9 s of wall time a
//! trial, 400–500 s a packing, where rapier's moving pile takes 1.5 s ([`MAX_LAMMPS_DISKS`]).
//!
//! ## References
//! LAMMPS documentation: `create_atoms` (`single`), `set` (`diameter`, `density/disc`),
//! `delete_atoms` (`compress no`), `write_dump`, `print`, `include`, and "Command-line options"
//! (input read from standard input without `-in`); Konishi (1971) §3 (the stop rule).

use crate::parameter::{Parameter, Reason};
use std::fmt::Write;

use serde::{Deserialize, Serialize};

use super::{Pile, Rest, RigidBodyParams, Work};
use crate::error::{num, DepositionFailure, Error, Result};
use crate::geometry::Disk;
use crate::lammps::{
    lammps_number, marker, packing_to_lammps, read_centres, set_up, ContactModel, Friction, Lammps,
    LammpsParams, Session, SETTLE_LOOP,
};
use crate::packing::{BoxSpec, Packing};
use crate::scratch::ScratchFolder;
use crate::Mm;

/// The settings of `--method lammps`: the engine's, and what the deposition adds to them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LammpsDepositionParams {
    /// Coulomb friction μ between disks and of the floor and walls (`--friction`). Default 0, as
    /// rapier's.
    pub friction: f64,
    /// Simulated time each disk's settle may take, s (`--time-limit`); a disk still moving then
    /// is recorded unsettled. Default 10: at 1 s most disks of a frictionless pile were still
    /// rolling.
    pub time_limit: f64,
    /// How far above the pile a disk is released, mm. Default 0.5, rapier's
    /// ([`RigidBodyParams::release_gap`]).
    pub release_gap: Mm,
    /// The smallest radius the run's disks may have, mm: with [`Self::r_max`] it sets the
    /// contact model. Default 10 (the presets' 20 mm class); `pack` sets it from the grading or
    /// the draws file.
    pub r_min: Mm,
    /// The largest radius, mm. Default 25 (the presets' 50 mm class).
    pub r_max: Mm,
    /// The engine's settings (default [`LammpsParams::default`]).
    pub engine: LammpsParams,
}

impl Default for LammpsDepositionParams {
    fn default() -> Self {
        LammpsDepositionParams {
            friction: 0.0,
            time_limit: 10.0,
            release_gap: RigidBodyParams::default().release_gap,
            r_min: 10.0,
            r_max: 25.0,
            engine: LammpsParams::default(),
        }
    }
}

/// The longest `--time-limit` a settle may have, s: at about 4·10⁴ steps per simulated second
/// on the paper's box, more would run for hours.
pub const MAX_LAMMPS_TIME_LIMIT: f64 = 1000.0;

/// The most disks of radius [`LammpsDepositionParams::r_min`] the box may hold (its area up to
/// H + ΔH over π r_min²: an upper bound on what it holds, stricter than the count by the mean
/// disk area): every disk is integrated in every settle, so the cost grows about as the square
/// of the disks.
///
/// Measured (`pack --method lammps --grading A|B --seed 1`, the paper's box 250 × 125 mm, ΔH
/// 10, μ 0, one rank, on 2 cores shared with another session and a build): A 41 disks in 51
/// trials, 408 s (8.0 s a trial); B 47 disks in 57 trials, 493 s (8.6 s a trial). That box
/// holds 107 disks of 10 mm by this count; 200, about twice its area, is some (77/41)² ≈ 3.5
/// times A's cost, about 25 minutes.
pub const MAX_LAMMPS_DISKS: usize = 200;

impl LammpsDepositionParams {
    /// Checks every field against its range, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        Error::check_non_negative(Parameter::Friction, self.friction)?;
        if !(self.time_limit.is_finite()
            && self.time_limit > 0.0
            && self.time_limit <= MAX_LAMMPS_TIME_LIMIT)
        {
            return Err(Error::invalid(
                Parameter::TimeLimit,
                format!(
                    "must be a positive number of s up to {}, got {}",
                    num(MAX_LAMMPS_TIME_LIMIT),
                    num(self.time_limit)
                ),
            ));
        }
        if !(self.release_gap.is_finite() && self.release_gap >= 0.0) {
            return Err(Error::invalid(
                Parameter::LammpsReleaseGap,
                format!(
                    "must be a non-negative number of mm, got {}",
                    num(self.release_gap)
                ),
            ));
        }
        if !(self.r_min.is_finite() && self.r_min > 0.0) {
            return Err(Error::invalid(
                Parameter::LammpsRMin,
                format!("must be a positive number of mm, got {}", num(self.r_min)),
            ));
        }
        if !(self.r_max.is_finite() && self.r_max >= self.r_min) {
            return Err(Error::invalid(
                Parameter::LammpsRMax,
                format!(
                    "must be a number of mm at least r_min ({}), got {}",
                    num(self.r_min),
                    num(self.r_max)
                ),
            ));
        }
        self.engine.validate()
    }

    /// How many disks of radius `r_min` the box's area up to H + ΔH holds.
    pub fn capacity(&self, box_spec: &BoxSpec) -> f64 {
        box_spec.width * box_spec.ceiling() / (std::f64::consts::PI * self.r_min * self.r_min)
    }
}

/// The moving pile in LAMMPS (`--method lammps`, [`StrategyKind::Lammps`](crate::deposition::StrategyKind::Lammps)).
pub struct LammpsDeposition {
    params: LammpsDepositionParams,
    /// The run's model, set when it begins.
    model: Option<ContactModel>,
    running: Option<Running>,
    /// The kept disks where they are now (the release height reads it).
    pile: Pile,
    /// Where the last settle left every disk, the new one last, until the driver keeps or
    /// discards it.
    pending: Option<(Rest, Vec<Disk>)>,
    /// Commands for LAMMPS from the last trial's end, sent with the next settle's.
    queued: String,
    first_rest: Vec<Rest>,
}

/// One run's LAMMPS: the process, then its folder (fields drop in this order).
struct Running {
    session: Session,
    folder: ScratchFolder,
    /// Steps per settle window.
    window: u64,
}

/// The line LAMMPS prints when a settle is done: `GRAINPACK-DONE k settled windows`.
const DONE: &str = "GRAINPACK-DONE";
/// The line LAMMPS prints when the set-up is done.
const READY: &str = "GRAINPACK-READY";

impl LammpsDeposition {
    /// The LAMMPS moving pile with `params`, checked; LAMMPS itself is found when a run begins.
    pub fn new(params: LammpsDepositionParams) -> Result<Self> {
        params.validate()?;
        Ok(LammpsDeposition {
            params,
            model: None,
            running: None,
            pile: Pile::empty(BoxSpec::default()),
            pending: None,
            queued: String::new(),
            first_rest: Vec::new(),
        })
    }

    /// Its parameters.
    pub fn params(&self) -> &LammpsDepositionParams {
        &self.params
    }

    /// The last run's contact model (`None` before a run).
    pub fn model(&self) -> Option<&ContactModel> {
        self.model.as_ref()
    }

    /// Its parameters as packing files record them (`run.parameters`): the settings, and the
    /// contact model derived from them and the box as `contact_model` once a run has begun.
    pub fn parameters(&self) -> serde_json::Value {
        let mut value = serde_json::to_value(self.params).expect("plain struct serialises");
        if let (Some(model), Some(object)) = (self.model, value.as_object_mut()) {
            object.insert(
                "contact_model".into(),
                serde_json::to_value(model).expect("plain struct serialises"),
            );
        }
        value
    }

    /// Where each disk of the last run's pile first came to rest, in pile order.
    pub fn first_rest(&self) -> &[Rest] {
        &self.first_rest
    }

    /// How far each disk of the last run's pile is from where it first came to rest, mm.
    pub fn displacements(&self) -> Vec<Mm> {
        super::moved_since_rest(self.pile.disks(), &self.first_rest)
    }

    /// Starts a run in `box_spec`: refuses a box too large for it ([`MAX_LAMMPS_DISKS`]),
    /// starts LAMMPS on the empty box (the driver calls it).
    pub(crate) fn begin(&mut self, box_spec: BoxSpec) -> Result<()> {
        self.end();
        let p = self.params;
        p.validate()?;
        let capacity = p.capacity(&box_spec);
        if capacity > MAX_LAMMPS_DISKS as f64 {
            return Err(Error::invalid(
                Parameter::Width,
                Reason::from(format!(
                    "a box of {} × {} mm holds up to {capacity:.0} disks of radius {} mm, more than the {MAX_LAMMPS_DISKS} ",
                    num(box_spec.width),
                    num(box_spec.ceiling()),
                    num(p.r_min)
                ))
                .cite(Parameter::Method)
                .then(" lammps takes (every disk is integrated in every settle: the cost grows as their square); use a smaller ")
                .cite(Parameter::Width)
                .then(" or ")
                .cite(Parameter::Height),
            ));
        }
        self.pile = Pile::empty(box_spec);
        self.pending = None;
        self.queued.clear();
        self.first_rest.clear();
        let model = ContactModel::for_scene(&p.engine, box_spec.ceiling(), p.r_min, p.r_max);
        self.model = Some(model);
        let lammps = Lammps::find(p.engine.ranks)?;
        let folder = ScratchFolder::new("grainpack-lammps-")?;
        let dir = folder.path();
        let write = |name: &str, text: &str| {
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(|source| Error::Io { path, source })
        };
        write(
            "empty.data",
            &packing_to_lammps(&Packing::new("lammps", box_spec)),
        )?;
        write("settle.in", SETTLE_LOOP)?;
        let friction = Friction {
            between_disks: p.friction,
            walls: p.friction,
        };
        let window = model.steps(p.engine.settle_window);
        let windows = (p.time_limit / p.engine.settle_window).ceil().max(1.0) as u64;
        let mut deck = set_up(
            "empty.data",
            &box_spec,
            box_spec.ceiling(),
            (p.r_min, p.r_max),
            &model,
            &p.engine,
            friction,
        );
        let _ = writeln!(
            deck,
            "variable window equal {window}\nvariable windows equal {windows}"
        );
        deck.push_str(&marker(READY));
        let mut session = lammps.session(dir)?;
        session.send(&deck)?;
        session.wait_for(READY)?;
        self.running = Some(Running {
            session,
            folder,
            window,
        });
        Ok(())
    }

    /// Ends the run's LAMMPS, if one runs (the driver calls it after the run, as it ends).
    pub(crate) fn end(&mut self) {
        if let Some(running) = self.running.take() {
            // The pile is read: how LAMMPS ends no longer matters.
            let _ = running.session.finish();
        }
    }

    fn running(&mut self) -> Result<&mut Running> {
        self.running
            .as_mut()
            .ok_or_else(|| Error::Engine("the LAMMPS deposition settles only in a run".into()))
    }
}

impl Drop for LammpsDeposition {
    fn drop(&mut self) {
        self.end();
    }
}

impl crate::deposition::RunPile for LammpsDeposition {
    fn name(&self) -> &'static str {
        crate::deposition::Method::Lammps.name()
    }

    fn settle(&mut self, r: Mm, drop_x: Mm) -> Result<Rest> {
        let box_spec = self.pile.box_spec;
        if !(r.is_finite() && r > 0.0 && 2.0 * r < box_spec.width) {
            return Err(Error::deposition(DepositionFailure::DoesNotFit {
                radius: r,
                width: box_spec.width,
            }));
        }
        let p = self.params;
        if !(p.r_min..=p.r_max).contains(&r) {
            return Err(Error::Engine(format!(
                "a disk of radius {} mm is outside the radii {}–{} mm LAMMPS' contact model was made for",
                num(r),
                num(p.r_min),
                num(p.r_max)
            )));
        }
        let release = self.pile.release_point(r, drop_x, p.release_gap);
        let k = self.pile.len() + 1;
        let n = lammps_number;
        let mut commands = std::mem::take(&mut self.queued);
        let _ = writeln!(
            commands,
            "create_atoms 1 single {} {} 0 units box\nset atom {k} diameter {} density/disc 1.0\ngroup mobile id {k}\ninclude settle.in\nwrite_dump all custom pile.dump id x y modify format float %.17g",
            n(release.x),
            n(release.y),
            n(2.0 * r)
        );
        commands.push_str(&marker(&format!("{DONE} {k} ${{settled}} ${{ran}}")));
        let running = self.running()?;
        running.session.send(&commands)?;
        let words = running.session.wait_for(DONE)?;
        let bad = |why: String| Error::Engine(format!("LAMMPS deposition: {why}"));
        let [id, settled, ran] = &words[..] else {
            return Err(bad(format!("marker `{DONE} {}`", words.join(" "))));
        };
        if id != &k.to_string() {
            return Err(bad(format!("disk {id} reported, {k} settled")));
        }
        let ran: u64 = ran.parse().map_err(|_| bad(format!("`{ran}` windows")))?;
        let steps = (ran * running.window) as usize;
        let centres = read_centres(&running.folder.path().join("pile.dump"), k)?;
        let disks = centres
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let r = if i + 1 == k {
                    r
                } else {
                    self.pile.disks()[i].r
                };
                c.map(|centre| Disk::at(centre, r)).ok_or_else(|| {
                    Error::Engine(format!(
                        "LAMMPS lost disk {} of {k} (it left the box) while disk {k} settled",
                        i + 1
                    ))
                })
            })
            .collect::<Result<Vec<Disk>>>()?;
        let new = disks[k - 1];
        let rest = Rest {
            centre: new.centre(),
            settled: settled == "1",
            work: Work {
                steps,
                body_steps: steps * k,
                ..Work::default()
            },
        };
        self.pending = Some((rest, disks));
        Ok(rest)
    }

    fn end_trial(&mut self, kept: Option<Disk>) {
        let Some((rest, mut disks)) = self.pending.take() else {
            return;
        };
        let new = disks.pop().expect("the new disk is last");
        if kept.is_some() {
            self.first_rest.push(rest);
        } else {
            let k = disks.len() + 1;
            let _ = writeln!(
                self.queued,
                "group gone id {k}\ndelete_atoms group gone compress no\ngroup gone delete"
            );
        }
        // Every disk to where LAMMPS left it: a discarded disk's push stays in the pile.
        self.pile.move_disks(|i, d| *d = disks[i]);
        if kept.is_some() {
            self.pile.push(new);
        }
    }

    fn disks(&self) -> &[Disk] {
        self.pile.disks()
    }

    fn parameters(&self) -> serde_json::Value {
        LammpsDeposition::parameters(self)
    }
}

/// The radii `r_min`, `r_max` of diameters `diameters`, mm (`None` for none).
pub fn radii_of(diameters: impl IntoIterator<Item = Mm>) -> Option<(Mm, Mm)> {
    diameters.into_iter().fold(None, |range, d| {
        let r = d / 2.0;
        Some(range.map_or((r, r), |(lo, hi): (Mm, Mm)| (lo.min(r), hi.max(r))))
    })
}
