//! The coupled simulator under wind against a hand moment balance: a steady mean wind
//! (`wind.turbulent = false`) on a smooth road (`road.rough = false`), so the truck's tyre loads
//! are those of the parked truck in the steady relative wind at its speed and yaw.
//!
//! Hand value, computed here from the truck file's data and the EN 1991-1-4 mean wind only:
//! U = k_r ln(z / z0) c_o U_b (terrain II: z0 = 0.05 m, k_r = 0.19, z_min = 2 m, c_o = 1; paper
//! eq. 4) at each deck wind point's own height above the ground, linear between the points and averaged
//! over the truck's `wind_averaging_length_m` around its CG at each sample; relative wind
//! U_R = sqrt(U^2 + V^2), psi = atan(U / V) (eqs. 7-8 with u = v = 0); loads q A C(psi) from the
//! coefficient table (`truck_hand::hand_wind_loads`); per-axle LTR from the free-body moment
//! balance with the gravity moment of the rolled body and axles (`truck_hand::hand_axle_ltr`).
//!
//! Two decks: the rigid west approach platform (the initial steady state, then the first
//! metres of driving) and the Wild Bridge around the arch crown (the deck flexes under the truck
//! and the static wind; the comparison is the LTR averaged over the passage of the crown zone,
//! within 1 %). Since the terrain-aware wind the deck wind varies along x (the valley is deepest
//! under the arch), and the quasi-static hand value leaves out the truck's dynamic response to a
//! wind that changes under it as it drives. Measured (2026-12-25, the crown's mean rear-axle LTR
//! against the hand, U_b = 20 m/s): +0.13 % at 30 km/h, +0.45-0.48 % at 45, +0.70-0.75 % at
//! 60, and -0.78 % (shipped bridge) or -1.02 % (the family-8 candidate of benches/families) at
//! 100 km/h, while the deck's J, I_y or I_z taken 100 times larger moved it by less than 0.04 %
//! (so it is not the deck's roll or flexure; on a flat datum, a wind even along x, it was
//! 0.03-0.05 % at 100 km/h). The crown is therefore judged at 30 km/h, where the hand's
//! quasi-static premise holds; the platform, whose wind is held, at 100 and 60 km/h.

use std::path::Path;

use wvbi::config::SourceFile;
use wvbi::log::LogReader;
use wvbi::model::Bridge;
use wvbi::model::bridge::MemberGroup;
use wvbi::simulate::{
    ContactModel, Direction, EmbeddedFile, RoadSettings, RunConfig, SimulateError,
    SimulationSettings, Solver, WindSettings, simulate_run,
};
use wvbi::units::STANDARD_AIR_DENSITY_KGPM3 as RHO_AIR;
use wvbi::vehicle::{self, Truck};

mod truck_hand;
use truck_hand::{hand_axle_ltr, hand_wind_loads};

const BRIDGE: &str = "data/bridges/wild_bridge.toml";
const VEHICLE: &str = "data/vehicles/high_sided_truck.toml";

fn embedded(path: &str) -> EmbeddedFile {
    EmbeddedFile {
        file: path.into(),
        text: std::fs::read_to_string(path).unwrap(),
    }
}

fn steady_config(basic_wind_speed_mps: f64, vehicle_speed_kmh: f64) -> RunConfig {
    RunConfig {
        seed: 11,
        basic_wind_speed_mps,
        vehicle_speed_kmh,
        parameters: Default::default(),
        bridge: embedded(BRIDGE),
        vehicle: embedded(VEHICLE),
        wind: WindSettings {
            turbulent: false,
            ..WindSettings::default()
        },
        road: RoadSettings {
            rough: false,
            ..RoadSettings::default()
        },
        simulation: SimulationSettings {
            solver: Solver::Direct,
            // The hand moment balance lets a windward tyre pull (LTR > 1 past the verge of
            // overturning); the unilateral default caps LTR at 1 by construction.
            contact: ContactModel::Guided,
            ..SimulationSettings::default()
        },
    }
}

/// EN 1991-1-4 mean wind, terrain category II, c_o = 1 (the run's defaults).
fn en_mean_wind_mps(height_m: f64, basic_wind_speed_mps: f64) -> f64 {
    let (z0, z_min, k_r) = (0.05, 2.0, 0.19);
    k_r * (height_m.max(z_min) / z0).ln() * basic_wind_speed_mps
}

/// The deck wind points' (x, EN mean speed at their own height above the ground), in x order.
fn deck_mean_wind(bridge: &Bridge, basic_wind_speed_mps: f64) -> Vec<(f64, f64)> {
    let mut deck: Vec<(f64, f64)> = bridge
        .wind_points(WindSettings::default().deck_spacing_m)
        .into_iter()
        .filter(|p| p.group == MemberGroup::Deck)
        .map(|p| (p.x_m, en_mean_wind_mps(p.height_m, basic_wind_speed_mps)))
        .collect();
    deck.sort_by(|a, b| a.0.total_cmp(&b.0));
    deck
}

/// The integral over `[from_m, to_m]` of the piecewise-linear wind through `points`, its end
/// values held beyond them (the platforms), by the trapezoid rule on every piece (exact).
fn integral_of_wind(points: &[(f64, f64)], from_m: f64, to_m: f64) -> f64 {
    let at = |x: f64| -> f64 {
        let (first, last) = (points[0], points[points.len() - 1]);
        if x <= first.0 {
            return first.1;
        }
        if x >= last.0 {
            return last.1;
        }
        let k = points.partition_point(|p| p.0 <= x);
        let (a, b) = (points[k - 1], points[k]);
        a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
    };
    let mut knots = vec![from_m];
    knots.extend(
        points
            .iter()
            .map(|p| p.0)
            .filter(|x| *x > from_m && *x < to_m),
    );
    knots.push(to_m);
    knots
        .windows(2)
        .map(|w| 0.5 * (at(w[0]) + at(w[1])) * (w[1] - w[0]))
        .sum()
}

/// Per-axle hand LTR with the truck's CG at `x_m`: the mean wind averaged over the truck's
/// `wind_averaging_length_m` around it.
fn hand_ltr(truck: &Truck, wind: &[(f64, f64)], c: &RunConfig, x_m: f64) -> [f64; 2] {
    let half = 0.5 * truck.aerodynamics.wind_averaging_length_m;
    let u = integral_of_wind(wind, x_m - half, x_m + half) / (2.0 * half);
    let v = c.vehicle_speed_kmh / 3.6;
    let loads = hand_wind_loads(truck, u.hypot(v), u.atan2(v), RHO_AIR);
    hand_axle_ltr(truck, loads)
}

struct Crossing {
    x_m: Vec<f64>,
    /// Per sample, per axle (rear, front).
    ltr: Vec<[f64; 2]>,
}

fn crossing(c: &RunConfig, dir: &Path) -> Crossing {
    let path = dir.join(format!("{}.mcap", c.run_id()));
    simulate_run(c, &path).unwrap();
    let log = LogReader::open(&path).unwrap();
    let tyres = log.read_channel("/vehicle/tyre/force").unwrap();
    let vertical: Vec<Vec<f64>> = (0..4)
        .map(|j| tyres.series("vertical", j).unwrap())
        .collect();
    let x_m = log
        .read_channel("/vehicle/position")
        .unwrap()
        .series("x", 0)
        .unwrap();
    let ltr = (0..x_m.len())
        .map(|k| {
            let f: Vec<f64> = vertical.iter().map(|s| s[k]).collect();
            [
                vehicle::load_transfer_ratio(&f, Some(0)),
                vehicle::load_transfer_ratio(&f, Some(1)),
            ]
        })
        .collect();
    Crossing { x_m, ltr }
}

/// The mean LTR per axle over the samples with the CG in `[from_m, to_m]`: the run's and the
/// hand one at each sample's position.
fn mean_ltr(
    run: &Crossing,
    hand: impl Fn(f64) -> [f64; 2],
    from_m: f64,
    to_m: f64,
) -> ([f64; 2], [f64; 2], usize) {
    let picked: Vec<(f64, &[f64; 2])> = run
        .x_m
        .iter()
        .zip(&run.ltr)
        .filter(|(x, _)| **x >= from_m && **x <= to_m)
        .map(|(x, l)| (*x, l))
        .collect();
    let n = picked.len();
    let hands: Vec<[f64; 2]> = picked.iter().map(|(x, _)| hand(*x)).collect();
    let code = std::array::from_fn(|a| picked.iter().map(|(_, l)| l[a]).sum::<f64>() / n as f64);
    let hand = std::array::from_fn(|a| hands.iter().map(|l| l[a]).sum::<f64>() / n as f64);
    (code, hand, n)
}

/// Asserts that the run's mean LTR per axle over the CG in `[from_m, to_m]` (more than 50
/// samples) is within 1 % of the hand value's mean there; returns the hand value.
fn assert_ltr_is_the_hand_one(
    run: &Crossing,
    hand: impl Fn(f64) -> [f64; 2],
    from_m: f64,
    to_m: f64,
    label: &str,
) -> [f64; 2] {
    let (code, hand, n) = mean_ltr(run, hand, from_m, to_m);
    eprintln!("{label}: LTR {code:?}, hand {hand:?}");
    assert!(n > 50, "{label}: {n} samples");
    for a in 0..2 {
        let err = (code[a] - hand[a]).abs() / hand[a].abs();
        assert!(
            err < 0.01,
            "{label}, axle {a}: LTR {} vs hand {} ({:.3} %)",
            code[a],
            hand[a],
            100.0 * err
        );
    }
    hand
}

#[test]
fn steady_wind_ltr_per_axle_equals_the_hand_moment_balance_on_platform_and_bridge() {
    let dir = tempfile::tempdir().unwrap();
    let truck = Truck::from_source(&SourceFile::read(VEHICLE).unwrap()).unwrap();
    let bridge = Bridge::from_source(&SourceFile::read(BRIDGE).unwrap()).unwrap();
    let deck = bridge.deck.as_ref().unwrap();
    let deck_x: Vec<f64> = deck.path.iter().map(|n| bridge.nodes[*n].x_m).collect();
    let (west, east) = (deck_x[0], deck_x[deck_x.len() - 1]);
    let crown_m = 0.5 * (west + east);
    // (U_b, vehicle speed, whether the crown is judged: see the header)
    for (basic_wind_speed_mps, vehicle_speed_kmh, crown) in [
        (20.0, 100.0, false),
        (15.0, 60.0, false),
        (20.0, 30.0, true),
    ] {
        let c = steady_config(basic_wind_speed_mps, vehicle_speed_kmh);
        let run = crossing(&c, dir.path());
        let wind = deck_mean_wind(&bridge, basic_wind_speed_mps);
        let hand_at = |x_m: f64| hand_ltr(&truck, &wind, &c, x_m);
        let name = format!("U_b = {basic_wind_speed_mps} m/s, {vehicle_speed_kmh} km/h");
        // Rigid platform: the CG from its start until the front axle is 5 m before the deck
        // (the averaging window stays on the platform's held wind).
        let front = truck.front_axle.distance_from_cg_m;
        let from = run.x_m[0];
        let to = west - front - 5.0;
        assert_ltr_is_the_hand_one(&run, hand_at, from, to, &format!("{name}, platform"));
        if !crown {
            continue;
        }
        // The flexible deck around the crown: +-10 m.
        let (from, to) = (crown_m - 10.0, crown_m + 10.0);
        let hand = assert_ltr_is_the_hand_one(&run, hand_at, from, to, &format!("{name}, crown"));
        // The rear axle governs (it carries less of the body's weight).
        assert!(hand[0] > hand[1], "{name}: {hand:?}");
    }
}

/// The direction rule (`simulation.direction`): a westbound truck is an eastbound one turned
/// 180 degrees about z, so in a steady crosswind its yaw is -atan(U / V) (the wind from its
/// left) and its per-axle LTR (left minus right) is the hand moment balance at that yaw: the
/// windward wheels swap and the LTR changes sign. Checked on the rigid east platform (where a
/// westbound crossing starts) and around the crown, with the hand values of the eastbound test.
#[test]
fn westbound_the_yaw_and_the_ltr_change_sign_against_the_hand_moment_balance() {
    let dir = tempfile::tempdir().unwrap();
    let truck = Truck::from_source(&SourceFile::read(VEHICLE).unwrap()).unwrap();
    let bridge = Bridge::from_source(&SourceFile::read(BRIDGE).unwrap()).unwrap();
    let deck = bridge.deck.as_ref().unwrap();
    let deck_x: Vec<f64> = deck.path.iter().map(|n| bridge.nodes[*n].x_m).collect();
    let (west, east) = (deck_x[0], deck_x[deck_x.len() - 1]);
    let crown_m = 0.5 * (west + east);
    // 30 km/h: the crown judged where the hand's quasi-static premise holds (see the header).
    let (basic_wind_speed_mps, vehicle_speed_kmh) = (20.0, 30.0);
    let mut c = steady_config(basic_wind_speed_mps, vehicle_speed_kmh);
    c.simulation.direction = Direction::Westbound;
    let run = crossing(&c, dir.path());
    assert!(
        run.x_m[0] > east && run.x_m[run.x_m.len() - 1] < west,
        "drives along -x"
    );
    let wind = deck_mean_wind(&bridge, basic_wind_speed_mps);
    let v = vehicle_speed_kmh / 3.6;
    let mean_u = |x_m: f64| {
        let half = 0.5 * truck.aerodynamics.wind_averaging_length_m;
        integral_of_wind(&wind, x_m - half, x_m + half) / (2.0 * half)
    };
    // The hand value at the mirrored yaw: psi = -atan(U / V).
    let hand_at = |x_m: f64| {
        let u = mean_u(x_m);
        hand_axle_ltr(
            &truck,
            hand_wind_loads(&truck, u.hypot(v), -u.atan2(v), RHO_AIR),
        )
    };
    let front = truck.front_axle.distance_from_cg_m;
    for (zone, from, to) in [
        ("east platform", east + front + 5.0, run.x_m[0]),
        ("crown", crown_m - 10.0, crown_m + 10.0),
    ] {
        let label = format!("westbound, {zone}");
        let hand = assert_ltr_is_the_hand_one(&run, hand_at, from, to, &label);
        for h in hand {
            assert!(h < 0.0, "{zone}: the load moves to the right wheels");
        }
    }
    // The yaw on the platform, exactly the hand angle of the held end wind.
    let path = dir.path().join(format!("{}.mcap", c.run_id()));
    let log = LogReader::open(&path).unwrap();
    let yaw = log
        .read_channel("/wind/vehicle")
        .unwrap()
        .series("yaw_angle", 0)
        .unwrap();
    let k = run
        .x_m
        .iter()
        .position(|x| *x < east + front + 10.0)
        .unwrap()
        / 2;
    let hand_yaw = -mean_u(run.x_m[k]).atan2(v);
    assert!(
        (yaw[k] - hand_yaw).abs() < 1e-9,
        "yaw {} vs hand {hand_yaw}",
        yaw[k]
    );
}

/// A skewed mean wind (`wind.direction_deg = 60`): the truck's relative wind is the full vector,
/// the deck-normal component U sin(theta) across and U cos(theta) along the travel (a tail
/// wind eastbound), so on the rigid west platform its yaw is atan2(U sin, V - U cos) and its
/// per-axle LTR the hand moment balance at that speed and yaw.
#[test]
fn a_skewed_wind_gives_the_hand_yaw_and_ltr() {
    let dir = tempfile::tempdir().unwrap();
    let truck = Truck::from_source(&SourceFile::read(VEHICLE).unwrap()).unwrap();
    let bridge = Bridge::from_source(&SourceFile::read(BRIDGE).unwrap()).unwrap();
    let deck = bridge.deck.as_ref().unwrap();
    let west = bridge.nodes[deck.path[0]].x_m;
    let (basic_wind_speed_mps, vehicle_speed_kmh, theta_deg) = (20.0, 100.0, 60.0f64);
    let mut c = steady_config(basic_wind_speed_mps, vehicle_speed_kmh);
    c.wind.direction_deg = theta_deg;
    let run = crossing(&c, dir.path());
    let wind = deck_mean_wind(&bridge, basic_wind_speed_mps);
    let v = vehicle_speed_kmh / 3.6;
    let (ex, ey) = (theta_deg.to_radians().cos(), theta_deg.to_radians().sin());
    let relative = |x_m: f64| {
        let half = 0.5 * truck.aerodynamics.wind_averaging_length_m;
        let u = integral_of_wind(&wind, x_m - half, x_m + half) / (2.0 * half);
        let (across, along) = (u * ey, v - u * ex);
        (across.hypot(along), across.atan2(along))
    };
    let hand_at = |x_m: f64| {
        let (speed, yaw) = relative(x_m);
        hand_axle_ltr(&truck, hand_wind_loads(&truck, speed, yaw, RHO_AIR))
    };
    let front = truck.front_axle.distance_from_cg_m;
    let platform = (run.x_m[0], west - front - 5.0);
    assert_ltr_is_the_hand_one(
        &run,
        hand_at,
        platform.0,
        platform.1,
        "skew 60 deg, platform",
    );
    let log = LogReader::open(dir.path().join(format!("{}.mcap", c.run_id()))).unwrap();
    let w = log.read_channel("/wind/vehicle").unwrap();
    let (speed, yaw) = (
        w.series("speed", 0).unwrap(),
        w.series("yaw_angle", 0).unwrap(),
    );
    let k = 10;
    let (hand_speed, hand_yaw) = relative(run.x_m[k]);
    assert!(
        (yaw[k] - hand_yaw).abs() < 1e-9,
        "yaw {} vs {hand_yaw}",
        yaw[k]
    );
    assert!(
        (speed[k] - hand_speed).abs() < 1e-9 * hand_speed,
        "speed {} vs {hand_speed}",
        speed[k]
    );
}

/// Past overturning, with the default unilateral contact: a steady wind in which the truck
/// stands on the approach platform (hand LTR below 1 on both axles there) but not at the arch
/// crown (hand LTR above 1 on both: both windward wheels would pull). The truck starts, the
/// windward wheels lift on the bridge, the body rolls past the tip-over angle atan(b1 / h) and
/// the run stops with `Overturned` on the deck, leaving no log.
#[test]
fn a_truck_past_overturning_stops_the_run_on_the_bridge() {
    let dir = tempfile::tempdir().unwrap();
    let truck = Truck::from_source(&SourceFile::read(VEHICLE).unwrap()).unwrap();
    let bridge = Bridge::from_source(&SourceFile::read(BRIDGE).unwrap()).unwrap();
    let deck = bridge.deck.as_ref().unwrap();
    let deck_x: Vec<f64> = deck.path.iter().map(|n| bridge.nodes[*n].x_m).collect();
    let (west, east) = (deck_x[0], deck_x[deck_x.len() - 1]);
    let crown_m = 0.5 * (west + east);
    let vehicle_speed_kmh = 100.0;
    let basic_wind_speed_mps = [22.0, 24.0, 26.0, 28.0, 30.0]
        .into_iter()
        .find(|&u| {
            let c = steady_config(u, vehicle_speed_kmh);
            let wind = deck_mean_wind(&bridge, u);
            let platform = hand_ltr(&truck, &wind, &c, west - 50.0);
            let crown = hand_ltr(&truck, &wind, &c, crown_m);
            platform.iter().all(|l| *l < 1.0) && crown.iter().all(|l| *l > 1.0)
        })
        .expect("a wind that the truck stands on the platform and not at the crown");
    let mut c = steady_config(basic_wind_speed_mps, vehicle_speed_kmh);
    c.simulation.contact = ContactModel::Unilateral;
    let path = dir.path().join("over.mcap");
    let e = simulate_run(&c, &path).unwrap_err();
    let tip_deg = (truck.geometry.half_track_m / truck.geometry.cg_height_above_road_m())
        .atan()
        .to_degrees();
    match e {
        SimulateError::Overturned {
            x_m,
            roll_deg,
            tip_deg: reported,
            ..
        } => {
            assert!(x_m > west && x_m < east, "on the deck: x = {x_m} m");
            assert!(
                (reported - tip_deg).abs() < 1e-12,
                "{reported} vs {tip_deg}"
            );
            assert!(roll_deg > tip_deg);
            eprintln!("U_b = {basic_wind_speed_mps} m/s: overturned at x = {x_m:.1} m");
        }
        other => panic!("expected Overturned, got {other}"),
    }
    assert!(!path.exists(), "no log");
}
