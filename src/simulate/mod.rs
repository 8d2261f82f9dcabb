//! The simulate stage: one run of the coupled wind-vehicle-bridge system, from its resolved
//! configuration ([`RunConfig`]) to an MCAP log on the reserved channels.
//!
//! - [`run_config`]: the resolved configuration of a run (the interface to the sweep pipeline);
//! - [`prepare`]: the models of a run (bridge, aerodynamics, truck, wind field, road);
//! - [`contact`]: the deck surface under a moving point (element shape functions);
//! - [`coupled`]: HHT-alpha of the coupled system, direct or modal bridge, Schur complement over
//!   the tyre forces;
//! - [`run`]: the crossing, the recorded channels, the log.

pub mod contact;
pub mod coupled;
pub mod prepare;
pub mod run;
pub mod run_config;

use std::path::Path;

pub use run_config::{
    ContactModel, Direction, EmbeddedFile, RoadSettings, RunConfig, SimulationSettings, Solver,
    WindSettings,
};

use crate::config::ConfigError;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// The configuration (or a file it embeds) is wrong.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The integration failed (e.g. the state became non-finite).
    #[error("integration failed: {0}")]
    Integration(String),
    /// The log could not be written.
    #[error("cannot write the log: {0}")]
    Log(#[from] crate::log::LogError),
    /// With unilateral contact, the vehicle has no static equilibrium in the steady wind where
    /// it starts (on the approach platform): it overturns before the crossing begins.
    #[error("{OVERTURNED_AT_START}, in the steady wind on the approach platform")]
    OverturnedAtStart(#[source] crate::vehicle::NoStaticEquilibrium),
}

/// The start of [`SimulateError::OverturnedAtStart`]'s message: a sweep's aggregate finds those
/// runs by it in the `runs` table's `error` (they count as overturning: LTR 1).
pub const OVERTURNED_AT_START: &str = "the vehicle overturns at the start";

/// What a finished run reports besides its log.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunSummary {
    /// Integration steps taken.
    pub steps: u64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Warnings (e.g. a time step coarse for the modes kept), one line each.
    pub warnings: Vec<String>,
    /// Wall-clock time since the start at the end of each phase (prepared, modes, integrated,
    /// written), s: for progress reports, never written into a log.
    pub timings_s: Vec<(String, f64)>,
}

/// Simulates one run and writes its log to `log_path` (atomically: `NAME.mcap.tmp`, then a
/// rename; a failed run leaves no log).
pub fn simulate_run(config: &RunConfig, log_path: &Path) -> Result<RunSummary, SimulateError> {
    run::simulate(config, log_path)
}
