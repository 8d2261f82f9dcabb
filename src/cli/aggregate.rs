//! `wvbi aggregate`: the per-run parts of a run folder into the sweep tables and the critical
//! wind curve.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;
use wvbi::pipeline::folder::RunFolder;
use wvbi::pipeline::folder::manifest::Prehashed;
use wvbi::pipeline::{DirLock, Layout};

use super::progress::Bars;

/// Arguments of `wvbi aggregate`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The run folder (`wvbi run --out DIR`).
    pub dir: PathBuf,
    /// Aggregate the complete runs even when some planned runs are missing.
    #[arg(long)]
    pub partial: bool,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Runs `wvbi aggregate`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let _lock = DirLock::acquire(&Layout::new(&args.dir).lock(None))?;
    let bars = Bars::new(args.json);
    let t = std::time::Instant::now();
    let folder = RunFolder::open(&args.dir)?;
    let a = wvbi::pipeline::tables::aggregate::aggregate(&folder, args.partial, &bars)?;
    // The folder changed: its manifest follows (`wvbi verify DIR`).
    folder.write_manifest(&Prehashed::default())?;
    if args.json {
        let v = serde_json::json!({
            "dir": args.dir.display().to_string(),
            "runs": a.runs,
            "missing": a.missing,
            "tables": a.tables.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "notes": a.notes,
            "elapsed_s": t.elapsed().as_secs_f64(),
        });
        outln!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        eprintln!(
            "wvbi aggregate: {} runs into {} tables in {} ({:.1} s)",
            a.runs,
            a.tables.len(),
            Layout::new(&args.dir).tables().display(),
            t.elapsed().as_secs_f64()
        );
        for n in &a.notes {
            eprintln!("  note: {n}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
