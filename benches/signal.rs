//! Throughput of the analysis kernels on a run log of realistic size: 100 sidewalk points x 2
//! axes sampled at 1 kHz for 15 s (200 signals x 15,000 f64 = 24 MB), plus two seat signals.
//! Baseline in the same process: summing the same samples (one pass over the same bytes).
//! Report: MB/s (divan's bytes counter) and the ratio to the baseline.

use divan::Bencher;
use divan::counter::BytesCount;
use std::f64::consts::PI;
use std::hint::black_box;
use wvbi::signal::{
    ComfortMetrics, ComfortOptions, Weighting, WeightingFilter, abs_max, band_rms_fft,
    peak_envelope_frames, third_octave_bands,
};

const FS_HZ: f64 = 1000.0;
const SAMPLES: usize = 15_000;
const SIGNALS: usize = 200;

fn main() {
    divan::main();
}

/// Deterministic multi-tone signals, one Vec per signal.
fn signals() -> Vec<Vec<f64>> {
    (0..SIGNALS)
        .map(|s| {
            (0..SAMPLES)
                .map(|i| {
                    let t = i as f64 / FS_HZ;
                    (2.0 * PI * (1.0 + 0.01 * s as f64) * t).sin()
                        + 0.3 * (2.0 * PI * 7.3 * t).sin()
                        + 0.05 * (2.0 * PI * 63.0 * t + s as f64).sin()
                })
                .collect()
        })
        .collect()
}

fn bytes() -> BytesCount {
    BytesCount::new(SIGNALS * SAMPLES * 8)
}

#[divan::bench]
fn baseline_sum(bencher: Bencher) {
    let x = signals();
    bencher
        .counter(bytes())
        .bench(|| x.iter().map(|s| s.iter().sum::<f64>()).sum::<f64>());
}

/// Weights every signal with Wk (copy into one reused buffer, filter in place) and folds a
/// metric of the weighted record.
fn bench_weighted(bencher: Bencher, metric: fn(&[f64]) -> f64) {
    let x = signals();
    let filter = WeightingFilter::standard(Weighting::Wk, FS_HZ).unwrap();
    let mut buf = vec![0.0; SAMPLES];
    bencher.counter(bytes()).bench_local(|| {
        let mut acc = 0.0;
        for s in &x {
            buf.copy_from_slice(s);
            filter.apply(&mut buf);
            acc += metric(&buf);
        }
        acc
    });
}

#[divan::bench]
fn weighted_rms_wk(bencher: Bencher) {
    bench_weighted(bencher, wvbi::signal::rms);
}

/// Weighting + rms + MTVV (exponential) + VDV + crest factor per signal.
#[divan::bench]
fn comfort_metrics_wk(bencher: Bencher) {
    bench_weighted(bencher, |w| {
        ComfortMetrics::compute(w, FS_HZ, &ComfortOptions::default())
            .unwrap()
            .mtvv_mps2
    });
}

#[divan::bench]
fn third_octave_fft(bencher: Bencher) {
    let x = signals();
    let bands = third_octave_bands(0.5, 100.0).unwrap();
    bencher.counter(bytes()).bench(|| {
        x.iter()
            .map(|s| band_rms_fft(s, FS_HZ, &bands).unwrap()[10])
            .sum::<f64>()
    });
}

#[divan::bench]
fn peaks(bencher: Bencher) {
    let x = signals();
    bencher.counter(bytes()).bench(|| {
        x.iter()
            .map(|s| abs_max(s, FS_HZ, 0.0).unwrap().abs_value)
            .sum::<f64>()
    });
}

#[divan::bench]
fn peak_envelope_time_major(bencher: Bencher) {
    let x = signals();
    let frames: Vec<f64> = (0..SAMPLES)
        .flat_map(|t| x.iter().map(move |s| s[t]))
        .collect();
    bencher
        .counter(bytes())
        .bench(|| peak_envelope_frames(black_box(&frames), SIGNALS, FS_HZ, 0.0).unwrap()[0]);
}

/// The analysis stage's signal part per run: every signal weighted (rms), its third-octave
/// band rms and its peak. (Real runs weight only the seat signals; this is the upper bound.)
#[divan::bench]
fn analysis_stage(bencher: Bencher) {
    let x = signals();
    let bands = third_octave_bands(0.5, 100.0).unwrap();
    let filter = WeightingFilter::standard(Weighting::Wk, FS_HZ).unwrap();
    let mut buf = vec![0.0; SAMPLES];
    bencher.counter(bytes()).bench_local(|| {
        let mut acc = 0.0;
        for s in &x {
            acc += band_rms_fft(s, FS_HZ, &bands).unwrap()[10];
            acc += abs_max(s, FS_HZ, 0.0).unwrap().abs_value;
            buf.copy_from_slice(s);
            filter.apply(&mut buf);
            acc += wvbi::signal::rms(&buf);
        }
        acc
    });
}

/// The realistic mix of one run: the 200 deck signals get third-octave band rms and a peak; two
/// seat signals (the first two, for the bytes) also get the full comfort metrics under Wk.
#[divan::bench]
fn analysis_stage_realistic(bencher: Bencher) {
    let x = signals();
    let bands = third_octave_bands(0.5, 100.0).unwrap();
    let wk = Weighting::Wk.params();
    bencher.counter(bytes()).bench(|| {
        let mut acc = 0.0;
        for s in &x {
            acc += band_rms_fft(s, FS_HZ, &bands).unwrap()[10];
            acc += abs_max(s, FS_HZ, 0.0).unwrap().abs_value;
        }
        for s in &x[..2] {
            acc += wvbi::signal::comfort_metrics(s, FS_HZ, &wk, &ComfortOptions::default())
                .unwrap()
                .vdv_mps175;
        }
        acc
    });
}
