//! What a command may print on a terminal: a packing of a few thousand disks is pages of text
//! nobody reads there (13 MB of JSON at 10⁵ disks), and the run that made it is not lost by
//! naming a file instead, since the check comes before the write.

use crate::error::{Error, Result};

/// The most disks a packing written to standard output may hold when that is a terminal
/// (about 300 kB of JSON); a larger one goes to a file (`-o FILE`) or a pipe.
pub const MAX_TERMINAL_DISKS: usize = 2000;

/// Refuses a packing of `disks` disks bound for standard output when `to_terminal`, naming `-o`.
pub fn check_terminal_output(disks: usize, to_terminal: bool) -> Result<()> {
    if to_terminal && disks > MAX_TERMINAL_DISKS {
        return Err(Error::command_line(
            "--output",
            format!(
                "the packing has {disks} disks, more than the {MAX_TERMINAL_DISKS} printed on a \
                 terminal; name a file with -o FILE, or pipe the output"
            ),
        ));
    }
    Ok(())
}
