//! The parts of a LAMMPS input deck every grainpack run shares: the 2D granular set-up of the
//! box and its contacts, and the settle loop.

use std::fmt::Write;

use super::model::{ContactModel, LammpsParams};
use crate::float_text::push_f64;
use crate::packing::BoxSpec;
use crate::Mm;

/// A number as LAMMPS reads it back to the same double (the shortest round-trip form).
pub(crate) fn lammps_number(x: f64) -> String {
    let mut s = String::new();
    push_f64(&mut s, x);
    s
}

/// The friction of one run: between disks, and of the floor and walls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Friction {
    pub between_disks: f64,
    pub walls: f64,
}

/// The set-up: 2D, atoms read from `data` (a [`super::packing_to_lammps`] file, none for a
/// deposition's empty box), the domain
/// widened by 2 r_max around the box (disks that leave it are lost, not an error), Hooke
/// contacts with history between disks and with the floor (y = 0) and walls (x = 0, B), all
/// acting on the group `mobile` only, whose members gravity, drag and time integration move.
/// Frozen disks (group `frozen`) neither move nor interact with each other. Defines `mobile`
/// empty and `frozen` as everything: the caller puts disks into `mobile`.
pub(crate) fn set_up(
    data: &str,
    box_spec: &BoxSpec,
    top: Mm,
    (r_min, r_max): (Mm, Mm),
    model: &ContactModel,
    params: &LammpsParams,
    friction: Friction,
) -> String {
    let margin = 2.0 * r_max;
    // Disks barely move in a check: a thin skin keeps the neighbour lists short.
    let skin = 0.1 * r_min;
    let n = lammps_number;
    let mut d = String::new();
    let w = &mut d;
    let _ = writeln!(
        w,
        "# grainpack: a 2D pile of disks, lengths in mm, time in s"
    );
    let _ = writeln!(
        w,
        "dimension 2\nunits si\natom_style sphere\natom_modify map array"
    );
    // Fixed side and floor boundaries, the top shrink-wrapped: disks stay between the walls.
    let _ = writeln!(w, "boundary f fm p\ncomm_modify vel yes");
    let _ = writeln!(w, "read_data {data}");
    let _ = writeln!(
        w,
        "change_box all x final {} {} y final {} {} boundary f fm p",
        n(-margin),
        n(box_spec.width + margin),
        n(-margin),
        n(top + margin)
    );
    let _ = writeln!(w, "thermo_modify lost ignore");
    // Mass π r² per disk: only ratios of mass reach the motion. `set` refuses an empty box
    // (a deposition's start), whose disks get theirs as they are created.
    let _ = writeln!(
        w,
        "if \"$(count(all)) > 0\" then \"set group all density/disc 1.0\""
    );
    let hooke = |mu: f64| {
        format!(
            "{} {} {} {} {} 1",
            n(model.kn),
            n(model.kt),
            n(model.gamma_n),
            n(model.gamma_t),
            n(mu)
        )
    };
    let _ = writeln!(
        w,
        "pair_style gran/hooke/history {}",
        hooke(friction.between_disks)
    );
    let _ = writeln!(w, "pair_coeff * *");
    let _ = writeln!(w, "neighbor {} bin\nneigh_modify delay 0", n(skin));
    let _ = writeln!(w, "timestep {}", n(model.dt));
    let _ = writeln!(w, "group mobile empty\ngroup frozen union all");
    let _ = writeln!(w, "neigh_modify exclude group frozen frozen");
    let _ = writeln!(w, "fix integrate mobile nve/sphere disc");
    let _ = writeln!(
        w,
        "fix gravity mobile gravity {} vector 0 -1 0",
        n(model.gravity)
    );
    // Zero temperature: a drag −m v / damp on speed and spin, no random force.
    let _ = writeln!(
        w,
        "fix drag mobile langevin 0.0 0.0 {} 1 omega yes",
        n(1.0 / params.drag)
    );
    let _ = writeln!(
        w,
        "fix floor mobile wall/gran hooke/history {} yplane 0 NULL",
        hooke(friction.walls)
    );
    let _ = writeln!(
        w,
        "fix walls mobile wall/gran hooke/history {} xplane 0 {}",
        hooke(friction.walls),
        n(box_spec.width)
    );
    let _ = writeln!(w, "fix plane mobile enforce2d");
    // The settle test's measures, made current at the end of every run by the thermo output.
    let _ = writeln!(w, "fix snap mobile store/state 0 x y");
    let _ = writeln!(
        w,
        "variable moved atom sqrt((x-f_snap[1])^2+(y-f_snap[2])^2)\ncompute moved mobile reduce max v_moved"
    );
    let _ = writeln!(
        w,
        "variable speed atom sqrt(vx*vx+vy*vy)\ncompute fastest mobile reduce max v_speed"
    );
    let _ = writeln!(
        w,
        "thermo_style custom step c_moved c_fastest\nthermo 2000000000"
    );
    let _ = writeln!(
        w,
        "variable settle_distance equal {}\nvariable settle_speed equal {}",
        n(params.settle_distance),
        n(params.settle_speed)
    );
    d
}

/// The settle loop, a file of its own so that its `jump SELF` rewinds only it: runs `mobile` in
/// windows of `${window}` steps, at most `${windows}` of them, until one window is quiet
/// ([`LammpsParams::settle_window`]). Leaves `settled` (0 or 1) and `ran` (windows run).
pub(crate) const SETTLE_LOOP: &str = "\
# grainpack: run the group mobile until one window is quiet, or ${windows} windows
variable settled equal 0
variable ran equal 0
variable window_left loop ${windows}
label settle_window
unfix snap
fix snap mobile store/state 0 x y
run ${window} pre yes post no
variable ran equal $(v_ran+1)
if \"$(c_moved) < ${settle_distance} && $(c_fastest) < ${settle_speed}\" then \"variable settled equal 1\" \"variable window_left delete\" \"jump SELF settle_done\"
next window_left
jump SELF settle_window
label settle_done
";
