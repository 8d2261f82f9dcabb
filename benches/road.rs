//! Road generator benchmark: the paper's class B road over 420 m at 0.02 m (data/road/example.toml),
//! FFT synthesis against the direct harmonic sum of paper eq. 1 (one cosine per harmonic per
//! point) over the same harmonics and the first 2000 points, measured in the same process.

use std::sync::OnceLock;

use wvbi::config::SourceFile;
use wvbi::excitation::RoadSpec;
use wvbi::excitation::road::{self, RoadProfile};
use wvbi::excitation::road_config::RoadConfig;

fn main() {
    divan::main();
}

fn paper_road() -> &'static RoadSpec {
    static SPEC: OnceLock<RoadSpec> = OnceLock::new();
    SPEC.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/road/example.toml");
        RoadConfig::from_source(&SourceFile::read(path).unwrap())
            .unwrap()
            .spec
    })
}

#[divan::bench(sample_count = 20)]
fn paper_road_fft() -> RoadProfile {
    road::generate(divan::black_box(paper_road()), 1).unwrap()
}

/// Direct sum over the same harmonics (amplitudes from the cell variances, fixed phases) at the
/// first 2000 grid points: the cost per point of eq. 1 evaluated literally.
#[divan::bench(sample_count = 5)]
fn paper_road_direct_sum_2000_points(bencher: divan::Bencher) {
    let spec = paper_road();
    let profile = road::generate(spec, 1).unwrap();
    let dn = 1.0 / profile.period_m();
    let harmonics: Vec<(f64, f64)> = (1..profile.tracks[0].len() / 2)
        .map(|i| {
            let n = i as f64 * dn;
            let v = spec
                .spectrum
                .variance_between_m2(n - dn / 2.0, n + dn / 2.0);
            (n, (2.0 * v).sqrt())
        })
        .filter(|h| h.1 > 0.0)
        .collect();
    bencher.bench(|| {
        (0..2000)
            .map(|k| {
                let x = k as f64 * spec.step_m;
                harmonics
                    .iter()
                    .map(|(n, a)| a * (std::f64::consts::TAU * n * x + 0.3).cos())
                    .sum::<f64>()
            })
            .collect::<Vec<f64>>()
    });
}
