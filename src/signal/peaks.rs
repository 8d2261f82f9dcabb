//! Peaks: the absolute maximum of a signal and its time, and the peak envelope across an array
//! of points (e.g. every sidewalk point of the deck).

use super::error::{SignalError, check_sample_rate};

/// The largest |x| of a record: its signed value, sample index and time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// max |x| (the unit of the signal).
    pub abs_value: f64,
    /// The signed sample value at the peak.
    pub value: f64,
    /// Index of the first sample reaching the peak.
    pub index: usize,
    /// Its time, s: `start_time_s + index / fs`.
    pub time_s: f64,
}

/// The first sample of largest |x|; a NaN/inf sample is an error, an empty record too.
pub fn abs_max(
    samples: &[f64],
    sample_rate_hz: f64,
    start_time_s: f64,
) -> Result<Peak, SignalError> {
    let fs = check_sample_rate(sample_rate_hz)?;
    super::error::check_len("a peak", samples, 1)?;
    let mut best = 0;
    let mut best_abs = -1.0f64;
    for (i, v) in samples.iter().enumerate() {
        let a = v.abs();
        if !a.is_finite() {
            return Err(SignalError::NonFinite {
                index: i,
                value: *v,
            });
        }
        if a > best_abs {
            best_abs = a;
            best = i;
        }
    }
    Ok(Peak {
        abs_value: best_abs,
        value: samples[best],
        index: best,
        time_s: start_time_s + best as f64 / fs,
    })
}

/// The peak of each of several signals (one per point), sample-aligned with the same rate.
pub fn peak_envelope(
    signals: &[&[f64]],
    sample_rate_hz: f64,
    start_time_s: f64,
) -> Result<Vec<Peak>, SignalError> {
    signals
        .iter()
        .map(|s| abs_max(s, sample_rate_hz, start_time_s))
        .collect()
}

/// The peak envelope of time-major frames: `frames` holds `points` values per time step
/// (`frames[t * points + p]`, the layout of one log message per step), in one pass.
pub fn peak_envelope_frames(
    frames: &[f64],
    points: usize,
    sample_rate_hz: f64,
    start_time_s: f64,
) -> Result<Vec<Peak>, SignalError> {
    let fs = check_sample_rate(sample_rate_hz)?;
    if points == 0 || frames.is_empty() || !frames.len().is_multiple_of(points) {
        return Err(SignalError::LengthMismatch {
            what: "peak envelope frames (values vs a whole number of frames of `points`)",
            left: frames.len(),
            right: points,
        });
    }
    let mut abs = vec![-1.0f64; points];
    let mut at = vec![0usize; points];
    for (t, frame) in frames.chunks_exact(points).enumerate() {
        for ((a, i), v) in abs.iter_mut().zip(at.iter_mut()).zip(frame) {
            let m = v.abs();
            if m > *a {
                *a = m;
                *i = t;
            }
        }
    }
    // NaN never compares greater, so check the frames once (cheap, and names the sample).
    super::error::check_finite(frames)?;
    Ok((0..points)
        .map(|p| Peak {
            abs_value: abs[p],
            value: frames[at[p] * points + p],
            index: at[p],
            time_s: start_time_s + at[p] as f64 / fs,
        })
        .collect())
}
