//! `wvbi.read_log`: a wvbi run log (MCAP) with every wvbi channel decoded into numpy arrays,
//! its times and its metadata.

use std::collections::BTreeMap;
use std::ffi::CString;
use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::exceptions::{PyKeyError, PyRuntimeWarning};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use wvbi::log::{ChannelData, LogError, LogReader};

use crate::arrays::{shaped, vector};
use crate::errors::log_error;

/// One channel of a log: its fields as arrays (one row per message), times and metadata.
#[pyclass(frozen, get_all, module = "wvbi")]
pub struct Channel {
    /// The topic, e.g. "/vehicle/seat/acceleration".
    topic: String,
    /// The schema name, e.g. "wvbi_msgs/msg/VerticalLateralPoint".
    message_type: String,
    /// The nominal sample rate, Hz.
    sample_rate_hz: f64,
    /// What the channel holds.
    description: String,
    /// The labels of the entries (points, wheels, DOFs); empty for scalar messages.
    labels: Vec<String>,
    /// The unit of each field, by field name.
    field_units: BTreeMap<String, String>,
    /// Per-entry units when the entries differ (DOFs in m and rad), else None.
    entry_units: Option<Vec<String>>,
    /// Entry positions along the deck, m (None when the channel has none).
    x_m: Option<Py<PyArray1<f64>>>,
    /// Entry positions across the deck, m.
    y_m: Option<Py<PyArray1<f64>>>,
    /// Entry heights, m.
    z_m: Option<Py<PyArray1<f64>>>,
    /// The channel's other metadata (e.g. "mean_speed_mps" of a wind field channel).
    metadata: BTreeMap<String, String>,
    /// Log time of each message, ns since the Unix epoch (uint64).
    time_ns: Py<PyArray1<u64>>,
    /// Simulation time of each message, s: log time minus the run's epoch (`Log.epoch_ns`).
    time_s: Py<PyArray1<f64>>,
    /// Each field's values: shape (messages, entries) for a per-entry field, (messages,) for a
    /// scalar one.
    fields: Py<PyDict>,
}

#[pymethods]
impl Channel {
    /// The values of field `name` (as `fields[name]`).
    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        self.fields.bind(py).get_item(name)?.ok_or_else(|| {
            let known: Vec<&str> = self.field_units.keys().map(String::as_str).collect();
            PyKeyError::new_err(format!(
                "channel `{}` has no field `{name}` (it has: {})",
                self.topic,
                known.join(", ")
            ))
        })
    }

    fn __len__(&self, py: Python<'_>) -> PyResult<usize> {
        self.time_ns.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Channel({:?}, {}, {} messages at {} Hz, fields {:?})",
            self.topic,
            self.message_type,
            self.__len__(py)?,
            self.sample_rate_hz,
            self.field_units.keys().collect::<Vec<_>>()
        ))
    }
}

/// A run log: its wvbi channels by topic, metadata records, attachments and the run's resolved
/// configuration.
#[pyclass(frozen, get_all, module = "wvbi")]
pub struct Log {
    /// The file.
    path: PathBuf,
    /// The log time of simulation time 0, ns since the Unix epoch (the `wvbi.run` record's
    /// `log_epoch_ns`; 0 for a log without one).
    epoch_ns: u64,
    /// Every wvbi channel, by topic.
    channels: BTreeMap<String, Py<Channel>>,
    /// Channels that are not wvbi's (other schemas), by topic: why they were not decoded.
    skipped: BTreeMap<String, String>,
    /// The metadata records (e.g. "wvbi.run": run_id, seed, solver, parameters), by name.
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The attachments' names (e.g. "run.toml").
    attachments: Vec<String>,
    /// The `run.toml` attachment: the configuration that reproduces the run, or None.
    resolved_config: Option<String>,
    /// Why the log was read only in part (no summary: a crash or an incomplete copy), or None.
    truncation: Option<String>,
}

#[pymethods]
impl Log {
    /// The channel `topic`.
    fn __getitem__(&self, py: Python<'_>, topic: &str) -> PyResult<Py<Channel>> {
        self.channels
            .get(topic)
            .map(|c| c.clone_ref(py))
            .ok_or_else(|| {
                let known: Vec<&str> = self.channels.keys().map(String::as_str).collect();
                PyKeyError::new_err(format!(
                    "{}: no channel `{topic}` (the log has: {})",
                    self.path.display(),
                    known.join(", ")
                ))
            })
    }

    fn __repr__(&self) -> String {
        format!(
            "Log({:?}, channels {:?})",
            self.path.display().to_string(),
            self.channels.keys().collect::<Vec<_>>()
        )
    }
}

/// What is read from the file without the GIL.
struct Read {
    epoch_ns: u64,
    data: Vec<ChannelData>,
    skipped: BTreeMap<String, String>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    attachments: Vec<String>,
    resolved_config: Option<String>,
    truncation: Option<String>,
}

fn read(path: &std::path::Path) -> Result<Read, LogError> {
    let reader = LogReader::open(path)?;
    let mut topics = Vec::new();
    let mut skipped = BTreeMap::new();
    for c in reader.channels() {
        match c.spec() {
            Ok(_) => topics.push(c.topic.as_str()),
            Err(e) => {
                skipped.insert(c.topic.clone(), wvbi::error_text(&e));
            }
        }
    }
    let data = reader.read_channels(&topics)?;
    Ok(Read {
        epoch_ns: wvbi::analysis::extract::log_epoch_ns(&reader),
        data,
        skipped,
        metadata: reader
            .metadata()
            .iter()
            .map(|m| (m.name.clone(), m.entries.clone()))
            .collect(),
        attachments: reader
            .attachments()
            .iter()
            .map(|a| a.name.clone())
            .collect(),
        resolved_config: reader.resolved_config()?,
        truncation: reader.truncation().map(|t| t.to_string()),
    })
}

/// One field of every message, as (messages, entries) or (messages,).
fn field_array<'py>(
    py: Python<'py>,
    d: &ChannelData,
    at: usize,
    per_entry: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let n = d.len();
    if !per_entry {
        return Ok(vector(py, d.column(at)).into_any());
    }
    let entries = d.spec.labels.len();
    let mut values = Vec::with_capacity(n * entries);
    if d.width > 0 {
        for message in d.values.chunks_exact(d.width) {
            values.extend_from_slice(&message[at..at + entries]);
        }
    }
    shaped(py, values, &[n, entries])
}

fn channel(py: Python<'_>, d: ChannelData, epoch_ns: u64) -> PyResult<Channel> {
    let fields = PyDict::new(py);
    let mut field_units = BTreeMap::new();
    let mut at = 0;
    for (f, unit) in d.spec.message.fields().iter().zip(&d.spec.field_units) {
        fields.set_item(f.name, field_array(py, &d, at, f.per_entry)?)?;
        field_units.insert(f.name.to_string(), unit.clone());
        at += if f.per_entry { d.spec.labels.len() } else { 1 };
    }
    let positions = |p: &Option<Vec<f64>>| p.clone().map(|v| vector(py, v).unbind());
    // As the analysis stage computes it (`analysis::extract`): exact i128 difference, then s.
    let time_s: Vec<f64> = d
        .time_ns
        .iter()
        .map(|t| (i128::from(*t) - i128::from(epoch_ns)) as f64 * 1e-9)
        .collect();
    Ok(Channel {
        message_type: d.spec.message.schema_name().to_string(),
        sample_rate_hz: d.spec.sample_rate_hz,
        description: d.spec.description.clone(),
        labels: d.spec.labels.clone(),
        field_units,
        entry_units: d.spec.entry_units.clone(),
        x_m: positions(&d.spec.x_m),
        y_m: positions(&d.spec.y_m),
        z_m: positions(&d.spec.z_m),
        metadata: d.spec.extra.clone(),
        time_s: vector(py, time_s).unbind(),
        time_ns: PyArray1::from_vec(py, d.time_ns).unbind(),
        fields: fields.unbind(),
        topic: d.spec.topic,
    })
}

/// Reads a wvbi run log (MCAP): every wvbi channel decoded, each field as a numpy array with
/// one row per message, with the times, the channel metadata (rate, labels, units, positions),
/// the log's metadata records and its `run.toml`. A truncated log is read up to its last
/// complete record, with a `RuntimeWarning` (and `Log.truncation` says why).
#[pyfunction]
pub(crate) fn read_log(py: Python<'_>, path: PathBuf) -> PyResult<Log> {
    let r = py.detach(|| read(&path)).map_err(|e| log_error(py, &e))?;
    if let Some(t) = &r.truncation {
        let message = CString::new(format!("{}: {t}", path.display()))
            .unwrap_or_else(|_| c"the log is truncated".to_owned());
        PyErr::warn(py, &py.get_type::<PyRuntimeWarning>(), &message, 1)?;
    }
    let mut channels = BTreeMap::new();
    for d in r.data {
        let topic = d.spec.topic.clone();
        channels.insert(topic, Py::new(py, channel(py, d, r.epoch_ns)?)?);
    }
    Ok(Log {
        path,
        epoch_ns: r.epoch_ns,
        channels,
        skipped: r.skipped,
        metadata: r.metadata,
        attachments: r.attachments,
        resolved_config: r.resolved_config,
        truncation: r.truncation,
    })
}
