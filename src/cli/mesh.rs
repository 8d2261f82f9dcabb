//! `wvbi mesh`: the expanded finite-element model of a bridge file as JSON.

use clap::Args as ClapArgs;

/// Arguments of `wvbi mesh`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Input file.
    pub input: std::path::PathBuf,
}

/// Runs `wvbi mesh`.
pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::bail!(
        "`wvbi mesh` is not built yet (issue 2); nothing was done with {}",
        args.input.display()
    )
}
