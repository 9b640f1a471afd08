//! Summary statistics of an ensemble: mean, sample standard deviation, Student-t 95 % confidence
//! interval of the mean, range, quantiles.

use serde::Serialize;

/// Two-sided 97.5 % quantiles of Student's t for 1–30 degrees of freedom.
const T_975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// t(0.975, dof): the table up to 30 degrees of freedom, then the Cornish–Fisher expansion about
/// the normal quantile (within 2e-4 of the exact value at 30 and closer beyond).
fn t_975(dof: usize) -> f64 {
    match dof {
        0 => f64::NAN,
        1..=30 => T_975[dof - 1],
        _ => {
            let (z, v) = (1.959_964_f64, dof as f64);
            z + (z.powi(3) + z) / (4.0 * v)
                + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * v * v)
        }
    }
}

/// Mean, spread and range of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Sample size.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1); 0 for a single value.
    pub sd: f64,
    /// Half-width of the 95 % confidence interval of the mean (Student t); `None` (null) for a
    /// single value, which has no spread to estimate it from.
    pub ci95: Option<f64>,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl Summary {
    /// `None` for an empty sample.
    pub fn of(values: &[f64]) -> Option<Summary> {
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let (sd, ci95) = if n > 1 {
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            let sd = var.sqrt();
            (sd, Some(t_975(n - 1) * sd / (n as f64).sqrt()))
        } else {
            (0.0, None)
        };
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Some(Summary {
            n,
            mean,
            sd,
            ci95,
            min,
            max,
        })
    }
}

/// The q-quantile (0 ≤ q ≤ 1) of `sorted` by linear interpolation; `NaN` when empty.
pub(crate) fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

/// Sorts a copy of `values` (NaN-free) ascending.
pub(crate) fn sorted(values: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.into_iter().collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The mean of axial directions (θ and θ + 180° are the same direction, as for fabric principal
/// axes): half the angle of the mean of e^{2iθ}. An arithmetic mean of folded angles is wrong
/// near the fold, where 89° and −89° (or 1° and 179°) are 2° apart, not 178°.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AxialMean {
    /// Number of directions.
    pub n: usize,
    /// Mean direction, degrees in [0°, 180°) ([`crate::analysis::fold_normal_deg`]).
    pub mean_deg: f64,
    /// Length of the mean of e^{2iθ}: 1 when all directions agree, 0 when they cancel.
    pub resultant: f64,
}

/// Rayleigh's z = n R² above which a mean direction is shown: the chance that n directions with
/// no common axis line up as well is about e^(−z), so 3 is about 5 %. A packing's fabric axis is
/// one direction, so a handful of packings needs a long resultant (n = 10: R ≥ 0.55; n = 20:
/// R ≥ 0.39); below it the mean is noise and the report says so instead of printing it.
pub const DIRECTION_MIN_RAYLEIGH_Z: f64 = 3.0;

impl AxialMean {
    /// Whether the directions share an axis beyond chance ([`DIRECTION_MIN_RAYLEIGH_Z`]).
    pub fn is_directed(&self) -> bool {
        self.n as f64 * self.resultant * self.resultant >= DIRECTION_MIN_RAYLEIGH_Z
    }

    /// `None` for an empty sample.
    pub fn of(angles_deg: &[f64]) -> Option<AxialMean> {
        if angles_deg.is_empty() {
            return None;
        }
        let n = angles_deg.len() as f64;
        let (s, c) = angles_deg.iter().fold((0.0, 0.0), |(s, c), a| {
            let t = 2.0 * a.to_radians();
            (s + t.sin(), c + t.cos())
        });
        Some(AxialMean {
            n: angles_deg.len(),
            mean_deg: crate::analysis::fold_normal_deg(0.5 * s.atan2(c).to_degrees()),
            resultant: s.hypot(c) / n,
        })
    }
}

/// The 95 % Wilson score interval of a proportion of `k` in `n` (`(0, 1)` for n = 0): unlike the
/// normal approximation it stays inside [0, 1] and is not empty at k = 0 or k = n.
///
/// ## References
/// E. B. Wilson (1927), *Probable inference, the law of succession, and statistical inference*,
/// J. Am. Stat. Assoc. 22, 209.
pub fn wilson_interval(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (k as f64, n as f64);
    let z = 1.959_963_984_540_054;
    let p = k / n;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}
