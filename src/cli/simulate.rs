//! `wvbi simulate`: the simulate stage alone: plan a pipeline and write the selected runs' logs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;
use wvbi::pipeline::RunOptions;

use super::progress::Bars;
use super::run::{PipelineArgs, default_jobs, finish, shard};

/// Arguments of `wvbi simulate`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The pipeline file.
    pub pipeline: PathBuf,
    /// Only the runs with these parameter values, e.g.
    /// `--only basic_wind_speed_mps=20,vehicle_speed_kmh=100`.
    #[arg(long, value_delimiter = ',', value_name = "KEY=VALUE,...")]
    pub only: Vec<String>,
    /// Worker threads (default: the number of CPUs).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output folder: logs in DIR/logs/<run_id>.mcap.
    #[arg(long)]
    pub out: PathBuf,
    /// Run shard K of N only (default from the Slurm array environment).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub pipeline_args: PipelineArgs,
}

/// Runs `wvbi simulate`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let pipeline = args.pipeline_args.read(Some(&args.pipeline))?;
    let mut only = Vec::new();
    for o in &args.only {
        let Some((k, v)) = o.split_once('=') else {
            anyhow::bail!("--only {o}: expected KEY=VALUE");
        };
        only.push((k.trim().to_string(), v.trim().to_string()));
    }
    let jobs = args.jobs.unwrap_or_else(default_jobs);
    if jobs == 0 {
        anyhow::bail!("--jobs must be at least 1");
    }
    let options = RunOptions {
        jobs,
        shard: shard(args.shard.as_deref())?,
        only,
        ..RunOptions::default()
    };
    let bars = Bars::new(args.quiet || args.json);
    let summary = wvbi::pipeline::simulate_only(&pipeline, &args.out, &options, &bars)?;
    Ok(finish(&summary, args.json)?)
}
