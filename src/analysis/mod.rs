//! Analysis of packings: what the paper measures (its Figs. 15–19) and what a granular-mechanics
//! user expects next to it.
//!
//! [`analyze`] gathers everything `grainpack analyze` prints: the void ratio in a window
//! (§5, Fig. 16), the contacts and coordination number, the contact-plane angle histogram and
//! Satake's fabric tensor (§5, Figs. 17–19), and the grading of the result by mass (§5, Fig. 15).

mod contacts;
mod fabric;
mod gradation;
mod void_ratio;

pub use contacts::{
    boundary_contacts, default_contact_tolerance, detect_contacts, max_contact_tolerance,
    DEFAULT_CONTACT_TOLERANCE, MAX_CONTACTS_PER_DISK,
};
pub use fabric::{
    bin_center_deg, contact_plane_angle_deg, fold_axial_deg, fold_normal_deg, particle_normals,
    AngleBin, AngleHistogram, Fabric, BIN_COUNT, BIN_WIDTH_DEG, ISOTROPY_TOLERANCE,
};
pub use gradation::{grading_comparison, GradingComparison, GradingPoint, DIAMETER_RESOLUTION};
pub use void_ratio::{disk_rectangle_area, void_ratio, VoidRatio, Window};

use crate::parameter::Parameter;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::packing::{Contact, ContactTarget, Packing};
use crate::Mm;

/// Where the contacts of an analysis came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactSource {
    /// The packing file's own `contacts` (e.g. parry/rapier detection by the strategy).
    File,
    /// [`detect_contacts`] with the analysis's tolerance.
    Geometric,
}

/// Everything `grainpack analyze` reports; its JSON keys are a contract (docs/manual.md).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Analysis {
    /// Number of disks in the packing (all of them, not only those in the window).
    pub particles: usize,
    /// e = (window area − solid area in the window) / solid area in the window.
    pub void_ratio: f64,
    /// n = e / (1 + e).
    pub porosity: f64,
    /// The window of the void ratio, `[x0, y0, x1, y1]` mm.
    pub window: Window,
    /// The gap below which surfaces touch, mm: the analysis's tolerance for geometric detection,
    /// the file's recorded `contact_tolerance` for the file's contacts (null when not recorded).
    pub contact_tolerance_mm: Option<Mm>,
    /// Particle–particle contacts (each pair once).
    pub contacts: usize,
    /// Contacts with the floor and the two walls.
    pub wall_contacts: usize,
    /// 2 × particle–particle contacts / particles (wall contacts not counted).
    pub coordination_number: f64,
    /// Particle–particle contact-plane angles, 12 bins of 15° centred on −75°, …, 90°.
    pub contact_angle_histogram: AngleHistogram,
    /// Satake's fabric tensor of the particle–particle contact normals.
    pub fabric: Fabric,
    /// Percent finer by mass of the result against the target.
    pub grading: GradingComparison,
    /// Where the contacts came from (not serialised: the JSON keys are fixed; the summary says).
    #[serde(skip)]
    pub contact_source: ContactSource,
    /// The deepest particle–particle overlap among the contacts, mm, with its pair (not
    /// serialised; `analyze` warns on it: overlaps count twice in the void ratio).
    #[serde(skip)]
    pub deepest_overlap: Option<(Mm, usize, usize)>,
}

/// Analyses `packing`: void ratio in `window`, contacts from the file when it has them (else
/// detected geometrically with `tolerance`, mm), fabric and grading.
///
/// Fails, naming the parameter, on a negative or non-finite tolerance, a window that is empty or
/// not inside the box, a window without solid, or a packing without particles.
///
/// ```
/// use grainpack::prelude::*;
///
/// let draws = DrawSource::new(Grading::preset("A").unwrap(), Seed::Pcg(1), 250.0)?;
/// let mut rolling = StrategyKind::Rolling.build_default()?;
/// let packing = deposit(&mut rolling, &BoxSpec::default(), draws, &StopRule::default())?;
/// let tolerance = grainpack::analysis::default_contact_tolerance(&packing);
/// let analysis = analyze(&packing, &Window::of_box(&packing.box_spec), tolerance)?;
/// assert!(analysis.void_ratio > 0.2 && analysis.void_ratio < 0.6);
/// assert!(analysis.coordination_number > 2.0);
/// # Ok::<(), grainpack::Error>(())
/// ```
pub fn analyze(packing: &Packing, window: &Window, tolerance: Mm) -> Result<Analysis> {
    check_tolerance(tolerance)?;
    match &packing.contacts {
        Some(contacts) => analyze_with_contacts(
            packing,
            window,
            contacts,
            packing.contact_tolerance,
            ContactSource::File,
        ),
        None => analyze_detected(packing, window, tolerance),
    }
}

/// [`analyze`], with the contacts always detected geometrically with `tolerance` (mm), even when
/// the file has its own: the way to compare strategies under one contact definition.
pub fn analyze_detected(packing: &Packing, window: &Window, tolerance: Mm) -> Result<Analysis> {
    check_tolerance(tolerance)?;
    let contacts = detect_contacts(packing, tolerance)
        .map_err(|e| e.for_parameter(Parameter::ContactTolerance))?;
    analyze_with_contacts(
        packing,
        window,
        &contacts,
        Some(tolerance),
        ContactSource::Geometric,
    )
}

fn check_tolerance(tolerance: Mm) -> Result<()> {
    Error::check_non_negative_mm(Parameter::ContactTolerance, tolerance)
}

fn analyze_with_contacts(
    packing: &Packing,
    window: &Window,
    contacts: &[Contact],
    tolerance: Option<Mm>,
    source: ContactSource,
) -> Result<Analysis> {
    let n = packing.particles.len();
    if n == 0 {
        return Err(Error::invalid(
            Parameter::Packing,
            "the packing has no particles; there is nothing to analyse",
        ));
    }
    let voids = void_ratio(packing, window)?;
    let particle_contacts = contacts
        .iter()
        .filter(|c| matches!(c.b, ContactTarget::Particle(_)))
        .count();
    Ok(Analysis {
        particles: n,
        void_ratio: voids.void_ratio,
        porosity: voids.porosity,
        window: *window,
        contact_tolerance_mm: tolerance,
        contacts: particle_contacts,
        wall_contacts: contacts.len() - particle_contacts,
        coordination_number: 2.0 * particle_contacts as f64 / n as f64,
        contact_angle_histogram: AngleHistogram::from_angles(
            particle_normals(contacts).map(contact_plane_angle_deg),
        ),
        fabric: Fabric::from_normals(particle_normals(contacts)),
        grading: grading_comparison(packing, None),
        contact_source: source,
        deepest_overlap: contacts
            .iter()
            .filter_map(|c| match c.b {
                ContactTarget::Particle(b) if c.gap < 0.0 => Some((-c.gap, c.a, b)),
                _ => None,
            })
            .max_by(|x, y| x.0.total_cmp(&y.0)),
    })
}
