//! Void ratio and porosity in a rectangular window, from exact circle–rectangle intersection areas.
//!
//! ## References
//! Konishi (1971) §5, Fig. 16: the void ratio e = V_v / V_s of each packing, which scatters widely
//! between packings of one grading because the boundary effect is large. The paper does not say
//! how it treats disks that stick out above H; the project's decision (`docs/paper.md`) is the
//! window [0, B] × [0, H] with disks clipped at H. Interior windows, away from the walls and the
//! ragged top, measure how large the boundary effect is.

use crate::parameter::Parameter;
use std::str::FromStr;

use serde::{Serialize, Serializer};

use crate::error::{num, Error, Result};
use crate::geometry::Disk;
use crate::packing::{BoxSpec, Packing};
use crate::Mm;

/// An axis-aligned measuring window [x0, x1] × [y0, y1], mm, in the box's coordinates.
/// Serialised as `[x0, y0, x1, y1]`, the order `--window` takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Left edge, mm.
    pub x0: Mm,
    /// Bottom edge, mm.
    pub y0: Mm,
    /// Right edge, mm.
    pub x1: Mm,
    /// Top edge, mm.
    pub y1: Mm,
}

impl Window {
    /// The default window: the whole box up to the prescribed height, [0, B] × [0, H].
    pub fn of_box(box_spec: &BoxSpec) -> Self {
        Window {
            x0: 0.0,
            y0: 0.0,
            x1: box_spec.width,
            y1: box_spec.height,
        }
    }

    /// Area, mm².
    pub fn area(&self) -> f64 {
        (self.x1 - self.x0) * (self.y1 - self.y0)
    }

    /// Checks the window is finite, not empty and inside [0, B] × [0, H], naming `--window`.
    /// Beyond the walls there is no medium, and above H the ragged top would count as void.
    pub fn validate_in(&self, box_spec: &BoxSpec) -> Result<()> {
        let bad = |reason: String| Err(Error::invalid(Parameter::Window, reason));
        let [x0, y0, x1, y1] = self.to_array();
        if ![x0, y0, x1, y1].iter().all(|v| v.is_finite()) {
            return bad(format!("must be four finite numbers of mm, got {self}"));
        }
        if x1 <= x0 || y1 <= y0 {
            return bad(format!("{self} is empty: it needs X0 < X1 and Y0 < Y1"));
        }
        let (b, h) = (box_spec.width, box_spec.height);
        if x0 < 0.0 || y0 < 0.0 || x1 > b || y1 > h {
            return bad(format!(
                "{self} is not inside the box [0, 0, {}, {}] (walls, floor and H)",
                num(b),
                num(h)
            ));
        }
        Ok(())
    }

    /// `[x0, y0, x1, y1]`.
    pub fn to_array(&self) -> [Mm; 4] {
        [self.x0, self.y0, self.x1, self.y1]
    }
}

impl std::fmt::Display for Window {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "[{}, {}, {}, {}]",
            num(self.x0),
            num(self.y0),
            num(self.x1),
            num(self.y1)
        )
    }
}

impl Serialize for Window {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.to_array().serialize(s)
    }
}

/// Parses `X0,Y0,X1,Y1` (mm), as `--window` takes it; the box check needs the packing and is
/// [`Window::validate_in`].
impl FromStr for Window {
    type Err = String;

    fn from_str(text: &str) -> std::result::Result<Self, String> {
        let values = text
            .split(',')
            .map(|part| part.trim().parse::<f64>())
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|e| format!("expected X0,Y0,X1,Y1 in mm, got '{text}' ({e})"))?;
        match values[..] {
            [x0, y0, x1, y1] => Ok(Window { x0, y0, x1, y1 }),
            _ => Err(format!(
                "expected four numbers X0,Y0,X1,Y1 in mm, got {} in '{text}'",
                values.len()
            )),
        }
    }
}

/// Void ratio and porosity of a packing in a window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct VoidRatio {
    /// e = (window area − solid area) / solid area.
    pub void_ratio: f64,
    /// n = (window area − solid area) / window area = e / (1 + e).
    pub porosity: f64,
    /// Area of the window, mm².
    pub window_area: f64,
    /// Area of the disks inside the window, mm².
    pub solid_area: f64,
}

/// The void ratio and porosity of `packing` in `window` (which must lie inside the box, see
/// [`Window::validate_in`]). Fails, naming `--window`, when no disk reaches into the window.
///
/// ```
/// use grainpack::analysis::void_ratio;
/// use grainpack::prelude::*;
///
/// let packing = grainpack::packing::Packing {
///     particles: vec![Particle { x: 50.0, y: 50.0, r: 50.0, drop_x: 50.0, draw: 0 }],
///     ..Packing::new("hand", BoxSpec { width: 100.0, height: 100.0, overfill: 0.0 })
/// };
/// let e = void_ratio(&packing, &Window { x0: 0.0, y0: 0.0, x1: 100.0, y1: 100.0 })?;
/// let solid = std::f64::consts::PI * 2500.0;
/// assert!((e.void_ratio - (1e4 - solid) / solid).abs() < 1e-9);
/// # Ok::<(), grainpack::Error>(())
/// ```
pub fn void_ratio(packing: &Packing, window: &Window) -> Result<VoidRatio> {
    window.validate_in(&packing.box_spec)?;
    let solid_area: f64 = packing
        .particles
        .iter()
        .map(|p| disk_rectangle_area(&p.disk(), window))
        .sum();
    if solid_area <= 0.0 {
        return Err(Error::invalid(
            Parameter::Window,
            format!("{window} holds no solid, so the void ratio is undefined"),
        ));
    }
    let window_area = window.area();
    let void_area = window_area - solid_area;
    Ok(VoidRatio {
        void_ratio: void_area / solid_area,
        porosity: void_area / window_area,
        window_area,
        solid_area,
    })
}

/// The exact area of the intersection of a disk and a rectangle, mm².
///
/// The area is ∫ (top(x) − bottom(x)) dx over the x-range both share, where top is the lower of
/// the window's top and the upper semicircle and bottom the higher of the window's bottom and the
/// lower semicircle. Which of the two is active changes only where the circle crosses the
/// window's top or bottom line, so between those crossings the integrand has one closed form
/// (a constant or √(r² − x²), whose antiderivative is known), read off at the interval's midpoint.
pub fn disk_rectangle_area(disk: &Disk, window: &Window) -> f64 {
    let r = disk.r;
    // Work relative to the centre.
    let (x0, x1) = ((window.x0 - disk.x).max(-r), (window.x1 - disk.x).min(r));
    let (y0, y1) = (window.y0 - disk.y, window.y1 - disk.y);
    if x1 <= x0 || y1 <= y0 || y0 >= r || y1 <= -r {
        return 0.0;
    }
    let mut breaks = vec![x0, x1];
    for y in [y0, y1] {
        if y.abs() < r {
            let half = (r * r - y * y).sqrt();
            breaks.extend([-half, half].into_iter().filter(|&x| x > x0 && x < x1));
        }
    }
    breaks.sort_by(f64::total_cmp);
    let half_chord = |x: f64| (r * r - x * x).max(0.0).sqrt();
    // ∫ √(r² − x²) dx, for |x| ≤ r.
    let semicircle_integral = |x: f64| {
        let x = x.clamp(-r, r);
        0.5 * (x * half_chord(x) + r * r * (x / r).asin())
    };
    breaks
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            if b <= a {
                return 0.0;
            }
            let h = half_chord(0.5 * (a + b));
            if y1.min(h) <= y0.max(-h) {
                return 0.0;
            }
            let arc = semicircle_integral(b) - semicircle_integral(a);
            let top = if y1 < h { y1 * (b - a) } else { arc };
            let bottom = if y0 > -h { y0 * (b - a) } else { -arc };
            top - bottom
        })
        .sum()
}
