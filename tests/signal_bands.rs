//! One-third-octave bands (human-vibration.md section 3) and limit curves (sections 4, 5).

// The sheet's 6-digit oracle values are written out on purpose (0.707107 is the sheet's figure).
#![allow(clippy::approx_constant)]

use std::f64::consts::PI;
use wvbi::signal::{
    Band, DEFAULT_FILTER_BANK_ORDER, FilterBank, LimitCurve, PeakLimits, Status, band_rms_fft,
    bin_power, compare_with_limit, third_octave_bands,
};

#[test]
fn band_centres_edges_and_nominal_labels() {
    let bands = third_octave_bands(0.1, 100.0).unwrap();
    let labels: Vec<String> = bands.iter().map(|b| b.nominal_label()).collect();
    let expect = [
        "0.1", "0.125", "0.16", "0.2", "0.25", "0.315", "0.4", "0.5", "0.63", "0.8", "1", "1.25",
        "1.6", "2", "2.5", "3.15", "4", "5", "6.3", "8", "10", "12.5", "16", "20", "25", "31.5",
        "40", "50", "63", "80", "100",
    ];
    assert_eq!(labels, expect);
    for (b, x) in bands.iter().zip(-10..) {
        assert_eq!(b.index, x);
        assert!((b.center_hz / 10f64.powf(x as f64 / 10.0) - 1.0).abs() < 1e-15);
        // Base-10 edges: f_m 10^(+-1/20); the nominal label within 3 % of the exact centre.
        assert!((b.upper_hz / b.lower_hz - 10f64.powf(0.1)).abs() < 1e-12);
        assert!((b.lower_hz * b.upper_hz).sqrt() / b.center_hz - 1.0 < 1e-15);
        assert!((b.nominal_hz / b.center_hz - 1.0).abs() < 0.03);
    }
    for w in bands.windows(2) {
        assert!((w[0].upper_hz / w[1].lower_hz - 1.0).abs() < 1e-14);
    }
    assert_eq!(Band::from_index(-11).nominal_label(), "0.08");
    assert_eq!(Band::from_index(26).nominal_label(), "400");
    assert!(third_octave_bands(10.0, 1.0).is_err());
}

/// The cross-check signal: fs = 512 Hz, T = 64 s, tones 1, 4, 10, 31.5 Hz with amplitudes
/// 1, 0.5, 0.25, 0.125 (all on FFT bins: df = 1/64 Hz).
fn four_tone() -> (Vec<f64>, f64) {
    let fs = 512.0;
    let n = 64 * 512;
    let tones = [(1.0, 1.0), (4.0, 0.5), (10.0, 0.25), (31.5, 0.125)];
    let x = (0..n)
        .map(|i| {
            let t = i as f64 / fs;
            tones
                .iter()
                .map(|(f, a)| a * (2.0 * PI * f * t).sin())
                .sum()
        })
        .collect();
    (x, fs)
}

/// The bands (ISO 2631 numbers) holding the four tones, the tone amplitudes, and the sheet's
/// band rms (a/sqrt2 to 6 digits).
const TONE_BANDS: [(i32, f64, f64); 4] = [
    (0, 1.0, 0.707107),
    (6, 0.5, 0.353553),
    (10, 0.25, 0.176777),
    (15, 0.125, 0.088388),
];

#[test]
fn four_tone_band_rms_by_fft_is_exact() {
    // Each tone lies on a bin, so its band sums exactly a^2/2; all other bins hold rounding
    // only. Oracle: the sheet's values (6 digits) and a/sqrt2 to 1e-9.
    let (x, fs) = four_tone();
    let bands = third_octave_bands(0.5, 100.0).unwrap();
    let rms = band_rms_fft(&x, fs, &bands).unwrap();
    for (b, r) in bands.iter().zip(&rms) {
        match TONE_BANDS.iter().find(|t| t.0 == b.index) {
            Some((_, amplitude, sheet)) => {
                let exact = amplitude / 2f64.sqrt();
                assert!((r - exact).abs() < 1e-9, "band {}: {r}", b.nominal_label());
                assert!((r - sheet).abs() < 5e-7);
            }
            None => assert!(*r < 1e-9, "band {}: {r}", b.nominal_label()),
        }
    }
}

#[test]
fn band_powers_add_up_to_the_mean_square() {
    // Parseval: the bands from 0.001 Hz (below df) to 251 Hz (past Nyquist) partition the bins
    // k >= 1, so sum of band ms + DC power = mean(x^2), to rounding.
    let fs = 512.0;
    let mut state = 12345u64;
    let x: Vec<f64> = (0..5000)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.3
        })
        .collect();
    let bands = third_octave_bands(0.001, 256.0).unwrap();
    let rms = band_rms_fft(&x, fs, &bands).unwrap();
    let total: f64 = rms.iter().map(|r| r * r).sum::<f64>() + bin_power(&x)[0];
    let ms = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
    assert!((total / ms - 1.0).abs() < 1e-12, "{total} vs {ms}");
}

#[test]
fn filter_bank_is_class_1_at_mid_band_and_minus_3_db_at_the_edges() {
    // Design oracle: pre-warped edges are the digital -3 dB points of a Butterworth band-pass
    // (|H| = 1/sqrt2 exactly there); the top is maximally flat, so |H(f_m)| is within the class-1
    // mid-band tolerance of +-0.4 dB.
    let fs = 1000.0;
    let bands = third_octave_bands(0.5, 80.0).unwrap();
    let bank = FilterBank::new(&bands, fs, DEFAULT_FILTER_BANK_ORDER).unwrap();
    for (b, f) in bands.iter().zip(&bank.filters) {
        for edge in [b.lower_hz, b.upper_hz] {
            let g = f.response(edge, fs).norm();
            assert!(
                (g - 0.5f64.sqrt()).abs() < 1e-8,
                "{} edge {edge}: {g}",
                b.nominal_label()
            );
        }
        let mid_db = 20.0 * f.response(b.center_hz, fs).norm().log10();
        assert!(mid_db.abs() < 0.4, "{}: {mid_db} dB", b.nominal_label());
    }
    assert!(FilterBank::new(&bands, 100.0, 4).is_err()); // 80 Hz band above 0.45 fs
}

#[test]
fn four_tone_band_rms_by_filter_bank_within_class_1() {
    // Steady state: discard 30 s (slowest band, 1 Hz: pole decay rate sin(pi/8) B/2 with
    // B = 2 pi (f_u - f_l) = 1.455 rad/s, so 0.28 /s: amplitude e^-8.4 after 30 s).
    // Tone bands within the class-1 mid-band tolerance, +-0.4 dB; the nearest neighbours of a
    // tone see it through the filter skirt: order-4 Butterworth at one band spacing,
    // Omega = (2^(1/3) - 2^(-1/3)) / (10^0.05 - 10^-0.05) = 2.0, |H|^2 = 1/(1 + 2^8): -24 dB; the
    // sheet quotes -20 to -30 dB, so neighbours must be below -20 dB of the tone.
    let (x, fs) = four_tone();
    let bands = third_octave_bands(0.5, 50.0).unwrap();
    let bank = FilterBank::new(&bands, fs, DEFAULT_FILTER_BANK_ORDER).unwrap();
    let rms = bank.band_rms(&x, 30.0).unwrap();
    for (index, _, sheet) in TONE_BANDS {
        let at = |i: i32| rms[bands.iter().position(|b| b.index == i).unwrap()];
        let db = 20.0 * (at(index) / sheet).log10();
        assert!(db.abs() <= 0.4, "band {index}: {db:+.3} dB");
        for n in [index - 1, index + 1] {
            if TONE_BANDS.iter().all(|t| t.0 != n) {
                let leak = 20.0 * (at(n) / sheet).log10();
                assert!(leak < -20.0, "neighbour {n} of {index}: {leak:.1} dB");
            }
        }
    }
    // Whole record from rest: the start-up transient costs energy in the narrow low bands; the
    // sheet reports 0.3-0.4 dB low at 1 Hz. Bound: low by at most 0.4 dB (class 1) + the
    // transient's share, about (group delay ~ 3.6 s) / 64 s = 5.6 % of the energy, 0.25 dB.
    let whole = bank.band_rms(&x, 0.0).unwrap();
    let one_hz = whole[bands.iter().position(|b| b.index == 0).unwrap()];
    let db = 20.0 * (one_hz / 0.707107).log10();
    assert!(
        (-0.65..0.0).contains(&db),
        "1 Hz band over the whole record: {db:+.3} dB"
    );
}

fn limit(file: &str) -> LimitCurve {
    let path = format!("{}/data/limits/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    LimitCurve::parse_csv(file, &text).unwrap()
}

#[test]
fn limit_files_reproduce_their_defining_formulas() {
    // Oracle: the curve shapes of human-vibration.md sections 4 and 5 (recalled, so the files
    // are the only place the numbers live; these formulas test the files, not the code).
    // Log-log interpolation between break points reproduces power-law pieces to rounding.
    let fdp_v = limit("iso2631_1978_fdp_1min_vertical.csv");
    let fdp_l = limit("iso2631_1978_fdp_1min_lateral.csv");
    let rc_v = limit("iso2631_1978_reduced_comfort_1min_vertical.csv");
    let rc_l = limit("iso2631_1978_reduced_comfort_1min_lateral.csv");
    let base_v = limit("iso2631_2_base_vertical.csv");
    let base_l = limit("iso2631_2_base_lateral.csv");
    for c in [&fdp_v, &fdp_l, &rc_v, &rc_l, &base_v, &base_l] {
        assert_eq!(c.status, Status::Recalled, "{}", c.name);
        assert!(c.source.contains("ISO 2631"), "{}", c.name);
    }
    let a48 = 2.8;
    let a12 = 2.0;
    for b in third_octave_bands(1.0, 80.0).unwrap() {
        let f = b.center_hz;
        let v = if f < 4.0 {
            a48 * (4.0 / f).sqrt()
        } else if f <= 8.0 {
            a48
        } else {
            a48 * f / 8.0
        };
        let l = if f <= 2.0 { a12 } else { a12 * f / 2.0 };
        let rel = |got: Option<f64>, want: f64| (got.unwrap() / want - 1.0).abs();
        assert!(rel(fdp_v.at(f), v) < 1e-12, "FDP vertical {f}");
        assert!(rel(fdp_l.at(f), l) < 1e-12, "FDP lateral {f}");
        // 7 significant figures in the file: 1e-6.
        assert!(
            rel(rc_v.at(f), v / 3.15) < 1e-6,
            "reduced comfort vertical {f}"
        );
        assert!(
            rel(rc_l.at(f), l / 3.15) < 1e-6,
            "reduced comfort lateral {f}"
        );
        let bv = if f < 4.0 {
            0.01 / f.sqrt()
        } else if f <= 8.0 {
            0.005
        } else {
            0.000625 * f
        };
        let bl = if f <= 2.0 { 0.00357 } else { 0.001786 * f };
        assert!(rel(base_v.at(f), bv) < 1e-12, "base vertical {f}");
        assert!(rel(base_l.at(f), bl) < 6e-4, "base lateral {f}"); // the file's stated 0.06 %
    }
    // The sheet's reading of the paper's 1-minute curves.
    assert!((fdp_v.at(1.0).unwrap() - 5.6).abs() < 1e-12);
    assert!((fdp_v.at(80.0).unwrap() - 28.0).abs() < 1e-12);
    assert!((fdp_l.at(80.0).unwrap() - 80.0).abs() < 1e-12);
    // Outside the curve: no limit.
    assert_eq!(fdp_v.at(0.8), None);
    assert_eq!(fdp_v.at(100.0), None);
    // Irwin-style curves: a multiple of the base curve.
    let irwin = base_v.scaled(2.0);
    assert!((irwin.at(5.0).unwrap() - 0.01).abs() < 1e-15);
    assert_eq!(irwin.name, "iso2631_2_base_vertical.csvx2");
}

#[test]
fn band_rms_against_a_limit_curve() {
    let fdp_v = limit("iso2631_1978_fdp_1min_vertical.csv");
    let bands = third_octave_bands(0.8, 6.3).unwrap();
    let rms: Vec<f64> = vec![1.4; bands.len()];
    let cmp = compare_with_limit(&rms, &bands, &fdp_v);
    // 0.8 Hz is below the curve's range: no limit; at 5 Hz (inside 4-8 Hz): 1.4 / 2.8.
    assert_eq!(cmp[0].limit_mps2, None);
    assert_eq!(cmp[0].ratio, None);
    let five = bands.iter().position(|b| b.index == 7).unwrap();
    assert!((cmp[five].ratio.unwrap() - 0.5).abs() < 1e-12);
}

#[test]
fn deck_peak_limits() {
    let path = format!(
        "{}/data/limits/deck_peak_limits.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let p = PeakLimits::parse_csv(
        "deck_peak_limits.csv",
        &std::fs::read_to_string(path).unwrap(),
    )
    .unwrap();
    // Paper: a_lim = 0.5 sqrt(f0) = 0.80 m/s2 for f0 = 2.586 Hz; lateral 0.8 m/s2.
    assert!((p.limit_mps2("vertical", 2.586).unwrap() - 0.5 * 2.586f64.sqrt()).abs() < 1e-15);
    assert!((p.limit_mps2("vertical", 2.586).unwrap() - 0.80).abs() < 0.005);
    assert_eq!(p.limit_mps2("lateral", 1.3), Some(0.8));
    assert_eq!(p.limit_mps2("longitudinal", 1.0), None);
}

#[test]
fn malformed_limit_files_name_file_line_and_expectation() {
    let ok_head = "# source: test; status: computed\nfreq_hz,accel_mps2\n";
    let cases = [
        ("freq_hz,accel_mps2\n1,2\n2,3\n", ":1:", "source"),
        (
            "# source: x; status: guessed\nfreq_hz,accel_mps2\n1,2\n2,3\n",
            ":1:",
            "status",
        ),
        (&*format!("{ok_head}1,2\n2,abc\n"), ":4:", "accel_mps2"),
        (&*format!("{ok_head}1,2\n1,3\n"), ":4:", "increasing"),
        (&*format!("{ok_head}1,2\n"), ":0:", "at least 2"),
        (&*format!("{ok_head}1,2,3\n2,3\n"), ":3:", "2 fields"),
        (&*format!("{ok_head}1,-2\n2,3\n"), ":3:", "positive"),
        (
            "# source: x; status: paper\nfreq,accel\n1,2\n2,3\n",
            ":2:",
            "column header",
        ),
    ];
    for (text, line, word) in cases {
        let e = LimitCurve::parse_csv("bad.csv", text)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("bad.csv") && e.contains(line) && e.contains(word),
            "{e}"
        );
    }
    // Metadata values may contain ';' and ':' (only a known key after ';' starts a new field).
    let c = LimitCurve::parse_csv(
        "ok.csv",
        "# source: A; B: c; status: verified; quantity: rms\nfreq_hz,accel_mps2\n1,1\n2,2\n",
    )
    .unwrap();
    assert_eq!(c.source, "A; B: c");
    assert_eq!(c.quantity.as_deref(), Some("rms"));
}
