//! ISO 2631-1 weightings against the oracles of ../shared/reference/human-vibration.md section 1:
//! the analytic |W| against the 6-digit table, Table 3 of the standard at the nominal band
//! frequencies, an independent closed form of |W|^2 for the weightings the table does not cover,
//! and the biquad realisations (weighted rms of steady sines) at several sample rates.

use std::f64::consts::{PI, SQRT_2};
use wvbi::signal::{
    FilterDesign, Weighting, WeightingFilter, bin_power, rms, weight_in_frequency_domain,
    weighted_rms_from_power,
};

/// (f Hz, |Wk|, |Wd|, weighted rms of a 1 m/s2-peak sine under Wk, under Wd) [computed, 6 digits].
const TABLE: [(f64, f64, f64, f64, f64); 13] = [
    (0.5, 0.418246, 0.852821, 0.295744, 0.603035),
    (1.0, 0.482473, 1.011017, 0.341160, 0.714897),
    (2.0, 0.531411, 0.890243, 0.375764, 0.629497),
    (4.0, 0.967181, 0.511912, 0.683900, 0.361976),
    (5.0, 1.038826, 0.409135, 0.734561, 0.289302),
    (6.3, 1.054377, 0.323121, 0.745557, 0.228481),
    (8.0, 1.036366, 0.253125, 0.732822, 0.178987),
    (10.0, 0.988406, 0.201706, 0.698908, 0.142627),
    (16.0, 0.768699, 0.125408, 0.543552, 0.088677),
    (20.0, 0.635923, 0.100154, 0.449665, 0.070819),
    (31.5, 0.404751, 0.063242, 0.286202, 0.044719),
    (50.0, 0.245790, 0.038821, 0.173800, 0.027450),
    (80.0, 0.132372, 0.021060, 0.093601, 0.014892),
];

#[test]
fn analytic_magnitude_matches_the_six_digit_table() {
    // The table is rounded to 6 decimals: |error| <= 0.5e-6 (plus a hair for the rounding of
    // the rms column, itself |W|/sqrt2 rounded).
    let tol = 0.5e-6 + 1e-12;
    for (f, wk, wd, rk, rd) in TABLE {
        let mk = Weighting::Wk.magnitude(f);
        let md = Weighting::Wd.magnitude(f);
        assert!((mk - wk).abs() <= tol, "Wk {f} Hz: {mk} vs {wk}");
        assert!((md - wd).abs() <= tol, "Wd {f} Hz: {md} vs {wd}");
        assert!((mk / SQRT_2 - rk).abs() <= tol, "Wk rms {f} Hz");
        assert!((md / SQRT_2 - rd).abs() <= tol, "Wd rms {f} Hz");
    }
}

/// ISO 2631-1 Table 3 nominal frequencies and factors x 1000 [verified].
const NOMINAL_HZ: [f64; 37] = [
    0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0,
    5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0,
    200.0, 250.0, 315.0, 400.0,
];
const TABLE3_WK: [f64; 37] = [
    31.2, 48.6, 79.0, 121.0, 182.0, 263.0, 352.0, 418.0, 459.0, 477.0, 482.0, 484.0, 494.0, 531.0,
    631.0, 804.0, 967.0, 1039.0, 1054.0, 1036.0, 988.0, 902.0, 768.0, 636.0, 513.0, 405.0, 314.0,
    246.0, 186.0, 132.0, 88.7, 54.0, 28.5, 15.2, 7.9, 3.98, 1.95,
];
const TABLE3_WD: [f64; 37] = [
    62.4, 97.3, 158.0, 243.0, 365.0, 530.0, 713.0, 853.0, 944.0, 992.0, 1011.0, 1008.0, 968.0,
    890.0, 776.0, 642.0, 512.0, 409.0, 323.0, 253.0, 212.0, 161.0, 125.0, 100.0, 80.0, 63.2, 49.4,
    38.8, 29.5, 21.1, 14.1, 8.63, 4.55, 2.43, 1.26, 0.64, 0.31,
];

#[test]
fn table_3_factors_at_nominal_frequencies() {
    // The printed factors are |W| at the nominal frequency rounded to 3 figures: within 0.3 %
    // (sheet) -- except where the printed value carries fewer digits, where half a unit of its
    // last printed digit is the rounding bound (7.9, 0.64, 0.31): tolerance
    // max(0.3 %, 0.5 ulp-of-print / value).
    // Wd at 10 Hz is printed 212 but the formula gives 201.7 (a misprint in the standard, sheet
    // section 1): that cell is checked against the 6-digit table value 201.706 instead.
    let printed_ulp = |v: f64| -> f64 {
        // The digits the table prints: 3 significant figures, 4 for the values >= 1000 (1039,
        // 1054, ...), 2 for 7.9, 0.64 and 0.31.
        let digits = match v {
            7.9 | 0.64 | 0.31 => 2,
            v if v >= 1000.0 => 4,
            _ => 3,
        };
        10f64.powf(v.log10().floor() - (digits as f64 - 1.0))
    };
    for (i, &f) in NOMINAL_HZ.iter().enumerate() {
        for (w, table) in [(Weighting::Wk, &TABLE3_WK), (Weighting::Wd, &TABLE3_WD)] {
            let mut printed = table[i];
            if w == Weighting::Wd && f == 10.0 {
                assert_eq!(printed, 212.0);
                printed = 201.706;
            }
            let got = 1000.0 * w.magnitude(f);
            let tol = (0.003f64).max(0.5 * printed_ulp(printed) / printed);
            let rel = got / printed - 1.0;
            assert!(
                rel.abs() <= tol,
                "{w} {f} Hz: {got:.4} vs {printed} ({rel:+.4})"
            );
        }
    }
}

/// |H|^2 of each block in real arithmetic (independent of the complex evaluation in the
/// library): Butterworth band limits 1/(1 + (f1/f)^4), 1/(1 + (f/f2)^4); transition
/// (1 + (f/f3)^2) / ((1 - (f/f4)^2)^2 + (f/(Q4 f4))^2); step
/// (f5/f6)^4 ((1 - (f/f5)^2)^2 + (f/(Q5 f5))^2) / ((1 - (f/f6)^2)^2 + (f/(Q6 f6))^2).
fn closed_form(f: f64, f34q4: (f64, f64, f64), step: Option<(f64, f64, f64, f64)>) -> f64 {
    let (f1, f2) = (0.4, 100.0);
    let (f3, f4, q4) = f34q4;
    let mut h2 = 1.0 / (1.0 + (f1 / f).powi(4)) / (1.0 + (f / f2).powi(4));
    h2 *= (1.0 + (f / f3).powi(2)) / ((1.0 - (f / f4).powi(2)).powi(2) + (f / (q4 * f4)).powi(2));
    if let Some((f5, q5, f6, q6)) = step {
        h2 *= (f5 / f6).powi(4) * ((1.0 - (f / f5).powi(2)).powi(2) + (f / (q5 * f5)).powi(2))
            / ((1.0 - (f / f6).powi(2)).powi(2) + (f / (q6 * f6)).powi(2));
    }
    h2.sqrt()
}

/// (weighting, (f3, f4, Q4), optional (f5, Q5, f6, Q6), gain).
type Case = (
    Weighting,
    (f64, f64, f64),
    Option<(f64, f64, f64, f64)>,
    f64,
);

#[test]
fn every_weighting_matches_its_closed_form() {
    let cases: [Case; 5] = [
        (
            Weighting::Wk,
            (12.5, 12.5, 0.63),
            Some((2.37, 0.91, 3.35, 0.91)),
            1.0,
        ),
        (Weighting::Wd, (2.0, 2.0, 0.63), None, 1.0),
        (Weighting::Wc, (8.0, 8.0, 0.63), None, 1.0),
        (Weighting::We, (1.0, 1.0, 0.63), None, 1.0),
        (
            Weighting::Wb,
            (16.0, 16.0, 0.55),
            Some((2.5, 0.9, 4.0, 0.95)),
            1.024,
        ),
    ];
    for (w, t, s, gain) in cases {
        for i in 0..=60 {
            let f = 0.1 * 10f64.powf(i as f64 / 20.0); // 0.1 Hz .. 100 Hz
            let expect = gain * closed_form(f, t, s);
            let got = w.magnitude(f);
            assert!(
                (got / expect - 1.0).abs() < 1e-12,
                "{w} {f} Hz: {got} vs {expect}"
            );
        }
        assert_eq!(Weighting::from_name(&w.name().to_lowercase()), Some(w));
    }
}

/// Weighted rms of a steady unit-amplitude sine through the biquads: 12 s to settle (slowest
/// pole: the 0.4 Hz high-pass, decay rate 2 pi 0.4 / sqrt2 = 1.78 /s: e^-21 after 12 s), then
/// 20 s measured (an integer number of periods of every tested frequency).
fn filtered_sine_rms(filter: &WeightingFilter, f: f64) -> f64 {
    let fs = filter.sample_rate_hz;
    let settle = (12.0 * fs) as usize;
    let n = settle + (20.0 * fs) as usize;
    let mut x: Vec<f64> = (0..n)
        .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
        .collect();
    filter.apply(&mut x);
    rms(&x[settle..])
}

#[test]
fn biquads_weight_sines_within_half_a_percent_below_30_hz_at_1_khz() {
    // Acceptance: within 0.5 % below 30 Hz at fs = 1 kHz; we state 1 % up to 80 Hz (measured
    // error of the matched design: <= 0.09 % to 31.5 Hz, 0.8 % at 80 Hz; the pre-warped bilinear:
    // 0.23 % to 31.5 Hz, 1.4 % at 80 Hz).
    for design in [FilterDesign::Matched, FilterDesign::Bilinear] {
        for w in [Weighting::Wk, Weighting::Wd] {
            let filter = WeightingFilter::new(&w.params(), 1000.0, design).unwrap();
            for (f, _, _, rk, rd) in TABLE {
                let expect = if w == Weighting::Wk { rk } else { rd };
                let got = filtered_sine_rms(&filter, f);
                let rel = got / expect - 1.0;
                let tol = match (f < 30.0, design) {
                    (true, _) => 0.005,
                    (false, FilterDesign::Matched) => 0.01,
                    (false, FilterDesign::Bilinear) => 0.015,
                };
                assert!(rel.abs() <= tol, "{w} {design:?} {f} Hz: {rel:+.5}");
            }
        }
    }
}

#[test]
fn matched_biquads_at_lower_sample_rates() {
    // The accuracy that holds for the matched design (default), stated in the weighting docs:
    //   fs = 512 Hz: 0.5 % to 31.5 Hz, 3 % to 80 Hz;
    //   fs = 200 Hz: 1 % to 20 Hz (0.1 fs), 2.5 % at 31.5 Hz;
    //   fs = 100 Hz: 1.1 % to 10 Hz (0.1 fs), 5 % at 20 Hz.
    // Above 0.1 fs use weight_in_frequency_domain (exact) or run the filter at >= 512 Hz.
    let bounds: [(f64, &[(f64, f64)]); 3] = [
        (512.0, &[(31.5, 0.005), (80.0, 0.03)]),
        (200.0, &[(20.0, 0.01), (31.5, 0.025)]),
        (100.0, &[(10.0, 0.011), (20.0, 0.05)]),
    ];
    for (fs, limits) in bounds {
        for w in [Weighting::Wk, Weighting::Wd] {
            let filter = WeightingFilter::standard(w, fs).unwrap();
            for (f, _, _, rk, rd) in TABLE {
                let Some(&(_, tol)) = limits.iter().find(|(upto, _)| f <= *upto) else {
                    continue;
                };
                let expect = if w == Weighting::Wk { rk } else { rd };
                let rel = filtered_sine_rms(&filter, f) / expect - 1.0;
                assert!(rel.abs() <= tol, "{w} fs {fs} {f} Hz: {rel:+.5}");
            }
        }
    }
}

#[test]
fn other_weightings_as_biquads_at_1_khz() {
    // Wc, We, Wb have no table; their analytic |W| is checked above. The filters must follow
    // it within 0.5 % below 30 Hz like Wk, Wd (same block structure).
    for w in [Weighting::Wc, Weighting::We, Weighting::Wb] {
        let filter = WeightingFilter::standard(w, 1000.0).unwrap();
        for f in [0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 25.0] {
            let rel = filtered_sine_rms(&filter, f) / (w.magnitude(f) / SQRT_2) - 1.0;
            assert!(rel.abs() <= 0.005, "{w} {f} Hz: {rel:+.5}");
        }
    }
}

#[test]
fn frequency_domain_weighting_is_exact_for_periodic_records() {
    // A sine with an integer number of periods in the record lies on one FFT bin; multiplying
    // that bin by W(f) gives exactly |W(f)| sin(2 pi f t + arg W): rms |W|/sqrt2 to rounding
    // (1e-9), at any sample rate, even at 80 Hz with fs = 200 Hz.
    for fs in [1000.0, 200.0] {
        let n = (20.0 * fs) as usize; // 20 s: an integer number of periods of every f
        for (f, _, _, rk, _) in TABLE {
            let x: Vec<f64> = (0..n)
                .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
                .collect();
            let y = weight_in_frequency_domain(&Weighting::Wk.params(), &x, fs).unwrap();
            let exact = Weighting::Wk.magnitude(f) / SQRT_2;
            assert!((rms(&y) / exact - 1.0).abs() < 1e-9, "fs {fs} {f} Hz");
            assert!((rk / exact - 1.0).abs() < 2e-6);
            let power = bin_power(&x);
            let from_power =
                weighted_rms_from_power(&Weighting::Wk.params(), &power, fs / n as f64);
            assert!(
                (from_power / exact - 1.0).abs() < 1e-9,
                "fs {fs} {f} Hz from power"
            );
        }
    }
}

#[test]
fn bad_sample_rates_are_errors() {
    for fs in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(WeightingFilter::standard(Weighting::Wk, fs).is_err());
        assert!(weight_in_frequency_domain(&Weighting::Wk.params(), &[1.0], fs).is_err());
    }
}
