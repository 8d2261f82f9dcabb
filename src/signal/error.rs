//! The typed error of the signal module: bad input (a sample rate, a record too short, a
//! non-finite sample, mismatched lengths, a parameter out of range) is reported, never panicked on.

/// What went wrong with the input of a signal function.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// A sample rate that is not a positive finite number.
    #[error("sample rate must be a positive finite number of Hz, got {0}")]
    InvalidSampleRate(f64),
    /// A record with fewer samples than the computation needs.
    #[error("{what} needs at least {needed} samples, got {got}")]
    TooShort {
        /// The computation that was asked for.
        what: &'static str,
        /// The minimum number of samples.
        needed: usize,
        /// The number of samples given.
        got: usize,
    },
    /// A NaN or infinite sample.
    #[error("sample {index} is not finite ({value})")]
    NonFinite {
        /// Index of the first offending sample.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// Two signals that must have the same length do not.
    #[error("{what}: lengths differ ({left} vs {right})")]
    LengthMismatch {
        /// The computation that was asked for.
        what: &'static str,
        /// Length of the first signal.
        left: usize,
        /// Length of the other signal.
        right: usize,
    },
    /// A sample (or a quantity derived at one sample) outside its valid range.
    #[error("{name} at sample {index} is {value}: expected {expected}")]
    InvalidSample {
        /// The quantity, with its unit.
        name: &'static str,
        /// The sample index.
        index: usize,
        /// Its value.
        value: f64,
        /// What would have been accepted.
        expected: &'static str,
    },
    /// A parameter outside its valid range.
    #[error("invalid {name} = {value}: expected {expected}")]
    InvalidParameter {
        /// The parameter's name, with its unit.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What would have been accepted.
        expected: &'static str,
    },
}

/// Checks a sample rate and returns it.
pub fn check_sample_rate(sample_rate_hz: f64) -> Result<f64, SignalError> {
    if sample_rate_hz.is_finite() && sample_rate_hz > 0.0 {
        Ok(sample_rate_hz)
    } else {
        Err(SignalError::InvalidSampleRate(sample_rate_hz))
    }
}

/// Checks that every sample is finite; the error names the first one that is not.
pub fn check_finite(samples: &[f64]) -> Result<(), SignalError> {
    match samples.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(SignalError::NonFinite {
            index,
            value: samples[index],
        }),
    }
}

/// Checks that a record has at least `needed` samples.
pub fn check_len(what: &'static str, samples: &[f64], needed: usize) -> Result<(), SignalError> {
    if samples.len() >= needed {
        Ok(())
    } else {
        Err(SignalError::TooShort {
            what,
            needed,
            got: samples.len(),
        })
    }
}

/// Checks that a parameter is finite and strictly positive.
pub fn check_positive(name: &'static str, value: f64) -> Result<f64, SignalError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SignalError::InvalidParameter {
            name,
            value,
            expected: "a positive finite number",
        })
    }
}

/// Checks a record: at least `needed` samples, every one finite.
pub fn check_record(what: &'static str, samples: &[f64], needed: usize) -> Result<(), SignalError> {
    check_len(what, samples, needed)?;
    check_finite(samples)
}
