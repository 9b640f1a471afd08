//! The Monte Carlo particle draws: one size and one drop point per trial.
//!
//! ## References
//! Konishi (1971) §2.1 and §3: per trial the first uniform number u picks the size through the
//! number-based grading curve, the second the drop point x_j = u·B, uniform over the width of the
//! box. A trial whose disk is later discarded (the stop rule) has consumed its two numbers too, so
//! a sequence of draws is a property of (grading, generator, seed, width) alone and every
//! strategy can be run on the very same sequence.

use serde::{Deserialize, Serialize};

use crate::error::{length_problem, num, Error, Result};
use crate::grading::{diameter_problem, Grading};
use crate::rng::{RngKind, Seed, UniformSource};
use crate::Mm;

/// The `format` value of draws files.
pub const DRAWS_FORMAT: &str = "grainpack-draws/1";

/// One trial: a disk size and where it is dropped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Draw {
    /// Diameter, mm.
    pub diameter: Mm,
    /// Drop point x_j, mm, before snapping or the wall rule.
    pub drop_x: Mm,
}

impl Draw {
    /// Radius, mm: half the diameter.
    pub fn radius(&self) -> Mm {
        self.diameter / 2.0
    }
}

/// Where a sequence of draws came from, recorded in draws and packing files so that a run can be
/// repeated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrawOrigin {
    /// The grading the sizes are drawn from.
    pub grading: Grading,
    /// The uniform generator that made the draws.
    pub rng: RngKind,
    /// The seed as given to `--seed` (normalised).
    pub seed: String,
    /// The box width the drop points span, mm.
    pub width: Mm,
}

/// Generates draws lazily from a grading and a uniform source.
pub struct DrawSource {
    origin: DrawOrigin,
    cumulative: Vec<f64>,
    uniforms: Box<dyn UniformSource + Send>,
}

impl DrawSource {
    /// Validates the grading against the box width and starts the generator the seed is for
    /// (PCG for [`Seed::Pcg`], the paper's middle-product generator for [`Seed::Konishi`]),
    /// recorded in [`DrawOrigin::rng`].
    pub fn new(grading: Grading, seed: Seed, width: Mm) -> Result<Self> {
        grading.validate()?;
        grading.check_fits_width(width)?;
        let cumulative = grading.cumulative_number_fractions();
        Ok(DrawSource {
            origin: DrawOrigin {
                grading,
                rng: seed.kind(),
                seed: seed.to_string(),
                width,
            },
            cumulative,
            uniforms: seed.generator(),
        })
    }

    /// The grading, generator, seed and width these draws come from.
    pub fn origin(&self) -> &DrawOrigin {
        &self.origin
    }

    /// The next trial: first u for the size, then u for the drop point.
    pub fn next_draw(&mut self) -> Result<Draw> {
        let size_u = self.next_u()?;
        let drop_u = self.next_u()?;
        Ok(Draw {
            diameter: self.origin.grading.diameter_for(size_u, &self.cumulative),
            drop_x: drop_u * self.origin.width,
        })
    }

    fn next_u(&mut self) -> Result<f64> {
        self.uniforms.next_uniform().map_err(|e| match e {
            Error::DegenerateGenerator { numbers, what, .. } => Error::DegenerateGenerator {
                seed: self.origin.seed.clone(),
                numbers,
                what,
            },
            other => other,
        })
    }

    /// The first `count` draws.
    pub fn next_draws(&mut self, count: usize) -> Result<Vec<Draw>> {
        (0..count).map(|_| self.next_draw()).collect()
    }
}

impl Iterator for DrawSource {
    type Item = Result<Draw>;
    fn next(&mut self) -> Option<Self::Item> {
        Some(self.next_draw())
    }
}

/// A draws file: `{"format": "grainpack-draws/1", "draws": [...], ...}`. Unknown fields are
/// refused at every level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrawsFile {
    /// The format tag, [`DRAWS_FORMAT`].
    pub format: String,
    /// The program and version that wrote the file.
    #[serde(default)]
    pub generator: String,
    /// Where the draws came from; `None` when the file does not say (one written by hand).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<DrawOrigin>,
    /// The trials, in draw order.
    pub draws: Vec<Draw>,
}

impl DrawsFile {
    /// A draws file of `draws` from `origin`, tagged [`DRAWS_FORMAT`] and this program's version.
    pub fn new(origin: DrawOrigin, draws: Vec<Draw>) -> Self {
        DrawsFile {
            format: DRAWS_FORMAT.to_string(),
            generator: crate::generator_string(),
            origin: Some(origin),
            draws,
        }
    }

    /// Checks the format tag, the origin (width, grading) when the file has one, and every draw:
    /// at least one, diameters as a grading's, drop points within the width the file was drawn
    /// for (when it says).
    pub fn validate(&self, path: &std::path::Path) -> Result<()> {
        if self.format != DRAWS_FORMAT {
            return Err(Error::file(
                path,
                "format",
                format!("expected \"{DRAWS_FORMAT}\", got \"{}\"", self.format),
            ));
        }
        if let Some(origin) = &self.origin {
            if let Some(reason) = length_problem(origin.width, false) {
                return Err(Error::file(path, "origin.width", reason));
            }
            origin
                .grading
                .validate()
                .and_then(|_| origin.grading.check_fits_width(origin.width))
                .map_err(|e| match e {
                    Error::InvalidGrading { field, reason, .. } => {
                        Error::file(path, format!("origin.grading.{field}"), reason)
                    }
                    other => other,
                })?;
        }
        if self.draws.is_empty() {
            return Err(Error::file(
                path,
                "draws",
                "the file has no draws; there is nothing to deposit",
            ));
        }
        for (i, d) in self.draws.iter().enumerate() {
            if let Some(reason) = diameter_problem(d.diameter) {
                return Err(Error::file(path, format!("draws[{i}].diameter"), reason));
            }
        }
        match &self.origin {
            Some(origin) => self.check_drop_points(path, origin.width),
            None => self.check_drop_points(path, f64::INFINITY),
        }
    }

    /// The box width the draws of the file at `path` are used at: `requested` (`None`: the
    /// width they were drawn for, else `default`), refused where it differs from the width
    /// they were drawn for.
    pub fn width_for(
        &self,
        path: &std::path::Path,
        requested: Option<Mm>,
        default: Mm,
    ) -> Result<Mm> {
        let drawn_for = self.origin.as_ref().map(|o| o.width);
        match (requested, drawn_for) {
            (Some(w), Some(fw)) if w != fw => Err(Error::invalid(
                crate::Parameter::Width,
                format!(
                    "{} differs from the width {} the draws file {} was drawn for",
                    num(w),
                    num(fw),
                    path.display()
                ),
            )),
            (Some(w), _) => Ok(w),
            (None, Some(fw)) => Ok(fw),
            (None, None) => Ok(default),
        }
    }

    /// Checks that every drop point lies in [0, `width`], the box the draws are used in.
    pub fn check_drop_points(&self, path: &std::path::Path, width: Mm) -> Result<()> {
        for (i, d) in self.draws.iter().enumerate() {
            if !(d.drop_x.is_finite() && d.drop_x >= 0.0 && d.drop_x <= width) {
                return Err(Error::file(
                    path,
                    format!("draws[{i}].drop_x"),
                    format!(
                        "{} is outside the box width [0, {}]",
                        num(d.drop_x),
                        num(width)
                    ),
                ));
            }
        }
        Ok(())
    }
}
