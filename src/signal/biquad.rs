//! Second-order sections: analog prototypes H(s), their digital realisations (bilinear transform
//! with pre-warping, or magnitude-matched), and a cascade that filters in one tight loop.
//!
//! A cascade of biquads is the numerically safe realisation of a high-order filter: one 8th-order
//! polynomial loses 0.16 % at 1 Hz at 1 kHz (human-vibration.md, section 1), each section alone
//! does not. Sections use the transposed direct form II, which keeps its state small near z = 1.

use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// An analog second-order section H(s) = (n0 + n1 s + n2 s^2) / (d0 + d1 s + d2 s^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalogSection {
    /// Numerator coefficients in rising powers of s (s in rad/s).
    pub num: [f64; 3],
    /// Denominator coefficients in rising powers of s.
    pub den: [f64; 3],
}

impl AnalogSection {
    /// The complex response at `freq_hz` (s = j 2 pi f).
    pub fn response(&self, freq_hz: f64) -> Complex64 {
        let s = Complex64::new(0.0, 2.0 * PI * freq_hz);
        let n = self.num[0] + s * (self.num[1] + s * self.num[2]);
        let d = self.den[0] + s * (self.den[1] + s * self.den[2]);
        n / d
    }

    /// |H(j 2 pi f)|^2.
    pub fn magnitude_squared(&self, freq_hz: f64) -> f64 {
        self.response(freq_hz).norm_sqr()
    }

    /// Bilinear transform s = k (1 - 1/z) / (1 + 1/z) with k = w0 / tan(w0 T / 2), so that the
    /// digital response equals the analog one exactly at `prewarp_hz` (which must lie below the
    /// Nyquist frequency). `prewarp_hz = None` is the plain transform, k = 2 fs.
    pub fn bilinear(&self, sample_rate_hz: f64, prewarp_hz: Option<f64>) -> Biquad {
        let k = match prewarp_hz {
            Some(f0) => {
                let w0 = 2.0 * PI * f0;
                w0 / (w0 / (2.0 * sample_rate_hz)).tan()
            }
            None => 2.0 * sample_rate_hz,
        };
        let map = |c: &[f64; 3]| {
            [
                c[0] + c[1] * k + c[2] * k * k,
                2.0 * c[0] - 2.0 * c[2] * k * k,
                c[0] - c[1] * k + c[2] * k * k,
            ]
        };
        let b = map(&self.num);
        let a = map(&self.den);
        Biquad {
            b0: b[0] / a[0],
            b1: b[1] / a[0],
            b2: b[2] / a[0],
            a1: a[1] / a[0],
            a2: a[2] / a[0],
        }
    }

    /// Magnitude-matched design (after M. Vicanek, "Matched second order digital filters", 2016):
    /// the poles are mapped exactly, z = exp(s T) (impulse invariance of the poles), and the
    /// numerator is chosen so that the digital |H|^2 equals the analog one at DC, at the Nyquist
    /// frequency and at `match_hz`. Unlike the bilinear transform this does not compress the
    /// analog frequency axis into the Nyquist band, so it stays accurate when the section's
    /// frequencies approach or exceed fs/2. The result is minimum-phase.
    pub fn matched(&self, sample_rate_hz: f64, match_hz: f64) -> Biquad {
        let t = 1.0 / sample_rate_hz;
        let [d0, d1, d2] = self.den;
        let (a1, a2) = if d2 == 0.0 {
            // One real pole s = -d0 / d1.
            (-(-d0 / d1 * t).exp(), 0.0)
        } else {
            let (p, q) = (d1 / d2, d0 / d2); // s^2 + p s + q
            let disc = p * p / 4.0 - q;
            let decay = (-p / 2.0 * t).exp();
            if disc < 0.0 {
                (-2.0 * decay * ((-disc).sqrt() * t).cos(), (-p * t).exp())
            } else {
                (-2.0 * decay * (disc.sqrt() * t).cosh(), (-p * t).exp())
            }
        };
        // |A(e^jw)|^2 = A0 phi0 + A1 phi1 + A2 phi2 with phi1 = sin^2(w/2), phi0 = 1 - phi1,
        // phi2 = 4 phi0 phi1; likewise for the numerator (Vicanek, eqs. 5-7).
        let big_a = [(1.0 + a1 + a2).powi(2), (1.0 - a1 + a2).powi(2), -4.0 * a2];
        let phis = |f: f64| {
            let phi1 = (PI * f * t).sin().powi(2);
            let phi0 = 1.0 - phi1;
            (phi0, phi1, 4.0 * phi0 * phi1)
        };
        let nyquist_hz = sample_rate_hz / 2.0;
        let b0_big = big_a[0] * self.magnitude_squared(0.0);
        let b1_big = big_a[1] * self.magnitude_squared(nyquist_hz);
        let (p0, p1, p2) = phis(match_hz);
        let den_at = big_a[0] * p0 + big_a[1] * p1 + big_a[2] * p2;
        let b2_big = (self.magnitude_squared(match_hz) * den_at - b0_big * p0 - b1_big * p1) / p2;
        let (r0, r1) = (b0_big.sqrt(), b1_big.sqrt());
        let sum = (r0 + r1) / 2.0; // b0 + b2
        let b1 = (r0 - r1) / 2.0;
        // b0 b2 = -B2/4: b0, b2 are the roots of x^2 - sum x - B2/4; the larger one is b0
        // (zeros inside the unit circle). A negative discriminant means the three targets
        // cannot be met exactly: the closest realisable numerator has a double zero.
        let root = (sum * sum + b2_big).max(0.0).sqrt();
        Biquad {
            b0: (sum + root) / 2.0,
            b1,
            b2: (sum - root) / 2.0,
            a1,
            a2,
        }
    }
}

/// A digital biquad (a0 = 1): y = b0 x + b1 x[-1] + b2 x[-2] - a1 y[-1] - a2 y[-2].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Feed-forward coefficients.
    pub b0: f64,
    /// Feed-forward coefficient of x[n-1].
    pub b1: f64,
    /// Feed-forward coefficient of x[n-2].
    pub b2: f64,
    /// Feedback coefficient of y[n-1].
    pub a1: f64,
    /// Feedback coefficient of y[n-2].
    pub a2: f64,
}

impl Biquad {
    /// The complex response at `freq_hz` for the sample rate `sample_rate_hz`.
    pub fn response(&self, freq_hz: f64, sample_rate_hz: f64) -> Complex64 {
        let zi = Complex64::from_polar(1.0, -2.0 * PI * freq_hz / sample_rate_hz);
        let n = self.b0 + zi * (self.b1 + zi * self.b2);
        let d = 1.0 + zi * (self.a1 + zi * self.a2);
        n / d
    }

    /// One step of the transposed direct form II with state `s`.
    #[inline(always)]
    fn step(&self, s: &mut [f64; 2], x: f64) -> f64 {
        let y = self.b0 * x + s[0];
        s[0] = self.b1 * x - self.a1 * y + s[1];
        s[1] = self.b2 * x - self.a2 * y;
        y
    }
}

/// A cascade of biquads, run from rest (zero initial state) over a whole record.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Cascade {
    /// The sections, applied in order.
    pub sections: Vec<Biquad>,
    /// A gain applied to the output.
    pub gain: f64,
}

impl Cascade {
    /// A cascade of `sections` with overall `gain`.
    pub fn new(sections: Vec<Biquad>, gain: f64) -> Self {
        Cascade { sections, gain }
    }

    /// The complex response at `freq_hz`.
    pub fn response(&self, freq_hz: f64, sample_rate_hz: f64) -> Complex64 {
        self.sections
            .iter()
            .fold(Complex64::new(self.gain, 0.0), |acc, s| {
                acc * s.response(freq_hz, sample_rate_hz)
            })
    }

    /// Filters `samples` in place, from rest.
    pub fn filter_in_place(&self, samples: &mut [f64]) {
        // All sections advance per sample, so the out-of-order core overlaps the sections'
        // recurrences; a const-generic state array keeps them in registers.
        match self.sections.as_slice() {
            [] => {}
            [a] => run(&[*a], samples),
            [a, b] => run(&[*a, *b], samples),
            [a, b, c] => run(&[*a, *b, *c], samples),
            [a, b, c, d] => run(&[*a, *b, *c, *d], samples),
            [a, b, c, d, e] => run(&[*a, *b, *c, *d, *e], samples),
            [a, b, c, d, e, f] => run(&[*a, *b, *c, *d, *e, *f], samples),
            many => {
                for chunk in many.chunks(4) {
                    Cascade::new(chunk.to_vec(), 1.0).filter_in_place(samples);
                }
            }
        }
        if self.gain != 1.0 {
            samples.iter_mut().for_each(|v| *v *= self.gain);
        }
    }

    /// Filters `samples` into a new vector, from rest.
    pub fn filter(&self, samples: &[f64]) -> Vec<f64> {
        let mut out = samples.to_vec();
        self.filter_in_place(&mut out);
        out
    }
}

fn run<const N: usize>(sections: &[Biquad; N], samples: &mut [f64]) {
    let mut state = [[0.0f64; 2]; N];
    for v in samples.iter_mut() {
        let mut x = *v;
        for (section, s) in sections.iter().zip(state.iter_mut()) {
            x = section.step(s, x);
        }
        *v = x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A first-order-like low-pass w0/(s + w0) written as a second-order section with d2 = 0.
    fn first_order(f0_hz: f64) -> AnalogSection {
        let w0 = 2.0 * PI * f0_hz;
        AnalogSection {
            num: [w0, 0.0, 0.0],
            den: [w0, 1.0, 0.0],
        }
    }

    #[test]
    fn bilinear_is_exact_at_the_prewarp_frequency() {
        // Oracle: the pre-warped bilinear map sends analog w0 to digital w0 exactly.
        let s = first_order(30.0);
        let d = s.bilinear(200.0, Some(30.0));
        let rel = (d.response(30.0, 200.0).norm() / s.response(30.0).norm() - 1.0).abs();
        assert!(rel < 1e-12, "{rel}");
        // DC gain is preserved by any bilinear map.
        assert!((d.response(0.0, 200.0).norm() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn matched_meets_its_three_targets() {
        // Oracle: by construction |H_d| = |H_a| at DC, at Nyquist and at the match frequency.
        let w0 = 2.0 * PI * 10.0;
        let s = AnalogSection {
            num: [w0 * w0, 0.0, 0.0],
            den: [w0 * w0, w0 / 0.7, 1.0],
        };
        let fs = 100.0;
        let d = s.matched(fs, 10.0);
        for f in [0.0, 10.0, 50.0] {
            let rel = d.response(f, fs).norm() / s.response(f).norm() - 1.0;
            assert!(rel.abs() < 1e-9, "{f} Hz: {rel}");
        }
    }

    #[test]
    fn long_cascades_equal_their_sections_applied_one_by_one() {
        // Cascades of 1..=9 sections take three code paths (const-generic runs up to 6, chunks
        // of 4 beyond): each must equal filtering section by section (linearity, same order).
        let q = |k: usize| Biquad {
            b0: 0.2 + 0.01 * k as f64,
            b1: 0.1,
            b2: -0.05,
            a1: -0.9 + 0.02 * k as f64,
            a2: 0.3,
        };
        let x: Vec<f64> = (0..200).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        for n in 1..=9 {
            let sections: Vec<Biquad> = (0..n).map(q).collect();
            let all = Cascade::new(sections.clone(), 1.5).filter(&x);
            let mut one_by_one = x.clone();
            for s in &sections {
                Cascade::new(vec![*s], 1.0).filter_in_place(&mut one_by_one);
            }
            for (a, b) in all.iter().zip(&one_by_one) {
                assert!(
                    (a - 1.5 * b).abs() <= 1e-12 * b.abs().max(1.0),
                    "{n} sections"
                );
            }
        }
    }

    #[test]
    fn cascade_of_one_section_matches_its_difference_equation() {
        // Oracle: the impulse response of y = b0 x + b1 x1 + b2 x2 - a1 y1 - a2 y2 by hand.
        let q = Biquad {
            b0: 0.5,
            b1: 0.25,
            b2: -0.125,
            a1: -0.5,
            a2: 0.25,
        };
        let mut x = vec![0.0; 6];
        x[0] = 1.0;
        let y = Cascade::new(vec![q], 2.0).filter(&x);
        let mut expect = [0.0f64; 6];
        for n in 0..6 {
            let xn = |k: usize| if n >= k && n - k == 0 { 1.0 } else { 0.0 };
            let ym = |k: usize| if n >= k { expect[n - k] } else { 0.0 };
            expect[n] = q.b0 * xn(0) + q.b1 * xn(1) + q.b2 * xn(2) - q.a1 * ym(1) - q.a2 * ym(2);
        }
        for n in 0..6 {
            assert!((y[n] - 2.0 * expect[n]).abs() < 1e-15, "{n}");
        }
    }
}
