//! A zero-phase low-pass for slowly varying loads (the tyre loads of the safety criterion):
//! a second-order Butterworth section, bilinear with pre-warping at the cut-off, run forward and
//! then backward over the record, so the phase is zero and the magnitude is the square of one
//! pass:
//!
//! |H(f)|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi f_c / fs))^4)
//!
//! exactly (the bilinear map of the analog 1 / (1 + (f / f_c)^4) at the pre-warped frequency):
//! 1/2 (-6 dB) at the cut-off, the -3 dB of each pass. The record's ends are held (padded with
//! the end values over 4 / f_c, the filter started in its steady state for the first value), so
//! a record that starts and ends steady has no start-up transient.

use std::f64::consts::{PI, SQRT_2};

use super::biquad::{AnalogSection, Biquad};
use super::error::{SignalError, check_finite, check_sample_rate};

/// The gain of [`lowpass_zero_phase`] at `freq_hz` (the formula of the module doc).
pub fn lowpass_gain(freq_hz: f64, sample_rate_hz: f64, cutoff_hz: f64) -> f64 {
    let r = (PI * freq_hz / sample_rate_hz).tan() / (PI * cutoff_hz / sample_rate_hz).tan();
    1.0 / (1.0 + r.powi(4))
}

fn section(sample_rate_hz: f64, cutoff_hz: f64) -> Biquad {
    let w = 2.0 * PI * cutoff_hz;
    AnalogSection {
        num: [w * w, 0.0, 0.0],
        den: [w * w, SQRT_2 * w, 1.0],
    }
    .bilinear(sample_rate_hz, Some(cutoff_hz))
}

/// One pass from the steady state of `samples[0]` (DC gain 1).
fn pass(b: &Biquad, samples: &mut [f64]) {
    let Some(&x0) = samples.first() else { return };
    let s1 = b.b2 * x0 - b.a2 * x0;
    let mut s = [b.b1 * x0 - b.a1 * x0 + s1, s1];
    for v in samples.iter_mut() {
        let x = *v;
        let y = b.b0 * x + s[0];
        s[0] = b.b1 * x - b.a1 * y + s[1];
        s[1] = b.b2 * x - b.a2 * y;
        *v = y;
    }
}

/// The zero-phase low-pass of `samples` at `cutoff_hz` (module doc); the cut-off must lie below
/// the Nyquist frequency.
pub fn lowpass_zero_phase(
    samples: &[f64],
    sample_rate_hz: f64,
    cutoff_hz: f64,
) -> Result<Vec<f64>, SignalError> {
    let fs = check_sample_rate(sample_rate_hz)?;
    if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < fs / 2.0) {
        return Err(SignalError::InvalidParameter {
            name: "low-pass cut-off (Hz)",
            value: cutoff_hz,
            expected: "a positive frequency below the Nyquist frequency (half the sample rate)",
        });
    }
    check_finite(samples)?;
    let (Some(&first), Some(&last)) = (samples.first(), samples.last()) else {
        return Ok(Vec::new());
    };
    let b = section(fs, cutoff_hz);
    let pad = (4.0 * fs / cutoff_hz).ceil() as usize;
    let mut x = Vec::with_capacity(samples.len() + 2 * pad);
    x.extend(std::iter::repeat_n(first, pad));
    x.extend_from_slice(samples);
    x.extend(std::iter::repeat_n(last, pad));
    pass(&b, &mut x);
    x.reverse();
    pass(&b, &mut x);
    x.reverse();
    Ok(x[pad..pad + samples.len()].to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_passes_unchanged_and_the_cutoff_is_checked() {
        let y = lowpass_zero_phase(&[5.0; 100], 250.0, 2.0).unwrap();
        assert!(y.iter().all(|v| (v - 5.0).abs() < 1e-9), "{y:?}");
        assert!(lowpass_zero_phase(&[1.0; 10], 250.0, 125.0).is_err());
        assert!(lowpass_zero_phase(&[1.0; 10], 250.0, 0.0).is_err());
        assert!((lowpass_gain(2.0, 250.0, 2.0) - 0.5).abs() < 1e-12);
    }
}
