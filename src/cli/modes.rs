//! `wvbi modes`: modal analysis: frequencies, kinds and effective masses of a bridge file.

use clap::Args as ClapArgs;

/// Arguments of `wvbi modes`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Input file.
    pub input: std::path::PathBuf,
}

/// Runs `wvbi modes`.
pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::bail!(
        "`wvbi modes` is not built yet (issue 2); nothing was done with {}",
        args.input.display()
    )
}
