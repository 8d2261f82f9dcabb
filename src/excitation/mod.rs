//! Stochastic excitation: the turbulent wind field and the road surface. Pure numerics, no IO.
//!
//! Wind (paper eqs. 3-4, reference/wind.md):
//! - [`mean_wind`]: EN 1991-1-4 mean speed profile and turbulence intensity per terrain category;
//! - [`spectrum`]: Kaimal-type one-point spectra (Stroemmen form) and the [`Component`]s u, v, w;
//! - [`coherence`]: Davenport exponential coherence with 3D separations;
//! - [`veers`]: the Veers (1988) spectral-representation generator, parallel over frequencies and
//!   bit-identical for any thread count;
//! - [`interpolate`]: the wind at a moving point (the vehicle) from the field points around it.
//!
//! Road (paper eqs. 1-2, reference/truck-and-road.md section 4):
//! - [`road`]: ISO 8608 spectra, two coherent wheel tracks, tyre-patch smoothing.
//!
//! - [`anemometer`]: the bridge's anemometer: a point on the site, the 10-minute mean or a gust
//!   of a stated duration there, and the conversion from and to the basic wind speed.
//!
//! Configuration files (raw serde form, then validated form): [`wind_config`], [`road_config`].
//!
//! Frames: the bridge frame has x along the deck, y across it (positive leeward), z up. The mean
//! wind blows along +y (a crosswind, as in the paper), so the along-wind separation of two points
//! is their `dy`, the across-wind separation their `dx`, and u is the along-wind (across-deck)
//! component, v the across-wind (along-deck) component, w the vertical one.

pub mod anemometer;
pub mod bessel;
pub mod bridge_points;
pub mod cholesky;
pub mod coherence;
pub mod interpolate;
pub mod mean_wind;
pub mod road;
pub mod road_config;
pub mod spectrum;
mod time_grid;
pub mod veers;
pub mod wind_config;

pub use coherence::Davenport;
pub use interpolate::LineInterpolator;
pub use mean_wind::{MeanWind, TerrainCategory};
pub use road::{RoadProfile, RoadSpec, RoadSpectrum, TrackCoherence};
pub use spectrum::{Component, Turbulence};
pub use time_grid::TimeGrid;
pub use veers::{WindField, WindSpec};

/// The name of the random stream of the wind field (see [`crate::rng::stream`]).
pub const WIND_STREAM: &str = "wind";
/// The name of the random stream of the road profile.
pub const ROAD_STREAM: &str = "road";

/// Why excitation parameters were refused.
///
/// `field` is the parameter's path in the configuration file formats ([`wind_config`],
/// [`road_config`]), so that the configuration layer can locate it in the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExcitationError {
    /// A parameter is out of its domain: the message says the value found and what was expected.
    #[error("field `{field}`: {message}")]
    Invalid {
        /// The parameter's path, e.g. `points[3]` or `time.cutoff_hz`.
        field: String,
        /// The value found and what was expected.
        message: String,
    },
    /// A coherence matrix stayed indefinite even after the largest diagonal jitter.
    #[error(
        "the {component} coherence matrix at {freq_hz} Hz is not positive definite even with a \
         diagonal jitter of {jitter:e}: are some points almost coincident?"
    )]
    NotPositiveDefinite {
        /// The wind component.
        component: Component,
        /// The frequency.
        freq_hz: f64,
        /// The largest jitter tried.
        jitter: f64,
    },
}

impl ExcitationError {
    /// An [`ExcitationError::Invalid`] for `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> ExcitationError {
        ExcitationError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }

    /// The field path the error names (empty when it names none).
    pub fn field(&self) -> &str {
        match self {
            ExcitationError::Invalid { field, .. } => field,
            ExcitationError::NotPositiveDefinite { .. } => "",
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn require_positive(field: &str, value: f64) -> Result<f64, ExcitationError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ExcitationError::invalid(
            field,
            format!("{value} is not allowed: expected a finite number > 0"),
        ))
    }
}

/// Checks that `value` is finite and `>= 0`.
pub(crate) fn require_non_negative(field: &str, value: f64) -> Result<f64, ExcitationError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ExcitationError::invalid(
            field,
            format!("{value} is not allowed: expected a finite number >= 0"),
        ))
    }
}

/// A uniform phase in [0, 2 pi) from one 64-bit draw: the top 53 bits as a fraction of 2^53.
/// Every phase in this module is drawn this way (one `next_u64` per phase).
pub(crate) fn phase_from_u64(bits: u64) -> f64 {
    const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
    (bits >> 11) as f64 * SCALE * std::f64::consts::TAU
}
