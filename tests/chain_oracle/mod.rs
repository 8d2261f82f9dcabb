//! The oracle of the OMA tests: a chain of n equal masses m
//! joined by equal springs k, fixed at one end and free at the other, with Rayleigh damping.
//!
//! Oracle. K = k tridiag(-1, 2, -1) with K_nn = k, M = m I. Its modes are closed-form:
//! omega_j = 2 sqrt(k/m) sin((2j - 1) pi / (2 (2n + 1))), phi_j(i) = sin(i (2j - 1) pi / (2n + 1)),
//! i, j = 1 .. n (checked below against K phi = omega^2 M phi). Rayleigh damping C = a M + b K
//! leaves the modes real and gives zeta_j = a / (2 omega_j) + b omega_j / 2 exactly; a, b put
//! zeta = 2 % on modes 1 and n.
//!
//! Simulation (exact, no integrator error). C is classical, so each modal coordinate q_j
//! (phi_j mass-normalised) obeys q'' + 2 zeta omega q' + omega^2 q = phi_j^T f. A white-noise
//! force on every mass, held over each sample period h (zero-order hold), makes the sampled
//! state obey x_{k+1} = e^(A_c h) x_k + A_c^-1 (e^(A_c h) - I) B_c u_k exactly; e^(A_c h) is
//! written in closed form and checked against its Taylor series. The accelerations at the
//! masses are x''(t_k) = sum_j phi_j q''_j(t_k), plus sensor noise of 2 % of each channel's rms.
//! Random numbers: the crate's `rng` streams, Gaussian by Box-Muller.

#![allow(dead_code)] // each test binary uses its part

use rand_chacha::ChaCha20Rng;
use rand_chacha::rand_core::Rng;

/// Masses in the chain.
pub const MASSES: usize = 5;
/// Each mass, kg.
pub const MASS_KG: f64 = 1000.0;
/// The sample rate of the simulated accelerometers, Hz.
pub const SAMPLE_RATE_HZ: f64 = 20.0;

/// The chain's exact modes: (omega rad/s, mass-normalised shape).
fn chain_modes(stiffness_npm: f64) -> Vec<(f64, Vec<f64>)> {
    let n = MASSES as f64;
    (1..=MASSES)
        .map(|j| {
            let a = (2 * j - 1) as f64 * std::f64::consts::PI / (2.0 * n + 1.0);
            let omega = 2.0 * (stiffness_npm / MASS_KG).sqrt() * (a / 2.0).sin();
            let shape: Vec<f64> = (1..=MASSES).map(|i| (i as f64 * a).sin()).collect();
            let norm = (MASS_KG * shape.iter().map(|v| v * v).sum::<f64>()).sqrt();
            (omega, shape.iter().map(|v| v / norm).collect())
        })
        .collect()
}

/// K phi for the chain.
fn stiffness_times(k: f64, phi: &[f64]) -> Vec<f64> {
    (0..MASSES)
        .map(|i| {
            let left = if i == 0 { 0.0 } else { phi[i - 1] };
            let own = if i + 1 == MASSES { 1.0 } else { 2.0 };
            let right = if i + 1 == MASSES { 0.0 } else { phi[i + 1] };
            k * (own * phi[i] - left - right)
        })
        .collect()
}

/// Rayleigh coefficients (a, b) giving `zeta` at omega_1 and omega_2.
fn rayleigh(omega_1: f64, omega_2: f64, zeta: f64) -> (f64, f64) {
    let b = 2.0 * zeta / (omega_1 + omega_2);
    (b * omega_1 * omega_2, b)
}

/// e^(A_c h) of q'' + 2 zeta omega q' + omega^2 q, state (q, q'), underdamped, closed form.
fn transition(omega: f64, zeta: f64, h: f64) -> [[f64; 2]; 2] {
    let sigma = zeta * omega;
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    let (s, c) = (wd * h).sin_cos();
    let e = (-sigma * h).exp();
    [
        [e * (c + sigma / wd * s), e * s / wd],
        [-e * omega * omega / wd * s, e * (c - sigma / wd * s)],
    ]
}

/// The same by its Taylor series (the check of the closed form).
fn transition_series(omega: f64, zeta: f64, h: f64) -> [[f64; 2]; 2] {
    let a = [[0.0, h], [-omega * omega * h, -2.0 * zeta * omega * h]];
    let mut term = [[1.0, 0.0], [0.0, 1.0]];
    let mut sum = term;
    for n in 1..60 {
        let mut next = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                next[i][j] = (term[i][0] * a[0][j] + term[i][1] * a[1][j]) / n as f64;
            }
        }
        term = next;
        for i in 0..2 {
            for j in 0..2 {
                sum[i][j] += term[i][j];
            }
        }
    }
    sum
}

/// A standard normal draw (Box-Muller on two 53-bit uniforms in (0, 1)).
fn gaussian(rng: &mut ChaCha20Rng) -> f64 {
    let uniform = |r: &mut ChaCha20Rng| ((r.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let (u1, u2) = (uniform(rng), uniform(rng));
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

pub struct Chain {
    /// Natural frequencies, rad/s.
    pub omegas: Vec<f64>,
    /// Damping ratios.
    pub zetas: Vec<f64>,
    /// Mass-normalised shapes at the masses.
    pub shapes: Vec<Vec<f64>>,
}

/// The chain with f_1 = 1 Hz, zeta 2 % on modes 1 and n.
pub fn chain() -> Chain {
    // f_1 = 1 Hz.
    let n = MASSES as f64;
    let s1 = (std::f64::consts::PI / (2.0 * (2.0 * n + 1.0))).sin();
    let stiffness = MASS_KG * (std::f64::consts::TAU / (2.0 * s1)).powi(2);
    let modes = chain_modes(stiffness);
    for (omega, phi) in &modes {
        let kphi = stiffness_times(stiffness, phi);
        for (kp, p) in kphi.iter().zip(phi) {
            assert!((kp - omega * omega * MASS_KG * p).abs() < 1e-9 * stiffness * 1e-3);
        }
    }
    let (a, b) = rayleigh(modes[0].0, modes[MASSES - 1].0, 0.02);
    Chain {
        zetas: modes
            .iter()
            .map(|(w, _)| a / (2.0 * w) + b * w / 2.0)
            .collect(),
        omegas: modes.iter().map(|(w, _)| *w).collect(),
        shapes: modes.into_iter().map(|(_, s)| s).collect(),
    }
}

/// The accelerations at the masses (m/s2), `duration_s` at 20 Hz, white force of 1 kN rms on
/// every mass (held over each sample period), sensor noise `noise` x each channel's rms.
pub fn simulate(c: &Chain, duration_s: f64, noise: f64, seed: u64) -> Vec<Vec<f64>> {
    simulate_at(c, SAMPLE_RATE_HZ, duration_s, noise, seed)
}

/// As [`simulate`], at another sample rate.
pub fn simulate_at(
    c: &Chain,
    rate_hz: f64,
    duration_s: f64,
    noise: f64,
    seed: u64,
) -> Vec<Vec<f64>> {
    let h = 1.0 / rate_hz;
    let steps = (duration_s * rate_hz) as usize;
    let mut rng = wvbi::rng::stream(seed, "oma_chain force");
    let systems: Vec<([[f64; 2]; 2], [f64; 2])> = (0..MASSES)
        .map(|j| {
            let (w, z) = (c.omegas[j], c.zetas[j]);
            let ad = transition(w, z, h);
            let series = transition_series(w, z, h);
            for r in 0..2 {
                for col in 0..2 {
                    assert!((ad[r][col] - series[r][col]).abs() < 1e-12 * (1.0 + w * w));
                }
            }
            discrete(w, z, h)
        })
        .collect();
    let mut state = [[0.0f64; 2]; MASSES];
    let mut out: Vec<Vec<f64>> = (0..MASSES).map(|_| Vec::with_capacity(steps)).collect();
    for _ in 0..steps {
        let force: Vec<f64> = (0..MASSES).map(|_| 1000.0 * gaussian(&mut rng)).collect();
        let mut accel = [0.0; MASSES];
        for j in 0..MASSES {
            let (w, z) = (c.omegas[j], c.zetas[j]);
            let u: f64 = c.shapes[j].iter().zip(&force).map(|(p, f)| p * f).sum();
            let qdd = step(&mut state[j], systems[j], u, w, z);
            for (a, p) in accel.iter_mut().zip(&c.shapes[j]) {
                *a += p * qdd;
            }
        }
        for (o, a) in out.iter_mut().zip(accel) {
            o.push(a);
        }
    }
    add_sensor_noise(
        &mut out,
        noise,
        &mut wvbi::rng::stream(seed, "oma_chain sensor noise"),
    );
    out
}

/// A mode of a system given by its modes alone (no physical matrices): natural frequency,
/// damping ratio, shape at the channels, and the rms of the white modal force driving it.
pub struct Mode {
    pub omega: f64,
    pub zeta: f64,
    pub shape: Vec<f64>,
    pub force_rms: f64,
}

/// The accelerations at the channels of a system of uncoupled modes, each driven by its own
/// white force (independent streams, held over each sample period), simulated exactly as
/// [`simulate_at`] simulates the chain's: x'' = sum_j phi_j q''_j, plus sensor noise of `noise`
/// times each channel's rms. With independent modal forces the output spectral matrix is
/// sum_j |H_j(f)|^2 S_j phi_j phi_j^T exactly: the model FDD assumes.
pub fn simulate_modes(
    modes: &[Mode],
    rate_hz: f64,
    duration_s: f64,
    noise: f64,
    seed: u64,
) -> Vec<Vec<f64>> {
    let h = 1.0 / rate_hz;
    let steps = (duration_s * rate_hz) as usize;
    let channels = modes[0].shape.len();
    let mut rng = wvbi::rng::stream(seed, "oma modal force");
    let systems: Vec<([[f64; 2]; 2], [f64; 2])> =
        modes.iter().map(|m| discrete(m.omega, m.zeta, h)).collect();
    let mut state = vec![[0.0f64; 2]; modes.len()];
    let mut out: Vec<Vec<f64>> = (0..channels).map(|_| Vec::with_capacity(steps)).collect();
    for _ in 0..steps {
        let mut accel = vec![0.0; channels];
        for (j, m) in modes.iter().enumerate() {
            let u = m.force_rms * gaussian(&mut rng);
            let qdd = step(&mut state[j], systems[j], u, m.omega, m.zeta);
            for (a, p) in accel.iter_mut().zip(&m.shape) {
                *a += p * qdd;
            }
        }
        for (o, a) in out.iter_mut().zip(accel) {
            o.push(a);
        }
    }
    add_sensor_noise(
        &mut out,
        noise,
        &mut wvbi::rng::stream(seed, "oma modal sensor noise"),
    );
    out
}

/// The zero-order-hold discrete system of a mode (omega, zeta) over a step h: the exact
/// transition of (q, q') and the input column of a force held over the step.
fn discrete(omega: f64, zeta: f64, h: f64) -> ([[f64; 2]; 2], [f64; 2]) {
    let ad = transition(omega, zeta, h);
    let bd = [
        -2.0 * zeta / omega * ad[0][1] - (ad[1][1] - 1.0) / (omega * omega),
        ad[0][1],
    ];
    (ad, bd)
}

/// One step of a mode under the held force u: its acceleration at the step's start, and the
/// state advanced exactly.
fn step(
    state: &mut [f64; 2],
    (ad, bd): ([[f64; 2]; 2], [f64; 2]),
    u: f64,
    omega: f64,
    zeta: f64,
) -> f64 {
    let [q, v] = *state;
    *state = [
        ad[0][0] * q + ad[0][1] * v + bd[0] * u,
        ad[1][0] * q + ad[1][1] * v + bd[1] * u,
    ];
    u - 2.0 * zeta * omega * v - omega * omega * q
}

/// White sensor noise of `noise` times each channel's rms.
fn add_sensor_noise(out: &mut [Vec<f64>], noise: f64, rng: &mut ChaCha20Rng) {
    for channel in out {
        let rms = (channel.iter().map(|v| v * v).sum::<f64>() / channel.len() as f64).sqrt();
        for v in channel.iter_mut() {
            *v += noise * rms * gaussian(rng);
        }
    }
}
