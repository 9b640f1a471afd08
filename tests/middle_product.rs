//! The paper's middle-product generator (§2.1).

use grainpack::error::Error;
use grainpack::io::command_line::flag_message;
use grainpack::rng::{MiddleProduct, RngKind, Seed, UniformSource};
use grainpack::Parameter;

#[test]
fn the_middle_product_generator_gives_the_hand_worked_numbers() {
    // 123456 × 654321 = 080779|853|376 → the middle six digits 779853, and so on:
    // 654321 × 779853 = 510275... → 274194.
    let mut g = MiddleProduct::new(123456, 654321);
    let numbers: Vec<u64> = (0..6).map(|_| g.next_number().unwrap()).collect();
    assert_eq!(numbers, [779853, 274194, 831013, 858778, 655682, 85276]);
    let mut g = MiddleProduct::new(123456, 654321);
    assert_eq!(
        g.next_uniform().unwrap(),
        0.779853,
        "the first u is x(2) / 10^6"
    );
}

#[test]
fn the_middle_product_generator_falling_to_zero_is_detected() {
    // 775114, 922652 reaches 0 at its 18th number.
    let mut g = MiddleProduct::new(775114, 922652);
    let err = (0..100)
        .find_map(|_| g.next_number().err())
        .expect("it degenerates");
    match err {
        Error::DegenerateGenerator { numbers, what, .. } => {
            assert_eq!(numbers, 18);
            assert!(what.contains("0"), "{what}");
        }
        other => panic!("unexpected {other}"),
    }
}

#[test]
fn the_middle_product_generator_entering_a_cycle_is_detected() {
    // 1000 × 1000 / 1000 = 1000: a fixed point at once.
    let mut g = MiddleProduct::new(1000, 1000);
    let err = g.next_number().unwrap_err();
    assert!(err.to_string().contains("cycle of 1"), "{err}");
    // 716491, 36399 enters a 3-cycle after a few hundred numbers.
    let mut g = MiddleProduct::new(716491, 36399);
    let err = (0..10_000)
        .find_map(|_| g.next_number().err())
        .expect("it degenerates");
    assert!(err.to_string().contains("cycle of 3 numbers"), "{err}");
}

#[test]
fn konishi_seeds_are_two_six_digit_numbers() {
    assert_eq!(
        Seed::parse(RngKind::Konishi, "123456,654321").unwrap(),
        Seed::Konishi(123456, 654321)
    );
    for bad in ["123456", "1000000,1", "a,b", "1,2,3", "-1,5"] {
        let err = Seed::parse(RngKind::Konishi, bad).unwrap_err();
        assert!(flag_message(&err).starts_with("--seed"), "{bad}: {err}");
        assert_eq!(err.parameter(), Some(Parameter::Seed), "{bad}");
    }
    assert!(Seed::parse(RngKind::Pcg, "1,2").is_err());
}

#[test]
fn a_cycle_is_caught_at_its_first_repeated_state_so_no_draw_repeats() {
    // 857107, 632407 enters a 3-cycle: its state first repeats at the 9,605th number (worked out
    // independently by listing the states).
    let mut g = MiddleProduct::new(857107, 632407);
    let mut numbers = Vec::new();
    let err = loop {
        match g.next_number() {
            Ok(x) => numbers.push(x),
            Err(e) => break e,
        }
    };
    assert_eq!(numbers.len(), 9604);
    assert!(err.to_string().contains("cycle of 3 numbers"), "{err}");
    let states: std::collections::HashSet<(u64, u64)> =
        numbers.windows(2).map(|w| (w[0], w[1])).collect();
    assert_eq!(
        states.len(),
        numbers.len() - 1,
        "no pair of consecutive numbers repeats"
    );
}
