//! `wvbi report`: the paper's figures from a run folder's sweep tables.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;
use wvbi::pipeline::folder::RunFolder;
use wvbi::pipeline::folder::manifest::Prehashed;

use super::progress::Bars;

/// Arguments of `wvbi report`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The run folder (after `wvbi aggregate`).
    pub dir: PathBuf,
}

/// Runs `wvbi report`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let folder = RunFolder::open(&args.dir)?;
    let r = wvbi::pipeline::sweep::report(&folder, &Bars::new(false))?;
    // The folder changed: its manifest follows (`wvbi verify DIR`).
    folder.write_manifest(&Prehashed::default())?;
    eprintln!(
        "wvbi report: {} files; open {}",
        r.files.len(),
        r.index.display()
    );
    for n in &r.notes {
        eprintln!("  note: {n}");
    }
    Ok(ExitCode::SUCCESS)
}
