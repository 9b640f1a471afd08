//! Scenario files: what a comparison runs (`compare/*.toml`).
//!
//! A scenario names the box, the gradings, the seeds and the strategies of the ensemble, and the
//! settings of the one-step replays, the speed–accuracy sweeps, the failure modes and the
//! boundary-effect study. Every table has defaults, so a scenario need only say what differs from
//! the paper's set-up.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::deposition::{StopRule, StrategyKind, StrategyParams};
use crate::error::{num, Error, Result};
use crate::grading::Grading;
use crate::packing::BoxSpec;
use crate::rng::RngKind;
use crate::Mm;

/// The most seeds of a range (`seeds.count` and the studies'): 500 times the paper scenario's
/// 20, while the runs' records (allocated up front) stay small; 10⁹ tried 3.2 GB.
pub(crate) const MAX_SEEDS: usize = 10_000;

/// The most entries of a scenario's lists (gradings, grid spacings, solver settings, widths,
/// classes) and of the gallery: each entry is a set of runs.
pub(crate) const MAX_LIST: usize = 100;

/// The phases of a comparison run, in order, as its progress and `timings.md` name them: the
/// keys `budget_seconds` may have.
pub const PHASES: [&str; 7] = [
    "ensemble", "replays", "sweeps", "failures", "boundary", "statics", "friction",
];

/// The most middle-product seed pairs the failure study tries (each follows up to
/// `compare::failures::KONISHI_LIFE_LIMIT` numbers): 50 times the paper's 2000.
pub(crate) const MAX_KONISHI_SEED_PAIRS: usize = 100_000;

/// Seeds `first`, `first + 1`, …, `first + count − 1` of the pcg generator.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeedRange {
    /// The first seed.
    pub first: u64,
    /// How many seeds.
    pub count: usize,
}

impl SeedRange {
    /// The seeds, ascending.
    pub fn seeds(&self) -> impl Iterator<Item = u64> {
        self.first..self.first + self.count as u64
    }
}

/// The one-step replays (report part 2).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AgreementSettings {
    /// Run them (default true).
    pub enabled: bool,
    /// How many of the worst disagreements the gallery draws (default 6).
    pub gallery: usize,
}

impl Default for AgreementSettings {
    fn default() -> Self {
        AgreementSettings {
            enabled: true,
            gallery: 6,
        }
    }
}

/// A rigid-body setting of the sweep: time step and contact stiffness.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSetting {
    /// Time steps per simulated second (dt = 1 / steps_per_second).
    pub steps_per_second: f64,
    /// Contact natural frequency, Hz.
    pub contact_hz: f64,
}

impl SolverSetting {
    /// The default rigid-body parameters with this time step and contact stiffness.
    pub fn params(&self) -> crate::deposition::RigidBodyParams {
        crate::deposition::RigidBodyParams {
            dt: 1.0 / self.steps_per_second,
            contact_hz: self.contact_hz,
            ..Default::default()
        }
    }

    /// The strategies' default parameters, the rigid-body ones with `solver`'s time step and
    /// contact stiffness when given.
    pub(crate) fn strategy_params(solver: Option<&SolverSetting>) -> StrategyParams {
        StrategyParams {
            rigid_body: solver.map_or_else(Default::default, SolverSetting::params),
            ..Default::default()
        }
    }

    /// `1/480 s, 960 Hz`.
    pub fn label(&self) -> String {
        format!(
            "1/{} s, {} Hz",
            num(self.steps_per_second),
            num(self.contact_hz)
        )
    }
}

/// The speed–accuracy sweeps (report part 4).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SweepSettings {
    /// Run them (default true).
    pub enabled: bool,
    /// The grading whose envelope packings serve as the replayed piles (default "A").
    pub grading: String,
    /// Seeds of those piles (default 1–3).
    pub seeds: SeedRange,
    /// Envelope grid spacings, mm (default 2, 1, 0.5, 0.25, 0.1, 0.05).
    pub dx: Vec<Mm>,
    /// The converged envelope reference, mm (default 0.01).
    pub dx_reference: Mm,
    /// Rigid-body settings, coarse to fine (default 120/120, 240/240, 240/480, 480/960,
    /// 960/1920 steps per s / Hz).
    pub rapier: Vec<SolverSetting>,
    /// The converged rigid-body reference (default 1920 steps per s, 1920 Hz).
    pub rapier_reference: SolverSetting,
}

impl Default for SweepSettings {
    fn default() -> Self {
        let s = |steps_per_second, contact_hz| SolverSetting {
            steps_per_second,
            contact_hz,
        };
        SweepSettings {
            enabled: true,
            grading: "A".into(),
            seeds: SeedRange { first: 1, count: 3 },
            dx: vec![2.0, 1.0, 0.5, 0.25, 0.1, 0.05],
            dx_reference: 0.01,
            rapier: vec![
                s(120.0, 120.0),
                s(240.0, 240.0),
                s(240.0, 480.0),
                s(480.0, 960.0),
                s(960.0, 1920.0),
            ],
            rapier_reference: s(1920.0, 1920.0),
        }
    }
}

/// The failure modes (report part 5).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FailureSettings {
    /// Run them (default true).
    pub enabled: bool,
    /// Seeds for the rigid-body and extreme-grading probes (default 1–3).
    pub seeds: SeedRange,
    /// Too coarse a time step and too soft contacts (default 30 steps per s, 30 Hz).
    pub coarse_solver: SolverSetting,
    /// A step limit too small for disks to settle (default 60).
    pub short_max_steps: usize,
    /// The extreme grading: (diameter mm, mass %) pairs (default 2 mm 0.2 %, 50 mm 99.8 %: a
    /// 25:1 size ratio with about as many small disks as large ones).
    pub extreme_grading: Vec<(Mm, f64)>,
    /// How many random seed pairs of the middle-product generator to try (default 2000).
    pub konishi_seed_pairs: usize,
    /// How many numbers a paper-sized packing needs (default 400: 200 trials).
    pub konishi_numbers_needed: u64,
}

impl Default for FailureSettings {
    fn default() -> Self {
        FailureSettings {
            enabled: true,
            seeds: SeedRange { first: 1, count: 3 },
            coarse_solver: SolverSetting {
                steps_per_second: 30.0,
                contact_hz: 30.0,
            },
            short_max_steps: 60,
            extreme_grading: vec![(2.0, 0.2), (50.0, 99.8)],
            konishi_seed_pairs: 2000,
            konishi_numbers_needed: 400,
        }
    }
}

/// The boundary-effect study (report part 6).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BoundarySettings {
    /// Run it (default true).
    pub enabled: bool,
    /// Grading (default "B").
    pub grading: String,
    /// Seeds per width (default 1–10).
    pub seeds: SeedRange,
    /// Box widths, mm, ascending (default 250, 500, 1000, 2000); the height stays the scenario's.
    pub widths: Vec<Mm>,
    /// The interior window leaves out a band this wide at each wall, mm (default 50, the largest
    /// preset diameter).
    pub wall_band: Mm,
    /// Strategies to run (default envelope only).
    pub strategies: Vec<StrategyKind>,
    /// Widths per strategy: a strategy listed here runs only the first (narrowest) N of `widths`
    /// (default: every strategy runs every width), e.g. `strategy_widths = { rapier-fixed = 1 }`
    /// for a strategy that costs a thousand times the others and repeats another's void ratios.
    /// A strategy not run at the widest width has no bulk value of its own, so no wall effect.
    pub strategy_widths: std::collections::BTreeMap<StrategyKind, usize>,
    /// The time step and contact stiffness of the study's rapier runs (default: the strategies'
    /// own, 1/480 s and 960 Hz). A void ratio needs far less than the one-step accuracy those
    /// defaults buy: the sweep's 1/240 s, 480 Hz places 95 % of disks within about 0.05 mm of
    /// the converged rest, for under half the solver steps, and the wide boxes' rapier runs
    /// are most of the study's cost.
    pub solver: Option<SolverSetting>,
}

impl Default for BoundarySettings {
    fn default() -> Self {
        BoundarySettings {
            enabled: true,
            grading: "B".into(),
            seeds: SeedRange {
                first: 1,
                count: 10,
            },
            widths: vec![250.0, 500.0, 1000.0, 2000.0],
            wall_band: 50.0,
            strategies: vec![StrategyKind::Envelope],
            strategy_widths: Default::default(),
            solver: None,
        }
    }
}

/// A comparison scenario.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, used in file names.
    pub name: String,
    /// One line for the report's title (default: the name).
    #[serde(default)]
    pub title: String,
    /// Where the report goes, relative to the scenario file's folder (default: the name).
    #[serde(default)]
    pub output: Option<PathBuf>,
    /// Gradings: presets or grading files (relative to the scenario file).
    pub gradings: Vec<String>,
    /// The pcg seeds of the ensemble.
    pub seeds: SeedRange,
    /// Default pcg.
    #[serde(default = "default_rng")]
    pub rng: RngKind,
    /// The ensemble's strategies, in the report's order.
    pub strategies: Vec<StrategyKind>,
    /// Seeds per strategy: a strategy listed here runs only the first N of `seeds` (default:
    /// every strategy runs every seed), e.g. `strategy_seeds = { rapier-dynamic = 8 }` for a
    /// strategy whose packings cost a hundred times the others'.
    #[serde(default)]
    pub strategy_seeds: std::collections::BTreeMap<StrategyKind, usize>,
    /// The box, `[box]` (default B = 250, H = 125, ΔH = 10 mm, the paper's).
    #[serde(default, rename = "box")]
    pub box_spec: BoxSpec,
    /// Default 10, the paper's.
    #[serde(default = "default_max_discards")]
    pub max_discards: usize,
    /// Run `check --physics` on every packing (default true).
    #[serde(default = "default_true")]
    pub physics_check: bool,
    /// How that check frees the disks (default `fixed`: each disk alone, the others held, the
    /// paper's assumption 1). With `dynamic` every disk is freed at once, and frictionless every
    /// packing made on a fixed pile spreads (floor disks slide apart under the disks they carry),
    /// so the check would flag the fixed-pile assumption itself rather than the lid.
    #[serde(default = "default_physics_pile")]
    pub physics_pile: crate::deposition::PileMode,
    /// Friction coefficient of that check (default 0, as the deposition).
    #[serde(default)]
    pub physics_friction: f64,
    /// Wall-clock budget per phase (ensemble, replays, sweeps, failures, boundary…), seconds on
    /// an idle 2-core machine with 2 threads (default none): `timings.md` sets each beside the
    /// time measured, so a phase that outgrows its share of the main job shows.
    #[serde(default)]
    pub budget_seconds: std::collections::BTreeMap<String, f64>,
    /// The one-step replays, `[agreement]`.
    #[serde(default)]
    pub agreement: AgreementSettings,
    /// The speed–accuracy sweeps, `[sweep]`.
    #[serde(default)]
    pub sweep: SweepSettings,
    /// The failure modes, `[failures]`.
    #[serde(default)]
    pub failures: FailureSettings,
    /// The boundary-effect study, `[boundary]`.
    #[serde(default)]
    pub boundary: BoundarySettings,
    /// Whole-pile statics (report part 7): run when the scenario has a `[statics]` table.
    #[serde(default = "statics_off")]
    pub statics: super::statics::StaticsSettings,
    /// Friction coefficients μ of the friction axis, ascending (default none: not run): the
    /// moving pile and rapier's fixed pile at each μ on identical draws (`compare --friction`).
    #[serde(default)]
    pub friction: Vec<f64>,
    /// That axis's grading, seeds and solver.
    #[serde(default)]
    pub friction_axis: super::friction::FrictionSettings,
    /// The folder of the scenario file (grading files and the output are relative to it).
    #[serde(skip)]
    pub base_dir: PathBuf,
}

fn default_rng() -> RngKind {
    RngKind::default()
}
fn default_max_discards() -> usize {
    10
}
fn default_physics_pile() -> crate::deposition::PileMode {
    crate::deposition::PileMode::Fixed
}
fn statics_off() -> super::statics::StaticsSettings {
    super::statics::StaticsSettings {
        enabled: false,
        ..Default::default()
    }
}
fn default_true() -> bool {
    true
}

/// The scenario `grainpack compare` runs without an argument, as a path in the repository.
pub const DEFAULT_SCENARIO: &str = "compare/paper.toml";

/// That scenario's text, built into the binary, so that `grainpack compare` runs anywhere.
pub(crate) const PAPER_SCENARIO_TOML: &str = include_str!("../../compare/paper.toml");

/// Where the built-in scenario's report goes outside the repository, relative to the current
/// directory.
pub const BUILT_IN_OUTPUT: &str = "grainpack-paper";

/// Where a scenario's relative paths (gradings, the report folder) start: the scenario file's
/// folder, or the current folder for a scenario read from a stream (a FIFO, `/dev/stdin`,
/// `<(cat s.toml)`), whose folder (`/dev/fd`) holds nothing of the user's.
pub fn scenario_base_dir(path: &Path) -> PathBuf {
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        return PathBuf::new();
    }
    path.parent().map(Path::to_path_buf).unwrap_or_default()
}

/// Parses scenario `text` (read from `path`) as a `T`: an error is one line naming the file, the
/// field's path (`scaling.series[0].width`) and the line.
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, path: &Path) -> Result<T> {
    let line_of = |e: &toml::de::Error| {
        e.span()
            .map(|s| format!(" (line {})", text[..s.start].matches('\n').count() + 1))
            .unwrap_or_default()
    };
    let de = toml::Deserializer::parse(text).map_err(|e| {
        Error::file(
            path,
            "",
            format!("is not TOML: {}{}", e.message(), line_of(&e)),
        )
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let field = e.path().to_string();
        let field = if field == "." || field == "?" {
            String::new()
        } else {
            field
        };
        let inner = e.into_inner();
        Error::file(
            path,
            field,
            format!("{}{}", inner.message(), line_of(&inner)),
        )
    })
}

impl Scenario {
    /// Reads and validates a scenario file (once, capped: it may be a stream).
    pub fn load(path: &Path) -> Result<Scenario> {
        let text = crate::io::read_text(path)?;
        Self::from_toml(&text, path)
    }

    /// The paper scenario built into the binary (`compare/paper.toml` as it was compiled), its
    /// report going to [`BUILT_IN_OUTPUT`] in the current directory.
    pub fn built_in() -> Scenario {
        let mut scenario = Self::from_toml(PAPER_SCENARIO_TOML, Path::new(DEFAULT_SCENARIO))
            .expect("the built-in scenario is valid (a test loads it)");
        scenario.base_dir = PathBuf::new();
        scenario.output = Some(PathBuf::from(BUILT_IN_OUTPUT));
        scenario
    }

    /// Parses and validates scenario `text`; `path` names it in errors, and its folder is the
    /// base of the scenario's relative paths.
    pub fn from_toml(text: &str, path: &Path) -> Result<Scenario> {
        let mut scenario: Scenario = parse_toml(text, path)?;
        scenario.base_dir = scenario_base_dir(path);
        if scenario.title.is_empty() {
            scenario.title = scenario.name.clone();
        }
        scenario.validate(path)?;
        Ok(scenario)
    }

    /// How many of `seeds` the ensemble runs `strategy` on.
    pub(crate) fn seed_count(&self, strategy: StrategyKind) -> usize {
        self.strategy_seeds
            .get(&strategy)
            .copied()
            .unwrap_or(self.seeds.count)
    }

    /// The boundary study's widths `strategy` runs (the first N of `boundary.widths`).
    pub(crate) fn boundary_widths(&self, strategy: StrategyKind) -> &[Mm] {
        let widths = &self.boundary.widths;
        let n = self.boundary.strategy_widths.get(&strategy).copied();
        &widths[..n.unwrap_or(widths.len()).min(widths.len())]
    }

    /// The paper's stop rule with the scenario's discard count.
    pub fn stop_rule(&self) -> StopRule {
        StopRule {
            max_discards: self.max_discards,
            max_particles: None,
        }
    }

    /// The report folder.
    pub fn output_dir(&self) -> PathBuf {
        self.base_dir.join(
            self.output
                .clone()
                .unwrap_or_else(|| PathBuf::from(&self.name)),
        )
    }

    /// Resolves a grading name of the scenario: a preset, or a file relative to the scenario.
    pub fn grading(&self, spec: &str) -> Result<Grading> {
        if let Some(g) = Grading::find_preset(spec) {
            return Ok(g);
        }
        Grading::from_preset_or_file(&self.base_dir.join(spec).to_string_lossy())
    }

    /// [`Scenario::grading`] checked against a box of `width`, a file's class too wide named by
    /// the file.
    fn grading_for_width(&self, spec: &str, width: Mm) -> Result<Grading> {
        match Grading::find_preset(spec) {
            Some(g) => g.check_fits_width(width).map(|_| g),
            None => Grading::from_preset_or_file_for_width(
                &self.base_dir.join(spec).to_string_lossy(),
                width,
            ),
        }
    }

    /// The failure probe's extreme grading as a [`Grading`].
    pub(crate) fn extreme_grading(&self) -> Grading {
        Grading {
            name: "extreme".into(),
            description: Some("size-ratio probe".into()),
            classes: self
                .failures
                .extreme_grading
                .iter()
                .map(|&(diameter, percent)| crate::grading::SizeClass { diameter, percent })
                .collect(),
        }
    }

    /// Refuses a box too low for any disk of `grading` (named by `field`): every packing would
    /// be empty, and the run would fail only at its end.
    fn check_fits_height(&self, path: &Path, grading: &Grading, field: &str) -> Result<()> {
        let smallest = grading
            .classes
            .iter()
            .filter(|c| c.percent > 0.0)
            .map(|c| c.diameter)
            .fold(f64::INFINITY, f64::min);
        let ceiling = self.box_spec.ceiling();
        if smallest > ceiling {
            return Err(Error::file(
                path,
                "box.height",
                format!(
                    "H + ΔH = {} mm is lower than the smallest disk of {field} ({} mm): no disk can be deposited",
                    num(ceiling),
                    num(smallest)
                ),
            ));
        }
        Ok(())
    }

    fn validate(&self, path: &Path) -> Result<()> {
        let bad = |field: &str, reason: String| Error::file(path, field, reason);
        // A library error restated under the scenario's field.
        let under = |field: String| move |e: Error| bad(&field, restated(&field, &e));
        self.statics.validate(bad)?;
        let checking = self.statics.enabled && self.statics.check_seeds > 0;
        for (i, g) in self
            .statics
            .lammps_gradings
            .iter()
            .enumerate()
            .filter(|_| checking)
        {
            if !self.gradings.contains(g) {
                return Err(bad(
                    &format!("statics.lammps_gradings[{i}]"),
                    format!("{g} is not one of the scenario's gradings"),
                ));
            }
        }
        // The default (rolling) need not be in a scenario; a strategy named must.
        let default = super::statics::StaticsSettings::default().check_strategies;
        for (i, k) in self
            .statics
            .check_strategies
            .iter()
            .enumerate()
            .filter(|_| checking && self.statics.check_strategies != default)
        {
            if !self.strategies.contains(k) {
                return Err(bad(
                    &format!("statics.check_strategies[{i}]"),
                    format!("{} is not one of the scenario's strategies", k.name()),
                ));
            }
        }
        if self.name.is_empty() || self.name.contains(['/', '\\']) {
            return Err(bad("name", "must be a plain non-empty name".into()));
        }
        if self.rng != RngKind::Pcg {
            return Err(bad(
                "rng",
                "scenarios draw with pcg seeds (a konishi seed is a pair of 6-digit numbers, and \
                 most pairs degenerate); run konishi packings with `pack --rng konishi`"
                    .into(),
            ));
        }
        if self.gradings.is_empty() {
            return Err(bad("gradings", "needs at least one grading".into()));
        }
        if self.strategies.is_empty() {
            return Err(bad("strategies", "needs at least one strategy".into()));
        }
        for (field, list) in [
            ("gradings", self.gradings.clone()),
            (
                "strategies",
                self.strategies
                    .iter()
                    .map(|s| s.name().to_string())
                    .collect(),
            ),
            (
                "boundary.strategies",
                self.boundary
                    .strategies
                    .iter()
                    .map(|s| s.name().to_string())
                    .collect(),
            ),
        ] {
            if let Some(i) = (1..list.len()).find(|&i| list[..i].contains(&list[i])) {
                return Err(bad(
                    &format!("{field}[{i}]"),
                    format!(
                        "\"{}\" is listed twice (its runs would count twice)",
                        list[i]
                    ),
                ));
            }
        }
        for (field, range, min) in [
            ("seeds", self.seeds, 1),
            (
                "sweep.seeds",
                self.sweep.seeds,
                usize::from(self.sweep.enabled),
            ),
            (
                "failures.seeds",
                self.failures.seeds,
                usize::from(self.failures.enabled),
            ),
            (
                "boundary.seeds",
                self.boundary.seeds,
                if self.boundary.enabled { 2 } else { 0 },
            ),
            (
                "friction_axis.seeds",
                self.friction_axis.seeds,
                if self.friction.is_empty() { 0 } else { 2 },
            ),
        ] {
            if range.count < min || range.count > MAX_SEEDS {
                return Err(bad(
                    &format!("{field}.count"),
                    format!("must be within {min}-{MAX_SEEDS}, got {}", range.count),
                ));
            }
            if range.first.checked_add(range.count as u64).is_none() {
                return Err(bad(
                    &format!("{field}.first"),
                    "the range runs past the largest seed".into(),
                ));
            }
        }
        for (&strategy, &count) in &self.strategy_seeds {
            let field = format!("strategy_seeds.{}", strategy.name());
            if !self.strategies.contains(&strategy) {
                return Err(bad(&field, "is not one of `strategies`".into()));
            }
            if count == 0 || count > self.seeds.count {
                return Err(bad(
                    &field,
                    format!("must be within 1-{} (seeds.count)", self.seeds.count),
                ));
            }
        }
        for (phase, &seconds) in &self.budget_seconds {
            if !PHASES.contains(&phase.as_str()) {
                return Err(bad(
                    &format!("budget_seconds.{phase}"),
                    format!("is not a phase of the run: one of {}", PHASES.join(", ")),
                ));
            }
            if !(seconds.is_finite() && seconds > 0.0) {
                return Err(bad(
                    &format!("budget_seconds.{phase}"),
                    format!("must be a positive number of seconds, got {}", num(seconds)),
                ));
            }
        }
        if !(self.physics_friction.is_finite() && self.physics_friction >= 0.0) {
            return Err(bad(
                "physics_friction",
                format!(
                    "must be a non-negative number, got {}",
                    num(self.physics_friction)
                ),
            ));
        }
        self.stop_rule()
            .validate()
            .map_err(under("max_discards".into()))?;
        super::friction::check_frictions(&self.friction).map_err(|(i, reason)| match i {
            Some(i) => bad(&format!("friction[{i}]"), reason),
            None => bad("friction", reason),
        })?;
        if self.agreement.gallery > MAX_LIST {
            return Err(bad(
                "agreement.gallery",
                format!("must be at most {MAX_LIST}, got {}", self.agreement.gallery),
            ));
        }
        for (field, len) in [
            ("gradings", self.gradings.len()),
            ("sweep.dx", self.sweep.dx.len()),
            ("sweep.rapier", self.sweep.rapier.len()),
            ("boundary.widths", self.boundary.widths.len()),
            (
                "failures.extreme_grading",
                self.failures.extreme_grading.len(),
            ),
        ] {
            if len > MAX_LIST {
                return Err(bad(field, format!("has {len} entries, at most {MAX_LIST}")));
            }
        }
        self.box_spec.validate().map_err(|e| {
            let field = match &e {
                Error::InvalidParameter { parameter, .. } => format!("box.{parameter}"),
                _ => "box".into(),
            };
            bad(&field, restated(&field, &e))
        })?;
        let narrowest = self
            .boundary
            .widths
            .first()
            .copied()
            .unwrap_or(self.box_spec.width);
        let gradings = self
            .gradings
            .iter()
            .enumerate()
            .map(|(i, g)| (format!("gradings[{i}]"), g, self.box_spec.width));
        let studies = [
            (
                "sweep.grading".to_string(),
                &self.sweep.grading,
                self.box_spec.width,
            ),
            (
                "boundary.grading".to_string(),
                &self.boundary.grading,
                narrowest.min(self.box_spec.width),
            ),
            (
                "friction_axis.grading".to_string(),
                &self.friction_axis.grading,
                self.box_spec.width,
            ),
        ];
        for (field, g, width) in gradings.chain(studies) {
            let grading = self
                .grading_for_width(g, width)
                .map_err(under(field.clone()))?;
            self.check_fits_height(path, &grading, &field)?;
        }
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, format!("must be positive, got {}", num(v))))
            }
        };
        if self.sweep.enabled {
            if self.sweep.dx.is_empty() {
                return Err(bad("sweep.dx", "needs at least one grid spacing".into()));
            }
            let dxs = self
                .sweep
                .dx
                .iter()
                .enumerate()
                .map(|(i, &dx)| (format!("sweep.dx[{i}]"), dx));
            for (field, dx) in
                dxs.chain([("sweep.dx_reference".to_string(), self.sweep.dx_reference)])
            {
                crate::deposition::EnvelopeParams { dx }
                    .check_grid(self.box_spec.width)
                    .map_err(under(field))?;
            }
        }
        let solvers = self
            .sweep
            .rapier
            .iter()
            .enumerate()
            .map(|(i, s)| (format!("sweep.rapier[{i}]"), s));
        let others = [
            (
                "sweep.rapier_reference".to_string(),
                &self.sweep.rapier_reference,
            ),
            (
                "failures.coarse_solver".to_string(),
                &self.failures.coarse_solver,
            ),
        ];
        let boundary = self
            .boundary
            .solver
            .iter()
            .map(|s| ("boundary.solver".to_string(), s));
        let friction = self
            .friction_axis
            .solver
            .iter()
            .map(|s| ("friction_axis.solver".to_string(), s));
        for (field, s) in solvers.chain(others).chain(boundary).chain(friction) {
            positive(&format!("{field}.steps_per_second"), s.steps_per_second)?;
            positive(&format!("{field}.contact_hz"), s.contact_hz)?;
            s.params().validate().map_err(under(field))?;
        }
        if self.boundary.enabled {
            let widths = &self.boundary.widths;
            if widths.is_empty() || widths.windows(2).any(|w| w[1] <= w[0]) {
                return Err(bad(
                    "boundary.widths",
                    "must be a non-empty ascending list".into(),
                ));
            }
            if self.boundary.strategies.is_empty() {
                return Err(bad(
                    "boundary.strategies",
                    "needs at least one strategy".into(),
                ));
            }
            for (&strategy, &count) in &self.boundary.strategy_widths {
                let field = format!("boundary.strategy_widths.{}", strategy.name());
                if !self.boundary.strategies.contains(&strategy) {
                    return Err(bad(&field, "is not one of `boundary.strategies`".into()));
                }
                if count == 0 || count > widths.len() {
                    return Err(bad(
                        &field,
                        format!("must be within 1-{} (boundary.widths)", widths.len()),
                    ));
                }
            }
            for (i, &w) in widths.iter().enumerate() {
                if !(w.is_finite() && w > 0.0 && w <= 1e6) {
                    return Err(bad(
                        &format!("boundary.widths[{i}]"),
                        format!("must be within (0, 1e6] mm, got {}", num(w)),
                    ));
                }
                let band = self.boundary.wall_band;
                if !(band >= 0.0 && 2.0 * band < w) {
                    return Err(bad(
                        "boundary.wall_band",
                        format!(
                            "two bands of {} mm leave no interior in a {} mm box",
                            num(band),
                            num(w)
                        ),
                    ));
                }
            }
        }
        if self.failures.enabled {
            crate::deposition::RigidBodyParams {
                max_steps: self.failures.short_max_steps,
                ..Default::default()
            }
            .validate()
            .map_err(under("failures.short_max_steps".into()))?;
            let extreme = self.extreme_grading();
            extreme
                .validate()
                .map_err(under("failures.extreme_grading".into()))?;
            extreme
                .check_fits_width(self.box_spec.width)
                .map_err(under("failures.extreme_grading".into()))?;
            self.check_fits_height(path, &extreme, "failures.extreme_grading")?;
            if self.failures.konishi_seed_pairs > MAX_KONISHI_SEED_PAIRS {
                return Err(bad(
                    "failures.konishi_seed_pairs",
                    format!(
                        "must be at most {MAX_KONISHI_SEED_PAIRS}, got {}",
                        self.failures.konishi_seed_pairs
                    ),
                ));
            }
            let needed = self.failures.konishi_numbers_needed;
            if needed > crate::compare::failures::KONISHI_LIFE_LIMIT {
                return Err(bad(
                    "failures.konishi_numbers_needed",
                    format!(
                        "must be at most {} (the longest life the probe follows), got {needed}",
                        crate::compare::failures::KONISHI_LIFE_LIMIT
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// A library error's message under the scenario field `field`: without the parameter's name
/// when the field is that parameter (`box.width: must be …`, not `box.width: width: must be …`).
fn restated(field: &str, error: &Error) -> String {
    match error {
        Error::InvalidParameter { parameter, reason }
            if field.rsplit('.').next() == Some(parameter.name()) =>
        {
            reason.to_string()
        }
        other => other.to_string(),
    }
}
