//! Uniform random numbers for the particle draws: the paper's middle-product generator and a
//! modern default (PCG), behind one small trait.
//!
//! ## References
//! Konishi (1971) §2.1: "with two 6-digit numbers x(n−1), x(n), the product (up to 12 digits,
//! zero-padded) is formed and its middle 6 digits are the next number". In integers:
//! x(n+1) = floor(x(n−1)·x(n) / 1000) mod 10⁶, and u = x / 10⁶. The method is a cousin of von
//! Neumann's middle-square method and shares its weakness: it can fall to 0 (then stays there) or
//! into a cycle. [`MiddleProduct`] detects both the moment they happen — it remembers every pair
//! state it has been in, so the first repeated state is caught before the number it would repeat
//! is used — and returns [`Error::DegenerateGenerator`] rather than feeding repeated numbers into
//! a packing. The memory is 8 bytes a number; the generator rarely lives past 10⁵ numbers (of
//! 2000 random seed pairs, every one degenerated within 200,000).

use crate::parameter::{Parameter, Reason};
use std::collections::HashSet;

/// A fixed, fast hash for the generator's seen states: SipHash (std's default) was most of the
/// cost of following a pair for its whole life (the failure study's 2000 pairs, median life
/// about 12,000 numbers); the states are the generator's own, so no flooding defence is needed.
type StateSet = HashSet<u64, foldhash::fast::FixedState>;

use rand_core::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// A stream of uniform numbers in [0, 1).
pub trait UniformSource {
    /// The next number, or an error when the generator can no longer produce fresh numbers.
    fn next_uniform(&mut self) -> Result<f64>;
}

/// Which generator `--rng` names (default [`RngKind::Pcg`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RngKind {
    /// PCG-64 (rand_pcg's Lcg128Xsl64), seeded with one unsigned integer.
    #[default]
    Pcg,
    /// The paper's middle-product generator, seeded with two 6-digit numbers.
    Konishi,
}

impl RngKind {
    /// The name files and `--rng` use.
    pub const fn name(self) -> &'static str {
        match self {
            RngKind::Pcg => "pcg",
            RngKind::Konishi => "konishi",
        }
    }
}

impl std::fmt::Display for RngKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A parsed `--seed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Seed {
    /// A seed of the PCG generator (`--rng pcg`).
    Pcg(u64),
    /// x(0), x(1), each within 0–999999.
    Konishi(u32, u32),
}

impl Seed {
    /// The generator this seed starts.
    pub fn kind(&self) -> RngKind {
        match self {
            Seed::Pcg(_) => RngKind::Pcg,
            Seed::Konishi(..) => RngKind::Konishi,
        }
    }

    /// Parses `--seed` for the chosen generator: `N` for pcg, `X0,X1` for konishi.
    pub fn parse(kind: RngKind, text: &str) -> Result<Seed> {
        let text = text.trim();
        match kind {
            RngKind::Pcg => text.parse::<u64>().map(Seed::Pcg).map_err(|_| {
                Error::invalid(
                    Parameter::Seed,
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
                        _ => Err(Error::invalid(
                            Parameter::Seed,
                            format!("'{text}': konishi seeds must be two numbers within 0-999999"),
                        )),
                    },
                    _ => Err(Error::invalid(
                        Parameter::Seed,
                        Reason::from(format!(
                            "'{text}': the konishi generator takes two seeds, e.g. "
                        ))
                        .cite(Parameter::Seed)
                        .then(" 123456,654321"),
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
    /// Every pair state (previous, current) seen, as previous · 10⁶ + current: the state
    /// determines all later numbers, so a repeated state means a cycle from here on.
    seen: StateSet,
}

impl MiddleProduct {
    /// Starts from x(0) and x(1); the first number returned is x(2) / 10⁶.
    pub fn new(x0: u32, x1: u32) -> Self {
        let (previous, current) = (x0 as u64 % MODULUS, x1 as u64 % MODULUS);
        MiddleProduct {
            previous,
            current,
            produced: 0,
            seen: StateSet::from_iter([previous * MODULUS + current]),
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
        if !self.seen.insert(self.previous * MODULUS + next) {
            let period = self.period();
            return Err(self.degenerate(format!("it entered a cycle of {period} numbers")));
        }
        Ok(next)
    }

    /// The length of the cycle the current state lies on (called once, on degeneration).
    fn period(&self) -> u64 {
        let start = (self.previous, self.current);
        let mut state = start;
        let mut n = 0;
        loop {
            state = (state.1, (state.0 * state.1 / 1000) % MODULUS);
            n += 1;
            if state == start {
                return n;
            }
        }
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
