//! Road profiles against ISO 8608 targets (reference/truck-and-road.md section 4): each track's
//! PSD against G_d, the cross-spectrum against rho G_d, the rms against the band integral
//! (8 mm for class B over 0.01-10 cycle/m), determinism and independence of seeds.
//!
//! **Sampling theory.** Over one period the profile's DFT gives each harmonic exactly: track 1
//! carries the cell variance V_i exactly (deterministic amplitude, random phase). Track 2's
//! harmonic is a [rho e^(i theta) + s e^(i phi)], s = sqrt(1 - rho^2), theta and phi independent
//! uniform, so with D = theta - phi uniform:
//! - its power is V (1 + 2 rho s cos D): mean V, variance 2 rho^2 s^2 V^2;
//! - the co-spectrum with track 1 is V (rho + s cos D): mean rho V, variance s^2 V^2 / 2.
//!
//! Band sums of independent harmonics have the summed variances; the tests allow 4.5 stds.

use realfft::RealFftPlanner;
use wvbi::config::SourceFile;
use wvbi::excitation::road::{self, RoadProfile};
use wvbi::excitation::road_config::RoadConfig;
use wvbi::excitation::{RoadSpec, RoadSpectrum, TrackCoherence};

const SIGMAS: f64 = 4.5;

fn paper_road() -> RoadSpec {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/road/example.toml");
    let mut spec = RoadConfig::from_source(&SourceFile::read(path).unwrap())
        .unwrap()
        .spec;
    spec.contact_length_m = None;
    spec
}

/// Per harmonic i (bin i of the period): (n_i, power of track 1, of track 2, co-spectrum), each in
/// variance units (the variance of a cosine of amplitude a is a^2 / 2).
fn harmonics(profile: &RoadProfile) -> Vec<(f64, f64, f64, f64)> {
    let nx = profile.tracks[0].len();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(nx);
    let spectra: Vec<_> = profile
        .tracks
        .iter()
        .map(|t| {
            let mut x = t.clone();
            let mut out = fft.make_output_vec();
            fft.process(&mut x, &mut out).unwrap();
            out
        })
        .collect();
    let dn = 1.0 / profile.period_m();
    // A cosine a cos(.) gives |X| = a N / 2: variance a^2 / 2 = 2 |X|^2 / N^2.
    let k = 2.0 / (nx as f64 * nx as f64);
    (1..(nx - 1) / 2 + 1)
        .map(|i| {
            let (a, b) = (spectra[0][i], spectra[1][i]);
            (
                i as f64 * dn,
                k * a.norm_sqr(),
                k * b.norm_sqr(),
                k * (a * b.conj()).re,
            )
        })
        .collect()
}

/// Track 1: exactly the cell variance at every harmonic (to rounding), and the cell variance is
/// G_d(n_i) dn within the midpoint-rule error w (w + 1) / 24 (dn / n)^2 (1 + (dn / n)^2) for cells
/// inside the band (for w = 2 the cell average is exactly 1 / (1 - (dn / 2n)^2) times the centre
/// value, which this bounds).
#[test]
fn track_one_psd_is_g_d() {
    let spec = paper_road();
    let profile = road::generate(&spec, 1).unwrap();
    let dn = 1.0 / profile.period_m();
    let s = &spec.spectrum;
    let total = s.band_variance_m2();
    let mut inside = 0;
    for (n, p1, _, _) in harmonics(&profile) {
        let cell = s.variance_between_m2(n - dn / 2.0, n + dn / 2.0);
        assert!(
            (p1 - cell).abs() < 1e-10 * total,
            "n = {n}: {p1} vs cell {cell}"
        );
        if n - dn / 2.0 >= s.band_cpm[0] && n + dn / 2.0 <= s.band_cpm[1] {
            inside += 1;
            let w = s.waviness;
            let tol = w * (w + 1.0) / 24.0 * (dn / n).powi(2) * (1.0 + (dn / n).powi(2)) + 1e-9;
            let point = s.psd_m3(n) * dn;
            assert!(
                (cell / point - 1.0).abs() < tol,
                "n = {n}: {cell} vs {point}"
            );
        }
    }
    assert!(inside > 1000);
}

/// Track 2's PSD and the cross-spectrum over octave bands, against G_d and rho G_d.
#[test]
fn track_two_psd_and_cross_spectrum_match_the_targets() {
    let spec = paper_road();
    let profile = road::generate(&spec, 2).unwrap();
    let h = harmonics(&profile);
    let mut lo = spec.spectrum.band_cpm[0];
    while lo < spec.spectrum.band_cpm[1] {
        let hi = (2.0 * lo).min(spec.spectrum.band_cpm[1]);
        let band: Vec<_> = h.iter().filter(|x| x.0 >= lo && x.0 < hi).collect();
        let (mut v, mut p2, mut co, mut rho_v, mut var_p2, mut var_co) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for &&(n, p1, q, c) in &band {
            let rho = spec.coherence.coherency(n, spec.track_spacing_m);
            let s2 = 1.0 - rho * rho;
            v += p1;
            p2 += q;
            co += c;
            rho_v += rho * p1;
            var_p2 += 2.0 * rho * rho * s2 * p1 * p1;
            var_co += s2 * p1 * p1 / 2.0;
        }
        assert!(
            (p2 - v).abs() <= SIGMAS * var_p2.sqrt() + 1e-12 * v,
            "track 2, band {lo}-{hi}: {p2} vs {v} (sd {})",
            var_p2.sqrt()
        );
        assert!(
            (co - rho_v).abs() <= SIGMAS * var_co.sqrt() + 1e-12 * v,
            "cross, band {lo}-{hi}: {co} vs {rho_v} (sd {})",
            var_co.sqrt()
        );
        lo = hi;
    }
}

/// rms: track 1 is exactly the band integral (7.996 mm for class B, 0.01-10 cycle/m); track 2
/// within 4.5 stds of its sum of harmonic powers (see the module doc).
#[test]
fn rms_matches_the_band_integral() {
    let spec = paper_road();
    let profile = road::generate(&spec, 3).unwrap();
    let target = spec.spectrum.band_variance_m2();
    assert!((target.sqrt() - 0.007_996).abs() < 1e-6);
    let var = |t: &[f64]| t.iter().map(|v| v * v).sum::<f64>() / t.len() as f64;
    assert!((var(&profile.tracks[0]) - target).abs() < 1e-10 * target);
    let sd: f64 = harmonics(&profile)
        .iter()
        .map(|&(n, p1, _, _)| {
            let rho = spec.coherence.coherency(n, spec.track_spacing_m);
            2.0 * rho * rho * (1.0 - rho * rho) * p1 * p1
        })
        .sum::<f64>()
        .sqrt();
    let v2 = var(&profile.tracks[1]);
    assert!(
        (v2 - target).abs() < SIGMAS * sd,
        "{v2} vs {target} (sd {sd})"
    );
}

/// Same seed, same bytes; different seeds uncorrelated: the correlation of two track-1 profiles
/// is sum V_i cos(D_i) / sum V_i with D_i uniform, std sqrt(sum V_i^2 / 2) / sum V_i.
#[test]
fn determinism_and_independent_seeds() {
    let spec = paper_road();
    let a = road::generate(&spec, 4).unwrap();
    let again = road::generate(&spec, 4).unwrap();
    let bits =
        |p: &RoadProfile| -> Vec<u64> { p.tracks.iter().flatten().map(|v| v.to_bits()).collect() };
    assert_eq!(bits(&a), bits(&again));
    let b = road::generate(&spec, 5).unwrap();
    let (x, y) = (&a.tracks[0], &b.tracks[0]);
    let r = x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>()
        / (x.iter().map(|p| p * p).sum::<f64>() * y.iter().map(|q| q * q).sum::<f64>()).sqrt();
    let h = harmonics(&a);
    let total: f64 = h.iter().map(|x| x.1).sum();
    let sd = (h.iter().map(|x| x.1 * x.1).sum::<f64>() / 2.0).sqrt() / total;
    assert!(r.abs() < SIGMAS * sd, "r = {r} (sd {sd})");
}

/// A user coherence table gives the tabulated cross-spectrum too (rho = 0.5 everywhere: the
/// co-spectrum is half the PSD in every band, within the sampling std).
#[test]
fn table_coherence_is_reproduced() {
    let mut spec = paper_road();
    spec.coherence = TrackCoherence::Table {
        wavenumber_cpm: vec![0.01, 10.0],
        coherency: vec![0.5, 0.5],
    };
    spec.spectrum = RoadSpectrum {
        waviness: 2.5,
        ..spec.spectrum
    };
    let profile = road::generate(&spec, 6).unwrap();
    let h = harmonics(&profile);
    let co: f64 = h.iter().map(|x| x.3).sum();
    let v: f64 = h.iter().map(|x| x.1).sum();
    let sd = (h.iter().map(|x| 0.75 * x.1 * x.1 / 2.0).sum::<f64>()).sqrt();
    assert!(
        (co - 0.5 * v).abs() < SIGMAS * sd,
        "{co} vs {} (sd {sd})",
        0.5 * v
    );
}
