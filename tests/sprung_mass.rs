//! A sprung mass crossing a simply supported beam, the classic vehicle-bridge interaction
//! benchmark (Biggs 1964; Yang & Yau 1997; Yang & Wu 2001): the coupled simulator
//! (`simulate::coupled` with a one-DOF vehicle and one vertical contact, the bridge an FE beam
//! built from a bridge file) against an independent converged reference computed here.
//!
//! Benchmark: L = 25 m, E = 2.87 GPa, I = 2.90 m^4 (EI = 8.323e9 N m^2), m = 2303 kg/m,
//! m_v = 5750 kg, k_v = 1595 kN/m, c_v = 0, v = 100 km/h, no damping. Beam omega_1 =
//! (pi / L)^2 sqrt(EI / m) = 30.02 rad/s (4.78 Hz); vehicle sqrt(k_v / m_v) = 16.66 rad/s
//! (2.65 Hz). Gravity acts on the mass only (g = 9.81 m/s^2, the same in both solutions): it is
//! what loads the beam (without it, on a smooth deck, nothing moves); the beam's own weight is a
//! static state the linear model leaves out. The published results are plotted (midspan
//! deflection and the mass' acceleration against time) rather than tabulated; no number is
//! recalled here, the test compares only against the reference below.
//!
//! Reference (z up for both; x_c = v t the contact point): u the mass' displacement from its
//! unloaded-spring position, w(x, t) = sum_j q_j(t) sin(j pi x / L) the beam's deflection in its
//! exact modes, omega_j = (j pi / L)^2 sqrt(EI / m), modal mass m L / 2.
//!
//! - spring force on the mass, positive in compression (the road pushing the mass up, the
//!   simulator's tyre-force sign): F = k_v (w(x_c) - u) + c_v (dw/dt - u'), with the rate along
//!   the path dw/dt = sum_j (q_j' phi_j(x_c) + v q_j phi_j'(x_c));
//! - mass: m_v u'' = F - m_v g;
//! - beam: m w_tt + EI w_xxxx = -F delta(x - x_c) (the mass pushes the deck down), projected on
//!   phi_j: q_j'' + omega_j^2 q_j = -(2 / (m L)) phi_j(x_c) F.
//!
//! Initial state: the mass in static equilibrium over the left support (u = -m_v g / k_v,
//! F = m_v g, u' = u'' = 0), the beam at rest; phi_j(0) = 0, so nothing jumps as it enters. Both
//! solutions run until the mass reaches x = L (0.9 s). The reference is classical RK4 with
//! h = 1e-5 s and 40 modes, checked converged against 80 modes and h = 5e-6 s (5e-5 of the
//! peaks; measured 1.6e-5).
//!
//! The FE side: 20 Euler-Bernoulli elements (consistent mass; cubic Hermite interpolation of the
//! deck under the wheel), HHT-alpha at dt = 1e-3 s (alpha = 0 and the production -0.05).
//! Tolerance basis (1 % of each history's peak, the issue's): the beam's first frequency is exact
//! to ~1e-7 with 20 cubic elements; the HHT period error (2 - 6 a - 9 a^2) / 24 (omega dt)^2 is
//! 2.3e-5 at the vehicle's 16.7 rad/s and 7.5e-5 at the beam's 30 rad/s (a phase drift of
//! ~2e-3 rad over the crossing's ~4 beam cycles); the beam modes j >= 6 (omega_j dt > 1) are not
//! resolved at all, and their share of the deck displacement under the wheel (~1e-3 of the
//! static deflection) enters the spring force, which is 4 times the dynamic peak of the mass'
//! acceleration: a few 1e-3 on the acceleration, 1e-3 on the displacements. Measured at
//! dt = 1e-3 s, alpha = 0 (Yang-Wu): midspan 0.08 %, mass displacement 0.009 %, mass
//! acceleration 0.43 %; at 40 elements and dt = 2.5e-4 s: 0.011 %, 0.0005 %, 0.048 %.

use std::f64::consts::PI;
use std::fmt::Write;

use faer::Mat;
use wvbi::config::SourceFile;
use wvbi::dynamics::HhtParams;
use wvbi::model::modal::{self, ModalParams, ModeRequest};
use wvbi::model::{self, Bridge, FeModel};
use wvbi::simulate::contact::DeckLine;
use wvbi::simulate::coupled::{
    BridgeBlock, ContactGeometry, Coupled, DirectBlock, ModalBlock, Tyres,
};

/// The benchmark's numbers, SI.
#[derive(Clone, Copy, Debug)]
struct Benchmark {
    span_m: f64,
    elastic_modulus_pa: f64,
    second_moment_m4: f64,
    mass_kgpm: f64,
    vehicle_kg: f64,
    spring_npm: f64,
    dashpot_nspm: f64,
    speed_mps: f64,
    gravity_mps2: f64,
}

const YANG_WU: Benchmark = Benchmark {
    span_m: 25.0,
    elastic_modulus_pa: 2.87e9,
    second_moment_m4: 2.9,
    mass_kgpm: 2303.0,
    vehicle_kg: 5750.0,
    spring_npm: 1.595e6,
    dashpot_nspm: 0.0,
    speed_mps: 100.0 / 3.6,
    gravity_mps2: 9.81,
};

impl Benchmark {
    fn flexural_rigidity(&self) -> f64 {
        self.elastic_modulus_pa * self.second_moment_m4
    }

    /// The static position of the mass on a rigid road (from the unloaded spring), m.
    fn static_mass_m(&self) -> f64 {
        -self.vehicle_kg * self.gravity_mps2 / self.spring_npm
    }

    /// Steps of `dt` until the mass reaches x = L.
    fn steps(&self, dt: f64) -> usize {
        (self.span_m / (self.speed_mps * dt) + 1e-9).floor() as usize
    }
}

/// Histories at t_k = k dt, k = 0..=steps.
#[derive(Debug)]
struct Histories {
    /// Midspan deflection, m (+ up).
    midspan_m: Vec<f64>,
    /// The mass' displacement from its initial static position, m.
    mass_m: Vec<f64>,
    /// The mass' acceleration, m/s^2.
    mass_mps2: Vec<f64>,
}

/// The reference: `modes` exact beam modes and the oscillator, RK4 with `substeps` steps per
/// output interval `dt`.
fn reference(b: &Benchmark, modes: usize, dt: f64, substeps: usize) -> Histories {
    let (l, v) = (b.span_m, b.speed_mps);
    let n = modes;
    let wave = |j: usize| (j + 1) as f64 * PI / l;
    let omega2: Vec<f64> = (0..n)
        .map(|j| wave(j).powi(4) * b.flexural_rigidity() / b.mass_kgpm)
        .collect();
    let modal_weight = 2.0 / (b.mass_kgpm * l);
    // y = [q_1..q_n, q_1'..q_n', u, u']; returns the spring force.
    let derivative = |t: f64, y: &[f64], dy: &mut [f64]| -> f64 {
        let x = v * t;
        let (mut w, mut w_rate) = (0.0, 0.0);
        for j in 0..n {
            let (s, c) = (wave(j) * x).sin_cos();
            w += y[j] * s;
            w_rate += y[n + j] * s + v * y[j] * wave(j) * c;
        }
        let (u, u_rate) = (y[2 * n], y[2 * n + 1]);
        let f = b.spring_npm * (w - u) + b.dashpot_nspm * (w_rate - u_rate);
        for j in 0..n {
            dy[j] = y[n + j];
            dy[n + j] = -omega2[j] * y[j] - modal_weight * (wave(j) * x).sin() * f;
        }
        dy[2 * n] = u_rate;
        dy[2 * n + 1] = f / b.vehicle_kg - b.gravity_mps2;
        f
    };
    let u0 = b.static_mass_m();
    let mut y = vec![0.0; 2 * n + 2];
    y[2 * n] = u0;
    let steps = b.steps(dt);
    let h = dt / substeps as f64;
    let mut out = Histories {
        midspan_m: Vec::with_capacity(steps + 1),
        mass_m: Vec::with_capacity(steps + 1),
        mass_mps2: Vec::with_capacity(steps + 1),
    };
    let mut dy = vec![0.0; y.len()];
    let mut record = |t: f64, y: &[f64], out: &mut Histories| {
        let f = derivative(t, y, &mut dy);
        out.midspan_m.push(
            (0..n)
                .map(|j| y[j] * (wave(j) * 0.5 * l).sin())
                .sum::<f64>(),
        );
        out.mass_m.push(y[2 * n] - u0);
        out.mass_mps2.push(f / b.vehicle_kg - b.gravity_mps2);
    };
    record(0.0, &y, &mut out);
    let size = y.len();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; size],
        vec![0.0; size],
        vec![0.0; size],
        vec![0.0; size],
        vec![0.0; size],
    );
    for k in 0..steps {
        for s in 0..substeps {
            let t = k as f64 * dt + s as f64 * h;
            derivative(t, &y, &mut k1);
            for i in 0..size {
                tmp[i] = y[i] + 0.5 * h * k1[i];
            }
            derivative(t + 0.5 * h, &tmp, &mut k2);
            for i in 0..size {
                tmp[i] = y[i] + 0.5 * h * k2[i];
            }
            derivative(t + 0.5 * h, &tmp, &mut k3);
            for i in 0..size {
                tmp[i] = y[i] + h * k3[i];
            }
            derivative(t + h, &tmp, &mut k4);
            for i in 0..size {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        record((k + 1) as f64 * dt, &y, &mut out);
    }
    out
}

/// The beam as a bridge file: `elements` deck members along x, vertical bending only (every
/// node's ux, uy, rx, rz fixed: a planar simply supported beam), uz fixed at both ends; the deck
/// path is every node, one lane on the axis, no approach platforms. Bending rotary inertia is
/// not in the element (Euler-Bernoulli), so the section's area and density only set m.
fn beam(b: &Benchmark, elements: usize) -> Bridge {
    let mut s = format!(
        "name = \"sprung-mass benchmark beam\"\n\
         [materials.m]\nelastic_modulus_pa = {e:e}\npoisson_ratio = 0.2\ndensity_kgpm3 = {rho}\n\
         [sections.s]\narea_m2 = 1.0\nsecond_moment_y_m4 = {i}\nsecond_moment_z_m4 = {i}\n\
         torsion_constant_m4 = {i}\n",
        e = b.elastic_modulus_pa,
        rho = b.mass_kgpm,
        i = b.second_moment_m4,
    );
    for k in 0..=elements {
        let x = b.span_m * k as f64 / elements as f64;
        let fixed = if k == 0 || k == elements {
            "\"ux\", \"uy\", \"uz\", \"rx\", \"rz\""
        } else {
            "\"ux\", \"uy\", \"rx\", \"rz\""
        };
        writeln!(
            s,
            "[[nodes]]\nid = \"n{k}\"\nx_m = {x}\ny_m = 0.0\nz_m = 0.0\n\
             [[supports]]\nnode = \"n{k}\"\nfixed = [{fixed}]"
        )
        .unwrap();
    }
    for k in 0..elements {
        writeln!(
            s,
            "[[members]]\nid = \"e{k}\"\nnodes = [\"n{k}\", \"n{}\"]\nsection = \"s\"\n\
             material = \"m\"\ngroup = \"deck\"",
            k + 1
        )
        .unwrap();
    }
    let path: Vec<String> = (0..=elements).map(|k| format!("\"n{k}\"")).collect();
    writeln!(
        s,
        "[deck]\npath = [{}]\nlanes = [{{ name = \"axis\", offset_m = 0.0 }}]",
        path.join(", ")
    )
    .unwrap();
    Bridge::from_source(&SourceFile::from_text("sprung_mass_beam.toml", s)).unwrap()
}

/// The beam's FE model and deck line.
struct Beam {
    bridge: Bridge,
    model: FeModel,
    deck: DeckLine,
}

impl Beam {
    fn new(b: &Benchmark, elements: usize) -> Beam {
        let bridge = beam(b, elements);
        let model = model::assemble(&bridge);
        let deck = DeckLine::new(&bridge).unwrap();
        Beam {
            bridge,
            model,
            deck,
        }
    }

    fn direct(&self, params: HhtParams) -> DirectBlock {
        let (c, k) =
            DirectBlock::matrices(&self.model.mass, &self.model.stiffness, (0.0, 0.0), None);
        DirectBlock::new(
            &self.model.mass,
            &c,
            &k,
            &self.deck.dofs(&self.bridge, &self.model),
            params,
        )
        .unwrap()
    }

    /// The first `count` FE modes (all vertical bending here).
    fn modal(&self, count: usize, params: HhtParams) -> ModalBlock {
        let modes = modal::solve(
            &self.model,
            ModeRequest::Count(count),
            ModalParams::default(),
            |i| i.to_string(),
        )
        .unwrap();
        ModalBlock::new(&modes.shapes, &modes.eigenvalues, (0.0, 0.0), None, params).unwrap()
    }

    /// The contact at station x (on the deck axis): the vertical row and its slope.
    fn contact(&self, x: f64, out: &mut ContactGeometry<1>) {
        match self
            .deck
            .points(&self.bridge, &self.model, x, &[0.0])
            .as_deref()
        {
            Some([p]) => {
                out.rows[0].clone_from(&p.vertical);
                out.slope_rows[0].clone_from(&p.vertical_slope);
            }
            _ => {
                out.rows[0].clear();
                out.slope_rows[0].clear();
            }
        }
        out.offset_m = [0.0];
        out.offset_rate_mps = [0.0];
    }
}

/// The coupled FE solution with bridge block `block`.
fn simulate<B: BridgeBlock>(b: &Benchmark, beam: &Beam, block: B, params: HhtParams) -> Histories {
    simulate_contact(b, beam, block, params, false)
}

/// The same with the contact model chosen (`unilateral`: the spring may lift off).
fn simulate_contact<B: BridgeBlock>(
    b: &Benchmark,
    beam: &Beam,
    block: B,
    params: HhtParams,
    unilateral: bool,
) -> Histories {
    let one = |value: f64| Mat::from_fn(1, 1, |_, _| value);
    // The vehicle block carries no spring of its own: the suspension is the contact.
    let tyres = Tyres {
        selection: [[1.0]],
        stiffness_npm: [b.spring_npm],
        damping_nspm: [b.dashpot_nspm],
        normal_of: [0],
    };
    let mut coupled: Coupled<B, 1, 1> = Coupled::new(
        block,
        one(b.vehicle_kg),
        one(0.0),
        one(0.0),
        tyres,
        b.speed_mps,
        unilateral,
        params,
    )
    .unwrap();
    let dt = params.time_step_s;
    let steps = b.steps(dt);
    let mid = beam
        .deck
        .points(&beam.bridge, &beam.model, 0.5 * b.span_m, &[0.0])
        .unwrap()
        .remove(0);
    let mut mid_row = B::Row::default();
    coupled.bridge.make_row(&mid.vertical, &mut mid_row);
    let zero = vec![0.0; coupled.bridge.dim()];
    let weight = [-b.vehicle_kg * b.gravity_mps2];
    let u0 = b.static_mass_m();
    let mut geometry = ContactGeometry::<1>::default();
    beam.contact(0.0, &mut geometry);
    coupled.initialise([u0], &geometry, &zero, &weight).unwrap();
    let mut out = Histories {
        midspan_m: Vec::with_capacity(steps + 1),
        mass_m: Vec::with_capacity(steps + 1),
        mass_mps2: Vec::with_capacity(steps + 1),
    };
    let record = |c: &Coupled<B, 1, 1>, out: &mut Histories| {
        out.midspan_m
            .push(c.bridge.row_dot(&mid_row, &c.bridge_state.displacement));
        out.mass_m.push(c.vehicle_state.displacement[0] - u0);
        out.mass_mps2.push(c.vehicle_state.acceleration[0]);
    };
    record(&coupled, &mut out);
    for k in 1..=steps {
        let x = (b.speed_mps * k as f64 * dt).min(b.span_m);
        beam.contact(x, &mut geometry);
        coupled
            .step(&geometry, (&zero, &zero), (&weight, &weight))
            .unwrap();
        record(&coupled, &mut out);
    }
    out
}

/// Largest difference over the reference's peak, per history: midspan, mass displacement, mass
/// acceleration.
fn errors(got: &Histories, reference: &Histories) -> [f64; 3] {
    let relative = |a: &[f64], r: &[f64]| {
        assert_eq!(a.len(), r.len());
        let worst = a
            .iter()
            .zip(r)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        worst / r.iter().map(|y| y.abs()).fold(0.0, f64::max)
    };
    [
        relative(&got.midspan_m, &reference.midspan_m),
        relative(&got.mass_m, &reference.mass_m),
        relative(&got.mass_mps2, &reference.mass_mps2),
    ]
}

fn peaks(h: &Histories) -> [f64; 3] {
    let peak = |s: &[f64]| s.iter().map(|y| y.abs()).fold(0.0, f64::max);
    [peak(&h.midspan_m), peak(&h.mass_m), peak(&h.mass_mps2)]
}

/// The benchmark; the same with the stiffness EI = 2.87e9 N m^2 (I = 1 m^4): beam 2.81 Hz
/// against the vehicle's 2.65 Hz, nearly tuned, a strongly interacting case (the mass moves
/// 3.7 times as much); and the benchmark with a suspension dashpot c_v = 2e4 N s/m (10 % of
/// critical), which brings in the contact's velocity terms (the deck's rate N q' and the
/// convective V N_x q).
fn cases() -> [(&'static str, Benchmark); 3] {
    [
        ("Yang-Wu", YANG_WU),
        (
            "Yang-Wu c_v 2e4",
            Benchmark {
                dashpot_nspm: 2e4,
                ..YANG_WU
            },
        ),
        (
            "EI 2.87e9",
            Benchmark {
                second_moment_m4: 1.0,
                ..YANG_WU
            },
        ),
    ]
}

/// The converged reference at output step dt: 40 modes, RK4 at h <= 1e-5 s.
fn converged(b: &Benchmark, dt: f64) -> Histories {
    reference(b, 40, dt, (dt / 1e-5).round() as usize)
}

#[test]
fn the_reference_is_converged_in_modes_and_time_step() {
    for (name, b) in cases() {
        let dt = 1e-3;
        let e = errors(&converged(&b, dt), &reference(&b, 80, dt, 200));
        eprintln!("{name}: reference, 40 modes / 1e-5 s against 80 / 5e-6 s: {e:?}");
        assert!(e.iter().all(|e| *e < 5e-5), "{name}: {e:?}");
    }
}

/// The direct block (full FE beam, 20 elements) without a dashpot: within 1 % at the production
/// step (dt = 1e-3 s, both alphas), and the error vanishes with the mesh and the step (below
/// 0.1 % at 40 elements, dt = 2.5e-4 s), so the agreement is convergence to the reference.
///
/// With the dashpot the spring force sees the deck's velocity under the wheel, to which the
/// beam's modes contribute ~1/j^3 (against 1/j^4 or faster for the displacement), and the modes
/// with omega_j dt > 1 are not resolved: the acceleration converges at first order in dt
/// (measured, 20 elements, alpha = 0: 0.97 %, 0.60 %, 0.34 %, 0.22 % at dt = 1e-3, 5e-4,
/// 2.5e-4, 1.25e-4 s; alpha = -0.05 1.22 % at 1e-3; the displacements 0.06 % and below). So that
/// case is held to 1 % at dt = 5e-4 s, and to convergence: a third of the error at dt = 1e-3 s
/// by dt = 1.25e-4 s (a missing convective term V N_x q alone would be, by estimate, ~20 %).
#[test]
fn direct_fe_sprung_mass_matches_the_modal_reference() {
    let acceleration_error = |b: &Benchmark, beam: &Beam, dt: f64| {
        let params = HhtParams {
            alpha: 0.0,
            time_step_s: dt,
        };
        errors(
            &simulate(b, beam, beam.direct(params), params),
            &converged(b, dt),
        )[2]
    };
    for (name, b) in cases() {
        let damped = b.dashpot_nspm > 0.0;
        let production = if damped { 5e-4 } else { 1e-3 };
        let refined = if damped {
            vec![]
        } else {
            vec![(40, 2.5e-4, &[0.0][..], 0.001)]
        };
        if damped {
            let beam = Beam::new(&b, 20);
            let (coarse, fine) = (
                acceleration_error(&b, &beam, 1e-3),
                acceleration_error(&b, &beam, 1.25e-4),
            );
            eprintln!(
                "{name}: direct, acceleration error {coarse:.2e} at dt 1e-3 s, {fine:.2e} at 1.25e-4 s"
            );
            assert!(fine < coarse / 3.0, "{name}: {coarse:.2e} -> {fine:.2e}");
        }
        for (elements, dt, alphas, tolerance) in [(20, production, &[0.0, -0.05][..], 0.01)]
            .into_iter()
            .chain(refined)
        {
            let beam = Beam::new(&b, elements);
            let r = converged(&b, dt);
            for &alpha in alphas {
                let params = HhtParams {
                    alpha,
                    time_step_s: dt,
                };
                let got = simulate(&b, &beam, beam.direct(params), params);
                let e = errors(&got, &r);
                eprintln!(
                    "{name}: direct, {elements} elements, dt {dt} s, alpha {alpha}: errors \
                     (midspan, mass displacement, mass acceleration) {e:?} of the peaks {:?}",
                    peaks(&r)
                );
                assert!(e.iter().all(|e| *e < tolerance), "{name}: {e:?}");
            }
        }
    }
}

/// The modal block with the first J FE modes (the cases without a dashpot): like with like against the reference with the
/// same J exact modes (J = 1..4, the FE modes being the sines to the mesh's accuracy), and with
/// 8 modes against the converged reference (modal truncation: 4 modes leave 1.4 % on the
/// acceleration, 8 modes 0.5 %).
#[test]
fn modal_fe_sprung_mass_matches_the_modal_reference() {
    let dt = 1e-3;
    let params = HhtParams {
        alpha: 0.0,
        time_step_s: dt,
    };
    for (name, b) in cases().into_iter().filter(|(_, b)| b.dashpot_nspm == 0.0) {
        let beam = Beam::new(&b, 20);
        for (count, modes) in [(1, 1), (2, 2), (3, 3), (4, 4), (8, 40)] {
            let got = simulate(&b, &beam, beam.modal(count, params), params);
            let e = errors(&got, &reference(&b, modes, dt, 100));
            eprintln!("{name}: modal, {count} FE modes against {modes} exact modes: {e:?}");
            assert!(e.iter().all(|e| *e < 0.01), "{name}: {count} modes: {e:?}");
        }
    }
}

/// The unilateral contact of a vehicle with one normal contact: the spring force stays
/// compressive here (it is m_v g plus a dynamic part below a tenth of it), so the contact never
/// opens and the histories equal the guided ones exactly.
#[test]
fn a_unilateral_single_contact_stays_closed_under_compression() {
    let b = YANG_WU;
    let beam = Beam::new(&b, 20);
    let params = HhtParams::default();
    let guided = simulate_contact(&b, &beam, beam.direct(params), params, false);
    let unilateral = simulate_contact(&b, &beam, beam.direct(params), params, true);
    assert_eq!(guided.mass_mps2, unilateral.mass_mps2);
    assert_eq!(guided.midspan_m, unilateral.midspan_m);
}

/// A parked sprung mass (the Yang-Wu vehicle: m_v = 5750 kg on k_v = 1595 kN/m, no dashpot) on
/// the rigid approach platform with the unilateral contact, lifted by an upward load P = 2 m_v g
/// applied at t0 and removed at t0 + T. Hand solution (u from the unloaded spring, up):
/// - closed: m u'' = -k u - m g + P, u(t0) = u0 = -m g / k at rest, so u = u_e + (u0 - u_e)
///   cos(w s), u_e = (P - m g) / k, w = sqrt(k / m), s = t - t0; the spring force -k u reaches 0
///   (the tyre opens) at cos(w s) = (P - m g) / P, with velocity v_o = w (P / k) sin(w s);
/// - open, load on: u'' = (P - m g) / m until t0 + T (u1, v1 at T), then u'' = -g;
/// - it re-closes when u returns to 0: s_c = (v1 + sqrt(v1^2 + 2 g u1)) / g after t0 + T.
///
/// The simulated contact force is exactly zero while open; `signal::lift_offs` on it gives the
/// event's start and end within 2 steps of the hand instants (the load's step is smeared over one
/// step by the trapezoidal rule, and the opening and closing are found at the step after the
/// instant), and the error shrinks with the step.
#[test]
fn a_lifted_sprung_mass_opens_and_recloses_at_the_hand_instants() {
    let b = YANG_WU;
    let beam = Beam::new(&b, 4);
    let (m, k, g) = (b.vehicle_kg, b.spring_npm, b.gravity_mps2);
    let p = 2.0 * m * g;
    let (t0, duration) = (0.1, 0.2);
    let w = (k / m).sqrt();
    let (u0, ue) = (-m * g / k, (p - m * g) / k);
    let s_open = ((p - m * g) / p).acos() / w;
    let v_open = w * (ue - u0) * (w * s_open).sin();
    let s1 = duration - s_open;
    let a_up = (p - m * g) / m;
    let (u1, v1) = (v_open * s1 + 0.5 * a_up * s1 * s1, v_open + a_up * s1);
    let s_close = (v1 + (v1 * v1 + 2.0 * g * u1).sqrt()) / g;
    let (open_s, close_s) = (t0 + s_open, t0 + duration + s_close);
    eprintln!("hand: opens at {open_s:.5} s, re-closes at {close_s:.5} s");
    let mut errors = Vec::new();
    for dt in [1e-3, 2.5e-4] {
        let params = HhtParams {
            alpha: 0.0,
            time_step_s: dt,
        };
        let one = |value: f64| Mat::from_fn(1, 1, |_, _| value);
        let tyres = Tyres {
            selection: [[1.0]],
            stiffness_npm: [k],
            damping_nspm: [0.0],
            normal_of: [0],
        };
        let block = beam.direct(params);
        let mut c: Coupled<_, 1, 1> =
            Coupled::new(block, one(m), one(0.0), one(0.0), tyres, 0.0, true, params).unwrap();
        let zero = vec![0.0; c.bridge.dim()];
        // x = -5 m: on the rigid platform west of the beam (no deck rows).
        let mut geometry = ContactGeometry::<1>::default();
        beam.contact(-5.0, &mut geometry);
        assert!(geometry.rows[0].is_empty());
        let load = |step: usize| {
            let t = step as f64 * dt;
            let on = t >= t0 - 1e-12 && t < t0 + duration - 1e-12;
            [-m * g + if on { p } else { 0.0 }]
        };
        c.initialise([u0], &geometry, &zero, &load(0)).unwrap();
        let steps = ((close_s + 0.05) / dt).round() as usize;
        let mut force = vec![c.tyre_forces_n[0]];
        for n in 1..=steps {
            c.step(&geometry, (&zero, &zero), (&load(n - 1), &load(n)))
                .unwrap();
            force.push(c.tyre_forces_n[0]);
        }
        assert!((force[0] - m * g).abs() < 1e-6 * m * g, "{}", force[0]);
        assert!(
            force.iter().all(|f| *f >= 0.0),
            "a unilateral tyre in tension"
        );
        let events = wvbi::signal::lift_offs("mass", &force, 0.0, 1.0 / dt, 0.0, None);
        let first = &events[0];
        let end_s = first.start_time_s + first.duration_s;
        let e = ((first.start_time_s - open_s).abs(), (end_s - close_s).abs());
        eprintln!(
            "dt {dt}: opens at {:.5} s, re-closes at {end_s:.5} s; errors {:.2e} / {:.2e} s",
            first.start_time_s, e.0, e.1
        );
        assert!(e.0 <= 2.0 * dt && e.1 <= 2.0 * dt, "dt {dt}: {e:?}");
        // While open the force is exactly zero.
        assert!(
            force[first.start_index..first.end_index]
                .iter()
                .all(|f| *f == 0.0)
        );
        errors.push(e.0.max(e.1));
    }
    assert!(errors[1] < errors[0], "{errors:?}");
}
