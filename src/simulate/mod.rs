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
//!
//! # Design
//!
//! Moved from ARCHITECTURE.md, which is now a map.
//!
//! - `run_config.rs`: `RunConfig` = seed, basic wind speed (0 = no wind), vehicle speed, sweep
//!   parameters, the bridge and vehicle files *by value* (`EmbeddedFile { file, text }`), and the
//!   `[wind]` (`WindSettings`: terrain, orography, time grid (default N_f = 1024 to 12 Hz at
//!   dt 0.01 s), turbulence, coherence, deck and structure point spacings, air density), `[road]` (`RoadSettings`:
//!   spectrum (default class B, the paper's "good" road), coherence, step, tyre patch, `rough`) and
//!   `[simulation]` (`SimulationSettings`: solver `modal`/`direct`, `modes` or `modes_below_hz`
//!   (default 25 Hz), `time_step_s` 0.001, `hht_alpha` -0.05, `log_rate_hz` 250, `contact`
//!   `guided`/`unilateral`, `lane`, gravity, `sidewalk_spacing_m` 2.5) tables. `to_toml()` is canonical (it is the log's
//!   `run.toml` attachment) and `run_id()` is its sha256 (16 hex digits). A pipeline file uses the
//!   same three tables, so their field paths in errors are the same.
//! - `prepare.rs`: `RunModel::new(&RunConfig)`: the bridge (FE model, `DeckLine`), the truck, the
//!   road (two tracks over both platforms and the deck; track 0 under the left = leeward wheels,
//!   spacing = the truck's track), and with wind the Veers field on the bridge's wind points
//!   (`Bridge::wind_points`), `aero::BridgeAero` and the static wind deflection q_s = K^-1 F_s.
//!   Errors name the field of the run configuration (`wind.time.dt_s`, `simulation.lane`) or the
//!   embedded file's own line.
//! - `contact.rs`: the deck surface under station x: the deck-path member, the element's own shape
//!   functions (`model::field`: linear axial/torsion, Hermite bending) for the vertical
//!   (u_z + theta_x e) and lateral (u_y) displacement of the point at offset e across, and their
//!   d/dx for the convective terms. Outside the path: the rigid approach platform (no rows).
//!   A station's `DeckSection` (member, `field::surface_field`: the three global rows u_y, u_z,
//!   theta_x and their slopes, with `member_field`'s sums in order and only the products they
//!   need, to the bit) serves the points across; `point_into` reduces their rows into the
//!   caller's vectors (`field::reduce_row_into`: no allocation per step).
//! - `coupled.rs`: HHT-alpha of the coupled system (see the module doc for the algebra); the bridge
//!   blocks and their `BridgeBlock` trait live in `blocks.rs` (re-exported here). Bridge
//!   block: `DirectBlock` (full reduced FE model, M, C - C_ae, K - K_ae; sparse LU once per run;
//!   precomputed influence columns A^-1 e_j of every deck DOF) or `ModalBlock` (mass-normalised
//!   modes; C_m = Phi^T (C - C_ae) Phi, K_m = Phi^T (K - K_ae) Phi: coupled, dense; A^-1 Phi^T
//!   precomputed). Vehicle block: the truck with suspensions only. The eight tyre forces are the
//!   interaction, linear in the new accelerations: an 8 x 8 Schur system per step, no refactoring.
//!   The step's 8 x 8 operator takes 128 dot products of the 16 contact rows with the 8 influence
//!   vectors A^-1 Phi^T r_k, computed eight at a time (`BridgeBlock::row_dots`, `kernels::dots`);
//!   the recorded outputs eight rows at a time (`rows_dot`); the same bits as one at a time. The
//!   vehicle's part of the operator, S A_v^-1 S^T, is computed once. A contact on an approach
//!   platform has the zero row, which the modal block holds empty: every kernel dot reads it as
//!   +0.0, what its dense zeros gave, at no cost (its axpy still adds scale x 0.0).
//!   The vehicle side is sized by const generics, `Coupled<B, NV, NC>` (defaults: the truck's 11
//!   DOFs and 8 contacts; a sprung mass is `Coupled<B, 1, 1>`), same speed as the fixed-size code.
//!   `unilateral` (the default of `RunConfig` and the shipped pipelines; `guided` stays an
//!   option): the contact set is iterated within the step (opens on tension, closes on
//!   compression; `Tyres::normal_of` says which normal contact each contact follows: the truck's
//!   lateral tyre i + 4 the vertical tyre i). Interaction forces enter as (1 + alpha) g_{n+1} - alpha g_n.
//! - `run.rs`: the crossing: the CG starts with the rear axle at the west platform's start and ends
//!   with the front axle at the east platform's end, at constant speed (`simulation.direction =
//!   "westbound"`: from the east end to the west end along -x, the vehicle turned 180 degrees about
//!   z: wheel positions, lateral tyre rows and offsets, the convective velocity and the air
//!   velocity in its frame mirrored; its LTR, left minus right, changes sign in a steady crosswind:
//!   `tests/coupled_wind_oracle.rs`); initial state: the bridge in
//!   its static wind equilibrium (the dynamic state r = q - q_s starts at rest; q_s also enters the
//!   contact offsets), the truck in static equilibrium on the platform under gravity and the wind at
//!   t = 0 (nothing suddenly applied; with unilateral contact the unilateral equilibrium,
//!   `TruckModel::unilateral_static_response`: a wheel whose tyre would pull starts lifted, and a
//!   truck that cannot stand on the wheels that push is `SimulateError::OverturnedAtStart`). With
//!   unilateral contact the run also stops once the body's roll passes the tip-over angle atan(b1 /
//!   h) (its centre of gravity over the leeward wheels: past it gravity tips the truck without any
//!   wind, and the linear model's roll from there on is unbounded, not a result):
//!   `SimulateError::Overturned` with the time, position and angle. Both are outcomes, not failures
//!   (`SimulateError::vehicle_overturned`): the sweep records the run as `overturned` (no log, the
//!   message in `notes`, not retried by `--retry-failed`, exit code 0) and `aggregate` counts it as
//!   overturning with LTR 1 on every axle. Guided contact never stops (its LTR is unbounded).
//!   `tests/coupled_wind_oracle.rs`: a steady wind in which the truck stands on the platform but not
//!   at the crown stops on the deck. Wind: buffeting B v from u, w at the wind points, linear in
//!   time between wind steps; truck wind from the deck points averaged over the truck's
//!   `wind_averaging_length_m` around it (the end points' values held on the platforms);
//!   `wind.turbulent = false` gives the EN mean wind alone (zero fluctuations, no buffeting).
//!   `wind.direction_deg` (issue 13 part 3; default 90 = normal, the old code path, absent from
//!   `run.toml`): `Davenport::mean_wind_axis` projects the separations along and across the wind;
//!   the bridge is loaded by the deck-normal component (cosine rule: mean U sin(theta), turbulence
//!   u sin(theta) + v cos(theta)); the vehicle by the full air vector (U + u) e + v (z x e) + w z;
//!   (180, 360) refused (wind from +y not modelled). `tests/skew_wind.rs`: 90 explicit = default byte
//!   for byte, F_s(theta) = sin^2(theta) F_s(90) entrywise, H H^T = the projected coherence exactly,
//!   bad angles named; `tests/coupled_wind_oracle.rs`: the skewed yaw, relative speed and LTR by hand.
//!   Recorded at the integration rate, decimated (Kaiser FIR, zero phase, ends held) to the log
//!   rate (the modal solver's sidewalk in modal coordinates, its rows applied at the log rate:
//!   `record.rs`), except the tyre forces, which are sampled at the logged instants (exact contact forces,
//!   non-negative with the unilateral contact, zero while a tyre is off; the filter would ring
//!   around an opening); channels: sidewalk (the deck path nodes at most `simulation.sidewalk_spacing_m`,
//!   2.5 m, apart, at the sidewalk offset: every node of the shipped mesh, not 10x the entries on a
//!   10x mesh),
//!   control points, the bridge file's `[deck] sensors` when it declares any (one entry per
//!   sensor and direction, the deck point's vertical or lateral row as a control point's, with
//!   `sensor_noise` after the sidewalk's and the control points'), seat, body state, tyre forces (road on tyre: vertical + up = compression,
//!   lateral +y), position (exact samples), relative wind. Accelerations are absolute. Modes are
//!   cached per process per bridge text (a sweep computes them once), the modal block per set of
//!   inputs (the modes' key, Rayleigh, HHT parameters, the aeroelastic matrices' bits: a wind
//!   speed's runs share it, whatever the vehicle speed). A time step coarse for the kept modes
//!   (HHT period error > 1 %) is a warning with the numbers.
//! - `cache.rs`: `ProcessCache`, the one per-process cache of what runs share (the modes, the wind
//!   field per wind configuration text, the modal block): keyed by everything the result is built
//!   from, the latest few kept, the lock not held while building, a failed build not kept; a
//!   cached result is the same bits as a rebuilt one, so a run's bytes do not depend on the runs
//!   before it.
//! - `record.rs`: what `run::integrate` records and applies each step: `Outputs` (the sidewalk,
//!   control points and sensors as rows of the bridge block, the control points' static deflection;
//!   `Outputs::record` appends one sample of every series to `Records`) and `Buffeting` (the two
//!   cached wind steps' block forces around t and the linear interpolation between them; the
//!   per-point unit columns when summing them beats projecting the reduced force). `integrate`
//!   itself is the time loop.
//!
//! Tests (`tests/simulate_run.rs`): on the smooth platform the tyres carry the lever-rule axle loads
//! (1e-6); modal converges to direct on the run (U_b = 20 m/s, 100 km/h): largest relative
//! error over peak/rms of C1 and seat accelerations and max |LTR|: 59 % (modes < 5 Hz), 2.9 %
//! (< 15 Hz), 0.64 % (< 25 Hz, the default); the free Wild Bridge's energy falls at every step;
//! byte-identical logs with 1 and 2 threads; bad input (field named, no file left; a gravity too
//! strong for the truck's roll stiffness; a divergent bridge at U_b = 1e100 m/s is a non-finite
//! integration error); the coarse time-step warning. `tests/coupled_wind_oracle.rs`: steady mean
//! wind (`wind.turbulent = false`) on a smooth road, direct solver, guided tyres: the per-axle LTR
//! equals the hand moment balance (each deck point's EN mean wind at its own height above the
//! ground, averaged over the truck's window, eqs. 7-8, the coefficient table, free-body roll with
//! the gravity moment: `tests/truck_hand/mod.rs`) on the rigid west platform (measured 1e-14) and
//! averaged over +-10 m around the arch crown of the Wild Bridge (measured 0.7-0.8 %, the truck's
//! response to a wind varying along the valley and the deck's roll left out of the hand value;
//! tolerance 1 %), at U_b = 20 m/s / 100 km/h and 15 m/s / 60 km/h. The constant-force moving-load
//! oracle is `tests/moving_load.rs` (same shape functions). `tests/sprung_mass.rs` also lifts a
//! parked sprung mass off the rigid platform (an upward load of twice its weight for 0.2 s,
//! unilateral contact): the contact opens and re-closes at the hand solution's instants within 2
//! steps, converging with the step. `tests/sprung_mass.rs`: a sprung mass crossing a simply supported beam (the Yang-Wu
//! benchmark, L = 25 m, EI = 8.32e9 N m2, 5750 kg on 1595 kN/m at 100 km/h, gravity on the mass;
//! also a near-tuned EI = 2.87e9 and a damped c_v = 2e4 N s/m variant) against an independent
//! 40-exact-mode RK4 reference: direct, 20 elements, dt = 1 ms, alpha 0 / -0.05: midspan 0.08 /
//! 0.08 %, mass displacement 0.009 / 0.010 %, mass acceleration 0.43 / 0.56 % of the peaks (0.011,
//! 0.0005, 0.048 % at 40 elements and 0.25 ms; the damped case converges at first order, 0.6 % at
//! 0.5 ms); modal with J FE modes against J exact modes within 0.42 %, 8 modes against the converged
//! reference 0.51 %. Benchmarks (`cargo bench --bench coupled`, idle machine): modal step (69
//! modes) 8.1 us (one 69 x 69 gemv 0.83 us), direct step 27.4 us (one sparse K matvec 2.8 us); a
//! whole 60 km/h run with its wind field generated: modal 428 ms, direct 666 ms (median of 5).
//!
//!
//! ## Not done / notes for the coupling
//!
//! - Lift-off (tensile tyre force) detection and contact opening belong to the coupling.
//! - The aerodynamic table is representative (see the file's note); the reference sheet's order of
//!   magnitude check holds (34 kN side force, LTR about 1 at deck wind 25 m/s and 120 km/h).
//! - The driver's seat position across and in height is an assumption (paper gives only l3).
//! - Shared target dir caveat: worktrees share cargo's artifact hashes, so another worktree's build can
//!   overwrite `libwvbi-*.rlib` and a test build then links the wrong library ("could not find
//!   `dynamics` in `wvbi`"); `touch src/lib.rs` before cargo forces a rebuild.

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
    ContactModel, Direction, EmbeddedFile, Exposure, RoadSettings, RunConfig, SimulationSettings,
    Solver, WindSettings,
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
