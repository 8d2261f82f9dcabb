//! `wvbi report`: the paper's figures from a run folder's sweep tables.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;
use wvbi::pipeline::folder::plan_file::PlanFile;
use wvbi::pipeline::{Layout, Progress, Stage};

use super::progress::Bars;

/// Arguments of `wvbi report`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The run folder (after `wvbi aggregate`).
    pub dir: PathBuf,
}

/// Runs `wvbi report`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let layout = Layout::new(&args.dir);
    let plan = PlanFile::read(&layout)?;
    let bars = Bars::new(false);
    bars.start(Stage::Report, wvbi::report::FIGURE_COUNT, 0);
    let r = wvbi::report::report(&args.dir, &plan.axes, &plan.report, &bars)?;
    bars.finish(Stage::Report);
    // The folder changed: its manifest follows (`wvbi verify DIR`).
    wvbi::pipeline::folder::manifest::write_manifest(&layout)?;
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
