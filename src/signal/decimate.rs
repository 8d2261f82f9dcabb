//! Decimation by an integer factor with a linear-phase FIR anti-alias filter (Kaiser-windowed
//! sinc), for logs sampled faster than the analysis needs.
//!
//! With new rate fs' = fs / M: passband 0 .. `passband_fraction` x fs'/2 (default 0.8), stopband
//! from fs'/2 (the new Nyquist, so nothing above it aliases into the output below
//! (2 - passband_fraction) fs'/2). Kaiser's design formulas (Oppenheim & Schafer 7.6) for a
//! ripple delta = 10^(-A/20) in both bands, A = `attenuation_db` (default 80 dB): beta =
//! 0.1102 (A - 8.7), length N = (A - 8) / (2.285 dw) + 1 with dw the transition width in
//! rad/sample. Default: passband ripple <= 1e-4 (0.001 dB), stopband attenuation >= 80 dB.
//! The filter is centred (zero phase): output m is at input sample m M, same time origin. The
//! record is zero-padded at both ends, so the first and last (N - 1)/2 input samples
//! ([`Decimator::edge_s`]) carry the start-up transient.

use super::error::{SignalError, check_sample_rate};
use std::f64::consts::PI;

/// The largest decimation factor accepted.
pub const MAX_FACTOR: usize = 1000;

/// Options of the anti-alias filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecimatorOptions {
    /// Passband edge as a fraction of the new Nyquist frequency.
    pub passband_fraction: f64,
    /// Stopband attenuation and passband ripple as -20 log10(delta), dB.
    pub attenuation_db: f64,
}

impl Default for DecimatorOptions {
    fn default() -> Self {
        DecimatorOptions {
            passband_fraction: 0.8,
            attenuation_db: 80.0,
        }
    }
}

/// A decimator by `factor` for one input sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Decimator {
    /// The decimation factor M.
    pub factor: usize,
    /// The input sample rate, Hz.
    pub sample_rate_hz: f64,
    /// The FIR taps (odd length, symmetric, unit DC gain).
    pub taps: Vec<f64>,
}

/// The modified Bessel function I0 by its power series (converges for all x; |x| < 40 here).
fn bessel_i0(x: f64) -> f64 {
    let mut term = 1.0;
    let mut sum = 1.0;
    let q = x * x / 4.0;
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    sum
}

impl Decimator {
    /// Designs the anti-alias filter for `factor` (>= 1) at `sample_rate_hz`.
    pub fn new(
        factor: usize,
        sample_rate_hz: f64,
        options: &DecimatorOptions,
    ) -> Result<Decimator, SignalError> {
        let fs = check_sample_rate(sample_rate_hz)?;
        // Bounds keep the filter length (about (A - 8) / (2.285 dw)) reasonable.
        if !(1..=MAX_FACTOR).contains(&factor) {
            return Err(SignalError::InvalidParameter {
                name: "decimation factor",
                value: factor as f64,
                expected: "an integer from 1 to 1000",
            });
        }
        let p = options.passband_fraction;
        if !(p > 0.0 && p <= 0.95) {
            return Err(SignalError::InvalidParameter {
                name: "passband_fraction",
                value: p,
                expected: "a fraction of the new Nyquist frequency in (0, 0.95]",
            });
        }
        let a = options.attenuation_db;
        if !(a > 21.0 && a <= 200.0) {
            return Err(SignalError::InvalidParameter {
                name: "attenuation_db",
                value: a,
                expected: "21 to 200 dB (a Kaiser design; 21 dB is the rectangular window)",
            });
        }
        if factor == 1 {
            return Ok(Decimator {
                factor,
                sample_rate_hz: fs,
                taps: vec![1.0],
            });
        }
        // Band edges in cycles/sample of the input: passband p/(2M), stopband 1/(2M).
        let m = factor as f64;
        let (f_pass, f_stop) = (p / (2.0 * m), 1.0 / (2.0 * m));
        let dw = 2.0 * PI * (f_stop - f_pass);
        let beta = 0.1102 * (a - 8.7);
        let len = ((a - 8.0) / (2.285 * dw)).ceil() as usize + 1;
        let half = len / 2; // odd length 2 half + 1
        let fc = (f_pass + f_stop) / 2.0;
        let i0_beta = bessel_i0(beta);
        let mut taps: Vec<f64> = (0..=2 * half)
            .map(|i| {
                let k = i as f64 - half as f64;
                let sinc = if k == 0.0 {
                    2.0 * fc
                } else {
                    (2.0 * PI * fc * k).sin() / (PI * k)
                };
                let r = k / half as f64;
                sinc * bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / i0_beta
            })
            .collect();
        let dc: f64 = taps.iter().sum();
        taps.iter_mut().for_each(|t| *t /= dc);
        Ok(Decimator {
            factor,
            sample_rate_hz: fs,
            taps,
        })
    }

    /// The output sample rate, Hz.
    pub fn output_rate_hz(&self) -> f64 {
        self.sample_rate_hz / self.factor as f64
    }

    /// The span at each end of a record that carries the zero-padding transient, s.
    pub fn edge_s(&self) -> f64 {
        (self.taps.len() / 2) as f64 / self.sample_rate_hz
    }

    /// The filter's amplitude response at `freq_hz` (real: the filter is symmetric).
    pub fn response(&self, freq_hz: f64) -> f64 {
        let half = (self.taps.len() / 2) as f64;
        let w = 2.0 * PI * freq_hz / self.sample_rate_hz;
        self.taps
            .iter()
            .enumerate()
            .map(|(i, t)| t * (w * (i as f64 - half)).cos())
            .sum()
    }

    /// Filters and keeps every `factor`-th sample: ceil(len / factor) outputs, output m at input
    /// sample m x factor.
    pub fn decimate(&self, samples: &[f64]) -> Vec<f64> {
        let n = samples.len();
        let len = self.taps.len();
        let half = len / 2;
        let outputs = n.div_ceil(self.factor);
        // y = sum_j taps[j] x[c + half - j] = sum_k reversed[k] x[c - half + k]: inside the
        // record a forward dot product (four accumulators, fixed order: vectorised, the same
        // bytes everywhere); at the ends only the j that index inside the record.
        let reversed: Vec<f64> = self.taps.iter().rev().copied().collect();
        let edge = |m: usize| {
            let c = m * self.factor; // centre sample
            let j_lo = (c + half + 1).saturating_sub(n);
            let j_hi = (c + half).min(len - 1);
            let mut acc = 0.0;
            for j in j_lo..=j_hi {
                acc += self.taps[j] * samples[c + half - j];
            }
            acc
        };
        let inside = |m: usize| {
            let c = m * self.factor;
            c >= half && c + half < n
        };
        let window = |m: usize| &samples[m * self.factor - half..m * self.factor + half + 1];
        filter_outputs(&reversed, outputs, inside, window, edge)
    }
}

impl Decimator {
    /// The samples [`Decimator::decimate_held`] holds beyond each end of a record: half the
    /// filter, rounded up to whole decimation periods (so that output m stays at input sample
    /// m x factor).
    pub fn hold_samples(&self) -> usize {
        (self.taps.len() / 2).div_ceil(self.factor) * self.factor
    }

    /// The record held at its end values for [`Decimator::hold_samples`] beyond each end,
    /// filtered, and only the outputs at its own samples kept: ceil(len / factor) of them,
    /// output m at input sample m x factor. For a record that starts and ends in a steady
    /// state, where zeros beyond its ends would make a transient.
    ///
    /// The numbers of [`Decimator::decimate`] on the held copy, outputs `hold / factor`
    /// onwards, without copying the record: each output is the same dot product over the same
    /// window, read from the record itself or, near its ends, from a short held copy.
    pub fn decimate_held(&self, samples: &[f64]) -> Vec<f64> {
        let (n, f) = (samples.len(), self.factor);
        if n == 0 {
            return Vec::new();
        }
        let (pad, half) = (self.hold_samples(), self.taps.len() / 2);
        let total = n + 2 * pad;
        // Sample p of the held record.
        let held = |p: usize| samples[p.saturating_sub(pad).min(n - 1)];
        // A window reaching into the first hold ends before pad + 2 half; one reaching into the
        // last starts at n + pad - 2 half or later.
        let head: Vec<f64> = (0..total.min(pad + 2 * half)).map(held).collect();
        let tail_start = (n + pad).saturating_sub(2 * half);
        let tail: Vec<f64> = (tail_start..total).map(held).collect();
        let inside = |m: usize| m * f >= half && m * f + half < n;
        let window = |m: usize| -> &[f64] {
            let c = m * f;
            if inside(m) {
                &samples[c - half..=c + half]
            } else if c < half {
                &head[c + pad - half..=c + pad + half]
            } else {
                &tail[c + pad - half - tail_start..=c + pad + half - tail_start]
            }
        };
        let reversed: Vec<f64> = self.taps.iter().rev().copied().collect();
        let near_end = |m: usize| dot4_many(&reversed, [window(m)])[0];
        filter_outputs(&reversed, n.div_ceil(f), inside, window, near_end)
    }
}

/// Outputs 0..`count` of the filter (`reversed`: its taps in reverse): `window(m)` dotted with
/// the taps where `inside(m)` (the outputs inside form one run), `outside(m)` elsewhere; eight
/// inside outputs at once (the same dots, computed together: eight chains of additions keep the
/// processor's adders busy).
fn filter_outputs<'w, W: Fn(usize) -> &'w [f64]>(
    reversed: &[f64],
    count: usize,
    inside: impl Fn(usize) -> bool,
    window: W,
    outside: impl Fn(usize) -> f64,
) -> Vec<f64> {
    let mut out = Vec::with_capacity(count);
    let mut m = 0;
    while m < count {
        if m + 7 < count && inside(m) && inside(m + 7) {
            out.extend(dot4_many::<8>(
                reversed,
                std::array::from_fn(|i| window(m + i)),
            ));
            m += 8;
        } else {
            out.push(if inside(m) {
                dot4_many(reversed, [window(m)])[0]
            } else {
                outside(m)
            });
            m += 1;
        }
    }
    out
}

/// Dot products of `a` with each of `others` (each as long as `a`), four accumulators in a fixed
/// order: `(sum0 + sum1) + (sum2 + sum3) + tail`, the tail's products summed in order.
fn dot4_many<const L: usize>(a: &[f64], others: [&[f64]; L]) -> [f64; L] {
    let sums = crate::kernels::accumulate4(a, others);
    let whole = a.len() / 4 * 4;
    std::array::from_fn(|l| {
        let tail: f64 = a[whole..]
            .iter()
            .zip(&others[l][whole..])
            .map(|(x, y)| x * y)
            .sum();
        let acc = sums[l];
        (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The held record decimated without the copy gives the copy's numbers, to the bit, for
    /// records shorter than the filter, about as long, and far longer.
    #[test]
    fn decimating_the_held_record_needs_no_copy() {
        for factor in [1, 2, 4, 5] {
            let d = Decimator::new(factor, 1000.0, &DecimatorOptions::default()).unwrap();
            let pad = d.hold_samples();
            assert!(d.decimate_held(&[]).is_empty());
            assert!(pad.is_multiple_of(factor) && pad >= d.taps.len() / 2);
            let lengths = [
                1,
                2,
                7,
                d.taps.len() - 1,
                d.taps.len() + 3,
                3 * d.taps.len() + 1,
                5001,
            ];
            for n in lengths.into_iter().filter(|n| *n > 0) {
                let x: Vec<f64> = (0..n)
                    .map(|i| (0.37 * i as f64).sin() * 1.3 + (i % 7) as f64 * 1e-3)
                    .collect();
                let mut held = vec![x[0]; pad];
                held.extend_from_slice(&x);
                held.extend(std::iter::repeat_n(x[n - 1], pad));
                let copy = d.decimate(&held);
                let expected = &copy[pad / factor..pad / factor + n.div_ceil(factor)];
                let got = d.decimate_held(&x);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&got), bits(expected), "factor {factor}, {n} samples");
            }
        }
    }
}
