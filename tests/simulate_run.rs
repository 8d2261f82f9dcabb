//! The coupled simulator on the Wild Bridge, against oracles: the lever rule on the platform,
//! the full FE model (direct) as the converged reference of the modal solver, energy decay,
//! determinism across thread counts, and bad input.

use std::path::{Path, PathBuf};

use wvbi::config::SourceFile;
use wvbi::dynamics::{Hht, HhtParams, LinearSystem, State};
use wvbi::log::LogReader;
use wvbi::model::{self, Bridge};
use wvbi::simulate::run_config::DEFAULT_MODES_BELOW_HZ;
use wvbi::simulate::{
    ContactModel, EmbeddedFile, RoadSettings, RunConfig, SimulateError, SimulationSettings, Solver,
    simulate_run,
};
use wvbi::units::STANDARD_GRAVITY_MPS2;
use wvbi::vehicle::{Truck, WHEELS};

const BRIDGE: &str = "data/bridges/wild_bridge.toml";
const VEHICLE: &str = "data/vehicles/high_sided_truck.toml";

fn embedded(path: &str) -> EmbeddedFile {
    EmbeddedFile {
        file: path.into(),
        text: std::fs::read_to_string(path).unwrap(),
    }
}

fn config(basic_wind_speed_mps: f64, vehicle_speed_kmh: f64, solver: Solver) -> RunConfig {
    RunConfig {
        seed: 3,
        basic_wind_speed_mps,
        vehicle_speed_kmh,
        parameters: Default::default(),
        bridge: embedded(BRIDGE),
        vehicle: embedded(VEHICLE),
        wind: Default::default(),
        road: Default::default(),
        simulation: SimulationSettings {
            solver,
            ..SimulationSettings::default()
        },
    }
}

fn run(config: &RunConfig, dir: &Path, name: &str) -> PathBuf {
    let path = dir.join(format!("{name}.mcap"));
    simulate_run(config, &path).unwrap_or_else(|e| panic!("{name}: {e}"));
    path
}

/// The series of `field` for every entry of a channel.
fn series(log: &LogReader, topic: &str, field: &str) -> Vec<Vec<f64>> {
    let data = log.read_channel(topic).unwrap();
    let entries = data.spec.labels.len().max(1);
    (0..entries)
        .map(|e| data.series(field, e).unwrap())
        .collect()
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

/// On the rigid, smooth west platform without wind the truck stands on its static axle loads:
/// the body's weight split by the lever rule between the axles, plus each wheel body's weight.
#[test]
fn on_the_smooth_platform_the_tyres_carry_the_lever_rule_axle_loads() {
    let dir = tempfile::tempdir().unwrap();
    let mut c = config(0.0, 80.0, Solver::Direct);
    c.road = RoadSettings {
        rough: false,
        ..RoadSettings::default()
    };
    let log = LogReader::open(run(&c, dir.path(), "parked")).unwrap();
    let truck = Truck::from_source(&SourceFile::read(VEHICLE).unwrap()).unwrap();
    let (xr, xf) = (truck.axle_x_m(0), truck.axle_x_m(1));
    let g = STANDARD_GRAVITY_MPS2;
    let body = truck.body.mass_kg * g;
    let expected = |axle: usize| {
        let share = if axle == 0 {
            xf / (xf - xr)
        } else {
            -xr / (xf - xr)
        };
        let wheel = [&truck.rear_axle, &truck.front_axle][axle].wheel_body_mass_kg * g;
        0.5 * body * share + wheel
    };
    let vertical = series(&log, "/vehicle/tyre/force", "vertical");
    let x = series(&log, "/vehicle/position", "x").remove(0);
    // Until the front axle reaches the deck (x = 0), minus the decimation filter's reach.
    let on_platform = x.iter().take_while(|p| **p + xf < -2.0).count();
    assert!(on_platform > 100, "{on_platform} samples on the platform");
    for (j, wheel) in WHEELS.iter().enumerate() {
        let want = expected(wheel.axle);
        for (k, f) in vertical[j][..on_platform].iter().enumerate() {
            assert!(
                (f - want).abs() < 1e-6 * want,
                "{} at sample {k}: {f} N, lever rule {want} N",
                wheel.name
            );
        }
    }
}

/// Peak and rms of the deck at C1, of the seat, and the largest vehicle LTR.
fn metrics(path: &Path) -> Vec<(String, f64)> {
    let log = LogReader::open(path).unwrap();
    let mut out = Vec::new();
    for (topic, name) in [
        ("/bridge/control/acceleration", "C1"),
        ("/vehicle/seat/acceleration", "seat"),
    ] {
        for field in ["vertical", "lateral"] {
            let s = &series(&log, topic, field)[0];
            out.push((format!("{name} {field} peak"), peak(s)));
            out.push((format!("{name} {field} rms"), rms(s)));
        }
    }
    let f = series(&log, "/vehicle/tyre/force", "vertical");
    let ltr = (0..f[0].len())
        .map(|k| {
            let (left, right) = (f[1][k] + f[3][k], f[0][k] + f[2][k]);
            ((left - right) / (left + right)).abs()
        })
        .fold(0.0, f64::max);
    out.push(("max |LTR|".into(), ltr));
    out
}

/// Per cut-off, the largest relative error of each metric against the direct solver, modal
/// runs of `base` with the modes below each cut-off.
fn modal_errors(
    base: &RunConfig,
    cutoffs_hz: &[f64],
    dir: &Path,
) -> Vec<(f64, Vec<(String, f64)>)> {
    let mut direct = base.clone();
    direct.simulation.solver = Solver::Direct;
    let tag = format!("{:?}", base.simulation.contact);
    let reference = metrics(&run(&direct, dir, &format!("direct-{tag}")));
    cutoffs_hz
        .iter()
        .map(|&cutoff_hz| {
            let mut c = base.clone();
            c.simulation.solver = Solver::Modal;
            c.simulation.modes_below_hz = Some(cutoff_hz);
            let m = metrics(&run(&c, dir, &format!("modal{cutoff_hz}-{tag}")));
            let errors: Vec<(String, f64)> = m
                .iter()
                .zip(&reference)
                .map(|((name, v), (_, r))| (name.clone(), (v - r).abs() / r.abs()))
                .collect();
            eprintln!("{tag}, modes below {cutoff_hz} Hz: {errors:?}");
            (cutoff_hz, errors)
        })
        .collect()
}

fn largest(errors: &[(String, f64)], pick: impl Fn(&str) -> bool) -> f64 {
    errors
        .iter()
        .filter(|(name, _)| pick(name))
        .map(|e| e.1)
        .fold(0.0, f64::max)
}

/// The acceptance run (U_b = 20 m/s, 100 km/h) with the tyres always in contact
/// (guided): the modal solver converges to the full FE model as modes are added, and with the
/// default modes (all below 25 Hz) every metric is within 2 %.
#[test]
fn modal_converges_to_direct_within_two_percent() {
    let dir = tempfile::tempdir().unwrap();
    let mut base = config(20.0, 100.0, Solver::Modal);
    base.simulation.contact = ContactModel::Guided;
    let worst: Vec<(f64, f64)> =
        modal_errors(&base, &[5.0, 15.0, DEFAULT_MODES_BELOW_HZ], dir.path())
            .iter()
            .map(|(cutoff, errors)| (*cutoff, largest(errors, |_| true)))
            .collect();
    for w in worst.windows(2) {
        assert!(
            w[1].1 < w[0].1,
            "no convergence from {:?} to {:?}",
            w[0],
            w[1]
        );
    }
    let (_, max) = worst.last().unwrap();
    assert!(*max < 0.02, "modal vs direct: {worst:?}");
}

/// A run with the default unilateral contact in which the wheels lift off again and again but
/// the truck stays up (U_b = 17 m/s at 100 km/h: at 20 m/s, the guided run's wind above, it
/// overturns, and at 18 m/s too). Each landing of a tyre is a kinked force on the deck right
/// under it, which excites modes above the default 25 Hz cut-off. The driver's seat and the LTR
/// meet the guided run's acceptance (2 %) at the default cut-off; the deck's acceleration at
/// C1, under the truck, converges as modes are added. (Measured: C1 0.5 % at 25 Hz, 0.09 %
/// at 50 Hz, 0.04 % at 100 Hz; the seat 0.15 %; at 20 m/s, before the run stopped at the
/// tip-over angle, C1 was 88 % at 25 Hz: the landings of a truck falling over.)
#[test]
fn with_lift_off_the_seat_converges_at_the_default_modes_and_the_deck_with_more() {
    let dir = tempfile::tempdir().unwrap();
    let base = config(17.0, 100.0, Solver::Modal);
    assert_eq!(base.simulation.contact, ContactModel::Unilateral);
    let errors = modal_errors(&base, &[DEFAULT_MODES_BELOW_HZ, 50.0, 100.0], dir.path());
    // The premise: the rear wheels lift off in the reference run.
    let reference = dir.path().join("direct-Unilateral.mcap");
    let safety = wvbi::analysis::analyze_log(&reference, None, &Default::default()).safety;
    let rear = safety.iter().find(|s| s.axle == "rear").unwrap();
    assert!(rear.lift_off_events > 0, "no lift-off: {rear:?}");
    let vehicle = |name: &str| name.starts_with("seat") || name.contains("LTR");
    let (_, at_default) = &errors[0];
    assert!(
        largest(at_default, vehicle) < 0.02,
        "seat and LTR: {at_default:?}"
    );
    let deck: Vec<f64> = errors
        .iter()
        .map(|(_, e)| largest(e, |n| n.starts_with("C1")))
        .collect();
    for w in deck.windows(2) {
        assert!(w[1] < w[0], "the deck at C1 does not converge: {deck:?}");
    }
}

/// The same run twice, with one and with two threads: the same bytes.
#[test]
fn a_run_is_byte_identical_with_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let c = config(15.0, 120.0, Solver::Modal);
    let bytes = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let path = pool.install(|| run(&c, dir.path(), &format!("t{threads}")));
        std::fs::read(path).unwrap()
    };
    let (one, two) = (bytes(1), bytes(2));
    assert!(one == two, "logs differ between 1 and 2 threads");
    assert_eq!(one, bytes(1), "a second run differs");
}

/// The Wild Bridge with no excitation, released from a displaced state: its energy
/// 1/2 v^T M v + 1/2 u^T K u falls at every step (Rayleigh damping, HHT's numerical damping).
#[test]
fn the_free_bridge_loses_energy_at_every_step() {
    let bridge = Bridge::from_source(&SourceFile::read(BRIDGE).unwrap()).unwrap();
    let fe = model::assemble(&bridge);
    let n = fe.dof_count();
    // Displaced by a static load: a vertical force at every free uz.
    let load: Vec<f64> = fe
        .reduced_dofs
        .iter()
        .map(|(_, d)| if *d == 2 { -1e5 } else { 0.0 })
        .collect();
    let u0 = model::modal::static_solve(&fe, &load).unwrap();
    let r = &bridge.damping;
    let damping = wvbi::dynamics::SystemMatrix::linear_combination(&[
        (r.mass_coefficient_per_s, &fe.mass),
        (r.stiffness_coefficient_s, &fe.stiffness),
    ]);
    let system = LinearSystem::new(fe.mass.clone(), damping, fe.stiffness.clone()).unwrap();
    let mut hht = Hht::new(system, HhtParams::default()).unwrap();
    let mut state: State = hht.initial_state(u0, vec![0.0; n], &vec![0.0; n]).unwrap();
    let energy = |s: &State, hht: &Hht<_>| {
        let quad = |m: &wvbi::model::assembly::SparseMatrix, x: &[f64]| {
            let mut y = vec![0.0; n];
            wvbi::dynamics::SystemMatrix::mul_add(m, x, 1.0, &mut y);
            0.5 * x.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>()
        };
        let sys: &LinearSystem<_> = hht.system();
        quad(&sys.mass, &s.velocity) + quad(&sys.stiffness, &s.displacement)
    };
    let zero = vec![0.0; n];
    let mut previous = energy(&state, &hht);
    let first = previous;
    for step in 0..3000 {
        hht.step(&mut state, &zero, &zero);
        let e = energy(&state, &hht);
        assert!(
            e < previous,
            "energy grew at step {step}: {previous} -> {e}"
        );
        previous = e;
    }
    assert!(
        previous < 0.9 * first,
        "energy {first} -> {previous} in 3 s"
    );
}

fn expect_error(c: &RunConfig, field: &str, words: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.mcap");
    let e = simulate_run(c, &path).expect_err("a bad run must fail");
    let text = e.to_string();
    assert!(
        text.contains(field) && text.contains(words),
        "error `{text}` should name `{field}` and say `{words}`"
    );
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "a failed run left a file"
    );
}

#[test]
fn bad_runs_are_refused_with_the_field_and_leave_no_log() {
    let ok = config(10.0, 80.0, Solver::Modal);
    let mut c = ok.clone();
    c.vehicle_speed_kmh = -5.0;
    expect_error(&c, "vehicle_speed_kmh", "positive");
    let mut c = ok.clone();
    c.simulation.lane = "hard_shoulder".into();
    expect_error(&c, "simulation.lane", "lane1");
    let mut c = ok.clone();
    c.simulation.log_rate_hz = 300.0;
    expect_error(&c, "simulation.log_rate_hz", "whole number");
    let mut c = ok.clone();
    c.simulation.modes = Some(10);
    c.simulation.modes_below_hz = Some(10.0);
    expect_error(&c, "simulation.modes", "at most one");
    let mut c = ok.clone();
    c.vehicle.text = c.vehicle.text.replacen("mass_kg = ", "mass_kg = -", 1);
    expect_error(&c, VEHICLE, "mass_kg");
    let mut c = ok.clone();
    c.wind.time.dt_s = Some(-1.0);
    expect_error(&c, "wind.time", "");
    // A gravity too strong for the truck's roll stiffness (its rolled body's gravity moment).
    let mut c = ok.clone();
    c.simulation.gravity_mps2 = 1e306;
    expect_error(&c, "vehicle.text", "not stable under gravity");
    // A state that overflows: the run fails with the time, no log that looks complete. A mean
    // wind of 1e100 m/s makes the aeroelastic stiffness K_ae ~ U^2 overwhelm the deck's
    // torsion (C_M' > 0): the bridge diverges within a step.
    // With the default unilateral contact the truck cannot stand in that wind at all: it
    // overturns at the start, before the bridge is integrated; with guided tyres it holds on
    // and the bridge diverges.
    let mut c = ok;
    c.basic_wind_speed_mps = 1e100;
    c.wind.turbulent = false;
    let dir = tempfile::tempdir().unwrap();
    let e = simulate_run(&c, &dir.path().join("x.mcap")).unwrap_err();
    assert!(matches!(e, SimulateError::OverturnedAtStart(_)), "{e}");
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
    c.simulation.contact = ContactModel::Guided;
    let e = simulate_run(&c, &dir.path().join("x.mcap")).unwrap_err();
    assert!(matches!(e, SimulateError::Integration(_)), "{e}");
    assert!(e.to_string().contains("non-finite"), "{e}");
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
}

/// A time step coarse for the modes kept is reported with the numbers.
#[test]
fn a_coarse_time_step_for_the_modes_kept_is_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let mut c = config(0.0, 120.0, Solver::Modal);
    c.simulation.time_step_s = 0.004;
    c.simulation.log_rate_hz = 250.0;
    c.simulation.modes_below_hz = Some(30.0);
    let summary = simulate_run(&c, &dir.path().join("coarse.mcap")).unwrap();
    assert!(
        summary
            .warnings
            .iter()
            .any(|w| w.contains("steps per period") && w.contains("0.004")),
        "{:?}",
        summary.warnings
    );
}
