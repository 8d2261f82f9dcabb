//! The command line: one file per subcommand, each thin (parse, validate, call the library, print).
//! anyhow lives here and only here.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod analyze;
mod calibrate;
mod inspect;
mod mesh;
mod modes;
mod road;
mod wind;

#[derive(Debug, Parser)]
#[command(
    name = "wvbi",
    version,
    about = "Wind-vehicle-bridge interaction: simulate, analyze, aggregate, report"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Modal analysis: frequencies, kinds and effective masses of a bridge file.
    Modes(modes::Args),
    /// The expanded finite-element model of a bridge file as JSON.
    Mesh(mesh::Args),
    /// Modal updating: tune declared bridge parameters to target frequencies.
    Calibrate(calibrate::Args),
    /// Channels, metadata and attachments of an MCAP log.
    Inspect(inspect::Args),
    /// Comfort, spectra, peak and safety tables from MCAP logs.
    Analyze(analyze::Args),
    /// Generate a turbulent wind field (Veers) into an MCAP log.
    Wind(wind::Args),
    /// Generate ISO 8608 road profiles for two wheel tracks.
    Road(road::Args),
}

/// Runs the CLI and maps errors to a one-paragraph message and a non-zero exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}

/// Dispatches one subcommand.
fn run(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Modes(args) => modes::run(args),
        Command::Mesh(args) => mesh::run(args),
        Command::Calibrate(args) => calibrate::run(args),
        Command::Inspect(args) => inspect::run(args),
        Command::Analyze(args) => analyze::run(args),
        Command::Wind(args) => wind::run(args),
        Command::Road(args) => road::run(args),
    }
}
