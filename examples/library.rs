//! grainpack as a dependency uses it: every strategy built by name and run on the same draws,
//! each packing checked with `grainpack check`'s verdict and analysed, a strategy of its own
//! through the same driver, contacts and whole-pile statics (frictionless forces and μ*), and
//! errors matched by cause and by parameter.
//!
//! `cargo run --release --example library [STRATEGY…]` (default: every strategy but lammps, which
//! takes minutes on this box and needs LAMMPS installed; names as scenarios give them: envelope,
//! rapier-fixed, rapier-dynamic, rolling, envelope-reference, lammps).

use grainpack::analysis::default_contact_tolerance;
use grainpack::prelude::*;
use grainpack::validate::{check, DEFAULT_CHECK_TOLERANCE};

fn main() -> Result<()> {
    let names: Vec<String> = std::env::args().skip(1).collect();
    let kinds: Vec<StrategyKind> = if names.is_empty() {
        StrategyKind::ALL
            .into_iter()
            .filter(|&k| k != StrategyKind::Lammps)
            .collect()
    } else {
        names
            .iter()
            .map(|n| n.parse::<StrategyKind>())
            .collect::<Result<_>>()?
    };

    // The same 60 draws for every strategy: the sizes and drop points of preset B in the paper's
    // box.
    let box_spec = BoxSpec::default();
    let grading = Grading::preset("B").expect("a preset");
    let draws: Vec<Draw> = DrawSource::new(grading, Seed::Pcg(7), box_spec.width)?
        .take(60)
        .collect::<Result<_>>()?;

    let stop = StopRule::default();
    for kind in kinds {
        let mut strategy = kind.build(&StrategyParams::default())?;
        let packing = deposit(&mut strategy, &box_spec, &draws, &stop)?;
        // `grainpack check`'s verdict, at the overlap the strategy promises (rounding for the
        // exact ones, 0.02 mm for rapier's fixed pile; the CLI's default for a moving pile).
        let tolerance = kind.overlap_bound().unwrap_or(DEFAULT_CHECK_TOLERANCE);
        let verdict = check(&packing, tolerance)?;
        let tolerance = default_contact_tolerance(&packing);
        let analysis = analyze(&packing, &Window::of_box(&box_spec), tolerance)?;
        println!(
            "{:<20} {:>3} disks, void ratio {:.3}, coordination {:.2}, check: {}",
            kind.name(),
            packing.particles.len(),
            analysis.void_ratio,
            analysis.coordination_number,
            verdict.verdict().lines().next().unwrap_or_default()
        );
        if kind.overlap_bound().is_some() {
            assert!(verdict.passes(), "{}", verdict.verdict());
        }
    }

    // Errors by cause: draws made for a box twice as wide, and a bad parameter.
    let wide = DrawSource::new(
        Grading::preset("B").expect("a preset"),
        Seed::Pcg(7),
        2.0 * box_spec.width,
    )?;
    let mut envelope = StrategyKind::Envelope.build_default()?;
    match deposit(&mut envelope, &box_spec, wide, &StopRule::default()) {
        Err(Error::DrawOutsideBox { draw, drop_x, .. }) => {
            println!("refused: draw {draw} drops at {drop_x:.1} mm, outside the 250 mm box")
        }
        other => panic!("draws for a wider box were not refused: {other:?}"),
    }
    let params = StrategyParams {
        envelope: EnvelopeParams { dx: -1.0 },
        ..StrategyParams::default()
    };
    match StrategyKind::Envelope.build(&params) {
        Err(Error::InvalidParameter {
            parameter: Parameter::Dx,
            reason,
            ..
        }) => println!("refused: the grid spacing {reason}"),
        Err(e) => panic!("refused for another cause: {e}"),
        Ok(_) => panic!("a negative grid spacing was accepted"),
    }
    // A failure to place a disk says why: here the rolling walk's event cap.
    let params = StrategyParams {
        rolling: RollingParams {
            max_events: 1,
            ..RollingParams::default()
        },
        ..StrategyParams::default()
    };
    let mut capped = StrategyKind::Rolling.build(&params)?;
    match deposit(&mut capped, &box_spec, &draws, &stop) {
        Err(Error::Deposition {
            draw: Some(draw),
            cause: DepositionFailure::NoRest { max_events, .. },
        }) => println!("failed: draw {draw} found no rest within {max_events} event"),
        other => panic!("the event cap did not stop the walk: {other:?}"),
    }

    // A strategy of one's own, through the same driver: each disk straight down the line of its
    // drop point onto the highest disk below it (no rolling: it stops at first contact).
    let mut first_contact = FirstContact;
    let packing = deposit(&mut first_contact, &box_spec, &draws, &stop)?;
    let verdict = check(&packing, first_contact.overlap_bound())?;
    assert!(verdict.passes(), "{}", verdict.verdict());
    println!(
        "{:<20} {:>3} disks (a strategy of this example's own), check: {}",
        packing.method,
        packing.particles.len(),
        verdict.verdict().lines().next().unwrap_or_default()
    );

    // Contacts and whole-pile statics of the rolling packing: the frictionless forces, then μ*.
    let mut rolling = StrategyKind::Rolling.build_default()?;
    let packing = deposit(&mut rolling, &box_spec, &draws, &stop)?;
    let contacts = detect_contacts(&packing, default_contact_tolerance(&packing))?;
    let floor = contacts
        .iter()
        .filter(|c| c.b == ContactTarget::Floor)
        .count();
    let frictionless = forces(&packing, &ForceParams::default())?;
    let least = forces(
        &packing,
        &ForceParams {
            least_friction: true,
            ..ForceParams::default()
        },
    )?;
    println!(
        "rolling: {} contacts ({floor} with the floor); without friction: {}; {}",
        contacts.len(),
        frictionless.summary.verdict,
        least.summary.verdict
    );
    // Errors by parameter: a negative friction names it.
    let bad = ForceParams {
        friction: -0.5,
        ..ForceParams::default()
    };
    match forces(&packing, &bad) {
        Err(e) if e.parameter() == Some(Parameter::Friction) => println!("refused: {e}"),
        other => panic!("a negative friction was not refused by name: {other:?}"),
    }
    Ok(())
}

/// Each disk falls straight down from its drop point (the wall rule applied) onto the first pile
/// disk or the floor it meets, and stays there: the pile's index finds that first contact.
struct FirstContact;

impl Deposition for FirstContact {
    fn name(&self) -> &'static str {
        "first-contact"
    }

    fn settle(&mut self, pile: &Pile, r: Mm, drop_x: Mm) -> Result<Rest> {
        let x = pile.box_spec.clamp_to_walls(drop_x, r);
        Ok(Rest::at(Point::new(x, pile.highest_boundary_line(r, x))))
    }
}
