//! The aggregate stage: the per-run parts of every planned run, in plan order, into the sweep
//! tables `DIR/tables/<table>.parquet` (streamed: one record batch in memory at a time), then the
//! critical wind curve `DIR/tables/critical_wind.parquet` (stated and raw criteria) and the
//! probability of overturning over seeds (`overturning_probability`, `fragility`).
//!
//! The sweep tables depend only on the parts and the plan order, so a sharded sweep (any number
//! of shards, any `--jobs`) gives the same bytes as a single process.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::analysis::{SafetyCriterion, Status};
use crate::pipeline::error::PipelineError;
use crate::pipeline::folder::plan_file::{Marker, PlanFile, analysis_sha256};
use crate::pipeline::layout::{Layout, RUN_TABLES};
use crate::pipeline::spec::keys::{SEED_KEY, VEHICLE_KEY, WIND_KEY};
use crate::pipeline::tables::critical::{
    CriterionColumns, CriticalOptions, CurvePoint, critical_wind,
};
use crate::pipeline::tables::probability::probability_tables;
use crate::progress::{Progress, Stage};
use crate::table::{
    self, ComfortRow, CriticalWindRow, FileContext, PeakEnvelopeRow, RunParameterRow, RunRow,
    SafetyRow, SpectrumRow, Table, ThirdOctaveRow,
};

/// What aggregate did.
#[derive(Clone, Debug)]
pub struct AggregateSummary {
    /// The tables written.
    pub tables: Vec<PathBuf>,
    /// Runs aggregated.
    pub runs: usize,
    /// Planned runs without complete parts (only with `partial`).
    pub missing: Vec<String>,
    /// Things to know.
    pub notes: Vec<String>,
    /// Seconds per phase: `markers` (which runs are complete), `concat` (the per-run tables),
    /// `critical` (the critical wind curve and the probability tables).
    pub seconds: BTreeMap<String, f64>,
}

fn concat<T: Table>(
    layout: &Layout,
    ids: &[&str],
    tables_dir: &Path,
    ctx: &FileContext,
) -> Result<PathBuf, PipelineError> {
    let parts: Vec<PathBuf> = ids.iter().map(|id| layout.part(T::NAME, id)).collect();
    let out = tables_dir.join(format!("{}.parquet", T::NAME));
    table::concat_parts::<T>(&parts, &out, ctx)?;
    Ok(out)
}

/// The largest |LTR| of a run's safety rows for `axle` (`any`: every row): the raw criterion.
pub fn max_abs_ltr<'a>(rows: impl Iterator<Item = &'a SafetyRow>, axle: &str) -> Option<f64> {
    rows.filter(|r| axle == "any" || r.axle == axle)
        .map(|r| r.ltr_max.abs().max(r.ltr_min.abs()))
        .reduce(f64::max)
}

/// A table over the sweep's runs into `tables_dir`, with the plan's file metadata.
fn write_sweep_table<T: Table>(
    tables_dir: &Path,
    rows: &[T],
    files: &FileContext,
) -> Result<PathBuf, PipelineError> {
    let path = tables_dir.join(format!("{}.parquet", T::NAME));
    table::write_table_to_with(&path, rows, files)?;
    Ok(path)
}

/// The stated criterion's value of a run: the largest `criterion_ltr` of its judged rows.
pub fn stated_value<'a>(rows: impl Iterator<Item = &'a SafetyRow>) -> Option<f64> {
    rows.filter(|r| r.judged)
        .map(|r| r.criterion_ltr)
        .reduce(f64::max)
}

/// Builds the sweep tables of `dir` from its plan and parts. Without `partial`, every planned
/// run must be complete.
pub fn aggregate(
    dir: &Path,
    partial: bool,
    progress: &dyn Progress,
) -> Result<AggregateSummary, PipelineError> {
    aggregate_into(dir, &Layout::new(dir).tables(), partial, progress)
}

/// As [`aggregate`], writing the sweep tables into `tables_dir` (`wvbi verify` rebuilds them
/// elsewhere and compares the bytes).
pub fn aggregate_into(
    dir: &Path,
    tables_dir: &Path,
    partial: bool,
    progress: &dyn Progress,
) -> Result<AggregateSummary, PipelineError> {
    let layout = Layout::new(dir);
    let (plan, plan_sha256) = PlanFile::read_with_sha256(&layout)?;
    let analysis = analysis_sha256(&plan.analysis_options(dir));
    let files = plan.file_context(&plan_sha256, plan.run_parameter_block()?);
    let mut seconds = BTreeMap::new();
    let t = std::time::Instant::now();
    let mut ids = Vec::new();
    let mut missing = Vec::new();
    for r in &plan.runs {
        if Marker::complete(&layout, &r.run_id, &r.config_sha256, &analysis).is_some() {
            ids.push(r.run_id.as_str());
        } else {
            missing.push(r.run_id.clone());
        }
    }
    if !missing.is_empty() && !partial {
        return Err(PipelineError::Output {
            dir: dir.to_path_buf(),
            message: format!(
                "{} of {} planned runs are not complete (first: {}); run the missing shards (`wvbi run ... --out {}` resumes), or aggregate what is there with --partial",
                missing.len(),
                plan.runs.len(),
                missing[..missing.len().min(3)].join(", "),
                dir.display()
            ),
        });
    }
    seconds.insert("markers".to_string(), t.elapsed().as_secs_f64());
    let t = std::time::Instant::now();
    progress.start(Stage::Aggregate, RUN_TABLES.len() as u64 + 1, 0);
    let mut tables = Vec::new();
    macro_rules! one {
        ($t:ty) => {{
            tables.push(concat::<$t>(&layout, &ids, tables_dir, &files)?);
            progress.advance(Stage::Aggregate, 1);
        }};
    }
    one!(RunRow);
    one!(RunParameterRow);
    one!(ComfortRow);
    one!(ThirdOctaveRow);
    one!(PeakEnvelopeRow);
    one!(SpectrumRow);
    one!(SafetyRow);

    seconds.insert("concat".to_string(), t.elapsed().as_secs_f64());
    let t = std::time::Instant::now();
    // The critical wind curve from the plan's parameters and the safety rows of the ok runs.
    let mut notes = Vec::new();
    // Only the ids and statuses of the runs (not their rows: 10^5 runs' notes and parameters
    // would be held for nothing).
    let columns = table::read_columns(&tables_dir.join("runs.parquet"), &["run_id", "status"])?;
    let runs: Vec<(&str, &str)> = (columns[0].iter().zip(&columns[1]))
        .filter_map(|pair| match pair {
            (table::Cell::Text(id), table::Cell::Text(status)) => {
                Some((id.as_str(), status.as_str()))
            }
            _ => None,
        })
        .collect();
    let with_status = |status: Status| -> std::collections::HashSet<&str> {
        (runs.iter())
            .filter(|(_, s)| *s == status.as_str())
            .map(|(id, _)| *id)
            .collect()
    };
    let ok = with_status(Status::Ok);
    // Runs whose vehicle overturns (it cannot stand in the steady wind at the start, or its
    // body rolls past the tip-over angle) have no log, but their outcome is known: the
    // windward wheels are off, LTR = 1 on every axle (counted in any zone).
    let overturned = with_status(Status::Overturned);
    if !overturned.is_empty() {
        notes.push(format!(
            "critical wind: {} run(s) overturn (no static equilibrium at the start, or the body past the tip-over angle) and count with LTR = 1",
            overturned.len()
        ));
    }
    // Per run, the raw and the stated criterion's values, folded row by row in the file's
    // order (the same maxima as over the run's rows at once), so that the safety rows of every
    // run are not held at the same time.
    let mut values: std::collections::HashMap<String, [Option<f64>; 2]> = Default::default();
    let combine = |acc: &mut Option<f64>, v: Option<f64>| {
        if let Some(v) = v {
            *acc = Some(acc.map_or(v, |a| a.max(v)));
        }
    };
    for batch in table::batches(&tables_dir.join("safety.parquet"))? {
        for s in SafetyRow::from_batch(&batch?)? {
            let [raw, stated] = values.entry(s.run_id.clone()).or_default();
            combine(raw, max_abs_ltr(std::iter::once(&s), "any"));
            combine(stated, stated_value(std::iter::once(&s)));
        }
    }
    let criterion = plan.analysis_options(dir).safety;
    let included: std::collections::HashSet<&str> = ids.iter().copied().collect();
    let mut raw_points = Vec::new();
    let mut stated_points = Vec::new();
    // The run of each stated point (the wind management plan joins the comfort rows).
    let mut point_ids: Vec<&str> = Vec::new();
    for r in plan
        .runs
        .iter()
        .filter(|r| included.contains(r.run_id.as_str()))
    {
        let num = |k: &str| r.parameters.get(k).and_then(|v| v.parse::<f64>().ok());
        let (Some(u), Some(v)) = (num(WIND_KEY), num(VEHICLE_KEY)) else {
            continue;
        };
        let [raw, stated] = if ok.contains(r.run_id.as_str()) {
            values.get(&r.run_id).copied().unwrap_or_default()
        } else {
            [None, None]
        };
        let point = |value: Option<f64>| CurvePoint {
            group_json: r.group_json(),
            vehicle_speed_kmh: v,
            seed: r.parameters.get(SEED_KEY).cloned().unwrap_or_default(),
            basic_wind_speed_mps: u,
            max_abs_ltr: value,
        };
        point_ids.push(r.run_id.as_str());
        if overturned.contains(r.run_id.as_str()) {
            raw_points.push(point(Some(1.0)));
            stated_points.push(point(Some(1.0)));
            continue;
        }
        raw_points.push(point(raw));
        stated_points.push(point(stated));
    }
    let no_ltr = stated_points
        .iter()
        .filter(|p| p.max_abs_ltr.is_none())
        .count();
    if no_ltr > 0 {
        notes.push(format!(
            "critical wind: {no_ltr} run(s) without a judged axle ({}) left out (failed, or no such axle)",
            criterion.axle_label()
        ));
    }
    let mut rows: Vec<CriticalWindRow> = Vec::new();
    let mut probability_rows = Vec::new();
    let mut fragility_rows = Vec::new();
    for (columns, points) in [
        (CriterionColumns::of("stated", &criterion), &stated_points),
        (
            CriterionColumns::of("raw", &SafetyCriterion::raw()),
            &raw_points,
        ),
    ] {
        rows.extend(critical_wind(
            points,
            &CriticalOptions {
                thresholds: plan.thresholds.clone(),
                criterion: columns.clone(),
                quantile: plan.analysis.critical_quantile,
            },
        ));
        let (p, f, c) = probability_tables(
            points,
            &plan.thresholds,
            &columns,
            plan.analysis.safety.probability,
        );
        probability_rows.extend(p);
        fragility_rows.extend(f);
        rows.extend(c);
    }
    let critical_files = plan.file_context(&plan_sha256, plan.group_parameter_block()?);
    for path in [
        write_sweep_table(tables_dir, &probability_rows, &critical_files)?,
        write_sweep_table(tables_dir, &fragility_rows, &critical_files)?,
    ] {
        tables.push(path);
    }
    let path = write_sweep_table(tables_dir, &rows, &critical_files)?;
    tables.push(path);
    if let (Some(wm), Some(settings)) = (&plan.wind_management, &plan.analysis.wind_management) {
        let runs = crate::pipeline::tables::wind_management::PlanInput {
            points: &stated_points,
            run_ids: &point_ids,
            threshold: plan.thresholds[0],
        };
        let (written, note) = crate::pipeline::tables::wind_management::write_tables(
            tables_dir,
            &plan,
            &plan_sha256,
            wm,
            settings,
            &runs,
        )?;
        tables.extend(written);
        notes.extend(note);
    }
    progress.advance(Stage::Aggregate, 1);
    progress.finish(Stage::Aggregate);
    seconds.insert("critical".to_string(), t.elapsed().as_secs_f64());
    if !missing.is_empty() {
        notes.push(format!(
            "partial: {} of {} planned runs are missing from the tables",
            missing.len(),
            plan.runs.len()
        ));
    }
    Ok(AggregateSummary {
        tables,
        runs: ids.len(),
        missing,
        notes,
        seconds,
    })
}
