//! Wind generator benchmarks: the issue-4 case `data/wind/line53.toml` (53 points x 3 components
//! x 2^14 steps of 0.1 s) and the paper's case (the same 53 points, N_f = 1024 up to 12 Hz,
//! dt = 0.002 s), each against baselines measured in the same process: the generator on one
//! thread, and the naive sequential implementation (`veers::reference`: dense `exp` per entry,
//! nalgebra Cholesky, complex FFT).

use std::sync::OnceLock;

use wvbi::config::SourceFile;
use wvbi::excitation::WindSpec;
use wvbi::excitation::veers::{self, TimeGrid};
use wvbi::excitation::wind_config::WindConfig;

fn main() {
    divan::main();
}

fn line53() -> &'static WindSpec {
    static SPEC: OnceLock<WindSpec> = OnceLock::new();
    SPEC.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/wind/line53.toml");
        WindConfig::from_source(&SourceFile::read(path).unwrap())
            .unwrap()
            .spec
    })
}

fn paper53() -> &'static WindSpec {
    static SPEC: OnceLock<WindSpec> = OnceLock::new();
    SPEC.get_or_init(|| WindSpec {
        grid: TimeGrid::default(),
        ..line53().clone()
    })
}

fn one_thread<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(f)
}

#[divan::bench(sample_count = 10)]
fn line53_generate() -> veers::WindField {
    veers::generate(divan::black_box(line53()), 1).unwrap()
}

#[divan::bench(sample_count = 5)]
fn line53_generate_one_thread() -> veers::WindField {
    one_thread(|| veers::generate(divan::black_box(line53()), 1).unwrap())
}

#[divan::bench(sample_count = 2)]
fn line53_naive_reference() -> veers::WindField {
    veers::reference::generate(divan::black_box(line53()), 1).unwrap()
}

#[divan::bench(sample_count = 10)]
fn paper53_generate() -> veers::WindField {
    veers::generate(divan::black_box(paper53()), 1).unwrap()
}

#[divan::bench(sample_count = 2)]
fn paper53_naive_reference() -> veers::WindField {
    veers::reference::generate(divan::black_box(paper53()), 1).unwrap()
}

/// A pass over as many bytes as the generator writes (3 x 53 x 2^14 f64): the memory floor.
#[divan::bench(sample_count = 10)]
fn line53_output_bytes_sum(bencher: divan::Bencher) {
    let n = 3 * 53 * 16384;
    let data: Vec<f64> = (0..n).map(|i| i as f64).collect();
    bencher.bench(|| divan::black_box(&data).iter().sum::<f64>());
}
