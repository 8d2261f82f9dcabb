//! `wvbi analyze`: comfort, spectra, peak and safety tables from MCAP logs.

use std::process::ExitCode;

use anyhow::Context;
use clap::Args as ClapArgs;

use wvbi::analysis::{self, AnalysisOptions, ChannelMap};

use super::run::EXIT_RUNS_FAILED;

/// Arguments of `wvbi analyze`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// MCAP logs (wvbi's own, or any through --map).
    #[arg(required = true)]
    pub logs: Vec<std::path::PathBuf>,
    /// Output folder: the tables go to DIR/tables/*.parquet.
    #[arg(long)]
    pub out: std::path::PathBuf,
    /// Channel map (TOML) for logs wvbi did not write.
    #[arg(long)]
    pub map: Option<std::path::PathBuf>,
    /// Fundamental vertical frequency of the deck, Hz: sets the vertical peak limit 0.5 sqrt(f0).
    #[arg(long)]
    pub vertical_f0_hz: Option<f64>,
    /// Multiples of the ISO 2631-2 base curve compared with control-point bands (Irwin-style).
    #[arg(long, value_delimiter = ',', default_value = "1")]
    pub irwin_multipliers: Vec<f64>,
    /// A folder of limit curves (`<name>.csv`, see data/limits/README.md) replacing the
    /// embedded ones of the same name.
    #[arg(long)]
    pub limits: Option<std::path::PathBuf>,
    /// Decimate signals logged faster than this (Hz) before the metrics, with an anti-alias filter.
    #[arg(long)]
    pub max_rate_hz: Option<f64>,
    /// Leave out the spectra table's rows.
    #[arg(long)]
    pub no_spectra: bool,
}

/// Runs `wvbi analyze`: exit code 3 (`run`'s code for failed runs) when any log failed or was
/// only partly analysed (truncated, channels ending early), the tables written for the others.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let map = match &args.map {
        Some(p) => Some(ChannelMap::read(p)?),
        None => None,
    };
    if let Some(f0) = args.vertical_f0_hz
        && !(f0.is_finite() && f0 > 0.0)
    {
        anyhow::bail!("--vertical-f0-hz must be a positive frequency, got {f0}");
    }
    if let Some(r) = args.max_rate_hz
        && !(r.is_finite() && r > 0.0)
    {
        anyhow::bail!("--max-rate-hz must be a positive rate, got {r}");
    }
    let options = AnalysisOptions {
        vertical_f0_hz: args.vertical_f0_hz,
        irwin_multipliers: args.irwin_multipliers.clone(),
        spectra: !args.no_spectra,
        limits_dir: args.limits.clone(),
        max_rate_hz: args.max_rate_hz,
        ..AnalysisOptions::default()
    };
    let streamed = analysis::analyze_logs_to(&args.logs, map.as_ref(), &options, &args.out, |r| {
        match &r.error {
            Some(e) => eprintln!("{}: {} ({}): {e}", r.status, r.log_path, r.run_id),
            None => eprintln!("{}: {} ({})", r.status, r.log_path, r.run_id),
        }
        if let Some(n) = &r.notes {
            eprintln!("  note: {n}");
        }
    })
    .with_context(|| format!("cannot write the tables under {}", args.out.display()))?;
    for w in &streamed.warnings {
        eprintln!("warning: {w}");
    }
    eprintln!(
        "{} logs analysed, {} failed, {} partial (truncated or channels ending early); {} tables in {}",
        streamed.logs,
        streamed.failed,
        streamed.partial,
        streamed.tables.len(),
        args.out.join("tables").display()
    );
    if streamed.failed == 0 && streamed.partial == 0 {
        return Ok(ExitCode::SUCCESS);
    }
    if streamed.failed == streamed.logs {
        eprintln!("every log failed (see above); the runs table says why");
    }
    Ok(ExitCode::from(EXIT_RUNS_FAILED))
}
