//! `wvbi analyze`: comfort, spectra, peak and safety tables from MCAP logs.

use clap::Args as ClapArgs;

/// Arguments of `wvbi analyze`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Input file.
    pub input: std::path::PathBuf,
}

/// Runs `wvbi analyze`.
pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::bail!(
        "`wvbi analyze` is not built yet (issue 3); nothing was done with {}",
        args.input.display()
    )
}
