//! `wvbi inspect`: channels, metadata and attachments of an MCAP log.

use clap::Args as ClapArgs;

/// Arguments of `wvbi inspect`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Input file.
    pub input: std::path::PathBuf,
}

/// Runs `wvbi inspect`.
pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::bail!(
        "`wvbi inspect` is not built yet (issue 3); nothing was done with {}",
        args.input.display()
    )
}
