//! Typed errors. Every message names what the user has to fix: the flag, the file and field, or
//! the disk, in one line.

use std::path::PathBuf;

/// Everything that can go wrong in grainpack. Match a cause by its variant; new variants may
/// come.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter's value is out of range or inconsistent: `dx: must be positive, got -1`.
    /// `parameter` is the name of the flag that sets it without its dashes (`dx`, `max-discards`)
    /// or, for a parameter no flag sets, a description (`rigid-body parameter dt`); the command
    /// line writes it as the flag ([`Error::flag_message`]).
    #[error("{parameter}: {reason}")]
    InvalidParameter {
        parameter: &'static str,
        reason: String,
    },

    /// A grading (preset or file) is not usable.
    #[error("grading {source_name}: {field}: {reason}")]
    InvalidGrading {
        /// The preset name or file path.
        source_name: String,
        /// The offending field, e.g. `classes[2].diameter`.
        field: String,
        reason: String,
    },

    /// A file (draws, packing, grading, scenario) is malformed or inconsistent.
    #[error("{}: {}{reason}", path.display(), field_prefix(field))]
    InvalidFile {
        path: PathBuf,
        /// The offending field, e.g. `particles[3].r`; empty when the file as a whole is wrong.
        field: String,
        reason: String,
    },

    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// The paper's middle-product generator fell into a fixed point or a cycle; continuing would
    /// give a packing of repeated draws.
    #[error("--seed {seed}: the middle-product generator degenerated after {numbers} number{} ({what}); choose other seeds", if *numbers == 1 { "" } else { "s" })]
    DegenerateGenerator {
        seed: String,
        numbers: u64,
        what: String,
    },

    /// A draw's drop point is outside the box it is deposited in: draws made for a wider box.
    #[error("draw {draw}: the drop point {} mm is outside the box width [0, {}] (draws made for a box {} mm wide or more?)", num(*drop_x), num(*width), num(*drop_x))]
    DrawOutsideBox {
        draw: usize,
        /// The drop point, mm.
        drop_x: f64,
        /// The box width, mm.
        width: f64,
    },

    /// The disks a strategy kept cover more than the box up to H + ΔH: the strategy overlaps
    /// them, and its runs would never reach H + ΔH to stop.
    #[error("draw {draw}: the disks kept by {strategy} cover {} mm², more than the box's {} mm² up to H + ΔH: the strategy overlaps disks", num(*area), num(*box_area))]
    Overfilled {
        draw: usize,
        /// The strategy's name.
        strategy: &'static str,
        /// The kept disks' total area, mm².
        area: f64,
        /// Width × (H + ΔH), mm².
        box_area: f64,
    },

    /// A strategy could not place a disk; `draw` is filled in by the driver, which knows it.
    #[error("{}{reason}", draw.map(|d| format!("draw {d}: ")).unwrap_or_default())]
    Deposition { draw: Option<usize>, reason: String },

    /// A statics problem the solver could not decide within its limits (they are named).
    #[error("{0}")]
    Statics(String),
}

/// The largest length any input may give, mm (1 km): box sizes beyond it only saturate grids
/// and loops.
pub const MAX_MM: f64 = 1e6;

/// A number as messages show it: `{}` for ordinary magnitudes, `{:e}` for huge or tiny ones, so
/// that 1e300 prints as `1e300`, not 301 digits.
pub fn num(v: f64) -> String {
    let a = v.abs();
    if v != 0.0 && a.is_finite() && !(1e-6..1e9).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A number with `decimals` fixed decimals, as reports print them, but in exponent form when it
/// is huge (a 1e300 mean would print 300 digits).
pub fn fixed(v: f64, decimals: usize) -> String {
    if v.is_finite() && v.abs() >= 1e9 {
        format!("{v:.decimals$e}")
    } else {
        format!("{v:.decimals$}")
    }
}

/// Why `value` is not a length in (0, [`MAX_MM`]] mm (or [0, MAX_MM] with `allow_zero`), or
/// `None` when it is.
pub fn length_problem(value: f64, allow_zero: bool) -> Option<String> {
    let positive = value > 0.0 || (allow_zero && value == 0.0);
    if value.is_finite() && positive && value <= MAX_MM {
        return None;
    }
    let what = if allow_zero {
        "non-negative"
    } else {
        "positive"
    };
    Some(format!(
        "must be a {what} number of mm up to {}, got {}",
        num(MAX_MM),
        num(value)
    ))
}

/// `field: ` before a reason, or nothing for a reason about the whole file.
fn field_prefix(field: &str) -> String {
    if field.is_empty() {
        String::new()
    } else {
        format!("{field}: ")
    }
}

impl Error {
    /// The parameter an [`Error::InvalidParameter`] is about (`width`, `max-discards`); `None`
    /// for other errors.
    ///
    /// ```
    /// use grainpack::prelude::*;
    ///
    /// let rule = StopRule { max_discards: 0, max_particles: None };
    /// assert_eq!(rule.validate().unwrap_err().parameter(), Some("max-discards"));
    /// ```
    pub fn parameter(&self) -> Option<&'static str> {
        match self {
            Error::InvalidParameter { parameter, .. } => Some(parameter),
            _ => None,
        }
    }

    /// The message as the command line prints it: a parameter a flag sets written as that flag
    /// (`--dx: must be …`); other errors as they display.
    pub fn flag_message(&self) -> String {
        match self {
            Error::InvalidParameter { parameter, reason } if !parameter.contains(' ') => {
                format!("--{parameter}: {reason}")
            }
            other => other.to_string(),
        }
    }

    /// An [`Error::InvalidParameter`] about the parameter `flag` sets (`--dx`, or a description
    /// for a parameter without a flag).
    pub fn flag(flag: &'static str, reason: impl Into<String>) -> Self {
        Error::InvalidParameter {
            parameter: flag.trim_start_matches("--"),
            reason: reason.into(),
        }
    }

    /// Checks a length flag that may be zero: `--tolerance: must be a non-negative number of mm`.
    pub fn check_non_negative_mm(flag: &'static str, value: f64) -> Result<()> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(Error::flag(
                flag,
                format!("must be a non-negative number of mm, got {}", num(value)),
            ))
        }
    }

    /// Checks a length flag against [`length_problem`]: `--width: must be a positive number of mm
    /// up to 1e6, got 1e300`.
    pub fn check_length(flag: &'static str, value: f64, allow_zero: bool) -> Result<()> {
        match length_problem(value, allow_zero) {
            Some(reason) => Err(Error::flag(flag, reason)),
            None => Ok(()),
        }
    }

    /// The same complaint about a value given under another flag's name (a library check that
    /// says `--tolerance` for `analyze --contact-tolerance`); other errors pass unchanged.
    pub fn for_flag(self, flag: &'static str) -> Self {
        match self {
            Error::InvalidParameter { reason, .. } => Error::flag(flag, reason),
            other => other,
        }
    }

    /// Shorthand for [`Error::InvalidFile`].
    pub fn file(
        path: impl Into<PathBuf>,
        field: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Error::InvalidFile {
            path: path.into(),
            field: field.into(),
            reason: reason.into(),
        }
    }
}

impl Error {
    /// A strategy's failure to place a disk, before the driver names the draw.
    pub fn deposition(reason: impl Into<String>) -> Self {
        Error::Deposition {
            draw: None,
            reason: reason.into(),
        }
    }

    /// Names the draw in a [`Error::Deposition`]; other errors pass unchanged.
    pub fn with_draw(self, index: usize) -> Self {
        match self {
            Error::Deposition { reason, .. } => Error::Deposition {
                draw: Some(index),
                reason,
            },
            other => other,
        }
    }
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
