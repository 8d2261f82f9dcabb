//! ISO 2631-1 clause 6 evaluation quantities of a (weighted) acceleration record: rms, running
//! rms (linear and exponential integration), MTVV, VDV, crest factor, and the Annex C comfort
//! reaction class.

use super::error::{
    SignalError, check_finite, check_len, check_positive, check_record, check_sample_rate,
};
use super::weighting::{
    FilterDesign, WeightingFilter, WeightingParams, weight_in_frequency_domain,
};

/// The integration time of the "slow" running rms, ISO 2631-1 6.3.1, s.
pub const SLOW_TAU_S: f64 = 1.0;

/// Root mean square, sqrt(mean(x^2)); 0 for an empty record.
pub fn rms(samples: &[f64]) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    (sum_of_squares(samples) / samples.len() as f64).sqrt()
}

/// sum x^2, with four independent accumulators (vectorises, and sums pairwise-ish).
pub fn sum_of_squares(samples: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let chunks = samples.chunks_exact(4);
    let tail = chunks.remainder();
    for c in chunks {
        for i in 0..4 {
            acc[i] += c[i] * c[i];
        }
    }
    let tail: f64 = tail.iter().map(|v| v * v).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// How the running rms integrates (ISO 2631-1 eqs. 2 and 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integration {
    /// Exponential: a(t0) = [1/tau int_{-inf}^{t0} a^2(t) exp((t - t0)/tau) dt]^(1/2), from rest.
    /// Discretised as the exact response of the exponential to a signal held over each sample
    /// interval: `ms[n] = d ms[n-1] + (1 - d) x[n]^2`, d = exp(-dt / tau). One value per sample.
    #[default]
    Exponential,
    /// Linear: a(t0) = [1/tau int_{t0-tau}^{t0} a^2(t) dt]^(1/2) over a window of
    /// N = round(tau fs) samples. One value per full window (len - N + 1 values), the first at
    /// sample N - 1.
    Linear,
}

/// The running rms of `samples` with integration time `tau_s` (see [`Integration`]).
pub fn running_rms(
    samples: &[f64],
    sample_rate_hz: f64,
    tau_s: f64,
    integration: Integration,
) -> Result<Vec<f64>, SignalError> {
    let mut out = Vec::with_capacity(samples.len());
    for_each_running_ms(samples, sample_rate_hz, tau_s, integration, |ms| {
        out.push(ms.sqrt())
    })?;
    Ok(out)
}

/// Calls `f` with each running mean square (the rms before its square root), in order.
fn for_each_running_ms(
    samples: &[f64],
    sample_rate_hz: f64,
    tau_s: f64,
    integration: Integration,
    mut f: impl FnMut(f64),
) -> Result<(), SignalError> {
    let fs = check_sample_rate(sample_rate_hz)?;
    let tau_s = check_positive("integration time tau_s", tau_s)?;
    check_finite(samples)?;
    match integration {
        Integration::Exponential => {
            let d = (-1.0 / (fs * tau_s)).exp();
            let mut ms = 0.0;
            for x in samples {
                ms = d * ms + (1.0 - d) * x * x;
                f(ms);
            }
        }
        Integration::Linear => {
            let n = linear_window_len(fs, tau_s)?;
            check_len("a linear running rms", samples, n)?;
            // Sliding sum, recomputed from scratch every `REFRESH` steps so that rounding does
            // not accumulate over long records.
            const REFRESH: usize = 4096;
            let mut sum = sum_of_squares(&samples[..n]);
            f(sum.max(0.0) / n as f64);
            for i in n..samples.len() {
                if (i - n + 1) % REFRESH == 0 {
                    sum = sum_of_squares(&samples[i + 1 - n..=i]);
                } else {
                    sum += samples[i] * samples[i] - samples[i - n] * samples[i - n];
                }
                f(sum.max(0.0) / n as f64);
            }
        }
    }
    Ok(())
}

fn linear_window_len(fs: f64, tau_s: f64) -> Result<usize, SignalError> {
    let n = (tau_s * fs).round();
    if n < 1.0 {
        return Err(SignalError::InvalidParameter {
            name: "integration time tau_s",
            value: tau_s,
            expected: "at least one sample period",
        });
    }
    Ok(n as usize)
}

/// Maximum transient vibration value: the maximum of the running rms (ISO 2631-1 eq. 4).
pub fn mtvv(
    samples: &[f64],
    sample_rate_hz: f64,
    tau_s: f64,
    integration: Integration,
) -> Result<f64, SignalError> {
    let mut max_ms = 0.0f64;
    for_each_running_ms(samples, sample_rate_hz, tau_s, integration, |ms| {
        max_ms = max_ms.max(ms)
    })?;
    Ok(max_ms.sqrt())
}

/// Vibration dose value (int a^4 dt)^(1/4), m/s^1.75 for a in m/s2 (rectangle rule, dt = 1/fs).
pub fn vdv(samples: &[f64], sample_rate_hz: f64) -> Result<f64, SignalError> {
    let fs = check_sample_rate(sample_rate_hz)?;
    check_finite(samples)?;
    let sum4: f64 = samples.iter().map(|x| (x * x) * (x * x)).sum();
    Ok((sum4 / fs).powf(0.25))
}

/// Crest factor max|a| / rms(a); errors on an empty or all-zero record.
pub fn crest_factor(samples: &[f64]) -> Result<f64, SignalError> {
    check_record("a crest factor", samples, 1)?;
    let r = rms(samples);
    if r == 0.0 {
        return Err(SignalError::InvalidParameter {
            name: "rms of the record",
            value: 0.0,
            expected: "a non-zero record for a crest factor",
        });
    }
    Ok(samples.iter().fold(0.0f64, |m, v| m.max(v.abs())) / r)
}

/// The ISO 2631-1 Annex C comfort reactions (public transport).
///
/// The standard's ranges overlap on purpose (0.315-0.63, 0.5-1, 0.8-1.6, 1.25-2.5, > 2). This
/// classifier uses the lower bound of each range as its threshold: a_w < 0.315 not uncomfortable,
/// [0.315, 0.5) a little, [0.5, 0.8) fairly, [0.8, 1.25) uncomfortable, [1.25, 2.0) very,
/// >= 2.0 extremely uncomfortable (m/s2, weighted rms).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ComfortClass {
    /// a_w < 0.315 m/s2.
    NotUncomfortable,
    /// 0.315 <= a_w < 0.5 m/s2.
    ALittleUncomfortable,
    /// 0.5 <= a_w < 0.8 m/s2.
    FairlyUncomfortable,
    /// 0.8 <= a_w < 1.25 m/s2.
    Uncomfortable,
    /// 1.25 <= a_w < 2.0 m/s2.
    VeryUncomfortable,
    /// a_w >= 2.0 m/s2.
    ExtremelyUncomfortable,
}

/// The lower thresholds of the classes above the first, m/s2 (ISO 2631-1 Annex C, verified).
pub const COMFORT_THRESHOLDS_MPS2: [f64; 5] = [0.315, 0.5, 0.8, 1.25, 2.0];

impl ComfortClass {
    /// The classes in increasing order.
    pub const ALL: [ComfortClass; 6] = [
        ComfortClass::NotUncomfortable,
        ComfortClass::ALittleUncomfortable,
        ComfortClass::FairlyUncomfortable,
        ComfortClass::Uncomfortable,
        ComfortClass::VeryUncomfortable,
        ComfortClass::ExtremelyUncomfortable,
    ];

    /// The class of a weighted rms (lower-bound convention, see the type). NaN errors.
    pub fn from_weighted_rms(accel_mps2: f64) -> Result<ComfortClass, SignalError> {
        if accel_mps2.is_nan() || accel_mps2 < 0.0 {
            return Err(SignalError::InvalidParameter {
                name: "weighted rms accel_mps2",
                value: accel_mps2,
                expected: "a non-negative number",
            });
        }
        let above = COMFORT_THRESHOLDS_MPS2
            .iter()
            .filter(|t| accel_mps2 >= **t)
            .count();
        Ok(ComfortClass::ALL[above])
    }

    /// The wording of Annex C ("a little uncomfortable").
    pub fn label(self) -> &'static str {
        match self {
            ComfortClass::NotUncomfortable => "not uncomfortable",
            ComfortClass::ALittleUncomfortable => "a little uncomfortable",
            ComfortClass::FairlyUncomfortable => "fairly uncomfortable",
            ComfortClass::Uncomfortable => "uncomfortable",
            ComfortClass::VeryUncomfortable => "very uncomfortable",
            ComfortClass::ExtremelyUncomfortable => "extremely uncomfortable",
        }
    }

    /// The class's rank in increasing order of discomfort: 0 (not uncomfortable) to 5
    /// (extremely uncomfortable), its position in [`ComfortClass::ALL`].
    pub fn rank(self) -> u8 {
        self as u8
    }
}

impl std::fmt::Display for ComfortClass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// All comfort metrics of one weighted acceleration record (one row of the `comfort` table).
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortMetrics {
    /// Weighted rms over the whole record, m/s2.
    pub weighted_rms_mps2: f64,
    /// MTVV, m/s2 (running rms with [`ComfortOptions::tau_s`]).
    pub mtvv_mps2: f64,
    /// VDV, m/s^1.75.
    pub vdv_mps175: f64,
    /// Crest factor (0 for an all-zero record).
    pub crest_factor: f64,
    /// max |a_w|, m/s2.
    pub peak_mps2: f64,
    /// The record's duration, s.
    pub duration_s: f64,
    /// The Annex C reaction class of the weighted rms.
    pub comfort_class: ComfortClass,
    /// True when ISO 2631-1 6.3 advises the additional methods: MTVV/a_w > 1.5,
    /// VDV/(a_w T^(1/4)) > 1.75 or crest factor > 9.
    pub additional_methods_advised: bool,
}

/// How [`comfort_metrics`] applies the weighting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Realisation {
    /// Cascaded biquads from rest (the time-domain filter of a meter).
    Biquads(FilterDesign),
    /// Multiplication of the spectrum by W(f) (exact for a periodic record, any fs).
    FrequencyDomain,
}

impl Default for Realisation {
    fn default() -> Self {
        Realisation::Biquads(FilterDesign::default())
    }
}

/// Options of [`ComfortMetrics::compute`] and [`comfort_metrics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComfortOptions {
    /// Running-rms integration time, s (1 s, "slow").
    pub tau_s: f64,
    /// Running-rms integration.
    pub integration: Integration,
    /// How [`comfort_metrics`] weights the raw record.
    pub realisation: Realisation,
}

impl Default for ComfortOptions {
    fn default() -> Self {
        ComfortOptions {
            tau_s: SLOW_TAU_S,
            integration: Integration::Exponential,
            realisation: Realisation::default(),
        }
    }
}

/// Weights a raw acceleration record (m/s2) with `weighting` and computes its
/// [`ComfortMetrics`]: the one call for a seat signal.
pub fn comfort_metrics(
    raw_mps2: &[f64],
    sample_rate_hz: f64,
    weighting: &WeightingParams,
    options: &ComfortOptions,
) -> Result<ComfortMetrics, SignalError> {
    check_record("comfort metrics", raw_mps2, 1)?;
    let weighted = match options.realisation {
        Realisation::Biquads(design) => {
            WeightingFilter::new(weighting, sample_rate_hz, design)?.filter(raw_mps2)
        }
        Realisation::FrequencyDomain => {
            weight_in_frequency_domain(weighting, raw_mps2, sample_rate_hz)?
        }
    };
    ComfortMetrics::compute(&weighted, sample_rate_hz, options)
}

impl ComfortMetrics {
    /// Computes every metric of an already weighted record. Non-finite samples are an error
    /// (naming the first one); so is an empty record.
    pub fn compute(
        weighted_mps2: &[f64],
        sample_rate_hz: f64,
        options: &ComfortOptions,
    ) -> Result<ComfortMetrics, SignalError> {
        let fs = check_sample_rate(sample_rate_hz)?;
        check_record("comfort metrics", weighted_mps2, 1)?;
        let a_w = rms(weighted_mps2);
        let peak = weighted_mps2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mtvv_mps2 = mtvv(weighted_mps2, fs, options.tau_s, options.integration)?;
        let vdv_mps175 = vdv(weighted_mps2, fs)?;
        let duration_s = weighted_mps2.len() as f64 / fs;
        let crest = if a_w > 0.0 { peak / a_w } else { 0.0 };
        let advised = a_w > 0.0
            && (mtvv_mps2 / a_w > 1.5
                || vdv_mps175 / (a_w * duration_s.powf(0.25)) > 1.75
                || crest > 9.0);
        Ok(ComfortMetrics {
            weighted_rms_mps2: a_w,
            mtvv_mps2,
            vdv_mps175,
            crest_factor: crest,
            peak_mps2: peak,
            duration_s,
            comfort_class: ComfortClass::from_weighted_rms(a_w)?,
            additional_methods_advised: advised,
        })
    }
}
