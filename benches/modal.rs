//! Assembly plus 50 modes: the Wild Bridge model and a 1,000-node space frame (6,000 DOFs).
//! Baseline in the same process: one sparse Cholesky factorisation of K and one 100-column solve
//! of the same model (the floor of any shift-invert method), so the ratio is machine-independent.
//! Goal (issue): 50 modes of the 6,000-DOF frame in at most 0.3 s on one core.

use std::fmt::Write;

use divan::Bencher;
use faer::Mat;
use wvbi::config::SourceFile;
use wvbi::model::modal::ShiftedFactor;
use wvbi::model::{self, Bridge, ModalParams, ModeRequest};

fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    divan::main();
}

/// A 10 x 10 x 10 grid of nodes 3 m apart, members along x, y and z, fixed at the base.
fn frame_text() -> String {
    let n = 10;
    let mut s = String::from(
        "[materials.c]\nelastic_modulus_pa = 30e9\npoisson_ratio = 0.2\ndensity_kgpm3 = 2500.0\n\
         [sections.s]\narea_m2 = 0.16\nsecond_moment_y_m4 = 2.1e-3\nsecond_moment_z_m4 = 2.1e-3\ntorsion_constant_m4 = 3.6e-3\n",
    );
    let id = |i: usize, j: usize, k: usize| format!("n{i}_{j}_{k}");
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                writeln!(
                    s,
                    "[[nodes]]\nid = \"{}\"\nx_m = {}\ny_m = {}\nz_m = {}",
                    id(i, j, k),
                    3.0 * i as f64,
                    3.0 * j as f64,
                    3.0 * k as f64
                )
                .unwrap();
            }
        }
    }
    let mut m = 0;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                for (di, dj, dk) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                    let (a, b, c) = (i + di, j + dj, k + dk);
                    if a < n && b < n && c < n {
                        writeln!(s, "[[members]]\nid = \"m{m}\"\nnodes = [\"{}\", \"{}\"]\nsection = \"s\"\nmaterial = \"c\"", id(i, j, k), id(a, b, c)).unwrap();
                        m += 1;
                    }
                }
            }
            writeln!(
                s,
                "[[supports]]\nnode = \"{}\"\nfixed = [\"all\"]",
                id(i, j, 0)
            )
            .unwrap();
        }
    }
    s
}

fn wild_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/bridges/wild_bridge.toml"
    ))
    .unwrap()
}

fn bridge(text: &str) -> Bridge {
    Bridge::from_source(&SourceFile::from_text("bench.toml", text)).unwrap()
}

fn modes(b: &Bridge) -> usize {
    let (_, modes, _) =
        model::analyse_modes(b, ModeRequest::Count(50), ModalParams::default()).unwrap();
    modes.eigenvalues.len()
}

fn factor_and_solve(b: &Bridge) -> f64 {
    let m = model::assemble(b);
    let f = ShiftedFactor::new(&m, 0.0).unwrap();
    let mut rhs = Mat::from_fn(m.dof_count(), 100, |i, j| ((i + 7 * j) % 13) as f64);
    f.solve_in_place(&mut rhs);
    rhs[(0, 0)]
}

#[divan::bench(sample_count = 10)]
fn frame_6000_dofs_assembly_and_50_modes(bencher: Bencher) {
    let b = bridge(&frame_text());
    bencher.bench(|| modes(divan::black_box(&b)));
}

#[divan::bench(sample_count = 10)]
fn frame_6000_dofs_baseline_factor_and_100_rhs_solve(bencher: Bencher) {
    let b = bridge(&frame_text());
    bencher.bench(|| factor_and_solve(divan::black_box(&b)));
}

#[divan::bench(sample_count = 20)]
fn wild_bridge_assembly_and_50_modes(bencher: Bencher) {
    let b = bridge(&wild_text());
    bencher.bench(|| modes(divan::black_box(&b)));
}

#[divan::bench(sample_count = 20)]
fn wild_bridge_baseline_factor_and_100_rhs_solve(bencher: Bencher) {
    let b = bridge(&wild_text());
    bencher.bench(|| factor_and_solve(divan::black_box(&b)));
}
