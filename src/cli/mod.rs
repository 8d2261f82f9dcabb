//! The command line: one file per subcommand, each thin (parse, validate, call the library, print).
//! anyhow lives here and only here.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// `println!` that returns the write's error instead of panicking (a closed pipe, e.g.
/// `wvbi mesh BRIDGE | head`, is an error [`main`] ends quietly on, not a panic).
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)?
    }};
}

mod aggregate;
mod analyze;
mod calibrate;
mod identify;
mod identify_setups;
mod inspect;
mod mesh;
mod modes;
mod progress;
mod report;
mod road;
mod run;
mod simulate;
mod verify;
mod wind;
mod year;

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
    /// The sweep pipeline: a pipeline file to logs, tables and figures (resumable, shardable).
    /// Exit code 3 when the sweep finished with failed runs.
    Run(run::Args),
    /// The simulate stage alone: plan a pipeline and write its runs' logs.
    Simulate(simulate::Args),
    /// Per-run table parts of a run folder into the sweep tables and the critical wind curve.
    Aggregate(aggregate::Args),
    /// The paper's figures (PNG, SVG, index.html) from a run folder's sweep tables.
    Report(report::Args),
    /// Re-simulate a log's run from its embedded configuration and compare the bytes.
    Verify(verify::Args),
    /// Modal analysis: frequencies, kinds and effective masses of a bridge file.
    Modes(modes::Args),
    /// The expanded finite-element model of a bridge file as JSON.
    Mesh(mesh::Args),
    /// Modal updating: tune declared bridge parameters to target frequencies.
    Calibrate(calibrate::Args),
    /// Channels, metadata and attachments of an MCAP log.
    Inspect(inspect::Args),
    /// Comfort, spectra, peak and safety tables from MCAP logs.
    /// Exit code 3 when some logs failed (their rows in the runs table say why).
    Analyze(analyze::Args),
    /// Operational modal analysis: the modes of logs' deck accelerometers (SSI-COV, automatic
    /// selection, FDD cross-check) into the identified_modes and stabilization tables.
    Identify(identify::Args),
    /// Generate a turbulent wind field (Veers) into an MCAP log.
    Wind(wind::Args),
    /// Generate ISO 8608 road profiles for two wheel tracks.
    Road(road::Args),
    /// The operator's year from a run folder's fragility curves (no simulation): hours a year
    /// per restriction line and expected overturnings a year, with and without the plan.
    Year(year::Args),
    /// A sector Weibull wind climate fitted to a measured anemometer series (CSV).
    ClimateFit(year::FitArgs),
}

/// Runs the CLI and maps errors to a one-paragraph message and a non-zero exit code. A reader
/// that closed our standard output early (`| head`) ends the program quietly with success, as
/// it does `cat` and ripgrep: the output it wanted was written.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(code) => code,
        Err(error) if is_broken_pipe(&error) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}

/// Whether an error comes from writing to a closed pipe.
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|e| {
        e.downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Dispatches one subcommand.
fn run(command: Command) -> anyhow::Result<ExitCode> {
    let done = |r: anyhow::Result<()>| r.map(|()| ExitCode::SUCCESS);
    match command {
        Command::Run(args) => run::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Aggregate(args) => aggregate::run(args),
        Command::Report(args) => report::run(args),
        Command::Verify(args) => verify::run(args),
        Command::Modes(args) => done(modes::run(args)),
        Command::Mesh(args) => done(mesh::run(args)),
        Command::Calibrate(args) => done(calibrate::run(args)),
        Command::Inspect(args) => done(inspect::run(args)),
        Command::Analyze(args) => analyze::run(args),
        Command::Identify(args) => done(identify::run(args)),
        Command::Wind(args) => done(wind::run(args)),
        Command::Road(args) => done(road::run(args)),
        Command::Year(args) => done(year::run(args)),
        Command::ClimateFit(args) => done(year::fit(args)),
    }
}
