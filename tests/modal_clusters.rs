//! The modal solver when the requested count splits a repeated or a nearly repeated pair of
//! eigenvalues, against closed forms.
//!
//! Two identical spring-mass chains A and B side by side (n masses m along x, springs k between
//! neighbours and from the first mass to the ground, the last mass free), each mass of A tied to
//! its partner in B by a coupling spring k_c, and one lone oscillator (mass m_0 on a spring k_0
//! to the ground) below them all. A single fixed-free chain has u_i = sin(i phi) with
//! omega^2 = (4 k / m) sin^2(phi / 2), and the free end gives phi_j = (2 j - 1) pi / (2 n + 1):
//!   omega_j = 2 sqrt(k / m) sin((2 j - 1) pi / (2 (2 n + 1))),  j = 1..n.
//! The pair's in-phase mode (u_A = u_B) does not stretch the couplings: omega_j. In antiphase
//! (u_A = -u_B) every mass feels 2 k_c more: omega^2 = omega_j^2 + 2 k_c / m, exactly. So k_c = 0
//! gives exactly repeated eigenvalues and a small k_c nearly repeated ones; the lone oscillator
//! puts the pairs at modes (2, 3), (4, 5), ..., so every even count splits one.

use std::f64::consts::PI;
use std::fmt::Write;

use faer::Mat;
use wvbi::config::SourceFile;
use wvbi::model::{self, Bridge, FeModel, ModalParams, ModeRequest, modal};

/// Masses per chain: enough DOFs (2 n + 1) for the Krylov solver, not the dense fallback.
const MASSES: usize = 40;
const MASS_KG: f64 = 1000.0;
const SPRING_NPM: f64 = 4.0e6;
/// The lone oscillator: below the chains' first mode.
const LONE_MASS_KG: f64 = 1000.0;
const LONE_SPRING_NPM: f64 = 1.0e3;
/// Near-repeated: 2 k_c / m against omega_j^2 is 1.4e-5 relative at the 4th pair (modes 8 and
/// 9), 7e-4 at the 1st and 3e-6 at the 8th: far above the solver's tolerance, far below the gaps
/// between pairs.
const COUPLING_NPM: f64 = 2.0;

fn model_text(coupling_npm: f64) -> String {
    let mut s = String::new();
    let node = |s: &mut String, id: &str, x: f64, y: f64, mass: f64| {
        writeln!(
            s,
            "[[nodes]]\nid = \"{id}\"\nx_m = {x}\ny_m = {y}\nz_m = 0.0\n\
             [[masses]]\nnode = \"{id}\"\nmass_kg = {mass}\n\
             [[supports]]\nnode = \"{id}\"\nfixed = [\"uy\", \"uz\", \"rx\", \"ry\", \"rz\"]"
        )
        .unwrap();
    };
    let spring = |s: &mut String, from: &str, to: Option<&str>, k: f64| {
        let to = to.map_or(String::new(), |t| format!("to_node = \"{t}\"\n"));
        writeln!(
            s,
            "[[springs]]\nnode = \"{from}\"\n{to}translational_npm = [{k}, 0.0, 0.0]"
        )
        .unwrap();
    };
    for chain in ["a", "b"] {
        let y = if chain == "a" { 0.0 } else { 1.0 };
        for i in 1..=MASSES {
            let id = format!("{chain}{i}");
            node(&mut s, &id, i as f64, y, MASS_KG);
            let previous = (i > 1).then(|| format!("{chain}{}", i - 1));
            spring(&mut s, &id, previous.as_deref(), SPRING_NPM);
        }
    }
    if coupling_npm > 0.0 {
        for i in 1..=MASSES {
            spring(
                &mut s,
                &format!("a{i}"),
                Some(&format!("b{i}")),
                coupling_npm,
            );
        }
    }
    node(&mut s, "lone", 0.0, 5.0, LONE_MASS_KG);
    spring(&mut s, "lone", None, LONE_SPRING_NPM);
    s
}

fn assembled(coupling_npm: f64) -> FeModel {
    let text = model_text(coupling_npm);
    let bridge = Bridge::from_source(&SourceFile::from_text("chains.toml", &text))
        .unwrap_or_else(|e| panic!("{e}"));
    model::assemble(&bridge)
}

/// omega^2 ascending by the closed forms above.
fn hand_eigenvalues(coupling_npm: f64) -> Vec<f64> {
    let mut values = vec![LONE_SPRING_NPM / LONE_MASS_KG];
    for j in 1..=MASSES {
        let phi = (2 * j - 1) as f64 * PI / (2 * MASSES + 1) as f64;
        let in_phase = 4.0 * SPRING_NPM / MASS_KG * (0.5 * phi).sin().powi(2);
        values.push(in_phase);
        values.push(in_phase + 2.0 * coupling_npm / MASS_KG);
    }
    values.sort_by(f64::total_cmp);
    values
}

/// max |Phi^T M Phi - I| of the returned shapes.
fn mass_orthonormality_error(model: &FeModel, shapes: &Mat<f64>) -> f64 {
    let n = model.dof_count();
    let mut mass = Mat::<f64>::zeros(n, n);
    for col in 0..n {
        let rows = model.mass.row_idx_of_col_raw(col);
        for (r, v) in rows.iter().zip(model.mass.val_of_col(col)) {
            mass[(*r, col)] += v;
        }
    }
    let g = shapes.transpose() * &mass * shapes;
    let mut worst: f64 = 0.0;
    for i in 0..g.nrows() {
        for j in 0..g.ncols() {
            let identity = if i == j { 1.0 } else { 0.0 };
            worst = worst.max((g[(i, j)] - identity).abs());
        }
    }
    worst
}

/// Every count from 1 to `up_to` with every block size: the frequencies against the hand values
/// and Phi^T M Phi = I.
fn check_every_count(coupling_npm: f64, up_to: usize) {
    let model = assembled(coupling_npm);
    assert_eq!(model.dof_count(), 2 * MASSES + 1);
    let hand = hand_eigenvalues(coupling_npm);
    for block in [2, 4, 8, 16] {
        let params = ModalParams {
            block_size: block,
            ..Default::default()
        };
        for count in 1..=up_to {
            let modes = modal::solve(&model, ModeRequest::Count(count), params, |i| {
                format!("dof {i}")
            })
            .unwrap_or_else(|e| panic!("k_c {coupling_npm}, block {block}, count {count}: {e}"));
            assert_eq!(modes.eigenvalues.len(), count);
            for (i, (got, want)) in modes.eigenvalues.iter().zip(&hand).enumerate() {
                assert!(
                    (got - want).abs() <= 1e-9 * want,
                    "k_c {coupling_npm}, block {block}, count {count}, mode {}: omega^2 {got:.15e} \
                     vs hand {want:.15e}",
                    i + 1
                );
            }
            let orthonormality = mass_orthonormality_error(&model, &modes.shapes);
            assert!(
                orthonormality < 1e-10,
                "k_c {coupling_npm}, block {block}, count {count}: Phi^T M Phi - I {orthonormality:.2e}"
            );
        }
    }
}

#[test]
fn hand_values_have_the_pairs_where_the_counts_split_them() {
    let exact = hand_eigenvalues(0.0);
    let near = hand_eigenvalues(COUPLING_NPM);
    for pair in 0..8 {
        let (i, j) = (2 * pair + 1, 2 * pair + 2);
        assert_eq!(exact[i], exact[j]);
        let split = (near[j] - near[i]) / near[i];
        assert!(split > 1e-6 && split < 1e-2, "pair {pair}: {split:.2e}");
    }
}

#[test]
fn counts_splitting_an_exactly_repeated_pair_match_the_closed_form() {
    check_every_count(0.0, 18);
}

#[test]
fn counts_splitting_a_nearly_repeated_pair_match_the_closed_form() {
    check_every_count(COUPLING_NPM, 18);
}
