//! The command line: one file per subcommand, each thin (parse, validate, call the library, print).
//! anyhow lives here and only here.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
enum Command {}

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
    match command {}
}
