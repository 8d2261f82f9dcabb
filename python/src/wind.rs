//! `wvbi.wind_field`: the Veers wind field of a wind configuration (file or dict), as
//! `wvbi wind` generates it, into numpy arrays instead of a log.

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use wvbi::config::SourceFile;
use wvbi::excitation::veers;
use wvbi::excitation::wind_config::WindConfig;
use wvbi::model::Bridge;

use crate::arrays::{shaped, vector};
use crate::config_dict::toml_text;
use crate::errors::{config_error, wvbi_error};

/// A generated wind field. Arrays are point-major: `u_mps[j, k]` is the along-wind speed at
/// point `j` and time `time_s[k]`.
#[pyclass(frozen, get_all, module = "wvbi")]
pub struct WindField {
    /// The seed of the random stream.
    seed: u64,
    /// Time step, s.
    dt_s: f64,
    /// Times of the steps, s (0, dt, ...; the field is periodic over steps x dt).
    time_s: Py<PyArray1<f64>>,
    /// Frequencies of the synthesis, Hz: m / (steps dt) for m = 1 .. freq_count.
    freq_hz: Py<PyArray1<f64>>,
    /// Point positions (x along the deck, y across, z up), m, shape (points, 3).
    points_m: Py<PyAny>,
    /// Mean wind speed at each point, m/s, shape (points,).
    mean_speed_mps: Py<PyArray1<f64>>,
    /// Target standard deviations (sigma_u, sigma_v, sigma_w) per point, m/s, shape (points, 3).
    sigma_mps: Py<PyAny>,
    /// Integral length scales L_u, L_v, L_w, m.
    length_scales_m: (f64, f64, f64),
    /// A_u, A_v, A_w of the Kaimal-type spectrum S(f) = sigma^2 A (L/U) / (1 + 1.5 A f L/U)^(5/3).
    spectrum_a: (f64, f64, f64),
    /// Along-wind speed, mean plus turbulence (what `wvbi wind` logs), m/s, shape (points, steps).
    u_mps: Py<PyAny>,
    /// Across-wind (horizontal) turbulence, m/s, shape (points, steps).
    v_mps: Py<PyAny>,
    /// Vertical turbulence, m/s, shape (points, steps).
    w_mps: Py<PyAny>,
    /// Every use of the Cholesky fallback: (component, freq_hz, diagonal jitter).
    fallbacks: Vec<(String, f64, f64)>,
    /// The configuration with every default filled in, as TOML (reproduces this field).
    resolved_toml: String,
}

#[pymethods]
impl WindField {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let points = self.mean_speed_mps.bind(py).len()?;
        let steps = self.time_s.bind(py).len()?;
        Ok(format!(
            "WindField(points={points}, steps={steps}, dt_s={}, seed={})",
            self.dt_s, self.seed
        ))
    }
}

/// Reads a wind configuration from a path (a bridge file named in it is relative to it) or a
/// dict (relative to the working directory).
fn read_config(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<WindConfig> {
    let (source, folder) = if let Ok(dict) = config.cast::<PyDict>() {
        (
            SourceFile::from_text("<dict>", toml_text(dict)?),
            PathBuf::new(),
        )
    } else if let Ok(path) = config.extract::<PathBuf>() {
        let source = SourceFile::read(&path).map_err(|e| config_error(py, &e))?;
        let folder = path.parent().map(Path::to_path_buf).unwrap_or_default();
        (source, folder)
    } else {
        let type_name = config.get_type().name()?.to_string();
        return Err(PyTypeError::new_err(format!(
            "config: expected a path (str or os.PathLike) or a dict, got {type_name}"
        )));
    };
    WindConfig::from_source_with(&source, |file| {
        Bridge::from_source(&SourceFile::read(folder.join(file))?)
    })
    .map_err(|e| config_error(py, &e))
}

/// The turbulent wind field (Veers method) of a wind configuration: a path to a TOML file such
/// as `data/wind/line53.toml`, or the same content as a dict. The same field, bit for bit, as
/// `wvbi wind CONFIG --out LOG.mcap` writes. Generated without the GIL, in parallel over
/// frequencies.
#[pyfunction]
pub(crate) fn wind_field(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<WindField> {
    let cfg = read_config(py, config)?;
    let spec = &cfg.spec;
    let mut field = py
        .detach(|| veers::generate(spec, cfg.seed))
        .map_err(|e| wvbi_error(py, "ExcitationError", &e))?;
    let grid = field.grid;
    let (n, steps) = (field.point_count(), grid.steps);
    let [mut u, v, w] = std::mem::take(&mut field.fluctuation_mps);
    py.detach(|| {
        for (series, mean) in u.chunks_exact_mut(steps).zip(&field.mean_speed_mps) {
            series.iter_mut().for_each(|x| *x += mean);
        }
    });
    let flat3 = |rows: &[[f64; 3]]| rows.iter().flatten().copied().collect::<Vec<f64>>();
    let triple = |a: [f64; 3]| (a[0], a[1], a[2]);
    Ok(WindField {
        seed: cfg.seed,
        dt_s: grid.dt_s,
        time_s: vector(py, (0..steps).map(|k| k as f64 * grid.dt_s).collect()).unbind(),
        freq_hz: vector(py, (1..=grid.freq_count).map(|m| grid.freq_hz(m)).collect()).unbind(),
        points_m: shaped(py, flat3(&field.points_m), &[n, 3])?.unbind(),
        mean_speed_mps: vector(py, field.mean_speed_mps.clone()).unbind(),
        sigma_mps: shaped(py, flat3(&spec.sigma_mps), &[n, 3])?.unbind(),
        length_scales_m: triple(spec.length_scales_m),
        spectrum_a: triple(spec.spectrum_a),
        u_mps: shaped(py, u, &[n, steps])?.unbind(),
        v_mps: shaped(py, v, &[n, steps])?.unbind(),
        w_mps: shaped(py, w, &[n, steps])?.unbind(),
        fallbacks: field
            .fallbacks
            .iter()
            .map(|f| (f.component.to_string(), f.freq_hz, f.jitter))
            .collect(),
        resolved_toml: cfg.resolved_toml.clone(),
    })
}
