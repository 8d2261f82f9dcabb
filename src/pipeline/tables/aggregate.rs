//! The aggregate stage: the per-run parts of every planned run, in plan order, into the sweep
//! tables `DIR/tables/<table>.parquet` (streamed: one record batch in memory at a time), then the
//! critical wind curve `DIR/tables/critical_wind.parquet` (stated and raw criteria) and the
//! probability of overturning over seeds (`overturning_probability`, `fragility`).
//!
//! The sweep tables depend only on the parts and the plan order, so a sharded sweep (any number
//! of shards, any `--jobs`) gives the same bytes as a single process.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

use crate::analysis::safety::{max_abs_ltr, stated_value};
use crate::analysis::{SafetyCriterion, Status};
use crate::pipeline::error::PipelineError;
use crate::pipeline::folder::RunFolder;
use crate::pipeline::layout::{Layout, RUN_TABLES};
use crate::pipeline::spec::keys::{SEED_KEY, VEHICLE_KEY, WIND_KEY};
use crate::pipeline::tables::critical::{
    CriterionColumns, CriticalOptions, CurvePoint, critical_wind,
};
use crate::pipeline::tables::probability::probability_tables;
use crate::pipeline::tables::wind_management::{PlanInput, write_tables};
use crate::progress::{Progress, Stage};
use crate::table::{
    self, ComfortRow, CriticalWindRow, FileContext, ModeRow, PeakEnvelopeRow, RunParameterRow,
    RunRow, SafetyRow, SpectrumRow, Table, ThirdOctaveRow,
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

/// Builds the sweep tables of a run folder from its plan and parts. Without `partial`, every
/// planned run must be complete.
pub fn aggregate(
    folder: &RunFolder,
    partial: bool,
    progress: &dyn Progress,
) -> Result<AggregateSummary, PipelineError> {
    aggregate_into(folder, &folder.layout().tables(), partial, progress)
}

/// As [`aggregate`], writing the sweep tables into `tables_dir` (`wvbi verify` rebuilds them
/// elsewhere and compares the bytes).
pub fn aggregate_into(
    folder: &RunFolder,
    tables_dir: &Path,
    partial: bool,
    progress: &dyn Progress,
) -> Result<AggregateSummary, PipelineError> {
    let plan = folder.plan();
    let mut seconds = BTreeMap::new();
    let t = std::time::Instant::now();
    let (ids, missing) = complete_runs(folder, partial)?;
    seconds.insert("markers".to_string(), t.elapsed().as_secs_f64());
    let t = std::time::Instant::now();
    progress.start(Stage::Aggregate, RUN_TABLES.len() as u64 + 1, 0);
    let mut tables = concat_run_tables(folder, &ids, tables_dir, progress)?;
    seconds.insert("concat".to_string(), t.elapsed().as_secs_f64());
    let t = std::time::Instant::now();
    let mut notes = Vec::new();
    let points = CriterionPoints::read(folder, &ids, tables_dir, &mut notes)?;
    tables.extend(critical_tables(folder, &points, tables_dir)?);
    if let (Some(wm), Some(settings)) = (&plan.wind_management, &plan.analysis.wind_management) {
        let runs = PlanInput {
            points: &points.stated,
            run_ids: &points.run_ids,
            threshold: plan.thresholds[0],
        };
        let (written, note) =
            write_tables(tables_dir, plan, folder.plan_sha256(), wm, settings, &runs)?;
        tables.extend(written);
        notes.extend(note);
    }
    tables.push(crate::pipeline::tables::inputs::write_inputs(
        folder, tables_dir,
    )?);
    tables.extend(crate::pipeline::tables::search::write_search(
        folder, tables_dir, partial, &mut notes,
    )?);
    tables.extend(crate::pipeline::tables::sensitivity::write_sensitivity(
        folder, tables_dir,
    )?);
    if let Some(year) = &plan.year {
        let src = crate::pipeline::tables::year::YearSources {
            plan,
            year,
            tables_dir,
        };
        tables.extend(crate::pipeline::tables::year::write_year(
            &src,
            tables_dir,
            folder.plan_sha256(),
        )?);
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

/// The ids of the complete runs in plan order, and of the missing ones; an error when runs
/// are missing and `partial` was not asked for.
fn complete_runs(
    folder: &RunFolder,
    partial: bool,
) -> Result<(Vec<&str>, Vec<String>), PipelineError> {
    let runs = &folder.plan().runs;
    let c = folder.completion();
    let ids: Vec<&str> = c
        .complete
        .iter()
        .map(|&i| runs[i].run_id.as_str())
        .collect();
    let missing: Vec<String> = c.missing.iter().map(|&i| runs[i].run_id.clone()).collect();
    if !missing.is_empty() && !partial {
        return Err(PipelineError::Output {
            dir: folder.dir().to_path_buf(),
            message: format!(
                "{} of {} planned runs are not complete (first: {}); run the missing shards (`wvbi run ... --out {}` resumes), or aggregate what is there with --partial",
                missing.len(),
                runs.len(),
                missing[..missing.len().min(3)].join(", "),
                folder.dir().display()
            ),
        });
    }
    Ok((ids, missing))
}

/// The per-run tables of the runs `ids`, their parts concatenated in plan order.
fn concat_run_tables(
    folder: &RunFolder,
    ids: &[&str],
    tables_dir: &Path,
    progress: &dyn Progress,
) -> Result<Vec<PathBuf>, PipelineError> {
    let files = folder.file_context(folder.plan().run_parameter_block()?);
    let layout = folder.layout();
    let mut tables = Vec::new();
    macro_rules! one {
        ($t:ty) => {{
            tables.push(concat::<$t>(layout, ids, tables_dir, &files)?);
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
    one!(ModeRow);
    Ok(tables)
}

/// The points of the critical wind curve, one per aggregated run with both speeds, under each
/// criterion (`raw`: max abs(LTR) of any axle; `stated`: the judged axles' criterion), with
/// the run of each point.
struct CriterionPoints<'a> {
    raw: Vec<CurvePoint>,
    stated: Vec<CurvePoint>,
    run_ids: Vec<&'a str>,
}

impl<'a> CriterionPoints<'a> {
    /// From the folder's plan and the sweep tables `runs` and `safety` just written; notes
    /// the overturned runs and the runs without a judged axle.
    fn read(
        folder: &'a RunFolder,
        ids: &[&str],
        tables_dir: &Path,
        notes: &mut Vec<String>,
    ) -> Result<CriterionPoints<'a>, PipelineError> {
        let statuses = RunStatuses::read(tables_dir)?;
        let ok = statuses.with(Status::Ok);
        // Runs whose vehicle overturns (it cannot stand in the steady wind at the start, or
        // its body rolls past the tip-over angle) have no log, but their outcome is known: the
        // windward wheels are off, LTR = 1 on every axle (counted in any zone).
        let overturned = statuses.with(Status::Overturned);
        if !overturned.is_empty() {
            notes.push(format!(
                "critical wind: {} run(s) overturn (no static equilibrium at the start, or the body past the tip-over angle) and count with LTR = 1",
                overturned.len()
            ));
        }
        let values = criterion_values(tables_dir)?;
        let included: HashSet<&str> = ids.iter().copied().collect();
        let mut points = CriterionPoints {
            raw: Vec::new(),
            stated: Vec::new(),
            run_ids: Vec::new(),
        };
        let runs = (folder.plan().runs.iter()).filter(|r| included.contains(r.run_id.as_str()));
        for r in runs {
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
            points.run_ids.push(r.run_id.as_str());
            if overturned.contains(r.run_id.as_str()) {
                points.raw.push(point(Some(1.0)));
                points.stated.push(point(Some(1.0)));
                continue;
            }
            points.raw.push(point(raw));
            points.stated.push(point(stated));
        }
        let no_ltr = (points.stated.iter())
            .filter(|p| p.max_abs_ltr.is_none())
            .count();
        if no_ltr > 0 {
            notes.push(format!(
                "critical wind: {no_ltr} run(s) without a judged axle ({}) left out (failed, or no such axle)",
                folder.analysis_options().safety.axle_label()
            ));
        }
        Ok(points)
    }
}

/// The ids and statuses of the runs (not their rows: 10^5 runs' notes and parameters would be
/// held for nothing), from the sweep table `runs`.
struct RunStatuses {
    runs: Vec<(String, String)>,
}

impl RunStatuses {
    fn read(tables_dir: &Path) -> Result<RunStatuses, PipelineError> {
        let columns = table::read_columns(&tables_dir.join("runs.parquet"), &["run_id", "status"])?;
        let runs = (columns[0].iter().zip(&columns[1]))
            .filter_map(|pair| match pair {
                (table::Cell::Text(id), table::Cell::Text(status)) => {
                    Some((id.clone(), status.clone()))
                }
                _ => None,
            })
            .collect();
        Ok(RunStatuses { runs })
    }

    /// The runs of `status`.
    fn with(&self, status: Status) -> HashSet<&str> {
        (self.runs.iter())
            .filter(|(_, s)| *s == status.as_str())
            .map(|(id, _)| id.as_str())
            .collect()
    }
}

/// Per run, the raw and the stated criterion's values, folded row by row in the `safety`
/// table's order (the same maxima as over the run's rows at once), so that the safety rows of
/// every run are not held at the same time.
fn criterion_values(tables_dir: &Path) -> Result<HashMap<String, [Option<f64>; 2]>, PipelineError> {
    let mut values: HashMap<String, [Option<f64>; 2]> = HashMap::new();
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
    Ok(values)
}

/// The critical wind curve and the probability tables (`overturning_probability`,
/// `fragility`) under both criteria, written into `tables_dir`.
fn critical_tables(
    folder: &RunFolder,
    points: &CriterionPoints<'_>,
    tables_dir: &Path,
) -> Result<Vec<PathBuf>, PipelineError> {
    let plan = folder.plan();
    let criterion = &folder.analysis_options().safety;
    let mut rows: Vec<CriticalWindRow> = Vec::new();
    let mut probability_rows = Vec::new();
    let mut fragility_rows = Vec::new();
    for (columns, points) in [
        (CriterionColumns::of("stated", criterion), &points.stated),
        (
            CriterionColumns::of("raw", &SafetyCriterion::raw()),
            &points.raw,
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
    let files = folder.file_context(plan.group_parameter_block()?);
    Ok(vec![
        write_sweep_table(tables_dir, &probability_rows, &files)?,
        write_sweep_table(tables_dir, &fragility_rows, &files)?,
        write_sweep_table(tables_dir, &rows, &files)?,
    ])
}
