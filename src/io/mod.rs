//! Reading and writing files: bounded typed readers with field-naming errors, outputs that never
//! destroy an input or a device, one file per format.
//!
//! Every single-file writer goes through [`write_outputs`](command_line::write_outputs) (a regular file, or the file a symlink
//! names, is replaced atomically: temporary file + rename; a device or FIFO is written in place;
//! a command's outputs all or none), multi-file reports
//! through [`write_folder`] (a staging folder swapped in with one rename). Every reader is capped
//! in size ([`MAX_DATA_FILE_BYTES`], [`MAX_SMALL_FILE_BYTES`]).

mod chunk;
mod contacts_csv;
mod draws_json;
mod flags;
mod folder;
mod forces_csv;
mod forces_json;
mod forces_vtk;
mod grading_json;
mod input;
mod output;
mod packing_csv;
mod packing_json;
mod packing_scan;
mod packing_vtk;
mod terminal;

pub(crate) use crate::float_text::push_f64;
pub(crate) use crate::scratch::ScratchFolder;
pub use contacts_csv::{contacts_to_csv, CONTACTS_CSV_HEADER};
pub use draws_json::{draws_to_json, read_draws, write_draws_json};
pub use folder::write_folder;
pub use forces_csv::{forces_to_csv, write_forces_csv, FORCES_CSV_HEADER};
pub use forces_json::{forces_to_json, write_forces_json};
pub use forces_vtk::{forces_to_vtk, write_forces_vtk};
pub use input::{
    parse_json, read_json, read_tagged_json, read_text, MAX_DATA_FILE_BYTES, MAX_SMALL_FILE_BYTES,
    MAX_TAG_OFFSET_BYTES,
};
pub(crate) use input::{read_tagged_json_from, read_tagged_json_with};
pub use packing_csv::{packing_to_csv, write_packing_csv};
pub use packing_json::{packing_to_json, read_packing, read_packing_from, write_packing_json};
// The LAMMPS data file is the one the LAMMPS engine reads its piles from.
pub use crate::lammps::packing_to_lammps;
pub use packing_vtk::packing_to_vtk;

// Where files are written from (the root holds it: draws and packings are made below io).
pub use crate::generator_string;

/// The command line's machinery: all-or-none outputs that never overwrite an input, a device
/// or a file behind a link; standard output and error that report a closed or full stream;
/// the terminal guard; the clean-up of temporary files on a signal. Public for the `grainpack`
/// binary and its tests, not part of the library's API: a library user writes files with the
/// formats' own functions (`write_packing_json`, `forces_to_csv`, …) and needs none of it.
pub mod command_line {
    pub use super::flags::{as_flag, flag, flag_message};
    pub use super::folder::check_report_folder;
    pub use super::output::{
        check_not_inputs, check_outputs, clean_up_pending, folder_of, write_atomically,
        write_output, write_output_content, write_outputs, write_stderr, write_stdout,
        write_stdout_content, Content, Output, MAX_NAME_BYTES,
    };
    pub use super::terminal::{check_terminal_output, MAX_TERMINAL_DISKS};
    pub use crate::float_text::push_f64;
}
