//! The analysis stage: MCAP logs (ours, or anyone's through a channel map) to table rows.
//!
//! - [`extract`]: a log to uniformly sampled signals (resampling irregular timestamps, saying so).
//! - [`map`]: the channel map for logs wvbi did not write.
//! - [`metrics`]: signals to rows, through `crate::signal` (weightings, bands, spectra, limits).
//! - [`identify`]: a log's deck signals to its modes (`crate::oma`) and their rows (`wvbi identify`).
//! - [`model_match`]: the bridge model's modes at the record's sensors and each identified mode's
//!   partner by MAC (`wvbi identify --bridge`).
//! - [`multisetup`]: a survey's setups (roving and reference sensors) merged into one record by
//!   PoSER (`wvbi identify --setups`).
//!
//! One log's failure never stops the others: [`analyze_logs`] gives every log a `runs` row, `ok`,
//! `partial` or `failed` with its error. `partial`: the rows were computed but cover less than the
//! run: the log is truncated, or some analysed channel ends before the others (see
//! [`Status`]); the notes give the time each channel covers. A signal with NaN or infinite
//! samples is left out of the metrics and the run's `notes` say which and where (the other
//! signals are analysed).
//!
//! # Design
//!
//! Moved from ARCHITECTURE.md, which is now a map.
//!
//! - `extract`: reserved channels of a wvbi log, or the `[[signal]]`s of a channel map (json with or
//!   without a jsonschema, cdr with any ros2msg schema, via `log::ros2msg`), to uniformly sampled
//!   signals. Irregular timestamps (a step more than 0.1 % off the median) are linearly interpolated
//!   to a uniform rate and the run's `notes` say so.
//! - `metrics`: which metric applies to which signal (seat: ISO 2631-1 comfort, FDP bands; deck
//!   control points: peak, ISO 2631-2 base x Irwin multipliers; sidewalk arrays: peak envelope;
//!   tyres: LTR per axle and vehicle). All numerics are `signal`'s.
//! - `analyze_logs` runs logs in parallel (rayon); a log that fails is a `failed` row in `runs` with
//!   its error; a signal with NaN/inf samples is left out with a note. A truncated log, or one whose
//!   analysed channel ends early (more than two samples or 1 % of the longest span before the last
//!   channel), is `partial`: analysed over what it has, never `ok`; its notes give the time each
//!   channel covers (`extract::Coverage`, s since the log epoch).
//! - `analyze_logs_to` (what `wvbi analyze` uses) streams: logs `STREAM_BATCH_LOGS` (16) at a time,
//!   each batch's rows written as staging parts (`DIR/tables/.analyze-staging-<pid>/`), then
//!   `table::concat_parts` into the tables, so memory is bounded by one batch whatever the number of
//!   logs (a fixed count, so the bytes never depend on the thread count). Two logs with the same run
//!   id give a warning and both rows are kept, each with its `log_path`. Peak RSS (`/usr/bin/time
//!   -v`, the quick pipeline's 8 simulated logs, and 400 = those 8 x 50): 8 logs 57 MB, 400 logs
//!   101 MB (1.8x; holding every row until the end it was 57 MB and 1010 MB), same table contents.
//! - Time: a wvbi log's log times are its epoch (`wvbi.run` `log_epoch_ns`) + simulation time; the
//!   analysis subtracts the epoch in integer ns before converting to seconds (exact for any epoch);
//!   foreign logs count from the Unix epoch.

pub mod extract;
pub mod identify;
pub mod limits;
pub mod map;
pub mod metrics;
pub mod model_match;
pub mod multisetup;
pub mod safety;

use std::path::{Path, PathBuf};

use crate::log::{LogError, LogReader};
use crate::table::{
    self, ComfortRow, ModeRow, PeakEnvelopeRow, RunParameterRow, RunRow, SafetyRow, SpectrumRow,
    Table, TableError, ThirdOctaveRow,
};

pub use map::ChannelMap;
pub use metrics::{AnalysisOptions, DEFAULT_MIN_PAIRING_MAC, DEFAULT_MODE_COUNT, ModesOptions};
pub use safety::{SafetyCriterion, SafetySettings};

/// The `status` of a `runs` row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Analysed over the whole run.
    Ok,
    /// Analysed, but the log is truncated or a channel ends early: the rows cover only the time
    /// the notes give per channel. Not used by the sweep tables' aggregates (critical wind).
    Partial,
    /// Not analysed; `error` says why.
    Failed,
    /// The simulator stopped the run because the vehicle overturned (it could not stand in the
    /// wind at the start, or its body rolled past the tip-over angle): an outcome, not a
    /// failure. There is no log; `notes` says where and when. The sweep aggregates count such a
    /// run with LTR = 1 on every axle.
    Overturned,
}

impl Status {
    /// The text in the `status` column.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Partial => "partial",
            Status::Failed => "failed",
            Status::Overturned => "overturned",
        }
    }
}

/// The channels that end early: more than two sample periods (or 1 % of the longest span,
/// when that is more) before the channel that ends last.
fn ending_early(coverage: &[extract::Coverage]) -> Vec<&extract::Coverage> {
    let spans: Vec<(f64, f64)> = coverage.iter().filter_map(|c| c.span_s).collect();
    let Some(last_end) = spans.iter().map(|s| s.1).reduce(f64::max) else {
        return Vec::new();
    };
    let longest = spans.iter().map(|s| s.1 - s.0).fold(0.0, f64::max);
    coverage
        .iter()
        .filter(|c| match c.span_s {
            None => true,
            Some((_, end)) => {
                let slack = (2.0 * c.period_s.unwrap_or(0.0)).max(0.01 * longest);
                end < last_end - slack
            }
        })
        .collect()
}

/// Why a log could not be analysed.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// Reading the log.
    #[error(transparent)]
    Log(#[from] LogError),
    /// A mapped signal cannot be read as the map says.
    #[error("{}: signal[{signal}] (topic `{topic}`, field `{field}`): {message}", map.display())]
    Map {
        map: PathBuf,
        signal: usize,
        topic: String,
        field: String,
        message: String,
    },
    /// The data cannot be analysed (too short, bad timestamps, ...).
    #[error("{0}")]
    Data(String),
    /// A setting of the analysis does not fit this log (the setting, its value, why).
    #[error("{setting} = {value}: {message}")]
    Setting {
        setting: &'static str,
        value: String,
        message: String,
    },
    /// A signal function refused its input.
    #[error("{what}")]
    Signal {
        what: String,
        #[source]
        source: crate::signal::SignalError,
    },
}

/// The rows of every table, for any number of runs.
#[derive(Clone, Debug, Default)]
pub struct Tables {
    /// `runs`.
    pub runs: Vec<RunRow>,
    /// `run_parameters`.
    pub run_parameters: Vec<RunParameterRow>,
    /// `comfort`.
    pub comfort: Vec<ComfortRow>,
    /// `third_octave`.
    pub third_octave: Vec<ThirdOctaveRow>,
    /// `peak_envelope`.
    pub peak_envelope: Vec<PeakEnvelopeRow>,
    /// `spectra`.
    pub spectra: Vec<SpectrumRow>,
    /// `safety`.
    pub safety: Vec<SafetyRow>,
    /// `modes` (a sweep's runs: from the run's bridge, not from the log; empty here).
    pub modes: Vec<ModeRow>,
}

impl Tables {
    /// Appends another set of rows.
    pub fn extend(&mut self, other: Tables) {
        self.runs.extend(other.runs);
        self.run_parameters.extend(other.run_parameters);
        self.comfort.extend(other.comfort);
        self.third_octave.extend(other.third_octave);
        self.peak_envelope.extend(other.peak_envelope);
        self.spectra.extend(other.spectra);
        self.safety.extend(other.safety);
        self.modes.extend(other.modes);
    }

    /// Writes every table as `dir/<table>.parquet` (each atomically, unsynced: staging parts),
    /// without the parameter block (it is added by [`Tables::concat`]).
    fn write_parts(&self, dir: &Path) -> Result<(), TableError> {
        let p = |name: &str| dir.join(format!("{name}.parquet"));
        let bare = table::FileContext::none();
        table::write_part_to(&p(RunRow::NAME), &self.runs, &bare)?;
        table::write_part_to(&p(RunParameterRow::NAME), &self.run_parameters, &bare)?;
        table::write_part_to(&p(ComfortRow::NAME), &self.comfort, &bare)?;
        table::write_part_to(&p(ThirdOctaveRow::NAME), &self.third_octave, &bare)?;
        table::write_part_to(&p(PeakEnvelopeRow::NAME), &self.peak_envelope, &bare)?;
        table::write_part_to(&p(SpectrumRow::NAME), &self.spectra, &bare)?;
        table::write_part_to(&p(SafetyRow::NAME), &self.safety, &bare)?;
        Ok(())
    }

    /// Concatenates the parts of [`Tables::write_parts`] folders, in order, into every table
    /// under `out_dir/tables/`, each row with the parameters its log states (`ctx`); returns
    /// the paths.
    fn concat(
        dirs: &[PathBuf],
        out_dir: &Path,
        ctx: &table::FileContext,
    ) -> Result<Vec<PathBuf>, TableError> {
        let one = |name: &str| -> (Vec<PathBuf>, PathBuf) {
            let parts = dirs
                .iter()
                .map(|d| d.join(format!("{name}.parquet")))
                .collect();
            (parts, table::table_path(out_dir, name))
        };
        macro_rules! concat {
            ($t:ty) => {{
                let (parts, path) = one(<$t>::NAME);
                table::concat_bare_parts::<$t>(&parts, &path, ctx)?;
                path
            }};
        }
        Ok(vec![
            concat!(RunRow),
            concat!(RunParameterRow),
            concat!(ComfortRow),
            concat!(ThirdOctaveRow),
            concat!(PeakEnvelopeRow),
            concat!(SpectrumRow),
            concat!(SafetyRow),
        ])
    }

    /// Writes every table under `out_dir/tables/` (each atomically), with the parameter block
    /// the logs state ([`table::ParameterBlock::from_text_rows`]); returns the paths.
    pub fn write(&self, out_dir: &Path) -> Result<Vec<PathBuf>, TableError> {
        let ctx = table::FileContext {
            parameters: table::ParameterBlock::from_text_rows(&self.runs, &self.run_parameters)?,
            ..table::FileContext::none()
        };
        Ok(vec![
            table::write_table_with(out_dir, &self.runs, &ctx)?,
            table::write_table_with(out_dir, &self.run_parameters, &ctx)?,
            table::write_table_with(out_dir, &self.comfort, &ctx)?,
            table::write_table_with(out_dir, &self.third_octave, &ctx)?,
            table::write_table_with(out_dir, &self.peak_envelope, &ctx)?,
            table::write_table_with(out_dir, &self.spectra, &ctx)?,
            table::write_table_with(out_dir, &self.safety, &ctx)?,
        ])
    }
}

/// The run identity and file facts of a log, known before any analysis.
struct RunFacts {
    row: RunRow,
    parameters: Vec<RunParameterRow>,
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

fn base_row(path: &Path) -> RunRow {
    RunRow {
        run_id: stem(path),
        log_path: path.display().to_string(),
        log_sha256: None,
        log_bytes: None,
        status: "failed".into(),
        error: None,
        notes: None,
        truncated: false,
        run_seed: None,
        solver: None,
        log_program_version: None,
        config_sha256: None,
        parameters_json: "{}".into(),
        analysis_program_version: crate::PROGRAM_VERSION.into(),
    }
}

fn facts(
    path: &Path,
    reader: &LogReader,
    sha256: String,
    len: i64,
    notes: &mut Vec<String>,
) -> RunFacts {
    let mut row = base_row(path);
    row.log_sha256 = Some(sha256);
    row.log_bytes = Some(len);
    row.truncated = reader.truncation().is_some();
    if let Some(t) = reader.truncation() {
        notes.push(t.to_string());
    }
    let mut parameters = Vec::new();
    match reader.run_record() {
        None => notes.push(format!(
            "no `wvbi.run` metadata: run_id is the file stem `{}`",
            row.run_id
        )),
        Some(Err(e)) => notes.push(format!("{e}; run_id is the file stem `{}`", row.run_id)),
        Some(Ok(rec)) => {
            row.run_id = rec.run.run_id.clone();
            row.run_seed = Some(rec.run.seed);
            row.solver = Some(rec.run.solver.clone());
            row.log_program_version = Some(rec.program_version.clone());
            row.config_sha256 = Some(rec.config_sha256.clone());
            row.parameters_json =
                serde_json::to_string(&rec.run.parameters).expect("strings serialise");
            for (k, v) in &rec.run.parameters {
                parameters.push(RunParameterRow {
                    run_id: rec.run.run_id.clone(),
                    parameter: k.clone(),
                    value: v.clone(),
                    value_number: v.trim().parse::<f64>().ok(),
                });
            }
        }
    }
    RunFacts { row, parameters }
}

/// Analyses one log; a failure is a `failed` row in `runs`, never a panic or an early return.
pub fn analyze_log(path: &Path, map: Option<&ChannelMap>, options: &AnalysisOptions) -> Tables {
    match std::fs::read(path) {
        Ok(bytes) => analyze_log_bytes(path, bytes, map, options),
        Err(source) => {
            let mut row = base_row(path);
            row.error = Some(crate::error_text(&LogError::Io {
                path: path.to_path_buf(),
                source,
            }));
            Tables {
                runs: vec![row],
                ..Tables::default()
            }
        }
    }
}

/// [`analyze_log`] of the bytes of the log at `path` (read already: a sweep reads a log from
/// its temporary file while the log is synced).
pub fn analyze_log_bytes(
    path: &Path,
    bytes: Vec<u8>,
    map: Option<&ChannelMap>,
    options: &AnalysisOptions,
) -> Tables {
    let mut out = Tables::default();
    let sha = crate::log::run::sha256_hex(&bytes);
    let len = bytes.len() as i64;
    let reader = match LogReader::from_bytes(path.to_path_buf(), bytes) {
        Ok(r) => r,
        Err(e) => {
            let mut row = base_row(path);
            row.log_sha256 = Some(sha.clone());
            row.log_bytes = Some(len);
            row.error = Some(crate::error_text(&e));
            out.runs.push(row);
            return out;
        }
    };
    let mut notes = Vec::new();
    let RunFacts {
        mut row,
        parameters,
    } = facts(path, &reader, sha, len, &mut notes);
    let result = (|| {
        let extracted = match map {
            Some(m) => extract::from_map(&reader, m)?,
            None => extract::from_wvbi_log(&reader, None)?,
        };
        let coverage = extracted.coverage.clone();
        metrics::rows(&row.run_id, extracted, options).map(|(t, n)| (t, n, coverage))
    })();
    match result {
        Ok((tables, more_notes, coverage)) => {
            notes.extend(more_notes);
            let early = ending_early(&coverage);
            let status = if row.truncated || !early.is_empty() {
                Status::Partial
            } else {
                Status::Ok
            };
            if status == Status::Partial {
                let list = |c: &[&extract::Coverage]| {
                    c.iter()
                        .map(|c| c.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                if !early.is_empty() {
                    notes.push(format!("channels end early: {}", list(&early)));
                }
                let all: Vec<&extract::Coverage> = coverage.iter().collect();
                notes.push(format!(
                    "partial run: the rows cover only the time each channel has: {}",
                    list(&all)
                ));
            }
            row.status = status.as_str().into();
            out.extend(tables);
        }
        Err(e) => {
            row.error = Some(crate::error_text(&e));
        }
    }
    if !notes.is_empty() {
        row.notes = Some(notes.join("; "));
    }
    out.runs.push(row);
    out.run_parameters = parameters;
    out
}

/// Analyses several logs in parallel (over logs); results in the order of `paths`.
pub fn analyze_logs(
    paths: &[PathBuf],
    map: Option<&ChannelMap>,
    options: &AnalysisOptions,
) -> Tables {
    use rayon::prelude::*;
    let parts: Vec<Tables> = paths
        .par_iter()
        .map(|p| analyze_log(p, map, options))
        .collect();
    let mut all = Tables::default();
    for p in parts {
        all.extend(p);
    }
    all
}

/// Logs analysed together before their rows are written out: bounds the rows in memory whatever
/// the number of logs (a fixed count, not the thread count, so the bytes never depend on it).
pub const STREAM_BATCH_LOGS: usize = 16;

/// What [`analyze_logs_to`] did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StreamedAnalysis {
    /// Logs analysed.
    pub logs: usize,
    /// Runs per status (`ok`, `partial`, `failed`).
    pub ok: usize,
    /// See `ok`.
    pub partial: usize,
    /// See `ok`.
    pub failed: usize,
    /// The tables written.
    pub tables: Vec<PathBuf>,
    /// Two logs of the same run id (both are kept, each row with its `log_path`).
    pub warnings: Vec<String>,
}

/// Analyses logs like [`analyze_logs`] and writes every table under `out_dir/tables/`, streaming:
/// the logs are analysed [`STREAM_BATCH_LOGS`] at a time (in parallel within a batch), each
/// batch's rows go to staging parts under `out_dir/tables/.analyze-staging-<pid>/`, and the parts are
/// concatenated into the tables at the end (one record batch in memory at a time), so memory
/// stays bounded whatever the number of logs. `on_run` sees every `runs` row in the order of
/// `paths`. The tables are written atomically; the staging folder is removed.
pub fn analyze_logs_to(
    paths: &[PathBuf],
    map: Option<&ChannelMap>,
    options: &AnalysisOptions,
    out_dir: &Path,
    mut on_run: impl FnMut(&RunRow),
) -> Result<StreamedAnalysis, TableError> {
    use rayon::prelude::*;
    let staging = out_dir
        .join("tables")
        .join(format!(".analyze-staging-{}", std::process::id()));
    let io = |path: &Path, source| TableError::Io {
        path: path.to_path_buf(),
        source,
    };
    if staging.exists() {
        std::fs::remove_dir_all(&staging).map_err(|e| io(&staging, e))?;
    }
    let mut summary = StreamedAnalysis::default();
    let mut first_path: std::collections::HashMap<String, String> = Default::default();
    let mut batches = Vec::new();
    // The parameter block needs every log's parameters: the runs and run_parameters rows (a few
    // per log) are kept; the large tables stream through the staging parts.
    let (mut runs, mut run_parameters) = (Vec::new(), Vec::new());
    let result = (|| {
        for (k, group) in paths.chunks(STREAM_BATCH_LOGS).enumerate() {
            let parts: Vec<Tables> = group
                .par_iter()
                .map(|p| analyze_log(p, map, options))
                .collect();
            let mut batch = Tables::default();
            for p in parts {
                batch.extend(p);
            }
            for r in &batch.runs {
                summary.logs += 1;
                match r.status.as_str() {
                    "ok" => summary.ok += 1,
                    "partial" => summary.partial += 1,
                    _ => summary.failed += 1,
                }
                if let Some(first) = first_path.get(&r.run_id) {
                    summary.warnings.push(format!(
                        "run id {} appears in two logs, {first} and {}: both are kept (tell them apart by log_path)",
                        r.run_id, r.log_path
                    ));
                } else {
                    first_path.insert(r.run_id.clone(), r.log_path.clone());
                }
                on_run(r);
            }
            let dir = staging.join(format!("batch-{k:06}"));
            batch.write_parts(&dir)?;
            batches.push(dir);
            runs.extend(batch.runs);
            run_parameters.extend(batch.run_parameters);
        }
        if batches.is_empty() {
            let dir = staging.join("batch-empty");
            Tables::default().write_parts(&dir)?;
            batches.push(dir);
        }
        let ctx = table::FileContext {
            parameters: table::ParameterBlock::from_text_rows(&runs, &run_parameters)?,
            ..table::FileContext::none()
        };
        Tables::concat(&batches, out_dir, &ctx)
    })();
    let cleanup = std::fs::remove_dir_all(&staging);
    summary.tables = result?;
    cleanup.map_err(|e| io(&staging, e))?;
    Ok(summary)
}
