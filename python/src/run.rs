//! `wvbi.run`: a sweep pipeline run into a folder (`wvbi run`), returning a handle to the
//! folder's tables, each exported through the Arrow PyCapsule interface
//! (`__arrow_c_stream__`), so pyarrow, polars, pandas or DuckDB read the record batches the
//! Parquet reader decodes without another copy and without pyarrow being a dependency.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use arrow_array::ffi_stream::FFI_ArrowArrayStream;
use arrow_array::{Array, RecordBatch, RecordBatchReader};
use arrow_data::ArrayData;
use arrow_schema::{ArrowError, SchemaRef};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyCapsule, PyDict, PyString};
use wvbi::pipeline::{
    self, NoProgress, Override, Pipeline, PipelineError, Progress, RunOptions, Stage, Stages,
};

use crate::config_dict::value;
use crate::errors::{config_error, io_error, wvbi_error};

fn pipeline_error(py: Python<'_>, error: &PipelineError) -> PyErr {
    match error {
        PipelineError::Config(e) => config_error(py, e),
        _ => wvbi_error(py, "PipelineError", error),
    }
}

/// Per record batch, per column, the addresses of the column's buffers: its validity bitmap
/// first when it has one, then its data buffers, then its children's (the order of
/// `pyarrow.Array.buffers()`).
type BufferAddresses = Vec<Vec<Vec<usize>>>;

/// One table of a run folder (`tables/<name>.parquet`).
#[pyclass(frozen, module = "wvbi")]
pub struct Table {
    /// The table's name (`comfort`, `safety`, ...; schemas/tables/<name>.md).
    #[pyo3(get)]
    name: String,
    /// The Parquet file.
    #[pyo3(get)]
    path: PathBuf,
    /// Its number of rows (from the file's metadata).
    #[pyo3(get)]
    num_rows: i64,
    /// The buffers the Parquet reader decoded for the last export, as they were decoded (see
    /// `_exported_buffer_addresses`).
    exported: Arc<Mutex<BufferAddresses>>,
}

fn buffer_addresses(data: &ArrayData, out: &mut Vec<usize>) {
    if let Some(nulls) = data.nulls() {
        out.push(nulls.buffer().as_ptr() as usize);
    }
    out.extend(data.buffers().iter().map(|b| b.as_ptr() as usize));
    for child in data.child_data() {
        buffer_addresses(child, out);
    }
}

/// The Parquet reader with the addresses of every batch it decodes written down, before the
/// batch goes into the Arrow C stream: what a consumer reads without a copy is at these.
struct Recorded<R> {
    inner: R,
    seen: Arc<Mutex<BufferAddresses>>,
}

impl<R: RecordBatchReader> Iterator for Recorded<R> {
    type Item = Result<RecordBatch, ArrowError>;

    fn next(&mut self) -> Option<Self::Item> {
        let batch = self.inner.next();
        if let Some(Ok(b)) = &batch {
            let columns = b
                .columns()
                .iter()
                .map(|c| {
                    let mut out = Vec::new();
                    buffer_addresses(&c.to_data(), &mut out);
                    out
                })
                .collect();
            self.seen
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .push(columns);
        }
        batch
    }
}

impl<R: RecordBatchReader> RecordBatchReader for Recorded<R> {
    fn schema(&self) -> SchemaRef {
        self.inner.schema()
    }
}

fn open(path: &Path) -> Result<ParquetRecordBatchReaderBuilder<File>, String> {
    let file = File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| format!("{}: not a readable Parquet file: {e}", path.display()))
}

#[pymethods]
impl Table {
    /// The Arrow C stream of the table's record batches (the Arrow PyCapsule interface).
    /// `requested_schema` is accepted and ignored: the table keeps its own schema.
    #[pyo3(signature = (requested_schema = None))]
    fn __arrow_c_stream__<'py>(
        &self,
        py: Python<'py>,
        requested_schema: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyCapsule>> {
        let _ = requested_schema;
        let reader = open(&self.path)
            .and_then(|b| {
                b.build()
                    .map_err(|e| format!("{}: {e}", self.path.display()))
            })
            .map_err(|m| wvbi_error(py, "TableError", &Message(m)))?;
        self.exported
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clear();
        let reader: Box<dyn RecordBatchReader + Send> = Box::new(Recorded {
            inner: reader,
            seen: Arc::clone(&self.exported),
        });
        let stream = FFI_ArrowArrayStream::new(reader);
        // The consumer moves the stream out of the capsule (its release set to null); the
        // capsule's destructor then drops an empty stream, or releases one never consumed.
        PyCapsule::new_with_value(py, stream, c"arrow_array_stream")
    }

    /// For checking that no copy is made (a debugging accessor): per record batch the Parquet
    /// reader decoded for the last `__arrow_c_stream__` of this table, up to where the consumer
    /// has read, per column, the addresses of the column's buffers as decoded (validity bitmap
    /// first when present, then data buffers, then children: the order of
    /// `pyarrow.Array.buffers()`). A consumer that reads them without a copy holds buffers at
    /// these addresses.
    fn _exported_buffer_addresses(&self) -> BufferAddresses {
        self.exported
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
    }

    fn __len__(&self) -> usize {
        self.num_rows.max(0) as usize
    }

    fn __repr__(&self) -> String {
        format!("Table({:?}, {} rows)", self.name, self.num_rows)
    }
}

/// Stage progress into a Python callable `callback(stage, done, total)`, called from the worker
/// threads (each call takes the GIL), and `finish(stage)` when a stage is over if given (the
/// tqdm bars close there). The first exception either raises is kept and raised when the sweep
/// returns (the sweep itself goes on: a progress display must not stop a run).
struct PyProgress {
    callback: Py<PyAny>,
    finish: Option<Py<PyAny>>,
    /// (done, total) per stage.
    counts: Mutex<BTreeMap<&'static str, (u64, u64)>>,
    error: Mutex<Option<PyErr>>,
}

impl PyProgress {
    fn new(callback: Py<PyAny>, finish: Option<Py<PyAny>>) -> Self {
        PyProgress {
            callback,
            finish,
            counts: Mutex::new(BTreeMap::new()),
            error: Mutex::new(None),
        }
    }

    fn keep(&self, result: PyResult<Py<PyAny>>) {
        if let Err(e) = result {
            let mut first = self.error.lock().unwrap_or_else(|p| p.into_inner());
            first.get_or_insert(e);
        }
    }

    fn report(&self, stage: Stage, update: impl FnOnce(&mut (u64, u64))) {
        let (done, total) = {
            let mut counts = self.counts.lock().unwrap_or_else(|p| p.into_inner());
            let entry = counts.entry(stage.name()).or_insert((0, 0));
            update(entry);
            *entry
        };
        Python::attach(|py| self.keep(self.callback.call1(py, (stage.name(), done, total))));
    }
}

impl Progress for PyProgress {
    fn start(&self, stage: Stage, total: u64, done: u64) {
        self.report(stage, |c| *c = (done, total));
    }

    fn advance(&self, stage: Stage, n: u64) {
        self.report(stage, |c| c.0 += n);
    }

    fn finish(&self, stage: Stage) {
        if let Some(finish) = &self.finish {
            Python::attach(|py| self.keep(finish.call1(py, (stage.name(),))));
        }
    }
}

/// The tqdm bars of `progress="tqdm"` (or True): `wvbi._progress.TqdmProgress`, which raises
/// ImportError, saying how to install it, when tqdm is missing.
struct Bars(Py<PyAny>);

/// What `progress` asks for: nothing (None, False), a callable, or tqdm bars (True, "tqdm").
fn progress_reporter(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<(PyProgress, Option<Bars>)>> {
    let Some(progress) = progress else {
        return Ok(None);
    };
    let tqdm = if let Ok(flag) = progress.cast::<PyBool>() {
        flag.is_true()
    } else if let Ok(name) = progress.cast::<PyString>() {
        let name = name.to_cow()?;
        if name != "tqdm" {
            return Err(PyValueError::new_err(format!(
                "progress: unknown `{name}` (expected \"tqdm\", True, or a callable \
                 progress(stage, done, total))"
            )));
        }
        true
    } else if progress.is_callable() {
        return Ok(Some((
            PyProgress::new(progress.clone().unbind(), None),
            None,
        )));
    } else {
        let type_name = progress.get_type().name()?.to_string();
        return Err(PyTypeError::new_err(format!(
            "progress: expected a callable progress(stage, done, total), True or \"tqdm\", \
             got {type_name}"
        )));
    };
    if !tqdm {
        return Ok(None);
    }
    let bars = py
        .import("wvbi._progress")?
        .getattr("TqdmProgress")?
        .call0()?;
    let finish = bars.getattr("finish")?.unbind();
    Ok(Some((
        PyProgress::new(bars.clone().unbind(), Some(finish)),
        Some(Bars(bars.unbind())),
    )))
}

/// A plain message as an error (for the exception classes).
#[derive(Debug)]
struct Message(String);

impl std::fmt::Display for Message {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Message {}

/// A run folder after `wvbi.run`: its counts, failed runs and tables.
#[pyclass(frozen, get_all, module = "wvbi")]
pub struct RunFolder {
    /// The folder.
    path: PathBuf,
    /// The pipeline's name.
    pipeline: String,
    /// Runs planned, selected, and their outcomes.
    runs_planned: usize,
    runs_selected: usize,
    ok: usize,
    overturned: usize,
    failed: usize,
    /// Runs simulated, analysed, and skipped as already complete by this call.
    simulated: usize,
    analysed: usize,
    skipped: usize,
    /// Each failed run: (run_id, parameters, error).
    failed_runs: Vec<(String, BTreeMap<String, String>, String)>,
    /// Seconds per stage.
    seconds: BTreeMap<String, f64>,
    /// The sweep tables (`tables/*.parquet`), by name.
    tables: BTreeMap<String, Py<Table>>,
}

#[pymethods]
impl RunFolder {
    /// The table `name`.
    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<Table>> {
        self.tables
            .get(name)
            .map(|t| t.clone_ref(py))
            .ok_or_else(|| {
                let known: Vec<&str> = self.tables.keys().map(String::as_str).collect();
                pyo3::exceptions::PyKeyError::new_err(format!(
                    "{}: no table `{name}` (the folder has: {})",
                    self.path.display(),
                    known.join(", ")
                ))
            })
    }

    fn __repr__(&self) -> String {
        format!(
            "RunFolder({:?}, ok {}, overturned {}, failed {}, tables {:?})",
            self.path.display().to_string(),
            self.ok,
            self.overturned,
            self.failed,
            self.tables.keys().collect::<Vec<_>>()
        )
    }
}

fn tables(py: Python<'_>, dir: &Path) -> PyResult<BTreeMap<String, Py<Table>>> {
    let mut out = BTreeMap::new();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out),
        Err(e) => return Err(io_error(&e, &e)),
    };
    for entry in entries {
        let path = entry.map_err(|e| io_error(&e, &e))?.path();
        if path.extension().and_then(|e| e.to_str()) != Some("parquet") {
            continue;
        }
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let num_rows = open(&path)
            .map_err(|m| wvbi_error(py, "TableError", &Message(m)))?
            .metadata()
            .file_metadata()
            .num_rows();
        out.insert(
            name.clone(),
            Py::new(
                py,
                Table {
                    name,
                    path,
                    num_rows,
                    exported: Arc::default(),
                },
            )?,
        );
    }
    Ok(out)
}

/// Runs a sweep pipeline (a file such as `pipelines/quick.toml`, or the embedded quick pipeline
/// when None) into `out` (default: the pipeline's own), like `wvbi run`: `set` overrides fields
/// as `--set` does (`{"sweep.vehicle_speed_kmh": [80.0]}`), `jobs` worker threads (default: the
/// machine's), `stages` a subset of "simulate,analyze,aggregate,report". A folder that holds the
/// same plan resumes; `replace=True` removes another plan's files first. `progress` shows the
/// stages' progress: `"tqdm"` or `True` draws a tqdm bar per stage (ImportError if tqdm is not
/// installed), a callable is called as `progress(stage, done, total)` from the worker threads
/// as items finish. Runs without the GIL; returns the folder with its tables.
#[pyfunction]
#[pyo3(signature = (pipeline = None, *, out = None, set = None, jobs = None, stages = None, replace = false, progress = None))]
#[allow(clippy::too_many_arguments)] // a Python signature: keyword arguments with defaults
pub(crate) fn run(
    py: Python<'_>,
    pipeline: Option<PathBuf>,
    out: Option<PathBuf>,
    set: Option<Bound<'_, PyDict>>,
    jobs: Option<usize>,
    stages: Option<&str>,
    replace: bool,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<RunFolder> {
    let mut overrides = Vec::new();
    if let Some(set) = &set {
        for (key, item) in set.iter() {
            let key: String = key
                .extract()
                .map_err(|_| PyValueError::new_err("set: every key must be a str"))?;
            let text = value(&item, &key)?.to_string();
            let parsed =
                Override::parse(&format!("{key}={text}")).map_err(|e| pipeline_error(py, &e))?;
            overrides.push(parsed);
        }
    }
    let stages = match stages {
        Some(s) => Stages::parse(s).map_err(|m| PyValueError::new_err(format!("stages: {m}")))?,
        None => Stages::ALL,
    };
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err(PyValueError::new_err("jobs must be at least 1"));
    }
    let pipeline = match &pipeline {
        Some(path) => Pipeline::read(path, &overrides),
        None => Pipeline::quick(&overrides),
    }
    .map_err(|e| pipeline_error(py, &e))?;
    let out = out.unwrap_or_else(|| pipeline.default_out_dir());
    let options = RunOptions {
        jobs,
        stages,
        replace,
        ..RunOptions::default()
    };
    // Before the sweep: a missing tqdm is refused before anything is written.
    let (reporter, bars) = progress_reporter(py, progress.as_ref())?.unzip();
    let summary = py.detach(|| match &reporter {
        Some(r) => pipeline::run_sweep(&pipeline, &out, &options, r),
        None => pipeline::run_sweep(&pipeline, &out, &options, &NoProgress),
    });
    // The bars are closed whatever the outcome (a failed sweep leaves none open).
    let closed = match bars.flatten() {
        Some(Bars(b)) => b.call_method0(py, "close").map(drop),
        None => Ok(()),
    };
    let summary = summary.map_err(|e| pipeline_error(py, &e))?;
    if let Some(e) = reporter.and_then(|r| r.error.into_inner().unwrap_or_else(|p| p.into_inner()))
    {
        return Err(e);
    }
    closed?;
    Ok(RunFolder {
        tables: tables(py, &out.join("tables"))?,
        path: out,
        pipeline: summary.pipeline,
        runs_planned: summary.runs_planned,
        runs_selected: summary.runs_selected,
        ok: summary.ok,
        overturned: summary.overturned,
        failed: summary.failed,
        simulated: summary.simulated,
        analysed: summary.analysed,
        skipped: summary.skipped,
        failed_runs: summary
            .failed_runs
            .into_iter()
            .map(|f| (f.run_id, f.parameters.into_iter().collect(), f.error))
            .collect(),
        seconds: summary.seconds,
    })
}
