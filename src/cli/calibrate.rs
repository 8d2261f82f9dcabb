//! `wvbi calibrate`: modal updating of the parameters a bridge file declares.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args as ClapArgs;
use wvbi::config::SourceFile;
use wvbi::model::calibrate::{self, CalibrationParams, Pair};

/// Arguments of `wvbi calibrate`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The bridge description (TOML) with a [calibration] section.
    pub bridge: PathBuf,
    /// Target modes: CSV with columns frequency_hz and kind (e.g. data/bridges/wild_bridge_modes.csv).
    #[arg(long)]
    pub targets: PathBuf,
    /// Write the calibrated bridge file here (comments kept).
    #[arg(long)]
    pub write: Option<PathBuf>,
    /// Objective evaluations at most.
    #[arg(long, default_value_t = CalibrationParams::default().max_evaluations)]
    pub max_evaluations: usize,
}

fn print_pairs(title: &str, pairs: &[Pair]) {
    println!("{title}");
    println!(
        "  {:>4} {:<10} {:>10} {:>10} {:>8}",
        "mode", "kind", "target_hz", "model_hz", "error_%"
    );
    for (i, p) in pairs.iter().enumerate() {
        match (&p.computed, p.relative_error()) {
            (Some(c), Some(e)) => println!(
                "  {:>4} {:<10} {:>10.4} {:>10.4} {:>8.2}  (model mode {})",
                i + 1,
                p.target.kind.as_str(),
                p.target.frequency_hz,
                c.frequency_hz,
                100.0 * e,
                c.index
            ),
            _ => println!(
                "  {:>4} {:<10} {:>10.4} {:>10} {:>8}",
                i + 1,
                p.target.kind.as_str(),
                p.target.frequency_hz,
                "-",
                "unpaired"
            ),
        }
    }
}

/// Runs `wvbi calibrate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let source = SourceFile::read(&args.bridge)?;
    let targets_text = std::fs::read_to_string(&args.targets)
        .with_context(|| format!("cannot read {}", args.targets.display()))?;
    let targets = calibrate::parse_targets(&args.targets.display().to_string(), &targets_text)?;
    let params = CalibrationParams {
        max_evaluations: args.max_evaluations,
        ..CalibrationParams::default()
    };
    let result = calibrate::calibrate(&source, &targets, params)?;
    print_pairs("before:", &result.before);
    print_pairs("after:", &result.after);
    println!("parameters:");
    for (path, a, b) in &result.parameters {
        println!("  {path}: {a} -> {b}");
    }
    println!(
        "objective {:.4e} -> {:.4e} in {} evaluations",
        result.objective_before, result.objective_after, result.evaluations
    );
    if let Some(out) = &args.write {
        wvbi::config::write_atomic(out, result.calibrated_text.as_bytes())
            .with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
