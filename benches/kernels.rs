//! The fixed-order dot products of the modal step (src/kernels.rs): the 128 dots per step of
//! 16 contact rows with the 8 contact influence vectors (71 modes, the Wild Bridge's count), one
//! at a time (the baseline, `kernels::dot`) against eight at once (`kernels::dots`), in the
//! same process; both give the same bits (the unit tests check it).

use divan::{Bencher, black_box};
use wvbi::kernels;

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
