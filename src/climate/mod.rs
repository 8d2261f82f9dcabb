//! The operator's year (issue 29): a site's wind climate and its traffic, and the integrals that
//! turn a study's fragility curves into hours of restriction and expected overturnings a year.
//!
//! - [`weibull`]: the Weibull distribution of a mean speed, its maximum-likelihood fit and the
//!   Fisher-information standard errors;
//! - [`sectors`]: `[climate]`, a sector Weibull table at a stated height, terrain and averaging
//!   time, converted to the study's basic wind speed U_b (EN 1991-1-4's profile at the mast, the
//!   10-minute factor), hours per year above a wind, and the fit from a measured series;
//! - [`traffic`]: `[traffic]`, per class the AADT, lanes and directions, speeds, and the hourly
//!   profile;
//! - [`annual`]: the band integrals of a fragility curve against a Weibull, the draws of the
//!   intervals, and the compass-to-bridge angle.
//!
//! Pure numerics and data validation, no IO: `pipeline::tables::year` reads the tables and
//! writes `annual_risk` and `annual_hours`. Errors are (field, message) pairs the caller locates
//! in its file.

pub mod annual;
pub mod sectors;
pub mod traffic;
pub mod weibull;

/// A problem with a value: (field path, what was found and expected).
pub type Problem = (String, String);

pub use annual::{
    CurveUncertainty, FailureCurve, band_probability, bridge_frame_angle_deg, interval_95,
};
pub use sectors::{Climate, ClimateFile, HOURS_PER_YEAR, RawClimate, Sector, Series, fit_climate};
pub use traffic::{ClassTraffic, Traffic, TrafficFile};
pub use weibull::{Weibull, WeibullFit, fit_weibull};
