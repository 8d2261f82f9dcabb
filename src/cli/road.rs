//! `wvbi road`: generate ISO 8608 road profiles for two wheel tracks.

use clap::Args as ClapArgs;

/// Arguments of `wvbi road`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Input file.
    pub input: std::path::PathBuf,
}

/// Runs `wvbi road`.
pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::bail!(
        "`wvbi road` is not built yet (issue 4); nothing was done with {}",
        args.input.display()
    )
}
