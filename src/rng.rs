//! Uniform random numbers for the particle draws: the paper's middle-product generator and a
//! modern default (PCG), behind one small trait.
//!
//! ## References
//! Konishi (1971) §2.1: "with two 6-digit numbers x(n−1), x(n), the product (up to 12 digits,
//! zero-padded) is formed and its middle 6 digits are the next number". In integers:
//! x(n+1) = floor(x(n−1)·x(n) / 1000) mod 10⁶, and u = x / 10⁶. The method is a cousin of von
//! Neumann's middle-square method and shares its weakness: it can fall to 0 (then stays there) or
//! into a cycle. [`MiddleProduct`] detects both (Brent's cycle detection on the pair state) and
//! returns [`Error::DegenerateGenerator`] rather than feeding repeated numbers into a packing.

use rand_core::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// A stream of uniform numbers in [0, 1).
pub trait UniformSource {
    /// The next number, or an error when the generator can no longer produce fresh numbers.
    fn next_uniform(&mut self) -> Result<f64>;
}

/// Which generator `--rng` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum RngKind {
    /// PCG-64 (rand_pcg's Lcg128Xsl64), seeded with one unsigned integer.
    Pcg,
    /// The paper's middle-product generator, seeded with two 6-digit numbers.
    Konishi,
}

/// A parsed `--seed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Seed {
    Pcg(u64),
    /// x(0), x(1), each within 0–999999.
    Konishi(u32, u32),
}

impl Seed {
    /// Parses `--seed` for the chosen generator: `N` for pcg, `X0,X1` for konishi.
    pub fn parse(kind: RngKind, text: &str) -> Result<Seed> {
        let text = text.trim();
        match kind {
            RngKind::Pcg => text.parse::<u64>().map(Seed::Pcg).map_err(|_| {
                Error::flag(
                    "--seed",
                    format!(
                        "'{text}' is not an unsigned integer (the pcg generator takes one number)"
                    ),
                )
            }),
            RngKind::Konishi => {
                let parts: Vec<&str> = text.split(',').map(str::trim).collect();
                let parse =
                    |s: &str| -> Option<u32> { s.parse::<u32>().ok().filter(|&v| v <= 999_999) };
                match parts.as_slice() {
                    [a, b] => match (parse(a), parse(b)) {
                        (Some(x0), Some(x1)) => Ok(Seed::Konishi(x0, x1)),
                        _ => Err(Error::flag(
                            "--seed",
                            format!("'{text}': konishi seeds must be two numbers within 0-999999"),
                        )),
                    },
                    _ => Err(Error::flag(
                        "--seed",
                        format!("'{text}': the konishi generator takes two seeds, e.g. --seed 123456,654321"),
                    )),
                }
            }
        }
    }

    /// The generator this seed starts.
    pub fn generator(self) -> Box<dyn UniformSource + Send> {
        match self {
            Seed::Pcg(s) => Box::new(Pcg(rand_pcg::Pcg64::seed_from_u64(s))),
            Seed::Konishi(x0, x1) => Box::new(MiddleProduct::new(x0, x1)),
        }
    }
}

impl std::fmt::Display for Seed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Seed::Pcg(s) => write!(f, "{s}"),
            Seed::Konishi(a, b) => write!(f, "{a:06},{b:06}"),
        }
    }
}

/// PCG-64 mapped to [0, 1) with 53 random bits.
pub struct Pcg(pub rand_pcg::Pcg64);

impl UniformSource for Pcg {
    fn next_uniform(&mut self) -> Result<f64> {
        Ok((self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64))
    }
}

const MODULUS: u64 = 1_000_000;

/// The paper's middle-product generator.
#[derive(Clone, Debug)]
pub struct MiddleProduct {
    previous: u64,
    current: u64,
    /// Numbers produced so far.
    produced: u64,
    /// Brent's cycle detection: a saved state, and how many steps since it was saved.
    saved: (u64, u64),
    power: u64,
    since_saved: u64,
}

impl MiddleProduct {
    /// Starts from x(0) and x(1); the first number returned is x(2) / 10⁶.
    pub fn new(x0: u32, x1: u32) -> Self {
        MiddleProduct {
            previous: x0 as u64,
            current: x1 as u64,
            produced: 0,
            saved: (x0 as u64, x1 as u64),
            power: 1,
            since_saved: 0,
        }
    }

    /// The next 6-digit number x(n+1), with degeneration checks.
    pub fn next_number(&mut self) -> Result<u64> {
        let next = (self.previous * self.current / 1000) % MODULUS;
        self.previous = self.current;
        self.current = next;
        self.produced += 1;
        if next == 0 {
            return Err(self.degenerate("it fell to 0, which it never leaves".into()));
        }
        let state = (self.previous, self.current);
        if state == self.saved {
            let period = self.since_saved + 1;
            return Err(self.degenerate(format!("it entered a cycle of {period} numbers")));
        }
        self.since_saved += 1;
        if self.since_saved == self.power {
            self.saved = state;
            self.power *= 2;
            self.since_saved = 0;
        }
        Ok(next)
    }

    fn degenerate(&self, what: String) -> Error {
        Error::DegenerateGenerator {
            seed: String::new(),
            numbers: self.produced,
            what,
        }
    }
}

impl UniformSource for MiddleProduct {
    fn next_uniform(&mut self) -> Result<f64> {
        self.next_number().map(|x| x as f64 / MODULUS as f64)
    }
}
