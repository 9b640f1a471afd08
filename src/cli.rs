//! The command line (clap derive only; the work is in `commands/` and the library).

use std::path::PathBuf;

use clap::builder::TypedValueParser as _;
use clap::{Args, Parser, Subcommand, ValueEnum};
use grainpack::deposition::{Method, PileMode, RollOff};
use grainpack::packing::BoxSpec;
use grainpack::rng::RngKind;
use grainpack::validate::PhysicsCheckParams;

#[derive(Debug, Parser)]
#[command(
    name = "grainpack",
    version,
    about = "Loose 2D packings of disks by sequential deposition (Konishi 1971), cross-checked against rigid-body physics. All lengths in mm."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Draw particles (size and drop point per trial) and write a draws file.
    Sample(SampleArgs),
    /// Form a packing by sequential deposition.
    Pack(PackArgs),
    /// Check that a packing is overlap-free and inside its box (exit 1 when not).
    Check(CheckArgs),
    /// Draw a packing as SVG, like the paper's Figs. 5-13 (or as PNG for large packings).
    Render(RenderArgs),
    /// Run every strategy on identical draws and write the comparison report.
    Compare(CompareArgs),
    /// Void ratio, contacts, contact-plane fabric and grading of a packing (the paper's Figs. 15-19).
    Analyze(AnalyzeArgs),
    /// Detect contacts (disk pairs, floor, walls) and write the packing with them.
    Contacts(ContactsArgs),
    /// Contact forces under self-weight: can the pile as a whole stand, and on what friction?
    Forces(ForcesArgs),
}

/// The largest `sample --count`.
pub const MAX_COUNT: u64 = 10_000_000;
/// The largest `--max-discards`.
pub const MAX_DISCARDS: u64 = grainpack::deposition::MAX_DISCARDS as u64;
/// The largest `--max-particles`.
pub const MAX_PARTICLES: u64 = grainpack::deposition::MAX_PARTICLES as u64;
/// The largest `pack --max-steps`.
pub const MAX_STEPS: u64 = grainpack::deposition::MAX_STEPS as u64;
/// The largest `pack --max-events`.
pub const MAX_EVENTS: u64 = 1_000_000;
/// The largest `compare --threads`.
pub const MAX_THREADS: u64 = 256;

/// A count flag's parser: an integer in `min..=max`, so that clap names the flag when it is not.
fn count_in(min: u64, max: u64) -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(min..=max)
}

/// Where the particle draws come from: a grading and a generator, or a draws file.
#[derive(Debug, Args)]
pub struct DrawArgs {
    /// Grading: a preset (A, B, C: reconstructions of the paper's Fig. 2) or a grading JSON file.
    // Not `required_unless_present`: `pack --replay` needs no draws; `open_draws` names the
    // missing flag instead.
    #[arg(long, value_name = "PRESET|FILE", conflicts_with = "draws")]
    pub grading: Option<String>,
    /// Seed: N for --rng pcg, X0,X1 (each 0-999999) for --rng konishi.
    #[arg(long, value_name = "SEED", conflicts_with = "draws")]
    pub seed: Option<String>,
    /// Random number generator.
    #[arg(long, value_parser = choice(RNGS), default_value_t = RngKind::default(), conflicts_with = "draws")]
    pub rng: RngKind,
    /// Consume this draws file (from `grainpack sample`) instead of drawing.
    #[arg(long, value_name = "FILE")]
    pub draws: Option<PathBuf>,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct SampleArgs {
    /// Grading: a preset (A, B, C: reconstructions of the paper's Fig. 2) or a grading JSON file.
    #[arg(long, value_name = "PRESET|FILE")]
    pub grading: String,
    /// Seed: N for --rng pcg, X0,X1 (each 0-999999) for --rng konishi.
    #[arg(long)]
    pub seed: String,
    /// Random number generator.
    #[arg(long, value_parser = choice(RNGS), default_value_t = RngKind::default())]
    pub rng: RngKind,
    /// Box width B the drop points span, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = BoxSpec::default().width,
        allow_hyphen_values = true
    )]
    pub width: f64,
    /// Number of draws (trials) to write (at most 10,000,000).
    #[arg(
        long,
        value_name = "N",
        allow_hyphen_values = true,
        value_parser = count_in(1, MAX_COUNT)
    )]
    pub count: usize,
    /// Output file (default: standard output).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// The box and the stop rule.
#[derive(Debug, Args)]
pub struct BoxArgs {
    /// Box width B, mm [default: 250, or the draws file's width].
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub width: Option<f64>,
    /// Prescribed height H, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = BoxSpec::default().height,
        allow_hyphen_values = true
    )]
    pub height: f64,
    /// ΔH: a disk whose top would rise more than this above H is discarded, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = BoxSpec::default().overfill,
        allow_hyphen_values = true
    )]
    pub overfill: f64,
    /// Stop after this many discarded disks (at most 1,000,000) [default: the paper's 10, scaled
    /// with the width in boxes wider than its 250 mm: 10 × B / 250].
    #[arg(
        long,
        value_name = "N",
        allow_hyphen_values = true,
        value_parser = count_in(1, MAX_DISCARDS)
    )]
    pub max_discards: Option<usize>,
    /// Stop after this many deposited disks (at most 10,000,000) [default: no limit].
    #[arg(
        long,
        value_name = "N",
        allow_hyphen_values = true,
        value_parser = count_in(1, MAX_PARTICLES)
    )]
    pub max_particles: Option<usize>,
}

/// The values of a library enum (the library has no clap): each as a file names it, with its help.
type Choices<T> = &'static [(T, &'static str, &'static str)];

/// `--rng`'s values.
pub const RNGS: Choices<RngKind> = &[
    (
        RngKind::Pcg,
        RngKind::Pcg.name(),
        "PCG-64 (rand_pcg's Lcg128Xsl64), seeded with one unsigned integer",
    ),
    (
        RngKind::Konishi,
        RngKind::Konishi.name(),
        "The paper's middle-product generator, seeded with two 6-digit numbers",
    ),
];

/// `pack --pile`'s values.
pub const PILES: Choices<PileMode> = &[
    (
        PileMode::Fixed,
        "fixed",
        "Deposited disks never move (the paper's assumption 1)",
    ),
    (
        PileMode::Dynamic,
        "dynamic",
        "Every disk stays a dynamic body; the pile may rearrange under each new disk",
    ),
];

/// `pack --roll-off`'s values.
pub const ROLL_OFFS: Choices<RollOff> = &[
    (
        RollOff::Right,
        "right",
        "Towards +x (the default, like the envelope's walk when both neighbours are equal)",
    ),
    (RollOff::Left, "left", "Towards −x"),
];

/// A parser of `choices`, by name.
fn choice<T: Copy + Send + Sync + 'static>(
    choices: Choices<T>,
) -> impl clap::builder::TypedValueParser<Value = T> {
    let values = choices
        .iter()
        .map(|&(_, name, help)| clap::builder::PossibleValue::new(name).help(help));
    clap::builder::PossibleValuesParser::new(values).map(move |name: String| {
        choices
            .iter()
            .find(|c| c.1 == name)
            .expect("one of the possible values")
            .0
    })
}

/// `--method`'s parser: the registry's methods, each with its description as its help.
fn method_parser() -> impl clap::builder::TypedValueParser<Value = Method> {
    let values =
        Method::ALL.map(|m| clap::builder::PossibleValue::new(m.name()).help(m.description()));
    clap::builder::PossibleValuesParser::new(values)
        .map(|name: String| name.parse::<Method>().expect("one of the possible values"))
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PackingFormat {
    /// The packing file, grainpack-packing/1.
    Json,
    /// x,y,r per line with a header.
    Csv,
    /// Legacy VTK polydata for ParaView: disks as points with radius and draw, contacts as lines.
    Vtk,
    /// A LAMMPS/LIGGGHTS read_data file, atom style sphere, 2d.
    Lammps,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ContactsFormat {
    /// The packing file with its contacts, grainpack-packing/1.
    Json,
    /// One contact per line: a,a_draw,b,b_draw,normal_x,normal_y,gap_mm.
    Csv,
    /// Legacy VTK polydata for ParaView: disks as points with radius and draw, contacts as lines.
    Vtk,
    /// A LAMMPS/LIGGGHTS read_data file, atom style sphere, 2d (the disks; contacts are not part
    /// of it).
    Lammps,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct PackArgs {
    /// Deposition strategy.
    #[arg(long, value_parser = method_parser(), default_value_t = Method::default())]
    pub method: Method,
    #[command(flatten)]
    pub draws: DrawArgs,
    #[command(flatten)]
    pub box_args: BoxArgs,
    /// Grid spacing Δx of the envelope, mm (--method envelope only) [default: 0.5].
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub dx: Option<f64>,
    /// Walk by the readable full-scan specification of the highest boundary line instead of the
    /// pile's index (--method envelope only): the same packing, byte for byte, in O(N) per grid
    /// point; for checking the fast walk and timing it against the paper's.
    #[arg(long)]
    pub reference: bool,
    /// Friction coefficient of every pair, the floor and walls included (--method rapier or
    /// lammps) [default: 0].
    #[arg(long, value_name = "F", allow_hyphen_values = true)]
    pub friction: Option<f64>,
    /// Simulated seconds each disk's settle may take before it is recorded unsettled (--method
    /// lammps only; at most 1000) [default: 10].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub time_limit: Option<f64>,
    /// Deposited disks stay fixed (the paper's assumption) or stay dynamic (--method rapier only)
    /// [default: fixed].
    #[arg(long, value_parser = choice(PILES))]
    pub pile: Option<PileMode>,
    /// Steps after which a disk that has not come to rest is recorded as unsettled (--method
    /// rapier only; at most 1,000,000) [default: 20000].
    #[arg(
        long,
        value_name = "N",
        allow_hyphen_values = true,
        value_parser = count_in(1, MAX_STEPS)
    )]
    pub max_steps: Option<usize>,
    /// Where an unstable balance (one support straight below) rolls off when neither side is
    /// blocked (--method rolling only) [default: right].
    #[arg(long, value_parser = choice(ROLL_OFFS))]
    pub roll_off: Option<RollOff>,
    /// Events per disk after which the walk fails with an error naming the draw (--method
    /// rolling only; at most 1,000,000) [default: 10000].
    #[arg(
        long,
        value_name = "N",
        allow_hyphen_values = true,
        value_parser = count_in(1, MAX_EVENTS)
    )]
    pub max_events: Option<usize>,
    /// One-step cross-check: place each disk of this packing on its own earlier disks with
    /// --method and write per-disk distances and a summary instead of a packing.
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with_all = [
            "grading", "seed", "rng", "draws", "contacts", "width", "height", "overfill",
            "max_discards", "max_particles", "format",
        ]
    )]
    pub replay: Option<PathBuf>,
    /// Add detected contacts to the packing file (tolerance as `grainpack contacts` defaults it).
    #[arg(long)]
    pub contacts: bool,
    /// Output format (vtk draws the file's contacts, or those detected as --contacts would).
    #[arg(long, value_enum, default_value_t = PackingFormat::Json)]
    pub format: PackingFormat,
    /// Output file (default: standard output).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// `check --physics --engine`'s values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PhysicsEngine {
    /// rapier2d, built in: soft contacts, a time step of 1/480 s
    Rapier,
    /// LAMMPS (GRANULAR package): stiff Hooke contacts with history, a time step from their stiffness
    Lammps,
}

impl From<PhysicsEngine> for grainpack::validate::Engine {
    fn from(e: PhysicsEngine) -> Self {
        match e {
            PhysicsEngine::Rapier => grainpack::validate::Engine::Rapier,
            PhysicsEngine::Lammps => grainpack::validate::Engine::Lammps,
        }
    }
}

/// How `check --physics` frees the disks (its own modes; `pack --pile` says how a pile is made).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PhysicsPile {
    /// Each disk alone, the others held fixed: does every disk stay where the disks before and
    /// after it hold it? The paper's own question (assumption 1); finds the envelope's lid.
    Fixed,
    /// Every disk at once: does the whole pile stand? Frictionless, no loose packing does (the
    /// floor disks slide apart under the disks they carry); use it with --friction.
    Dynamic,
}

impl From<PileMode> for PhysicsPile {
    fn from(p: PileMode) -> PhysicsPile {
        match p {
            PileMode::Fixed => PhysicsPile::Fixed,
            PileMode::Dynamic => PhysicsPile::Dynamic,
        }
    }
}

impl From<PhysicsPile> for PileMode {
    fn from(p: PhysicsPile) -> PileMode {
        match p {
            PhysicsPile::Fixed => PileMode::Fixed,
            PhysicsPile::Dynamic => PileMode::Dynamic,
        }
    }
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct CheckArgs {
    /// A packing file.
    pub file: PathBuf,
    /// Largest overlap (and reach outside the box) still accepted, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = grainpack::validate::DEFAULT_CHECK_TOLERANCE,
        conflicts_with = "physics",
        allow_hyphen_values = true
    )]
    pub tolerance: f64,
    /// Check physical stability instead: disks freed under gravity (rapier2d), by default each
    /// alone with the others held fixed (see --pile), until rest or --time-limit; disks that move
    /// more than --threshold are unstable (exit 1).
    #[arg(long)]
    pub physics: bool,
    /// Friction coefficient of every pair (--physics).
    #[arg(
        long,
        value_name = "F",
        default_value_t = PhysicsCheckParams::default().friction,
        requires = "physics",
        allow_hyphen_values = true
    )]
    pub friction: f64,
    /// A disk that moves more than this is unstable, mm (--physics).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = PhysicsCheckParams::default().threshold,
        requires = "physics",
        allow_hyphen_values = true
    )]
    pub threshold: f64,
    /// Friction coefficient of the floor and walls [default: --friction] (--physics).
    #[arg(
        long,
        value_name = "F",
        requires = "physics",
        allow_hyphen_values = true
    )]
    pub wall_friction: Option<f64>,
    /// How the disks are freed (--physics).
    #[arg(long, value_enum, default_value_t = PhysicsCheckParams::default().pile.into(), requires = "physics")]
    pub pile: PhysicsPile,
    /// The physics engine (--physics): rapier2d, built in, or LAMMPS, an external program (lmp
    /// on PATH, or the executable GRAINPACK_LAMMPS names).
    #[arg(long, value_enum, default_value_t = PhysicsEngine::Rapier, requires = "physics")]
    pub engine: PhysicsEngine,
    /// MPI ranks for --engine lammps, run through mpirun (GRAINPACK_MPIRUN names another launcher).
    #[arg(long, value_name = "N", default_value_t = 1, requires = "physics")]
    pub ranks: usize,
    /// Simulated time limit, s (--physics).
    #[arg(
        long,
        value_name = "S",
        default_value_t = PhysicsCheckParams::default().time_limit,
        requires = "physics",
        allow_hyphen_values = true
    )]
    pub time_limit: f64,
    /// Also let each disk go nudged this far to the right and to the left (a sideways speed the
    /// damping stops after that distance), mm, so that a disk balanced on a crest is reported
    /// unstable; 0 turns it off (--physics).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = PhysicsCheckParams::default().nudge,
        requires = "physics",
        allow_hyphen_values = true
    )]
    pub nudge: f64,
    /// Write the physics report (every disk's displacement) as JSON (--physics).
    #[arg(short, long, value_name = "FILE", requires = "physics")]
    pub output: Option<PathBuf>,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct ContactsArgs {
    /// A packing file (from any strategy).
    pub file: PathBuf,
    /// Surfaces closer than this count as touching, mm (negative gaps are overlaps)
    /// [default: the envelope's Δx for envelope packings, 0.05 for others].
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub tolerance: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = ContactsFormat::Json)]
    pub format: ContactsFormat,
    /// Output file (default: standard output).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ForcesFormat {
    /// grainpack-forces/1: summary, contacts with forces, disks with loads.
    Json,
    /// One contact per line with its forces.
    Csv,
    /// Legacy VTK polydata: the contact network, forces as cell data (force chains in ParaView).
    Vtk,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct ForcesArgs {
    /// A packing file (from any strategy).
    pub file: PathBuf,
    /// Output file (default: standard output).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = ForcesFormat::Json)]
    pub format: ForcesFormat,
    /// Coulomb friction μ at every contact; 0 (with no --wall-friction above 0) is the
    /// frictionless deposition-order split.
    #[arg(
        long,
        value_name = "MU",
        default_value_t = grainpack::statics::ForceParams::default().friction,
        allow_hyphen_values = true
    )]
    pub friction: f64,
    /// Friction with the floor and the walls [default: --friction, or μ* with --least-friction].
    #[arg(long, value_name = "MU", allow_hyphen_values = true)]
    pub wall_friction: Option<f64>,
    /// Search μ*, the least friction at which the pile can stand (its forces admissible, to 1e-3), and its weak contacts.
    #[arg(long, conflicts_with = "friction")]
    pub least_friction: bool,
    /// Density of the disks, kg/m³ (forces are N per metre of thickness, g = 9.81 m/s²).
    #[arg(long, value_name = "KG_M3", default_value_t = grainpack::statics::ForceParams::default().density, allow_hyphen_values = true)]
    pub density: f64,
    /// Surfaces closer than this touch, mm [default: the envelope's Δx for envelope packings,
    /// 0.05 for others, as `contacts`].
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub tolerance: Option<f64>,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct RenderArgs {
    /// A packing file.
    pub file: PathBuf,
    /// The picture to write: FILE.svg (up to 200,000 disks), or FILE.png, a bitmap of at most
    /// 2048 px a side shading each pixel by the solid it holds (for large packings).
    #[arg(short, long, value_name = "FILE.svg|FILE.png")]
    pub output: PathBuf,
    /// Draw contacts (from the file, or detected with the default tolerance).
    #[arg(long)]
    pub contacts: bool,
    /// Draw the force chains under self-weight (`forces`): line width ∝ normal force, pulls and
    /// contacts at the friction limit marked, a legend with the force scale.
    #[arg(long, conflicts_with = "contacts")]
    pub forces: bool,
    /// With --forces: Coulomb friction μ (0: the frictionless split).
    #[arg(
        long,
        value_name = "MU",
        default_value_t = grainpack::statics::ForceParams::default().friction,
        allow_hyphen_values = true,
        requires = "forces"
    )]
    pub friction: f64,
    /// With --forces: the forces at μ*, the least friction at which the pile can stand.
    #[arg(long, requires = "forces", conflicts_with = "friction")]
    pub least_friction: bool,
    /// Pixels per mm.
    #[arg(
        long,
        value_name = "PX",
        default_value_t = grainpack::render::RenderOptions::default().scale,
        allow_hyphen_values = true
    )]
    pub scale: f64,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct AnalyzeArgs {
    /// A packing file.
    pub file: PathBuf,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Window of the void ratio, mm, inside the box [default: the box, 0,0,B,H].
    #[arg(long, value_name = "X0,Y0,X1,Y1", allow_hyphen_values = true)]
    pub window: Option<grainpack::analysis::Window>,
    /// Gap below which surfaces touch, mm; given, contacts are detected with it even when the file
    /// has its own [default: the file's contacts, else Δx for envelope packings, 0.05 otherwise].
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub contact_tolerance: Option<f64>,
    /// Write the rose diagram of contact-plane angles (SVG), like the paper's Figs. 17-19.
    #[arg(long, value_name = "FILE.svg")]
    pub rose: Option<PathBuf>,
    /// Write the grading plot, target and result percent finer by mass (SVG).
    #[arg(long, value_name = "FILE.svg")]
    pub grading_plot: Option<PathBuf>,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct CompareArgs {
    /// The scenario file [default: compare/paper.toml if the current directory has it (the
    /// repository), else the same scenario built into the binary].
    pub scenario: Option<PathBuf>,
    /// Report folder [default: the scenario's `output`, beside the scenario file; for the
    /// built-in scenario, ./grainpack-paper].
    #[arg(short, long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// Worker threads, 1-256 [default: all cores]; the report is the same for any count.
    #[arg(
        long,
        value_name = "N",
        allow_hyphen_values = true,
        value_parser = count_in(1, MAX_THREADS)
    )]
    pub threads: Option<usize>,
    /// Friction coefficients μ of the friction axis, comma-separated and ascending (e.g.
    /// 0,0.1,0.5): the moving pile and rapier's fixed pile at each, in place of the scenario's
    /// `friction` list.
    #[arg(
        long,
        value_name = "MU,...",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub friction: Option<Vec<f64>>,
}
