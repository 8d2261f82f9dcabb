//! `wvbi calibrate`: modal updating of the parameters a bridge file declares.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args as ClapArgs;
use wvbi::config::SourceFile;
use wvbi::model::calibrate::{self, Calibration, CalibrationParams, Pair, ParameterOutcome};

/// Arguments of `wvbi calibrate`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The bridge description (TOML) with a [calibration] section.
    pub bridge: PathBuf,
    /// Target modes: CSV with columns frequency_hz and kind (e.g. data/bridges/wild_bridge_modes.csv).
    #[arg(long)]
    pub targets: PathBuf,
    /// Write the calibrated bridge file here (comments kept). Refused when a parameter ends at a
    /// bound, unless --accept-bounds is given.
    #[arg(long)]
    pub write: Option<PathBuf>,
    /// Write the result even when parameters end at their bounds (they are named on stderr).
    #[arg(long)]
    pub accept_bounds: bool,
    /// Objective evaluations at most.
    #[arg(long, default_value_t = CalibrationParams::default().max_evaluations)]
    pub max_evaluations: usize,
    /// Print the result as JSON (parameters, before and after) instead of tables.
    #[arg(long)]
    pub json: bool,
}

fn print_pairs(title: &str, pairs: &[Pair]) -> std::io::Result<()> {
    outln!("{title}");
    outln!(
        "  {:>4} {:<10} {:>10} {:>10} {:>8} {:<10}",
        "mode",
        "kind",
        "paper_hz",
        "model_hz",
        "error_%",
        "model_kind"
    );
    for (i, p) in pairs.iter().enumerate() {
        match (&p.computed, p.relative_error()) {
            (Some(c), Some(e)) => outln!(
                "  {:>4} {:<10} {:>10.4} {:>10.4} {:>8.2} {:<10} (model mode {})",
                i + 1,
                p.target.kind.as_str(),
                p.target.frequency_hz,
                c.frequency_hz,
                100.0 * e,
                c.kind.as_str(),
                c.index
            ),
            _ => outln!(
                "  {:>4} {:<10} {:>10.4} {:>10} {:>8}",
                i + 1,
                p.target.kind.as_str(),
                p.target.frequency_hz,
                "-",
                "unpaired"
            ),
        }
    }
    Ok(())
}

fn print_parameters(parameters: &[ParameterOutcome]) -> std::io::Result<()> {
    outln!("parameters:");
    outln!(
        "  {:<50} {:>12} {:>12} {:>12} {:>7} {:>12} {:>12}",
        "path",
        "nominal",
        "start",
        "calibrated",
        "ratio",
        "min",
        "max"
    );
    for p in parameters {
        outln!(
            "  {:<50} {:>12.6e} {:>12.6e} {:>12.6e} {:>7.3} {:>12.4e} {:>12.4e}{}",
            p.path,
            p.nominal,
            p.start,
            p.calibrated,
            p.ratio(),
            p.min,
            p.max,
            p.at_bound.map_or(String::new(), |b| format!(
                "  AT {} BOUND",
                b.as_str().to_uppercase()
            ))
        );
    }
    Ok(())
}

fn pairs_json(pairs: &[Pair]) -> serde_json::Value {
    pairs
        .iter()
        .enumerate()
        .map(|(i, p)| {
            serde_json::json!({
                "target": i + 1,
                "kind": p.target.kind.as_str(),
                "paper_hz": p.target.frequency_hz,
                "model_hz": p.computed.as_ref().map(|c| c.frequency_hz),
                "model_mode": p.computed.as_ref().map(|c| c.index),
                "model_kind": p.computed.as_ref().map(|c| c.kind.as_str()),
                "error": p.relative_error(),
            })
        })
        .collect()
}

fn result_json(result: &Calibration) -> serde_json::Value {
    let parameters: Vec<serde_json::Value> = result
        .parameters
        .iter()
        .map(|p| {
            serde_json::json!({
                "path": p.path,
                "nominal": p.nominal,
                "start": p.start,
                "calibrated": p.calibrated,
                "ratio": p.ratio(),
                "min": p.min,
                "max": p.max,
                "at_bound": p.at_bound.map(|b| b.as_str()),
            })
        })
        .collect();
    serde_json::json!({
        "parameters": parameters,
        "before": pairs_json(&result.before),
        "after": pairs_json(&result.after),
        "objective_before": result.objective_before,
        "objective_after": result.objective_after,
        "evaluations": result.evaluations,
    })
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
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&result_json(&result))?);
    } else {
        print_pairs("before:", &result.before)?;
        print_pairs("after:", &result.after)?;
        print_parameters(&result.parameters)?;
        outln!(
            "objective {:.4e} -> {:.4e} in {} evaluations",
            result.objective_before,
            result.objective_after,
            result.evaluations
        );
    }
    let at_bounds: Vec<String> = result
        .parameters
        .iter()
        .filter_map(|p| {
            p.at_bound.map(|b| {
                format!(
                    "{} = {} at its {} bound ({} times the nominal {})",
                    p.path,
                    p.calibrated,
                    b.as_str(),
                    p.ratio(),
                    p.nominal
                )
            })
        })
        .collect();
    for line in &at_bounds {
        eprintln!("warning: {line}");
    }
    if let Some(out) = &args.write {
        if !at_bounds.is_empty() && !args.accept_bounds {
            anyhow::bail!(
                "not writing {}: {} parameter(s) ended at a bound ({}); the targets pull them past \
                 what their stated physics allows: revisit the model's assumptions or the bounds, \
                 or pass --accept-bounds to write anyway",
                out.display(),
                at_bounds.len(),
                at_bounds.join("; ")
            );
        }
        wvbi::config::write_atomic(out, result.calibrated_text.as_bytes())
            .with_context(|| format!("writing {}", out.display()))?;
        if args.json {
            eprintln!("wrote {}", out.display());
        } else {
            outln!("wrote {}", out.display());
        }
    }
    Ok(())
}
