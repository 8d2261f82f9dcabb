//! The simulate and analyze stages over the runs of a sweep (or a shard), in parallel, resumable.
//!
//! Each run is one unit of work in a rayon pool of `jobs` threads (`run_one`): simulate (unless
//! its log is already there with the planned configuration hash), analyze at once (from its
//! temporary file while it is synced), write its seven table parts, then its completion marker.
//! Memory is bounded by one run per thread. A run whose marker matches (configuration hash,
//! analysis hash) is skipped; a failed run (simulator error) is a `failed` row in `runs` and the
//! sweep goes on. Every file is written atomically, so a process killed at any moment leaves
//! only complete files or temporaries, and the next run redoes exactly the unfinished runs.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use crate::pipeline::error::PipelineError;
use crate::pipeline::folder::lock::DirLock;
use crate::pipeline::folder::manifest::Prehashed;
use crate::pipeline::folder::plan_json::PlanJson;
use crate::pipeline::layout::Layout;
use crate::pipeline::plan::SweepPlan;
use crate::pipeline::runs::run_one::{Context, RunResult};
use crate::pipeline::shard::Shard;
use crate::pipeline::spec::format::Pipeline;
use crate::pipeline::spec::keys::WIND_KEY;
use crate::progress::PhaseSeconds;
use crate::progress::{Progress, Stage};
use crate::table::FileContext;

use crate::pipeline::files::write_if_changed;
use crate::pipeline::folder::plan_file::{PlanFile, analysis_options, analysis_sha256};
use crate::pipeline::runs::parallel::{run_parallel, run_parameter_block};
use crate::pipeline::runs::run_one::Stages;

/// How to run a sweep.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Worker threads (a rayon pool of this size).
    pub jobs: usize,
    /// The shard to run.
    pub shard: Shard,
    /// The stages.
    pub stages: Stages,
    /// Simulate again the runs whose marker says `failed`.
    pub retry_failed: bool,
    /// Only the runs whose parameters have these values (`key`, value text), all of them.
    pub only: Vec<(String, String)>,
    /// Into a folder that holds another plan: remove that plan's files first (else refused).
    pub replace: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            jobs: 1,
            shard: Shard::ALL,
            stages: Stages::ALL,
            retry_failed: false,
            only: Vec::new(),
            replace: false,
        }
    }
}

/// One failed run in the summary.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct FailedRun {
    /// Its id.
    pub run_id: String,
    /// Its parameters.
    pub parameters: BTreeMap<String, String>,
    /// The error.
    pub error: String,
}

/// What a sweep did (`--json` prints it).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SweepSummary {
    /// The pipeline's name.
    pub pipeline: String,
    /// The output folder.
    pub out_dir: String,
    /// The shard, `K/N`.
    pub shard: String,
    /// The stages run.
    pub stages: Stages,
    /// Worker threads.
    pub jobs: usize,
    /// Runs in the plan.
    pub runs_planned: usize,
    /// Runs selected (shard, --only).
    pub runs_selected: usize,
    /// Selected runs that are ok.
    pub ok: usize,
    /// Selected runs whose vehicle overturned (an outcome, not a failure: no log, counted with
    /// LTR = 1 by the sweep tables).
    pub overturned: usize,
    /// Selected runs that failed (or are partial).
    pub failed: usize,
    /// Selected runs not analysed (the analyze stage was not selected, or no log).
    pub pending: usize,
    /// Runs simulated by this invocation.
    pub simulated: usize,
    /// Runs analysed by this invocation.
    pub analysed: usize,
    /// Runs found complete and skipped.
    pub skipped: usize,
    /// The failed runs.
    pub failed_runs: Vec<FailedRun>,
    /// Seconds per stage (simulate and analyze share their time: they run per run).
    pub seconds: BTreeMap<String, f64>,
    /// The runs' phases (wind field, integration, log, analysis, ...), thread seconds summed
    /// over the runs of this invocation: where `simulate+analyze` went.
    pub phases_s: PhaseSeconds,
    /// Seconds in all.
    pub elapsed_s: f64,
    /// Where the outputs are.
    pub outputs: BTreeMap<String, String>,
    /// Things to know (aggregate left for later, ...).
    pub notes: Vec<String>,
}

/// Runs a pipeline's sweep (or shard) into `dir`.
pub fn run_sweep(
    p: &Pipeline,
    dir: &Path,
    o: &RunOptions,
    progress: &dyn Progress,
) -> Result<SweepSummary, PipelineError> {
    let t0 = Instant::now();
    let layout = Layout::new(dir);
    let lock = DirLock::acquire(&layout.lock(Some(&o.shard)))?;
    let mut seconds = BTreeMap::new();
    let t = Instant::now();
    let plan = SweepPlan::new(p)?;
    crate::pipeline::plan::select::check_only(&plan, &o.only)?;
    seconds.insert("plan".to_string(), t.elapsed().as_secs_f64());
    let t = Instant::now();
    let plan_json = PlanJson::new(&plan, crate::pipeline::layout::INPUT_LIMITS_DIR);
    let scan = plan_json.scan(&layout.plan())?;
    let plan_sha256 = scan.sha256.clone();
    // The same bytes are the same plan: nothing to check, nothing to write.
    let replaced = if scan.unchanged {
        None
    } else {
        crate::pipeline::folder::check_plan(&layout, &plan, &plan_sha256, o.replace)?
    };
    crate::pipeline::folder::write_inputs(&layout, &p.inputs)?;
    write_if_changed(&layout.pipeline(), p.effective_toml.as_bytes())?;
    if !scan.unchanged {
        plan_json.write(&layout.plan())?;
    }
    seconds.insert("plan.json".to_string(), t.elapsed().as_secs_f64());
    let t = Instant::now();
    let mut runs = crate::pipeline::plan::select::selected(&plan, o.shard, &o.only);
    let files = FileContext {
        parameters: run_parameter_block(&plan, &runs)?,
        provenance: crate::pipeline::folder::plan_file::provenance(&p.name, &plan_sha256),
    };
    // Execution order (not the table order): the runs sharing a wind field (the same run seed,
    // basic wind speed and swept `wind.*` settings: any vehicle, lane, direction of travel or
    // speed) one after another, in the plan order of the first of each, so that a worker
    // generates each field once while the simulator keeps it in its cache.
    let field_axes: Vec<usize> = (p.axes.iter().enumerate())
        .filter(|(_, a)| a.key == WIND_KEY || a.key.starts_with("wind."))
        .map(|(i, _)| i)
        .collect();
    let mut first: BTreeMap<(u64, Vec<usize>), usize> = BTreeMap::new();
    let mut keyed: Vec<(usize, usize)> = runs
        .iter()
        .map(|&index| {
            let choice = plan.choice(index);
            let key = (
                plan.seed(index),
                field_axes.iter().map(|&a| choice[a]).collect(),
            );
            (*first.entry(key).or_insert(index), index)
        })
        .collect();
    keyed.sort_unstable();
    // A group (the runs of one wind field) is one work item: a worker runs it whole, and an
    // idle worker takes the next group (a sweep's groups differ in cost: overturned runs stop
    // early), so neither worker waits while the other has groups left.
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, &(first, index)) in keyed.iter().enumerate() {
        if i == 0 || keyed[i - 1].0 != first {
            groups.push(Vec::new());
        }
        groups.last_mut().expect("pushed").push(index);
    }
    runs = keyed.into_iter().map(|(_, index)| index).collect();
    // The analysis reads the folder's copies of the limit curves (the plan's inputs).
    let options = analysis_options(
        &p.analysis,
        Some(&layout.dir.join(crate::pipeline::layout::INPUT_LIMITS_DIR)),
    );
    let analysis_sha = analysis_sha256(&options);
    seconds.insert("select".to_string(), t.elapsed().as_secs_f64());
    let ctx = Context {
        plan: &plan,
        layout: &layout,
        files: &files,
        options: &options,
        analysis_sha256: &analysis_sha,
        stages: o.stages,
        retry_failed: o.retry_failed,
        keep_logs: p.output.keep_logs,
        progress,
    };
    let mut summary = SweepSummary {
        pipeline: p.name.clone(),
        out_dir: dir.display().to_string(),
        shard: o.shard.to_string(),
        stages: o.stages,
        jobs: o.jobs,
        runs_planned: plan.len(),
        runs_selected: runs.len(),
        ok: 0,
        overturned: 0,
        failed: 0,
        pending: 0,
        simulated: 0,
        analysed: 0,
        skipped: 0,
        failed_runs: Vec::new(),
        seconds,
        phases_s: PhaseSeconds::default(),
        elapsed_s: 0.0,
        outputs: BTreeMap::new(),
        notes: replaced.into_iter().collect(),
    };
    if o.stages.simulate || o.stages.analyze {
        let t = Instant::now();
        let results = run_parallel(&groups, &ctx, o.jobs)?;
        let mut done: Vec<(usize, &RunResult)> = runs.iter().copied().zip(&results).collect();
        done.sort_by_key(|(index, _)| *index);
        for (index, r) in done {
            summary.simulated += usize::from(r.simulated);
            summary.analysed += usize::from(r.analysed);
            summary.skipped += usize::from(r.skipped);
            summary.phases_s.add(&r.phases);
            match r.status.as_deref() {
                Some("ok") => summary.ok += 1,
                Some("overturned") => summary.overturned += 1,
                Some(_) => {
                    summary.failed += 1;
                    summary.failed_runs.push(FailedRun {
                        run_id: plan.run_id(index),
                        parameters: plan.parameter_texts(index),
                        error: r.error.clone().unwrap_or_default(),
                    });
                }
                None => summary.pending += 1,
            }
        }
        summary
            .seconds
            .insert("simulate+analyze".into(), t.elapsed().as_secs_f64());
    }
    summary
        .outputs
        .insert("logs".into(), layout.logs().display().to_string());
    summary
        .outputs
        .insert("parts".into(), layout.parts().display().to_string());
    if o.stages.aggregate || o.stages.report {
        // The sweep tables need every shard: a shard's aggregate takes the folder's main lock.
        let _main = if o.shard.is_all() {
            None
        } else {
            Some(DirLock::acquire(&layout.lock(None))?)
        };
        // The logs (most of the manifest's bytes) are hashed on a thread of their own while
        // the aggregate and the report run, which use one core; a failed stage stops it.
        let stop = std::sync::atomic::AtomicBool::new(false);
        let prehashed = std::thread::scope(|scope| {
            let logs = scope.spawn(|| Prehashed::files_under(&layout, "logs", &stop));
            let done = tables_and_report(dir, &layout, o.stages, progress, &mut summary);
            if done.is_err() {
                stop.store(true, std::sync::atomic::Ordering::Relaxed);
            }
            let prehashed = logs.join().expect("hashing files does not panic");
            done.map(|()| prehashed)
        })?;
        write_manifest_timed(&layout, &prehashed, &mut summary)?;
    } else if !o.shard.is_all() {
        summary.notes.push(format!(
            "shard {}: run `wvbi aggregate {}` and `wvbi report {}` once every shard is done",
            o.shard,
            dir.display(),
            dir.display()
        ));
    } else {
        write_manifest_timed(&layout, &Prehashed::default(), &mut summary)?;
    }
    drop(lock);
    summary.elapsed_s = t0.elapsed().as_secs_f64();
    Ok(summary)
}

/// The aggregate and report stages of `run_sweep` that `stages` asks for.
fn tables_and_report(
    dir: &Path,
    layout: &Layout,
    stages: Stages,
    progress: &dyn Progress,
    summary: &mut SweepSummary,
) -> Result<(), PipelineError> {
    if stages.aggregate {
        let t = Instant::now();
        let a = crate::pipeline::tables::aggregate::aggregate(dir, false, progress)?;
        summary
            .seconds
            .insert("aggregate".into(), t.elapsed().as_secs_f64());
        summary
            .outputs
            .insert("tables".into(), layout.tables().display().to_string());
        summary.notes.extend(a.notes);
    }
    if stages.report {
        let t = Instant::now();
        let plan = PlanFile::read(layout)?;
        progress.start(Stage::Report, crate::report::FIGURE_COUNT, 0);
        let r = crate::report::report(dir, &plan.axes, &plan.report, progress)?;
        progress.finish(Stage::Report);
        summary
            .seconds
            .insert("report".into(), t.elapsed().as_secs_f64());
        summary
            .outputs
            .insert("report".into(), r.index.display().to_string());
        summary.notes.extend(r.notes);
    }
    Ok(())
}

/// Writes the folder's manifest, with its path and seconds in the summary.
fn write_manifest_timed(
    layout: &Layout,
    pre: &Prehashed,
    summary: &mut SweepSummary,
) -> Result<(), PipelineError> {
    let t = Instant::now();
    let m = crate::pipeline::folder::manifest::write_manifest_with(layout, pre)?;
    summary
        .seconds
        .insert("manifest".into(), t.elapsed().as_secs_f64());
    summary
        .outputs
        .insert("manifest".into(), m.display().to_string());
    Ok(())
}

/// `wvbi simulate`: plan and simulate the selected runs (logs only).
pub fn simulate_only(
    p: &Pipeline,
    dir: &Path,
    o: &RunOptions,
    progress: &dyn Progress,
) -> Result<SweepSummary, PipelineError> {
    let o = RunOptions {
        stages: Stages {
            simulate: true,
            analyze: false,
            aggregate: false,
            report: false,
        },
        ..o.clone()
    };
    run_sweep(p, dir, &o, progress)
}
