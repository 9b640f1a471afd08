//! Grading curves: size classes by mass, turned into number fractions for the Monte Carlo draw.
//!
//! Konishi (1971) §2.1 gives the grading as the usual cumulative curve **by weight** and converts
//! it to a curve **by number**: for disks of equal length a particle's mass is proportional to
//! d², so a class of mass fraction w holds a number fraction proportional to w / d². A uniform
//! number u then picks the first class, in ascending diameter, whose cumulative number fraction
//! exceeds u (inverse-CDF sampling).
//!
//! The paper's gradings A, B and C exist only in its Fig. 2, which the surviving text lacks: the
//! presets here are **reconstructions** (see `docs/paper.md`), and every place that shows them
//! says so through [`Grading::label`].

use serde::{Deserialize, Serialize};

use crate::error::{num, Error, Result, MAX_MM};
use crate::parameter::{Parameter, Reason};
use crate::Mm;

/// Percent sums may differ from 100 by this much (rounding in hand-made files).
pub const PERCENT_SUM_TOLERANCE: f64 = 0.01;

/// The smallest diameter a grading or draws file may give, mm: below it d² (the mass of a disk
/// of unit length) heads for underflow and the class silently vanishes from the draw.
pub const MIN_DIAMETER: Mm = 0.001;

/// Why `d` is not a diameter in [[`MIN_DIAMETER`], [`MAX_MM`]] mm, or `None` when it is.
pub fn diameter_problem(d: Mm) -> Option<String> {
    if (MIN_DIAMETER..=MAX_MM).contains(&d) {
        None
    } else {
        Some(format!(
            "must be a number of mm from {} to {}, got {}",
            num(MIN_DIAMETER),
            num(MAX_MM),
            num(d)
        ))
    }
}

/// One size class: every particle of the class has this diameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizeClass {
    /// Diameter, mm.
    pub diameter: Mm,
    /// Share of the total mass, percent.
    pub percent: f64,
}

/// A grading: size classes in strictly ascending diameter with mass percents summing to 100.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grading {
    /// Short name: the preset letter or the file's own name.
    pub name: String,
    /// Where it comes from, shown next to it in reports (e.g. "reconstruction of Konishi (1971)
    /// Fig. 2").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The size classes, in strictly ascending diameter.
    pub classes: Vec<SizeClass>,
}

/// The preset names, in the paper's order.
pub const PRESETS: [&str; 3] = ["A", "B", "C"];

const PRESET_DESCRIPTION: &str = "reconstruction of Konishi (1971) Fig. 2";

impl Grading {
    /// A preset: `A` = 20/25/25/30, `B` = 30/25/25/20, `C` = 65/20/10/5 mass percent at
    /// 20/30/40/50 mm, reconstructions of the paper's Fig. 2 chosen so the expected counts land
    /// near its reported ranges.
    ///
    /// A name that is not a preset is an [`Error::InvalidGrading`] listing the presets.
    pub fn preset(name: &str) -> Result<Grading> {
        Grading::find_preset(name).ok_or_else(|| Error::InvalidGrading {
            source_name: name.to_string(),
            field: String::new(),
            reason: format!("not a preset; the presets are {}", PRESETS.join(", ")).into(),
        })
    }

    /// Whether `name` is a preset's ([`PRESETS`]).
    pub fn is_preset(name: &str) -> bool {
        PRESETS.contains(&name)
    }

    /// [`Grading::preset`], `None` for another name.
    pub(crate) fn find_preset(name: &str) -> Option<Grading> {
        let percents = match name {
            "A" => [20.0, 25.0, 25.0, 30.0],
            "B" => [30.0, 25.0, 25.0, 20.0],
            "C" => [65.0, 20.0, 10.0, 5.0],
            _ => return None,
        };
        let classes = [20.0, 30.0, 40.0, 50.0]
            .into_iter()
            .zip(percents)
            .map(|(diameter, percent)| SizeClass { diameter, percent })
            .collect();
        Some(Grading {
            name: name.to_string(),
            description: Some(PRESET_DESCRIPTION.to_string()),
            classes,
        })
    }

    /// The name with its provenance, for reports and pictures: `A (reconstruction of Konishi
    /// (1971) Fig. 2)`.
    pub fn label(&self) -> String {
        match &self.description {
            Some(d) => format!("{} ({d})", self.name),
            None => self.name.clone(),
        }
    }

    /// Checks the classes: at least one, diameters in [[`MIN_DIAMETER`], [`MAX_MM`]] and strictly
    /// increasing,
    /// percents finite and non-negative summing to 100 ± [`PERCENT_SUM_TOLERANCE`].
    pub fn validate(&self) -> Result<()> {
        let bad = |field: String, reason: String| Error::InvalidGrading {
            source_name: self.name.clone(),
            field,
            reason: reason.into(),
        };
        if self.classes.is_empty() {
            return Err(bad(
                "classes".into(),
                "needs at least one size class".into(),
            ));
        }
        let mut previous: Option<Mm> = None;
        for (i, class) in self.classes.iter().enumerate() {
            if let Some(reason) = diameter_problem(class.diameter) {
                return Err(bad(format!("classes[{i}].diameter"), reason));
            }
            if let Some(p) = previous {
                if class.diameter <= p {
                    return Err(bad(
                        format!("classes[{i}].diameter"),
                        format!(
                            "diameters must increase strictly, got {} after {}",
                            num(class.diameter),
                            num(p)
                        ),
                    ));
                }
            }
            previous = Some(class.diameter);
            if !(class.percent.is_finite() && class.percent >= 0.0) {
                return Err(bad(
                    format!("classes[{i}].percent"),
                    format!("must be a non-negative percent, got {}", num(class.percent)),
                ));
            }
        }
        let sum: f64 = self.classes.iter().map(|c| c.percent).sum();
        // The bound is included: 60.005 + 40.005 is 100.01 to the user, 100.01000000000001 in
        // binary, so the comparison allows rounding of the sum (a relative 1e-9 of the bound).
        if (sum - 100.0).abs() > PERCENT_SUM_TOLERANCE * (1.0 + 1e-9) {
            return Err(bad(
                "classes[].percent".into(),
                format!("percents must sum to 100, got {}", num(sum)),
            ));
        }
        Ok(())
    }

    /// Checks that every class fits a box of width `width` (a disk as wide as the box cannot be
    /// deposited).
    pub fn check_fits_width(&self, width: Mm) -> Result<()> {
        match self.classes.iter().position(|c| c.diameter >= width) {
            Some(i) => Err(Error::InvalidGrading {
                source_name: self.name.clone(),
                field: format!("classes[{i}].diameter"),
                reason: Reason::from(format!(
                    "{} mm is not narrower than the box (",
                    num(self.classes[i].diameter)
                ))
                .cite(Parameter::Width)
                .then(format!(" {})", num(width))),
            }),
            None => Ok(()),
        }
    }

    /// Number fractions of the classes (proportional to mass percent / d²), summing to 1.
    pub fn number_fractions(&self) -> Vec<f64> {
        let weights: Vec<f64> = self
            .classes
            .iter()
            .map(|c| c.percent / (c.diameter * c.diameter))
            .collect();
        let total: f64 = weights.iter().sum();
        weights.into_iter().map(|w| w / total).collect()
    }

    /// Cumulative number fractions, ascending diameter; the last class with any share is 1
    /// exactly so that every u in [0, 1) maps to a class.
    pub fn cumulative_number_fractions(&self) -> Vec<f64> {
        let fractions = self.number_fractions();
        let mut cumulative = Vec::with_capacity(fractions.len());
        let mut sum = 0.0;
        for f in &fractions {
            sum += f;
            cumulative.push(sum);
        }
        if let Some(last) = fractions.iter().rposition(|&f| f > 0.0) {
            for c in &mut cumulative[last..] {
                *c = 1.0;
            }
        }
        cumulative
    }

    /// The paper's inverse-CDF draw: the diameter of the first class whose cumulative number
    /// fraction exceeds `u` (u in [0, 1)).
    pub fn diameter_for(&self, u: f64, cumulative: &[f64]) -> Mm {
        let i = cumulative
            .iter()
            .position(|&c| c > u)
            .unwrap_or(cumulative.len() - 1);
        self.classes[i].diameter
    }

    /// Percent finer by mass at each class diameter (the target curve of the paper's Fig. 15).
    pub fn percent_finer(&self) -> Vec<(Mm, f64)> {
        let mut sum = 0.0;
        self.classes
            .iter()
            .map(|c| {
                sum += c.percent;
                (c.diameter, sum)
            })
            .collect()
    }
}
