//! Signal analysis: ISO 2631-1 weightings and comfort metrics, spectra, one-third-octave bands,
//! peaks, load transfer ratio, decimation and limit curves. Pure functions on slices and small
//! structs: no IO, no log or table types; SI units (m/s2, Hz, s, N) named in every argument.
//! Errors are [`SignalError`]; panics only for bugs.
//!
//! # Public API (what the analysis stage calls)
//!
//! Weighting (ISO 2631-1 Annex A):
//! - [`Weighting`] (`Wk`, `Wd`, `Wc`, `We`, `Wb`; `from_name`, `params`, `magnitude`) and
//!   [`WeightingParams::response`], the exact analytic response.
//! - [`WeightingFilter::standard`]`(w, fs)` or `::new(&params, fs, FilterDesign)`, then
//!   `.apply(&mut samples)` (in place, from rest) or `.filter(&samples)`: cascaded biquads.
//! - [`weight_in_frequency_domain`]`(&params, &samples, fs)`: exact for a periodic record.
//!
//! Metrics (ISO 2631-1 clause 6), on an already weighted record:
//! - [`ComfortMetrics::compute`]`(&weighted, fs, &ComfortOptions::default())`: weighted rms,
//!   MTVV (exponential, tau = 1 s by default), VDV, crest factor, peak, [`ComfortClass`].
//! - the parts: [`rms`], [`running_rms`], [`mtvv`], [`vdv`], [`crest_factor`],
//!   [`ComfortClass::from_weighted_rms`] (lower-bound thresholds 0.315/0.5/0.8/1.25/2.0).
//!
//! Spectra:
//! - [`amplitude_spectrum`]`(&x, fs, Window)`, [`welch_psd`]`(&x, fs, segment_len)` ->
//!   [`Spectrum`]; [`bin_power`] (one-sided power per FFT bin, sums to the mean square).
//!
//! Errors: [`SignalError`]; [`check_finite`] names the first NaN/inf sample.

mod biquad;
mod error;
mod metrics;
mod spectrum;
mod weighting;

pub use biquad::{AnalogSection, Biquad, Cascade};
pub use error::{SignalError, check_finite};
pub use metrics::{
    COMFORT_THRESHOLDS_MPS2, ComfortClass, ComfortMetrics, ComfortOptions, Integration, SLOW_TAU_S,
    crest_factor, mtvv, rms, running_rms, sum_of_squares, vdv,
};
pub use spectrum::{Spectrum, Window, amplitude_spectrum, bin_power, real_fft, welch_psd};
pub use weighting::{
    FilterDesign, Step, Transition, Weighting, WeightingFilter, WeightingParams,
    weight_in_frequency_domain,
};
