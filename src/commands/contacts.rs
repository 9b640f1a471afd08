//! `grainpack contacts`: detect contacts in any packing file and write it back with them, or
//! export them (CSV, VTK) or the disks (LAMMPS).

use grainpack::Parameter;
use std::process::ExitCode;

use grainpack::analysis::{default_contact_tolerance, detect_contacts};
use grainpack::error::Error;
use grainpack::io::command_line::{Content, Output};
use grainpack::io::{
    contacts_to_csv, packing_to_lammps, packing_to_vtk, read_packing, write_packing_json,
};

use crate::cli::{ContactsArgs, ContactsFormat};

pub fn run(args: ContactsArgs) -> anyhow::Result<ExitCode> {
    if let Some(t) = args.tolerance {
        Error::check_non_negative_mm(Parameter::Tolerance, t)?;
    }
    let output = Output::from_option(args.output);
    super::check_outputs(&[("--output", &output)], &[&args.file])?;
    let mut packing = read_packing(&args.file)?;
    let tolerance = args
        .tolerance
        .unwrap_or_else(|| default_contact_tolerance(&packing));
    let contacts = detect_contacts(&packing, tolerance)?;
    let text = match args.format {
        ContactsFormat::Json => {
            packing.contacts = Some(contacts);
            packing.contact_tolerance = Some(tolerance);
            let write = |w: &mut dyn std::io::Write| write_packing_json(&packing, w);
            super::write_contents(&[("--output", &output, Content::Streamed(&write))])?;
            return Ok(ExitCode::SUCCESS);
        }
        ContactsFormat::Csv => contacts_to_csv(&packing, &contacts),
        ContactsFormat::Vtk => packing_to_vtk(&packing, &contacts),
        ContactsFormat::Lammps => packing_to_lammps(&packing),
    };
    super::write_contents(&[("--output", &output, Content::Bytes(text.as_bytes()))])?;
    Ok(ExitCode::SUCCESS)
}
