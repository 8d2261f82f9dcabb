//! The simulate stage: one run of the coupled wind-vehicle-bridge system, from its resolved
//! configuration ([`RunConfig`]) to an MCAP log on the reserved channels.
//!
//! - [`run_config`]: the resolved configuration of a run (the interface to the sweep pipeline);
//! - [`prepare`]: the models of a run (bridge, aerodynamics, truck, wind field, road);
//! - [`contact`]: the deck surface under a moving point (element shape functions);
//! - [`coupled`]: HHT-alpha of the coupled system, direct or modal bridge, Schur complement over
//!   the tyre forces;
//! - [`run`]: the crossing and the log;
//! - `record`: the recorded channels and the buffeting force between wind steps.

pub mod blocks;
mod cache;
pub mod contact;
pub mod coupled;
pub mod prepare;
mod record;
pub mod run;
pub mod run_config;

use std::path::Path;

pub use run_config::{
    ContactModel, Direction, EmbeddedFile, RoadSettings, RunConfig, SimulationSettings, Solver,
    WindSettings,
};

use crate::config::ConfigError;
use crate::log::UnsyncedLog;
use crate::progress::PhaseSeconds;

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
    #[error("the vehicle overturns at the start, in the steady wind on the approach platform")]
    OverturnedAtStart(#[source] crate::vehicle::NoStaticEquilibrium),
    /// With unilateral contact, the body rolled past the tip-over angle atan(b1 / h) (its
    /// centre of gravity over the leeward wheels): the vehicle falls, and the linear model's
    /// motion from there on (unbounded roll) is not a result, so the run stops.
    #[error(
        "the vehicle overturns at t = {time_s:.3} s, x = {x_m:.1} m: the body rolled \
         {roll_deg:.1} deg, past the tip-over angle atan(b1 / h) = {tip_deg:.1} deg"
    )]
    Overturned {
        time_s: f64,
        x_m: f64,
        roll_deg: f64,
        tip_deg: f64,
    },
}

impl SimulateError {
    /// Whether the run stopped because the vehicle overturned: an outcome of the run, which a
    /// sweep records as `overturned` (not `failed`).
    pub fn vehicle_overturned(&self) -> bool {
        matches!(
            self,
            SimulateError::OverturnedAtStart(_) | SimulateError::Overturned { .. }
        )
    }
}

/// What a finished run reports besides its log.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunSummary {
    /// Integration steps taken.
    pub steps: u64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Warnings (e.g. a time step coarse for the modes kept), one line each.
    pub warnings: Vec<String>,
}

/// Simulates one run and writes its log to `log_path` (atomically: `NAME.mcap.tmp`, then a
/// rename; a failed run leaves no log).
pub fn simulate_run(config: &RunConfig, log_path: &Path) -> Result<RunSummary, SimulateError> {
    simulate_run_timed(config, log_path, &mut PhaseSeconds::default())
}

/// [`simulate_run`], adding the time of each phase (bridge setup, road, wind field, modal
/// setup, integration, log writing) to `phases`, also when the run fails or overturns.
pub fn simulate_run_timed(
    config: &RunConfig,
    log_path: &Path,
    phases: &mut PhaseSeconds,
) -> Result<RunSummary, SimulateError> {
    let (summary, log) = run::simulate(config, log_path, phases)?;
    let clock = std::time::Instant::now();
    let persisted = log.persist();
    phases.log_writing += clock.elapsed().as_secs_f64();
    persisted.map_err(SimulateError::Log)?;
    Ok(summary)
}

/// [`simulate_run_timed`] up to the log's last byte: the log is in its temporary file, to be
/// made durable at its final name by [`UnsyncedLog::persist_while`] (a sweep analyses it
/// meanwhile). A run that fails or overturns leaves no log.
pub fn simulate_run_unsynced(
    config: &RunConfig,
    log_path: &Path,
    phases: &mut PhaseSeconds,
) -> Result<(RunSummary, UnsyncedLog), SimulateError> {
    run::simulate(config, log_path, phases)
}
