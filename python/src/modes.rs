//! `wvbi.modes`: the modal analysis of a bridge file, as `wvbi modes` computes it.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use wvbi::config::SourceFile;
use wvbi::model::bridge::DOF_NAMES;
use wvbi::model::{self, Bridge, ModalParams, ModeRequest};

use crate::arrays::{shaped, vector};
use crate::errors::{config_error, wvbi_error};

/// The lowest modes of a bridge: frequencies, kinds, effective masses and (when asked for)
/// mass-normalised shapes on every node.
#[pyclass(frozen, get_all, module = "wvbi")]
pub struct Modes {
    /// Natural frequencies, Hz, ascending, shape (modes,).
    frequency_hz: Py<PyArray1<f64>>,
    /// Each mode's kind: "lateral", "vertical", "torsional", "longitudinal" or "mixed".
    kind: Vec<String>,
    /// Effective mass fractions per direction, shape (modes, 6), columns `components`.
    effective_mass_fraction: Py<PyAny>,
    /// The node ids, in the order of `shapes`' second axis.
    nodes: Vec<String>,
    /// The six components of a node's motion: ux, uy, uz (m), rx, ry, rz (rad).
    components: Vec<String>,
    /// Mass-normalised shapes (phi^T M phi = 1), shape (modes, nodes, 6), or None unless
    /// `shapes=True` (rigid-link slaves expanded, fixed DOFs 0).
    shapes: Option<Py<PyAny>>,
}

#[pymethods]
impl Modes {
    fn __len__(&self) -> usize {
        self.kind.len()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let f: Vec<f64> = self.frequency_hz.bind(py).extract()?;
        Ok(format!("Modes(frequency_hz={f:.4?}, kind={:?})", self.kind))
    }
}

/// The modal analysis of a bridge file (TOML, data/bridges/FORMAT.md): the `count` lowest
/// modes (10 by default), or every mode below `below_hz`. Solved without the GIL.
#[pyfunction]
#[pyo3(signature = (bridge, count = None, *, below_hz = None, shapes = false))]
pub(crate) fn modes(
    py: Python<'_>,
    bridge: PathBuf,
    count: Option<usize>,
    below_hz: Option<f64>,
    shapes: bool,
) -> PyResult<Modes> {
    let request = match (count, below_hz) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "give either count or below_hz, not both",
            ));
        }
        (Some(0), None) => {
            return Err(PyValueError::new_err(
                "count = 0 asks for no modes: give a positive count",
            ));
        }
        (Some(n), None) => ModeRequest::Count(n),
        (None, Some(f)) if f > 0.0 && f.is_finite() => ModeRequest::BelowHz(f),
        (None, Some(f)) => {
            return Err(PyValueError::new_err(format!(
                "below_hz = {f} must be a positive frequency in Hz"
            )));
        }
        (None, None) => ModeRequest::Count(10),
    };
    let source = SourceFile::read(&bridge).map_err(|e| config_error(py, &e))?;
    let parsed = Bridge::from_source(&source).map_err(|e| config_error(py, &e))?;
    let (fe, solved, summary) = py
        .detach(|| model::analyse_modes(&parsed, request, ModalParams::default()))
        .map_err(|e| wvbi_error(py, "ModalError", &e))?;
    let count = summary.len();
    let fractions: Vec<f64> = summary
        .iter()
        .flat_map(|m| {
            let f = &m.effective_mass_fraction;
            [f.x, f.y, f.z, f.rx, f.ry, f.rz]
        })
        .collect();
    let node_count = parsed.nodes.len();
    let shapes = if shapes {
        let values: Vec<f64> = model::export::node_shapes(&fe, &solved)
            .into_iter()
            .flatten()
            .flatten()
            .collect();
        Some(shaped(py, values, &[count, node_count, 6])?.unbind())
    } else {
        None
    };
    Ok(Modes {
        frequency_hz: vector(py, summary.iter().map(|m| m.frequency_hz).collect()).unbind(),
        kind: summary
            .iter()
            .map(|m| m.kind.as_str().to_string())
            .collect(),
        effective_mass_fraction: shaped(py, fractions, &[count, 6])?.unbind(),
        nodes: parsed.nodes.iter().map(|n| n.id.clone()).collect(),
        components: DOF_NAMES.iter().map(|s| s.to_string()).collect(),
        shapes,
    })
}
