//! Statistical tests of the generated wind field on the benchmark case `data/wind/line53.toml`
//! (53 points 10 m apart at 50 m, 30 m/s, 2^14 steps of 0.1 s), against the target spectra and
//! coherence, with tolerances from sampling theory (reference/wind.md section 5).
//!
//! **Sampling theory used below.** The field at a point is a zero-mean, (asymptotically)
//! Gaussian, periodic process of N samples whose mean is exactly zero (DC = 0). Its target
//! autocorrelation over the period is rho_n = sum_m S(f_m) df cos(2 pi m n / N) / sigma^2 (computed
//! exactly from the target spectrum by an inverse FFT). For a Gaussian process, with the Isserlis
//! moments E[x^2 y^2] = 1 + 2 rho^2, E[x^3 y^3] = 9 rho + 6 rho^3, E[x^4 y^4] = 9 + 72 rho^2 +
//! 24 rho^4 (unit variance), and sum_n rho_n = 0 (no DC):
//! - var(s^2) / sigma^4 = (2/N) sum_n rho_n^2, so the relative std of the sample sigma is
//!   sqrt(sum rho^2 / (2N)) (the sheet's rule sqrt(T_I / (2T)) is about 1.3 times this);
//! - var(skewness) = (6/N) sum_n rho_n^3;
//! - var(excess kurtosis) = (24/N) sum_n rho_n^4 (the delta-method terms in rho^2 cancel);
//! - the sample correlation of two independent such series: var(r) = (1/N) sum_n rho_n^2.
//!
//! Per-node checks use 4.5 of these standard deviations: with 159 nodes and a few statistics, the
//! chance that any one of them fails for a correct generator is below 1e-3.

use std::sync::OnceLock;

use realfft::RealFftPlanner;
use realfft::num_complex::Complex64;
use wvbi::config::SourceFile;
use wvbi::excitation::veers::{self, TimeGrid};
use wvbi::excitation::wind_config::WindConfig;
use wvbi::excitation::{Component, LineInterpolator, WindField, WindSpec};

const SIGMAS: f64 = 4.5;

fn config() -> &'static WindConfig {
    static CFG: OnceLock<WindConfig> = OnceLock::new();
    CFG.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/wind/line53.toml");
        WindConfig::from_source(&SourceFile::read(path).unwrap()).unwrap()
    })
}

fn field(seed: u64) -> &'static WindField {
    static ONE: OnceLock<WindField> = OnceLock::new();
    static TWO: OnceLock<WindField> = OnceLock::new();
    let cell = if seed == 1 { &ONE } else { &TWO };
    cell.get_or_init(|| veers::generate(&config().spec, seed).unwrap())
}

/// The target autocorrelation rho_n over the period (exact for the band-limited spectrum).
fn autocorrelation(spec: &WindSpec, c: Component, j: usize) -> Vec<f64> {
    let grid = spec.grid;
    let fft = RealFftPlanner::<f64>::new().plan_fft_inverse(grid.steps);
    let mut input = fft.make_input_vec();
    let df = grid.freq_step_hz();
    for (m, x) in input
        .iter_mut()
        .enumerate()
        .take(grid.freq_count + 1)
        .skip(1)
    {
        *x = Complex64::new(spec.psd(c, j, grid.freq_hz(m)) * df / 2.0, 0.0);
    }
    let mut out = vec![0.0; grid.steps];
    fft.process(&mut input, &mut out).unwrap();
    let var = out[0];
    out.iter().map(|v| v / var).collect()
}

fn power_sum(rho: &[f64], p: i32) -> f64 {
    rho.iter().map(|r| r.powi(p)).sum()
}

#[test]
fn mean_sigma_skewness_and_kurtosis_per_node() {
    let spec = &config().spec;
    let field = field(1);
    let n = spec.grid.steps as f64;
    for c in Component::ALL {
        // The spectra are the same at every node of this line: one autocorrelation.
        let rho = autocorrelation(spec, c, 0);
        let sd_sigma = (power_sum(&rho, 2) / (2.0 * n)).sqrt();
        let sd_skew = (6.0 * power_sum(&rho, 3) / n).sqrt();
        let sd_kurt = (24.0 * power_sum(&rho, 4) / n).sqrt();
        for j in 0..spec.point_count() {
            let x = field.series(c, j);
            let target = spec.band_variance(c, j).sqrt();
            let mean = x.iter().sum::<f64>() / n;
            assert!(mean.abs() < 1e-12 * target, "{c} {j}: mean {mean}");
            let m2 = x.iter().map(|v| v * v).sum::<f64>() / n;
            let m3 = x.iter().map(|v| v * v * v).sum::<f64>() / n;
            let m4 = x.iter().map(|v| (v * v) * (v * v)).sum::<f64>() / n;
            let sigma = m2.sqrt();
            assert!(
                (sigma / target - 1.0).abs() < SIGMAS * sd_sigma,
                "{c} node {j}: sigma {sigma} vs band-limited {target} (sd {sd_sigma})"
            );
            let skew = m3 / m2.powf(1.5);
            let kurt = m4 / (m2 * m2) - 3.0;
            assert!(
                skew.abs() < SIGMAS * sd_skew,
                "{c} {j}: skewness {skew} (sd {sd_skew})"
            );
            assert!(
                kurt.abs() < SIGMAS * sd_kurt,
                "{c} {j}: kurtosis {kurt} (sd {sd_kurt})"
            );
        }
    }
}

#[test]
fn different_seeds_are_uncorrelated() {
    let spec = &config().spec;
    let (a, b) = (field(1), field(2));
    let n = spec.grid.steps as f64;
    for c in Component::ALL {
        let sd = (power_sum(&autocorrelation(spec, c, 0), 2) / n).sqrt();
        for j in 0..spec.point_count() {
            let (x, y) = (a.series(c, j), b.series(c, j));
            let xy: f64 = x.iter().zip(y).map(|(p, q)| p * q).sum();
            let xx: f64 = x.iter().map(|p| p * p).sum();
            let yy: f64 = y.iter().map(|q| q * q).sum();
            let r = xy / (xx * yy).sqrt();
            assert!(r.abs() < SIGMAS * sd, "{c} node {j}: r = {r} (sd {sd})");
        }
    }
}

/// Welch estimates: Hann window, segments of `SEG` samples, 50 % overlap; the one-sided PSD and
/// the cross-spectra of each series from the same segments.
const SEG: usize = 1024;

struct Welch {
    /// Per series: segment spectra, `segments * (SEG / 2 + 1)`.
    spectra: Vec<Vec<Complex64>>,
    segments: usize,
    scale: f64,
}

fn welch(field: &WindField, c: Component) -> Welch {
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(SEG);
    let window: Vec<f64> = (0..SEG)
        .map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / SEG as f64).cos())
        .collect();
    let steps = field.grid.steps;
    let segments = (steps - SEG) / (SEG / 2) + 1;
    let fs = 1.0 / field.grid.dt_s;
    let scale = 2.0 / (fs * window.iter().map(|w| w * w).sum::<f64>());
    let spectra = (0..field.point_count())
        .map(|j| {
            let x = field.series(c, j);
            let mut out = Vec::with_capacity(segments * (SEG / 2 + 1));
            for s in 0..segments {
                let mut buf: Vec<f64> = x[s * SEG / 2..s * SEG / 2 + SEG]
                    .iter()
                    .zip(&window)
                    .map(|(v, w)| v * w)
                    .collect();
                let mut spec = fft.make_output_vec();
                fft.process(&mut buf, &mut spec).unwrap();
                out.extend(spec);
            }
            out
        })
        .collect();
    Welch {
        spectra,
        segments,
        scale,
    }
}

impl Welch {
    /// The cross-spectrum estimate of series j and k at bin b.
    fn cross(&self, j: usize, k: usize, b: usize) -> Complex64 {
        let w = SEG / 2 + 1;
        let mut s = Complex64::new(0.0, 0.0);
        for seg in 0..self.segments {
            s += self.spectra[j][seg * w + b] * self.spectra[k][seg * w + b].conj();
        }
        s * (self.scale / self.segments as f64)
    }
}

/// Band medians of the Welch PSD over the target, pooled over the nodes, within 5 %.
///
/// Sampling: one Welch value has about nu = 2 K / (1 + 2 c^2) degrees of freedom (K segments,
/// c = 0.167 the Hann 50 %-overlap correlation; Welch 1967), relative std sqrt(2 / nu). Pooled
/// over the bins of a band (adjacent Hann bins correlated: effective count / 1.5) and the nodes
/// (effective count N^2 / sum_jk Coh_jk^2 at the band's centre), the median has std
/// 1.2533 sqrt(2 / nu) / sqrt(n_eff), plus a chi-square median bias of at most -2 / (3 nu) = -1.2 %
/// (less here: the random-phase amplitudes make Welch values over the whole period less dispersed
/// than chi-square). The test asserts that 4 such stds fit within the 5 % in every band it tests:
/// octaves from 0.2 Hz to 4.5 Hz. Below 0.2 Hz one 1638 s sample of this strongly coherent line
/// has a band-median std of 1.8-2.2 % (0.1-0.2 Hz), too much for a 5 % claim.
#[test]
fn welch_psd_band_medians_within_five_percent() {
    let spec = &config().spec;
    let field = field(1);
    let df = 1.0 / (SEG as f64 * spec.grid.dt_s);
    let n = spec.point_count();
    for c in Component::ALL {
        let w = welch(field, c);
        let nu = 2.0 * w.segments as f64 / (1.0 + 2.0 * 0.167f64.powi(2));
        let mut lo: f64 = 0.2;
        while lo < 4.5 {
            let hi = (2.0 * lo).min(4.5);
            let bins: Vec<usize> = (1..SEG / 2)
                .filter(|&b| b as f64 * df >= lo && (b as f64 * df) < hi)
                .collect();
            let mut ratios = Vec::new();
            for j in 0..n {
                for &b in &bins {
                    let f = b as f64 * df;
                    ratios.push(w.cross(j, j, b).re / spec.psd(c, j, f));
                }
            }
            ratios.sort_by(f64::total_cmp);
            let median = ratios[ratios.len() / 2];
            let fc = (lo * hi).sqrt();
            let coh2: f64 = (0..n)
                .flat_map(|j| (0..n).map(move |k| (j, k)))
                .map(|(j, k)| {
                    spec.coherence
                        .coherence(
                            c,
                            fc,
                            spec.points_m[j],
                            spec.points_m[k],
                            spec.mean_speed_mps[j],
                            spec.mean_speed_mps[k],
                        )
                        .powi(2)
                })
                .sum();
            let n_eff = (bins.len() as f64 / 1.5).max(1.0) * (n * n) as f64 / coh2;
            let sd = 1.2533 * (2.0 / nu).sqrt() / n_eff.sqrt();
            assert!(
                4.0 * sd <= 0.05,
                "{c} band {lo}-{hi} Hz: sd {sd} too large to test"
            );
            assert!(
                (median - 1.0).abs() <= 0.05,
                "{c} band {lo:.3}-{hi:.3} Hz: median PSD ratio {median} (sd {sd})"
            );
            lo = hi;
        }
    }
}

/// Pair-averaged co-coherence at 10 m and 50 m against exp(-f C d / U), within 0.05 where the
/// target exceeds 0.2 (and f >= 3 / T_segment), averaged over groups of 4 Welch bins.
///
/// Sampling: one pair's co-coherence from K = 31 segments has std about (1 - gamma^2) /
/// sqrt(K_eff), K_eff about 29 with Hann overlap: <= 0.18; averaged over the 52 (or 48) pairs
/// along the line (neighbouring pairs share points: effective count about a third) and 4 bins
/// (about 2.7 effective), the std is <= 0.18 / sqrt(17 * 2.7) = 0.027, so 0.05 is about 2 stds at
/// the weakest targets and 5 or more where the target is above 0.5. The estimator's upward bias
/// where the true value is small is why the target floor is 0.2.
#[test]
fn pair_averaged_co_coherence_at_10_and_50_m() {
    let spec = &config().spec;
    let field = field(1);
    let df = 1.0 / (SEG as f64 * spec.grid.dt_s);
    let n = spec.point_count();
    let speed = spec.mean_speed_mps[0];
    for c in Component::ALL {
        let w = welch(field, c);
        let across = spec.coherence.decay[c.index()][1];
        for lag in [1usize, 5] {
            let d = 10.0 * lag as f64;
            let mut tested = 0;
            for group in (3..SEG / 2).collect::<Vec<_>>().chunks_exact(4) {
                let mut est = 0.0;
                let mut target = 0.0;
                for &b in group {
                    let f = b as f64 * df;
                    target += (-f * across * d / speed).exp() / 4.0;
                    let mut s = 0.0;
                    for j in 0..n - lag {
                        let k = j + lag;
                        let cross = w.cross(j, k, b).re;
                        s += cross / (w.cross(j, j, b).re * w.cross(k, k, b).re).sqrt();
                    }
                    est += s / (n - lag) as f64 / 4.0;
                }
                if target > 0.2 {
                    tested += 1;
                    assert!(
                        (est - target).abs() <= 0.05,
                        "{c} d = {d} m, bins {group:?}: co-coherence {est} vs {target}"
                    );
                }
            }
            assert!(tested >= 1, "{c} d = {d}: nothing tested");
        }
    }
}

/// The moving-point interpolation loses variance: mid-way between neighbours the expected
/// variance is sigma^2 (1 + rho) / 2 with rho the band-limited zero-lag correlation
/// sum S Coh df / sum S df (exact, from the target). The sheet: rho about 0.71 for u at 10 m,
/// 30 m/s (a 7 % loss in sigma). The realised ratio var(mid) / mean var(ends), averaged over the
/// 52 neighbour pairs, is checked against (1 + rho) / 2 within 3 single-pair stds: the sample
/// correlation of N samples has std (1 - rho^2) sqrt(sum rho_n^2 / N), the ratio half of it.
#[test]
fn interpolation_variance_loss_mid_way() {
    let spec = &config().spec;
    let field = field(1);
    let grid: TimeGrid = spec.grid;
    let df = grid.freq_step_hz();
    let c = Component::U;
    let (num, den) = (1..=grid.freq_count).fold((0.0, 0.0), |(a, b), m| {
        let f = grid.freq_hz(m);
        let s = spec.psd(c, 0, f) * df;
        let coh = spec.coherence.coherence(
            c,
            f,
            spec.points_m[0],
            spec.points_m[1],
            spec.mean_speed_mps[0],
            spec.mean_speed_mps[1],
        );
        (a + s * coh, b + s)
    });
    let rho = num / den;
    assert!((rho - 0.71).abs() < 0.01, "rho = {rho}, sheet about 0.71");
    // rho = 0.715 loses 7.5 % of sigma mid-way (the sheet rounds this to "a 7 % loss").
    let expected = (1.0 + rho) / 2.0;

    let along = LineInterpolator::along_x(field, 0.0, 50.0, 1e-9).unwrap();
    let n = grid.steps;
    let var = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
    let mut mean_ratio = 0.0;
    for j in 0..spec.point_count() - 1 {
        let station = 10.0 * j as f64 + 5.0;
        let mid: Vec<f64> = (0..n)
            .map(|s| along.at_step(field, c, station, s))
            .collect();
        let ends = 0.5 * (var(field.series(c, j)) + var(field.series(c, j + 1)));
        mean_ratio += var(&mid) / ends / (spec.point_count() - 1) as f64;
    }
    let sd =
        0.5 * (1.0 - rho * rho) * (power_sum(&autocorrelation(spec, c, 0), 2) / n as f64).sqrt();
    assert!(
        (mean_ratio - expected).abs() < 3.0 * sd,
        "interpolated variance ratio {mean_ratio}, expected {expected} (sd {sd})"
    );
}
