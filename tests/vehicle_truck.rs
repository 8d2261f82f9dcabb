//! The truck against hand derivations: static axle loads, zero initial acceleration, the roll
//! and load transfer ratio under a static lateral load and in a steady crosswind by free-body
//! moment balance with the gravity moment of the rolled body, natural frequencies from the
//! symmetric / antisymmetric decomposition, wind-load interpolation and symmetry.

use faer::Mat;
use nalgebra::{DMatrix, SymmetricEigen};
use wvbi::config::SourceFile;
use wvbi::dynamics::{FactorKind, Hht, HhtParams, LinearSystem};
use wvbi::units::STANDARD_GRAVITY_MPS2 as G;
use wvbi::vehicle::{self, RelativeWind, Truck, TruckModel, WindLoads, dof};

use wvbi::units::STANDARD_AIR_DENSITY_KGPM3 as RHO_AIR;

mod truck_hand;
use truck_hand::hand_static_roll;

fn truck() -> Truck {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/vehicles/high_sided_truck.toml"
    );
    Truck::from_source(&SourceFile::read(path).unwrap()).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn table_3_is_read_in_si() {
    let t = truck();
    assert_eq!(t.body.mass_kg, 4480.0);
    assert_eq!(t.front_axle.distance_from_cg_m, 3.0);
    assert_eq!(t.rear_axle.distance_from_cg_m, 5.0);
    assert_eq!(t.front_axle.suspension.vertical_damping_nspm, 23.21e3);
    assert!((t.total_mass_kg() - 7500.0).abs() < 1e-9);
    assert!(t.aerodynamics.representative);
}

#[test]
fn parked_truck_tyre_forces_equal_the_static_axle_loads() {
    // Hand: the body weight splits by the lever rule, rear l1 / (l1 + l2), front l2 / (l1 + l2);
    // each axle adds its two wheel bodies; left and right carry half each (symmetry).
    let t = truck();
    let (l1, l2) = (
        t.front_axle.distance_from_cg_m,
        t.rear_axle.distance_from_cg_m,
    );
    let wb = t.body.mass_kg * G;
    let rear = wb * l1 / (l1 + l2) + 2.0 * t.rear_axle.wheel_body_mass_kg * G;
    let front = wb * l2 / (l1 + l2) + 2.0 * t.front_axle.wheel_body_mass_kg * G;
    let m = TruckModel::new(&t, G).unwrap();
    let eq = m.static_equilibrium();
    let f = eq.tyre_forces_n;
    for (i, expected) in [rear / 2.0, rear / 2.0, front / 2.0, front / 2.0]
        .iter()
        .enumerate()
    {
        assert!(
            rel(f[i], *expected) < 1e-10,
            "wheel {i}: {} vs {expected}",
            f[i]
        );
    }
    for lateral in &f[4..] {
        assert!(lateral.abs() < 1e-8 * wb, "lateral {lateral}");
    }
    // Rear axle 3/8 of 43.93 kN + 13.93 kN = 30.40 kN; front 41.10 + 15.69 = 43.15 kN (Table 3).
    assert!(
        (rear - 30.40e3).abs() < 10.0 && (front - 43.15e3).abs() < 10.0,
        "{rear} {front}"
    );
}

#[test]
fn static_equilibrium_is_the_initial_state_zero_acceleration() {
    let t = truck();
    let m = TruckModel::new(&t, G).unwrap();
    let eq = m.static_equilibrium();
    let system = LinearSystem::new(m.mass.clone(), m.damping.clone(), m.stiffness.clone()).unwrap();
    let mut hht = Hht::new(system, HhtParams::default()).unwrap();
    // M, C, K of the truck are symmetric, so the effective matrix is factorised by Cholesky.
    assert_eq!(hht.factor_kind(), FactorKind::Cholesky);
    let mut s = hht
        .initial_state(eq.displacement.to_vec(), vec![0.0; 11], &m.gravity)
        .unwrap();
    let a_max = s.acceleration.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(a_max < 1e-9, "initial acceleration {a_max:e}");
    // And it stays there: 2 s under gravity alone.
    let gravity = m.gravity;
    hht.run(&mut s, 2000, |_, f| f.copy_from_slice(&gravity), |_| {})
        .unwrap();
    for i in 0..11 {
        assert!(
            (s.displacement[i] - eq.displacement[i]).abs() < 1e-12,
            "dof {i} drifted"
        );
    }
}

#[test]
fn wind_loads_interpolate_the_table_with_odd_even_symmetry() {
    let t = truck();
    // U = 25 m/s across (towards +y), V = 120 km/h: psi = atan(25 / 33.33) = 36.87 deg.
    let v = 120.0 / 3.6;
    let w = RelativeWind::new(v, [0.0, 25.0, 0.0]);
    assert!((w.speed_mps - (25.0f64 * 25.0 + v * v).sqrt()).abs() < 1e-12);
    let psi = 25.0f64.atan2(v).to_degrees();
    assert!((w.yaw_rad.to_degrees() - psi).abs() < 1e-12);
    // Table rows at 30 and 40 deg, fraction (psi - 30) / 10.
    let f = (psi - 30.0) / 10.0;
    let lin = |a: f64, b: f64| a + f * (b - a);
    let q_a = 0.5 * RHO_AIR * w.speed_mps.powi(2) * 10.5;
    let loads = WindLoads::new(&t, w, RHO_AIR);
    assert!(rel(loads.side_n, q_a * lin(2.5, 3.2)) < 1e-12);
    assert!(rel(loads.drag_n, q_a * lin(0.58, 0.45)) < 1e-12);
    assert!(rel(loads.lift_n, q_a * lin(0.5, 0.7)) < 1e-12);
    assert!(rel(loads.roll_nm, q_a * 1.5 * lin(3.75, 4.8)) < 1e-12);
    assert!(rel(loads.pitch_nm, q_a * 1.5 * lin(0.2, 0.3)) < 1e-12);
    assert!(rel(loads.yaw_nm, q_a * 1.5 * lin(0.4, 0.5)) < 1e-12);
    // The reference sheet's order of magnitude: about 34 kN of side force.
    assert!((loads.side_n - 34e3).abs() < 2e3, "{}", loads.side_n);
    // The same wind from the other side: odd loads change sign, even ones stay.
    let mirror = WindLoads::new(&t, RelativeWind::new(v, [0.0, -25.0, 0.0]), RHO_AIR);
    assert_eq!(mirror.side_n, -loads.side_n);
    assert_eq!(mirror.roll_nm, -loads.roll_nm);
    assert_eq!(mirror.yaw_nm, -loads.yaw_nm);
    assert_eq!(mirror.drag_n, loads.drag_n);
    assert_eq!(mirror.lift_n, loads.lift_n);
    assert_eq!(mirror.pitch_nm, loads.pitch_nm);
    // A head wind along the deck (w_x < 0) adds to the vehicle speed: eq. 7.
    let head = RelativeWind::new(v, [-5.0, 0.0, 0.0]);
    assert!((head.speed_mps - (v + 5.0)).abs() < 1e-12 && head.yaw_rad == 0.0);
}

#[test]
fn static_lateral_load_rolls_the_truck_as_the_hand_solution_with_gravity() {
    // A lateral force of 20 kN at the CG of the parked truck (towards +y, leeward). Hand:
    // `hand_static_roll`; the tyre load difference of an axle is k_t (z_R - z_L) =
    // -2 k_t b1 phi_a and its sum the static axle load W_a, so LTR_a = -2 k_t b1 phi_a / W_a.
    let t = truck();
    let m = TruckModel::new(&t, G).unwrap();
    let force = 20e3;
    let mut load = m.gravity;
    load[dof::BODY_Y] += force;
    let eq = m.static_response(&load);
    let (theta, phi, lateral) = hand_static_roll(&t, force, 0.0, 0.0);
    let b1 = t.geometry.half_track_m;
    let kt = t.rear_axle.tyre.vertical_stiffness_npm;
    assert!(
        rel(eq.displacement[dof::ROLL], theta) < 1e-10,
        "roll {} vs hand {theta}",
        eq.displacement[dof::ROLL]
    );
    let f = eq.tyre_forces_n;
    for a in 0..2 {
        let axle_load = f[2 * a] + f[2 * a + 1];
        let ltr_hand = -2.0 * kt * b1 * phi[a] / axle_load;
        let ltr = vehicle::load_transfer_ratio(&f[..4], Some(a));
        assert!(
            rel(ltr, ltr_hand) < 1e-10,
            "axle {a}: LTR {ltr} vs hand {ltr_hand}"
        );
        assert!(rel(f[4 + 2 * a] + f[5 + 2 * a], lateral[a]) < 1e-10);
    }
    // The gravity moment is destabilising: the whole truck's LTR exceeds the rigid-block value
    // F H / (b1 W) by the moment -(m_c g h2 theta + sum W_a r_a phi_a) of the rolled masses.
    // Order of magnitude: the tyres' roll stiffness 2 x 2 k_t b1^2 = 1.70e6 N m/rad under
    // F H = 36 kN m gives phi = 0.021 rad, the suspensions' 4 k_s b2^2 = 1.02e6 N m/rad under
    // F h2 = 26 kN m adds 0.025 rad to the body: theta = 0.047 rad; the gravity moment
    // m_c g h2 theta + W r_a phi = 2.7 + 0.8 kN m = 9.6 % of F H, a little more once it rolls
    // the truck further.
    let h = t.geometry.cg_height_above_road_m();
    let w = t.total_mass_kg() * G;
    let ltr = vehicle::load_transfer_ratio(&f[..4], None);
    let rigid = force * h / (b1 * w);
    assert!(
        ltr > rigid * 1.08 && ltr < rigid * 1.14,
        "LTR {ltr} vs rigid {rigid}"
    );
    assert!(
        theta < 0.0 && phi.iter().all(|p| *p < 0.0),
        "leans leeward: {theta} {phi:?}"
    );
}

#[test]
fn steady_crosswind_ltr_equals_the_moment_balance() {
    // Hand derivation (rigid flat road, small motions, linear springs). Whole truck, moments
    // about the x axis through the road point below the CG: the wind's roll moment about that
    // point is M_R (overturning towards +y, the leeward side); the lateral tyre forces act on the
    // road line (no arm); the weights of the rolled body and axles add their gravity moment
    // -(m_c g h2 theta + sum_a W_a r_a phi_a) (`hand_static_roll`, on the body loads of the wind:
    // Q_y = F_S, Q_roll = H F_S - M_R, Q_yaw = M_Y about the CG); the vertical tyre forces act at
    // y = +-b1. So b1 (F_left - F_right) = M_R - m_c g h2 theta - sum_a W_a r_a phi_a, and
    // vertical equilibrium gives F_left + F_right = W - F_L (lift); per axle the tyre load
    // difference is -2 k_t b1 phi_a.
    // Per axle (statically determinate sums), with the moment reference at x_r = 0:
    //   lateral: F_y,r + F_y,f = F_S and, about the CG's z axis, l1 F_y,f - l2 F_y,r + M_Y = 0;
    //   vertical: F_z,r + F_z,f = W - F_L and, about the CG's y axis (a vertical force F at x
    //   gives -x F; axle weights W_a at x_a give -x_a W_a; the wind -M_P):
    //   l2 F_z,r - l1 F_z,f + l1 W_f_wheels - l2 W_r_wheels - M_P = 0.
    let t = truck();
    let m = TruckModel::new(&t, G).unwrap();
    let v = 120.0 / 3.6;
    let loads = WindLoads::new(&t, RelativeWind::new(v, [0.0, 25.0, 0.0]), RHO_AIR);
    let wind = loads.generalized_forces(&t);
    let total: [f64; 11] = std::array::from_fn(|i| m.gravity[i] + wind[i]);
    let f = m.static_response(&total).tyre_forces_n;

    let g = t.geometry;
    let b1 = g.half_track_m;
    let h = g.cg_height_above_road_m();
    let w = t.total_mass_kg() * G;
    let (theta, phi, _) = hand_static_roll(
        &t,
        loads.side_n,
        h * loads.side_n - loads.roll_nm,
        loads.yaw_nm,
    );
    let (l1, l2) = (
        t.front_axle.distance_from_cg_m,
        t.rear_axle.distance_from_cg_m,
    );
    let body_w = t.body.mass_kg * G;
    let w_axle = [
        body_w * l1 / (l1 + l2) + 2.0 * t.rear_axle.wheel_body_mass_kg * G,
        body_w * l2 / (l1 + l2) + 2.0 * t.front_axle.wheel_body_mass_kg * G,
    ];
    let gravity_moment = -(body_w * g.cg_height_above_axles_m * theta
        + (0..2)
            .map(|a| w_axle[a] * g.axle_height_m * phi[a])
            .sum::<f64>());
    let ltr_hand = (loads.roll_nm + gravity_moment) / (b1 * (w - loads.lift_n));
    let ltr = vehicle::load_transfer_ratio(&f[..4], None);
    assert!(
        (ltr - ltr_hand).abs() < 1e-10,
        "LTR {ltr} vs hand {ltr_hand}"
    );
    // The gravity moment adds about a tenth to the wind's M_R (the order of the estimate in
    // `static_lateral_load_rolls_the_truck_as_the_hand_solution_with_gravity`).
    let share = gravity_moment / loads.roll_nm;
    assert!(share > 0.05 && share < 0.15, "gravity moment share {share}");
    // The reference sheet's order of magnitude: at a deck wind of 25 m/s and 120 km/h the
    // wind's overturning moment reaches the restoring moment W b1 (about 1).
    let wind_alone = loads.roll_nm / (b1 * (w - loads.lift_n));
    assert!(
        (wind_alone - 1.0).abs() < 0.1,
        "a strong crosswind at 120 km/h: {wind_alone}"
    );

    // Road forces on the tyres resist the wind: F_y,r + F_y,f = -F_S, l1 F_y,f - l2 F_y,r + M_Y = 0.
    let fy_f = -(l2 * loads.side_n + loads.yaw_nm) / (l1 + l2);
    let fy_r = -loads.side_n - fy_f;
    assert!(
        rel(f[4] + f[5], fy_r) < 1e-10 && rel(f[6] + f[7], fy_f) < 1e-10,
        "lateral {f:?} vs {fy_r} {fy_f}"
    );
    let (wr, wf) = (
        2.0 * t.rear_axle.wheel_body_mass_kg * G,
        2.0 * t.front_axle.wheel_body_mass_kg * G,
    );
    // From the two equations: F_z,f = (l2 (W - F_L) + l1 W_f - l2 W_r - M_P) / (l1 + l2).
    let fz_f = (l2 * (w - loads.lift_n) + l1 * wf - l2 * wr - loads.pitch_nm) / (l1 + l2);
    let fz_r = w - loads.lift_n - fz_f;
    assert!(
        rel(f[0] + f[1], fz_r) < 1e-10 && rel(f[2] + f[3], fz_f) < 1e-10,
        "vertical {f:?} vs {fz_r} {fz_f}"
    );
    // Per axle: the tyre load difference -2 k_t b1 phi_a over the axle load.
    let kt = t.rear_axle.tyre.vertical_stiffness_npm;
    for (a, fz) in [fz_r, fz_f].iter().enumerate() {
        let hand = -2.0 * kt * b1 * phi[a] / fz;
        let code = vehicle::load_transfer_ratio(&f[..4], Some(a));
        assert!(rel(code, hand) < 1e-10, "axle {a}: {code} vs {hand}");
    }

    // The same steady state reached dynamically: gravity state, then the wind held constant.
    let system = LinearSystem::new(m.mass.clone(), m.damping.clone(), m.stiffness.clone()).unwrap();
    let mut hht = Hht::new(system, HhtParams::default()).unwrap();
    let eq = m.static_equilibrium();
    let mut s = hht
        .initial_state(eq.displacement.to_vec(), vec![0.0; 11], &total)
        .unwrap();
    hht.run(&mut s, 60_000, |_, f| f.copy_from_slice(&total), |_| {})
        .unwrap();
    let z = [0.0; 8];
    let fd = m.contact.forces(&s.displacement, &s.velocity, &z, &z);
    let ltr_dyn = vehicle::load_transfer_ratio(&fd[..4], None);
    assert!(
        (ltr_dyn - ltr_hand).abs() < 1e-6,
        "after 60 s: {ltr_dyn} vs {ltr_hand}"
    );
}

/// Generalised eigenfrequencies (Hz) of K phi = w^2 M phi, M diagonal.
fn frequencies(m: &[f64], k: &DMatrix<f64>) -> Vec<f64> {
    let n = m.len();
    let a = DMatrix::from_fn(n, n, |r, c| k[(r, c)] / (m[r] * m[c]).sqrt());
    let mut f: Vec<f64> = SymmetricEigen::new(a)
        .eigenvalues
        .iter()
        .map(|l| l.sqrt() / std::f64::consts::TAU)
        .collect();
    f.sort_by(f64::total_cmp);
    f
}

/// sum k b b^T over (k, b).
fn springs(n: usize, terms: &[(f64, Vec<f64>)]) -> DMatrix<f64> {
    let mut k = DMatrix::zeros(n, n);
    for (s, b) in terms {
        for r in 0..n {
            for c in 0..n {
                k[(r, c)] += s * b[r] * b[c];
            }
        }
    }
    k
}

#[test]
fn natural_frequencies_split_into_symmetric_and_antisymmetric_hand_models() {
    // The truck is symmetric about its centre plane, so its modes are either symmetric
    // (vertical: body bounce z_c and pitch theta_y, axle heaves z_r, z_f; 4 DOFs) or
    // antisymmetric (body lateral y_c, roll theta_x, yaw theta_z, axle laterals y_r, y_f, axle
    // rolls phi_r, phi_f with z_left = b1 phi, z_right = -b1 phi; 7 DOFs). Per axle a at x_a
    // (rear -l2, front +l1), per wheel spring, the deflections written from the geometry:
    //   symmetric: suspension z_c - x_a theta_y - z_a (2 per axle), tyre z_a (2 per axle);
    //   antisymmetric: vertical suspension +-b2 (theta_x - phi_a) (2 per axle, energy
    //   2 k b2^2 (theta_x - phi_a)^2), lateral suspension y_c + x_a theta_z + h2 theta_x - y_a,
    //   vertical tyre +-b1 phi_a, lateral tyre y_a + r_a phi_a.
    // Masses: symmetric (m_c, J_y, 2 m_r, 2 m_f); antisymmetric (m_c, J_x, J_z, 2 m_r, 2 m_f,
    // 2 m_r b1^2, 2 m_f b1^2).
    let t = truck();
    let g = t.geometry;
    let (b1, b2, h2, ra) = (
        g.half_track_m,
        g.half_suspension_spacing_m,
        g.cg_height_above_axles_m,
        g.axle_height_m,
    );
    let axles = [
        (-t.rear_axle.distance_from_cg_m, t.rear_axle),
        (t.front_axle.distance_from_cg_m, t.front_axle),
    ];

    let mut sym = Vec::new();
    for (a, (x, ax)) in axles.iter().enumerate() {
        let mut b = vec![1.0, -x, 0.0, 0.0];
        b[2 + a] = -1.0;
        sym.push((2.0 * ax.suspension.vertical_stiffness_npm, b));
        let mut b = vec![0.0; 4];
        b[2 + a] = 1.0;
        sym.push((2.0 * ax.tyre.vertical_stiffness_npm, b));
    }
    let m_sym = [
        t.body.mass_kg,
        t.body.pitch_inertia_kgm2,
        2.0 * axles[0].1.wheel_body_mass_kg,
        2.0 * axles[1].1.wheel_body_mass_kg,
    ];
    // Antisymmetric order: y_c, theta_x, theta_z, y_r, y_f, phi_r, phi_f.
    let mut anti = Vec::new();
    for (a, (x, ax)) in axles.iter().enumerate() {
        let mut b = vec![0.0; 7];
        b[1] = 1.0;
        b[5 + a] = -1.0;
        anti.push((2.0 * ax.suspension.vertical_stiffness_npm * b2 * b2, b));
        let mut b = vec![1.0, h2, *x, 0.0, 0.0, 0.0, 0.0];
        b[3 + a] = -1.0;
        anti.push((2.0 * ax.suspension.lateral_stiffness_npm, b));
        let mut b = vec![0.0; 7];
        b[5 + a] = 1.0;
        anti.push((2.0 * ax.tyre.vertical_stiffness_npm * b1 * b1, b));
        let mut b = vec![0.0; 7];
        b[3 + a] = 1.0;
        b[5 + a] = ra;
        anti.push((2.0 * ax.tyre.lateral_stiffness_npm, b));
    }
    let (mr, mf) = (axles[0].1.wheel_body_mass_kg, axles[1].1.wheel_body_mass_kg);
    let m_anti = [
        t.body.mass_kg,
        t.body.roll_inertia_kgm2,
        t.body.yaw_inertia_kgm2,
        2.0 * mr,
        2.0 * mf,
        2.0 * mr * b1 * b1,
        2.0 * mf * b1 * b1,
    ];

    // The gravity moment of the rolled body (-m_c g h2 on theta_x) and axles (-W_a r_a on
    // phi_a, W_a the static axle load by the lever rule plus the wheel bodies): negative springs.
    let (l1, l2) = (
        t.front_axle.distance_from_cg_m,
        t.rear_axle.distance_from_cg_m,
    );
    let body_w = t.body.mass_kg * G;
    anti.push((-body_w * h2, vec![0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
    for (a, share) in [l1 / (l1 + l2), l2 / (l1 + l2)].iter().enumerate() {
        let w_a = body_w * share + 2.0 * axles[a].1.wheel_body_mass_kg * G;
        let mut b = vec![0.0; 7];
        b[5 + a] = 1.0;
        anti.push((-w_a * ra, b));
    }
    let f_sym = frequencies(&m_sym, &springs(4, &sym));
    let f_anti = frequencies(&m_anti, &springs(7, &anti));
    let mut hand: Vec<f64> = f_sym.iter().chain(&f_anti).copied().collect();
    hand.sort_by(f64::total_cmp);
    let (code, _) = TruckModel::new(&t, G).unwrap().natural_modes();
    for (c, h) in code.iter().zip(&hand) {
        assert!(rel(*c, *h) < 1e-9, "code {code:?}\nhand {hand:?}");
    }
    // Plausible: body modes around 1-3 Hz, axle hop around 5-15 Hz (trucks).
    assert!(code[0] > 0.3 && code[10] < 20.0, "{code:?}");

    // Body bounce and pitch by hand (Rayleigh-Ritz): the axles follow the body statically,
    // z_a = r (z_c - x_a theta_y) with r = k_s / (k_s + k_t) (suspension and tyre in series,
    // k_e = k_s k_t / (k_s + k_t) per wheel). Two trial shapes (bounce, pitch) give
    //   K = sum_a 2 k_e [1, -x_a]^T [1, -x_a],
    //   M = diag(m_c, J_y) + sum_a r^2 M_a [1, -x_a]^T [1, -x_a]   (M_a = both wheel bodies),
    // whose lower eigenvalue is an upper bound of the lowest symmetric mode, and close to it.
    let (ks, kt) = (399e3, 351e3);
    let (ke, r) = (ks * kt / (ks + kt), ks / (ks + kt));
    let mut k2 = [[0.0f64; 2]; 2];
    let mut m2: [[f64; 2]; 2] = [[t.body.mass_kg, 0.0], [0.0, t.body.pitch_inertia_kgm2]];
    for (x, ax) in &axles {
        let b = [1.0, -x];
        for i in 0..2 {
            for j in 0..2 {
                k2[i][j] += 2.0 * ke * b[i] * b[j];
                m2[i][j] += r * r * 2.0 * ax.wheel_body_mass_kg * b[i] * b[j];
            }
        }
    }
    // det(K - lambda M) = 0: a lambda^2 + b lambda + c = 0.
    let qa = m2[0][0] * m2[1][1] - m2[0][1] * m2[1][0];
    let qb =
        -(k2[0][0] * m2[1][1] + k2[1][1] * m2[0][0] - k2[0][1] * m2[1][0] - k2[1][0] * m2[0][1]);
    let qc = k2[0][0] * k2[1][1] - k2[0][1] * k2[1][0];
    let lambda = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    let bounce = lambda.sqrt() / std::f64::consts::TAU;
    assert!(
        f_sym[0] <= bounce * (1.0 + 1e-12),
        "Ritz is an upper bound: {} vs {bounce}",
        f_sym[0]
    );
    assert!(
        rel(f_sym[0], bounce) < 0.03,
        "bounce {} vs hand {bounce}",
        f_sym[0]
    );
    // Body lateral, roll and yaw by hand with the axles held (y_a = phi_a = 0): lateral
    // suspensions [1, h2, x_a] . (y_c, theta_x, theta_z), 2 per axle, and the vertical
    // suspensions' roll stiffness 2 k_s b2^2 per axle on theta_x. Holding 4 of the 7
    // antisymmetric DOFs is a constraint, so (Cauchy interlacing / min-max) the k-th
    // antisymmetric frequency of the truck is at most the k-th of this 3-DOF body.
    let mut held = Vec::new();
    for (x, ax) in &axles {
        held.push((2.0 * ax.suspension.lateral_stiffness_npm, vec![1.0, h2, *x]));
        held.push((
            2.0 * ax.suspension.vertical_stiffness_npm * b2 * b2,
            vec![0.0, 1.0, 0.0],
        ));
    }
    held.push((-body_w * h2, vec![0.0, 1.0, 0.0]));
    let f_held = frequencies(
        &[
            t.body.mass_kg,
            t.body.roll_inertia_kgm2,
            t.body.yaw_inertia_kgm2,
        ],
        &springs(3, &held),
    );
    for k in 0..3 {
        assert!(
            f_anti[k] <= f_held[k] * (1.0 + 1e-12),
            "mode {k}: {} > {}",
            f_anti[k],
            f_held[k]
        );
    }
    // The body's roll-dominated mode is the highest of the three with the axles held
    // (y_c and theta_x coupled through the lever h2): 7.9 Hz; on the real tyres the body roll
    // (J_x = 1349 kg m2) mixes with the axle rolls (2 m b1^2 = 1718, 1936 kg m2), so no single
    // 11-DOF mode is "the" roll mode; the exact decomposition above is the oracle.
    assert!(f_held[2] > 7.0 && f_held[2] < 9.0, "{f_held:?}");
}

#[test]
fn seat_and_contact_maps_follow_the_kinematics() {
    let t = truck();
    let m = TruckModel::new(&t, G).unwrap();
    // Pitch nose-down (theta_y > 0 lowers x > 0): seat at x = l3 drops by l3 theta_y.
    let mut x = [0.0; 11];
    x[dof::PITCH] = 0.01;
    let s = m.seat_motion(&x);
    assert!((s[0] + 2.7 * 0.01).abs() < 1e-15 && s[1] == 0.0);
    // The contact forces' generalised force equals S^T f for a lifted road (x = 0).
    let w = [0.001, 0.002, -0.001, 0.0, 0.0, 0.0, 0.0, 0.0005];
    let zero = [0.0; 8];
    let q = m.contact.generalized_forces(&w, &zero);
    let f = m.contact.forces(&[0.0; 11], &[0.0; 11], &w, &zero);
    let st = Mat::from_fn(11, 1, |j, _| {
        (0..8)
            .map(|i| m.contact.selection[(i, j)] * f[i])
            .sum::<f64>()
    });
    for j in 0..11 {
        assert!((q[j] - st[(j, 0)]).abs() < 1e-9);
    }
    assert_eq!(m.contact.points_m[1], [-5.0, 1.1, -1.8]);
}

#[test]
fn suspensions_do_not_resist_rigid_motions_of_the_whole_truck() {
    // Kinematic consistency of the springs: K_s = K_e - S^T K_t S (suspensions only; K_e the
    // elastic part of K, without the gravity moment) must
    // annihilate every rigid motion of the whole truck (body and axle beams together):
    // heave, lateral translation, pitch, yaw, and roll about the road line below the CG
    // (theta_x = 1: body y_c = -H, axle laterals -r_a, wheel bodies z = +-b1). In the roll about
    // the road line the lateral tyres are not deformed either (bottom point y_a + r_a phi = 0).
    let t = truck();
    let m = TruckModel::new(&t, G).unwrap();
    let ks_t = m.contact.coupling_stiffness();
    let ks = Mat::from_fn(11, 11, |r, c| {
        m.elastic_stiffness[(r, c)]
            - (0..8)
                .map(|i| ks_t[(r, i)] * m.contact.selection[(i, c)])
                .sum::<f64>()
    });
    let g = t.geometry;
    let (xr, xf) = (
        -t.rear_axle.distance_from_cg_m,
        t.front_axle.distance_from_cg_m,
    );
    let mut motions = Vec::new();
    let mut heave = [0.0; 11];
    heave[dof::BODY_Z] = 1.0;
    (5..9).for_each(|i| heave[i] = 1.0);
    motions.push(("heave", heave));
    let mut lateral = [0.0; 11];
    lateral[dof::BODY_Y] = 1.0;
    lateral[9] = 1.0;
    lateral[10] = 1.0;
    motions.push(("lateral", lateral));
    let mut pitch = [0.0; 11];
    pitch[dof::PITCH] = 1.0;
    pitch[5] = -xr;
    pitch[6] = -xr;
    pitch[7] = -xf;
    pitch[8] = -xf;
    motions.push(("pitch", pitch));
    let mut yaw = [0.0; 11];
    yaw[dof::YAW] = 1.0;
    yaw[9] = xr;
    yaw[10] = xf;
    motions.push(("yaw", yaw));
    let mut roll = [0.0; 11];
    roll[dof::ROLL] = 1.0;
    roll[dof::BODY_Y] = -g.cg_height_above_road_m();
    roll[9] = -g.axle_height_m;
    roll[10] = -g.axle_height_m;
    roll[5] = -g.half_track_m;
    roll[6] = g.half_track_m;
    roll[7] = -g.half_track_m;
    roll[8] = g.half_track_m;
    motions.push(("roll about the road", roll));
    let scale = 399e3 * 10.0;
    for (name, r) in &motions {
        for i in 0..11 {
            let f: f64 = (0..11).map(|j| ks[(i, j)] * r[j]).sum();
            assert!(f.abs() < 1e-9 * scale, "{name}: force {f} on dof {i}");
        }
    }
    // The gravity moment K - K_e on the rigid roll about the road is that of a rigid block:
    // -sum_i m_i g h_i, every mass at its height above the road (body H, wheel bodies r_a).
    let kg_roll: f64 = (0..11)
        .map(|i| {
            (0..11)
                .map(|j| roll[i] * (m.stiffness[(i, j)] - m.elastic_stiffness[(i, j)]) * roll[j])
                .sum::<f64>()
        })
        .sum();
    let wheels_w = 2.0 * (t.rear_axle.wheel_body_mass_kg + t.front_axle.wheel_body_mass_kg) * G;
    let block = -(t.body.mass_kg * G * g.cg_height_above_road_m() + wheels_w * g.axle_height_m);
    assert!(rel(kg_roll, block) < 1e-12, "{kg_roll} vs {block}");
    // The roll about the road leaves the lateral tyres undeformed.
    let s_roll: Vec<f64> = (4..8)
        .map(|i| (0..11).map(|j| m.contact.selection[(i, j)] * roll[j]).sum())
        .collect();
    assert!(s_roll.iter().all(|v| v.abs() < 1e-15), "{s_roll:?}");
}

/// The start of a unilateral run: a tyre carries no tension. Below lift-off the equilibrium
/// is the linear one; under a lateral load that lifts one wheel of the rear axle only, the
/// solution meets the contact conditions (the lifted tyre carries nothing and its wheel is
/// above the road, every other vertical tyre pushes) and the whole truck's balance (vertical
/// reactions = the weight, lateral ones = the load); far beyond, there is no equilibrium.
#[test]
fn unilateral_static_start_lifts_the_pulling_wheel_and_keeps_the_balance() {
    let t = truck();
    let m = TruckModel::new(&t, G).unwrap();
    let road = [0.0; vehicle::CONTACT_COUNT];
    let with_force = |force: f64| {
        let mut load = m.gravity;
        load[dof::BODY_Y] += force;
        load
    };
    // Gravity loads point down (-z); the tyres push up.
    let weight: f64 = -m.gravity.iter().sum::<f64>();
    // The linear response is affine in the force: the force at which each axle's LTR is 1.
    let probe = 20e3;
    let linear = m.static_response(&with_force(probe)).tyre_forces_n;
    let at_one: Vec<f64> = (0..2)
        .map(|a| probe / vehicle::load_transfer_ratio(&linear[..4], Some(a)).abs())
        .collect();
    assert!(
        at_one[0] < at_one[1],
        "the rear axle lifts first: {at_one:?}"
    );

    // Below: the same bits as the linear solution.
    let below = with_force(0.9 * at_one[0]);
    let (eq, closed) = m.unilateral_static_response(&below, &road).unwrap();
    assert_eq!(closed, [true; vehicle::CONTACT_COUNT]);
    assert_eq!(eq.displacement, m.static_response(&below).displacement);

    // Between: the rear axle's windward wheel lifts.
    let force = at_one[0] + 0.3 * (at_one[1] - at_one[0]);
    let (eq, closed) = m
        .unilateral_static_response(&with_force(force), &road)
        .unwrap();
    let f = eq.tyre_forces_n;
    let open: Vec<usize> = (0..4).filter(|w| !closed[*w]).collect();
    assert_eq!(open.len(), 1, "one wheel lifted: {closed:?}");
    let w = open[0];
    assert!(w < 2, "a rear wheel: {w}");
    assert!(!closed[w + 4], "its lateral tyre opens with it");
    assert_eq!((f[w], f[w + 4]), (0.0, 0.0));
    let free = m.contact.forces(&eq.displacement, &[0.0; 11], &road, &road);
    assert!(
        free[w] < 0.0,
        "the lifted wheel is above the road: {}",
        free[w]
    );
    for i in (0..4).filter(|i| *i != w) {
        assert!(f[i] > 0.0, "tyre {i} pushes: {}", f[i]);
    }
    let vertical: f64 = f[..4].iter().sum();
    let lateral: f64 = f[4..].iter().sum();
    assert!(rel(vertical, weight) < 1e-9, "{vertical} vs {weight}");
    assert!(rel(-lateral, force) < 1e-9, "{lateral} vs {force}");
    assert!(
        (vehicle::load_transfer_ratio(&f[..4], Some(0)).abs() - 1.0).abs() < 1e-12,
        "the rear axle's LTR is 1 with a wheel off"
    );

    // Far beyond the front axle's lift-off: the truck cannot stand.
    let e = m
        .unilateral_static_response(&with_force(3.0 * at_one[1]), &road)
        .unwrap_err();
    assert!(e.to_string().contains("overturns"), "{e}");
}
