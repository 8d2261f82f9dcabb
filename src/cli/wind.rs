//! `wvbi wind`: generate a turbulent wind field (Veers) into an MCAP log.

use clap::Args as ClapArgs;

/// Arguments of `wvbi wind`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Input file.
    pub input: std::path::PathBuf,
}

/// Runs `wvbi wind`.
pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::bail!(
        "`wvbi wind` is not built yet (issue 4); nothing was done with {}",
        args.input.display()
    )
}
