//! Spectra: the one-sided power of each FFT bin (the building block of band rms and of the
//! frequency-domain weighting), the one-sided amplitude spectrum and the Welch PSD.
//!
//! FFTs are real-to-complex (realfft over rustfft), planned once per length per thread and
//! reused: the plan depends only on the length, so results are the same bytes on every thread.

use super::error::{SignalError, check_record, check_sample_rate};
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex64;
use std::cell::RefCell;
use std::f64::consts::PI;

thread_local! {
    static PLANNER: RefCell<RealFftPlanner<f64>> = RefCell::new(RealFftPlanner::new());
}

/// Runs `f` with the forward and inverse real FFT plans of length `n` (cached per thread).
pub(crate) fn with_real_fft<R>(
    n: usize,
    f: impl FnOnce(&dyn RealToComplex<f64>, &dyn ComplexToReal<f64>) -> R,
) -> R {
    let (forward, inverse) = PLANNER.with(|p| {
        let mut p = p.borrow_mut();
        (p.plan_fft_forward(n), p.plan_fft_inverse(n))
    });
    f(forward.as_ref(), inverse.as_ref())
}

/// The complex spectrum X_k, k = 0..=n/2, of a real record (unnormalised: X_0 = sum x).
pub fn real_fft(samples: &[f64]) -> Vec<Complex64> {
    let n = samples.len();
    if n == 0 {
        return Vec::new();
    }
    with_real_fft(n, |forward, _| {
        let mut input = samples.to_vec();
        let mut out = forward.make_output_vec();
        forward
            .process(&mut input, &mut out)
            .expect("buffer sizes from the plan");
        out
    })
}

/// The real record of length `n` whose spectrum is `spectrum` (k = 0..=n/2; unnormalised: the
/// inverse of [`real_fft`] times n). The DC bin, and for even n the Nyquist bin, must be real.
pub(crate) fn inverse_real_fft(spectrum: &mut [Complex64], n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n];
    if n > 0 {
        with_real_fft(n, |_, inverse| {
            inverse
                .process(spectrum, &mut out)
                .expect("buffer sizes from the plan and real DC/Nyquist bins");
        });
    }
    out
}

/// The one-sided factor of bin k of an n-point real FFT: 1 at DC and (even n) Nyquist, else 2.
fn one_sided_factor(k: usize, n: usize) -> f64 {
    if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
        1.0
    } else {
        2.0
    }
}

/// The one-sided power p_k (unit^2) of each bin k = 0..=n/2 at f_k = k fs / n, rectangular
/// window: p_0 = |X_0|^2 / n^2, p_k = 2 |X_k|^2 / n^2, and p_{n/2} = |X_{n/2}|^2 / n^2 for even
/// n, so that sum_k p_k = mean(x^2) (Parseval). A sine of amplitude a on bin k has p_k = a^2/2.
pub fn bin_power(samples: &[f64]) -> Vec<f64> {
    let n = samples.len();
    let scale = 1.0 / (n as f64 * n as f64);
    real_fft(samples)
        .iter()
        .enumerate()
        .map(|(k, x)| one_sided_factor(k, n) * x.norm_sqr() * scale)
        .collect()
}

/// A spectrum on a uniform frequency grid f_k = k df.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Frequency of each value, Hz.
    pub freq_hz: Vec<f64>,
    /// The values (amplitude in the signal's unit, or PSD in unit^2/Hz).
    pub values: Vec<f64>,
    /// The frequency resolution, Hz.
    pub df_hz: f64,
}

/// The window applied before an FFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Window {
    /// No window: exact amplitudes for tones on bins, leakage otherwise.
    #[default]
    Rectangular,
    /// Periodic Hann window (w_n = sin^2(pi n / N)); amplitude corrected by its coherent gain 1/2.
    Hann,
}

fn hann(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (PI * i as f64 / n as f64).sin().powi(2))
        .collect()
}

/// The one-sided amplitude spectrum of the whole record: a sine of amplitude a at a bin
/// frequency reads a (a constant c reads |c| at 0 Hz). With [`Window::Hann`] the amplitude is
/// divided by the window's coherent gain (its mean, 1/2).
pub fn amplitude_spectrum(
    samples: &[f64],
    sample_rate_hz: f64,
    window: Window,
) -> Result<Spectrum, SignalError> {
    let fs = check_sample_rate(sample_rate_hz)?;
    check_record("an amplitude spectrum", samples, 1)?;
    let n = samples.len();
    let (spectrum, coherent_gain) = match window {
        Window::Rectangular => (real_fft(samples), 1.0),
        Window::Hann => {
            let w = hann(n);
            let x: Vec<f64> = samples.iter().zip(&w).map(|(x, w)| x * w).collect();
            (real_fft(&x), w.iter().sum::<f64>() / n as f64)
        }
    };
    let df_hz = fs / n as f64;
    let scale = 1.0 / (n as f64 * coherent_gain);
    Ok(Spectrum {
        freq_hz: (0..spectrum.len()).map(|k| k as f64 * df_hz).collect(),
        values: spectrum
            .iter()
            .enumerate()
            .map(|(k, x)| one_sided_factor(k, n) * x.norm() * scale)
            .collect(),
        df_hz,
    })
}

/// Welch's one-sided power spectral density (unit^2/Hz): segments of `segment_len` samples,
/// periodic Hann window, 50 % overlap (hop = segment_len / 2), no detrending, trailing samples
/// that do not fill a segment are not used. Normalised so that sum_k PSD_k df equals the mean of
/// the segments' window-weighted mean squares sum (w x)^2 / sum w^2 (Parseval), which is the
/// mean square of a stationary signal.
pub fn welch_psd(
    samples: &[f64],
    sample_rate_hz: f64,
    segment_len: usize,
) -> Result<Spectrum, SignalError> {
    let fs = check_sample_rate(sample_rate_hz)?;
    if segment_len < 2 {
        return Err(SignalError::InvalidParameter {
            name: "segment_len",
            value: segment_len as f64,
            expected: "at least 2 samples",
        });
    }
    check_record("a Welch PSD", samples, segment_len)?;
    let w = hann(segment_len);
    let sum_w2: f64 = w.iter().map(|v| v * v).sum();
    let hop = segment_len / 2;
    let segments = (samples.len() - segment_len) / hop + 1;
    let bins = segment_len / 2 + 1;
    let mut acc = vec![0.0; bins];
    with_real_fft(segment_len, |forward, _| {
        let mut buf = vec![0.0; segment_len];
        let mut out = forward.make_output_vec();
        for s in 0..segments {
            let seg = &samples[s * hop..s * hop + segment_len];
            for ((b, x), w) in buf.iter_mut().zip(seg).zip(&w) {
                *b = x * w;
            }
            forward
                .process(&mut buf, &mut out)
                .expect("buffer sizes from the plan");
            for (a, x) in acc.iter_mut().zip(&out) {
                *a += x.norm_sqr();
            }
        }
    });
    let df_hz = fs / segment_len as f64;
    let scale = 1.0 / (fs * sum_w2 * segments as f64);
    Ok(Spectrum {
        freq_hz: (0..bins).map(|k| k as f64 * df_hz).collect(),
        values: acc
            .iter()
            .enumerate()
            .map(|(k, a)| one_sided_factor(k, segment_len) * a * scale)
            .collect(),
        df_hz,
    })
}
