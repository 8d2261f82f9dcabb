//! The sensitivity chain against a hand moment balance (issue 26 part 6): the elementary effect
//! of the truck's rolling-moment coefficient on its critical wind, measured by a Morris design
//! with root-searched critical winds on the real pipeline (the Wild Bridge, the truck file, the
//! coupled integration), against the derivative from a hand static balance of the truck in a
//! steady crosswind.
//!
//! The hand balance (free bodies of the paper's 11-DOF truck, overturning towards the leeward
//! side positive; a smooth road, a mean wind without turbulence, the guided tyres): with
//! q = rho (U^2 + V^2) / 2, psi = atan(U / V), the side force F_S = q A C_S, the rolling moment
//! about the road M_R = s q A h C_R (s the coefficient's factor), the lift F_L = q A C_L and the
//! yaw moment M_Y = q A h C_Y (the table interpolated linearly in psi),
//! - the body's lateral and yaw balance shares F_S between the axles' lateral springs:
//!   F_f = (F_S l2 + M_Y) / (l1 + l2), F_r = (F_S l1 - M_Y) / (l1 + l2);
//! - the body's roll Theta about its roll axis (the axle level, h2 below the centre of gravity),
//!   with the roll stiffness k_s = 2 k_v b2^2 per axle of the vertical suspensions and the
//!   body's weight acting on its roll: sum_a k_s (Theta - Phi_a) = M_R - r_a F_S + m_c g h2 Theta;
//! - each axle beam's roll Phi_a, held by its tyres (2 k_t b1^2), pushed by the suspensions,
//!   the lateral tyre force at the road (the lever r_a) and its weight W_a:
//!   2 k_t b1^2 Phi_a = k_s (Theta - Phi_a) + r_a F_a + W_a r_a Phi_a;
//! - the load transfer: LTR = sum_a 2 k_t b1 Phi_a / (W - F_L), W the truck's weight.
//!
//! The hand balance gives the critical wind at the truck, U_t (LTR = 1). The wind is steady at
//! the truck on the approach road before the bridge (the truck starts there in static
//! equilibrium), at the EN 1991-1-4 exposure of the minimum height (the truck's reference
//! height is below z_min): U_t = c_r(z_min) U_b. So the criterion is judged in that zone,
//! unfiltered, and the pipeline's root-searched critical basic wind speed must be
//! U_t(s) / c_r(z_min) for every point of the design, and each measured elementary effect
//! dU_b / ds the hand one, (U_t(s1) - U_t(s0)) / (c_r(z_min) (s1 - s0)), each within the root
//! search's brackets (no other allowance).
//!
//! On the bridge the same balance is not exact: the wind at the truck rises from 14 to 26 m/s
//! over the first 80 m of the deck (U_b = 20.4 m/s), which sets the truck rolling (the LTR
//! oscillates +-5 % about the quasi-static value and the oscillation outlasts the bridge), so
//! the bridge's critical wind carries the truck's dynamics as well.

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use wvbi::table::{self, CriticalSearchRow, DesignOutputRow};

const ROLL: &str = "vehicle.aerodynamics.coefficients.roll:scale";
const VEHICLE_SPEED_KMH: f64 = 80.0;

/// The truck file's numbers the balance needs.
struct Truck {
    body_kg: f64,
    front_wheel_kg: f64,
    rear_wheel_kg: f64,
    l1_m: f64,
    l2_m: f64,
    b1_m: f64,
    b2_m: f64,
    h2_m: f64,
    axle_height_m: f64,
    suspension_npm: f64,
    tyre_npm: f64,
    area_m2: f64,
    height_m: f64,
    psi_deg: Vec<f64>,
    side: Vec<f64>,
    lift: Vec<f64>,
    roll: Vec<f64>,
    yaw: Vec<f64>,
    /// 1 with the weights' moments on the rolled body and axles, 0 without
    /// (`simulation.vehicle_gravity_moment = false`).
    gravity_moment: f64,
}

impl Truck {
    fn read(path: &Path) -> Truck {
        let t: toml::Table = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let num = |dotted: &str| -> f64 {
            let mut v = &toml::Value::Table(t.clone());
            for k in dotted.split('.') {
                v = &v[k];
            }
            v.as_float().unwrap_or_else(|| panic!("{dotted}"))
        };
        let list = |name: &str| -> Vec<f64> {
            t["aerodynamics"]["coefficients"][name]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_float().unwrap())
                .collect()
        };
        // The balance assumes the two axles alike (the truck file has them so).
        for part in ["suspension", "tyre"] {
            let k = |axle: &str| num(&format!("{axle}_axle.{part}.vertical_stiffness_npm"));
            assert_eq!(k("front"), k("rear"), "{part}");
        }
        assert_eq!(num("aerodynamics.moment_reference_x_m"), 0.0);
        Truck {
            body_kg: num("body.mass_kg"),
            front_wheel_kg: num("front_axle.wheel_body_mass_kg"),
            rear_wheel_kg: num("rear_axle.wheel_body_mass_kg"),
            l1_m: num("front_axle.distance_from_cg_m"),
            l2_m: num("rear_axle.distance_from_cg_m"),
            b1_m: num("geometry.half_track_m"),
            b2_m: num("geometry.half_suspension_spacing_m"),
            h2_m: num("geometry.cg_height_above_axles_m"),
            axle_height_m: num("geometry.axle_height_m"),
            suspension_npm: num("front_axle.suspension.vertical_stiffness_npm"),
            tyre_npm: num("front_axle.tyre.vertical_stiffness_npm"),
            area_m2: num("aerodynamics.reference_area_m2"),
            height_m: num("aerodynamics.reference_height_m"),
            psi_deg: list("psi_deg"),
            side: list("side"),
            lift: list("lift"),
            roll: list("roll"),
            yaw: list("yaw"),
            gravity_moment: 1.0,
        }
    }

    /// A coefficient at yaw angle psi (linear in the table).
    fn at(&self, c: &[f64], psi_deg: f64) -> f64 {
        let p = &self.psi_deg;
        let i = p.windows(2).position(|w| psi_deg <= w[1]).unwrap();
        let t = (psi_deg - p[i]) / (p[i + 1] - p[i]);
        c[i] + t * (c[i + 1] - c[i])
    }

    /// The whole truck's LTR in a steady crosswind `wind_mps` at the truck, driving at
    /// `speed_mps`, the rolling-moment coefficient scaled by `s`.
    fn ltr(&self, wind_mps: f64, speed_mps: f64, s: f64) -> f64 {
        let g = wvbi::units::STANDARD_GRAVITY_MPS2;
        let q =
            0.5 * wvbi::units::STANDARD_AIR_DENSITY_KGPM3 * (wind_mps.powi(2) + speed_mps.powi(2));
        let psi = wind_mps.atan2(speed_mps).to_degrees();
        let (qa, qah) = (q * self.area_m2, q * self.area_m2 * self.height_m);
        let side = qa * self.at(&self.side, psi);
        let roll = s * qah * self.at(&self.roll, psi);
        let lift = qa * self.at(&self.lift, psi);
        let yaw = qah * self.at(&self.yaw, psi);
        let (l1, l2, ra) = (self.l1_m, self.l2_m, self.axle_height_m);
        let front_lateral = (side * l2 + yaw) / (l1 + l2);
        let rear_lateral = (side * l1 - yaw) / (l1 + l2);
        let front_weight = self.body_kg * g * l2 / (l1 + l2) + 2.0 * self.front_wheel_kg * g;
        let rear_weight = self.body_kg * g * l1 / (l1 + l2) + 2.0 * self.rear_wheel_kg * g;
        let ks = 2.0 * self.suspension_npm * self.b2_m.powi(2);
        let kt = 2.0 * self.tyre_npm * self.b1_m.powi(2);
        // Unknowns: the body's roll Theta, the front and rear axle beams' rolls Phi_f, Phi_r.
        let m = Matrix3::new(
            2.0 * ks - self.gravity_moment * self.body_kg * g * self.h2_m,
            -ks,
            -ks,
            -ks,
            kt + ks - self.gravity_moment * front_weight * ra,
            0.0,
            -ks,
            0.0,
            kt + ks - self.gravity_moment * rear_weight * ra,
        );
        let rhs = Vector3::new(roll - ra * side, ra * front_lateral, ra * rear_lateral);
        let x = m.lu().solve(&rhs).unwrap();
        let transfer = 2.0 * self.tyre_npm * self.b1_m * (x[1] + x[2]);
        let weight = (self.body_kg + 2.0 * self.front_wheel_kg + 2.0 * self.rear_wheel_kg) * g;
        transfer / (weight - lift)
    }

    /// The wind at the truck where the LTR reaches 1 (bisection to 1e-9 m/s).
    fn critical_wind_mps(&self, speed_mps: f64, s: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, 100.0);
        assert!(self.ltr(hi, speed_mps, s) > 1.0);
        while hi - lo > 1e-9 {
            let mid = 0.5 * (lo + hi);
            if self.ltr(mid, speed_mps, s) < 1.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// Runs the quick pipeline into `out` at one vehicle speed in a steady crosswind on a smooth
/// road (guided tyres), the whole truck's unfiltered LTR judged on the approach road, every
/// configuration's critical wind root-searched to 0.01 m/s, with the settings `extra`.
fn run_steady(out: &Path, extra: &[String]) {
    let mut sets = vec![
        "sweep.basic_wind_speed_mps=[15.0]".to_string(),
        format!("sweep.vehicle_speed_kmh=[{VEHICLE_SPEED_KMH:.1}]"),
        "baseline.no_wind=false".into(),
        "wind.turbulent=false".into(),
        "road.rough=false".into(),
        "simulation.contact=\"guided\"".into(),
        "analysis.safety.axles=[\"vehicle\"]".into(),
        "analysis.safety.lowpass_hz=\"none\"".into(),
        "analysis.safety.zone={ from_m = -40.0, to_m = -10.0 }".into(),
        "critical_search={ low_mps = 5.0, high_mps = 50.0, tolerance_mps = 0.01, max_runs = 30 }"
            .into(),
    ];
    sets.extend_from_slice(extra);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["run", "pipelines/quick.toml", "--out"])
        .arg(out)
        .args(sets.iter().flat_map(|s| ["--set", s.as_str()]))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn the_rolling_moments_elementary_effect_on_the_critical_wind_is_the_hand_balances() {
    let truck = Truck::read(Path::new("data/vehicles/high_sided_truck.toml"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("oracle");
    run_steady(
        &out,
        &[
            "design.method=\"morris\"".into(),
            "design.trajectories=3".into(),
            format!("design.inputs=[\"{ROLL}\"]"),
            format!(
                "design.measure=[{{ name = \"critical\", measure = {{ table = \"critical_search\", column = \"critical_basic_wind_speed_mps\", where = {{ vehicle_speed_kmh = \"{VEHICLE_SPEED_KMH}\" }}, reduce = \"max\" }} }}]"
            ),
        ],
    );
    let outputs: Vec<DesignOutputRow> =
        table::read_rows(&table::table_path(&out, "design_outputs")).unwrap();
    let search: Vec<CriticalSearchRow> =
        table::read_rows(&table::table_path(&out, "critical_search")).unwrap();
    // Per design point: the factor, the measured critical U_b and its bracket's width.
    let points: Vec<(f64, f64, f64)> = outputs
        .iter()
        .map(|r| {
            let inputs: serde_json::Value = serde_json::from_str(&r.inputs_json).unwrap();
            let s = inputs[ROLL].as_f64().unwrap();
            let row = search
                .iter()
                .find(|c| {
                    let g: serde_json::Value = serde_json::from_str(&c.group_json).unwrap();
                    g["design_point"].as_str() == Some(&r.design_point.to_string())
                })
                .unwrap_or_else(|| panic!("no search for point {}", r.design_point));
            assert_eq!(row.status, "converged", "{row:?}");
            let width =
                row.upper_basic_wind_speed_mps.unwrap() - row.lower_basic_wind_speed_mps.unwrap();
            (s, r.value.unwrap(), width)
        })
        .collect();
    assert_eq!(points.len(), 6, "3 trajectories of 2 points");
    let speed_mps = VEHICLE_SPEED_KMH / 3.6;
    let exposure = exposure_at_minimum_height();
    for (s, ub, width) in &points {
        let hand = truck.critical_wind_mps(speed_mps, *s) / exposure;
        assert!(
            (ub - hand).abs() <= *width,
            "factor {s}: critical U_b {ub} m/s, by hand {hand} m/s ({points:?})"
        );
    }
    // Each trajectory's elementary effect, measured and by hand.
    for pair in points.chunks(2) {
        let ((s0, u0, w0), (s1, u1, w1)) = (pair[0], pair[1]);
        assert!((s1 - s0).abs() > 0.1, "{pair:?}");
        let measured = (u1 - u0) / (s1 - s0);
        let hand = (truck.critical_wind_mps(speed_mps, s1)
            - truck.critical_wind_mps(speed_mps, s0))
            / (exposure * (s1 - s0));
        let tolerance = (w0 + w1) / (s1 - s0).abs();
        assert!(
            (measured - hand).abs() <= tolerance,
            "dU_b/ds measured {measured} m/s, by hand {hand} m/s, tolerance {tolerance} ({pair:?})"
        );
        // A larger rolling moment lowers the critical wind.
        assert!(hand < 0.0 && measured < 0.0);
    }
}

/// The same balance without the weights' moments on the rolled truck
/// (`simulation.vehicle_gravity_moment = false`, a model linear about the upright truck): the
/// pipeline's critical wind on the approach road is the hand one with and without them, and
/// the two differ by far more than the brackets.
#[test]
fn without_the_gravity_moment_the_critical_wind_is_the_balance_without_it() {
    let mut truck = Truck::read(Path::new("data/vehicles/high_sided_truck.toml"));
    let dir = tempfile::tempdir().unwrap();
    let speed_mps = VEHICLE_SPEED_KMH / 3.6;
    let mut found = Vec::new();
    for (name, moment) in [("with", 1.0), ("without", 0.0)] {
        let out = dir.path().join(name);
        run_steady(
            &out,
            &[format!(
                "simulation.vehicle_gravity_moment={}",
                moment == 1.0
            )],
        );
        let rows: Vec<CriticalSearchRow> =
            table::read_rows(&table::table_path(&out, "critical_search")).unwrap();
        let r = &rows[0];
        let width = r.upper_basic_wind_speed_mps.unwrap() - r.lower_basic_wind_speed_mps.unwrap();
        truck.gravity_moment = moment;
        let hand = truck.critical_wind_mps(speed_mps, 1.0) / exposure_at_minimum_height();
        let ub = r.critical_basic_wind_speed_mps.unwrap();
        assert!(
            (ub - hand).abs() <= width,
            "{name}: {ub} m/s, by hand {hand} m/s"
        );
        found.push(ub);
    }
    // The rolled truck's weight lowers its critical wind.
    assert!(found[1] - found[0] > 0.5, "{found:?}");
}

/// EN 1991-1-4 4.3.2 and Table 4.1, terrain category II (the pipeline's): the roughness factor
/// below the minimum height, c_r(z_min) = k_r ln(z_min / z0), k_r = 0.19 (z0 / 0.05)^0.07,
/// z0 = 0.05 m, z_min = 2 m; the orography factor 1.
fn exposure_at_minimum_height() -> f64 {
    let (z0_m, z_min_m) = (0.05_f64, 2.0_f64);
    let k_r = 0.19 * (z0_m / 0.05).powf(0.07);
    k_r * (z_min_m / z0_m).ln()
}
