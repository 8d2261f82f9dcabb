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
//! - [`weight_in_frequency_domain`]`(&params, &samples, fs)`: exact for a periodic record;
//!   [`weighted_rms_from_power`]`(&params, &bin_power(&x), fs / n)`: its rms without the inverse FFT.
//!
//! Metrics (ISO 2631-1 clause 6):
//! - [`comfort_metrics`]`(&raw, fs, &Weighting::Wk.params(), &ComfortOptions::default())`:
//!   weights the raw record ([`Realisation`]: biquads by default, or frequency domain) and
//!   computes everything below in one call (a seat signal's `comfort` row).
//!
//! On an already weighted record:
//! - [`ComfortMetrics::compute`]`(&weighted, fs, &ComfortOptions::default())`: weighted rms,
//!   MTVV (exponential, tau = 1 s by default), VDV, crest factor, peak, [`ComfortClass`].
//! - the parts: [`rms`], [`running_rms`], [`mtvv`], [`vdv`], [`crest_factor`],
//!   [`ComfortClass::from_weighted_rms`] (lower-bound thresholds 0.315/0.5/0.8/1.25/2.0).
//!
//! One-third-octave bands (IEC 61260-1 base 10, ISO 2631 numbering, x = 0 at 1 Hz):
//! - [`third_octave_bands`]`(f_min, f_max)` -> [`Band`] (exact centre 10^(x/10), edges,
//!   `nominal_hz`, `nominal_label()`).
//! - [`band_rms_fft`]`(&x, fs, &bands)`: FFT-bin summation, one real FFT for all bands (or
//!   [`band_rms_from_power`] on a [`bin_power`] you already have); [`combine_bands`] for
//!   sqrt(sum (w_i a_i)^2).
//! - [`FilterBank::new`]`(&bands, fs, DEFAULT_FILTER_BANK_ORDER)` then `.band_rms(&x, settle_s)`:
//!   Butterworth order-4 band-pass filters (class 1 at mid-band).
//!
//! Limit curves (`data/limits/*.csv`; the caller reads the file, this parses the text):
//! - [`LimitCurve::parse_csv`]`(name, &text)`, `.at(freq_hz)` (log-log interpolation, `None`
//!   outside), `.scaled(multiplier)` (Irwin-style multiples of the ISO 2631-2 base curve);
//!   [`compare_with_limit`]`(&band_rms, &bands, &curve)` -> limit and ratio per band, at the
//!   exact mid-band frequency.
//! - [`PeakLimits::parse_csv`], `.limit_mps2("vertical", f0_hz)` (0.5 sqrt(f0); lateral 0.8).
//!
//! Spectra:
//! - [`amplitude_spectrum`]`(&x, fs, Window)`, [`welch_psd`]`(&x, fs, segment_len)` ->
//!   [`Spectrum`]; [`bin_power`] (one-sided power per FFT bin, sums to the mean square).
//!
//! Peaks: [`abs_max`]`(&x, fs, t0)` -> [`Peak`] (|max|, signed value, index, time);
//! [`peak_envelope`]`(&[&x_p], fs, t0)` per point, or [`peak_envelope_frames`] on time-major
//! frames (`frames[t * points + p]`, the layout of one log message per step), one pass.
//!
//! Safety (paper eq. 15): [`load_transfer`]`(&[Wheel {name, axle, side, vertical_n}], fs, t0,
//! Some(&x_m), &LtrOptions::default())` -> one [`AxleLtr`] per axle and a last one "vehicle":
//! the LTR series, its max/min ([`Extreme`]: value, index, time, x) and [`LiftOff`] events.
//! Sign convention: forces positive in compression, LTR = (F_lee - F_wind) / (F_lee + F_wind),
//! positive when the load moves leeward (+y). [`ltr_series`] for two summed sides.
//! The stated criterion: [`lowpass_zero_phase`]`(&x, fs, cutoff_hz)` on the tyre loads
//! (Butterworth order 2, forward and backward: |H|^2 exactly), then [`held_abs_max`]`(&ltr,
//! &in_zone, hold_samples(min_duration_s, fs))`.
//!
//! Probability of overturning: [`wilson`]`(k, n, 0.95)` (Wilson score interval),
//! [`fit_fragility`]`(&[(u_b, overturned)])` -> [`Fragility`] (lognormal CDF in U_b by maximum
//! likelihood, standard errors from the observed information, [`FitStatus`] for the degenerate
//! cases), [`normal_cdf`], [`normal_quantile`].
//!
//! Decimation: [`Decimator::new`]`(factor, fs, &DecimatorOptions::default())` then
//! `.decimate(&x)`: Kaiser FIR, passband ripple <= 1e-4 to 0.8 x new Nyquist, >= 80 dB above
//! the new Nyquist, zero phase.
//!
//! Errors: [`SignalError`]; [`check_finite`] names the first NaN/inf sample; [`LimitError`]
//! (file:line: message) for limit files.

mod bands;
mod biquad;
mod decimate;
mod error;
mod limits;
mod lowpass;
mod ltr;
mod metrics;
mod peaks;
mod probability;
mod spectrum;
mod weighting;

pub use bands::{
    Band, DEFAULT_FILTER_BANK_ORDER, FilterBank, band_rms_fft, band_rms_from_power, combine_bands,
    third_octave_bands,
};
pub use biquad::{AnalogSection, Biquad, Cascade};
pub use decimate::{Decimator, DecimatorOptions};
pub use error::{SignalError, check_finite};
pub use limits::{LimitComparison, LimitCurve, LimitError, PeakLimits, Status, compare_with_limit};
pub use lowpass::{lowpass_gain, lowpass_zero_phase};
pub use ltr::{
    AxleLtr, Extreme, LiftOff, LtrOptions, Side, Wheel, held_abs_max, hold_samples, lift_offs,
    load_transfer, ltr_series,
};
pub use metrics::{
    COMFORT_THRESHOLDS_MPS2, ComfortClass, ComfortMetrics, ComfortOptions, Integration,
    Realisation, SLOW_TAU_S, comfort_metrics, crest_factor, mtvv, rms, running_rms, sum_of_squares,
    vdv,
};
pub use peaks::{Peak, abs_max, peak_envelope, peak_envelope_frames};
pub use probability::{
    FitStatus, Fragility, fit_fragility, normal_cdf, normal_pdf, normal_quantile, wilson,
};
pub use spectrum::{Spectrum, Window, amplitude_spectrum, bin_power, real_fft, welch_psd};
pub use weighting::{
    FilterDesign, Step, Transition, Weighting, WeightingFilter, WeightingParams,
    weight_in_frequency_domain, weighted_rms_from_power,
};
