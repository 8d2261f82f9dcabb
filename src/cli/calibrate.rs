//! `wvbi calibrate`: modal updating of the parameters a bridge file declares.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args as ClapArgs;
use wvbi::analysis::model_match;
use wvbi::config::SourceFile;
use wvbi::model::calibrate::{self, Calibration, CalibrationParams, Pair, ParameterOutcome};
use wvbi::model::identifiability::{Identifiability, identifiability, leave_one_out};
use wvbi::model::input::RawBridge;
use wvbi::model::{self, Bridge, ModeRequest};
use wvbi::table::IdentifiedModeRow;

/// Arguments of `wvbi calibrate`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The bridge description (TOML) with a [calibration] section.
    pub bridge: PathBuf,
    /// Target modes: CSV with columns frequency_hz and kind (e.g. data/bridges/wild_bridge_modes.csv).
    #[arg(
        long,
        required_unless_present = "identified",
        conflicts_with = "identified"
    )]
    pub targets: Option<PathBuf>,
    /// Target modes identified from records: an identified_modes table written by
    /// `wvbi identify --bridge` with this bridge file, each mode following its best-MAC model
    /// mode, weighted by its uncertainty.
    #[arg(long)]
    pub identified: Option<PathBuf>,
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
    /// Instead of calibrating: what the targets can tell about the parameters at the file's
    /// values (the sensitivity matrix d ln f / d ln p with the modes paired by MAC, its
    /// singular values and directions, the parameters' correlations).
    #[arg(long)]
    pub identifiability: bool,
    /// Instead of calibrating: each target predicted by the file calibrated on the others
    /// (out of sample; the modes paired by MAC with the file's).
    #[arg(long)]
    pub leave_one_out: bool,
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

/// The step in ln p of the sensitivity's central differences.
const IDENTIFIABILITY_STEP: f64 = 0.02;

fn print_identifiability(id: &Identifiability) -> anyhow::Result<()> {
    let short = |p: &str| {
        p.rsplit_once("sections.")
            .map_or(p.to_string(), |(_, s)| s.to_string())
    };
    outln!("sensitivity d ln f / d ln p at the file's values (modes paired by MAC):");
    let mut head = format!("  {:<24}", "parameter");
    for (t, f) in id.targets.iter().zip(&id.frequencies_hz) {
        head.push_str(&format!(
            " {:>12}",
            format!("{} {f:.3}", &t.kind.as_str()[..1])
        ));
    }
    outln!("{head}");
    for (k, t) in &id.unpaired {
        outln!(
            "  (target {} {} {} Hz: no {} mode of its order at the file's values, left out)",
            k + 1,
            t.kind.as_str(),
            t.frequency_hz,
            t.kind.as_str()
        );
    }
    for (j, p) in id.parameters.iter().enumerate() {
        let mut line = format!("  {:<24}", short(p));
        for row in &id.sensitivity {
            line.push_str(&format!(" {:>12.4}", row[j]));
        }
        match id.steps[j] {
            (_, 0.0) => line.push_str("  (one-sided: at its upper bound)"),
            (0.0, _) => line.push_str("  (one-sided: at its lower bound)"),
            _ => {}
        }
        outln!("{line}");
    }
    outln!(
        "singular values and their directions in ln p (rank {} of {}):",
        id.rank,
        id.parameters.len()
    );
    for (k, (s, v)) in id.singular_values.iter().zip(&id.directions).enumerate() {
        let mut loads: Vec<(f64, &String)> = v.iter().copied().zip(&id.parameters).collect();
        loads.sort_by(|a, b| b.0.abs().total_cmp(&a.0.abs()));
        let text: Vec<String> = loads
            .iter()
            .take(3)
            .map(|(x, p)| format!("{x:+.2} {}", short(p)))
            .collect();
        let seen = if k < id.rank {
            ""
        } else {
            "  NOT SEEN by the targets"
        };
        outln!("  {:>10.4e}  {}{seen}", s, text.join(", "));
    }
    outln!("correlations above 0.9 in magnitude (over the seen directions):");
    for a in 0..id.parameters.len() {
        for b in a + 1..id.parameters.len() {
            let r = id.correlations[a][b];
            if r.abs() > 0.9 {
                outln!(
                    "  {:+.3}  {} ~ {}",
                    r,
                    short(&id.parameters[a]),
                    short(&id.parameters[b])
                );
            }
        }
    }
    Ok(())
}

/// Runs `wvbi calibrate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let source = SourceFile::read(&args.bridge)?;
    for line in calibrate::moments_moving_mass(&source.parse::<RawBridge>()?) {
        eprintln!("warning: {line}");
    }
    let params = CalibrationParams {
        max_evaluations: args.max_evaluations,
        ..CalibrationParams::default()
    };
    let Some(targets_path) = &args.targets else {
        if args.identifiability || args.leave_one_out {
            anyhow::bail!("--identifiability and --leave-one-out take --targets, not --identified");
        }
        let identified = args
            .identified
            .as_ref()
            .expect("clap: --targets or --identified");
        let result = calibrate_identified(&source, identified, params)?;
        return report(&args, &result);
    };
    let targets_text = std::fs::read_to_string(targets_path)
        .with_context(|| format!("cannot read {}", targets_path.display()))?;
    let targets = calibrate::parse_targets(&targets_path.display().to_string(), &targets_text)?;
    if args.identifiability {
        return print_identifiability(&identifiability(&source, &targets, IDENTIFIABILITY_STEP)?);
    }
    if args.leave_one_out {
        outln!(
            "  {:>4} {:<10} {:>10} {:>12} {:>8} {:>6} {:>9}",
            "mode",
            "kind",
            "target_hz",
            "predicted_hz",
            "error_%",
            "mac",
            "at_bounds"
        );
        for (i, o) in leave_one_out(&source, &targets, params)?.iter().enumerate() {
            outln!(
                "  {:>4} {:<10} {:>10.4} {:>12} {:>8} {:>6} {:>9}",
                i + 1,
                o.target.kind.as_str(),
                o.target.frequency_hz,
                o.predicted_hz.map_or("-".into(), |f| format!("{f:.4}")),
                o.relative_error()
                    .map_or("-".into(), |e| format!("{:.2}", 100.0 * e)),
                o.mac.map_or("-".into(), |m| format!("{m:.3}")),
                if o.paired {
                    o.at_bounds.to_string()
                } else {
                    format!(
                        "-  no {} mode of its order at the file's values",
                        o.target.kind.as_str()
                    )
                }
            );
        }
        return Ok(());
    }
    let result = calibrate::calibrate(&source, &targets, params)?;
    report(&args, &result)
}

/// The calibration against an identified_modes table.
fn calibrate_identified(
    source: &SourceFile,
    path: &std::path::Path,
    params: CalibrationParams,
) -> anyhow::Result<Calibration> {
    let rows: Vec<IdentifiedModeRow> = wvbi::table::read_rows(path)?;
    let bridge = Bridge::from_source(source)?;
    let highest = rows.iter().filter_map(|r| r.model_mode).max().unwrap_or(1) as usize;
    let (_, modes, _) =
        model::analyse_modes(&bridge, ModeRequest::Count(highest), Default::default())?;
    let file = path.display().to_string();
    let found = model_match::calibration_targets(&rows, &file, &modes.frequencies_hz())?;
    for line in &found.skipped {
        eprintln!("warning: not a target: {line}");
    }
    if found.targets.is_empty() {
        anyhow::bail!(
            "{file}: no identified mode pairs with a model mode at MAC >= {}",
            model_match::MIN_TARGET_MAC
        );
    }
    let count = calibrate::mode_count(found.targets.len()).max(highest);
    // A model mode no identified mode pairs with is not evidence of its absence (a record
    // misses weakly excited modes): neither scored nor penalised as spurious.
    let unidentified: Vec<usize> = (0..count)
        .filter(|i| !found.references.contains(&Some(*i)))
        .collect();
    let references = (&found.references[..], &unidentified[..]);
    Ok(calibrate::calibrate_following(
        source,
        &found.targets,
        references,
        count,
        params,
    )?)
}

/// Prints (or writes) a calibration's outcome.
fn report(args: &Args, result: &Calibration) -> anyhow::Result<()> {
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&result_json(result))?);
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
