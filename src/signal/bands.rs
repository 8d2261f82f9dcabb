//! One-third-octave bands, IEC 61260-1:2014 base 10, ISO 2631 numbering: band x has the exact
//! mid-band frequency f_m = 10^(x/10) Hz (x = 0 at 1 Hz; IEC numbers it x - 30 with 1 kHz as
//! reference), edges f_m 10^(-1/20) and f_m 10^(+1/20), and the R10 preferred number as its
//! nominal label (1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8 x 10^n).
//!
//! Band rms two ways: [`band_rms_fft`] sums the one-sided power of the FFT bins with
//! f_lower < f <= f_upper (one real FFT for all bands; exact for tones on bins, and the band
//! powers add up to the record's mean square), and [`FilterBank`], Butterworth band-pass filters
//! (order 4 by default: class 1 at mid-band, sheet section 3).

use super::biquad::{Biquad, Cascade};
use super::error::{SignalError, check_record, check_sample_rate};
use super::spectrum::bin_power;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// The R10 preferred numbers, the mantissas of the nominal labels.
const R10: [f64; 10] = [1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0];

/// One one-third-octave band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Band number x (ISO 2631: 0 at 1 Hz, 10 at 10 Hz, -10 at 0.1 Hz).
    pub index: i32,
    /// Exact mid-band frequency 10^(x/10), Hz.
    pub center_hz: f64,
    /// Lower edge f_m 10^(-1/20), Hz.
    pub lower_hz: f64,
    /// Upper edge f_m 10^(+1/20), Hz.
    pub upper_hz: f64,
    /// Nominal (R10) mid-band frequency, Hz.
    pub nominal_hz: f64,
}

impl Band {
    /// Band number `index`.
    pub fn from_index(index: i32) -> Band {
        let center_hz = 10f64.powf(index as f64 / 10.0);
        let decade = index.div_euclid(10);
        let nominal_hz = R10[index.rem_euclid(10) as usize] * 10f64.powi(decade);
        Band {
            index,
            center_hz,
            lower_hz: center_hz * 10f64.powf(-0.05),
            upper_hz: center_hz * 10f64.powf(0.05),
            nominal_hz,
        }
    }

    /// The nominal label as printed in tables ("0.315", "1.25", "31.5", "100").
    pub fn nominal_label(&self) -> String {
        // The R10 mantissa has at most 3 significant figures.
        let decimals = (2 - self.nominal_hz.log10().floor() as i32).max(0) as usize;
        let s = format!("{:.*}", decimals, self.nominal_hz);
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// The bands from the one whose passband contains `f_min_hz` to the one that contains
/// `f_max_hz` (so nominal limits such as 0.1 and 80 Hz select the bands labelled 0.1 .. 80).
pub fn third_octave_bands(f_min_hz: f64, f_max_hz: f64) -> Result<Vec<Band>, SignalError> {
    let lo = super::error::check_positive("lowest band frequency f_min_hz", f_min_hz)?;
    let hi = super::error::check_positive("highest band frequency f_max_hz", f_max_hz)?;
    if hi < lo {
        return Err(SignalError::InvalidParameter {
            name: "highest band frequency f_max_hz",
            value: hi,
            expected: "at least f_min_hz",
        });
    }
    let first = (10.0 * lo.log10()).round() as i32;
    let last = (10.0 * hi.log10()).round() as i32;
    Ok((first..=last).map(Band::from_index).collect())
}

/// The first and one-past-last FFT bin with lower < k df <= upper.
fn bin_range(band: &Band, df_hz: f64, bins: usize) -> (usize, usize) {
    let mut k0 = (band.lower_hz / df_hz).floor().max(0.0) as usize;
    while k0 < bins && k0 as f64 * df_hz <= band.lower_hz {
        k0 += 1;
    }
    let mut k1 = k0;
    while k1 < bins && k1 as f64 * df_hz <= band.upper_hz {
        k1 += 1;
    }
    (k0, k1)
}

/// Band rms from the one-sided power per bin (`bin_power`, bins k df): the square root of the
/// sum of the bins with lower < f <= upper. Bands beyond the last bin read 0.
pub fn band_rms_from_power(power: &[f64], df_hz: f64, bands: &[Band]) -> Vec<f64> {
    bands
        .iter()
        .map(|b| {
            let (k0, k1) = bin_range(b, df_hz, power.len());
            power[k0..k1].iter().sum::<f64>().sqrt()
        })
        .collect()
}

/// Band rms of a record by FFT-bin summation (one real FFT for all bands, rectangular window,
/// whole record). A tone on a bin contributes exactly its mean square to its band.
pub fn band_rms_fft(
    samples: &[f64],
    sample_rate_hz: f64,
    bands: &[Band],
) -> Result<Vec<f64>, SignalError> {
    let fs = check_sample_rate(sample_rate_hz)?;
    check_record("a band rms", samples, 1)?;
    let power = bin_power(samples);
    Ok(band_rms_from_power(
        &power,
        fs / samples.len() as f64,
        bands,
    ))
}

/// Overall rms from band rms values, each band weighted by a factor (e.g. |W| at its mid-band
/// frequency): sqrt(sum (w_i a_i)^2) (ISO 2631-1 eq. 6).
pub fn combine_bands(band_rms: &[f64], factors: &[f64]) -> Result<f64, SignalError> {
    if band_rms.len() != factors.len() {
        return Err(SignalError::LengthMismatch {
            what: "combining band rms with factors",
            left: band_rms.len(),
            right: factors.len(),
        });
    }
    Ok(band_rms
        .iter()
        .zip(factors)
        .map(|(a, w)| (a * w).powi(2))
        .sum::<f64>()
        .sqrt())
}

/// A bank of Butterworth band-pass filters, one per band, as biquad cascades.
///
/// Design: the order-N analog low-pass prototype, low-pass to band-pass transform with the band
/// edges pre-warped (so the digital -3 dB points are the exact band edges), bilinear transform
/// pole by pole (N biquads per band, zeros at z = 1 and z = -1), unity gain at the centre.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterBank {
    /// The bands.
    pub bands: Vec<Band>,
    /// The sample rate, Hz.
    pub sample_rate_hz: f64,
    /// One cascade per band.
    pub filters: Vec<Cascade>,
}

/// The default Butterworth prototype order (order 3 fails class 1, 4 and 6 pass).
pub const DEFAULT_FILTER_BANK_ORDER: usize = 4;

impl FilterBank {
    /// Designs the bank; every band's upper edge must lie below 0.45 fs.
    pub fn new(bands: &[Band], sample_rate_hz: f64, order: usize) -> Result<Self, SignalError> {
        let fs = check_sample_rate(sample_rate_hz)?;
        if !(1..=12).contains(&order) {
            return Err(SignalError::InvalidParameter {
                name: "filter bank order",
                value: order as f64,
                expected: "an order from 1 to 12",
            });
        }
        if let Some(b) = bands.iter().find(|b| b.upper_hz >= 0.45 * fs) {
            return Err(SignalError::InvalidParameter {
                name: "band upper edge (Hz)",
                value: b.upper_hz,
                expected: "below 0.45 x the sample rate",
            });
        }
        let filters = bands
            .iter()
            .map(|b| butterworth_band_pass(b, fs, order))
            .collect();
        Ok(FilterBank {
            bands: bands.to_vec(),
            sample_rate_hz: fs,
            filters,
        })
    }

    /// Band rms: each band filtered from rest, the first `settle_s` seconds discarded (the
    /// filters' start-up transient), rms of the rest.
    pub fn band_rms(&self, samples: &[f64], settle_s: f64) -> Result<Vec<f64>, SignalError> {
        check_record("a filter-bank band rms", samples, 1)?;
        let skip = (settle_s.max(0.0) * self.sample_rate_hz).round() as usize;
        if skip >= samples.len() {
            return Err(SignalError::TooShort {
                what: "a filter-bank band rms after its settling time",
                needed: skip + 1,
                got: samples.len(),
            });
        }
        let mut buf = vec![0.0; samples.len()];
        Ok(self
            .filters
            .iter()
            .map(|f| {
                buf.copy_from_slice(samples);
                f.filter_in_place(&mut buf);
                super::metrics::rms(&buf[skip..])
            })
            .collect())
    }
}

fn butterworth_band_pass(band: &Band, fs: f64, order: usize) -> Cascade {
    let k = 2.0 * fs;
    let warp = |f: f64| k * (PI * f / fs).tan();
    let (w_lo, w_hi) = (warp(band.lower_hz), warp(band.upper_hz));
    let w0_sq = w_lo * w_hi;
    let bw = w_hi - w_lo;
    // Low-pass prototype poles in the upper half plane (and the real pole for odd order); each
    // gives two band-pass poles, roots of s^2 - p B s + w0^2; each band-pass pole with its
    // conjugate is one biquad.
    let mut poles = Vec::with_capacity(order);
    for i in 0..order.div_ceil(2) {
        let theta = PI * (2 * i + 1 + order) as f64 / (2 * order) as f64;
        let p = Complex64::from_polar(1.0, theta);
        let pb = p * bw;
        let root = (pb * pb - 4.0 * w0_sq).sqrt();
        let (s1, s2) = ((pb + root) / 2.0, (pb - root) / 2.0);
        if order % 2 == 1 && i == order / 2 {
            // The real prototype pole -1: its two band-pass poles are a conjugate pair.
            poles.push(s1);
        } else {
            poles.push(s1);
            poles.push(s2);
        }
    }
    let sections: Vec<Biquad> = poles
        .iter()
        .map(|s| {
            let z = (k + s) / (k - s);
            Biquad {
                b0: 1.0,
                b1: 0.0,
                b2: -1.0,
                a1: -2.0 * z.re,
                a2: z.norm_sqr(),
            }
        })
        .collect();
    // Unity gain at the digital image of w0, split evenly over the sections.
    let f0 = fs / PI * (w0_sq.sqrt() / k).atan();
    let sections: Vec<Biquad> = sections
        .into_iter()
        .map(|q| {
            let g = 1.0 / q.response(f0, fs).norm();
            Biquad { b0: g, b2: -g, ..q }
        })
        .collect();
    Cascade::new(sections, 1.0)
}
