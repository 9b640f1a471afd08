//! `grainpack contacts`: detect contacts in any packing file and write it back with them.

use std::process::ExitCode;

use grainpack::analysis::detect_contacts;
use grainpack::error::Error;
use grainpack::io::{packing_to_json, read_packing, write_output, Output};

use crate::cli::ContactsArgs;

pub fn run(args: ContactsArgs) -> anyhow::Result<ExitCode> {
    Error::check_non_negative_mm("--tolerance", args.tolerance)?;
    let mut packing = read_packing(&args.file)?;
    packing.contacts = Some(detect_contacts(&packing, args.tolerance));
    packing.contact_tolerance = Some(args.tolerance);
    write_output(
        &Output::from_option(args.output),
        packing_to_json(&packing).as_bytes(),
    )?;
    Ok(ExitCode::SUCCESS)
}
