//! Typed errors. Every message names what the user has to fix: the parameter, the file and
//! field, or the disk, in one line.

use std::path::PathBuf;

use crate::geometry::Point;
use crate::parameter::{Parameter, Reason};

/// Everything that can go wrong in grainpack. Match a cause by its variant; new variants may
/// come.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter's value is out of range or inconsistent. It displays as
    /// `max_discards: must be within 1-1000000, got 0`; the command line writes each parameter
    /// as the flag that sets it, `--max-discards: …` ([`Error::naming`]).
    #[error("{parameter}: {reason}")]
    InvalidParameter {
        /// The parameter.
        parameter: Parameter,
        /// What is wrong with its value.
        reason: Reason,
    },

    /// A grading (preset or file) is not usable.
    #[error("grading {source_name}: {field}: {reason}")]
    InvalidGrading {
        /// The preset name or file path.
        source_name: String,
        /// The offending field, e.g. `classes[2].diameter`.
        field: String,
        /// What is wrong with it.
        reason: Reason,
    },

    /// A file (draws, packing, grading, scenario) is malformed or inconsistent.
    #[error("{}: {}{reason}", path.display(), field_prefix(field))]
    InvalidFile {
        /// The file, as it was named.
        path: PathBuf,
        /// The offending field, e.g. `particles[3].r`; empty when the file as a whole is wrong.
        field: String,
        /// What is wrong with it.
        reason: Reason,
    },

    /// A packing in memory is malformed or inconsistent ([`Packing::validate`](crate::packing::Packing::validate)).
    #[error("packing: {}{reason}", field_prefix(field))]
    InvalidPacking {
        /// The offending field, e.g. `particles[3].r`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },

    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file, as it was named.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },

    /// The paper's middle-product generator fell into a fixed point or a cycle; continuing would
    /// give a packing of repeated draws.
    #[error("{}", degenerate(seed, *numbers, what, &library_name))]
    DegenerateGenerator {
        /// The seed, as [`Seed::parse`](crate::rng::Seed::parse) takes it (`X0,X1`).
        seed: String,
        /// How many numbers it gave before it degenerated.
        numbers: u64,
        /// How it degenerated (a fixed point, a cycle of some length).
        what: String,
    },

    /// A draw's drop point is outside the box it is deposited in: draws made for a wider box.
    #[error("draw {draw}: the drop point {} mm is outside the box width [0, {}] (draws made for a box {} mm wide or more?)", num(*drop_x), num(*width), num(*drop_x))]
    DrawOutsideBox {
        /// The draw's index in the draw sequence.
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
        /// The draw whose disk passed the box's area.
        draw: usize,
        /// The strategy's name.
        strategy: &'static str,
        /// The kept disks' total area, mm².
        area: f64,
        /// Width × (H + ΔH), mm².
        box_area: f64,
    },

    /// A strategy could not place a disk, for `cause`; `draw` is filled in by the driver, which
    /// knows it.
    #[error("{}{cause}", draw.map(|d| format!("draw {d}: ")).unwrap_or_default())]
    Deposition {
        /// The draw being placed (`None` when a strategy is called outside the driver).
        draw: Option<usize>,
        /// Why it could not be placed.
        cause: DepositionFailure,
    },

    /// An external physics engine (LAMMPS) is missing or failed: the message says how to
    /// install it, or quotes the engine's own error.
    #[error("{0}")]
    Engine(String),

    /// A statics problem the solver could not decide within its limits (they are named).
    #[error(transparent)]
    Statics(#[from] StaticsLimit),

    /// A command-line argument is wrong: made by the `grainpack` binary and by the checks of
    /// [`io::command_line`](crate::io::command_line), which name the flag (`--output`) or the
    /// argument (`standard output`). The library's own functions never return it.
    #[error("{argument}: {reason}")]
    CommandLine {
        /// The flag or argument, as the command line spells it.
        argument: &'static str,
        /// What is wrong with it.
        reason: String,
    },
}

/// [`Error::DegenerateGenerator`]'s message, the seed's parameter written by `name`.
fn degenerate(seed: &str, numbers: u64, what: &str, name: &dyn Fn(Parameter) -> String) -> String {
    format!(
        "{} {seed}: the middle-product generator degenerated after {numbers} number{} ({what}); choose other seeds",
        name(Parameter::Seed),
        if numbers == 1 { "" } else { "s" }
    )
}

/// [`StaticsLimit::Undecided`]'s message, the least-friction parameter written by `name`.
fn undecided(
    status: &str,
    max_iterations: u32,
    contacts: usize,
    name: &dyn Fn(Parameter) -> String,
) -> String {
    format!(
        "the friction solver stopped undecided ({status}, at most {max_iterations} iterations, {contacts} contacts): μ is on the edge of admissibility; {} brackets μ*",
        name(Parameter::LeastFriction)
    )
}

/// A parameter as the library writes it: its name.
fn library_name(parameter: Parameter) -> String {
    parameter.name().to_string()
}

/// Which limit stopped a statics solve ([`Error::Statics`]). Match a cause by its variant.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StaticsLimit {
    /// The interior point stopped at its iteration limit or without progress: μ within about the
    /// resolution of μ* makes the problem degenerate.
    #[error("{}", undecided(status, *max_iterations, *contacts, &library_name))]
    Undecided {
        /// The solver's status, as clarabel names it.
        status: String,
        /// The iteration limit it had.
        max_iterations: u32,
        /// Contacts in the problem.
        contacts: usize,
    },
    /// One solve passed its wall-time limit, s.
    #[error("the friction solver did not decide within its time limit of {} s ({contacts} contacts)", num(*seconds))]
    SolveTime {
        /// The limit, s.
        seconds: f64,
        /// Contacts in the problem.
        contacts: usize,
    },
    /// The least-friction search passed its wall-time limit, s, with μ* in [lower, upper].
    #[error("the least-friction search passed its time limit of {} s with μ* in [{lower:.4}, {upper:.4}]", num(*seconds))]
    SearchTime {
        /// The limit, s.
        seconds: f64,
        /// The largest μ found inadmissible.
        lower: f64,
        /// The least μ found admissible.
        upper: f64,
    },
    /// The least-friction search made its most solves without a certified force set.
    #[error("the least-friction search found no certified force set in {probes} solves, with μ* in [{lower:.4}, ∞)")]
    SearchProbes {
        /// Solves made.
        probes: usize,
        /// The largest μ found inadmissible.
        lower: f64,
    },
    /// The solver refused the problem's data.
    #[error("the friction problem was refused by the solver: {0}")]
    Refused(String),
}

/// Why a strategy could not place a disk ([`Error::Deposition`]). Match a cause by its variant;
/// new variants may come. A parameter that would cure it is named as the library names it
/// (`width`, `dx`, `max_events`; [`DepositionFailure::parameter`]); the command line writes it
/// as its flag.
///
/// ```
/// use grainpack::error::DepositionFailure;
/// use grainpack::prelude::*;
///
/// let pile = Pile::empty(BoxSpec { width: 21.0, ..BoxSpec::default() });
/// let mut coarse = EnvelopeDeposition::new(EnvelopeParams { dx: 4.0 })?;
/// match coarse.settle(&pile, 10.2, 10.0) {
///     Err(Error::Deposition { cause: DepositionFailure::NoGridPoint { dx, .. }, .. }) => {
///         assert_eq!(dx, 4.0)
///     }
///     other => panic!("{other:?}"),
/// }
/// # Ok::<(), grainpack::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum DepositionFailure {
    /// The disk is not narrower than the box, or its radius is not a positive number (parameter
    /// `width`).
    DoesNotFit {
        /// mm.
        radius: f64,
        /// The box width, mm.
        width: f64,
    },
    /// The drop point is not a finite number.
    DropNotFinite {
        /// mm.
        drop_x: f64,
    },
    /// The envelope's grid of spacing `dx` has no point between the walls for the disk's centre
    /// (parameter `dx`).
    NoGridPoint {
        /// mm.
        radius: f64,
        /// The box width, mm.
        width: f64,
        /// The grid spacing, mm.
        dx: f64,
    },
    /// The rolling walk found no rest within `max_events` events (parameter `max_events`).
    NoRest {
        /// mm.
        radius: f64,
        /// mm.
        drop_x: f64,
        /// The limit it met.
        max_events: usize,
        /// The disk's centre after the last event.
        last: Point,
    },
    /// The rest the rolling walk found overlaps pile disk `pile_disk` (`None`: the box) by more
    /// than 100 × the contact tolerance: a broken invariant, reported rather than written into a
    /// packing.
    RestOverlaps {
        /// The rest's centre.
        at: Point,
        /// The pile disk it overlaps, `None` for the floor or a wall.
        pile_disk: Option<usize>,
        /// mm.
        depth: f64,
    },
    /// The rest a strategy returned breaks the [`Deposition`](crate::deposition::Deposition)
    /// contract: the driver checks every rest before it reaches a packing.
    BrokenContract {
        /// The strategy's name.
        strategy: &'static str,
        /// The disk's radius, mm.
        radius: f64,
        /// The rest's centre.
        at: Point,
        /// Which part of the contract it broke.
        breach: Breach,
    },
    /// A rapier body left the box (its centre `centre`) or got a non-finite position (`centre`
    /// `None`): the falling disk (`pile_disk` `None`) or, in a moving pile, pile disk
    /// `pile_disk`.
    Escaped {
        /// The falling disk's radius, mm.
        radius: f64,
        /// Its drop point, mm.
        drop_x: f64,
        /// The pile disk that escaped, `None` for the falling disk.
        pile_disk: Option<usize>,
        /// Where it was.
        centre: Option<Point>,
    },
}

impl DepositionFailure {
    /// The parameter that would cure the failure ([`Parameter::Width`], [`Parameter::Dx`],
    /// [`Parameter::MaxEvents`]); `None` when no parameter does.
    pub fn parameter(&self) -> Option<Parameter> {
        match self {
            DepositionFailure::DoesNotFit { .. } => Some(Parameter::Width),
            DepositionFailure::NoGridPoint { .. } => Some(Parameter::Dx),
            DepositionFailure::NoRest { .. } => Some(Parameter::MaxEvents),
            _ => None,
        }
    }

    /// The message with each parameter it names written by `name`: [`Display`](std::fmt::Display)
    /// writes the library's names (`width 250`), the command line its flags (`--width 250`).
    pub fn naming(&self, name: impl Fn(Parameter) -> String) -> String {
        match self {
            DepositionFailure::DoesNotFit { radius, width } => format!(
                "a disk of radius {} mm does not fit between the walls ({} {})",
                num(*radius),
                name(Parameter::Width),
                num(*width)
            ),
            DepositionFailure::DropNotFinite { drop_x } => {
                format!("the drop point {} mm is not a finite number", num(*drop_x))
            }
            DepositionFailure::NoGridPoint { radius, width, dx } => format!(
                "a disk of radius {} mm has no grid point between the walls ({} {}, {} {})",
                num(*radius),
                name(Parameter::Width),
                num(*width),
                name(Parameter::Dx),
                num(*dx)
            ),
            DepositionFailure::NoRest {
                radius,
                drop_x,
                max_events,
                last,
            } => format!(
                "rolling: no rest after {max_events} events ({}) for a disk of radius {} mm \
                 dropped at {} mm, last at ({}, {}) mm",
                name(Parameter::MaxEvents),
                num(*radius),
                num(*drop_x),
                num(last.x),
                num(last.y)
            ),
            DepositionFailure::RestOverlaps {
                at,
                pile_disk,
                depth,
            } => format!(
                "rolling: the rest at ({}, {}) mm overlaps {} by {} mm (more than 100 × the \
                 contact tolerance)",
                num(at.x),
                num(at.y),
                pile_disk.map_or("the box".to_string(), |k| format!("pile disk {k}")),
                num(*depth)
            ),
            DepositionFailure::Escaped {
                radius,
                drop_x,
                pile_disk,
                centre,
            } => escaped(*radius, *drop_x, *pile_disk, *centre),
            DepositionFailure::BrokenContract {
                strategy,
                radius,
                at,
                breach,
            } => {
                let what = match breach {
                    Breach::NotFinite => "is not a finite point".to_string(),
                    Breach::OutsideBox { depth, bound } => format!(
                        "reaches {} mm outside the box, more than its overlap bound of {} mm",
                        num(*depth),
                        num(*bound)
                    ),
                    Breach::Overlaps {
                        pile_disk,
                        depth,
                        bound,
                    } => format!(
                        "overlaps pile disk {pile_disk} by {} mm, more than its overlap bound of {} mm",
                        num(*depth),
                        num(*bound)
                    ),
                };
                format!(
                    "{strategy} broke the deposition contract: the rest at ({}, {}) mm of a disk of radius {} mm {what}",
                    num(at.x),
                    num(at.y),
                    num(*radius)
                )
            }
        }
    }
}

/// How a rest broke the [`Deposition`](crate::deposition::Deposition) contract
/// ([`DepositionFailure::BrokenContract`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Breach {
    /// A coordinate is NaN or infinite.
    NotFinite,
    /// The disk reaches through the floor or a wall by `depth` mm, more than the strategy's
    /// overlap bound `bound` (mm).
    OutsideBox {
        /// mm.
        depth: f64,
        /// mm.
        bound: f64,
    },
    /// The disk overlaps pile disk `pile_disk` by `depth` mm, more than the strategy's overlap
    /// bound `bound` (mm).
    Overlaps {
        /// The pile disk it overlaps most.
        pile_disk: usize,
        /// mm.
        depth: f64,
        /// mm.
        bound: f64,
    },
}

impl std::fmt::Display for DepositionFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.naming(library_name))
    }
}

impl std::error::Error for DepositionFailure {}

/// [`DepositionFailure::Escaped`]'s message.
fn escaped(radius: f64, drop_x: f64, pile_disk: Option<usize>, centre: Option<Point>) -> String {
    let how = match centre {
        Some(Point { x, y }) => format!(
            "left the box (centre at x = {}, y = {} mm)",
            fixed(x, 3),
            fixed(y, 3)
        ),
        None => "got a non-finite position".to_string(),
    };
    match pile_disk {
        None => format!(
            "the disk of radius {} mm dropped at x = {} mm {how}",
            num(radius),
            num(drop_x)
        ),
        Some(k) => format!(
            "pile disk {k} {how} while a disk of radius {} mm settled",
            num(radius)
        ),
    }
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
    /// The parameter an [`Error::InvalidParameter`] is about, or the one that would cure an
    /// [`Error::Deposition`] ([`DepositionFailure::parameter`]); `None` for other errors.
    ///
    /// ```
    /// use grainpack::prelude::*;
    ///
    /// let rule = StopRule { max_discards: 0, max_particles: None };
    /// assert_eq!(rule.validate().unwrap_err().parameter(), Some(Parameter::MaxDiscards));
    /// ```
    pub fn parameter(&self) -> Option<Parameter> {
        match self {
            Error::InvalidParameter { parameter, .. } => Some(*parameter),
            Error::Deposition { cause, .. } => cause.parameter(),
            _ => None,
        }
    }

    /// The message with each parameter it names written by `name`:
    /// [`Display`](std::fmt::Display) writes the library's names (`dx: must be …`, `… (width
    /// 250)`); the command line writes its flags (`--dx: must be …`, `… (--width 250)`).
    ///
    /// ```
    /// use grainpack::prelude::*;
    ///
    /// let rule = StopRule { max_discards: 0, max_particles: None };
    /// let error = rule.validate().unwrap_err();
    /// assert_eq!(error.to_string(), "max_discards: must be within 1-1000000, got 0");
    /// assert_eq!(
    ///     error.naming(|p| format!("<{p}>")),
    ///     "<max_discards>: must be within 1-1000000, got 0"
    /// );
    /// ```
    pub fn naming(&self, name: impl Fn(Parameter) -> String) -> String {
        match self {
            Error::InvalidParameter { parameter, reason } => {
                format!("{}: {}", name(*parameter), reason.naming(&name))
            }
            Error::InvalidGrading {
                source_name,
                field,
                reason,
            } => format!("grading {source_name}: {field}: {}", reason.naming(&name)),
            Error::InvalidFile {
                path,
                field,
                reason,
            } => format!(
                "{}: {}{}",
                path.display(),
                field_prefix(field),
                reason.naming(&name)
            ),
            Error::DegenerateGenerator {
                seed,
                numbers,
                what,
            } => degenerate(seed, *numbers, what, &name),
            Error::Deposition { draw, cause } => format!(
                "{}{}",
                draw.map(|d| format!("draw {d}: ")).unwrap_or_default(),
                cause.naming(name)
            ),
            Error::Statics(StaticsLimit::Undecided {
                status,
                max_iterations,
                contacts,
            }) => undecided(status, *max_iterations, *contacts, &name),
            other => other.to_string(),
        }
    }

    /// An [`Error::InvalidParameter`] about `parameter`.
    pub fn invalid(parameter: Parameter, reason: impl Into<Reason>) -> Self {
        Error::InvalidParameter {
            parameter,
            reason: reason.into(),
        }
    }

    /// An [`Error::CommandLine`] about `argument` (`--output`).
    pub fn command_line(argument: &'static str, reason: impl Into<String>) -> Self {
        Error::CommandLine {
            argument,
            reason: reason.into(),
        }
    }

    /// Checks a parameter that may be zero: `friction: must be a non-negative number, got -1`.
    pub fn check_non_negative(parameter: Parameter, value: f64) -> Result<()> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(Error::invalid(
                parameter,
                format!("must be a non-negative number, got {}", num(value)),
            ))
        }
    }

    /// Checks a length that may be zero: `tolerance: must be a non-negative number of mm, got -1`.
    pub fn check_non_negative_mm(parameter: Parameter, value: f64) -> Result<()> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(Error::invalid(
                parameter,
                format!("must be a non-negative number of mm, got {}", num(value)),
            ))
        }
    }

    /// Checks a length against [`length_problem`]: `width: must be a positive number of mm up
    /// to 1e6, got 1e300`.
    pub fn check_length(parameter: Parameter, value: f64, allow_zero: bool) -> Result<()> {
        match length_problem(value, allow_zero) {
            Some(reason) => Err(Error::invalid(parameter, reason)),
            None => Ok(()),
        }
    }

    /// The same complaint about a value given as another parameter (a check of
    /// [`detect_contacts`](crate::analysis::detect_contacts)' `tolerance` made for
    /// [`analyze`](crate::analysis::analyze)'s `contact_tolerance`); other errors pass unchanged.
    pub fn for_parameter(self, parameter: Parameter) -> Self {
        match self {
            Error::InvalidParameter { reason, .. } => Error::InvalidParameter { parameter, reason },
            other => other,
        }
    }

    /// Shorthand for [`Error::InvalidFile`].
    pub fn file(
        path: impl Into<PathBuf>,
        field: impl Into<String>,
        reason: impl Into<Reason>,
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
    pub fn deposition(cause: DepositionFailure) -> Self {
        Error::Deposition { draw: None, cause }
    }

    /// An [`Error::InvalidPacking`] as the complaint of the file `path` it was read from
    /// ([`Error::InvalidFile`]); other errors unchanged.
    pub fn in_file(self, path: &std::path::Path) -> Self {
        match self {
            Error::InvalidPacking { field, reason } => Error::file(path, field, reason),
            other => other,
        }
    }

    /// An [`Error::Deposition`] with the draw it happened at filled in (the driver knows it);
    /// other errors unchanged.
    pub fn with_draw(self, index: usize) -> Self {
        match self {
            Error::Deposition { cause, .. } => Error::Deposition {
                draw: Some(index),
                cause,
            },
            other => other,
        }
    }
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
