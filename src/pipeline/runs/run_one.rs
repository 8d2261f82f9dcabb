//! One run of a sweep: simulate it unless its log is there, analyse it, write its parts and then
//! its marker (`stages` runs this over the runs, in parallel).
//!
//! A log just written is analysed from its temporary file while another thread syncs it (the
//! disk's wait, ~10 ms a log, overlaps the analysis instead of idling a core); it is renamed to
//! its final name once synced, before the parts and the marker, so a marker always stands for a
//! durable log.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use crate::analysis::{self, AnalysisOptions, Status, Tables};
use crate::log::run::sha256_hex;
use crate::log::{LogReader, UnsyncedLog};
use crate::pipeline::error::PipelineError;
use crate::pipeline::files::write_unsynced;
use crate::pipeline::folder::plan_file::Marker;
use crate::pipeline::layout::Layout;
use crate::pipeline::plan::{PlannedRun, SweepPlan};
use crate::pipeline::runs::modes::ModeTable;
use crate::pipeline::spec::settings::KeepLogs;
use crate::progress::{PhaseSeconds, lap_s};
use crate::progress::{Progress, Stage};
use crate::simulate::SimulateError;
use crate::table::{self, FileContext, RunParameterRow, RunRow};

/// Which stages to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Stages {
    /// Simulate runs without a valid log.
    pub simulate: bool,
    /// Analyze logs into per-run parts.
    pub analyze: bool,
    /// Build the sweep tables and the critical wind curve.
    pub aggregate: bool,
    /// Draw the figures.
    pub report: bool,
}

impl Stages {
    /// Every stage.
    pub const ALL: Stages = Stages {
        simulate: true,
        analyze: true,
        aggregate: true,
        report: true,
    };

    /// Parses `simulate,analyze,aggregate,report` (any subset).
    pub fn parse(text: &str) -> Result<Stages, String> {
        let mut s = Stages {
            simulate: false,
            analyze: false,
            aggregate: false,
            report: false,
        };
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            match part {
                "simulate" => s.simulate = true,
                "analyze" => s.analyze = true,
                "aggregate" => s.aggregate = true,
                "report" => s.report = true,
                other => {
                    return Err(format!(
                        "unknown stage `{other}`: expected simulate, analyze, aggregate, report"
                    ));
                }
            }
        }
        if s == (Stages {
            simulate: false,
            analyze: false,
            aggregate: false,
            report: false,
        }) {
            return Err("no stage given".into());
        }
        Ok(s)
    }
}

/// Whether a log is there and embeds the planned configuration.
fn log_matches(path: &Path, run_id: &str, config_sha256: &str) -> bool {
    let Ok(reader) = LogReader::open(path) else {
        return false;
    };
    if reader.truncation().is_some() {
        return false;
    }
    matches!(reader.run_record(), Some(Ok(r)) if r.config_sha256 == config_sha256 && r.run.run_id == run_id)
}

/// What happened to one run.
#[derive(Clone, Debug)]
pub(crate) struct RunResult {
    pub(crate) status: Option<String>,
    pub(crate) error: Option<String>,
    pub(crate) simulated: bool,
    pub(crate) analysed: bool,
    pub(crate) skipped: bool,
    /// The thread seconds of its phases.
    pub(crate) phases: PhaseSeconds,
}

pub(crate) struct Context<'a> {
    pub(crate) plan: &'a SweepPlan<'a>,
    pub(crate) layout: &'a Layout,
    pub(crate) files: &'a FileContext,
    pub(crate) options: &'a AnalysisOptions,
    /// The `modes` table's reference and targets.
    pub(crate) modes: &'a ModeTable,
    pub(crate) analysis_sha256: &'a str,
    pub(crate) stages: Stages,
    pub(crate) retry_failed: bool,
    pub(crate) keep_logs: KeepLogs,
    pub(crate) progress: &'a dyn Progress,
}

/// Why the simulator wrote no log: it failed, or the vehicle overturned (an outcome).
#[derive(Clone, Debug)]
struct NoLog {
    status: Status,
    message: String,
}

/// The tables of a run without a log: its `runs` row (failed: the message as `error`;
/// overturned: as `notes`) and its parameters.
fn no_log_tables(run: &PlannedRun, config_sha256: &str, why: &NoLog) -> Tables {
    let params = run.parameter_texts();
    let (error, notes) = match why.status {
        Status::Overturned => (None, Some(why.message.clone())),
        _ => (Some(why.message.clone()), None),
    };
    Tables {
        runs: vec![RunRow {
            run_id: run.run_id.clone(),
            log_path: Layout::log_record(&run.run_id),
            log_sha256: None,
            log_bytes: None,
            status: why.status.as_str().into(),
            error,
            notes,
            truncated: false,
            run_seed: Some(run.config.seed),
            solver: None,
            log_program_version: None,
            config_sha256: Some(config_sha256.to_string()),
            parameters_json: serde_json::to_string(&params).expect("strings serialise"),
            analysis_program_version: crate::PROGRAM_VERSION.into(),
        }],
        run_parameters: parameter_rows(&run.run_id, &params),
        ..Tables::default()
    }
}

/// A run's `run_parameters` rows from its parameters as text.
pub(crate) fn parameter_rows(
    run_id: &str,
    params: &BTreeMap<String, String>,
) -> Vec<RunParameterRow> {
    params
        .iter()
        .map(|(k, v)| RunParameterRow {
            run_id: run_id.to_string(),
            parameter: k.clone(),
            value: v.clone(),
            value_number: v.trim().parse::<f64>().ok(),
        })
        .collect()
}

pub(crate) fn write_parts(
    layout: &Layout,
    run_id: &str,
    t: &Tables,
    ctx: &FileContext,
) -> Result<(), PipelineError> {
    let p = |name: &str| layout.part(name, run_id);
    table::write_part_to(&p("runs"), &t.runs, ctx)?;
    table::write_part_to(&p("run_parameters"), &t.run_parameters, ctx)?;
    table::write_part_to(&p("comfort"), &t.comfort, ctx)?;
    table::write_part_to(&p("third_octave"), &t.third_octave, ctx)?;
    table::write_part_to(&p("peak_envelope"), &t.peak_envelope, ctx)?;
    table::write_part_to(&p("spectra"), &t.spectra, ctx)?;
    table::write_part_to(&p("safety"), &t.safety, ctx)?;
    table::write_part_to(&p("modes"), &t.modes, ctx)?;
    Ok(())
}

pub(crate) fn process(index: usize, ctx: &Context<'_>) -> Result<RunResult, PipelineError> {
    let (run_id, config_sha256) = (ctx.plan.run_id(index), ctx.plan.config_sha256(index));
    if let Some(m) = Marker::complete(ctx.layout, &run_id, &config_sha256, ctx.analysis_sha256)
        && !(ctx.retry_failed && m.status == Status::Failed.as_str())
    {
        ctx.progress.advance(Stage::Simulate, 1);
        ctx.progress.advance(Stage::Analyze, 1);
        return Ok(RunResult {
            status: Some(m.status),
            error: m.error,
            simulated: false,
            analysed: false,
            skipped: true,
            phases: PhaseSeconds::default(),
        });
    }
    // The run's configuration, resolved now; its hash must be the plan's.
    let run = ctx.plan.run(index);
    let resolved = sha256_hex(run.config.to_toml().as_bytes());
    if resolved != config_sha256 {
        return Err(PipelineError::Plan(format!(
            "run {index} ({run_id}): the planned configuration sha256 {config_sha256} is not that of its resolved run.toml ({resolved}): a planning bug, please report it"
        )));
    }
    let log = ctx.layout.log(&run.run_id);
    let mut phases = PhaseSeconds::default();
    let Some(sim) = simulate_one(ctx, &run, &log, &config_sha256, &mut phases)? else {
        // No log, and the simulate stage is not run.
        ctx.progress.advance(Stage::Simulate, 1);
        ctx.progress.advance(Stage::Analyze, 1);
        return Ok(RunResult {
            status: None,
            error: None,
            simulated: false,
            analysed: false,
            skipped: false,
            phases,
        });
    };
    ctx.progress.advance(Stage::Simulate, 1);
    let simulated = sim.simulated;
    if !ctx.stages.analyze {
        if let Some(p) = sim.pending {
            persist(p, &mut phases)?;
        }
        let status = sim.no_log.as_ref().map_or(Status::Ok, |n| n.status);
        if let Some(n) = sim.no_log.as_ref().filter(|n| n.status == Status::Failed) {
            ctx.progress
                .message(&format!("failed: run {}: {}", run.run_id, n.message));
        }
        return Ok(RunResult {
            status: Some(status.as_str().to_string()),
            error: sim.no_log.map(|n| n.message),
            simulated,
            analysed: false,
            skipped: false,
            phases,
        });
    }
    let (mut tables, log_bytes) = analyse_one(ctx, &run, &log, &config_sha256, sim, &mut phases)?;
    let mut clock = Instant::now();
    tables.modes = ctx.modes.rows(&run.run_id, &run.config.bridge.text);
    let row = tables.runs.first();
    let status = row.map_or(Status::Failed.as_str().to_string(), |r| r.status.clone());
    let error = row.and_then(|r| r.error.clone().or_else(|| r.notes.clone()));
    // The parts carry only their own run's row of the block (the same columns).
    let files = FileContext {
        parameters: ctx.files.parameters.only(&run.run_id),
        provenance: ctx.files.provenance.clone(),
    };
    write_parts(ctx.layout, &run.run_id, &tables, &files)?;
    let log_kept = ctx.keep_logs.keeps(&status);
    let marker = Marker {
        run_id: run.run_id.clone(),
        config_sha256,
        analysis_sha256: ctx.analysis_sha256.to_string(),
        status: status.clone(),
        log_bytes: log_bytes.filter(|_| log_kept),
        log_kept,
        error: error.clone(),
    };
    let marker_path = ctx.layout.marker(&run.run_id);
    write_unsynced(
        &marker_path,
        serde_json::to_string_pretty(&marker)
            .expect("a marker serialises")
            .as_bytes(),
    )?;
    if !log_kept {
        // After the marker: a kill in between leaves the log, which the next run keeps.
        match std::fs::remove_file(&log) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(source) => return Err(PipelineError::Io { path: log, source }),
        }
    }
    phases.parts += lap_s(&mut clock);
    ctx.progress.advance(Stage::Analyze, 1);
    if let Some(e) = &error {
        let what = if status == Status::Overturned.as_str() {
            "overturned"
        } else {
            "failed"
        };
        ctx.progress
            .message(&format!("{what}: run {}: {e}", run.run_id));
    }
    Ok(RunResult {
        status: Some(status),
        error,
        simulated,
        analysed: true,
        skipped: false,
        phases,
    })
}

/// What the simulate stage leaves for the analysis of one run.
struct Simulated {
    /// The run's outcome is known: a log was written, or the vehicle overturned.
    simulated: bool,
    /// The log just written, in its temporary file until it is synced and renamed.
    pending: Option<UnsyncedLog>,
    /// Why there is no log to analyse.
    no_log: Option<NoLog>,
}

/// Simulates a run unless its log is there; `None` when it is not and the stage is not run.
fn simulate_one(
    ctx: &Context<'_>,
    run: &PlannedRun,
    log: &Path,
    config_sha256: &str,
    phases: &mut PhaseSeconds,
) -> Result<Option<Simulated>, PipelineError> {
    let mut sim = Simulated {
        simulated: false,
        pending: None,
        no_log: None,
    };
    if log_matches(log, &run.run_id, config_sha256) {
        return Ok(Some(sim));
    }
    if !ctx.stages.simulate {
        return Ok(None);
    }
    std::fs::create_dir_all(ctx.layout.logs()).map_err(|source| PipelineError::Io {
        path: ctx.layout.logs(),
        source,
    })?;
    match crate::simulate::simulate_run_unsynced(&run.config, log, phases) {
        Ok((_, unsynced)) => {
            sim.simulated = true;
            if !log_matches(unsynced.temporary_path(), &run.run_id, config_sha256) {
                sim.no_log = Some(NoLog {
                    status: Status::Failed,
                    message: format!(
                        "simulate: the log written does not embed run id {} with configuration sha256 {config_sha256}",
                        run.run_id
                    ),
                });
            }
            sim.pending = Some(unsynced);
        }
        // A full disk or a read-only folder is not the run's failure: stop with the error
        // (no marker), so that the run is simulated again once the disk allows.
        Err(e) if matches!(&e, SimulateError::Log(l) if l.is_io()) => {
            return Err(PipelineError::Simulate(e));
        }
        Err(e) => {
            // An overturned vehicle is a simulated run (its outcome is known).
            sim.simulated = e.vehicle_overturned();
            sim.no_log = Some(NoLog {
                status: if e.vehicle_overturned() {
                    Status::Overturned
                } else {
                    Status::Failed
                },
                message: format!("simulate: {}", crate::error_text(&e)),
            });
        }
    }
    Ok(Some(sim))
}

/// Syncs a log just written and gives it its final name.
fn persist(log: UnsyncedLog, phases: &mut PhaseSeconds) -> Result<(), PipelineError> {
    let clock = Instant::now();
    let persisted = log.persist();
    phases.log_writing += clock.elapsed().as_secs_f64();
    persisted.map_err(|e| PipelineError::Simulate(SimulateError::Log(e)))?;
    Ok(())
}

/// The run's tables and its log's size. A log just written is read back from its temporary
/// file while it is synced; it has its final name, durable, when this returns (before the
/// parts and the marker).
fn analyse_one(
    ctx: &Context<'_>,
    run: &PlannedRun,
    log: &Path,
    config_sha256: &str,
    sim: Simulated,
    phases: &mut PhaseSeconds,
) -> Result<(Tables, Option<u64>), PipelineError> {
    let mut clock = Instant::now();
    match (sim.no_log, sim.pending) {
        (Some(why), pending) => {
            if let Some(p) = pending {
                persist(p, phases)?;
            }
            Ok((no_log_tables(run, config_sha256, &why), None))
        }
        (None, Some(unsynced)) => {
            let (persisted, (tables, analysis_s)) = unsynced.persist_while(|tmp| {
                let read = std::fs::read(tmp);
                let t =
                    read.map(|bytes| analysis::analyze_log_bytes(log, bytes, None, ctx.options));
                (t, lap_s(&mut clock))
            });
            phases.analysis += analysis_s;
            // What is left after the analysis is the wait for the disk.
            phases.log_writing += lap_s(&mut clock);
            let written = persisted.map_err(|e| PipelineError::Simulate(SimulateError::Log(e)))?;
            let tables = tables.map_err(|source| PipelineError::Io {
                path: log.to_path_buf(),
                source,
            })?;
            Ok((in_folder(tables, log, &run.run_id), Some(written.bytes)))
        }
        (None, None) => {
            let tables = analysis::analyze_log(log, None, ctx.options);
            let len = std::fs::metadata(log).map(|m| m.len()).ok();
            phases.analysis += lap_s(&mut clock);
            Ok((in_folder(tables, log, &run.run_id), len))
        }
    }
}

/// The tables of a run's log with its path as the folder records it (relative, also in the
/// messages).
fn in_folder(mut tables: Tables, log: &Path, run_id: &str) -> Tables {
    let shown = log.display().to_string();
    let rel = Layout::log_record(run_id);
    for r in &mut tables.runs {
        r.log_path = rel.clone();
        r.error = r.error.take().map(|e| e.replace(&shown, &rel));
        r.notes = r.notes.take().map(|e| e.replace(&shown, &rel));
    }
    tables
}
