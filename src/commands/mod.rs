//! One file per subcommand: each turns parsed flags into library calls and writes the output.

mod analyze;
mod check;
mod compare;
mod contacts;
mod pack;
mod render;
mod sample;

use std::process::ExitCode;

use grainpack::draws::{Draw, DrawOrigin, DrawSource};
use grainpack::grading::Grading;
use grainpack::io::read_draws;
use grainpack::rng::Seed;
use grainpack::Mm;

use crate::cli::{Command, DrawArgs};

pub fn run(command: Command) -> anyhow::Result<ExitCode> {
    match command {
        Command::Sample(args) => sample::run(args),
        Command::Pack(args) => pack::run(args),
        Command::Check(args) => check::run(args),
        Command::Render(args) => render::run(args),
        Command::Analyze(args) => analyze::run(args),
        Command::Contacts(args) => contacts::run(args),
        Command::Compare(args) => compare::run(args),
    }
}

/// The draws a packing run consumes, and where they came from.
pub struct DrawInput {
    pub draws: Box<dyn Iterator<Item = grainpack::error::Result<Draw>> + Send>,
    pub origin: Option<DrawOrigin>,
    pub draws_file: Option<String>,
}

/// Opens the draws `--grading/--seed/--rng` or `--draws` name, for a box of `width` (the draws
/// file's own width when `width` is `None`). Returns the draws and the width to use.
pub fn open_draws(args: &DrawArgs, width: Option<Mm>) -> grainpack::error::Result<(DrawInput, Mm)> {
    use grainpack::error::Error;
    if let Some(path) = &args.draws {
        let file = read_draws(path)?;
        let file_width = file.origin.as_ref().map(|o| o.width);
        let width = match (width, file_width) {
            (Some(w), Some(fw)) if w != fw => {
                return Err(Error::flag(
                    "--width",
                    format!(
                        "{w} differs from the width {fw} the draws file {} was drawn for",
                        path.display()
                    ),
                ))
            }
            (Some(w), _) => w,
            (None, Some(fw)) => fw,
            (None, None) => 250.0,
        };
        let input = DrawInput {
            draws: Box::new(file.draws.into_iter().map(Ok)),
            origin: file.origin,
            draws_file: Some(path.display().to_string()),
        };
        return Ok((input, width));
    }
    let width = width.unwrap_or(250.0);
    let (grading, seed) = match (&args.grading, &args.seed) {
        (Some(g), Some(s)) => (g, s),
        _ => {
            return Err(Error::flag(
                "--grading",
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

/// A draw source from the flags' text.
pub fn draw_source(
    grading: &str,
    rng: grainpack::rng::RngKind,
    seed: &str,
    width: Mm,
) -> grainpack::error::Result<DrawSource> {
    if !(width.is_finite() && width > 0.0) {
        return Err(grainpack::error::Error::flag(
            "--width",
            format!("must be a positive number of mm, got {width}"),
        ));
    }
    let grading = Grading::from_preset_or_file(grading)?;
    let seed = Seed::parse(rng, seed)?;
    DrawSource::new(grading, rng, seed, width)
}
