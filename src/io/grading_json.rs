//! Grading files (JSON, a [`Grading`]): read where `--grading` names a file instead of a preset.

use crate::parameter::Parameter;
use std::path::Path;

use crate::error::{Error, Result};
use crate::grading::{Grading, PRESETS};
use crate::Mm;

// Reading files is io's: the methods live here, beside the other readers, not in grading.
impl Grading {
    /// A preset name or the path of a grading JSON file, as `--grading` takes it.
    pub fn from_preset_or_file(spec: &str) -> Result<Grading> {
        if let Some(preset) = Grading::find_preset(spec) {
            return Ok(preset);
        }
        let path = Path::new(spec);
        if !path.exists() {
            // The tip clap gives a near-miss `--method`, for the presets' case.
            let tip = PRESETS
                .iter()
                .find(|p| p.eq_ignore_ascii_case(spec))
                .map_or(String::new(), |p| {
                    format!(" (tip: a similar value exists: '{p}')")
                });
            return Err(Error::invalid(
                Parameter::Grading,
                format!(
                    "'{spec}' is neither a preset ({}) nor an existing file{tip}",
                    PRESETS.join(", ")
                ),
            ));
        }
        let grading: Grading = super::read_json(path)?;
        grading.validate().map_err(in_file(path))?;
        Ok(grading)
    }

    /// [`Grading::from_preset_or_file`] checked against a box of `width`
    /// ([`Grading::check_fits_width`]); a file's class too wide is named by the file, not by the
    /// grading's `name`.
    pub fn from_preset_or_file_for_width(spec: &str, width: Mm) -> Result<Grading> {
        let grading = Grading::from_preset_or_file(spec)?;
        let fits = grading.check_fits_width(width);
        match Grading::find_preset(spec) {
            Some(_) => fits,
            None => fits.map_err(in_file(Path::new(spec))),
        }?;
        Ok(grading)
    }
}

/// A grading file's complaint named by the file: `g.json: classes[0].diameter: …`.
fn in_file(path: &Path) -> impl Fn(Error) -> Error + '_ {
    move |e| match e {
        Error::InvalidGrading { field, reason, .. } => Error::file(path, field, reason),
        other => other,
    }
}
