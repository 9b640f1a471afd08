//! `grainpack contacts`: detect contacts in any packing file and write it back with them.

use std::process::ExitCode;

use grainpack::analysis::{default_contact_tolerance, detect_contacts};
use grainpack::error::Error;
use grainpack::io::{read_packing, write_packing_json, Content, Output};

use crate::cli::ContactsArgs;

pub fn run(args: ContactsArgs) -> anyhow::Result<ExitCode> {
    if let Some(t) = args.tolerance {
        Error::check_non_negative_mm("--tolerance", t)?;
    }
    let output = Output::from_option(args.output);
    super::check_outputs(&[("--output", &output)], &[&args.file])?;
    let mut packing = read_packing(&args.file)?;
    let tolerance = args
        .tolerance
        .unwrap_or_else(|| default_contact_tolerance(&packing));
    packing.contacts = Some(detect_contacts(&packing, tolerance)?);
    packing.contact_tolerance = Some(tolerance);
    let write = |w: &mut dyn std::io::Write| write_packing_json(&packing, w);
    super::write_contents(&[("--output", &output, Content::Streamed(&write))])?;
    Ok(ExitCode::SUCCESS)
}
