//! `wvbi.road_profile`: the two ISO 8608 wheel-track profiles of a road configuration (file or
//! dict), as `wvbi road` generates them, as numpy arrays.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use wvbi::config::SourceFile;
use wvbi::excitation::road;
use wvbi::excitation::road_config::RoadConfig;

use crate::arrays::vector;
use crate::config_dict::toml_text;
use crate::errors::{config_error, wvbi_error};

/// Two road profiles (wheel tracks) on a regular grid; periodic over `period_m`.
#[pyclass(frozen, get_all, module = "wvbi")]
pub struct RoadProfile {
    /// The seed of the random stream.
    seed: u64,
    /// Grid step, m.
    step_m: f64,
    /// The period of the profiles, m (at least the requested length).
    period_m: f64,
    /// x of each sample over the requested length, m.
    x_m: Py<PyArray1<f64>>,
    /// Track 1 elevation over the requested length, m.
    track_1_m: Py<PyArray1<f64>>,
    /// Track 2 elevation over the requested length, m.
    track_2_m: Py<PyArray1<f64>>,
    /// Track 1 over one whole period (from x = start), m.
    period_track_1_m: Py<PyArray1<f64>>,
    /// Track 2 over one whole period, m.
    period_track_2_m: Py<PyArray1<f64>>,
    /// G_d(n0) of the ISO 8608 spectrum G_d(n) = G_d(n0) (n / n0)^-w, n0 = 0.1 cycle/m, m^3.
    g_d_n0_m3: f64,
    /// The waviness w.
    waviness: f64,
    /// The band [n_min, n_max] of the spectrum, cycle/m.
    band_cpm: (f64, f64),
    /// The distance between the two tracks, m.
    track_spacing_m: f64,
    /// The tyre contact length the profiles are averaged over, m (None: point contact).
    contact_length_m: Option<f64>,
    /// The configuration with every default filled in, as TOML.
    resolved_toml: String,
}

/// The ISO 8608 road profiles of a road configuration (TOML path such as
/// `data/road/example.toml`, or the same content as a dict): the two tracks `wvbi road` writes,
/// bit for bit. Generated without the GIL.
#[pyfunction]
pub(crate) fn road_profile(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<RoadProfile> {
    let source = if let Ok(dict) = config.cast::<PyDict>() {
        SourceFile::from_text("<dict>", toml_text(dict)?)
    } else if let Ok(path) = config.extract::<PathBuf>() {
        SourceFile::read(&path).map_err(|e| config_error(py, &e))?
    } else {
        let type_name = config.get_type().name()?.to_string();
        return Err(PyTypeError::new_err(format!(
            "config: expected a path (str or os.PathLike) or a dict, got {type_name}"
        )));
    };
    let cfg = RoadConfig::from_source(&source).map_err(|e| config_error(py, &e))?;
    let spec = &cfg.spec;
    let profile = py
        .detach(|| road::generate(spec, cfg.seed))
        .map_err(|e| wvbi_error(py, "ExcitationError", &e))?;
    let x: Vec<f64> = (0..profile.covered)
        .map(|k| profile.start_m + k as f64 * profile.step_m)
        .collect();
    let s = &spec.spectrum;
    Ok(RoadProfile {
        seed: cfg.seed,
        step_m: profile.step_m,
        period_m: profile.period_m(),
        x_m: vector(py, x).unbind(),
        track_1_m: vector(py, profile.covered(0).to_vec()).unbind(),
        track_2_m: vector(py, profile.covered(1).to_vec()).unbind(),
        period_track_1_m: vector(py, profile.tracks[0].clone()).unbind(),
        period_track_2_m: vector(py, profile.tracks[1].clone()).unbind(),
        g_d_n0_m3: s.g_d_n0_m3,
        waviness: s.waviness,
        band_cpm: (s.band_cpm[0], s.band_cpm[1]),
        track_spacing_m: spec.track_spacing_m,
        contact_length_m: spec.contact_length_m,
        resolved_toml: cfg.resolved_toml.clone(),
    })
}
