//! The analysis stage: MCAP logs (ours, or anyone's through a channel map) to table rows.
//!
//! - [`extract`]: a log to uniformly sampled signals (resampling irregular timestamps, saying so).
//! - [`map`]: the channel map for logs wvbi did not write.
//! - [`metrics`]: signals to rows, through `crate::signal` (weightings, bands, spectra, limits).
//!
//! One log's failure never stops the others: [`analyze_logs`] gives every log a `runs` row, `ok`
//! or `failed` with its error. A signal with NaN or infinite samples is left out of the metrics
//! and the run's `notes` say which and where (the other signals are analysed).

pub mod extract;
pub mod limits;
pub mod map;
pub mod metrics;
pub mod safety;

use std::path::{Path, PathBuf};

use crate::log::{LogError, LogReader};
use crate::table::{
    self, ComfortRow, PeakEnvelopeRow, RunParameterRow, RunRow, SafetyRow, SpectrumRow, TableError,
    ThirdOctaveRow,
};

pub use map::ChannelMap;
pub use metrics::AnalysisOptions;
pub use safety::{SafetyCriterion, SafetySettings};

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
    let mut out = Tables::default();
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(source) => {
            let mut row = base_row(path);
            row.error = Some(crate::error_text(&LogError::Io {
                path: path.to_path_buf(),
                source,
            }));
            out.runs.push(row);
            return out;
        }
    };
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
        metrics::rows(&row.run_id, extracted, options)
    })();
    match result {
        Ok((tables, more_notes)) => {
            notes.extend(more_notes);
            row.status = "ok".into();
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
