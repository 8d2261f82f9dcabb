//! `wvbi.signal`: the crate's `wvbi::signal` functions on numpy float64 arrays (m/s2, N, Hz, s).
//! Each function validates its arguments, releases the GIL and calls the library; nothing is
//! computed here beyond choosing the call.

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use wvbi::signal::{
    self, ComfortOptions, FilterDesign, Integration, Realisation, Side, Weighting, WeightingFilter,
};

use crate::arrays::{Samples, matrix, samples, vector};
use crate::errors::signal_error;

fn parse_weighting(name: &str) -> PyResult<Weighting> {
    Weighting::from_name(name).ok_or_else(|| {
        let known: Vec<&str> = Weighting::ALL.iter().map(|w| w.name()).collect();
        PyValueError::new_err(format!(
            "weighting: unknown `{name}` (expected one of {})",
            known.join(", ")
        ))
    })
}

fn parse_design(name: &str) -> PyResult<FilterDesign> {
    match name {
        "matched" => Ok(FilterDesign::Matched),
        "bilinear" => Ok(FilterDesign::Bilinear),
        _ => Err(PyValueError::new_err(format!(
            "design: unknown `{name}` (expected \"matched\" or \"bilinear\")"
        ))),
    }
}

fn parse_realisation(name: &str, filter_design: &str) -> PyResult<Realisation> {
    match name {
        "biquads" => Ok(Realisation::Biquads(parse_design(filter_design)?)),
        "frequency_domain" => Ok(Realisation::FrequencyDomain),
        _ => Err(PyValueError::new_err(format!(
            "realisation: unknown `{name}` (expected \"biquads\" or \"frequency_domain\")"
        ))),
    }
}

fn parse_integration(name: &str) -> PyResult<Integration> {
    match name {
        "exponential" => Ok(Integration::Exponential),
        "linear" => Ok(Integration::Linear),
        _ => Err(PyValueError::new_err(format!(
            "integration: unknown `{name}` (expected \"exponential\" or \"linear\")"
        ))),
    }
}

/// Every value of an array argument that is not a record of samples (frequencies, positions)
/// finite: a NaN or an infinity is named with its index instead of running through the result.
fn check_finite_values(
    name: &'static str,
    values: &[f64],
    expected: &'static str,
) -> Result<(), signal::SignalError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(signal::SignalError::InvalidSample {
            name,
            index,
            value: values[index],
            expected,
        }),
    }
}

/// A scalar argument (a start time, a threshold) finite: NaN would otherwise run silently
/// through every time or comparison it enters.
fn check_finite_parameter(name: &'static str, value: f64) -> Result<f64, signal::SignalError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(signal::SignalError::InvalidParameter {
            name,
            value,
            expected: "a finite number",
        })
    }
}

/// Weights a record with the chosen realisation (the record is checked finite first: the
/// biquads would otherwise carry a NaN into every later sample).
fn weighted(
    x: &[f64],
    sample_rate_hz: f64,
    w: Weighting,
    how: Realisation,
) -> Result<Vec<f64>, signal::SignalError> {
    signal::check_finite(x)?;
    match how {
        Realisation::Biquads(d) => {
            Ok(WeightingFilter::new(&w.params(), sample_rate_hz, d)?.filter(x))
        }
        Realisation::FrequencyDomain => {
            signal::weight_in_frequency_domain(&w.params(), x, sample_rate_hz)
        }
    }
}

/// |W(f)|: the analytic magnitude of an ISO 2631-1 weighting ("Wk", "Wd", "Wc", "We", "Wb")
/// at each frequency of `freq_hz` (Hz), ISO 2631-1 Annex A (|W(-f)| = |W(f)|, so a two-sided
/// FFT grid is accepted). A NaN or infinite frequency is a `SignalError` naming its index.
#[pyfunction]
#[pyo3(signature = (weighting, freq_hz))]
fn weighting_magnitude<'py>(
    py: Python<'py>,
    weighting: &str,
    freq_hz: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let w = parse_weighting(weighting)?;
    let f = samples(freq_hz, "freq_hz")?;
    let f = f.as_slice();
    check_finite_values("freq_hz", f, "a finite frequency in Hz")
        .map_err(|e| signal_error(py, &e))?;
    let params = w.params();
    let out: Vec<f64> = f.iter().map(|f| params.magnitude(*f)).collect();
    Ok(vector(py, out))
}

/// Weights an acceleration record `x_mps2` (m/s2) sampled at `sample_rate_hz` with an ISO
/// 2631-1 weighting: cascaded biquads from rest (`realisation="biquads"`, `design` "matched" or
/// "bilinear") or the exact analytic response applied to the spectrum
/// (`realisation="frequency_domain"`, exact for a periodic record). Returns the weighted record.
#[pyfunction]
#[pyo3(signature = (x_mps2, sample_rate_hz, weighting = "Wk", *, realisation = "biquads", design = "matched"))]
fn weight<'py>(
    py: Python<'py>,
    x_mps2: &Bound<'py, PyAny>,
    sample_rate_hz: f64,
    weighting: &str,
    realisation: &str,
    design: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let w = parse_weighting(weighting)?;
    let how = parse_realisation(realisation, design)?;
    let x = samples(x_mps2, "x_mps2")?;
    let x = x.as_slice();
    let out = py
        .detach(|| weighted(x, sample_rate_hz, w, how))
        .map_err(|e| signal_error(py, &e))?;
    Ok(vector(py, out))
}

/// The weighted rms a_w (m/s2) of a raw acceleration record: the record weighted as by
/// `weight`, then its rms over the whole record (ISO 2631-1 eq. 1).
#[pyfunction]
#[pyo3(signature = (x_mps2, sample_rate_hz, weighting = "Wk", *, realisation = "biquads", design = "matched"))]
fn weighted_rms(
    py: Python<'_>,
    x_mps2: &Bound<'_, PyAny>,
    sample_rate_hz: f64,
    weighting: &str,
    realisation: &str,
    design: &str,
) -> PyResult<f64> {
    let w = parse_weighting(weighting)?;
    let how = parse_realisation(realisation, design)?;
    let x = samples(x_mps2, "x_mps2")?;
    let x = x.as_slice();
    py.detach(|| {
        if x.is_empty() {
            return Err(signal::SignalError::TooShort {
                what: "a weighted rms",
                needed: 1,
                got: 0,
            });
        }
        weighted(x, sample_rate_hz, w, how).map(|y| signal::rms(&y))
    })
    .map_err(|e| signal_error(py, &e))
}

/// Every ISO 2631-1 clause 6 metric of one raw acceleration record (m/s2), weighted with
/// `weighting`: weighted rms, MTVV (running rms with `tau_s`, `integration`
/// "exponential" or "linear"), VDV, crest factor, peak, duration, comfort class (Annex C) and
/// whether the additional methods are advised.
#[pyfunction]
#[pyo3(signature = (x_mps2, sample_rate_hz, weighting = "Wk", *, tau_s = signal::SLOW_TAU_S, integration = "exponential", realisation = "biquads", design = "matched"))]
#[allow(clippy::too_many_arguments)] // a Python signature: keyword arguments with defaults
fn comfort_metrics(
    py: Python<'_>,
    x_mps2: &Bound<'_, PyAny>,
    sample_rate_hz: f64,
    weighting: &str,
    tau_s: f64,
    integration: &str,
    realisation: &str,
    design: &str,
) -> PyResult<ComfortMetrics> {
    let w = parse_weighting(weighting)?;
    let options = ComfortOptions {
        tau_s,
        integration: parse_integration(integration)?,
        realisation: parse_realisation(realisation, design)?,
    };
    let x = samples(x_mps2, "x_mps2")?;
    let x = x.as_slice();
    let m = py
        .detach(|| signal::comfort_metrics(x, sample_rate_hz, &w.params(), &options))
        .map_err(|e| signal_error(py, &e))?;
    Ok(ComfortMetrics {
        weighted_rms_mps2: m.weighted_rms_mps2,
        mtvv_mps2: m.mtvv_mps2,
        vdv_mps175: m.vdv_mps175,
        crest_factor: m.crest_factor,
        peak_mps2: m.peak_mps2,
        duration_s: m.duration_s,
        comfort_class: m.comfort_class.label().to_string(),
        additional_methods_advised: m.additional_methods_advised,
    })
}

/// The comfort metrics of one record (ISO 2631-1 clause 6, Annex C).
#[pyclass(frozen, get_all, module = "wvbi.signal")]
pub struct ComfortMetrics {
    /// Weighted rms over the whole record, m/s2.
    weighted_rms_mps2: f64,
    /// Maximum transient vibration value, m/s2.
    mtvv_mps2: f64,
    /// Vibration dose value, m/s^1.75.
    vdv_mps175: f64,
    /// Crest factor, max|a_w| / a_w (0 for an all-zero record).
    crest_factor: f64,
    /// max |a_w|, m/s2.
    peak_mps2: f64,
    /// The record's duration, s.
    duration_s: f64,
    /// The Annex C comfort reaction of the weighted rms.
    comfort_class: String,
    /// True when ISO 2631-1 6.3 advises the additional methods.
    additional_methods_advised: bool,
}

#[pymethods]
impl ComfortMetrics {
    fn __repr__(&self) -> String {
        format!(
            "ComfortMetrics(weighted_rms_mps2={}, mtvv_mps2={}, vdv_mps175={}, crest_factor={}, \
             peak_mps2={}, duration_s={}, comfort_class={:?}, additional_methods_advised={})",
            self.weighted_rms_mps2,
            self.mtvv_mps2,
            self.vdv_mps175,
            self.crest_factor,
            self.peak_mps2,
            self.duration_s,
            self.comfort_class,
            if self.additional_methods_advised {
                "True"
            } else {
                "False"
            }
        )
    }
}

/// Root mean square sqrt(mean(x^2)) of a record (0 for an empty one); NaN/inf is an error.
#[pyfunction]
fn rms(py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<f64> {
    let x = samples(x, "x")?;
    let x = x.as_slice();
    py.detach(|| signal::check_finite(x).map(|_| signal::rms(x)))
        .map_err(|e| signal_error(py, &e))
}

/// The running rms (ISO 2631-1 eqs. 2, 3) of an already weighted record, m/s2: one value per
/// sample for "exponential" integration, one per full window of round(tau_s fs) samples for
/// "linear".
#[pyfunction]
#[pyo3(signature = (weighted_mps2, sample_rate_hz, tau_s = signal::SLOW_TAU_S, integration = "exponential"))]
fn running_rms<'py>(
    py: Python<'py>,
    weighted_mps2: &Bound<'py, PyAny>,
    sample_rate_hz: f64,
    tau_s: f64,
    integration: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let how = parse_integration(integration)?;
    let x = samples(weighted_mps2, "weighted_mps2")?;
    let x = x.as_slice();
    let out = py
        .detach(|| signal::running_rms(x, sample_rate_hz, tau_s, how))
        .map_err(|e| signal_error(py, &e))?;
    Ok(vector(py, out))
}

/// MTVV, the maximum of the running rms (ISO 2631-1 eq. 4) of an already weighted record, m/s2.
#[pyfunction]
#[pyo3(signature = (weighted_mps2, sample_rate_hz, tau_s = signal::SLOW_TAU_S, integration = "exponential"))]
fn mtvv(
    py: Python<'_>,
    weighted_mps2: &Bound<'_, PyAny>,
    sample_rate_hz: f64,
    tau_s: f64,
    integration: &str,
) -> PyResult<f64> {
    let how = parse_integration(integration)?;
    let x = samples(weighted_mps2, "weighted_mps2")?;
    let x = x.as_slice();
    py.detach(|| signal::mtvv(x, sample_rate_hz, tau_s, how))
        .map_err(|e| signal_error(py, &e))
}

/// VDV, (int a^4 dt)^(1/4) of an already weighted record (m/s2), m/s^1.75 (ISO 2631-1 eq. 5).
#[pyfunction]
fn vdv(py: Python<'_>, weighted_mps2: &Bound<'_, PyAny>, sample_rate_hz: f64) -> PyResult<f64> {
    let x = samples(weighted_mps2, "weighted_mps2")?;
    let x = x.as_slice();
    py.detach(|| signal::vdv(x, sample_rate_hz))
        .map_err(|e| signal_error(py, &e))
}

/// Crest factor max|a| / rms(a); an empty or all-zero record is an error.
#[pyfunction]
fn crest_factor(py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<f64> {
    let x = samples(x, "x")?;
    let x = x.as_slice();
    py.detach(|| signal::crest_factor(x))
        .map_err(|e| signal_error(py, &e))
}

/// One-third-octave bands (IEC 61260-1 base 10, ISO 2631 numbering, band 0 at 1 Hz) from the
/// band containing `f_min_hz` to the one containing `f_max_hz`.
#[pyclass(frozen, module = "wvbi.signal")]
pub struct ThirdOctaveBands {
    bands: Vec<signal::Band>,
}

#[pymethods]
impl ThirdOctaveBands {
    #[new]
    fn new(py: Python<'_>, f_min_hz: f64, f_max_hz: f64) -> PyResult<Self> {
        let bands =
            signal::third_octave_bands(f_min_hz, f_max_hz).map_err(|e| signal_error(py, &e))?;
        Ok(ThirdOctaveBands { bands })
    }

    fn __len__(&self) -> usize {
        self.bands.len()
    }

    /// Band numbers x (0 at 1 Hz, 10 at 10 Hz).
    #[getter]
    fn index<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i32>> {
        PyArray1::from_vec(py, self.bands.iter().map(|b| b.index).collect())
    }

    /// Exact mid-band frequencies 10^(x/10), Hz.
    #[getter]
    fn center_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.bands.iter().map(|b| b.center_hz).collect())
    }

    /// Lower band edges, Hz.
    #[getter]
    fn lower_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.bands.iter().map(|b| b.lower_hz).collect())
    }

    /// Upper band edges, Hz.
    #[getter]
    fn upper_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.bands.iter().map(|b| b.upper_hz).collect())
    }

    /// Nominal (R10 preferred) mid-band frequencies, Hz.
    #[getter]
    fn nominal_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.bands.iter().map(|b| b.nominal_hz).collect())
    }

    /// The nominal labels as printed in tables ("0.315", "1.25", "31.5").
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.bands.iter().map(|b| b.nominal_label()).collect()
    }

    /// The rms in each band of a record `x` (its unit) sampled at `sample_rate_hz`: FFT-bin
    /// summation over the whole record (`method="fft"`; a tone on a bin gives exactly its rms to
    /// its band) or order-4 Butterworth band-pass filters (`method="filter_bank"`, the first
    /// `settle_s` seconds of each output left out).
    #[pyo3(signature = (x, sample_rate_hz, *, method = "fft", settle_s = 0.0))]
    fn rms<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        sample_rate_hz: f64,
        method: &str,
        settle_s: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = samples(x, "x")?;
        let x = x.as_slice();
        let bands = &self.bands;
        let out = match method {
            "fft" => py.detach(|| signal::band_rms_fft(x, sample_rate_hz, bands)),
            "filter_bank" => py.detach(|| {
                if !(settle_s.is_finite() && settle_s >= 0.0) {
                    return Err(signal::SignalError::InvalidParameter {
                        name: "settle_s",
                        value: settle_s,
                        expected: "a finite number of seconds >= 0",
                    });
                }
                signal::FilterBank::new(bands, sample_rate_hz, signal::DEFAULT_FILTER_BANK_ORDER)?
                    .band_rms(x, settle_s)
            }),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "method: unknown `{method}` (expected \"fft\" or \"filter_bank\")"
                )));
            }
        }
        .map_err(|e| signal_error(py, &e))?;
        Ok(vector(py, out))
    }

    fn __repr__(&self) -> String {
        format!("ThirdOctaveBands({})", self.labels().join(", "))
    }
}

/// The largest |x| of a record: its absolute and signed value, sample index and time.
#[pyclass(frozen, get_all, module = "wvbi.signal")]
pub struct Peak {
    /// max |x| (the unit of the signal).
    abs_value: f64,
    /// The signed sample value at the peak.
    value: f64,
    /// Index of the first sample reaching it.
    index: usize,
    /// Its time, s: start_time_s + index / fs.
    time_s: f64,
}

#[pymethods]
impl Peak {
    fn __repr__(&self) -> String {
        format!(
            "Peak(abs_value={}, value={}, index={}, time_s={})",
            self.abs_value, self.value, self.index, self.time_s
        )
    }
}

impl From<signal::Peak> for Peak {
    fn from(p: signal::Peak) -> Self {
        Peak {
            abs_value: p.abs_value,
            value: p.value,
            index: p.index,
            time_s: p.time_s,
        }
    }
}

/// The first sample of largest |x| of a record sampled at `sample_rate_hz` from `start_time_s`.
#[pyfunction]
#[pyo3(signature = (x, sample_rate_hz, start_time_s = 0.0))]
fn abs_max(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    sample_rate_hz: f64,
    start_time_s: f64,
) -> PyResult<Peak> {
    let x = samples(x, "x")?;
    let x = x.as_slice();
    py.detach(|| {
        check_finite_parameter("start_time_s", start_time_s)?;
        signal::abs_max(x, sample_rate_hz, start_time_s)
    })
    .map(Peak::from)
    .map_err(|e| signal_error(py, &e))
}

/// The peak of each column of `frames` (2-D, one row per time step, one column per point: the
/// layout of a log channel's field), in one pass.
#[pyfunction]
#[pyo3(signature = (frames, sample_rate_hz, start_time_s = 0.0))]
fn peak_envelope(
    py: Python<'_>,
    frames: &Bound<'_, PyAny>,
    sample_rate_hz: f64,
    start_time_s: f64,
) -> PyResult<Vec<Peak>> {
    let (_, points, values) = matrix(frames, "frames")?;
    py.detach(|| {
        check_finite_parameter("start_time_s", start_time_s)?;
        signal::peak_envelope_frames(&values, points, sample_rate_hz, start_time_s)
    })
    .map(|peaks| peaks.into_iter().map(Peak::from).collect())
    .map_err(|e| signal_error(py, &e))
}

/// LTR = (F_L - F_R) / (F_L + F_R) sample by sample (paper eq. 15) from the summed leeward and
/// windward vertical tyre forces, N, positive in compression; a total that is not positive is
/// an error.
#[pyfunction]
fn ltr<'py>(
    py: Python<'py>,
    leeward_n: &Bound<'py, PyAny>,
    windward_n: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let lee = samples(leeward_n, "leeward_n")?;
    let wind = samples(windward_n, "windward_n")?;
    let (lee, wind) = (lee.as_slice(), wind.as_slice());
    let out = py
        .detach(|| {
            signal::check_finite(lee)?;
            signal::check_finite(wind)?;
            signal::ltr_series(lee, wind)
        })
        .map_err(|e| signal_error(py, &e))?;
    Ok(vector(py, out))
}

/// One axle's (or the whole vehicle's) load transfer ratio: the series, its extremes and the
/// wheels' lift-off events.
#[pyclass(frozen, get_all, module = "wvbi.signal")]
pub struct AxleLtr {
    /// The axle's name, or "vehicle".
    axle: String,
    /// LTR at each sample.
    ltr: Py<PyArray1<f64>>,
    /// Its maximum: (value, index, time_s, x_m or None).
    max: (f64, usize, f64, Option<f64>),
    /// Its minimum: (value, index, time_s, x_m or None).
    min: (f64, usize, f64, Option<f64>),
    /// Lift-offs: (wheel, start_index, end_index, start_time_s, duration_s, start_x_m or None).
    lift_offs: Vec<(String, usize, usize, f64, f64, Option<f64>)>,
}

/// LTR per axle and for the whole vehicle (last, "vehicle"), with extremes and lift-offs.
/// `wheels` is a list of `(name, axle, side, vertical_n)` with side "leeward" (+y) or
/// "windward"; forces in N, positive in compression; `position_m` the vehicle's x per sample.
#[pyfunction]
#[pyo3(signature = (wheels, sample_rate_hz, start_time_s = 0.0, position_m = None, lift_off_threshold_n = 0.0))]
fn load_transfer(
    py: Python<'_>,
    wheels: Vec<(String, String, String, Bound<'_, PyAny>)>,
    sample_rate_hz: f64,
    start_time_s: f64,
    position_m: Option<Bound<'_, PyAny>>,
    lift_off_threshold_n: f64,
) -> PyResult<Vec<AxleLtr>> {
    let mut forces: Vec<Samples<'_>> = Vec::with_capacity(wheels.len());
    let mut sides = Vec::with_capacity(wheels.len());
    for (name, _, side, f) in &wheels {
        sides.push(match side.as_str() {
            "leeward" => Side::Leeward,
            "windward" => Side::Windward,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "wheel `{name}`: side `{side}` (expected \"leeward\" or \"windward\")"
                )));
            }
        });
        forces.push(samples(f, &format!("vertical_n of wheel `{name}`"))?);
    }
    let position = position_m
        .as_ref()
        .map(|p| samples(p, "position_m"))
        .transpose()?;
    let list: Vec<signal::Wheel<'_>> = wheels
        .iter()
        .zip(&sides)
        .zip(&forces)
        .map(|(((name, axle, _, _), side), f)| signal::Wheel {
            name,
            axle,
            side: *side,
            vertical_n: f.as_slice(),
        })
        .collect();
    let options = signal::LtrOptions {
        lift_off_threshold_n,
    };
    let x_m = position.as_ref().map(|p| p.as_slice());
    let axles = py
        .detach(|| {
            check_finite_parameter("start_time_s", start_time_s)?;
            check_finite_parameter("lift_off_threshold_n", lift_off_threshold_n)?;
            if let Some(x_m) = x_m {
                check_finite_values("position_m", x_m, "a finite position in m")?;
            }
            signal::load_transfer(&list, sample_rate_hz, start_time_s, x_m, &options)
        })
        .map_err(|e| signal_error(py, &e))?;
    let extreme = |e: signal::Extreme| (e.value, e.index, e.time_s, e.x_m);
    Ok(axles
        .into_iter()
        .map(|a| AxleLtr {
            axle: a.axle,
            ltr: vector(py, a.ltr).unbind(),
            max: extreme(a.max),
            min: extreme(a.min),
            lift_offs: a
                .lift_offs
                .into_iter()
                .map(|l| {
                    (
                        l.wheel,
                        l.start_index,
                        l.end_index,
                        l.start_time_s,
                        l.duration_s,
                        l.start_x_m,
                    )
                })
                .collect(),
        })
        .collect())
}

/// Registers the functions and classes of `wvbi.signal` on `module`.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_function(wrap_pyfunction!(weighting_magnitude, module)?)?;
    module.add_function(wrap_pyfunction!(weight, module)?)?;
    module.add_function(wrap_pyfunction!(weighted_rms, module)?)?;
    module.add_function(wrap_pyfunction!(comfort_metrics, module)?)?;
    module.add_function(wrap_pyfunction!(rms, module)?)?;
    module.add_function(wrap_pyfunction!(running_rms, module)?)?;
    module.add_function(wrap_pyfunction!(mtvv, module)?)?;
    module.add_function(wrap_pyfunction!(vdv, module)?)?;
    module.add_function(wrap_pyfunction!(crest_factor, module)?)?;
    module.add_function(wrap_pyfunction!(abs_max, module)?)?;
    module.add_function(wrap_pyfunction!(peak_envelope, module)?)?;
    module.add_function(wrap_pyfunction!(ltr, module)?)?;
    module.add_function(wrap_pyfunction!(load_transfer, module)?)?;
    module.add_class::<ComfortMetrics>()?;
    module.add_class::<ThirdOctaveBands>()?;
    module.add_class::<Peak>()?;
    module.add_class::<AxleLtr>()?;
    Ok(())
}
