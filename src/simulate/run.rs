//! One run: the coupled integration over the crossing, the recorded channels, the log.
//!
//! The vehicle drives along +x at constant speed on the configured lane, from its rear axle at
//! the start of the west platform to its front axle at the end of the east platform (westbound,
//! `simulation.direction`: along -x from the east end, turned 180 degrees about z). Every
//! channel is recorded at the integration rate, decimated (Kaiser FIR, zero phase) to the log
//! rate (the tyre forces and the position sampled instead: exact values at the logged instants),
//! and written on the reserved channels. With `simulation.spin_up_s` the bridge is first
//! integrated in the wind for that long, the vehicle held at its start off the deck and then
//! restarted in its static equilibrium (`spin_up`); with `vehicle_speed_kmh = 0` the vehicle
//! stays parked there for `simulation.duration_s`: the bridge in the wind alone. Accelerations are absolute (the bridge's ground is
//! fixed, the vehicle's DOFs are inertial); signs: vertical +z up, lateral +y (leeward).

use std::path::Path;
use std::sync::Arc;

use crate::dynamics::HhtParams;
use crate::excitation::{Component, LineInterpolator};
use crate::log::{ChannelSpec, Reserved, RunLogWriter, RunMetadata, UnsyncedLog, step_time_ns};
use crate::model::assembly::SparseMatrix;
use crate::model::field::{SparseRow, dot};
use crate::model::modal::{self, ModalParams, ModeRequest, Modes};
use crate::progress::{PhaseSeconds, lap_s};
use crate::signal::{Decimator, DecimatorOptions};
use crate::vehicle::{CONTACT_COUNT, DOF_COUNT, RelativeWind, WHEELS, WindLoads, dof};

use super::cache::ProcessCache;
use super::contact::DeckPointRows;
use super::coupled::{BridgeBlock, ContactGeometry, Coupled, DirectBlock, ModalBlock, Tyres};
use super::prepare::{RunModel, config_error};
use super::record::{Buffeting, Outputs, Records, sidewalk_nodes};
use super::run_config::{ContactModel, RunConfig, Solver};
use super::{RunSummary, SimulateError};

/// The HHT period error above which a kept mode is reported as under-resolved.
const PERIOD_ERROR_WARNING: f64 = 0.01;

/// Simulates one run and writes its log, not yet synced nor renamed, adding the time of each
/// phase to `phases` (also when it fails); see [`super::simulate_run`].
pub fn simulate(
    config: &RunConfig,
    log_path: &Path,
    phases: &mut PhaseSeconds,
) -> Result<(RunSummary, UnsyncedLog), SimulateError> {
    // The model validates the settings first (`SimulationSettings::validate`).
    let run = RunModel::timed(config, phases)?;
    let sim = &config.simulation;
    let problem = |p: super::run_config::SettingsProblem| {
        config_error(format!("simulation.{}", p.field), p.message)
    };
    let mut clock = std::time::Instant::now();
    let hht = sim.hht().map_err(problem)?;
    let params = HhtParams {
        alpha: sim.hht_alpha,
        time_step_s: sim.time_step_s,
    };
    let dt = hht.time_step_s;
    let rate_hz = 1.0 / dt;
    let factor = sim.log_decimation().map_err(problem)?;
    let decimator = Decimator::new(factor, rate_hz, &DecimatorOptions::default())
        .map_err(|e| config_error("simulation.log_rate_hz", e.to_string()))?;
    let rayleigh = (
        run.bridge.damping.mass_coefficient_per_s,
        run.bridge.damping.stiffness_coefficient_s,
    );
    let aeroelastic = run
        .wind
        .as_ref()
        .map(|w| (w.aero.damping(), w.aero.stiffness()));
    let mut warnings = Vec::new();
    let solver_name;
    let records = match sim.solver {
        Solver::Direct => {
            solver_name = "hht-alpha/direct".to_string();
            let (c, k) =
                DirectBlock::matrices(&run.model.mass, &run.model.stiffness, rayleigh, aeroelastic);
            let block = DirectBlock::new(
                &run.model.mass,
                &c,
                &k,
                &run.deck.dofs(&run.bridge, &run.model),
                params,
            )
            .map_err(|e| config_error("simulation", e.to_string()))?;
            phases.modal_setup += lap_s(&mut clock);
            integrate(config, &run, block, params, &decimator)
        }
        Solver::Modal => {
            let request = sim.mode_request().map_err(problem)?;
            let modes = cached_modes(config, &run, request)?;
            let freqs = modes.frequencies_hz();
            let top = freqs.last().copied().unwrap_or(0.0);
            let omega_dt = std::f64::consts::TAU * top * dt;
            let a = hht.alpha;
            let period_error = (2.0 - 6.0 * a - 9.0 * a * a) / 24.0 * omega_dt * omega_dt;
            if period_error > PERIOD_ERROR_WARNING {
                warnings.push(format!(
                    "time step {dt} s is coarse for the {} modes kept: the highest, {top:.2} Hz, \
                     has {:.1} steps per period and an HHT period error of {:.1} % (keep fewer \
                     modes or use time_step_s <= {:.2e} s)",
                    freqs.len(),
                    1.0 / (top * dt),
                    100.0 * period_error,
                    dt * (PERIOD_ERROR_WARNING / period_error).sqrt()
                ));
            }
            solver_name = format!("hht-alpha/modal({} modes to {top:.2} Hz)", freqs.len());
            let block = cached_block(
                modes_key(config, request),
                &modes,
                rayleigh,
                aeroelastic,
                params,
            )?;
            phases.modal_setup += lap_s(&mut clock);
            integrate(config, &run, block, params, &decimator)
        }
    };
    let (records, sidewalk, decimation_s) = records?;
    // The sidewalk's decimation ran at the end of the integration; it is the log's work.
    phases.integration += lap_s(&mut clock) - decimation_s;
    phases.log_writing += decimation_s;
    let steps = records.position.len() as u64 - 1;
    let written = write_log(
        config,
        &run,
        (&records, sidewalk),
        &decimator,
        &solver_name,
        log_path,
    );
    phases.log_writing += lap_s(&mut clock);
    let summary = RunSummary {
        steps,
        duration_s: steps as f64 * dt,
        warnings,
    };
    Ok((summary, written?))
}

/// The modes of a run's bridge, computed once per process for each bridge text and request (a
/// sweep's runs share their bridge): the same numbers as computing them again.
fn cached_modes(
    config: &RunConfig,
    run: &RunModel,
    request: ModeRequest,
) -> Result<Arc<Modes>, SimulateError> {
    static CACHE: ProcessCache<String, Modes> = ProcessCache::new(8);
    CACHE.get_or_build(modes_key(config, request), || {
        modal::solve(&run.model, request, ModalParams::default(), |i| {
            run.model.dof_name(&run.bridge, i)
        })
        .map_err(|e| config_error("bridge.text", e.to_string()))
    })
}

/// What the modes of a run depend on: its bridge text and the modes asked for.
fn modes_key(config: &RunConfig, request: ModeRequest) -> String {
    format!(
        "{} {request:?}",
        crate::log::run::sha256_hex(config.bridge.text.as_bytes())
    )
}

/// The modal block of a run, built once per process for each set of inputs (a sweep's runs at
/// one wind speed share their aeroelastic matrices, whatever the vehicle's speed): the same
/// numbers as building it again. The key holds every input bit for bit: the modes' key, the
/// Rayleigh coefficients, the integrator's parameters and the aeroelastic matrices' entries.
fn cached_block(
    modes_key: String,
    modes: &Modes,
    rayleigh: (f64, f64),
    aeroelastic: Option<(&SparseMatrix, &SparseMatrix)>,
    params: HhtParams,
) -> Result<Arc<ModalBlock>, SimulateError> {
    // A sweep runs its wind speeds in order: a few blocks in use at once (one per worker).
    static CACHE: ProcessCache<(String, [u8; 32]), ModalBlock> = ProcessCache::new(8);
    let key = (
        modes_key,
        block_inputs_sha256(rayleigh, aeroelastic, params),
    );
    CACHE.get_or_build(key, || {
        ModalBlock::new(
            &modes.shapes,
            &modes.eigenvalues,
            rayleigh,
            aeroelastic,
            params,
        )
        .map_err(|e| config_error("simulation", e.to_string()))
    })
}

/// sha256 of the modal block's inputs besides its modes, bit for bit: the Rayleigh
/// coefficients, the integrator's parameters and the aeroelastic matrices (their shapes, entry
/// positions and values).
fn block_inputs_sha256(
    rayleigh: (f64, f64),
    aeroelastic: Option<(&SparseMatrix, &SparseMatrix)>,
    params: HhtParams,
) -> [u8; 32] {
    use sha2::{Digest, Sha256};
    let mut hash = Sha256::new();
    for v in [rayleigh.0, rayleigh.1, params.alpha, params.time_step_s] {
        hash.update(v.to_bits().to_le_bytes());
    }
    hash.update([u8::from(aeroelastic.is_some())]);
    for matrix in aeroelastic.iter().flat_map(|(c, k)| [*c, *k]) {
        hash.update((matrix.nrows() as u64).to_le_bytes());
        hash.update((matrix.ncols() as u64).to_le_bytes());
        for col in 0..matrix.ncols() {
            let rows = matrix.row_idx_of_col_raw(col);
            hash.update((rows.len() as u64).to_le_bytes());
            for (r, v) in rows.iter().zip(matrix.val_of_col(col)) {
                hash.update((*r as u64).to_le_bytes());
                hash.update(v.to_bits().to_le_bytes());
            }
        }
    }
    hash.finalize().into()
}

/// The vehicle's path: CG start and end, m (eastbound: the rear axle at the west end to the
/// front axle at the east end; westbound: the rear axle at the east end to the front axle at
/// the west end).
fn path_m(run: &RunModel) -> (f64, f64) {
    let (west, east) = run.road_range_m();
    let points = &run.truck_model.contact.points_m;
    let rear = points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    let front = points
        .iter()
        .map(|p| p[0])
        .fold(f64::NEG_INFINITY, f64::max);
    if run.travel_sign > 0.0 {
        (west - rear, east - front)
    } else {
        (east + rear, west + front)
    }
}

/// The contact geometry with the vehicle's CG at `x_cg`.
pub fn contact_geometry(run: &RunModel, x_cg: f64, out: &mut ContactGeometry) {
    let points = &run.truck_model.contact.points_m;
    let static_q = run.wind.as_ref().map(|w| w.static_deflection.as_slice());
    // The velocity along the bridge's x and the vehicle's axes in the bridge frame
    // (`Direction`: westbound = turned 180 degrees about z).
    let s = run.travel_sign;
    let v = s * run.vehicle_speed_mps;
    for axle in 0..2 {
        // Wheels of this axle (order rr, rl, fr, fl: axle 0 = 0, 1; axle 1 = 2, 3).
        let wheels = [2 * axle, 2 * axle + 1];
        let x = x_cg + s * points[wheels[0]][0];
        let offsets = wheels.map(|j| run.lane_offset_m + s * points[j][1]);
        let section = run.deck.section(&run.bridge, x);
        for (k, j) in wheels.into_iter().enumerate() {
            let (vi, li) = (j, j + CONTACT_COUNT / 2);
            let (rough, rough_slope) = match &run.road {
                Some(road) => {
                    // Track 0 lies on the +y side (under an eastbound vehicle's left wheels).
                    let track = if WHEELS[j].left == (s > 0.0) { 0 } else { 1 };
                    let h = 0.5 * road.step_m;
                    let e = |x: f64| road.elevation_m(track, x);
                    (e(x), (e(x + h) - e(x - h)) / (2.0 * h))
                }
                None => (0.0, 0.0),
            };
            match &section {
                Some(section) => {
                    // The lateral contacts follow the vertical ones: li > vi.
                    let (rows_v, rows_l) = out.rows.split_at_mut(li);
                    let (slopes_v, slopes_l) = out.slope_rows.split_at_mut(li);
                    let (vertical, lateral) = (&mut rows_v[vi], &mut rows_l[0]);
                    let (vertical_slope, lateral_slope) = (&mut slopes_v[vi], &mut slopes_l[0]);
                    section.point_into(
                        &run.bridge,
                        &run.model,
                        offsets[k],
                        DeckPointRows {
                            vertical,
                            lateral,
                            vertical_slope,
                            lateral_slope,
                        },
                    );
                    let stat = |row: &SparseRow| static_q.map_or(0.0, |q| dot(row, q));
                    out.offset_m[vi] = rough + stat(&out.rows[vi]);
                    out.offset_rate_mps[vi] = v * (rough_slope + stat(&out.slope_rows[vi]));
                    // The lateral tyre works along the vehicle's y: s times the bridge's.
                    out.offset_m[li] = s * stat(&out.rows[li]);
                    out.offset_rate_mps[li] = v * s * stat(&out.slope_rows[li]);
                    if s < 0.0 {
                        for row in [&mut out.rows[li], &mut out.slope_rows[li]] {
                            row.iter_mut().for_each(|(_, c)| *c = -*c);
                        }
                    }
                }
                None => {
                    out.offset_m[vi] = rough;
                    out.offset_rate_mps[vi] = v * rough_slope;
                    out.offset_m[li] = 0.0;
                    out.offset_rate_mps[li] = 0.0;
                    for i in [vi, li] {
                        out.rows[i].clear();
                        out.slope_rows[i].clear();
                    }
                }
            }
        }
    }
}

/// Wind forces on the vehicle at time t with its CG at x: gravity plus the quasi-static wind;
/// also the relative wind (speed, yaw). The air velocity is the moving average of the deck wind
/// over the truck's `wind_averaging_length_m`, centred on its moment reference point
/// (`weights` is the caller's scratch).
fn vehicle_force(
    run: &RunModel,
    x_cg: f64,
    time_s: f64,
    weights: &mut Vec<(usize, f64)>,
) -> ([f64; DOF_COUNT], [f64; 2]) {
    let mut f = run.truck_model.gravity;
    let v = run.vehicle_speed_mps;
    let rel = match &run.wind {
        Some(w) => {
            let aero = &run.truck.aerodynamics;
            let s = run.travel_sign;
            let centre_m = x_cg + s * aero.moment_reference_x_m;
            let half_m = 0.5 * aero.wind_averaging_length_m;
            w.deck_line
                .mean_weights(centre_m - half_m, centre_m + half_m, weights);
            let at = |c| LineInterpolator::weighted_at_time(&w.field, c, weights, time_s);
            let mean = LineInterpolator::weighted_mean_speed_mps(&w.field, weights);
            // The air velocity in the vehicle's frame: the bridge frame's (-v, U + u, w) (a
            // skewed wind: (U + u) e + v (z x e)), mirrored in x and y when westbound.
            let (along, across) = match w.mean_wind_axis {
                None => (-at(Component::V), mean + at(Component::U)),
                Some([ex, ey]) => {
                    let (u, vv) = (mean + at(Component::U), at(Component::V));
                    (u * ex - vv * ey, u * ey + vv * ex)
                }
            };
            let rel = RelativeWind::new(v, [s * along, s * across, at(Component::W)]);
            let loads = WindLoads::new(&run.truck, rel, w.aero.air_density_kgpm3());
            for (a, b) in f.iter_mut().zip(loads.generalized_forces(&run.truck)) {
                *a += b;
            }
            rel
        }
        None => RelativeWind::new(v, [0.0; 3]),
    };
    (f, [rel.speed_mps, rel.yaw_rad])
}

/// The coupled system of a run: the bridge block with the truck's suspension-only matrices and
/// its tyres as the interaction.
pub fn coupled_system<B: BridgeBlock>(
    run: &RunModel,
    block: B,
    contact: ContactModel,
    params: HhtParams,
) -> Result<Coupled<B>, crate::dynamics::DynamicsError> {
    let tm = &run.truck_model;
    let c = &tm.contact;
    let selection: [[f64; DOF_COUNT]; CONTACT_COUNT] =
        std::array::from_fn(|i| std::array::from_fn(|j| c.selection[(i, j)]));
    let without_tyres = |m: &faer::Mat<f64>, t: &[f64; CONTACT_COUNT]| {
        faer::Mat::from_fn(DOF_COUNT, DOF_COUNT, |r, k| {
            m[(r, k)]
                - (0..CONTACT_COUNT)
                    .map(|i| t[i] * selection[i][r] * selection[i][k])
                    .sum::<f64>()
        })
    };
    let tyres = Tyres {
        selection,
        stiffness_npm: c.stiffness_npm,
        damping_nspm: c.damping_nspm,
        // The lateral tyre i + 4 opens and closes with the vertical tyre i of its wheel.
        normal_of: std::array::from_fn(|i| i % (CONTACT_COUNT / 2)),
    };
    Coupled::new(
        block,
        tm.mass.clone(),
        without_tyres(&tm.damping, &c.damping_nspm),
        without_tyres(&tm.stiffness, &c.stiffness_npm),
        tyres,
        run.travel_sign * run.vehicle_speed_mps,
        contact == ContactModel::Unilateral,
        params,
    )
}

/// The crossing, step by step: the full-rate records, the sidewalk at the log rate
/// ([`Outputs::sidewalk_at_log_rate`]) and the seconds that decimation took; an error when the
/// vehicle overturns (unilateral contact) or a step fails.
fn integrate<B: BridgeBlock>(
    config: &RunConfig,
    run: &RunModel,
    block: B,
    params: HhtParams,
    decimator: &Decimator,
) -> Result<(Records, Vec<Vec<f64>>, f64), SimulateError> {
    let dt = params.time_step_s;
    let v = run.vehicle_speed_mps;
    let (x_start, x_end) = path_m(run);
    let steps = match config.simulation.duration_s {
        // A parked vehicle (`RunModel` checked the speed is 0).
        Some(d) => (d / dt).ceil() as usize,
        None => ((x_end - x_start).abs() / (v * dt)).ceil() as usize,
    };
    let mut coupled = coupled_system(run, block, config.simulation.contact, params)
        .map_err(|e| config_error("simulation", e.to_string()))?;
    let outputs = Outputs::new(config, run, &coupled.bridge);
    let mut rec = Records::new(&outputs, steps + 1);
    // Initial state: the vehicle in static equilibrium on the platform under gravity and the
    // wind at t = 0, the bridge in its static wind equilibrium; after a spin-up, the bridge as
    // the wind left it and the vehicle in its equilibrium then.
    let mut geometry = ContactGeometry::default();
    contact_geometry(run, x_start, &mut geometry);
    let mut wind_weights = Vec::new();
    // The spin-up in whole steps: the wind's time at the log's start.
    let spin_up_steps = (config.simulation.spin_up_s / dt).round() as usize;
    let spin_up_s = spin_up_steps as f64 * dt;
    let mut buffeting = Buffeting::new(run, &coupled.bridge);
    let mut f_b_now = vec![0.0; coupled.bridge.dim()];
    let mut f_b_next = f_b_now.clone();
    if spin_up_steps > 0 {
        spin_up(
            run,
            &mut coupled,
            (&mut buffeting, &mut f_b_now, &mut f_b_next),
            &geometry,
            (spin_up_steps, dt),
        )?;
    }
    let (f_v0, rel0) = vehicle_force(run, x_start, spin_up_s, &mut wind_weights);
    let (x0, closed0) = initial_vehicle_state(config, run, &geometry, &f_v0)?;
    let mut f_v_now = f_v0;
    if spin_up_steps > 0 {
        coupled.restart_vehicle(x0, &geometry, &f_v_now, closed0)
    } else {
        buffeting.force_at(0.0, &coupled.bridge, &mut f_b_now);
        coupled.initialise_with_contacts(x0, &geometry, &f_b_now, &f_v_now, closed0)
    }
    .map_err(|e| config_error("simulation", e.to_string()))?;
    outputs.record(&mut rec, &coupled, &run.truck_model, x_start, rel0);
    // The static tip-over angle: the centre of gravity over the leeward wheels.
    let truck_geometry = &run.truck.geometry;
    let tip_rad = (truck_geometry.half_track_m / truck_geometry.cg_height_above_road_m()).atan();
    let unilateral = config.simulation.contact == ContactModel::Unilateral;
    for step in 1..=steps {
        let t = step as f64 * dt;
        let x_cg = x_start + run.travel_sign * v * t;
        contact_geometry(run, x_cg, &mut geometry);
        // The wind's time runs on from the spin-up.
        buffeting.force_at(spin_up_s + t, &coupled.bridge, &mut f_b_next);
        let (f_v_next, rel) = vehicle_force(run, x_cg, spin_up_s + t, &mut wind_weights);
        coupled
            .step(&geometry, (&f_b_now, &f_b_next), (&f_v_now, &f_v_next))
            .map_err(|e| SimulateError::Integration(e.to_string()))?;
        let roll_rad = coupled.vehicle_state.displacement[dof::ROLL];
        if unilateral && roll_rad.abs() > tip_rad {
            return Err(SimulateError::Overturned {
                time_s: t,
                x_m: x_cg,
                roll_deg: roll_rad.abs().to_degrees(),
                tip_deg: tip_rad.to_degrees(),
            });
        }
        outputs.record(&mut rec, &coupled, &run.truck_model, x_cg, rel);
        std::mem::swap(&mut f_b_now, &mut f_b_next);
        f_v_now = f_v_next;
    }
    let mut clock = std::time::Instant::now();
    let sidewalk = outputs.sidewalk_at_log_rate(&rec, &coupled.bridge, decimator);
    Ok((rec, sidewalk, lap_s(&mut clock)))
}

/// The spin-up (`simulation.spin_up_s`, in whole steps): the bridge in the wind from rest in
/// its mean-wind equilibrium for `steps`, the vehicle held at its start under gravity alone
/// (off the deck: it exchanges no force with the bridge; its state is restarted afterwards).
/// `f_b_now` ends as the buffeting force at the spin-up's end.
fn spin_up<B: BridgeBlock>(
    run: &RunModel,
    coupled: &mut Coupled<B>,
    (buffeting, f_b_now, f_b_next): (&mut Buffeting, &mut Vec<f64>, &mut Vec<f64>),
    start: &ContactGeometry,
    (steps, dt): (usize, f64),
) -> Result<(), SimulateError> {
    if start.rows.iter().any(|r| !r.is_empty()) {
        return Err(config_error(
            "simulation.spin_up_s",
            format!(
                "{} s: the vehicle starts on the deck (the bridge file's approach platform is shorter than the vehicle), and a spin-up needs it off the deck",
                steps as f64 * dt
            ),
        ));
    }
    // Held: its contacts at their start, without a rate.
    let mut held = start.clone();
    held.offset_rate_mps.fill(0.0);
    let gravity = run.truck_model.gravity;
    let fail = |e: crate::dynamics::DynamicsError| config_error("simulation", e.to_string());
    buffeting.force_at(0.0, &coupled.bridge, f_b_now);
    coupled
        .initialise_with_contacts(
            run.truck_model.static_response(&gravity).displacement,
            &held,
            f_b_now,
            &gravity,
            [true; CONTACT_COUNT],
        )
        .map_err(fail)?;
    for step in 1..=steps {
        buffeting.force_at(step as f64 * dt, &coupled.bridge, f_b_next);
        coupled
            .step(&held, (f_b_now, f_b_next), (&gravity, &gravity))
            .map_err(|e| SimulateError::Integration(e.to_string()))?;
        std::mem::swap(f_b_now, f_b_next);
    }
    Ok(())
}

/// The vehicle's initial displacement and closed contacts: its static equilibrium on the
/// platform under `load` (gravity and the wind at t = 0). With unilateral contact a wheel whose
/// tyre would pull in that equilibrium starts lifted; a truck that cannot stand at all is an
/// error (it overturns before the crossing starts).
fn initial_vehicle_state(
    config: &RunConfig,
    run: &RunModel,
    geometry: &ContactGeometry,
    load: &[f64; DOF_COUNT],
) -> Result<([f64; DOF_COUNT], [bool; CONTACT_COUNT]), SimulateError> {
    let tm = &run.truck_model;
    let w0: [f64; CONTACT_COUNT] = geometry.offset_m;
    if config.simulation.contact == ContactModel::Unilateral {
        let (equilibrium, closed) = tm
            .unilateral_static_response(load, &w0)
            .map_err(SimulateError::OverturnedAtStart)?;
        Ok((equilibrium.displacement, closed))
    } else {
        let contact_load = tm.contact.generalized_forces(&w0, &[0.0; CONTACT_COUNT]);
        let total: [f64; DOF_COUNT] = std::array::from_fn(|j| load[j] + contact_load[j]);
        Ok((
            tm.static_response(&total).displacement,
            [true; CONTACT_COUNT],
        ))
    }
}

/// The random stream of the accelerometer noise (`[simulation] sensor_noise`).
const SENSOR_NOISE_STREAM: &str = "sensor noise";

/// Adds Gaussian white noise of standard deviation `fraction` times each series' RMS to every
/// series of `groups`, from the stream (`seed`, [`SENSOR_NOISE_STREAM`]): the groups in order,
/// each series in order, its samples in time order. Nothing when `fraction` is 0.
fn add_sensor_noise<const N: usize>(seed: u64, fraction: f64, groups: [&mut Vec<Vec<f64>>; N]) {
    if fraction == 0.0 {
        return;
    }
    let mut rng = crate::rng::stream(seed, SENSOR_NOISE_STREAM);
    for series in groups.into_iter().flatten() {
        let n = series.len().max(1) as f64;
        let rms = (series.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
        for v in series.iter_mut() {
            *v += fraction * rms * crate::climate::annual::standard_normal(&mut rng);
        }
    }
}

/// The channel of the deck's sensors (`[deck] sensors`): an entry per sensor channel
/// ([`crate::model::Deck::sensor_channels`]), labelled with the sensor's name, with its x, offset
/// and direction.
fn sensor_channel(deck: &crate::model::bridge::Deck, log_rate_hz: f64) -> ChannelSpec {
    let channels: Vec<_> = deck.sensor_channels().collect();
    let labels = channels.iter().map(|(s, _)| s.name.clone()).collect();
    let x_m = channels.iter().map(|(s, _)| s.x_m).collect();
    let offset_m = channels.iter().map(|(s, _)| s.offset_m).collect();
    let direction = channels.iter().map(|(_, d)| d.name().to_string()).collect();
    ChannelSpec::reserved(Reserved::SensorAcceleration, log_rate_hz, labels)
        .with_x_m(x_m)
        .with_deck_layout(offset_m, direction)
}

/// Writes the log of a run: `rec` at the integration rate and the sidewalk at the log rate
/// already ([`Outputs::sidewalk_at_log_rate`]).
fn write_log(
    config: &RunConfig,
    run: &RunModel,
    (rec, mut sidewalk_logged): (&Records, Vec<Vec<f64>>),
    decimator: &Decimator,
    solver: &str,
    path: &Path,
) -> Result<UnsyncedLog, SimulateError> {
    let factor = decimator.factor;
    let log_rate = decimator.sample_rate_hz / factor as f64;
    // The zero-phase filter would see zeros beyond the record's ends: hold the end values
    // instead (the run starts and ends in a steady state).
    let down = |series: &[Vec<f64>]| -> Vec<Vec<f64>> {
        series.iter().map(|s| decimator.decimate_held(s)).collect()
    };
    let sample = |series: &[Vec<f64>]| -> Vec<Vec<f64>> {
        series
            .iter()
            .map(|s| s.iter().step_by(factor).copied().collect())
            .collect()
    };
    let mut parameters: std::collections::BTreeMap<String, String> = config
        .parameters
        .iter()
        .map(|(k, v)| (k.clone(), super::run_config::parameter_text(v)))
        .collect();
    parameters.insert(
        "basic_wind_speed_mps".into(),
        config.basic_wind_speed_mps.to_string(),
    );
    parameters.insert(
        "vehicle_speed_kmh".into(),
        config.vehicle_speed_kmh.to_string(),
    );
    let metadata = RunMetadata {
        run_id: config.run_id(),
        seed: config.seed,
        solver: solver.to_string(),
        parameters,
        log_epoch_ns: config.simulation.log_epoch_utc.unix_ns(),
    };
    let log_error = SimulateError::Log;
    let mut log = RunLogWriter::create(path, &metadata, &config.to_toml()).map_err(log_error)?;
    let deck = run.bridge.deck.as_ref().expect("validated deck");
    let sidewalk = sidewalk_nodes(config, run);
    let sidewalk_x: Vec<f64> = sidewalk.iter().map(|n| run.bridge.nodes[*n].x_m).collect();
    let sidewalk_labels: Vec<String> = sidewalk
        .iter()
        .map(|n| run.bridge.nodes[*n].id.clone())
        .collect();
    let control_labels: Vec<String> = deck.control_points.iter().map(|c| c.name.clone()).collect();
    let control_x: Vec<f64> = deck.control_points.iter().map(|c| c.x_m).collect();
    let mut control_logged = down(&rec.control_acceleration);
    let mut sensors_logged = down(&rec.sensor_acceleration);
    let noise = config.simulation.sensor_noise;
    // The sensors last: without them the draws are those of the logs before them.
    add_sensor_noise(
        config.seed,
        noise,
        [
            &mut sidewalk_logged,
            &mut control_logged,
            &mut sensors_logged,
        ],
    );
    let mut channels: Vec<(crate::log::ChannelId, Vec<Vec<f64>>)> = Vec::new();
    let mut add = |spec: ChannelSpec, data: Vec<Vec<f64>>| -> Result<(), SimulateError> {
        let id = log.add_channel(spec).map_err(log_error)?;
        channels.push((id, data));
        Ok(())
    };
    add(
        ChannelSpec::reserved(Reserved::SidewalkAcceleration, log_rate, sidewalk_labels)
            .with_x_m(sidewalk_x),
        sidewalk_logged,
    )?;
    if !control_labels.is_empty() {
        add(
            ChannelSpec::reserved(
                Reserved::ControlAcceleration,
                log_rate,
                control_labels.clone(),
            )
            .with_x_m(control_x.clone()),
            control_logged,
        )?;
        add(
            ChannelSpec::reserved(Reserved::ControlDisplacement, log_rate, control_labels)
                .with_x_m(control_x),
            down(&rec.control_displacement),
        )?;
    }
    if !deck.sensors.is_empty() {
        add(sensor_channel(deck, log_rate), sensors_logged)?;
    }
    add(
        ChannelSpec::reserved(Reserved::SeatAcceleration, log_rate, vec![]),
        down(&rec.seat),
    )?;
    let names: Vec<String> = crate::vehicle::dof::NAMES
        .iter()
        .map(|s| s.to_string())
        .collect();
    let units: Vec<String> = (0..DOF_COUNT)
        .map(|j| {
            if matches!(j, dof::ROLL | dof::PITCH | dof::YAW) {
                "rad".to_string()
            } else {
                "m".to_string()
            }
        })
        .collect();
    add(
        ChannelSpec::reserved(Reserved::BodyState, log_rate, names).with_entry_units(units),
        down(&rec.body),
    )?;
    add(
        ChannelSpec::reserved(
            Reserved::TyreForce,
            log_rate,
            WHEELS.iter().map(|w| w.name.to_string()).collect(),
        ),
        // Sampled, not filtered: the contact forces at the logged instants, exact (>= 0 with
        // the unilateral contact, so LTR stays in [-1, 1] and a lift-off reads as zeros);
        // the anti-alias filter would ring around a contact's opening.
        sample(&rec.tyres),
    )?;
    // The position is exact at the decimated instants (a ramp needs no filter).
    let position: Vec<f64> = rec.position.iter().step_by(factor).copied().collect();
    add(
        ChannelSpec::reserved(Reserved::VehiclePosition, log_rate, vec![]),
        vec![position],
    )?;
    add(
        ChannelSpec::reserved(Reserved::WindVehicle, log_rate, vec![]),
        down(&rec.wind),
    )?;
    // Time step by time step across the channels (log schema version 2): the writer then
    // closes each 1 s window for every channel together, so the chunks follow time and a log
    // cut anywhere keeps every channel up to about the cut. (Version 1 wrote channel after
    // channel: the first channel's windows, then each other channel as one chunk.)
    let samples = channels[0].1[0].len();
    let mut message = Vec::new();
    for m in 0..samples {
        let time_ns = step_time_ns(m as u64, log_rate);
        for (id, data) in &channels {
            message.clear();
            message.extend(data.iter().map(|s| s[m]));
            log.write(*id, time_ns, &message).map_err(log_error)?;
        }
    }
    log.finish_unsynced().map_err(log_error)
}

#[cfg(test)]
mod tests {
    use faer::sparse::Triplet;

    use super::*;

    /// The added noise has the stated share of each series' RMS (a sine of RMS 1 and one of RMS
    /// 3: sampling error of the sd 1 / sqrt(2 N) = 0.16 %), and none at 0.
    #[test]
    fn sensor_noise_is_the_stated_fraction_of_each_series_rms() {
        let n = 200_000;
        let sine = |a: f64| -> Vec<f64> { (0..n).map(|i| a * (0.01 * i as f64).sin()).collect() };
        let exact = vec![sine(2f64.sqrt()), sine(3.0 * 2f64.sqrt())];
        let (mut noisy, mut none) = (exact.clone(), vec![]);
        add_sensor_noise(7, 0.02, [&mut noisy, &mut none]);
        for (k, rms) in [1.0, 3.0].into_iter().enumerate() {
            let d: Vec<f64> = noisy[k].iter().zip(&exact[k]).map(|(a, b)| a - b).collect();
            let sd = (d.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
            assert!(
                (sd / (0.02 * rms) - 1.0).abs() < 0.01,
                "series {k}: sd {sd}"
            );
        }
        let mut same = exact.clone();
        add_sensor_noise(7, 0.0, [&mut same, &mut none]);
        assert_eq!(same, exact);
    }

    fn matrix(entries: &[(usize, usize, f64)]) -> SparseMatrix {
        let triplets: Vec<_> = entries
            .iter()
            .map(|&(r, c, v)| Triplet::new(r, c, v))
            .collect();
        SparseMatrix::try_new_from_triplets(3, 3, &triplets).unwrap()
    }

    /// The modal block cache is keyed by every input bit: equal inputs share a block, and any
    /// change (one bit of one value, an entry moved, the wind on or off) makes another.
    #[test]
    fn the_block_key_changes_with_every_input() {
        let params = HhtParams::default();
        let rayleigh = (0.1, 0.002);
        let c = matrix(&[(0, 0, 1.5), (2, 1, -0.25)]);
        let k = matrix(&[(1, 1, 3.0)]);
        let key = |rayleigh, aero: Option<(&SparseMatrix, &SparseMatrix)>, params| {
            block_inputs_sha256(rayleigh, aero, params)
        };
        let base = key(rayleigh, Some((&c, &k)), params);
        let (c2, k2) = (c.clone(), matrix(&[(1, 1, 3.0)]));
        assert_eq!(base, key(rayleigh, Some((&c2, &k2)), params));
        let next = |x: f64| f64::from_bits(x.to_bits() + 1);
        let changed = [
            key((next(0.1), 0.002), Some((&c, &k)), params),
            key((0.1, next(0.002)), Some((&c, &k)), params),
            key(rayleigh, Some((&c, &matrix(&[(1, 1, next(3.0))]))), params),
            key(rayleigh, Some((&c, &matrix(&[(1, 2, 3.0)]))), params),
            key(rayleigh, Some((&k, &c)), params),
            key(rayleigh, None, params),
            key(
                rayleigh,
                Some((&c, &k)),
                HhtParams {
                    alpha: next(params.alpha),
                    ..params
                },
            ),
            key(
                rayleigh,
                Some((&c, &k)),
                HhtParams {
                    time_step_s: next(params.time_step_s),
                    ..params
                },
            ),
        ];
        for (i, other) in changed.iter().enumerate() {
            assert_ne!(&base, other, "change {i}");
        }
    }
}
