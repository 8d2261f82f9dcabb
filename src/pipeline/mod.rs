//! The sweep pipeline: a pipeline file to logs, tables and figures, resumable, reproducible, the
//! same on one machine or a Slurm array.
//!
//! - [`format`]: the pipeline file, `--set` overrides, validation (errors located in the file).
//! - [`plan`]: the sweep's runs (content-hashed ids, derived seeds) in constant memory per run;
//!   [`shard`]: the shards.
//! - [`layout`]: the output folder (logs, per-run table parts in a `run=<id>` partitioned layout,
//!   completion markers, sweep tables, report).
//! - [`lock`]: one `wvbi run` per folder (and shard) at a time.
//! - [`select`]: the runs of a shard and `--only`.
//! - [`stages`]: simulate and analyze per run in a rayon pool of `--jobs` threads, skipping the
//!   runs already complete; the sweep summary.
//! - [`synthetic`]: complete runs without simulating, for the scale tests and benchmarks.
//! - [`aggregate`]: per-run parts to the sweep tables; [`critical`]: the critical wind curve.
//! - [`plan_file`]: `plan.json` read back, the run markers, the analysis hash; [`plan_json`]:
//!   `plan.json` written from the plan, streamed.
//! - [`folder`]: one folder, one plan; the copies of the inputs; the manifest.
//! - [`verify`]: a log against a re-simulation of its embedded configuration;
//!   [`verify_folder`]: a whole run folder (manifest, logs, sweep tables, re-simulation).
//!
//! Stage progress goes to a [`Progress`] (the CLI draws bars; the library draws nothing).

pub mod aggregate;
pub mod critical;
pub mod fleet;
pub mod folder;
pub mod format;
pub mod layout;
pub mod lock;
pub mod plan;
pub mod plan_file;
pub mod plan_json;
pub mod probability;
pub mod restriction;
mod run_one;
pub mod safety;
pub mod select;
mod settings;
pub mod shard;
pub mod stages;
mod sweep_axes;
pub mod synthetic;
pub mod verify;
pub mod verify_folder;
pub mod wind_management;

use std::path::PathBuf;

pub use format::{AnalysisSettings, Override, Pipeline};
pub use layout::Layout;
pub use lock::DirLock;
pub use plan::{Plan, PlannedRun, Shard, SweepPlan, derive_seed, parameter_text, plan};
pub use stages::{RunOptions, Stages, SweepSummary, run_sweep, simulate_only};

use crate::config::ConfigError;

/// Why the pipeline stopped (a failed run is not an error: it is a row in `runs`).
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The pipeline file (or a file it names) is wrong; located in it.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A `--set` argument is malformed.
    #[error("--set {arg}: {message}")]
    Override { arg: String, message: String },
    /// The sweep cannot be expanded.
    #[error("plan: {0}")]
    Plan(String),
    /// A shard specification is wrong.
    #[error("shard {0}")]
    Shard(String),
    /// A file or folder.
    #[error("{}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Another process holds the folder.
    #[error(
        "{} is in use by another wvbi run ({holder}); wait for it to finish or stop it, or choose another --out",
        dir.display()
    )]
    Locked { dir: PathBuf, holder: String },
    /// A table could not be written or read.
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    /// A log could not be read.
    #[error(transparent)]
    Log(#[from] crate::log::LogError),
    /// The folder holds another plan.
    #[error(
        "{} holds the plan {old}; this run's plan is {new}: choose another --out, or pass --replace to remove the old plan's files (its logs, parts, tables and report; the runs both plans have are kept)",
        dir.display()
    )]
    OtherPlan {
        dir: PathBuf,
        old: String,
        new: String,
    },
    /// The output folder is not what the command expects (no plan, missing runs, ...).
    #[error("{}: {message}", dir.display())]
    Output { dir: PathBuf, message: String },
    /// The report could not be drawn.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// The simulator refused a configuration outside a sweep (`wvbi verify`).
    #[error(transparent)]
    Simulate(#[from] crate::simulate::SimulateError),
}

pub use crate::progress::{NoProgress, Progress, Stage};
