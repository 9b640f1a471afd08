//! `grainpack analyze` and the analysis library: analytic packings, window areas, the rose bin
//! convention, the grading of the result, and the `--json` contract.

mod cli;

use grainpack::io::command_line::flag_message;
use grainpack::Parameter;
use std::f64::consts::PI;

use grainpack::analysis::{
    analyze, analyze_detected, bin_center_deg, contact_plane_angle_deg, disk_rectangle_area,
    grading_comparison, AngleHistogram, Fabric, Window, DEFAULT_CONTACT_TOLERANCE,
};
use grainpack::geometry::Disk;
use grainpack::grading::Grading;
use grainpack::packing::{Contact, ContactTarget};

use crate::common::packing_in as packing_of;

fn assert_close(actual: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tolerance,
        "{what}: got {actual}, expected {expected} (± {tolerance})"
    );
}

/// Area of a disk of radius r below a chord at distance d above its centre (the segment formula).
fn area_below_chord(r: f64, d: f64) -> f64 {
    let segment_above = r * r * (d / r).acos() - d * (r * r - d * d).sqrt();
    PI * r * r - segment_above
}

/// Nonzero bins of a histogram as (centre, count).
fn nonzero_bins(histogram: &AngleHistogram) -> Vec<(f64, usize)> {
    histogram
        .bins
        .iter()
        .filter(|b| b.count > 0)
        .map(|b| (b.center_deg, b.count))
        .collect()
}

#[test]
fn a_square_array_has_porosity_one_minus_quarter_pi_planes_at_0_and_90_and_no_anisotropy() {
    let (r, n) = (10.0, 5);
    let disks: Vec<_> = (0..n)
        .flat_map(|i| (0..n).map(move |j| (r + 2.0 * r * j as f64, r + 2.0 * r * i as f64, r)))
        .collect();
    let side = 2.0 * r * n as f64;
    let packing = packing_of(side, side, &disks);
    let a = analyze(
        &packing,
        &Window::of_box(&packing.box_spec),
        DEFAULT_CONTACT_TOLERANCE,
    )
    .unwrap();
    assert_close(a.porosity, 1.0 - PI / 4.0, 1e-12, "porosity");
    assert_close(a.void_ratio, (4.0 - PI) / PI, 1e-12, "void ratio");
    // n rows of n − 1 side-by-side pairs (90° planes), as many stacked pairs (0° planes).
    let pairs = n * (n - 1);
    assert_eq!(a.contacts, 2 * pairs);
    assert_eq!(
        nonzero_bins(&a.contact_angle_histogram),
        [(0.0, pairs), (90.0, pairs)]
    );
    // Floor under the bottom row, each wall beside every row.
    assert_eq!(a.wall_contacts, 3 * n);
    assert_close(
        a.coordination_number,
        4.0 * pairs as f64 / (n * n) as f64,
        1e-12,
        "z",
    );
    assert_close(a.fabric.anisotropy, 0.0, 1e-12, "anisotropy");
    assert_close(a.fabric.eigenvalues[0], 0.5, 1e-12, "l1");
    assert_close(a.fabric.eigenvalues[1], 0.5, 1e-12, "l2");
    assert_eq!(a.fabric.principal_direction_deg, None);
}

#[test]
fn a_triangular_array_with_horizontal_rows_has_porosity_one_minus_pi_over_two_root_three_and_planes_at_90_and_plus_minus_30(
) {
    // Rows are horizontal, one row above the next shifted by r and raised by √3 r: a disk
    // touches its row neighbours side by side (normal 0°, plane 90°) and four disks of the rows
    // above and below (normals ±60°, ±120°, planes ∓30° and ±30°).
    let (r, rows, per_row) = (10.0, 8, 10);
    let h = 3f64.sqrt() * r;
    let disks: Vec<_> = (0..rows)
        .flat_map(|i| {
            let shift = if i % 2 == 1 { r } else { 0.0 };
            (0..per_row).map(move |j| (r + shift + 2.0 * r * j as f64, r + h * i as f64, r))
        })
        .collect();
    let width = 2.0 * r * per_row as f64 + r;
    let packing = packing_of(width, r + h * rows as f64, &disks);
    // The solid is periodic with a 2r × 2√3 r cell, so any window of whole cells, wherever it
    // sits inside the array, holds the lattice's solid fraction π / (2√3) exactly.
    let window = Window {
        x0: 3.7 * r,
        y0: 2.3 * r,
        x1: 3.7 * r + 4.0 * 2.0 * r,
        y1: 2.3 * r + 2.0 * 2.0 * h,
    };
    let a = analyze(&packing, &window, DEFAULT_CONTACT_TOLERANCE).unwrap();
    assert_close(a.porosity, 1.0 - PI / (2.0 * 3f64.sqrt()), 1e-9, "porosity");
    let same_row = rows * (per_row - 1);
    // Between rows i and i + 1, a disk touches the next row's disk up-right (normal 60°, plane
    // −30°) and up-left (normal 120°, plane 30°). Above an unshifted row (i even) every disk has
    // its up-right partner and all but the last their up-left one; above a shifted row the other
    // way round.
    let (even_gaps, odd_gaps) = (rows / 2, (rows - 1) / 2);
    let up_right = even_gaps * per_row + odd_gaps * (per_row - 1);
    let up_left = even_gaps * (per_row - 1) + odd_gaps * per_row;
    let bins = nonzero_bins(&a.contact_angle_histogram);
    assert_eq!(bins.len(), 3, "{bins:?}");
    let planes: Vec<f64> = bins.iter().map(|&(c, _)| c).collect();
    assert_eq!(planes, [-30.0, 30.0, 90.0]);
    assert_eq!(a.contact_angle_histogram.count_at(90.0), same_row);
    assert_eq!(a.contact_angle_histogram.count_at(-30.0), up_right);
    assert_eq!(a.contact_angle_histogram.count_at(30.0), up_left);
    assert_eq!(a.contacts, same_row + up_right + up_left);
    // The lattice's own planes, not only their bins.
    let s = 3f64.sqrt() / 2.0;
    assert_close(
        contact_plane_angle_deg([0.5, s]),
        -30.0,
        1e-12,
        "normal 60°",
    );
    assert_close(
        contact_plane_angle_deg([-0.5, s]),
        30.0,
        1e-12,
        "normal 120°",
    );
    assert_close(
        contact_plane_angle_deg([1.0, 0.0]),
        90.0,
        1e-12,
        "normal 0°",
    );
}

#[test]
fn a_disk_cut_by_the_h_line_counts_only_the_part_below_h_by_the_segment_formula() {
    let (r, y, height, width) = (10.0, 45.0, 50.0, 100.0);
    let packing = packing_of(width, height, &[(50.0, y, r)]);
    let expected = area_below_chord(r, height - y);
    let window = Window::of_box(&packing.box_spec);
    assert_close(
        disk_rectangle_area(&Disk::new(50.0, y, r), &window),
        expected,
        1e-9,
        "area below H",
    );
    let a = analyze(&packing, &window, DEFAULT_CONTACT_TOLERANCE).unwrap();
    assert_close(
        a.void_ratio,
        (width * height - expected) / expected,
        1e-9,
        "void ratio",
    );
    // And a chord below the centre: the disk mostly above H.
    let low = Disk::new(50.0, 53.0, r);
    assert_close(
        disk_rectangle_area(&low, &window),
        PI * r * r - area_below_chord(r, 3.0),
        1e-9,
        "area below H of a disk mostly above it",
    );
}

#[test]
fn a_disk_centred_on_a_window_edge_is_half_in_on_a_corner_a_quarter_and_beyond_it_not_at_all() {
    let window = Window {
        x0: 10.0,
        y0: 20.0,
        x1: 60.0,
        y1: 70.0,
    };
    let r = 5.0;
    let full = PI * r * r;
    let cases = [
        (
            "centred on the left edge",
            Disk::new(10.0, 40.0, r),
            full / 2.0,
        ),
        (
            "centred on the top edge",
            Disk::new(30.0, 70.0, r),
            full / 2.0,
        ),
        (
            "centred on the lower-left corner",
            Disk::new(10.0, 20.0, r),
            full / 4.0,
        ),
        (
            "centred on the upper-right corner",
            Disk::new(60.0, 70.0, r),
            full / 4.0,
        ),
        ("fully inside", Disk::new(30.0, 40.0, r), full),
        ("fully out, beside", Disk::new(70.0, 40.0, r), 0.0),
        ("fully out, touching the edge", Disk::new(5.0, 40.0, r), 0.0),
        (
            "out near a corner, its square box overlapping the window's",
            Disk::new(10.0 - 4.0, 20.0 - 4.0, r),
            0.0,
        ),
        (
            "larger than the window",
            Disk::new(35.0, 45.0, 100.0),
            2500.0,
        ),
    ];
    for (what, disk, expected) in cases {
        assert_close(disk_rectangle_area(&disk, &window), expected, 1e-9, what);
    }
}

#[test]
fn a_disk_crossing_a_corner_has_the_area_a_fine_numerical_integration_gives() {
    // Independent check of the exact formula where two window edges cut the disk off-centre.
    let disk = Disk::new(12.0, 23.0, 7.0);
    let window = Window {
        x0: 10.0,
        y0: 20.0,
        x1: 60.0,
        y1: 70.0,
    };
    // Midpoint rule over the x-range disk and window share, which has no kink inside.
    let (a, b) = (
        (disk.x - disk.r).max(window.x0),
        (disk.x + disk.r).min(window.x1),
    );
    let steps = 200_000;
    let dx = (b - a) / steps as f64;
    let numeric: f64 = (0..steps)
        .map(|i| {
            let x = a + (i as f64 + 0.5) * dx;
            let h = (disk.r * disk.r - (x - disk.x).powi(2)).max(0.0).sqrt();
            let len = (disk.y + h).min(window.y1) - (disk.y - h).max(window.y0);
            len.max(0.0) * dx
        })
        .sum();
    assert_close(disk_rectangle_area(&disk, &window), numeric, 1e-6, "area");
}

#[test]
fn rose_bin_edges_belong_to_the_bin_below_them_and_90_and_minus_90_are_one_bin() {
    // Bins are (c − 7.5°, c + 7.5°] over angles folded into (−90°, 90°].
    assert_eq!(bin_center_deg(7.5), 0.0);
    assert_eq!(bin_center_deg(7.500001), 15.0);
    assert_eq!(bin_center_deg(-7.5), -15.0);
    assert_eq!(bin_center_deg(-7.499999), 0.0);
    assert_eq!(bin_center_deg(90.0), 90.0);
    assert_eq!(bin_center_deg(-90.0), 90.0);
    assert_eq!(bin_center_deg(-82.5), 90.0);
    assert_eq!(bin_center_deg(-82.499999), -75.0);
    assert_eq!(bin_center_deg(82.5), 75.0);
    assert_eq!(bin_center_deg(180.0), 0.0);
    let histogram = AngleHistogram::from_angles([7.5, -82.5, 90.0, -90.0, 270.0]);
    let centres: Vec<f64> = histogram.bins.iter().map(|b| b.center_deg).collect();
    assert_eq!(
        centres,
        [-75.0, -60.0, -45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0]
    );
    assert_eq!(nonzero_bins(&histogram), [(0.0, 1), (90.0, 4)]);
}

#[test]
fn a_disk_resting_on_top_of_another_has_a_0_degree_contact_plane_and_side_by_side_90() {
    assert_eq!(contact_plane_angle_deg([0.0, 1.0]), 0.0);
    assert_eq!(contact_plane_angle_deg([0.0, -1.0]), 0.0);
    assert_eq!(contact_plane_angle_deg([1.0, 0.0]), 90.0);
    assert_eq!(contact_plane_angle_deg([-1.0, 0.0]), 90.0);
    // A line of centres rising to the right at 45° makes a plane falling to the right.
    let s = 0.5f64.sqrt();
    assert_close(contact_plane_angle_deg([s, s]), -45.0, 1e-12, "normal 45°");
}

#[test]
fn the_fabric_of_vertical_normals_only_points_up_with_anisotropy_two() {
    let f = Fabric::from_normals([[0.0, 1.0], [0.0, -1.0]]);
    assert_close(f.anisotropy, 2.0, 1e-12, "anisotropy");
    assert_eq!(f.eigenvalues, [1.0, 0.0]);
    assert_close(f.principal_direction_deg.unwrap(), 90.0, 1e-9, "direction");
    // Three normals at 0°, 30° and 60° average along 30°.
    let normals = [0.0f64, 30.0, 60.0].map(|a| [a.to_radians().cos(), a.to_radians().sin()]);
    let f = Fabric::from_normals(normals);
    assert_close(f.principal_direction_deg.unwrap(), 30.0, 1e-9, "direction");
    assert_close(f.eigenvalues[0] + f.eigenvalues[1], 1.0, 1e-12, "trace");
    let none = Fabric::from_normals([]);
    assert_eq!((none.anisotropy, none.principal_direction_deg), (0.0, None));
}

#[test]
fn a_principal_direction_just_past_vertical_reads_above_ninety_degrees_as_in_the_report() {
    // Normals 10° past vertical: 100°, beside the 80° of their mirror image, not −80°.
    let tilted = [100.0f64.to_radians()].map(|a| [a.cos(), a.sin()]);
    let f = Fabric::from_normals(tilted);
    assert_close(f.principal_direction_deg.unwrap(), 100.0, 1e-9, "direction");
    let horizontal = Fabric::from_normals([[1.0, 0.0], [-1.0, 0.0]]);
    assert_close(
        horizontal.principal_direction_deg.unwrap(),
        0.0,
        1e-9,
        "direction",
    );
    for angle in [
        -180.0,
        -90.0,
        -1e-13,
        0.0,
        179.999_999_999_999_97,
        180.0,
        270.0,
    ] {
        let folded = grainpack::analysis::fold_normal_deg(angle);
        assert!((0.0..180.0).contains(&folded), "{angle} folds to {folded}");
    }
}

#[test]
fn the_result_grading_weighs_disks_by_diameter_squared_against_the_target_curve() {
    // Two 20 mm disks and one 40 mm disk: masses 2 × 400 against 1600.
    let packing = packing_of(
        250.0,
        125.0,
        &[(10.0, 10.0, 10.0), (30.0, 10.0, 10.0), (80.0, 20.0, 20.0)],
    );
    let target = Grading::preset("A").unwrap();
    let g = grading_comparison(&packing, Some(&target));
    assert!(g.target.as_deref().unwrap().contains("reconstruction"));
    let rows: Vec<(f64, usize, f64, Option<f64>)> = g
        .points
        .iter()
        .map(|p| {
            (
                p.diameter_mm,
                p.count,
                p.result_percent_finer,
                p.target_percent_finer,
            )
        })
        .collect();
    let third = 100.0 / 3.0;
    let expected = [
        (20.0, 2, third, Some(20.0)),
        (30.0, 0, third, Some(45.0)),
        (40.0, 1, 100.0, Some(70.0)),
        (50.0, 0, 100.0, Some(100.0)),
    ];
    assert_eq!(rows.len(), expected.len());
    for (row, exp) in rows.iter().zip(expected) {
        assert_eq!((row.0, row.1, row.3), (exp.0, exp.1, exp.3));
        assert_close(row.2, exp.2, 1e-12, "result percent finer");
    }
    // Without a recorded target only the result is shown.
    let g = grading_comparison(&packing, None);
    assert_eq!(g.target, None);
    assert_eq!(g.points.len(), 2);
}

#[test]
fn the_file_contacts_are_used_when_present_and_an_explicit_detection_replaces_them() {
    // Two disks 1 mm apart: no geometric contact at 0.05 mm, but the file says they touch.
    let mut packing = packing_of(100.0, 50.0, &[(20.0, 10.0, 10.0), (41.0, 10.0, 10.0)]);
    packing.contacts = Some(vec![Contact {
        a: 0,
        b: ContactTarget::Particle(1),
        normal: [1.0, 0.0],
        gap: 1.0,
    }]);
    packing.contact_tolerance = Some(1.5);
    let window = Window::of_box(&packing.box_spec);
    let from_file = analyze(&packing, &window, DEFAULT_CONTACT_TOLERANCE).unwrap();
    assert_eq!((from_file.contacts, from_file.wall_contacts), (1, 0));
    assert_eq!(from_file.contact_tolerance_mm, Some(1.5));
    let detected = analyze_detected(&packing, &window, DEFAULT_CONTACT_TOLERANCE).unwrap();
    // Both on the floor, not touching each other or a wall.
    assert_eq!((detected.contacts, detected.wall_contacts), (0, 2));
    assert_eq!(
        detected.contact_tolerance_mm,
        Some(DEFAULT_CONTACT_TOLERANCE)
    );
}

#[test]
fn bad_windows_tolerances_and_empty_packings_are_refused_naming_the_flag() {
    let packing = packing_of(100.0, 50.0, &[(20.0, 10.0, 10.0)]);
    // The library names the parameter; the command line (`flag_message`) its flag.
    let error = |w: Window, t: f64| flag_message(&analyze(&packing, &w, t).unwrap_err());
    let w = |x0, y0, x1, y1| Window { x0, y0, x1, y1 };
    for (what, window) in [
        ("beyond the right wall", w(0.0, 0.0, 101.0, 50.0)),
        ("above H", w(0.0, 0.0, 100.0, 51.0)),
        ("below the floor", w(0.0, -1.0, 100.0, 50.0)),
        ("empty", w(10.0, 10.0, 10.0, 20.0)),
        ("inverted", w(30.0, 10.0, 20.0, 20.0)),
        ("without solid", w(60.0, 30.0, 90.0, 45.0)),
    ] {
        let e = error(window, 0.05);
        assert!(e.starts_with("--window: "), "{what}: {e}");
        let parameter = analyze(&packing, &window, 0.05).unwrap_err().parameter();
        assert_eq!(parameter, Some(Parameter::Window), "{what}");
    }
    let e = error(Window::of_box(&packing.box_spec), -0.1);
    assert!(e.starts_with("--contact-tolerance: "), "{e}");
    let empty = packing_of(100.0, 50.0, &[]);
    assert!(analyze(&empty, &Window::of_box(&empty.box_spec), 0.05).is_err());
    assert!("1,2,3".parse::<Window>().is_err());
    assert!("1,2,x,4".parse::<Window>().is_err());
    assert_eq!("1, 2,3,4".parse::<Window>().unwrap(), w(1.0, 2.0, 3.0, 4.0));
}
