//! The driver loop and the paper's stop rule (§3), independent of the strategy.

use grainpack::deposition::{deposit, EnvelopeDeposition, StopRule};
use grainpack::draws::Draw;
use grainpack::packing::{BoxSpec, StopReason};

fn draws(list: &[(f64, f64)]) -> Vec<grainpack::error::Result<Draw>> {
    list.iter()
        .map(|&(diameter, drop_x)| Ok(Draw { diameter, drop_x }))
        .collect()
}

#[test]
fn a_disk_whose_top_would_rise_above_h_plus_overfill_is_discarded_and_consumes_its_draw() {
    // A 40 mm wide column: 20 mm disks stack straight up, 20 mm per disk.
    let box_spec = BoxSpec {
        width: 40.0,
        height: 50.0,
        overfill: 10.0,
    };
    let list = [
        (20.0, 10.0),
        (20.0, 30.0),
        (20.0, 10.0),
        (20.0, 30.0),
        (20.0, 10.0),
    ]
    .into_iter()
    .chain([(20.0, 10.0); 5])
    .collect::<Vec<_>>();
    let stop = StopRule {
        max_discards: 2,
        max_particles: None,
    };
    let packing = deposit(
        &mut EnvelopeDeposition::default(),
        &box_spec,
        draws(&list),
        &stop,
    )
    .unwrap();
    // Two floor disks side by side, one in their valley, two on it against the walls (tops at
    // 54.6 mm); every later disk would reach above H + ΔH = 60 mm.
    assert!(packing.particles.iter().all(|p| p.y + p.r <= 60.0));
    assert_eq!(packing.particles.len(), 5);
    assert_eq!(packing.discarded, [5, 6]);
    let run = packing.run.unwrap();
    assert_eq!(run.stop_reason, StopReason::MaxDiscards);
    let deposited: Vec<usize> = packing.particles.iter().map(|p| p.draw).collect();
    let mut all: Vec<usize> = deposited
        .iter()
        .chain(&packing.discarded)
        .copied()
        .collect();
    all.sort();
    assert_eq!(
        all,
        (0..run.trials).collect::<Vec<_>>(),
        "every trial is accounted for"
    );
}

#[test]
fn the_run_stops_when_the_draws_run_out_or_at_max_particles() {
    let list = [(20.0, 50.0), (20.0, 100.0), (20.0, 150.0)];
    let strategy = &mut EnvelopeDeposition::default();
    let packing = deposit(
        strategy,
        &BoxSpec::default(),
        draws(&list),
        &StopRule::default(),
    )
    .unwrap();
    assert_eq!(packing.particles.len(), 3);
    assert_eq!(packing.run.unwrap().stop_reason, StopReason::DrawsExhausted);

    let stop = StopRule {
        max_discards: 10,
        max_particles: Some(2),
    };
    let packing = deposit(strategy, &BoxSpec::default(), draws(&list), &stop).unwrap();
    assert_eq!(packing.particles.len(), 2);
    assert_eq!(packing.run.unwrap().stop_reason, StopReason::MaxParticles);
}

#[test]
fn a_draw_as_wide_as_the_box_is_an_error_that_names_the_draw() {
    let list = [(20.0, 50.0), (250.0, 100.0)];
    let err = deposit(
        &mut EnvelopeDeposition::default(),
        &BoxSpec::default(),
        draws(&list),
        &StopRule::default(),
    )
    .unwrap_err();
    assert!(err.to_string().starts_with("draw 1:"), "{err}");
}
