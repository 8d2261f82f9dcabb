//! HHT-alpha against Hilber's analysis of the single-degree-of-freedom oscillator and against
//! analytic responses.
//!
//! For u'' + 2 xi omega u' + omega^2 u = f/m and Omega = omega dt, the scheme maps
//! X_n = (u_n, dt v_n, dt^2 a_n) to X_{n+1} = A(Omega, xi, alpha) X_n. Solving the three scheme
//! equations (equilibrium at n+1+alpha, the two Newmark updates) for X_{n+1} by hand gives the
//! closed form of A written in `amplification_exact` (denominator D). The principal eigenvalues
//! lambda = exp(Omega_bar (-xi_bar +- i)) give the numerical frequency Omega_bar and the
//! algorithmic damping xi_bar. Inserting lambda = exp(z) into det(A - lambda I) = 0 (xi = 0) and
//! matching powers of Omega gives
//!
//! ```text
//! z = i Omega + i (9 a^2 + 6 a - 2)/24 Omega^3 + a (1 + a)^2 / 8 Omega^4
//!     + i (135 a^4 + 140 a^3 - 80 a^2 - 80 a + 8)/640 Omega^5 + a (3 a^4 + 8 a^3 + 6 a^2 - 1)/16 Omega^6 + ...
//! ```
//!
//! so the period elongation is T_bar/T - 1 = (2 - 6 a - 9 a^2)/24 Omega^2 + O(Omega^4) and
//! xi_bar = -a (1 + a)^2 Omega^3 / 8 + O(Omega^5) (a = alpha; Hilber 1977). For alpha = 0
//! (trapezoidal rule) exactly Omega_bar = 2 arctan(Omega / 2), |lambda| = 1. As Omega -> infinity
//! det(A - lambda I) -> (lambda (1 + a) - a) (lambda (1 - a) + 1 + a)^2 up to a factor, so the
//! spectral radius tends to (1 + a) / (1 - a).

use faer::Mat;
use faer::sparse::{SparseColMat, Triplet};
use nalgebra::Matrix3;
use wvbi::dynamics::{DynamicsError, FactorKind, Hht, HhtParams, LinearSystem, State};

const ALPHAS: [f64; 4] = [0.0, -0.05, -0.1, -1.0 / 3.0];

fn sdof(omega: f64, xi: f64, dt: f64, alpha: f64) -> Hht<Mat<f64>> {
    let m = |v: f64| Mat::from_fn(1, 1, |_, _| v);
    let system = LinearSystem::new(m(1.0), m(2.0 * xi * omega), m(omega * omega)).unwrap();
    Hht::new(
        system,
        HhtParams {
            alpha,
            time_step_s: dt,
        },
    )
    .unwrap()
}

/// The closed-form amplification matrix (see the module doc).
fn amplification_exact(w: f64, xi: f64, a: f64) -> Matrix3<f64> {
    let (w2, a2, a3) = (w * w, a * a, a * a * a);
    let d =
        w2 * a3 - w2 * a2 - w2 * a + w2 - 8.0 * w * a2 * xi - 4.0 * w * a * xi + 4.0 * w * xi + 4.0;
    Matrix3::new(
        w2 * a3 - 2.0 * w2 * a2 + w2 * a - 8.0 * w * a2 * xi - 4.0 * w * a * xi
            + 4.0 * w * xi
            + 4.0,
        2.0 * (-5.0 * w * a2 * xi + w * xi + 2.0),
        -2.0 * w * a3 * xi - 2.0 * w * a2 * xi - a2 + 2.0 * a + 1.0,
        w2 * (4.0 * a - 2.0),
        w2 * a3 + 3.0 * w2 * a2 + w2 * a - w2 - 8.0 * w * a2 * xi + 4.0 * w * a * xi + 4.0,
        w2 * a3 + w2 * a2 + 4.0 * a + 2.0,
        -4.0 * w2,
        4.0 * w * (-w * a - w - 2.0 * xi),
        w * (w * a3 - w * a2 - 3.0 * w * a - w - 8.0 * a2 * xi - 12.0 * a * xi - 4.0 * xi),
    ) / d
}

/// The code's one-step map in the scaled variables, column by column from basis states.
fn amplification_of_code(w: f64, xi: f64, alpha: f64) -> Matrix3<f64> {
    let dt = 0.01;
    let omega = w / dt;
    let mut hht = sdof(omega, xi, dt, alpha);
    let scale = [1.0, dt, dt * dt];
    let mut a = Matrix3::zeros();
    for j in 0..3 {
        let mut x = [0.0; 3];
        x[j] = 1.0;
        let mut s = State {
            time_s: 0.0,
            displacement: vec![x[0]],
            velocity: vec![x[1] / dt],
            acceleration: vec![x[2] / (dt * dt)],
        };
        hht.step(&mut s, &[0.0], &[0.0]);
        let out = [s.displacement[0], s.velocity[0], s.acceleration[0]];
        for i in 0..3 {
            a[(i, j)] = out[i] * scale[i];
        }
    }
    a
}

fn spectral_radius(a: &Matrix3<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

#[test]
fn one_step_map_equals_the_closed_form_amplification_matrix() {
    for alpha in ALPHAS {
        for xi in [0.0, 0.05] {
            for w in [0.01, 0.3, 1.0, 3.0, 30.0] {
                let code = amplification_of_code(w, xi, alpha);
                let exact = amplification_exact(w, xi, alpha);
                let err = (code - exact).abs().max();
                assert!(
                    err < 1e-12 * exact.abs().max().max(1.0),
                    "alpha {alpha} xi {xi} Omega {w}: {err:e}\n{code}\n{exact}"
                );
            }
        }
    }
}

/// Fits u_{n+1} = p u_n - q u_{n-1} to a free-vibration history of the code (least squares) and
/// returns (Omega_bar, xi_bar): the measured phase and decay per step.
fn measured_frequency_and_damping(w: f64, alpha: f64) -> (f64, f64) {
    let dt = 1e-3;
    let mut hht = sdof(w / dt, 0.0, dt, alpha);
    let mut s = hht.initial_state(vec![1.0], vec![0.0], &[0.0]).unwrap();
    let mut u = Vec::new();
    let steps = (40.0 * std::f64::consts::TAU / w) as usize;
    hht.run(
        &mut s,
        steps.min(200_000),
        |_, f| f[0] = 0.0,
        |s| u.push(s.displacement[0]),
    )
    .unwrap();
    // Skip the first steps (the spurious root decays like (alpha / (1 + alpha))^n).
    let (mut s11, mut s12, mut s22, mut b1, mut b2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for k in 20..u.len() - 1 {
        let (x1, x2, y) = (u[k], -u[k - 1], u[k + 1]);
        s11 += x1 * x1;
        s12 += x1 * x2;
        s22 += x2 * x2;
        b1 += x1 * y;
        b2 += x2 * y;
    }
    let det = s11 * s22 - s12 * s12;
    let p = (b1 * s22 - b2 * s12) / det;
    let q = (s11 * b2 - s12 * b1) / det;
    let rho = q.sqrt();
    let w_bar = (p / (2.0 * rho)).acos();
    (w_bar, -rho.ln() / w_bar)
}

#[test]
fn period_elongation_and_algorithmic_damping_follow_hilber() {
    for alpha in [-0.05f64, -0.1, -0.3] {
        for w in [0.05f64, 0.1, 0.2] {
            let a = alpha;
            let (w5, w6) = (w.powi(5), w.powi(6));
            let w_bar_exact = w
                + (9.0 * a * a + 6.0 * a - 2.0) / 24.0 * w.powi(3)
                + (135.0 * a.powi(4) + 140.0 * a.powi(3) - 80.0 * a * a - 80.0 * a + 8.0) / 640.0
                    * w5;
            let decay_exact = -(a * (1.0 + a).powi(2) / 8.0 * w.powi(4)
                + a * (3.0 * a.powi(4) + 8.0 * a.powi(3) + 6.0 * a * a - 1.0) / 16.0 * w6);
            let xi_bar_exact = decay_exact / w_bar_exact;
            // Leading terms alone, as Hilber prints them.
            let elongation_leading = (2.0 - 6.0 * a - 9.0 * a * a) / 24.0 * w * w;
            let xi_leading = -a * (1.0 + a).powi(2) * w.powi(3) / 8.0;

            let (w_bar, xi_bar) = measured_frequency_and_damping(w, alpha);
            let elongation = w / w_bar - 1.0;
            // The series is truncated at O(Omega^7) in z: relative error below Omega^4.
            assert!(
                (w_bar - w_bar_exact).abs() < 2.0 * w.powi(7),
                "alpha {a} Omega {w}: {w_bar} vs {w_bar_exact}"
            );
            assert!(
                (xi_bar - xi_bar_exact).abs() < 1e-3 * xi_bar_exact.abs() + 5.0 * w.powi(6),
                "alpha {a} Omega {w}: xi {xi_bar:e} vs {xi_bar_exact:e}"
            );
            // And against the leading terms within their O(Omega^2) relative truncation.
            assert!(
                (elongation / elongation_leading - 1.0).abs() < 2.0 * w * w,
                "alpha {a} Omega {w}: {elongation} vs {elongation_leading}"
            );
            assert!(
                (xi_bar / xi_leading - 1.0).abs() < 2.0 * w * w,
                "alpha {a} Omega {w}: {xi_bar} vs {xi_leading}"
            );
        }
    }
}

#[test]
fn trapezoidal_rule_has_the_exact_frequency_two_arctan_and_no_decay() {
    for w in [0.05, 0.3, 1.0, 2.0] {
        let (w_bar, xi_bar) = measured_frequency_and_damping(w, 0.0);
        assert!(
            (w_bar - 2.0 * (w / 2.0).atan()).abs() < 1e-9,
            "Omega {w}: {w_bar}"
        );
        assert!(xi_bar.abs() < 1e-9, "Omega {w}: {xi_bar}");
    }
}

#[test]
fn unconditionally_stable_with_the_asymptotic_spectral_radius() {
    for alpha in ALPHAS {
        let mut w = 1e-3;
        while w < 1e4 {
            for xi in [0.0, 0.1] {
                let rho = spectral_radius(&amplification_of_code(w, xi, alpha));
                assert!(
                    rho <= 1.0 + 1e-12,
                    "alpha {alpha} Omega {w} xi {xi}: rho {rho}"
                );
            }
            w *= 1.3;
        }
        let rho_inf = spectral_radius(&amplification_exact(1e7, 0.0, alpha));
        let limit = (1.0 + alpha) / (1.0 - alpha);
        // At alpha = -1/3 the spurious root alpha / (1 + alpha) = -1/2 joins the double root:
        // a triple (defective) root, perturbed like Omega^(-2/3) and, in floating point, like
        // eps^(1/3) ~ 6e-6; elsewhere the approach is like Omega^-2.
        let tol = if alpha == -1.0 / 3.0 { 1e-4 } else { 1e-8 };
        assert!(
            (rho_inf - limit).abs() < tol,
            "alpha {alpha}: {rho_inf} vs {limit}"
        );
        let rho_code = spectral_radius(&amplification_of_code(1e5, 0.0, alpha));
        assert!(
            (rho_code - limit).abs() < 1e-3,
            "alpha {alpha}: {rho_code} vs {limit}"
        );
    }
}

/// Damped free vibration: u = exp(-xi w t) (cos wd t + xi w / wd sin wd t).
fn damped_free_error(dt: f64, alpha: f64) -> f64 {
    let (omega, xi) = (std::f64::consts::TAU, 0.05f64);
    let wd = omega * (1.0 - xi * xi).sqrt();
    let mut hht = sdof(omega, xi, dt, alpha);
    let mut s = hht.initial_state(vec![1.0], vec![0.0], &[0.0]).unwrap();
    let steps = (2.0 / dt).round() as usize;
    hht.run(&mut s, steps, |_, f| f[0] = 0.0, |_| {}).unwrap();
    let t = steps as f64 * dt;
    let exact = (-xi * omega * t).exp() * ((wd * t).cos() + xi * omega / wd * (wd * t).sin());
    (s.displacement[0] - exact).abs()
}

#[test]
fn second_order_convergence() {
    // In the asymptotic range (Omega <= 0.013): at coarser steps the O(dt^3) term still shows
    // (rate 1.87 at alpha = -1/3 between dt = 0.01 and 0.005).
    for alpha in ALPHAS {
        let e: Vec<f64> = [0.002, 0.001, 0.0005]
            .iter()
            .map(|dt| damped_free_error(*dt, alpha))
            .collect();
        for k in 0..2 {
            let rate = (e[k] / e[k + 1]).log2();
            assert!(
                (rate - 2.0).abs() < 0.03,
                "alpha {alpha}: errors {e:?}, rate {rate}"
            );
        }
    }
}

#[test]
fn forced_damped_oscillator_matches_the_analytic_response() {
    // u'' + 2 xi w u' + w^2 u = F0 sin(wf t), u(0) = u'(0) = 0.
    let (omega, xi, f0, wf) = (
        std::f64::consts::TAU,
        0.02f64,
        3.0,
        1.3 * std::f64::consts::TAU,
    );
    let wd = omega * (1.0 - xi * xi).sqrt();
    // Particular solution A sin + B cos: (w^2 - wf^2) A - 2 xi w wf B = F0, 2 xi w wf A + (w^2 - wf^2) B = 0.
    let (p, q) = (omega * omega - wf * wf, 2.0 * xi * omega * wf);
    let amp_a = f0 * p / (p * p + q * q);
    let amp_b = -f0 * q / (p * p + q * q);
    // Homogeneous part from u(0) = 0 and u'(0) = 0.
    let c1 = -amp_b;
    let c2 = (xi * omega * c1 - amp_a * wf) / wd;
    let exact = |t: f64| {
        amp_a * (wf * t).sin()
            + amp_b * (wf * t).cos()
            + (-xi * omega * t).exp() * (c1 * (wd * t).cos() + c2 * (wd * t).sin())
    };
    let dt = 1e-3;
    let mut hht = sdof(omega, xi, dt, -0.05);
    let mut s = hht.initial_state(vec![0.0], vec![0.0], &[0.0]).unwrap();
    let (mut max_err, mut peak) = (0.0f64, 0.0f64);
    hht.run(
        &mut s,
        5000,
        |t, f| f[0] = f0 * (wf * t).sin(),
        |s| {
            max_err = max_err.max((s.displacement[0] - exact(s.time_s)).abs());
            peak = peak.max(exact(s.time_s).abs());
        },
    )
    .unwrap();
    // Phase error ~ (Omega^2/12) per radian over ~8 cycles: ~3e-4 of the peak.
    assert!(
        max_err < 1e-3 * peak,
        "max error {max_err:e}, peak {peak:e}"
    );
}

#[test]
fn initial_acceleration_satisfies_the_equation_of_motion() {
    let hht = sdof(10.0, 0.1, 1e-3, -0.05);
    let s = hht.initial_state(vec![0.2], vec![-1.0], &[5.0]).unwrap();
    // a0 = f0 - c v0 - k u0 = 5 - 2 * 0.1 * 10 * (-1) - 100 * 0.2 = -13.
    assert!((s.acceleration[0] + 13.0).abs() < 1e-12);
}

/// A 3-DOF chain (wall - m1 - m2 - m3) with Rayleigh damping, as dense and sparse matrices.
fn chain() -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let (k1, k2, k3) = (400.0, 250.0, 900.0);
    let k = Mat::from_fn(3, 3, |i, j| {
        [[k1 + k2, -k2, 0.0], [-k2, k2 + k3, -k3], [0.0, -k3, k3]][i][j]
    });
    let m = Mat::from_fn(3, 3, |i, j| if i == j { [1.0, 2.0, 1.5][i] } else { 0.0 });
    let c = Mat::from_fn(3, 3, |i, j| 0.3 * m[(i, j)] + 0.002 * k[(i, j)]);
    (m, c, k)
}

fn to_sparse(a: &Mat<f64>) -> SparseColMat<usize, f64> {
    let mut t = Vec::new();
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if a[(i, j)] != 0.0 {
                t.push(Triplet::new(i, j, a[(i, j)]));
            }
        }
    }
    SparseColMat::try_new_from_triplets(a.nrows(), a.ncols(), &t).unwrap()
}

/// The same system as a dense and as a sparse integrator.
fn dense_and_sparse(
    m: &Mat<f64>,
    c: &Mat<f64>,
    k: &Mat<f64>,
    params: HhtParams,
) -> (Hht<Mat<f64>>, Hht<SparseColMat<usize, f64>>) {
    let dense = LinearSystem::new(m.clone(), c.clone(), k.clone()).unwrap();
    let sparse = LinearSystem::new(to_sparse(m), to_sparse(c), to_sparse(k)).unwrap();
    (
        Hht::new(dense, params).unwrap(),
        Hht::new(sparse, params).unwrap(),
    )
}

fn energy(m: &Mat<f64>, k: &Mat<f64>, s: &State) -> f64 {
    let q = |a: &Mat<f64>, x: &[f64]| -> f64 {
        (0..3)
            .map(|i| (0..3).map(|j| x[i] * a[(i, j)] * x[j]).sum::<f64>())
            .sum()
    };
    0.5 * q(m, &s.velocity) + 0.5 * q(k, &s.displacement)
}

#[test]
fn damped_free_system_loses_energy_every_step_and_sparse_equals_dense() {
    let (m, c, k) = chain();
    let params = HhtParams {
        alpha: -0.05,
        time_step_s: 2e-3,
    };
    let (mut dense, mut sparse) = dense_and_sparse(&m, &c, &k, params);
    assert_eq!(dense.factor_kind(), FactorKind::Cholesky);
    assert_eq!(sparse.factor_kind(), FactorKind::Cholesky);
    let u0 = vec![0.01, -0.02, 0.03];
    let mut sd = dense
        .initial_state(u0.clone(), vec![0.0; 3], &[0.0; 3])
        .unwrap();
    let mut ss = sparse.initial_state(u0, vec![0.0; 3], &[0.0; 3]).unwrap();
    let zero = [0.0; 3];
    let mut e_prev = energy(&m, &k, &sd);
    let e0 = e_prev;
    for _ in 0..5000 {
        dense.step(&mut sd, &zero, &zero);
        sparse.step(&mut ss, &zero, &zero);
        let e = energy(&m, &k, &sd);
        assert!(
            e <= e_prev * (1.0 + 1e-12),
            "energy rose from {e_prev:e} to {e:e} at t = {}",
            sd.time_s
        );
        e_prev = e;
        for i in 0..3 {
            assert!((sd.displacement[i] - ss.displacement[i]).abs() < 1e-12 * 0.03);
        }
    }
    // After 10 s at >= 1.5 % damping on every mode, almost nothing is left.
    assert!(e_prev < 1e-3 * e0, "{e_prev:e} of {e0:e}");
}

#[test]
fn bad_parameters_and_sizes_are_errors() {
    let m = |v: f64| Mat::from_fn(1, 1, |_, _| v);
    let system = || LinearSystem::new(m(1.0), m(0.0), m(1.0)).unwrap();
    for alpha in [0.1, -0.4, f64::NAN] {
        let err = Hht::new(
            system(),
            HhtParams {
                alpha,
                ..Default::default()
            },
        )
        .err()
        .unwrap();
        assert!(
            matches!(err, DynamicsError::Parameter { name: "alpha", .. }),
            "{err}"
        );
        assert!(err.to_string().contains("[-1/3, 0]"), "{err}");
    }
    for dt in [0.0, -1e-3, f64::INFINITY] {
        let err = Hht::new(
            system(),
            HhtParams {
                time_step_s: dt,
                ..Default::default()
            },
        )
        .err()
        .unwrap();
        assert!(
            matches!(
                err,
                DynamicsError::Parameter {
                    name: "time_step_s",
                    ..
                }
            ),
            "{err}"
        );
    }
    let two = Mat::<f64>::identity(2, 2);
    let err = LinearSystem::new(m(1.0), two, m(1.0)).err().unwrap();
    assert!(
        err.to_string()
            .contains("damping matrix is 2 x 2, expected 1 x 1"),
        "{err}"
    );
    let hht = Hht::new(system(), HhtParams::default()).unwrap();
    assert!(
        hht.initial_state(vec![0.0, 1.0], vec![0.0], &[0.0])
            .is_err()
    );
}

#[test]
fn non_symmetric_systems_use_lu_and_satisfy_the_scheme_equations() {
    // A 3-DOF chain with a gyroscopic (skew) damping term and a non-symmetric "aeroelastic"
    // stiffness term, as the modal form with projected C_ae, K_ae will have. Oracle: after one
    // step the three scheme equations hold (equilibrium at n+1+alpha and the Newmark updates).
    let (m, mut c, mut k) = chain();
    c[(0, 1)] += 3.0;
    c[(1, 0)] -= 3.0;
    k[(2, 1)] += 40.0;
    let alpha = -0.1;
    let dt = 5e-3;
    let params = HhtParams {
        alpha,
        time_step_s: dt,
    };
    let (mut dense, mut sparse) = dense_and_sparse(&m, &c, &k, params);
    assert!(!dense.is_symmetric() && !sparse.is_symmetric());
    assert_eq!(dense.factor_kind(), FactorKind::Lu);
    assert_eq!(sparse.factor_kind(), FactorKind::Lu);
    let (f0, f1) = ([1.0, -2.0, 0.5], [1.5, -1.0, 0.0]);
    let s0 = dense
        .initial_state(vec![0.01, 0.0, -0.02], vec![0.1, 0.2, -0.1], &f0)
        .unwrap();
    let (mut sd, mut ss) = (s0.clone(), s0.clone());
    dense.step(&mut sd, &f0, &f1);
    sparse.step(&mut ss, &f0, &f1);
    let (gamma, beta) = (0.5 - alpha, (1.0 - alpha) * (1.0 - alpha) / 4.0);
    let mv = |a: &Mat<f64>, x: &[f64], i: usize| -> f64 { (0..3).map(|j| a[(i, j)] * x[j]).sum() };
    for s in [&sd, &ss] {
        for i in 0..3 {
            let eq = mv(&m, &s.acceleration, i)
                + (1.0 + alpha) * (mv(&c, &s.velocity, i) + mv(&k, &s.displacement, i))
                - alpha * (mv(&c, &s0.velocity, i) + mv(&k, &s0.displacement, i))
                - ((1.0 + alpha) * f1[i] - alpha * f0[i]);
            assert!(eq.abs() < 1e-10, "equilibrium residual {eq:e} at {i}");
            let u = s0.displacement[i]
                + dt * s0.velocity[i]
                + dt * dt * ((0.5 - beta) * s0.acceleration[i] + beta * s.acceleration[i]);
            let v = s0.velocity[i]
                + dt * ((1.0 - gamma) * s0.acceleration[i] + gamma * s.acceleration[i]);
            assert!((s.displacement[i] - u).abs() < 1e-15 && (s.velocity[i] - v).abs() < 1e-14);
        }
    }
}

#[test]
fn a_coupled_solver_can_add_springs_by_a_woodbury_update_without_refactoring() {
    // The direct coupled solver adds a few contact springs to a factorised system. With the
    // added stiffness U diag(k) U^T and damping U diag(c) U^T (U: n x p), the effective matrix
    // becomes A + U D U^T, D = damping_factor diag(c) + stiffness_factor diag(k), and
    // (A + U D U^T)^-1 r = y - Z (D^-1 + U^T Z)^-1 U^T y with y = A^-1 r, Z = A^-1 U (Woodbury).
    // The extra forces on the rhs are -U diag(c) U^T v_pred - U diag(k) U^T u_pred. Oracle: the
    // same steps by an integrator built on the full matrices.
    let (m, c, k) = chain();
    let params = HhtParams {
        alpha: -0.05,
        time_step_s: 2e-3,
    };
    let base = Hht::new(
        LinearSystem::new(to_sparse(&m), to_sparse(&c), to_sparse(&k)).unwrap(),
        params,
    )
    .unwrap();
    // Two springs: DOF 0 to ground (k 300, c 2) and between DOFs 1 and 2 (k 150, c 1).
    let u_cols = [[1.0, 0.0, 0.0], [0.0, 1.0, -1.0]];
    let (kx, cx) = ([300.0, 150.0], [2.0, 1.0]);
    let add = |a: &Mat<f64>, d: [f64; 2]| {
        Mat::from_fn(3, 3, |i, j| {
            a[(i, j)]
                + (0..2)
                    .map(|p| u_cols[p][i] * d[p] * u_cols[p][j])
                    .sum::<f64>()
        })
    };
    let mut full = Hht::new(
        LinearSystem::new(m.clone(), add(&c, cx), add(&k, kx)).unwrap(),
        params,
    )
    .unwrap();

    let co = *base.coefficients();
    let d: Vec<f64> = (0..2)
        .map(|p| co.damping_factor * cx[p] + co.stiffness_factor * kx[p])
        .collect();
    // Z = A^-1 U once (a multi-column solve with the existing factor), S = D^-1 + U^T Z (2 x 2).
    let mut z = Mat::from_fn(3, 2, |i, p| u_cols[p][i]);
    base.factor().solve_columns_in_place(&mut z);
    let ut = |p: usize, x: &[f64]| -> f64 { (0..3).map(|i| u_cols[p][i] * x[i]).sum() };
    let sm = Mat::from_fn(2, 2, |p, q| if p == q { 1.0 / d[p] } else { 0.0 } + (0..3).map(|i| u_cols[p][i] * z[(i, q)]).sum::<f64>());
    let det = sm[(0, 0)] * sm[(1, 1)] - sm[(0, 1)] * sm[(1, 0)];

    let u0 = vec![0.01, -0.02, 0.03];
    let mut sf = full
        .initial_state(u0.clone(), vec![0.0; 3], &[0.0; 3])
        .unwrap();
    let mut sb = sf.clone();
    let mut work = wvbi::dynamics::Workspace::new(3);
    let mut rhs = vec![0.0; 3];
    let force = |t: f64| [5.0 * (3.0 * t).sin(), 0.0, -2.0];
    for n in 0..500 {
        let (f0, f1) = (force(n as f64 * 2e-3), force((n + 1) as f64 * 2e-3));
        full.step(&mut sf, &f0, &f1);
        base.effective_rhs(&sb, &f0, &f1, &mut work, &mut rhs);
        for p in 0..2 {
            let extra = cx[p] * ut(p, work.velocity_predictor())
                + kx[p] * ut(p, work.displacement_predictor());
            for i in 0..3 {
                rhs[i] -= u_cols[p][i] * extra;
            }
        }
        base.solve_effective(&mut rhs, &mut work);
        let g = [ut(0, &rhs), ut(1, &rhs)];
        let h = [
            (sm[(1, 1)] * g[0] - sm[(0, 1)] * g[1]) / det,
            (sm[(0, 0)] * g[1] - sm[(1, 0)] * g[0]) / det,
        ];
        for i in 0..3 {
            rhs[i] -= z[(i, 0)] * h[0] + z[(i, 1)] * h[1];
        }
        base.advance(&mut sb, &rhs);
        for i in 0..3 {
            assert!(
                (sb.displacement[i] - sf.displacement[i]).abs() < 1e-13,
                "step {n}"
            );
            assert!(
                (sb.acceleration[i] - sf.acceleration[i]).abs() < 1e-9,
                "step {n}"
            );
        }
    }
}
