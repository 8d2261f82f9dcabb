//! Operational modal analysis: a structure's modes (frequency, damping, shape) from its ambient
//! response alone. Pure numerics on a [`Record`] of named accelerometer channels: no IO, no log
//! or table types; typed errors ([`OmaError`]) that name the channel; the same bits on every
//! machine (every factorisation sequential, `dense.rs`). The independent pieces run on the
//! rayon pool, each computed whole by one thread: SSI beside FDD, the correlation lags, the model
//! orders, the FDD segments and lines, the channels' checks; so the bits do not depend on the
//! thread count either.
//!
//! # The method (`/work/shared/reference/oma.md`)
//!
//! 1. [`ssi_cov`]: covariance-driven stochastic subspace identification, reference-based: the
//!    block Toeplitz matrix of output correlations, one SVD, A and C by least squares for every
//!    model order, the poles (frequency, damping, complex shape) of each (`ssi.rs`).
//! 2. [`stabilize`]: each pole against the poles of the previous order (frequency,
//!    damping, MAC: [`StabilizationCriteria`], defaults 1 %, 10 %, 0.98) plus hard criteria
//!    (0 < zeta <= 0.2, MPC >= 0.5).
//! 3. [`select_modes`]: the stable poles clustered by d = df/f + (1 - MAC) (single linkage,
//!    cut 0.02), one pole per order, small clusters dropped, then damping outliers dropped;
//!    each mode's mean and its standard deviation over its cluster (the uncertainty).
//! 4. [`fdd`]: the cross-spectral density matrix by Welch, its decomposition per line (the
//!    singular vectors only on the lines the cross-check looks at), and the
//!    mode's own peak near each SSI mode ([`peak_near`]: the highest s_1 or s_2 whose singular
//!    vector matches the SSI shape) as a cross-check.
//!
//! [`identify`] runs the four with [`OmaParams`] after checking that the record is long enough
//! for the lowest mode of interest ([`OmaParams::min_periods`] of its periods; oma.md section 6
//! asks for 1000-2000, fewer than about 500 give damping scattered by more than 20 %).
//!
//! [`merge_setups`] glues the identifications of a multi-setup survey (roving sensors moved
//! between setups, reference sensors in all of them) into one set of modes over every sensor:
//! the modes paired by frequency and by MAC at the references, each setup's shape scaled to the
//! first's at the references by least squares (PoSER, `multisetup.rs`).
//!
//! # Accuracy (tests/oma_chain.rs)
//!
//! A chain of five masses with exact modes and Rayleigh damping, its response to white noise
//! simulated exactly (ZOH discretisation per mode), 1200 s at 20 Hz, 2 % sensor noise: every
//! frequency within 1 %, damping within 30 %, MAC >= 0.95. Measured over seeds 0-15 (defaults,
//! band 0.8-9 Hz, 32 block rows, orders 2-60): all five modes found in every record, frequency
//! errors at most 0.47 % (mode 1; 0.1-0.2 % typical), damping errors at most 16 %, MAC >= 0.999;
//! 0.1-0.2 s per record. The cluster spreads (`_sd`) are the scatter over model orders of
//! one record, smaller than the scatter between records (mode 1: sd below 1e-4 Hz while its
//! error reaches 0.005 Hz): a lower bound of the uncertainty, not a confidence interval.

mod dense;
mod fdd;
mod mac;
mod multisetup;
mod record;
mod select;
mod ssi;
mod stabilization;

pub use fdd::{FddParams, FddPeak, FddSpectrum, fdd, peak_near, segment_len_for};
pub use mac::{mac, mac_real, mpc, normalise_to_largest};
pub use multisetup::{
    Merged, MergedChannel, MergedMode, MultiSetupError, PairingParams, SetupModes, SetupPart,
    merge_setups, poser_scale,
};
pub use record::{CLIPPED_FRACTION, DEAD_FRACTION, Record};
pub use select::{SelectedMode, SelectionParams, select_modes};
pub use ssi::{Pole, SsiParams, SsiPoles, block_rows_for, ssi_cov};
pub use stabilization::{MarkedPole, StabilizationCriteria, stabilize};

/// Why an identification could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OmaError {
    /// A sample rate that is not a positive finite number.
    #[error("sample rate must be a positive finite number of Hz, got {0}")]
    SampleRate(f64),
    /// No channel given.
    #[error("no channels to identify from")]
    NoChannels,
    /// Channels of different lengths.
    #[error("channel `{channel}` has {samples} samples, `{first}` has {first_samples}")]
    Length {
        channel: String,
        samples: usize,
        first: String,
        first_samples: usize,
    },
    /// A NaN or infinite sample.
    #[error("channel `{channel}`: sample {index} is not finite ({value})")]
    NonFinite {
        channel: String,
        index: usize,
        value: f64,
    },
    /// A channel that does not move.
    #[error(
        "channel `{channel}` is dead: standard deviation {std_dev:e} m/s2, not above {DEAD_FRACTION:e} of the largest channel's"
    )]
    Dead { channel: String, std_dev: f64 },
    /// A channel stuck at its extremes.
    #[error(
        "channel `{channel}` is clipped: {:.2} % of its samples sit at its maximum or minimum (at most {:.2} % accepted)",
        fraction * 100.0,
        CLIPPED_FRACTION * 100.0
    )]
    Clipped { channel: String, fraction: f64 },
    /// A record too short for the lowest mode of interest.
    #[error(
        "the record ({duration_s:.1} s) holds {periods:.0} periods of the lowest mode of interest ({min_frequency_hz} Hz); at least {min_periods:.0} are needed ({needed_s:.0} s)"
    )]
    TooShort {
        duration_s: f64,
        min_frequency_hz: f64,
        periods: f64,
        min_periods: f64,
        needed_s: f64,
    },
    /// Too few samples for the correlations.
    #[error("{samples} samples: at least {needed} are needed for the block rows asked")]
    TooFewSamples { samples: usize, needed: usize },
    /// A setting out of range.
    #[error("invalid {name} = {value}: expected {expected}")]
    Parameter {
        name: &'static str,
        value: String,
        expected: String,
    },
    /// A factorisation that did not converge.
    #[error("{what} did not converge")]
    NoConvergence { what: &'static str },
}

/// Every setting of [`identify`].
#[derive(Clone, Debug, PartialEq)]
pub struct OmaParams {
    /// The lowest frequency of interest, Hz: sets the block rows, the FDD resolution and the
    /// record length needed.
    pub min_frequency_hz: f64,
    /// The highest frequency of interest, Hz (None: the Nyquist frequency).
    pub max_frequency_hz: Option<f64>,
    /// The fewest periods of the lowest mode the record must hold.
    pub min_periods: f64,
    /// SSI-COV.
    pub ssi: SsiParams,
    /// The stabilization diagram.
    pub stabilization: StabilizationCriteria,
    /// The automatic selection.
    pub selection: SelectionParams,
    /// The FDD cross-check.
    pub fdd: FddParams,
}

impl OmaParams {
    /// The defaults for a lowest frequency of interest.
    pub fn new(min_frequency_hz: f64) -> OmaParams {
        OmaParams {
            min_frequency_hz,
            max_frequency_hz: None,
            min_periods: 500.0,
            ssi: SsiParams::default(),
            stabilization: StabilizationCriteria::default(),
            selection: SelectionParams::default(),
            fdd: FddParams::default(),
        }
    }
}

/// An identified mode: SSI's estimate and FDD's cross-check.
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifiedMode {
    /// The SSI mode.
    pub ssi: SelectedMode,
    /// The FDD peak near it (None when its window leaves the spectrum).
    pub fdd: Option<FddPeak>,
}

/// The result of [`identify`].
#[derive(Clone, Debug, PartialEq)]
pub struct Identification {
    /// The block rows SSI used.
    pub block_rows: usize,
    /// The stabilization diagram: every order's marked poles (`poles.orders` gives the orders).
    pub diagram: Vec<Vec<MarkedPole>>,
    /// The model orders of the diagram.
    pub orders: Vec<usize>,
    /// The modes, lowest frequency first.
    pub modes: Vec<IdentifiedMode>,
    /// The FDD singular value spectra.
    pub spectrum: FddSpectrum,
}

/// Checks the settings against the record before any work.
fn check(record: &Record, params: &OmaParams) -> Result<f64, OmaError> {
    let f_min = params.min_frequency_hz;
    let nyquist = 0.5 * record.sample_rate_hz();
    if !(f_min.is_finite() && f_min > 0.0 && f_min < nyquist) {
        return Err(OmaError::Parameter {
            name: "min_frequency_hz",
            value: f_min.to_string(),
            expected: format!("a frequency between 0 and the Nyquist frequency ({nyquist} Hz)"),
        });
    }
    let f_max = params.max_frequency_hz.unwrap_or(nyquist);
    if !(f_max.is_finite() && f_max > f_min && f_max <= nyquist) {
        return Err(OmaError::Parameter {
            name: "max_frequency_hz",
            value: f_max.to_string(),
            expected: format!("above min_frequency_hz ({f_min} Hz), at most {nyquist} Hz"),
        });
    }
    let periods = record.duration_s() * f_min;
    if periods < params.min_periods {
        return Err(OmaError::TooShort {
            duration_s: record.duration_s(),
            min_frequency_hz: f_min,
            periods,
            min_periods: params.min_periods,
            needed_s: params.min_periods / f_min,
        });
    }
    Ok(f_max)
}

/// SSI-COV, the stabilization diagram, the automatic selection and the FDD cross-check.
pub fn identify(record: &Record, params: &OmaParams) -> Result<Identification, OmaError> {
    let f_max = check(record, params)?;
    let f_min = params.min_frequency_hz;
    let fs = record.sample_rate_hz();
    let block_rows = block_rows_for(&params.ssi, fs, f_min, record.channels());
    // FDD's singular vectors on the lines the cross-check looks at: every window of
    // `peak_near` around a mode in the band (the selected modes' frequencies are means of poles
    // in it) and each window's neighbour lines, with two lines to spare.
    let segment_len = segment_len_for(&params.fdd, record, f_min);
    let df_hz = fs / segment_len as f64;
    let reach = |f: f64| fdd::window_half_hz(&params.fdd, f, df_hz) + 3.0 * df_hz;
    let vectors_hz = (f_min - reach(f_min))..=(f_max + reach(f_max));
    // SSI and FDD read the record only: the two run side by side.
    let (poles, spectrum) = rayon::join(
        || ssi_cov(record, &params.ssi, block_rows),
        || fdd::fdd_vectors_within(record, segment_len, vectors_hz),
    );
    let poles = poles?;
    let spectrum = spectrum?;
    let diagram = stabilize(&poles, &params.stabilization);
    let selected = select_modes(
        &diagram,
        poles.orders.len(),
        f_min,
        f_max,
        &params.selection,
    );
    let modes = selected
        .into_iter()
        .map(|m| IdentifiedMode {
            fdd: peak_near(&spectrum, m.frequency_hz, &m.shape, &params.fdd),
            ssi: m,
        })
        .collect();
    Ok(Identification {
        block_rows,
        diagram,
        orders: poles.orders,
        modes,
        spectrum,
    })
}
