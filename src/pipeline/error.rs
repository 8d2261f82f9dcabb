//! Why the pipeline stopped.

use std::path::PathBuf;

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
