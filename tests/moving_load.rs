//! A constant force crossing a simply supported beam: the FE model (consistent nodal forces of the
//! moving load, HHT-alpha) against the analytic modal series (Fryba 1972), and the nodal exactness
//! of a static point load between nodes.

use std::f64::consts::PI;
use std::fmt::Write;

use wvbi::config::SourceFile;
use wvbi::dynamics::{Hht, HhtParams, LinearSystem};
use wvbi::model::{self, Bridge, loads, modal};

const E: f64 = 35e9;
const IY: f64 = 0.5;
const A: f64 = 1.0;
const RHO: f64 = 2500.0;
const L: f64 = 20.0;

/// A planar (x-z) simply supported beam in `n` elements.
fn beam(n: usize) -> Bridge {
    let mut s = format!(
        "[materials.c]\nelastic_modulus_pa = {E:e}\npoisson_ratio = 0.2\ndensity_kgpm3 = {RHO}\n\
         [sections.s]\narea_m2 = {A}\nsecond_moment_y_m4 = {IY}\nsecond_moment_z_m4 = {IY}\ntorsion_constant_m4 = {IY}\n"
    );
    for i in 0..=n {
        writeln!(
            s,
            "[[nodes]]\nid = \"n{i}\"\nx_m = {}\ny_m = 0.0\nz_m = 0.0",
            L * i as f64 / n as f64
        )
        .unwrap();
        writeln!(
            s,
            "[[supports]]\nnode = \"n{i}\"\nfixed = [\"uy\", \"rx\", \"rz\"]"
        )
        .unwrap();
    }
    for i in 0..n {
        writeln!(s, "[[members]]\nid = \"e{i}\"\nnodes = [\"n{i}\", \"n{}\"]\nsection = \"s\"\nmaterial = \"c\"", i + 1).unwrap();
    }
    writeln!(s, "[[supports]]\nnode = \"n0\"\nfixed = [\"ux\", \"uz\"]\n[[supports]]\nnode = \"n{n}\"\nfixed = [\"uz\"]").unwrap();
    Bridge::from_source(&SourceFile::from_text("beam.toml", s)).unwrap()
}

/// Load vector (reduced DOFs) of a vertical force at x on the beam.
fn load_at(bridge: &Bridge, m: &model::FeModel, x: f64, force_z_n: f64, out: &mut [f64]) {
    out.iter_mut().for_each(|v| *v = 0.0);
    let n = bridge.members.len();
    let e = ((x / L * n as f64).floor() as usize).min(n - 1);
    let s = x / L * n as f64 - e as f64;
    for (r, f) in loads::point_force_on_member(bridge, m, e, s, [0.0, 0.0, force_z_n]) {
        out[r] += f;
    }
}

fn midspan_uz(bridge: &Bridge, m: &model::FeModel, u: &[f64]) -> f64 {
    let mid = bridge
        .node_index(&format!("n{}", bridge.members.len() / 2))
        .unwrap();
    m.expand(u)[6 * mid + 2]
}

/// Static point load P at a = 0.37 L from the left support (inside an element). For a point x
/// right of the load, measured from the right support x' = L - x <= L - a, the deflection is
/// P a x' (L^2 - a^2 - x'^2) / (6 E I L); the FE value at the midspan node must be exact.
#[test]
fn static_point_load_between_nodes_is_nodally_exact() {
    let bridge = beam(10);
    let m = model::assemble(&bridge);
    let mut f = vec![0.0; m.dof_count()];
    let (p, a) = (-1e5, 0.37 * L);
    load_at(&bridge, &m, a, p, &mut f);
    let u = modal::static_solve(&m, &f).unwrap();
    let x_right = L - L / 2.0;
    let exact = p * a * x_right * (L * L - a * a - x_right * x_right) / (6.0 * E * IY * L);
    let got = midspan_uz(&bridge, &m, &u);
    assert!((got - exact).abs() < 1e-9 * exact.abs(), "{got} vs {exact}");
}

/// Undamped series: w(x, t) = sum_n 2 P / (m L (omega_n^2 - Omega_n^2)) (sin Omega_n t -
/// (Omega_n / omega_n) sin omega_n t) sin(n pi x / L), Omega_n = n pi V / L, while the force is on
/// the beam. 20 elements, alpha = 0 (no numerical damping), dt = 1 ms: the midspan history must
/// agree within 1 % of its peak.
#[test]
fn constant_force_crossing_matches_the_series_solution() {
    let bridge = beam(20);
    let m = model::assemble(&bridge);
    let n = m.dof_count();
    let (p, v) = (-1e5, 25.0);
    let mass = RHO * A;
    let series = |t: f64| -> f64 {
        (1..=40)
            .map(|k| {
                let kf = k as f64;
                let omega = (kf * PI / L).powi(2) * (E * IY / mass).sqrt();
                let big = kf * PI * v / L;
                2.0 * p / (mass * L * (omega * omega - big * big))
                    * ((big * t).sin() - big / omega * (omega * t).sin())
                    * (kf * PI / 2.0).sin()
            })
            .sum()
    };
    let zero = faer::sparse::SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &[]).unwrap();
    let system = LinearSystem::new(m.mass.clone(), zero, m.stiffness.clone()).unwrap();
    let dt = 1e-3;
    let mut hht = Hht::new(
        system,
        HhtParams {
            alpha: 0.0,
            time_step_s: dt,
        },
    )
    .unwrap();
    let mut f0 = vec![0.0; n];
    load_at(&bridge, &m, 0.0, p, &mut f0);
    let mut state = hht.initial_state(vec![0.0; n], vec![0.0; n], &f0).unwrap();
    let steps = (L / v / dt).round() as usize;
    let mut f1 = vec![0.0; n];
    let mut worst = 0.0f64;
    let mut peak = 0.0f64;
    for k in 0..steps {
        load_at(&bridge, &m, (v * (k + 1) as f64 * dt).min(L), p, &mut f1);
        hht.step(&mut state, &f0, &f1);
        std::mem::swap(&mut f0, &mut f1);
        let exact = series(state.time_s);
        worst = worst.max((midspan_uz(&bridge, &m, &state.displacement) - exact).abs());
        peak = peak.max(exact.abs());
    }
    assert!(
        worst < 0.01 * peak,
        "largest difference {worst:.3e} m against a peak of {peak:.3e} m"
    );
}
