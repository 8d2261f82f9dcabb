//! `wvbi run`: a pipeline file to logs, tables and figures (resumable; sharded with --shard or
//! a Slurm array).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;
use wvbi::pipeline::{Override, Pipeline, RunOptions, Shard, Stages, SweepSummary};

use super::progress::Bars;

/// Exit code of a sweep that finished with failed runs.
pub const EXIT_RUNS_FAILED: u8 = 3;

/// Arguments shared by `run` and `simulate`: the pipeline and its overrides.
#[derive(Debug, ClapArgs)]
pub struct PipelineArgs {
    /// Override a setting: `KEY=VALUE` in TOML (a bare word is a string), e.g.
    /// `--set simulation.solver=direct`, `--set sweep.seed=[0,1,2]`,
    /// `--set 'sweep."road.spectrum.class"=["A","B"]'`. Repeatable; validated like the file.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl PipelineArgs {
    /// Reads the pipeline (the embedded quick one when `path` is none).
    pub fn read(&self, path: Option<&PathBuf>) -> anyhow::Result<Pipeline> {
        let overrides = self
            .set
            .iter()
            .map(|s| Override::parse(s))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(match path {
            Some(p) => Pipeline::read(p, &overrides)?,
            None => Pipeline::quick(&overrides)?,
        })
    }
}

/// Arguments of `wvbi run`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The pipeline file (default: the embedded pipelines/quick.toml).
    pub pipeline: Option<PathBuf>,
    /// Output folder (default: the pipeline's `output.dir`, else out/<name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads: runs simulated and analysed at once (default: the number of CPUs).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run shard K of N (0 <= K < N) only; default from SLURM_ARRAY_TASK_ID and
    /// SLURM_ARRAY_TASK_COUNT when set.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Stages to run, comma-separated (default: all; with a shard: simulate,analyze).
    #[arg(long, value_name = "simulate,analyze,aggregate,report")]
    pub stages: Option<String>,
    /// Simulate again the runs that failed before (otherwise a failed run is kept as failed).
    #[arg(long)]
    pub retry_failed: bool,
    /// Into a folder that holds another plan: remove that plan's files first (its logs, parts,
    /// tables and report; the runs both plans have are kept). Without it such a run is refused.
    #[arg(long)]
    pub replace: bool,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub pipeline_args: PipelineArgs,
}

/// The shard from --shard or the Slurm environment.
pub fn shard(arg: Option<&str>) -> anyhow::Result<Shard> {
    Ok(match arg {
        Some(s) => Shard::parse(s)?,
        None => Shard::from_slurm_env(|k| std::env::var(k).ok())?.unwrap_or(Shard::ALL),
    })
}

/// The default number of jobs.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Prints a summary (JSON on stdout, or lines on stderr) and returns the exit code.
pub fn finish(summary: &SweepSummary, json: bool) -> std::io::Result<ExitCode> {
    if json {
        outln!(
            "{}",
            serde_json::to_string_pretty(summary).expect("a summary serialises")
        );
    } else {
        eprintln!(
            "wvbi {}: pipeline `{}`, {} of {} runs (shard {}), {} jobs",
            if summary.stages.analyze || summary.stages.aggregate {
                "run"
            } else {
                "simulate"
            },
            summary.pipeline,
            summary.runs_selected,
            summary.runs_planned,
            summary.shard,
            summary.jobs
        );
        eprintln!(
            "  runs ok {}, overturned {}, failed {}, not analysed {}; simulated {}, analysed {}, already complete {}",
            summary.ok,
            summary.overturned,
            summary.failed,
            summary.pending,
            summary.simulated,
            summary.analysed,
            summary.skipped
        );
        const SHOWN: usize = 10;
        if summary.failed_runs.len() > SHOWN {
            eprintln!(
                "  (the first {SHOWN} of {} failed runs; the runs table has them all)",
                summary.failed_runs.len()
            );
        }
        for f in summary.failed_runs.iter().take(SHOWN) {
            let params: Vec<String> = f
                .parameters
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect();
            eprintln!("  failed {} ({}): {}", f.run_id, params.join(", "), f.error);
        }
        let times: Vec<String> = summary
            .seconds
            .iter()
            .map(|(k, v)| format!("{k} {v:.1} s"))
            .collect();
        eprintln!(
            "  time: {}; total {:.1} s",
            times.join(", "),
            summary.elapsed_s
        );
        let phases = summary.phases_s.named();
        if phases.iter().any(|(_, s)| *s > 0.0) {
            let phases: Vec<String> = phases
                .iter()
                .map(|(k, v)| format!("{k} {v:.1} s"))
                .collect();
            eprintln!(
                "  run phases (thread seconds, summed over the runs): {}",
                phases.join(", ")
            );
        }
        for (k, v) in &summary.outputs {
            eprintln!("  {k:<7} {v}");
        }
        for n in &summary.notes {
            eprintln!("  note: {n}");
        }
    }
    Ok(if summary.failed > 0 {
        ExitCode::from(EXIT_RUNS_FAILED)
    } else {
        ExitCode::SUCCESS
    })
}

/// Runs `wvbi run`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let pipeline = args.pipeline_args.read(args.pipeline.as_ref())?;
    let shard = shard(args.shard.as_deref())?;
    let stages = match &args.stages {
        Some(s) => Stages::parse(s).map_err(|m| anyhow::anyhow!("--stages: {m}"))?,
        None if shard.is_all() => Stages::ALL,
        None => Stages::parse("simulate,analyze").expect("valid"),
    };
    let jobs = args.jobs.unwrap_or_else(default_jobs);
    if jobs == 0 {
        anyhow::bail!("--jobs must be at least 1");
    }
    let out = args.out.unwrap_or_else(|| pipeline.default_out_dir());
    let options = RunOptions {
        jobs,
        shard,
        stages,
        retry_failed: args.retry_failed,
        only: Vec::new(),
        replace: args.replace,
    };
    let bars = Bars::new(args.quiet || args.json);
    let summary = wvbi::pipeline::run_sweep(&pipeline, &out, &options, &bars)?;
    Ok(finish(&summary, args.json)?)
}
