//! The paper's highest boundary line and walk (§3): hand-worked cases, the Fig. 14 lid, and
//! properties over many packings.

use grainpack::deposition::{
    deposit, grid_limits, highest_boundary_line, Deposition, EnvelopeDeposition, EnvelopeParams,
    Pile, StopRule,
};
use grainpack::draws::DrawSource;
use grainpack::geometry::Disk;
use grainpack::grading::{Grading, PRESETS};
use grainpack::io::packing_to_json;
use grainpack::packing::BoxSpec;
use grainpack::rng::Seed;
use grainpack::validate::check_geometry;

use crate::common::envelope_packing;

fn pile(disks: &[(f64, f64, f64)]) -> Pile {
    Pile::from_disks(
        BoxSpec::default(),
        disks.iter().map(|&(x, y, r)| Disk::new(x, y, r)),
    )
}

fn settle(disks: &[(f64, f64, f64)], r: f64, drop_x: f64) -> (f64, f64) {
    let rest = EnvelopeDeposition::default()
        .settle(&pile(disks), r, drop_x)
        .unwrap();
    assert!(rest.settled);
    (rest.centre.x, rest.centre.y)
}

#[test]
fn the_first_disk_rests_on_the_floor_below_the_nearest_grid_point() {
    assert_eq!(settle(&[], 10.0, 100.2), (100.0, 10.0));
    // Halves snap up: 100.25 / 0.5 + 0.5 = 201.
    assert_eq!(settle(&[], 10.0, 100.25), (100.5, 10.0));
    assert_eq!(settle(&[], 10.0, 100.24), (100.0, 10.0));
}

#[test]
fn a_disk_dropped_onto_a_floor_disk_rolls_off_to_the_floor_beside_it() {
    let floor_disk = [(100.0, 10.0, 10.0)];
    // Right of the top it falls to the right and stops where the offset circle meets the floor.
    assert_eq!(settle(&floor_disk, 10.0, 105.0), (120.0, 10.0));
    assert_eq!(settle(&floor_disk, 10.0, 95.0), (80.0, 10.0));
    // Exactly on the top, both neighbours are lower and equal: the walk goes right.
    assert_eq!(settle(&floor_disk, 10.0, 100.0), (120.0, 10.0));
}

#[test]
fn a_disk_settles_in_the_valley_between_two_floor_disks_at_the_analytic_height() {
    // Symmetric valley: the analytic centre x = 115 lies on the grid.
    let (x, y) = settle(&[(100.0, 10.0, 10.0), (130.0, 10.0, 10.0)], 10.0, 112.0);
    assert_eq!(x, 115.0);
    assert!((y - (10.0 + 175f64.sqrt())).abs() < 1e-12, "y = {y}");

    // Asymmetric valley: r = 10 between (100, 10, 10) and (137, 15, 15). The analytic centre
    // is at distance 20 and 25 from the two centres; the grid puts it within one step of it.
    let (a, b) = (Disk::new(100.0, 10.0, 10.0), Disk::new(137.0, 15.0, 15.0));
    let (d, ra, rb) = (a.centre_distance(&b), 20.0, 25.0);
    let along = (d * d + ra * ra - rb * rb) / (2.0 * d);
    let across = (ra * ra - along * along).sqrt();
    let (ux, uy) = ((b.x - a.x) / d, (b.y - a.y) / d);
    let (xa, ya) = (
        a.x + along * ux - across * uy,
        a.y + along * uy + across * ux,
    );
    let (x, y) = settle(&[(a.x, a.y, a.r), (b.x, b.y, b.r)], 10.0, 118.0);
    assert!((x - xa).abs() <= 0.5, "x = {x}, analytic {xa}");
    assert!((y - ya).abs() <= 0.5, "y = {y}, analytic {ya}");
    let new = Disk::new(x, y, 10.0);
    let gaps = [new.gap(&a), new.gap(&b)];
    assert!(gaps.iter().all(|&g| g >= -1e-9), "no overlap: {gaps:?}");
    assert!(
        gaps.iter().any(|&g| g.abs() < 1e-9),
        "touches one support exactly: {gaps:?}"
    );
    assert!(
        gaps.iter().all(|&g| g < 0.5),
        "within grid error of both: {gaps:?}"
    );
}

#[test]
fn a_disk_dropped_near_a_wall_slides_down_it() {
    let b = BoxSpec::default();
    assert_eq!(settle(&[], 10.0, 3.0), (10.0, 10.0));
    assert_eq!(settle(&[], 10.0, b.width - 1.0), (b.width - 10.0, 10.0));
    // Sliding down the wall onto a disk near it: it stays against the wall, held by the disk.
    let expected_y = 10.0 + (400.0f64 - 225.0).sqrt();
    let (x, y) = settle(&[(25.0, 10.0, 10.0)], 10.0, 1.0);
    assert_eq!(x, 10.0);
    assert!((y - expected_y).abs() < 1e-12);
    let (x, y) = settle(&[(b.width - 25.0, 10.0, 10.0)], 10.0, b.width - 1.0);
    assert_eq!(x, b.width - 10.0);
    assert!((y - expected_y).abs() < 1e-12);
}

#[test]
fn a_disk_stops_against_the_imaginary_wall_under_an_overhang_as_in_the_papers_fig_14() {
    // A large disk K held high (think of it as resting on a column to its left) overhangs the
    // floor; a small floor disk F stands to its right. Physically a disk rolling left off F would
    // pass under K. The highest boundary line keeps only K's widest point: its offset curve
    // drops vertically at x = 135, a "lid" over the space under K.
    let k = (100.0, 60.0, 25.0);
    let f = (150.0, 10.0, 10.0);
    let (x, y) = settle(&[k, f], 10.0, 140.0);
    assert_eq!(x, 135.5, "it stops one grid step short of the lid");
    let new = Disk::new(x, y, 10.0);
    let (kd, fd) = (Disk::new(k.0, k.1, k.2), Disk::new(f.0, f.1, f.2));
    assert!(new.gap(&fd).abs() < 1e-9, "it rests on F's slope");
    assert!(
        new.gap(&kd) > 10.0,
        "and does not touch K: nothing holds it from the left"
    );
    assert!(
        y - 10.0 > 10.0,
        "it hangs on the slope well above the floor it could roll to"
    );
    // A disk dropped over the space under K meets K's top, not the space beneath it, rolls off
    // K and ends at the same imaginary wall.
    let disks = [Disk::new(k.0, k.1, k.2), fd];
    assert!(
        highest_boundary_line(&disks, 10.0, 110.0) > k.1,
        "the space under K is covered"
    );
    assert_eq!(settle(&[k, f], 10.0, 110.0), (x, y));
}

#[test]
fn envelope_packings_of_every_preset_are_overlap_free_inside_the_box_and_at_local_minima() {
    let dx = EnvelopeParams::default().dx;
    for preset in PRESETS {
        for seed in 1..=12 {
            let packing = envelope_packing(preset, seed);
            let report = check_geometry(&packing, 1e-9);
            assert!(
                report.passes(),
                "{preset} seed {seed}: {}",
                report.verdict()
            );
            let disks = packing.disks();
            for (i, d) in disks.iter().enumerate() {
                let pile = &disks[..i];
                let m = (d.x / dx).round() as i64;
                assert_eq!(
                    m as f64 * dx,
                    d.x,
                    "{preset}/{seed} disk {i} is on the grid"
                );
                assert_eq!(
                    highest_boundary_line(pile, d.r, d.x),
                    d.y,
                    "{preset}/{seed} disk {i} on the line"
                );
                let (lo, hi) = grid_limits(&packing.box_spec, d.r, dx).unwrap();
                for n in [m - 1, m + 1] {
                    if (lo..=hi).contains(&n) {
                        let neighbour = highest_boundary_line(pile, d.r, n as f64 * dx);
                        assert!(
                            neighbour >= d.y,
                            "{preset}/{seed} disk {i}: neighbour {n} is lower"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn the_lid_disk_of_fig_14_is_found_unsupported_and_valley_disks_are_not() {
    use grainpack::packing::{Packing, Particle};
    use grainpack::validate::unsupported_disks;
    let mut packing = Packing::new("envelope", BoxSpec::default());
    let mut add = |x: f64, y: f64, r: f64| {
        let draw = packing.particles.len();
        packing.particles.push(Particle {
            x,
            y,
            r,
            drop_x: x,
            draw,
        });
    };
    // K hangs in the air here (it has no supports: flagged with 0), F stands on the floor, the
    // Fig. 14 disk rests on F's slope against K's imaginary wall, and a disk sits in the valley
    // between two floor disks.
    let k = (100.0, 60.0, 25.0);
    let f = (150.0, 10.0, 10.0);
    let (x, y) = settle(&[k, f], 10.0, 140.0);
    for (x, y, r) in [k, f, (x, y, 10.0), (200.0, 10.0, 10.0), (230.0, 10.0, 10.0)] {
        add(x, y, r);
    }
    add(215.0, 10.0 + 175f64.sqrt(), 10.0);
    let unsupported = unsupported_disks(&packing, 0.5);
    let lids: Vec<(usize, usize)> = unsupported
        .iter()
        .map(|u| (u.particle, u.supports))
        .collect();
    assert_eq!(
        lids,
        [(0, 0), (2, 1)],
        "K floats; the Fig. 14 disk has one support"
    );
}

/// The packing file of `grading` by the fast walk and by the full-scan specification.
fn fast_and_reference_files(
    grading: &Grading,
    box_spec: BoxSpec,
    dx: f64,
    seed: u64,
) -> (String, String) {
    let run = |strategy: &mut EnvelopeDeposition| {
        let source = DrawSource::new(grading.clone(), Seed::Pcg(seed), box_spec.width).unwrap();
        packing_to_json(&deposit(strategy, &box_spec, source, &StopRule::default()).unwrap())
    };
    let params = EnvelopeParams { dx };
    (
        run(&mut EnvelopeDeposition::new(params).unwrap()),
        run(&mut EnvelopeDeposition::reference(params).unwrap()),
    )
}

#[test]
fn the_fast_walk_writes_the_same_packing_file_byte_for_byte_as_the_full_scan_specification() {
    let dir = tempfile::tempdir().unwrap();
    let one_size = dir.path().join("one-size.json");
    std::fs::write(
        &one_size,
        r#"{"name": "one size", "classes": [{"diameter": 30.0, "percent": 100.0}]}"#,
    )
    .unwrap();
    let mut gradings: Vec<Grading> = PRESETS
        .iter()
        .map(|p| Grading::preset(p).unwrap())
        .collect();
    gradings.push(Grading::from_preset_or_file(one_size.to_str().unwrap()).unwrap());
    let paper = BoxSpec::default();
    let wide = BoxSpec {
        width: 3_000.0,
        height: 100.0,
        overfill: 10.0,
    };
    let tall = BoxSpec {
        width: 160.0,
        height: 1_500.0,
        overfill: 10.0,
    };
    let mut compared = 0;
    for grading in &gradings {
        for seed in 1..=20 {
            let (fast, reference) = fast_and_reference_files(grading, paper, 0.5, seed);
            assert!(fast == reference, "{} seed {seed}", grading.name);
            compared += 1;
        }
        // Odd grid spacings: points off the disks' half-millimetre centres, walls off the grid.
        for (dx, seed) in [(0.37, 11), (0.7, 12), (1.3, 13)] {
            let (fast, reference) = fast_and_reference_files(grading, paper, dx, seed);
            assert!(fast == reference, "{} dx {dx}", grading.name);
            compared += 1;
        }
        for (box_spec, seed) in [(wide, 21), (tall, 22)] {
            let (fast, reference) = fast_and_reference_files(grading, box_spec, 0.5, seed);
            assert!(fast == reference, "{} {box_spec:?}", grading.name);
            compared += 1;
        }
    }
    assert_eq!(compared, 100);
}

/// The index once took its column width from the first disk, so a 0.001 mm first draw before
/// disks of 20 mm made every query read some 20,000 columns. The work of a query, in
/// columns read, is now what it is without the tiny disk, and the line is still the full scan's.
#[test]
fn a_tiny_first_disk_does_not_make_every_later_query_read_thousands_of_columns() {
    let box_spec = BoxSpec::default();
    let rows: Vec<Disk> = (0..1_500)
        .map(|k| {
            let (i, j) = ((k % 12) as f64, (k / 12) as f64);
            Disk::new(12.0 + 20.0 * i + 5.0 * (j % 2.0), 10.0 + 17.4 * j, 10.0)
        })
        .collect();
    let tiny_first = Pile::from_disks(
        box_spec,
        std::iter::once(Disk::new(100.0, 0.0005, 0.0005)).chain(rows.iter().copied()),
    );
    let without = Pile::from_disks(box_spec, rows.iter().copied());
    for i in 0..500 {
        let x = 250.0 * (i as f64 + 0.5) / 500.0;
        let read = tiny_first.columns_within_reach(10.0, x);
        assert!(
            read <= without.columns_within_reach(10.0, x) + 1 && read <= 6,
            "x = {x}: {read} columns read"
        );
        let full = highest_boundary_line(tiny_first.disks(), 10.0, x);
        assert_eq!(
            tiny_first.highest_boundary_line(10.0, x).to_bits(),
            full.to_bits()
        );
    }
}

/// A radius whose line on the grid would pass the memory bound is walked through the index,
/// to the rest the full scan gives.
#[test]
fn a_grid_too_fine_to_keep_is_walked_through_the_index_to_the_full_scan_rest() {
    let box_spec = BoxSpec {
        width: 5_000.0,
        height: 100.0,
        overfill: 10.0,
    };
    let dx = 0.001;
    assert!((box_spec.width / dx) as usize > grainpack::deposition::MAX_SURFACE_POINTS);
    let disks = [
        Disk::new(2_000.0, 10.0, 10.0),
        Disk::new(2_020.0, 10.0, 10.0),
    ];
    let pile = Pile::from_disks(box_spec, disks);
    let params = EnvelopeParams { dx };
    let mut fast = EnvelopeDeposition::new(params).unwrap();
    let mut reference = EnvelopeDeposition::reference(params).unwrap();
    for (r, drop_x) in [(10.0, 2_009.0), (15.0, 2_010.7)] {
        let a = fast.settle(&pile, r, drop_x).unwrap();
        let b = reference.settle(&pile, r, drop_x).unwrap();
        assert_eq!(
            (a.centre.x.to_bits(), a.centre.y.to_bits()),
            (b.centre.x.to_bits(), b.centre.y.to_bits())
        );
        assert!(a.centre.y > r, "it rests on the two disks");
    }
}
