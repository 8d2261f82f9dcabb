//! `wvbi calibrate`: modal updating: tune declared bridge parameters to target frequencies.

use clap::Args as ClapArgs;

/// Arguments of `wvbi calibrate`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Input file.
    pub input: std::path::PathBuf,
}

/// Runs `wvbi calibrate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::bail!(
        "`wvbi calibrate` is not built yet (issue 2); nothing was done with {}",
        args.input.display()
    )
}
