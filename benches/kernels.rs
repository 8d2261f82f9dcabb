//! The modal step's kernels against their plain forms, in the same process; each pair gives the
//! same bits (the unit tests check it):
//! - the 128 dots per step of 16 contact rows with the 8 contact influence vectors (71 modes,
//!   the Wild Bridge's count), one at a time (`kernels::dot`) against eight at once
//!   (`kernels::dots`);
//! - the dense inverse's product with a vector (71 x 71), one axpy per column against the
//!   columns summed in registers (`kernels::combine_nonzero`), and a contact row's eight
//!   columns of the modes (`kernels::combine`);
//! - a deck-surface point's rows, `attached_point` on `member_field` (the four 3 x 12 x 12
//!   products) against `surface_field` (the products its rows need).

use divan::{Bencher, black_box};
use wvbi::kernels;
use wvbi::model::element::LocalAxes;
use wvbi::model::field::{attached_point, member_field, surface_field};

fn main() {
    divan::main();
}

const MODES: usize = 71;

/// Deterministic values of mixed signs and magnitudes.
fn vectors(count: usize, seed: usize) -> Vec<Vec<f64>> {
    (0..count)
        .map(|v| {
            (0..MODES)
                .map(|i| (((v + seed) * 131 + i * 17) as f64 * 0.37).sin())
                .collect()
        })
        .collect()
}

#[divan::bench]
fn step_operator_one_dot_at_a_time(bencher: Bencher) {
    let (rows, z) = (vectors(16, 1), vectors(8, 2));
    bencher.bench_local(|| {
        let mut sum = 0.0;
        for row in &rows {
            for zk in &z {
                sum += kernels::dot(black_box(row), black_box(zk));
            }
        }
        sum
    });
}

#[divan::bench]
fn step_operator_eight_dots_at_once(bencher: Bencher) {
    let (rows, z) = (vectors(16, 1), vectors(8, 2));
    let z: [&[f64]; 8] = std::array::from_fn(|k| &z[k][..]);
    bencher.bench_local(|| {
        let mut sum = 0.0;
        for row in &rows {
            for v in kernels::dots(black_box(row), black_box(z)) {
                sum += v;
            }
        }
        sum
    });
}

#[divan::bench]
fn inverse_product_one_axpy_per_column(bencher: Bencher) {
    let (columns, b) = (vectors(MODES, 3), vectors(1, 4).remove(0));
    let mut x = vec![0.0; MODES];
    bencher.bench_local(|| {
        x.fill(0.0);
        for (j, c) in black_box(&b).iter().enumerate() {
            if *c != 0.0 {
                kernels::axpy(&mut x, *c, &columns[j]);
            }
        }
        x[0]
    });
}

#[divan::bench]
fn inverse_product_summed_in_registers(bencher: Bencher) {
    let (columns, b) = (vectors(MODES, 3), vectors(1, 4).remove(0));
    let mut x = vec![0.0; MODES];
    bencher.bench_local(|| {
        kernels::combine_nonzero(&mut x, black_box(&b), |j| &columns[j]);
        x[0]
    });
}

#[divan::bench]
fn contact_row_one_axpy_per_column(bencher: Bencher) {
    let (columns, c) = (vectors(8, 5), vectors(1, 6).remove(0));
    let mut x = vec![0.0; MODES];
    bencher.bench_local(|| {
        x.fill(0.0);
        for (col, c) in columns.iter().zip(black_box(&c)) {
            kernels::axpy(&mut x, *c, col);
        }
        x[0]
    });
}

#[divan::bench]
fn contact_row_summed_in_registers(bencher: Bencher) {
    let (columns, c) = (vectors(8, 5), vectors(1, 6).remove(0));
    let mut x = vec![0.0; MODES];
    bencher.bench_local(|| {
        let c = black_box(&c);
        kernels::combine(&mut x, columns.len(), |k| Some((c[k], &columns[k][..])));
        x[0]
    });
}

fn deck_member() -> LocalAxes {
    let (a, b) = (
        nalgebra::Vector3::new(3.0, -1.4, 12.0),
        nalgebra::Vector3::new(11.5, -1.4, 12.3),
    );
    LocalAxes::new(a, b, LocalAxes::default_reference(a, b), 0.0).unwrap()
}

#[divan::bench]
fn deck_point_rows_from_member_field(bencher: Bencher) {
    let axes = deck_member();
    let d = nalgebra::Vector3::new(0.0, 1.4, 0.0);
    bencher.bench_local(|| {
        let field = member_field(&axes, black_box(0.37));
        let value = attached_point(&field.translation, &field.rotation, d);
        let slope = attached_point(&field.translation_slope, &field.rotation_slope, d);
        value[(2, 2)] + slope[(1, 1)]
    });
}

#[divan::bench]
fn deck_point_rows_from_surface_field(bencher: Bencher) {
    let axes = deck_member();
    bencher.bench_local(|| {
        let rows = surface_field(&axes, black_box(0.37)).point(1.4);
        rows[0][2] + rows[3][1]
    });
}
