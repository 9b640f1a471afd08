//! `grainpack`: thin entry point. Parses the command line, runs the command, and maps failures to
//! a one-line `error: …` and exit status 2 (a failed check exits 1).

mod cli;
mod commands;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
                    let _ = e.print();
                    return ExitCode::SUCCESS;
                }
                ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                    use clap::CommandFactory;
                    let names: Vec<String> = cli::Cli::command()
                        .get_subcommands()
                        .map(|c| c.get_name().to_string())
                        .collect();
                    eprintln!(
                        "error: no command given; choose one of {} (grainpack --help)",
                        names.join(", ")
                    );
                    return ExitCode::from(2);
                }
                _ => {}
            }
            // clap's message spans several lines (the missing flags, tips, usage): fold what comes
            // before the usage into one line, which names the flag.
            let rendered = e.render().to_string();
            let message: Vec<&str> = rendered
                .lines()
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect();
            eprintln!("{}", one_line(&message.join(" ")));
            return ExitCode::from(2);
        }
    };
    match commands::run(cli.command) {
        Ok(code) => code,
        Err(e) => {
            // Our errors are one-level messages that already name their cause; `{:#}` would
            // repeat an I/O error's source.
            eprintln!("error: {}", one_line(&e.to_string()));
            ExitCode::from(2)
        }
    }
}

/// A message on one line whatever it quotes: a newline or other control character in a path or
/// value is shown escaped (`\n`), as Rust's `{:?}` would.
fn one_line(message: &str) -> String {
    message
        .chars()
        .flat_map(|c| {
            if c.is_control() {
                c.escape_default().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect()
}
