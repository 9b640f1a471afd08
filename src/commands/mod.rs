//! One file per subcommand: each turns parsed flags into library calls and writes the output.

mod analyze;
mod check;
mod compare;
mod contacts;
mod forces;
mod pack;
mod process;
pub(crate) use process::stop_children;
mod progress_bar;
mod render;
mod sample;

use grainpack::Parameter;
use std::path::Path;
use std::process::ExitCode;

use grainpack::draws::{Draw, DrawOrigin, DrawSource};
use grainpack::error::{Error, Result};
use grainpack::grading::Grading;
use grainpack::io::command_line::{flag_message, Content, Output};
use grainpack::io::read_draws;
use grainpack::rng::Seed;
use grainpack::Mm;

use crate::cli::{Command, DrawArgs};

pub fn run(command: Command) -> anyhow::Result<ExitCode> {
    let result = match command {
        Command::Sample(args) => sample::run(args),
        Command::Pack(args) => pack::run(args),
        Command::Check(args) => check::run(args),
        Command::Render(args) => render::run(args),
        Command::Analyze(args) => analyze::run(args),
        Command::Contacts(args) => contacts::run(args),
        Command::Forces(args) => forces::run(args),
        Command::Compare(args) => compare::run(args),
    };
    // The library names a parameter; the command line names the flag that sets it.
    result.map_err(|e| match e.downcast::<Error>() {
        Ok(e) => anyhow::anyhow!(flag_message(&e)),
        Err(e) => e,
    })
}

/// The draws a packing run consumes, and where they came from.
pub struct DrawInput {
    pub draws: Box<dyn Iterator<Item = grainpack::error::Result<Draw>> + Send>,
    pub origin: Option<DrawOrigin>,
    pub draws_file: Option<String>,
}

/// Opens the draws `--grading/--seed/--rng` or `--draws` name, for a box of `width` (the draws
/// file's own width when `width` is `None`). Returns the draws and the width to use.
pub fn open_draws(args: &DrawArgs, width: Option<Mm>) -> Result<(DrawInput, Mm)> {
    if let Some(w) = width {
        Error::check_length(Parameter::Width, w, false)?;
    }
    if let Some(path) = &args.draws {
        let file = read_draws(path)?;
        let width = file.width_for(path, width, 250.0)?;
        // A file without its origin says nothing of the width its drop points span: they must
        // fit the box they are used in.
        file.check_drop_points(path, width)?;
        let input = DrawInput {
            draws: Box::new(file.draws.into_iter().map(Ok)),
            origin: file.origin,
            draws_file: Some(path.display().to_string()),
        };
        return Ok((input, width));
    }
    let width = width.unwrap_or(250.0);
    // Name the flag that is missing, not the one given.
    let (grading, seed) = match (&args.grading, &args.seed) {
        (Some(g), Some(s)) => (g, s),
        (Some(_), None) => {
            return Err(Error::invalid(
                Parameter::Seed,
                "--grading needs a seed (N for --rng pcg, X0,X1 for --rng konishi)",
            ))
        }
        _ => {
            return Err(Error::invalid(
                Parameter::Grading,
                "give --grading and --seed, or --draws",
            ))
        }
    };
    let source = draw_source(grading, args.rng, seed, width)?;
    let origin = Some(source.origin().clone());
    Ok((
        DrawInput {
            draws: Box::new(source),
            origin,
            draws_file: None,
        },
        width,
    ))
}

/// Reads a packing that `check` or `analyze` can judge: one with particles (an empty box has
/// neither a void ratio nor a verdict).
pub fn read_nonempty_packing(path: &Path) -> Result<grainpack::packing::Packing> {
    let packing = grainpack::io::read_packing(path)?;
    if packing.particles.is_empty() {
        return Err(Error::file(
            path,
            "particles",
            "the packing has no particles; there is nothing to check or analyse",
        ));
    }
    Ok(packing)
}

/// The grading file `--grading` names, if it names a file rather than a preset: an input that
/// no output may overwrite.
pub fn grading_file(grading: Option<&str>) -> Option<&Path> {
    grading.filter(|g| !Grading::is_preset(g)).map(Path::new)
}

/// A draw source from the flags' text.
pub fn draw_source(
    grading: &str,
    rng: grainpack::rng::RngKind,
    seed: &str,
    width: Mm,
) -> Result<DrawSource> {
    Error::check_length(Parameter::Width, width, false)?;
    let grading = Grading::from_preset_or_file_for_width(grading, width)?;
    let seed = Seed::parse(rng, seed)?;
    DrawSource::new(grading, seed, width)
}

/// One output of a command: the flag that names it and where it goes.
pub type OutputFlag<'a> = (&'static str, &'a Output);

/// Checks the outputs before any work is done (see [`grainpack::io::command_line::check_outputs`]).
pub fn check_outputs(outputs: &[OutputFlag], inputs: &[&Path]) -> Result<()> {
    grainpack::io::command_line::check_outputs(outputs, inputs)
}

/// Writes every output, all or none of the files (see [`write_contents`]).
pub fn write_outputs(outputs: &[(&'static str, &Output, &[u8])]) -> Result<()> {
    let contents: Vec<(&'static str, &Output, Content)> = outputs
        .iter()
        .map(|(flag, output, bytes)| (*flag, *output, Content::Bytes(bytes)))
        .collect();
    write_contents(&contents)
}

/// Writes every output, all or none of the files (see [`grainpack::io::command_line::write_outputs`]).
pub fn write_contents(outputs: &[(&'static str, &Output, Content)]) -> Result<()> {
    let outputs: Vec<(&Output, Content)> = outputs.iter().map(|(_, o, c)| (*o, *c)).collect();
    grainpack::io::command_line::write_outputs(&outputs)
}

/// Prints `text` on standard output; a failed write (a closed or full stdout) is an error.
pub fn print(text: &str) -> Result<()> {
    grainpack::io::command_line::write_stdout(text.as_bytes())
}
