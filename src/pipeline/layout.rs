//! The output folder.
//!
//! ```text
//! DIR/
//!   pipeline.toml                      the effective pipeline (after --set), naming the copies
//!                                      under inputs/: `wvbi run DIR/pipeline.toml` reruns it
//!                                      wherever the folder is
//!   inputs/bridge/<file>, inputs/vehicle/<file>, inputs/limits/<curve>.csv
//!                                      every input the plan uses (wind and road settings are
//!                                      pipeline.toml's own tables)
//!   plan.json                          the planned runs: ids, seeds, parameters, settings;
//!                                      one plan per folder (another is refused, --replace)
//!   manifest.json                      every file with its size and sha256 (`wvbi verify DIR`)
//!   logs/<run_id>.mcap                 one log per run (atomic: .mcap.tmp, then rename)
//!   parts/<table>/run=<run_id>/part.parquet
//!                                      per-run table parts, key=value partitioned: DuckDB
//!                                      reads read_parquet('DIR/parts/<table>/*/*.parquet')
//!                                      without a merge step (it adds a `run` column)
//!   parts/_done/<run_id>.json          written last: the run's parts are complete (config
//!                                      hash, analysis hash, status, log size)
//!   tables/<table>.parquet             the sweep tables (aggregate), rows in plan order
//!   tables/critical_wind.parquet       the critical wind curve (aggregate)
//!   report/index.html, report/*.png|svg  the figures (report)
//!   .wvbi.lock, .wvbi-shard-K-of-N.lock  who is working on the folder
//! ```
//!
//! A shard writes only its own runs' logs, parts and markers, so shards need no coordination
//! and any shard can be rerun alone; the sweep tables are built from the per-run parts in plan
//! order, so they are the same bytes whatever the sharding and the number of jobs.

use std::path::{Path, PathBuf};

/// The tables the analyze stage writes per run, in the order of `analysis::Tables::write`.
pub const RUN_TABLES: [&str; 8] = [
    "runs",
    "run_parameters",
    "comfort",
    "third_octave",
    "peak_envelope",
    "spectra",
    "safety",
    "modes",
];

/// Paths of an output folder.
#[derive(Clone, Debug)]
pub struct Layout {
    /// The folder.
    pub dir: PathBuf,
}

impl Layout {
    /// The layout of `dir`.
    pub fn new(dir: impl Into<PathBuf>) -> Layout {
        Layout { dir: dir.into() }
    }

    /// `DIR/plan.json`.
    pub fn plan(&self) -> PathBuf {
        self.dir.join("plan.json")
    }

    /// `DIR/manifest.json`.
    pub fn manifest(&self) -> PathBuf {
        self.dir.join("manifest.json")
    }

    /// `DIR/inputs`: the copies of the plan's inputs.
    pub fn inputs(&self) -> PathBuf {
        self.dir.join("inputs")
    }

    /// `DIR/pipeline.toml`.
    pub fn pipeline(&self) -> PathBuf {
        self.dir.join("pipeline.toml")
    }

    /// `DIR/logs`.
    pub fn logs(&self) -> PathBuf {
        self.dir.join("logs")
    }

    /// `DIR/logs/<run_id>.mcap`.
    pub fn log(&self, run_id: &str) -> PathBuf {
        self.logs().join(format!("{run_id}.mcap"))
    }

    /// The log path as recorded in the tables: relative to DIR, so that the tables do not
    /// depend on where the folder is.
    pub fn log_record(run_id: &str) -> String {
        format!("logs/{run_id}.mcap")
    }

    /// `DIR/parts`.
    pub fn parts(&self) -> PathBuf {
        self.dir.join("parts")
    }

    /// `DIR/parts/<table>/run=<run_id>/part.parquet`.
    pub fn part(&self, table: &str, run_id: &str) -> PathBuf {
        self.parts()
            .join(table)
            .join(format!("run={run_id}"))
            .join("part.parquet")
    }

    /// `DIR/parts/_done/<run_id>.json`.
    pub fn marker(&self, run_id: &str) -> PathBuf {
        self.parts().join("_done").join(format!("{run_id}.json"))
    }

    /// `DIR/tables`.
    pub fn tables(&self) -> PathBuf {
        self.dir.join("tables")
    }

    /// `DIR/report`.
    pub fn report(&self) -> PathBuf {
        self.dir.join("report")
    }

    /// The lock file of a shard (`.wvbi.lock` for the whole sweep).
    pub fn lock(&self, shard: Option<&crate::pipeline::shard::Shard>) -> PathBuf {
        match shard.filter(|s| !s.is_all()) {
            None => self.dir.join(".wvbi.lock"),
            Some(s) => self.dir.join(format!(".wvbi-shard-{}.lock", s.label())),
        }
    }
}

/// Whether a path exists as a file.
pub fn is_file(path: &Path) -> bool {
    path.metadata().map(|m| m.is_file()).unwrap_or(false)
}

/// Where a run folder keeps its copy of the limit curves (every curve the analysis uses).
pub const INPUT_LIMITS_DIR: &str = "inputs/limits";
/// The run folder's copy of the target modes (`analysis.modes.targets`).
pub const INPUT_MODE_TARGETS: &str = "inputs/mode_targets.csv";

/// The path a run folder keeps an input under: `inputs/<kind>/<file name>`.
pub(crate) fn input_path(kind: &str, file: &str) -> String {
    let name = Path::new(file)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| format!("{kind}.toml"));
    format!("inputs/{kind}/{name}")
}
