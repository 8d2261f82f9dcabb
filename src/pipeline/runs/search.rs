//! The root search of the critical wind (`[critical_search]`, `spec::search`): for every
//! configuration (a combination of the sweep's axes but the basic wind speed) of this shard,
//! `crate::sensitivity::find_crossing` on the basic wind speed, each evaluation a run of the
//! configuration's first grid run with the speed changed and its run seed kept (common random
//! numbers), simulated and analysed as any run, its criterion the run's (`aggregate`'s rule: an
//! overturned run reaches every threshold up to 1).
//!
//! Files (resumable, deterministic): `DIR/search/points/<run id>.json`, one per evaluated run
//! (its speed, criterion or failure, and what judged it: the analysis options' sha256, the
//! criterion, the threshold), written when the run is done, so a killed sweep re-simulates
//! nothing it finished and a changed analysis judges again; `DIR/search/<template run id>.json`, the configuration's
//! result ([`SearchResult`], with the search's settings: other settings search again), which `tables::search` turns into the table `critical_search`.
//! The search's logs are temporary (`DIR/search/logs/`, removed once analysed).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::analysis::AnalysisOptions;
use crate::analysis::safety::{max_abs_ltr, stated_value};
use crate::pipeline::error::PipelineError;
use crate::pipeline::files::write_if_changed;
use crate::pipeline::layout::Layout;
use crate::pipeline::plan::SweepPlan;
use crate::pipeline::shard::Shard;
use crate::pipeline::spec::keys::WIND_KEY;
use crate::pipeline::spec::search::RawSearch;
use crate::progress::Progress;
use crate::sensitivity::{RootOutcome, RootSearch, find_crossing};

/// The folder of the search's files.
pub const SEARCH_DIR: &str = "search";

/// One evaluated run.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
struct Point {
    /// What judged it ([`judge_key`]): a point judged otherwise is evaluated again.
    judged_by: String,
    basic_wind_speed_mps: f64,
    /// The criterion's value, or why the run gave none.
    criterion: Result<f64, String>,
}

/// A configuration's search, as `DIR/search/<template run id>.json` keeps it.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct SearchResult {
    /// The search's settings and judge ([`search_key`]): a result of other settings is
    /// searched again.
    pub searched_by: String,
    /// The configuration's first grid run.
    pub template_run_id: String,
    /// Every run: (basic wind speed, criterion), in order.
    pub points: Vec<(f64, f64)>,
    /// `converged`, `exhausted`, `at_or_below_low`, `no_crossing` or `failed`.
    pub status: String,
    /// The bracket's ends (speed, criterion).
    pub lower: Option<(f64, f64)>,
    /// See `lower`.
    pub upper: Option<(f64, f64)>,
    /// The critical basic wind speed.
    pub crossing: Option<f64>,
    /// A failed run's message, else empty.
    pub note: String,
}

/// The plan indices of the configurations' first grid runs (their wind axis at its first
/// value), in plan order.
pub fn templates(plan: &SweepPlan) -> Vec<usize> {
    let axes = &plan.pipeline().axes;
    let wind = axes
        .iter()
        .position(|a| a.key == WIND_KEY)
        .expect("a pipeline has a wind axis");
    let mut choice = vec![0usize; axes.len()];
    let mut out = Vec::new();
    loop {
        out.push(plan.index_of(&choice));
        // The next combination of the other axes (mixed radix, the last fastest).
        let mut k = axes.len();
        loop {
            if k == 0 {
                return out;
            }
            k -= 1;
            if k == wind {
                continue;
            }
            choice[k] += 1;
            if choice[k] < axes[k].values.len() {
                break;
            }
            choice[k] = 0;
        }
    }
}

/// What a search run's criterion depends on besides its configuration: the analysis (its
/// options' sha256), the criterion and the threshold.
fn judge_key(options: &AnalysisOptions, criterion: &str, threshold: f64) -> String {
    format!(
        "analysis {} criterion {criterion} threshold {threshold}",
        crate::pipeline::folder::plan_file::analysis_sha256(options)
    )
}

/// What a configuration's result depends on besides its template run: the judge and the
/// search's settings.
fn search_key(judge: &str, spec: &RawSearch) -> String {
    format!(
        "{judge} search {}",
        serde_json::to_string(spec).expect("the settings serialise")
    )
}

/// Whether a configuration has a result of these settings.
fn has_result(layout: &Layout, template_run_id: &str, key: &str) -> bool {
    std::fs::read_to_string(result_path(layout, template_run_id))
        .ok()
        .and_then(|t| serde_json::from_str::<SearchResult>(&t).ok())
        .is_some_and(|r| r.searched_by == key)
}

/// The path of a configuration's result.
pub fn result_path(layout: &Layout, template_run_id: &str) -> PathBuf {
    layout
        .dir
        .join(SEARCH_DIR)
        .join(format!("{template_run_id}.json"))
}

/// The search settings of `[critical_search]` at `threshold`.
pub fn root_search(s: &RawSearch, threshold: f64) -> RootSearch {
    RootSearch {
        low: s.low_mps,
        high: s.high_mps,
        tolerance: s.tolerance_mps,
        threshold,
        max_evaluations: s.max_runs,
    }
}

/// Runs the searches of this shard's configurations that `only` selects (its `--only` on the
/// basic wind speed left out) and that have no result, in parallel on `jobs` threads; the
/// number searched.
pub(crate) fn run_searches(
    plan: &SweepPlan,
    layout: &Layout,
    (shard, only): (Shard, &[(String, String)]),
    jobs: usize,
    options: &AnalysisOptions,
    progress: &dyn Progress,
) -> Result<usize, PipelineError> {
    use rayon::prelude::*;
    let p = plan.pipeline();
    let Some(spec) = &p.critical_search else {
        return Ok(0);
    };
    let threshold = p.thresholds[0];
    let judge = judge_key(options, &spec.criterion, threshold);
    let key = search_key(&judge, spec);
    let selected = crate::pipeline::plan::select::selects_except(plan, only, WIND_KEY);
    let todo: Vec<usize> = (templates(plan).into_iter().enumerate())
        .filter(|(g, _)| shard.owns(*g))
        .map(|(_, index)| index)
        .filter(|&index| selected(index))
        .filter(|&index| !has_result(layout, &plan.run_id(index), &key))
        .collect();
    for dir in ["points", "logs"] {
        let d = layout.dir.join(SEARCH_DIR).join(dir);
        std::fs::create_dir_all(&d).map_err(|source| PipelineError::Io { path: d, source })?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| PipelineError::Plan(format!("cannot start {jobs} worker threads: {e}")))?;
    let search = root_search(spec, threshold);
    let results: Vec<Result<(), PipelineError>> = pool.install(|| {
        (todo.par_iter().with_max_len(1))
            .map(|&index| {
                let r = search_one(plan, layout, index, &search, spec, options, (&judge, &key))?;
                progress.message(&format!(
                    "critical search: run {} ({}): {} after {} runs",
                    plan.run_id(index),
                    plan.combination(index),
                    r.status,
                    r.points.len()
                ));
                Ok(())
            })
            .collect()
    });
    results.into_iter().collect::<Result<Vec<()>, _>>()?;
    Ok(todo.len())
}

/// One configuration's search, its result written.
fn search_one(
    plan: &SweepPlan,
    layout: &Layout,
    index: usize,
    search: &RootSearch,
    spec: &RawSearch,
    options: &AnalysisOptions,
    (judge, key): (&str, &str),
) -> Result<SearchResult, PipelineError> {
    let template = plan.config(index);
    let mut io_error = None;
    let trace = find_crossing(search, |u| {
        let mut config = template.clone();
        config.basic_wind_speed_mps = u;
        config
            .parameters
            .insert(WIND_KEY.into(), toml::Value::Float(u));
        match evaluate(
            layout,
            &config,
            (&spec.criterion, judge),
            search.threshold,
            options,
        ) {
            Ok(c) => c,
            Err(e) => {
                let m = crate::error_text(&e);
                io_error = Some(e);
                Err(m)
            }
        }
    });
    if let Some(e) = io_error {
        return Err(e);
    }
    let (status, note) = match &trace.outcome {
        RootOutcome::Converged => ("converged", String::new()),
        RootOutcome::Exhausted => (
            "exhausted",
            format!("max_runs = {} reached before the tolerance", spec.max_runs),
        ),
        RootOutcome::AtOrBelowLow => (
            "at_or_below_low",
            format!(
                "the criterion reaches the threshold at low_mps = {}",
                spec.low_mps
            ),
        ),
        RootOutcome::NoCrossing => (
            "no_crossing",
            format!(
                "the bracket [{}, {}] m/s holds no crossing: the criterion stays below the threshold",
                spec.low_mps, spec.high_mps
            ),
        ),
        RootOutcome::Failed { at, message } => {
            ("failed", format!("the run at {at} m/s: {message}"))
        }
    };
    let result = SearchResult {
        searched_by: key.to_string(),
        template_run_id: plan.run_id(index),
        points: trace.points.clone(),
        status: status.into(),
        lower: trace.lower,
        upper: trace.upper,
        crossing: trace.crossing(search.threshold),
        note,
    };
    let path = result_path(layout, &result.template_run_id);
    let text = serde_json::to_string_pretty(&result).expect("a result serialises");
    write_if_changed(&path, text.as_bytes())?;
    Ok(result)
}

/// The criterion of one search run: from its point file, else simulated and analysed. An
/// `Ok(Err)` is the run's failure (an outcome the search reports); an `Err` stops the sweep
/// (the disk).
fn evaluate(
    layout: &Layout,
    config: &crate::simulate::RunConfig,
    (criterion, judge): (&str, &str),
    threshold: f64,
    options: &AnalysisOptions,
) -> Result<Result<f64, String>, PipelineError> {
    let run_id = config.run_id();
    let point_path = layout
        .dir
        .join(SEARCH_DIR)
        .join("points")
        .join(format!("{run_id}.json"));
    if let Ok(text) = std::fs::read_to_string(&point_path)
        && let Ok(p) = serde_json::from_str::<Point>(&text)
        && p.judged_by == judge
    {
        return Ok(p.criterion);
    }
    let log = layout
        .dir
        .join(SEARCH_DIR)
        .join("logs")
        .join(format!("{run_id}.mcap"));
    let value = simulate_and_judge(config, &log, criterion, threshold, options)?;
    remove(&log)?;
    let point = Point {
        judged_by: judge.to_string(),
        basic_wind_speed_mps: config.basic_wind_speed_mps,
        criterion: value.clone(),
    };
    let text = serde_json::to_string_pretty(&point).expect("a point serialises");
    write_if_changed(&point_path, text.as_bytes())?;
    Ok(value)
}

fn remove(path: &Path) -> Result<(), PipelineError> {
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(source) => Err(PipelineError::Io {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// Simulates a run into `log` and takes its criterion (an overturned vehicle reaches every
/// threshold up to 1).
fn simulate_and_judge(
    config: &crate::simulate::RunConfig,
    log: &Path,
    criterion: &str,
    threshold: f64,
    options: &AnalysisOptions,
) -> Result<Result<f64, String>, PipelineError> {
    use crate::simulate::SimulateError;
    match crate::simulate::simulate_run(config, log) {
        Ok(_) => {}
        Err(e) if matches!(&e, SimulateError::Log(l) if l.is_io()) => {
            return Err(PipelineError::Simulate(e));
        }
        Err(e) if e.vehicle_overturned() => return Ok(Ok(threshold.max(1.0))),
        Err(e) => return Ok(Err(format!("simulate: {}", crate::error_text(&e)))),
    }
    let tables = crate::analysis::analyze_log(log, None, options);
    if let Some(r) = tables.runs.first()
        && r.status != "ok"
    {
        return Ok(Err(format!(
            "analyze: {}",
            r.error.clone().unwrap_or_else(|| r.status.clone())
        )));
    }
    let value = if criterion == "raw" {
        max_abs_ltr(tables.safety.iter(), "any")
    } else {
        stated_value(tables.safety.iter())
    };
    Ok(value.ok_or_else(|| "analyze: the run has no load transfer ratio".to_string()))
}
