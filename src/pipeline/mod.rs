//! The sweep pipeline: a pipeline file to logs, tables and figures, resumable, reproducible, the
//! same on one machine or a Slurm array.
//!
//! Layers, bottom up; a layer imports only from the layers below it (`tests/module_layers.rs`
//! fails on an import circle or an upward import):
//!
//! 0. [`error`], [`files`], [`layout`], [`shard`]: `PipelineError`; atomic and write-if-changed
//!    files; the run folder's paths (names only); `--shard K/N`.
//! 1. [`spec`]: the pipeline file: keys and axes, `--set`, the settings sections, the fleet, the
//!    inputs, the planning-time checks, `Pipeline` on top.
//! 2. [`plan`]: the sweep's runs (content-hashed ids, derived seeds) in constant memory per run;
//!    the runs of a shard and `--only`.
//! 3. [`folder`]: the run folder: `plan.json` written and read back, the markers, the lock, the
//!    copies of the inputs, the manifest; [`folder::RunFolder`] opens a finished folder once.
//! 4. [`runs`]: simulate and analyze each run, in parallel, resumable; synthetic runs for the
//!    scale tests.
//! 5. [`tables`]: the per-run parts into the sweep tables, the critical wind curve, the
//!    probability of overturning, the wind management plan and its restrictions.
//! 6. [`sweep`]: the four stages in order (`wvbi run`, `wvbi simulate`).
//! 7. [`verify`]: a log against its re-simulation; a whole run folder.
//!
//! Stage progress goes to a [`Progress`] (the CLI draws bars; the library draws nothing).

pub mod error;
pub mod files;
pub mod layout;
pub mod shard;

pub mod spec;

pub mod plan;

pub mod folder;

pub mod runs;

pub mod tables;

pub mod sweep;

pub mod verify;

pub use error::PipelineError;
pub use folder::lock::DirLock;
pub use layout::Layout;
pub use plan::{Plan, PlannedRun, SweepPlan, derive_seed, parameter_text, plan};
pub use runs::run_one::Stages;
pub use shard::Shard;
pub use spec::fields::Override;
pub use spec::format::Pipeline;
pub use spec::settings::AnalysisSettings;
pub use sweep::{RunOptions, SweepSummary, run_sweep, simulate_only};

pub use crate::progress::{NoProgress, Progress, Stage};
