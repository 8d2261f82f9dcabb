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
//!
//! # Design
//!
//! Moved from ARCHITECTURE.md, which is now a map.
//!
//! Pure functions on slices and small structs; no IO, no `mcap`/`arrow`; SI units in every name;
//! errors are `SignalError` (thiserror), `LimitError` (file:line: message) for limit files; every
//! function that takes a record and returns `Result` rejects a NaN/inf sample naming its index.
//! No threads inside: callers parallelise over signals or runs; results do not depend on it (FFT
//! plans are cached per thread and depend only on the length). The public API is listed at the top
//! of `src/signal/mod.rs`.
//!
//! | file | owns |
//! |---|---|
//! | `weighting.rs` | ISO 2631-1 Annex A weightings Wk, Wd, Wc, We, Wb: parameters, exact analytic response, one biquad per block (matched design by default, pre-warped bilinear as an option), frequency-domain weighting, weighted rms from bin powers |
//! | `biquad.rs` | analog second-order sections, their digital designs (bilinear with pre-warp; magnitude-matched after Vicanek 2016), a cascade run in one loop (const-generic state) |
//! | `metrics.rs` | rms, running rms (exponential and linear, tau = 1 s), MTVV, VDV, crest factor, Annex C comfort class, `ComfortMetrics` (one `comfort` table row) |
//! | `bands.rs` | IEC 61260-1 base-10 third-octave bands (ISO 2631 numbering, exact centre 10^(x/10), edges, R10 nominal label), band rms by FFT-bin summation (one real FFT per record), Butterworth order-4 filter bank |
//! | `spectrum.rs` | bin powers (Parseval-normalised), one-sided amplitude spectrum (rectangular/Hann), Welch PSD (Hann, 50 %) |
//! | `peaks.rs` | abs max with signed value, index, time; peak envelope per point, also from time-major frames |
//! | `ltr.rs` | paper eq. 15 per axle and whole vehicle, extremes with time and deck position, lift-off runs (start, duration, position); `held_abs_max`: the largest level of abs(LTR) held for n consecutive samples within a mask (the zone), sliding-window minimum |
//! | `lowpass.rs` | zero-phase low-pass of the tyre loads: Butterworth order 2, bilinear pre-warped, forward and backward (|H|^2 = 1 / (1 + (tan(pi f/fs) / tan(pi fc/fs))^4)), ends held |
//! | `probability.rs` | normal CDF (libm erfc) and quantile (Acklam + one Halley step), Wilson score interval, lognormal fragility fit (probit regression on ln U_b, Newton with step halving, observed-information standard errors, `FitStatus` for all-pass, all-fail, separated, not increasing, fails without wind) |
//! | `decimate.rs` | Kaiser-windowed FIR decimator (ripple 1e-4 to 0.8 x new Nyquist, 80 dB above it, zero phase); `decimate_held`: the record held at its end values beyond its ends, only the outputs at its own samples, without copying it (the run logs) |
//! | `limits.rs` | parser of `data/limits/*.csv` (band-rms curves, log-log interpolation; peak limits a = c f0^e), comparison of band rms with a curve |
//!
//! Conventions decided here:
//! - Comfort class: the lower bound of each overlapping Annex C range is the threshold
//!   (0.315 / 0.5 / 0.8 / 1.25 / 2.0 m/s2).
//! - Running rms: exponential from rest, one value per sample; linear over N = round(tau fs)
//!   samples, one value per full window. MTVV is the maximum of either.
//! - Band rms by FFT: bins with f_lower < f <= f_upper, rectangular window over the whole record.
//!   A limit curve is evaluated at the band's exact mid-band frequency, log-log interpolated between
//!   its points, undefined (no limit) outside them.
//! - LTR: tyre forces positive in compression; LTR = (F_lee - F_wind) / (F_lee + F_wind), positive
//!   when load moves leeward (+y); forces are used as given (a guided tyre in tension gives |LTR| > 1;
//!   a lift-off event is a run of force <= threshold, default 0 N; with the unilateral contact, the
//!   default, forces are >= 0 and exactly 0 while a tyre is off).
//! - The stated safety criterion (`analysis::safety`, defaults with sources in
//!   `data/safety/criterion.toml`): the tyre loads low-pass filtered (2 Hz default, recalled from
//!   EN 14067-6, not verified), LTR per axle, the largest level held for `min_duration_s` while the
//!   vehicle's CG is in the zone (default `bridge`); the raw criterion (unfiltered, whole path, any
//!   axle) is reported beside it in `safety` and `critical_wind`.
//! - Weighting filters are accurate to 0.5 % below 30 Hz at 1 kHz (0.09 % measured); below
//!   fs = 512 Hz the accuracy above 0.1 fs degrades (table in `weighting.rs`): use
//!   `weight_in_frequency_domain` or `weighted_rms_from_power` there.
//! - Filter bank: Butterworth order 4, edges pre-warped (exact -3 dB points), unity gain at the
//!   centre; on the four-tone record it reads the tone bands exactly in steady state (30 s settling
//!   skipped), neighbours at -24 dB, and 0.28 dB low at 1 Hz over the whole record from rest
//!   (`settle_s = 0`), as the reference sheet predicts.
//! - Limit numbers that are recalled live only in `data/limits/*.csv`, with source and status in
//!   their header; Irwin's storm curves are `base.scaled(multiplier)`, the multiplier a parameter.
//!
//! Performance (benches/signal.rs, 200 signals x 15 s at 1 kHz = 24 MB, one core, medians of a
//! quiet run; the shared machine varies up to 2x): a sum of the same samples (baseline) 9.4 GB/s;
//! Wk weighting + rms 1.23 GB/s; comfort metrics (weighting, rms, MTVV, VDV, crest) 0.79 GB/s;
//! third-octave band rms by FFT 2.6 GB/s; peak 10.8 GB/s; peak envelope from time-major frames
//! 11.7 GB/s. Per run: every signal weighted + banded + peaked 522 MB/s (ratio 0.055 to the
//! baseline); the realistic mix (200 deck signals banded + peaked, 2 seat signals with full comfort
//! metrics) 1.8 GB/s (ratio 0.19). The 200 MB/s per core goal then leaves the decoder most of the
//! budget.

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
    AxleLtr, Extreme, HIGH_FRACTION, LOCATION_WINDOW_M, LiftOff, LtrOptions, PathLocation, Side,
    Wheel, held_abs_max, hold_samples, lift_offs, load_transfer, ltr_series, path_location,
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
