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
use crate::progress::PhaseSeconds;
use crate::progress::{Progress, Stage};
use crate::table::FileContext;

use crate::pipeline::files::write_if_changed;
use crate::pipeline::folder::RunFolder;
use crate::pipeline::folder::manifest::write_manifest_of;
use crate::pipeline::folder::plan_file::{analysis_options, analysis_sha256};
use crate::pipeline::runs::parallel::{field_groups, run_parallel, run_parameter_block};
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

impl SweepSummary {
    /// The summary before any run: the sweep's identity and the seconds of its planning.
    fn new(
        p: &Pipeline,
        dir: &Path,
        o: &RunOptions,
        runs_planned: usize,
        runs_selected: usize,
        seconds: BTreeMap<String, f64>,
    ) -> SweepSummary {
        SweepSummary {
            pipeline: p.name.clone(),
            out_dir: dir.display().to_string(),
            shard: o.shard.to_string(),
            stages: o.stages,
            jobs: o.jobs,
            runs_planned,
            runs_selected,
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
            notes: Vec::new(),
        }
    }

    /// Counts the runs' results (`results` in the order of the groups' runs), in plan order.
    fn count_runs(&mut self, plan: &SweepPlan, groups: &[Vec<usize>], results: &[RunResult]) {
        let order = groups.iter().flatten().copied();
        let mut done: Vec<(usize, &RunResult)> = order.zip(results).collect();
        done.sort_by_key(|(index, _)| *index);
        for (index, r) in done {
            self.simulated += usize::from(r.simulated);
            self.analysed += usize::from(r.analysed);
            self.skipped += usize::from(r.skipped);
            self.phases_s.add(&r.phases);
            match r.status.as_deref() {
                Some("ok") => self.ok += 1,
                Some("overturned") => self.overturned += 1,
                Some(_) => {
                    self.failed += 1;
                    self.failed_runs.push(FailedRun {
                        run_id: plan.run_id(index),
                        parameters: plan.parameter_texts(index),
                        error: r.error.clone().unwrap_or_default(),
                    });
                }
                None => self.pending += 1,
            }
        }
    }

    /// The manifest written at `path`, its writing started at `started`.
    fn manifest_written(&mut self, path: &Path, started: Instant) {
        (self.seconds).insert("manifest".into(), started.elapsed().as_secs_f64());
        (self.outputs).insert("manifest".into(), path.display().to_string());
    }
}

/// Runs a pipeline's sweep (or shard) into `dir`: plan, the run folder, the runs (simulate and
/// analyze), then the sweep tables, the report and the manifest.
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
    let (plan_sha256, replaced) = prepare_folder(p, &plan, &layout, o.replace)?;
    seconds.insert("plan.json".to_string(), t.elapsed().as_secs_f64());
    let t = Instant::now();
    let work = Work::select(p, &plan, &layout, o, &plan_sha256)?;
    seconds.insert("select".to_string(), t.elapsed().as_secs_f64());
    let mut summary = SweepSummary::new(p, dir, o, plan.len(), work.runs, seconds);
    summary.notes.extend(replaced);
    if o.stages.simulate || o.stages.analyze {
        let ctx = Context {
            plan: &plan,
            layout: &layout,
            files: &work.files,
            options: &work.options,
            modes: &crate::pipeline::runs::modes::ModeTable::new(
                &p.bridge.file,
                &p.bridge.text,
                &work.options.modes,
            )?,
            analysis_sha256: &work.analysis_sha256,
            stages: o.stages,
            retry_failed: o.retry_failed,
            keep_logs: p.output.keep_logs,
            progress,
        };
        let t = Instant::now();
        let results = run_parallel(&work.groups, &ctx, o.jobs)?;
        summary.count_runs(&plan, &work.groups, &results);
        (summary.seconds).insert("simulate+analyze".into(), t.elapsed().as_secs_f64());
        if o.stages.simulate && o.stages.analyze {
            let t = Instant::now();
            let searched = crate::pipeline::runs::search::run_searches(
                &plan,
                &layout,
                (o.shard, &o.only),
                o.jobs,
                &work.options,
                progress,
            )?;
            if searched > 0 {
                (summary.seconds).insert("critical search".into(), t.elapsed().as_secs_f64());
            }
        }
    }
    for (name, path) in [("logs", layout.logs()), ("parts", layout.parts())] {
        (summary.outputs).insert(name.into(), path.display().to_string());
    }
    if o.stages.aggregate || o.stages.report {
        // The sweep tables need every shard: a shard's aggregate takes the folder's main lock.
        let _main = if o.shard.is_all() {
            None
        } else {
            Some(DirLock::acquire(&layout.lock(None))?)
        };
        tables_report_and_manifest(&layout, o.stages, progress, &mut summary)?;
    } else if !o.shard.is_all() {
        summary.notes.push(format!(
            "shard {}: run `wvbi aggregate {}` and `wvbi report {}` once every shard is done",
            o.shard,
            dir.display(),
            dir.display()
        ));
    } else {
        let t = Instant::now();
        let m = write_manifest_of(&layout, &p.name, &plan_sha256, &Prehashed::default())?;
        summary.manifest_written(&m, t);
    }
    drop(lock);
    summary.elapsed_s = t0.elapsed().as_secs_f64();
    Ok(summary)
}

/// The selected runs' work: their groups in execution order, the file context of their parts
/// and the analysis they run.
struct Work {
    /// How many runs are selected.
    runs: usize,
    groups: Vec<Vec<usize>>,
    files: FileContext,
    options: crate::analysis::AnalysisOptions,
    analysis_sha256: String,
}

impl Work {
    /// The runs of the shard and `--only`, grouped by wind field.
    fn select(
        p: &Pipeline,
        plan: &SweepPlan,
        layout: &Layout,
        o: &RunOptions,
        plan_sha256: &str,
    ) -> Result<Work, PipelineError> {
        let selected = crate::pipeline::plan::select::selected(plan, o.shard, &o.only);
        let files = FileContext {
            parameters: run_parameter_block(plan, &selected)?,
            provenance: crate::pipeline::folder::plan_file::provenance(&p.name, plan_sha256),
        };
        // The analysis reads the folder's copies of the limit curves (the plan's inputs).
        let options = analysis_options(
            &p.analysis,
            &layout.dir,
            Some(&layout.dir.join(crate::pipeline::layout::INPUT_LIMITS_DIR)),
        );
        Ok(Work {
            runs: selected.len(),
            groups: field_groups(p, plan, &selected),
            files,
            analysis_sha256: analysis_sha256(&options),
            options,
        })
    }
}

/// The run folder for a plan: refuses another plan (unless `replace`), writes the copies of
/// the inputs, `pipeline.toml` and `plan.json` (each only when it changed); the plan's sha256
/// and the note of what `replace` removed.
fn prepare_folder(
    p: &Pipeline,
    plan: &SweepPlan,
    layout: &Layout,
    replace: bool,
) -> Result<(String, Option<String>), PipelineError> {
    let plan_json = PlanJson::new(plan, crate::pipeline::layout::INPUT_LIMITS_DIR);
    let scan = plan_json.scan(&layout.plan())?;
    // The same bytes are the same plan: nothing to check, nothing to write.
    let replaced = if scan.unchanged {
        None
    } else {
        crate::pipeline::folder::check_plan(layout, plan, &scan.sha256, replace)?
    };
    crate::pipeline::folder::write_inputs(layout, &p.inputs)?;
    write_if_changed(&layout.pipeline(), p.effective_toml.as_bytes())?;
    if !scan.unchanged {
        plan_json.write(&layout.plan())?;
    }
    Ok((scan.sha256, replaced))
}

/// The aggregate and report stages that `stages` asks for, on the run folder opened once, then
/// its manifest. The logs (most of the manifest's bytes) are hashed on a thread of their own
/// while the aggregate and the report run, which use one core; a failed stage stops it.
fn tables_report_and_manifest(
    layout: &Layout,
    stages: Stages,
    progress: &dyn Progress,
    summary: &mut SweepSummary,
) -> Result<(), PipelineError> {
    let folder = RunFolder::open(&layout.dir)?;
    let stop = std::sync::atomic::AtomicBool::new(false);
    let prehashed = std::thread::scope(|scope| {
        let logs = scope.spawn(|| Prehashed::files_under(layout, "logs", &stop));
        let done = tables_and_report(&folder, stages, progress, summary);
        if done.is_err() {
            stop.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        let prehashed = logs.join().expect("hashing files does not panic");
        done.map(|()| prehashed)
    })?;
    let t = Instant::now();
    let m = folder.write_manifest(&prehashed)?;
    summary.manifest_written(&m, t);
    Ok(())
}

/// The aggregate and report stages of `run_sweep` that `stages` asks for.
fn tables_and_report(
    folder: &RunFolder,
    stages: Stages,
    progress: &dyn Progress,
    summary: &mut SweepSummary,
) -> Result<(), PipelineError> {
    if stages.aggregate {
        let t = Instant::now();
        let a = crate::pipeline::tables::aggregate::aggregate(folder, false, progress)?;
        summary
            .seconds
            .insert("aggregate".into(), t.elapsed().as_secs_f64());
        summary.outputs.insert(
            "tables".into(),
            folder.layout().tables().display().to_string(),
        );
        summary.notes.extend(a.notes);
    }
    if stages.report {
        let t = Instant::now();
        let r = report(folder, progress)?;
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

/// The report stage on a run folder: the figures of its plan's `[report]` from its sweep
/// tables.
pub fn report(
    folder: &RunFolder,
    progress: &dyn Progress,
) -> Result<crate::report::ReportSummary, PipelineError> {
    let plan = folder.plan();
    progress.start(Stage::Report, crate::report::FIGURE_COUNT, 0);
    let model = plan.model.clone().unwrap_or_default();
    let study = crate::report::Study {
        model: &model,
        ladder: &plan.ladder,
    };
    let r = crate::report::report(folder.dir(), &plan.axes, &plan.report, &study, progress)?;
    progress.finish(Stage::Report);
    Ok(r)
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
