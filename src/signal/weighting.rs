//! ISO 2631-1:1997 (Annex A; the same parameters as ISO 8041) frequency weightings.
//!
//! With p = j 2 pi f and w_i = 2 pi f_i, a weighting is the product of four blocks:
//! high-pass band limit H_h = 1 / (1 + sqrt2 w1/p + (w1/p)^2), low-pass band limit
//! H_l = 1 / (1 + sqrt2 p/w2 + (p/w2)^2), acceleration-velocity transition
//! H_t = (1 + p/w3) / (1 + p/(Q4 w4) + (p/w4)^2) and upward step
//! H_s = (w5/w6)^2 (1 + p/(Q5 w5) + (p/w5)^2) / (1 + p/(Q6 w6) + (p/w6)^2); an absent ("inf")
//! parameter makes its factor 1. [`WeightingParams::response`] is this analytic response.
//!
//! Realisations: [`WeightingFilter`] is one biquad per block (never one 8th-order polynomial),
//! designed by [`FilterDesign::Matched`] (default) or [`FilterDesign::Bilinear`] (pre-warped);
//! [`weight_in_frequency_domain`] multiplies the spectrum by the analytic response (exact for a
//! periodic record at any sample rate). Accuracy of the filters: weighted rms of steady sines
//! against |W|, Wk and Wd, bounds asserted in tests/signal_weighting.rs (measured error in
//! brackets):
//!
//! | design | fs | bound (measured) |
//! |---|---|---|
//! | matched (default) | 1 kHz | 0.5 % below 30 Hz (0.09 % to 31.5 Hz), 1 % to 80 Hz (0.8 %) |
//! | bilinear | 1 kHz | 0.5 % below 30 Hz (0.23 % at 31.5 Hz), 1.5 % to 80 Hz (1.4 %) |
//! | matched | 512 Hz | 0.5 % to 31.5 Hz (0.37 %), 3 % to 80 Hz (2.7 %) |
//! | matched | 200 Hz | 1 % to 20 Hz (0.8 %), 2.5 % at 31.5 Hz (2.2 %); -16 % at 80 Hz |
//! | matched | 100 Hz | 1.1 % to 10 Hz (1.0 %), 5 % to 20 Hz (4.4 %); -11 % at 40 Hz |
//!
//! The bilinear design is much worse at low rates (-8 % at 20 Hz at fs = 100 Hz): the analog
//! axis is compressed into the Nyquist band. Rule: filter at fs >= 512 Hz, or weight in the
//! frequency domain, when accuracy above 0.1 fs matters.

use super::biquad::{AnalogSection, Biquad, Cascade};
use super::error::{SignalError, check_finite, check_sample_rate};
use super::spectrum::{inverse_real_fft, real_fft};
use rustfft::num_complex::Complex64;
use std::f64::consts::{PI, SQRT_2};

/// The acceleration-velocity transition block: f3 (None = inf, numerator 1), f4 and Q4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// f3, Hz; `None` is "inf".
    pub f3_hz: Option<f64>,
    /// f4, Hz.
    pub f4_hz: f64,
    /// Q4.
    pub q4: f64,
}

/// The upward-step block: f5, Q5, f6, Q6.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// f5, Hz.
    pub f5_hz: f64,
    /// Q5.
    pub q5: f64,
    /// f6, Hz.
    pub f6_hz: f64,
    /// Q6.
    pub q6: f64,
}

/// The parameters of one frequency weighting (ISO 2631-1 Table A.1 form).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightingParams {
    /// f1, the high-pass band limit, Hz (`None`: no band limit).
    pub high_pass_hz: Option<f64>,
    /// f2, the low-pass band limit, Hz (`None`: no band limit).
    pub low_pass_hz: Option<f64>,
    /// The acceleration-velocity transition (`None`: factor 1).
    pub transition: Option<Transition>,
    /// The upward step (`None`: factor 1).
    pub step: Option<Step>,
    /// An overall gain (1 except Wb: 1.024).
    pub gain: f64,
}

/// The standard weightings. Wf (motion sickness) is not built in: its parameters are not in the
/// verified reference sheet; build it with [`WeightingParams`] from a sourced value instead.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Weighting {
    /// Vertical (z), seated or standing, ISO 2631-1.
    Wk,
    /// Horizontal (x, y), ISO 2631-1.
    Wd,
    /// Seat-back x, ISO 2631-1.
    Wc,
    /// Rotational, ISO 2631-1.
    We,
    /// Vertical, BS 6841 / ISO 2631-4 (with its gain 1.024).
    Wb,
}

impl Weighting {
    /// Every built-in weighting.
    pub const ALL: [Weighting; 5] = [
        Weighting::Wk,
        Weighting::Wd,
        Weighting::Wc,
        Weighting::We,
        Weighting::Wb,
    ];

    /// Its name as written in tables ("Wk", ...).
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Wk => "Wk",
            Weighting::Wd => "Wd",
            Weighting::Wc => "Wc",
            Weighting::We => "We",
            Weighting::Wb => "Wb",
        }
    }

    /// Looks a weighting up by name (case-insensitive: "wk", "Wk").
    pub fn from_name(name: &str) -> Option<Weighting> {
        Weighting::ALL
            .into_iter()
            .find(|w| w.name().eq_ignore_ascii_case(name))
    }

    /// Its parameters (human-vibration.md, section 1, verified).
    pub fn params(self) -> WeightingParams {
        let band = |f3, f4, q4| WeightingParams {
            high_pass_hz: Some(0.4),
            low_pass_hz: Some(100.0),
            transition: Some(Transition {
                f3_hz: Some(f3),
                f4_hz: f4,
                q4,
            }),
            step: None,
            gain: 1.0,
        };
        match self {
            Weighting::Wk => WeightingParams {
                step: Some(Step {
                    f5_hz: 2.37,
                    q5: 0.91,
                    f6_hz: 3.35,
                    q6: 0.91,
                }),
                ..band(12.5, 12.5, 0.63)
            },
            Weighting::Wd => band(2.0, 2.0, 0.63),
            Weighting::Wc => band(8.0, 8.0, 0.63),
            Weighting::We => band(1.0, 1.0, 0.63),
            Weighting::Wb => WeightingParams {
                step: Some(Step {
                    f5_hz: 2.5,
                    q5: 0.9,
                    f6_hz: 4.0,
                    q6: 0.95,
                }),
                gain: 1.024,
                ..band(16.0, 16.0, 0.55)
            },
        }
    }

    /// |W(f)|.
    pub fn magnitude(self, freq_hz: f64) -> f64 {
        self.params().magnitude(freq_hz)
    }
}

impl std::fmt::Display for Weighting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How the analog blocks become digital biquads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FilterDesign {
    /// Poles mapped by z = exp(sT), numerator matched in magnitude at DC, Nyquist and the
    /// block's own frequency (capped at fs/4): accurate up to near Nyquist at any fs.
    #[default]
    Matched,
    /// Bilinear transform, each block pre-warped at its own frequency when that lies below
    /// 0.45 fs (plain transform otherwise): exact at those frequencies, compressed near Nyquist.
    Bilinear,
}

/// One block as an analog section with its characteristic frequency (for pre-warping/matching).
struct Block {
    section: AnalogSection,
    freq_hz: f64,
}

impl WeightingParams {
    fn blocks(&self) -> Vec<Block> {
        let w = |f: f64| 2.0 * PI * f;
        let mut blocks = Vec::with_capacity(4);
        if let Some(f1) = self.high_pass_hz {
            // p^2 / (p^2 + sqrt2 w1 p + w1^2)
            let w1 = w(f1);
            blocks.push(Block {
                section: AnalogSection {
                    num: [0.0, 0.0, 1.0],
                    den: [w1 * w1, SQRT_2 * w1, 1.0],
                },
                freq_hz: f1,
            });
        }
        if let Some(f2) = self.low_pass_hz {
            // w2^2 / (p^2 + sqrt2 w2 p + w2^2)
            let w2 = w(f2);
            blocks.push(Block {
                section: AnalogSection {
                    num: [w2 * w2, 0.0, 0.0],
                    den: [w2 * w2, SQRT_2 * w2, 1.0],
                },
                freq_hz: f2,
            });
        }
        if let Some(t) = self.transition {
            // (1 + p/w3) w4^2 / (p^2 + w4/Q4 p + w4^2)
            let w4 = w(t.f4_hz);
            let n1 = t.f3_hz.map_or(0.0, |f3| 1.0 / w(f3));
            blocks.push(Block {
                section: AnalogSection {
                    num: [w4 * w4, w4 * w4 * n1, 0.0],
                    den: [w4 * w4, w4 / t.q4, 1.0],
                },
                freq_hz: t.f4_hz,
            });
        }
        if let Some(s) = self.step {
            // (w5/w6)^2 (1 + p/(Q5 w5) + (p/w5)^2) / (1 + p/(Q6 w6) + (p/w6)^2)
            //   = (p^2 + w5/Q5 p + w5^2) / (p^2 + w6/Q6 p + w6^2)
            let (w5, w6) = (w(s.f5_hz), w(s.f6_hz));
            blocks.push(Block {
                section: AnalogSection {
                    num: [w5 * w5, w5 / s.q5, 1.0],
                    den: [w6 * w6, w6 / s.q6, 1.0],
                },
                freq_hz: (s.f5_hz * s.f6_hz).sqrt(),
            });
        }
        blocks
    }

    /// The analytic complex response W(j 2 pi f).
    pub fn response(&self, freq_hz: f64) -> Complex64 {
        self.blocks()
            .iter()
            .fold(Complex64::new(self.gain, 0.0), |acc, b| {
                acc * b.section.response(freq_hz)
            })
    }

    /// |W(f)|.
    pub fn magnitude(&self, freq_hz: f64) -> f64 {
        self.response(freq_hz).norm()
    }
}

/// A weighting realised as cascaded biquads for one sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightingFilter {
    /// The weighting's parameters.
    pub params: WeightingParams,
    /// The sample rate the biquads are designed for, Hz.
    pub sample_rate_hz: f64,
    /// The biquads, one per block.
    pub cascade: Cascade,
}

impl WeightingFilter {
    /// Designs the filter; errors on a bad sample rate.
    pub fn new(
        params: &WeightingParams,
        sample_rate_hz: f64,
        design: FilterDesign,
    ) -> Result<Self, SignalError> {
        let fs = check_sample_rate(sample_rate_hz)?;
        let sections: Vec<Biquad> = params
            .blocks()
            .iter()
            .map(|b| match design {
                FilterDesign::Matched => b.section.matched(fs, b.freq_hz.min(fs / 4.0)),
                FilterDesign::Bilinear => {
                    let prewarp = (b.freq_hz < 0.45 * fs).then_some(b.freq_hz);
                    b.section.bilinear(fs, prewarp)
                }
            })
            .collect();
        Ok(WeightingFilter {
            params: *params,
            sample_rate_hz: fs,
            cascade: Cascade::new(sections, params.gain),
        })
    }

    /// The standard weighting `w` with the default design.
    pub fn standard(w: Weighting, sample_rate_hz: f64) -> Result<Self, SignalError> {
        WeightingFilter::new(&w.params(), sample_rate_hz, FilterDesign::default())
    }

    /// Filters in place, from rest. A NaN/inf sample propagates into every later output (check
    /// records from outside with [`super::check_finite`] first; the metrics functions do).
    pub fn apply(&self, samples: &mut [f64]) {
        self.cascade.filter_in_place(samples);
    }

    /// Filters into a new vector, from rest.
    pub fn filter(&self, samples: &[f64]) -> Vec<f64> {
        self.cascade.filter(samples)
    }

    /// The digital filter's complex response at `freq_hz`.
    pub fn response(&self, freq_hz: f64) -> Complex64 {
        self.cascade.response(freq_hz, self.sample_rate_hz)
    }
}

/// Weights a record in the frequency domain: real FFT, multiply bin k by W(f_k), inverse FFT.
/// Exact for a record that is periodic over its length (the FFT treats it so: a transient at
/// the start wraps around); at any sample rate. The Nyquist bin of an even-length record is
/// multiplied by |W(fs/2)| (it must stay real).
pub fn weight_in_frequency_domain(
    params: &WeightingParams,
    samples: &[f64],
    sample_rate_hz: f64,
) -> Result<Vec<f64>, SignalError> {
    let fs = check_sample_rate(sample_rate_hz)?;
    let n = samples.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    check_finite(samples)?;
    let mut spectrum = real_fft(samples);
    let df = fs / n as f64;
    let last = spectrum.len() - 1;
    for (k, bin) in spectrum.iter_mut().enumerate() {
        let w = params.response(k as f64 * df);
        *bin *= if k == 0 || (n.is_multiple_of(2) && k == last) {
            Complex64::new(w.norm(), 0.0)
        } else {
            w
        } / n as f64;
    }
    let out = inverse_real_fft(&mut spectrum, n);
    Ok(out)
}

/// The weighted rms from the one-sided power per FFT bin ([`super::bin_power`]; bin k at
/// k df): sqrt(sum_k |W(k df)|^2 p_k). Equals the rms of [`weight_in_frequency_domain`]'s output
/// (Parseval) without the inverse FFT, so one forward FFT serves both the bands and a_w.
pub fn weighted_rms_from_power(params: &WeightingParams, power: &[f64], df_hz: f64) -> f64 {
    power
        .iter()
        .enumerate()
        .map(|(k, p)| params.response(k as f64 * df_hz).norm_sqr() * p)
        .sum::<f64>()
        .sqrt()
}
