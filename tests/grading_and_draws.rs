//! Gradings, number fractions and the Monte Carlo draws (§2.1).

use grainpack::draws::DrawSource;
use grainpack::grading::{Grading, SizeClass, PRESETS};
use grainpack::rng::Seed;

#[test]
fn mass_percents_become_number_fractions_proportional_to_mass_over_diameter_squared() {
    let a = Grading::preset("A").unwrap();
    let f = a.number_fractions();
    let w = [20.0 / 400.0, 25.0 / 900.0, 25.0 / 1600.0, 30.0 / 2500.0];
    let total: f64 = w.iter().sum();
    for (fi, wi) in f.iter().zip(w) {
        assert!((fi - wi / total).abs() < 1e-15);
    }
    assert_eq!(*a.cumulative_number_fractions().last().unwrap(), 1.0);
}

#[test]
fn presets_are_labelled_as_reconstructions_of_the_papers_fig_2() {
    for p in PRESETS {
        assert!(Grading::preset(p)
            .unwrap()
            .label()
            .contains("reconstruction of Konishi (1971) Fig. 2"));
    }
}

#[test]
fn the_size_is_the_first_class_whose_cumulative_number_fraction_exceeds_u() {
    let g = Grading {
        name: "two".into(),
        description: None,
        classes: vec![
            SizeClass {
                diameter: 10.0,
                percent: 50.0,
            },
            SizeClass {
                diameter: 20.0,
                percent: 50.0,
            },
        ],
    };
    // Number fractions 0.8 and 0.2.
    let cum = g.cumulative_number_fractions();
    assert!((cum[0] - 0.8).abs() < 1e-15);
    assert_eq!(g.diameter_for(0.0, &cum), 10.0);
    assert_eq!(g.diameter_for(0.7999, &cum), 10.0);
    assert_eq!(g.diameter_for(0.8001, &cum), 20.0);
    assert_eq!(g.diameter_for(0.999_999, &cum), 20.0);
}

#[test]
fn sample_frequencies_converge_to_the_number_fractions() {
    for preset in PRESETS {
        let grading = Grading::preset(preset).unwrap();
        let expected = grading.number_fractions();
        let mut source = DrawSource::new(grading.clone(), Seed::Pcg(7), 250.0).unwrap();
        let n = 200_000;
        let draws = source.next_draws(n).unwrap();
        for (class, p) in grading.classes.iter().zip(expected) {
            let count = draws
                .iter()
                .filter(|d| d.diameter == class.diameter)
                .count() as f64;
            let sigma = (p * (1.0 - p) / n as f64).sqrt();
            let freq = count / n as f64;
            assert!(
                (freq - p).abs() < 5.0 * sigma,
                "{preset} {}: {freq} vs {p}",
                class.diameter
            );
        }
        let mean_x = draws.iter().map(|d| d.drop_x).sum::<f64>() / n as f64;
        assert!(
            (mean_x - 125.0).abs() < 1.0,
            "drop points uniform over the width: mean {mean_x}"
        );
        assert!(draws.iter().all(|d| (0.0..250.0).contains(&d.drop_x)));
    }
}

#[test]
fn each_trial_takes_the_size_from_the_first_number_and_the_drop_point_from_the_second() {
    let grading = Grading::preset("A").unwrap();
    let cum = grading.cumulative_number_fractions();
    let mut source =
        DrawSource::new(grading.clone(), Seed::Konishi(123456, 654321), 250.0).unwrap();
    let draws = source.next_draws(3).unwrap();
    let u = [0.779853, 0.274194, 0.831013, 0.858778, 0.655682, 0.085276];
    for (i, d) in draws.iter().enumerate() {
        assert_eq!(d.diameter, grading.diameter_for(u[2 * i], &cum));
        assert_eq!(d.drop_x, u[2 * i + 1] * 250.0);
    }
}

#[test]
fn invalid_gradings_name_the_offending_field() {
    let class = |diameter, percent| SizeClass { diameter, percent };
    let cases: [(Vec<SizeClass>, &str); 6] = [
        (vec![], "classes"),
        (vec![class(0.0, 100.0)], "classes[0].diameter"),
        (
            vec![class(20.0, 50.0), class(20.0, 50.0)],
            "classes[1].diameter",
        ),
        (
            vec![class(20.0, 50.0), class(f64::NAN, 50.0)],
            "classes[1].diameter",
        ),
        (
            vec![class(20.0, 110.0), class(30.0, -10.0)],
            "classes[1].percent",
        ),
        (
            vec![class(20.0, 50.0), class(30.0, 49.0)],
            "classes[].percent",
        ),
    ];
    for (classes, field) in cases {
        let g = Grading {
            name: "g".into(),
            description: None,
            classes,
        };
        let err = g.validate().unwrap_err().to_string();
        assert!(err.contains(field), "{field}: {err}");
    }
    let a = Grading::preset("A").unwrap();
    assert!(a.check_fits_width(50.0).is_err());
    assert!(a.check_fits_width(50.5).is_ok());
}
