//! Freeing a packing's disks in LAMMPS under gravity, for `check --physics --engine lammps`.

use crate::parameter::{Parameter, Reason};
use std::fmt::Write;

use super::data::packing_to_lammps;
use super::deck::{lammps_number, set_up, Friction, SETTLE_LOOP};
use super::dump::{read_centres, read_results};
use super::executable::Lammps;
use super::model::{ContactModel, LammpsParams, MAX_LAMMPS_STEPS};
use crate::error::{num, Error, Result};
use crate::geometry::Point;
use crate::packing::Packing;
use crate::physics::PileMode;
use crate::scratch::ScratchFolder;
use crate::Mm;

/// What to free and how: the engine-independent settings of `check --physics`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeRequest {
    /// Each disk alone on the others held fixed, or all at once.
    pub pile: PileMode,
    /// μ between disks.
    pub friction: f64,
    /// μ of the floor and walls.
    pub wall_friction: f64,
    /// Simulated time limit of each run, s.
    pub time_limit: f64,
    /// The sideways nudge ε, mm (0: none).
    pub nudge: Mm,
    /// A disk that moved more than this needs no nudged runs (fixed pile), mm.
    pub threshold: Mm,
}

/// Where one run left one freed disk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunEnd {
    /// The run, counted from 0 in the order they ran.
    pub run: usize,
    /// Index in `particles`.
    pub particle: usize,
    /// The disk's sideways nudge in that run, mm (0, +ε or −ε).
    pub nudge: Mm,
    /// Its centre at the end, mm; `None` if it left the simulated domain (LAMMPS lost it).
    pub centre: Option<Point>,
}

/// The runs of one check.
#[derive(Clone, Debug, PartialEq)]
pub struct FreedRuns {
    /// The contact model they ran with.
    pub model: ContactModel,
    /// Every freed disk's end in every run.
    pub ends: Vec<RunEnd>,
    /// Whether every run came to rest before the time limit.
    pub settled: bool,
    /// The longest run's simulated time, s.
    pub time: f64,
}

/// Frees the disks of `packing` in LAMMPS as `request` says.
///
/// With [`PileMode::Dynamic`] every disk is free in one run from the file's positions, then in
/// two runs nudged alternately right and left by index and the mirror of that, as rapier's check
/// does. With [`PileMode::Fixed`] each disk is freed alone, the others frozen in place (they
/// neither move nor, among themselves, interact: only the free disk's contacts are computed, so
/// a run costs about as much as a one-disk scene), from where the file has it and then nudged
/// each way, skipping the nudges once it has moved past the threshold; all in one LAMMPS
/// process, which restores the disk before the next.
pub fn free_disks(
    packing: &Packing,
    request: &FreeRequest,
    params: &LammpsParams,
    lammps: &Lammps,
) -> Result<FreedRuns> {
    params.validate()?;
    let particles = &packing.particles;
    let (r_min, r_max) = radius_range(packing);
    let top = top_of(packing);
    let model = ContactModel::for_scene(params, top, r_min, r_max);
    let nudges: Vec<Mm> = if request.nudge > 0.0 {
        vec![request.nudge, -request.nudge]
    } else {
        Vec::new()
    };
    let window = model.steps(params.settle_window);
    let windows = (request.time_limit / params.settle_window).ceil().max(1.0) as u64;
    // A nudged run is quiet only over four windows, as rapier's (creep below a quarter).
    let nudged_window = 4 * window;
    let nudged_windows = windows.div_ceil(4);
    let runs_per_disk = 1 + nudges.len() as u64;
    let steps = match request.pile {
        PileMode::Dynamic => runs_per_disk * window * windows,
        PileMode::Fixed => particles.len() as u64 * runs_per_disk * window * windows,
    } as f64;
    if steps > MAX_LAMMPS_STEPS {
        return Err(Error::invalid(
            Parameter::TimeLimit,
            Reason::from(format!(
                "{} s at LAMMPS' time step of {} s for these {} disks would take up to {steps:.2e} steps, more than the {MAX_LAMMPS_STEPS:.0e} one check may: lower ",
                num(request.time_limit),
                num(model.dt),
                particles.len()
            ))
            .cite(Parameter::TimeLimit),
        ));
    }
    let folder = ScratchFolder::new("grainpack-lammps-")?;
    let dir = folder.path();
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|source| Error::Io { path, source })
    };
    write("pile.data", &packing_to_lammps(packing))?;
    write("settle.in", SETTLE_LOOP)?;
    let friction = Friction {
        between_disks: request.friction,
        walls: request.wall_friction,
    };
    let mut deck = set_up(
        "pile.data",
        &packing.box_spec,
        top,
        (r_min, r_max),
        &model,
        params,
        friction,
    );
    let n = lammps_number;
    let speed = |nudge: Mm| n(nudge * params.drag);
    let d = &mut deck;
    match request.pile {
        PileMode::Dynamic => {
            let _ = writeln!(d, "group mobile union all\ngroup frozen clear");
            let _ = writeln!(
                d,
                "fix start all store/state 0 x y\nvariable x0 atom f_start[1]\nvariable y0 atom f_start[2]"
            );
            for (run, nudge) in std::iter::once(0.0)
                .chain(nudges.iter().copied())
                .enumerate()
            {
                // Particle index even (ID odd): +nudge; odd: −nudge.
                let _ = writeln!(d, "variable nudge atom {}*(1-2*((id-1)%2))", speed(nudge));
                let _ = writeln!(
                    d,
                    "set group all x v_x0 y v_y0 vx v_nudge vy 0.0 omega 0.0 0.0 0.0"
                );
                let (w, ws) = if nudge == 0.0 {
                    (window, windows)
                } else {
                    (nudged_window, nudged_windows)
                };
                let _ = writeln!(d, "variable window equal {w}\nvariable windows equal {ws}");
                let _ = writeln!(d, "include settle.in");
                let _ = writeln!(
                    d,
                    "write_dump all custom run{run}.dump id x y modify format float %.17g"
                );
                let _ = writeln!(
                    d,
                    "print \"run {run} ${{settled}} ${{ran}}\" append results.txt screen no"
                );
            }
        }
        PileMode::Fixed => {
            write("free_one.in", &free_one_deck(request.threshold))?;
            let list = std::iter::once(0.0)
                .chain(nudges.iter().copied())
                .map(speed)
                .collect::<Vec<_>>()
                .join(" ");
            let _ = writeln!(
                d,
                "variable window0 equal {window}\nvariable windows0 equal {windows}\nvariable window1 equal {nudged_window}\nvariable windows1 equal {nudged_windows}"
            );
            for (i, p) in particles.iter().enumerate() {
                let _ = writeln!(
                    d,
                    "variable i string {}\nvariable x0 string {}\nvariable y0 string {}\nvariable nudges index {list}\ninclude free_one.in",
                    i + 1,
                    n(p.x),
                    n(p.y)
                );
            }
        }
    }
    write("check.in", &deck)?;
    lammps.run(dir, "check.in")?;
    read_ends(dir, packing, request.pile, &nudges, model, window)
}

/// The centres LAMMPS holds after reading `packing` and running no step, by particle: the data
/// file and the set-up as [`free_disks`] writes them, read back through a dump. Equal to the
/// file's centres to the last bit, or the engine is not checking this packing.
pub fn centres_as_read(packing: &Packing, lammps: &Lammps) -> Result<Vec<Option<Point>>> {
    let params = LammpsParams {
        ranks: lammps.ranks,
        ..LammpsParams::default()
    };
    let (r_min, r_max) = radius_range(packing);
    let model = ContactModel::for_scene(&params, packing.box_spec.ceiling(), r_min, r_max);
    let folder = ScratchFolder::new("grainpack-lammps-")?;
    let dir = folder.path();
    let data = dir.join("pile.data");
    std::fs::write(&data, packing_to_lammps(packing))
        .map_err(|source| Error::Io { path: data, source })?;
    let mut deck = set_up(
        "pile.data",
        &packing.box_spec,
        top_of(packing),
        (r_min, r_max),
        &model,
        &params,
        Friction {
            between_disks: 0.0,
            walls: 0.0,
        },
    );
    deck.push_str("run 0\nwrite_dump all custom read.dump id x y modify format float %.17g\n");
    let path = dir.join("read.in");
    std::fs::write(&path, deck).map_err(|source| Error::Io { path, source })?;
    lammps.run(dir, "read.in")?;
    read_centres(&dir.join("read.dump"), packing.particles.len())
}

/// The smallest and largest radius, mm.
fn radius_range(packing: &Packing) -> (Mm, Mm) {
    packing
        .particles
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), p| {
            (lo.min(p.r), hi.max(p.r))
        })
}

/// The highest disk top or the box's H + ΔH, whichever is higher, mm.
fn top_of(packing: &Packing) -> Mm {
    packing
        .particles
        .iter()
        .map(|p| p.y + p.r)
        .fold(packing.box_spec.ceiling(), f64::max)
}

/// The per-disk block of a fixed-pile check: frees disk `${i}`, from `${x0} ${y0}`, once per
/// speed of the index variable `nudges`, until it has moved past `threshold`.
fn free_one_deck(threshold: Mm) -> String {
    format!(
        "\
# grainpack: free disk ${{i}} alone, the others frozen
group mobile clear
group frozen clear
group mobile id ${{i}}
group frozen subtract all mobile
label free_nudge
set atom ${{i}} x ${{x0}} y ${{y0}} vx ${{nudges}} vy 0.0 omega 0.0 0.0 0.0
if \"${{nudges}} == 0\" then \"variable window equal ${{window0}}\" \"variable windows equal ${{windows0}}\" else \"variable window equal ${{window1}}\" \"variable windows equal ${{windows1}}\"
include settle.in
if \"$(count(mobile)) == 0\" then \"print 'disk ${{i}} ${{nudges}} lost lost ${{settled}} ${{ran}}' append results.txt screen no\" \"variable nudges delete\" \"jump SELF free_done\"
variable x_end equal x[${{i}}]
variable y_end equal y[${{i}}]
variable moved_by equal sqrt((v_x_end-${{x0}})^2+(v_y_end-${{y0}})^2)
print \"disk ${{i}} ${{nudges}} $(v_x_end:%.17g) $(v_y_end:%.17g) ${{settled}} ${{ran}}\" append results.txt screen no
if \"$(v_moved_by) > {}\" then \"variable nudges delete\" \"jump SELF free_done\"
next nudges
jump SELF free_nudge
label free_done
set atom ${{i}} x ${{x0}} y ${{y0}} vx 0.0 vy 0.0 omega 0.0 0.0 0.0
",
        lammps_number(threshold)
    )
}

/// Reads the runs' ends from the dumps (dynamic) or the results file (fixed).
fn read_ends(
    dir: &std::path::Path,
    packing: &Packing,
    pile: PileMode,
    nudges: &[Mm],
    model: ContactModel,
    window: u64,
) -> Result<FreedRuns> {
    let results = dir.join("results.txt");
    let bad = |reason: String| Error::Engine(format!("LAMMPS results: {reason}"));
    let number = |s: &str| -> Result<f64> {
        s.parse::<f64>()
            .map_err(|_| bad(format!("`{s}` is not a number")))
    };
    let (mut settled, mut longest_windows) = (true, 0.0_f64);
    let mut ends = Vec::new();
    let mut note_run = |words: &[String], nudged: bool| -> Result<()> {
        let [.., done, ran] = words else {
            return Err(bad(format!("short line {words:?}")));
        };
        settled &= done == "1";
        let ran = number(ran)?;
        longest_windows = longest_windows.max(if nudged { 4.0 * ran } else { ran });
        Ok(())
    };
    match pile {
        PileMode::Dynamic => {
            let lines = read_results(&results, "run")?;
            if lines.len() != 1 + nudges.len() {
                return Err(bad(format!(
                    "{} runs reported, {} made",
                    lines.len(),
                    1 + nudges.len()
                )));
            }
            for (run, words) in lines.iter().enumerate() {
                note_run(words, run > 0)?;
                let nudge = if run == 0 { 0.0 } else { nudges[run - 1] };
                let centres =
                    read_centres(&dir.join(format!("run{run}.dump")), packing.particles.len())?;
                ends.extend(centres.into_iter().enumerate().map(|(i, centre)| RunEnd {
                    run,
                    particle: i,
                    nudge: if i % 2 == 0 { nudge } else { 0.0 - nudge },
                    centre,
                }));
            }
        }
        PileMode::Fixed => {
            for (run, words) in read_results(&results, "disk")?.iter().enumerate() {
                let [id, speed, x, y, ..] = &words[..] else {
                    return Err(bad(format!("short line {words:?}")));
                };
                let id: usize = id
                    .parse()
                    .ok()
                    .filter(|&id| (1..=packing.particles.len()).contains(&id))
                    .ok_or_else(|| bad(format!("disk {id} is not in the pile")))?;
                let speed = number(speed)?;
                note_run(words, speed != 0.0)?;
                let centre = if x == "lost" {
                    None
                } else {
                    Some(Point::new(number(x)?, number(y)?))
                };
                ends.push(RunEnd {
                    run,
                    particle: id - 1,
                    // The speed stands for its nudge, whose sign it has.
                    nudge: match nudges.first() {
                        Some(&e) if speed != 0.0 => e.copysign(speed),
                        _ => 0.0,
                    },
                    centre,
                });
            }
            let freed = ends.iter().filter(|e| e.nudge == 0.0).count();
            if freed != packing.particles.len() {
                return Err(bad(format!(
                    "{freed} disks freed, {} in the pile",
                    packing.particles.len()
                )));
            }
        }
    }
    Ok(FreedRuns {
        model,
        ends,
        settled,
        time: longest_windows * window as f64 * model.dt,
    })
}
