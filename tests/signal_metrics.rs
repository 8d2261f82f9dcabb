//! ISO 2631-1 clause 6 metrics against the sine oracles of human-vibration.md section 2.

// The sheet's 6-digit oracle values are written out on purpose (0.707107 is the sheet's figure).
#![allow(clippy::approx_constant)]

use std::f64::consts::PI;
use wvbi::signal::{
    ComfortClass, ComfortMetrics, ComfortOptions, Integration, SignalError, Weighting,
    WeightingFilter, crest_factor, mtvv, rms, running_rms, vdv,
};

fn sine(f: f64, fs: f64, duration_s: f64) -> Vec<f64> {
    let n = (duration_s * fs).round() as usize;
    (0..n)
        .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
        .collect()
}

#[test]
fn rms_crest_factor_and_vdv_of_a_sine() {
    // A unit sine over whole periods, sampled at fs = 1 kHz: the sample sums of sin^2 and sin^4
    // are exactly N/2 and 3N/8 (their harmonics 2f, 4f are below Nyquist and sum to zero over
    // whole periods), so rms = 1/sqrt2 and VDV = (3T/8)^(1/4) to rounding; a sample falls on
    // the crest (t = 0.25 s), so max|x| = 1 and the crest factor is sqrt2.
    let (fs, t) = (1000.0, 60.0);
    let x = sine(1.0, fs, t);
    assert!((rms(&x) - 0.707107).abs() < 5e-7);
    assert!((rms(&x) - 0.5f64.sqrt()).abs() < 1e-12);
    assert!((crest_factor(&x).unwrap() - 2f64.sqrt()).abs() < 1e-12);
    let v = vdv(&x, fs).unwrap();
    assert!((v - (3.0 * t / 8.0).powf(0.25)).abs() < 1e-12);
    assert!((v - 2.177939).abs() < 5e-7, "{v}");
}

#[test]
fn mtvv_exponential_steady_state() {
    // Oracle: the steady-state maximum of the exponential running mean square of sin^2(w t) is
    // 1/2 + 1/(2 sqrt(1 + (2 w tau)^2)); the sheet's values: 0.734618 (1 Hz), 0.712711 (5 Hz),
    // tau = 1 s, and 0.876650 (1 Hz, tau = 0.125 s).
    // Tolerance 2e-5 on the rms, derived: (a) the start-up transient decays as exp(-t/tau):
    // after 40 tau it is e^-40; (b) the discrete recursion ms = d ms + (1-d) x^2, d = e^-(dt/tau),
    // has |H|^2 = 1/(1 + (2 w tau)^2 (1 + O(eps^2 + theta^2))), eps = dt/tau <= 8e-3,
    // theta = 2 w dt <= 0.063: relative error of the oscillating part <= 4e-4, times its
    // amplitude 1/(2 sqrt(1 + (2 w tau)^2)) <= 0.063: <= 2.5e-5 in ms, ~1.7e-5 in rms;
    // (c) sampling the maximum misses it by <= amplitude (1 - cos(theta/2)) < 1e-5;
    // (d) the 6-digit rounding of the oracle, 5e-7.
    let fs = 1000.0;
    for (f, tau, sheet) in [
        (1.0, 1.0, 0.734618),
        (5.0, 1.0, 0.712711),
        (1.0, 0.125, 0.876650),
    ] {
        let w = 2.0 * PI * f;
        let formula = (0.5 + 0.5 / (1.0 + (2.0 * w * tau).powi(2)).sqrt()).sqrt();
        assert!(
            (formula - sheet).abs() < 5e-7,
            "formula {formula} vs sheet {sheet}"
        );
        let x = sine(f, fs, 40.0 * tau + 2.0);
        let r = running_rms(&x, fs, tau, Integration::Exponential).unwrap();
        let settle = (40.0 * tau * fs) as usize;
        let steady = r[settle..].iter().fold(0.0f64, |m, v| m.max(*v));
        assert!(
            (steady - sheet).abs() < 2e-5,
            "{f} Hz tau {tau}: {steady} vs {sheet}"
        );
        // MTVV over the whole record is the same maximum (the start-up never exceeds it).
        let m = mtvv(&x, fs, tau, Integration::Exponential).unwrap();
        assert!((m - steady).abs() < 1e-12);
        if (f, tau) == (1.0, 1.0) {
            // The sheet's ratio MTVV / a_w = 1.038906 (same 2e-5 bound, scaled by sqrt2).
            assert!((m / 0.5f64.sqrt() - 1.038906).abs() < 3e-5);
        }
    }
}

#[test]
fn mtvv_linear_window() {
    // Oracle (derived): the mean of sin^2 over N consecutive samples of phase step a = 2 pi f/fs
    // is 1/2 - cos(2 phi0 + (N-1) a) sin(N a) / (2 N sin a); its maximum over the start phase is
    // 1/2 + |sin(N a)| / (2 N sin a) (-> 1/2 + |sin(w tau)|/(2 w tau) as fs -> inf). The
    // window start moves by one sample, so the cosine is sampled with step 2a and its maximum
    // is missed by at most (1 - cos a) of the oscillating amplitude: < 2e-6 here.
    let (fs, tau) = (1000.0, 1.0);
    for f in [0.75, 1.0, 1.3, 5.0] {
        let x = sine(f, fs, 10.0);
        let n = 1000.0;
        let a = 2.0 * PI * f / fs;
        let max_ms = 0.5 + (n * a).sin().abs() / (2.0 * n * a.sin());
        let m = mtvv(&x, fs, tau, Integration::Linear).unwrap();
        assert!(
            (m * m - max_ms).abs() < 2e-6,
            "{f} Hz: {} vs {max_ms}",
            m * m
        );
        let r = running_rms(&x, fs, tau, Integration::Linear).unwrap();
        assert_eq!(r.len(), x.len() - 1000 + 1);
    }
    // Too short a record for one window is an error, not a panic.
    assert!(matches!(
        running_rms(&[0.0; 10], fs, tau, Integration::Linear),
        Err(SignalError::TooShort { .. })
    ));
}

#[test]
fn comfort_class_thresholds() {
    // Lower-bound convention (ISO 2631-1 Annex C): 0.315 / 0.5 / 0.8 / 1.25 / 2.0 m/s2.
    let cases = [
        (0.0, ComfortClass::NotUncomfortable),
        (0.3149, ComfortClass::NotUncomfortable),
        (0.315, ComfortClass::ALittleUncomfortable),
        (0.4999, ComfortClass::ALittleUncomfortable),
        (0.5, ComfortClass::FairlyUncomfortable),
        (0.8, ComfortClass::Uncomfortable),
        (1.2499, ComfortClass::Uncomfortable),
        (1.25, ComfortClass::VeryUncomfortable),
        (2.0, ComfortClass::ExtremelyUncomfortable),
        (50.0, ComfortClass::ExtremelyUncomfortable),
    ];
    for (a, c) in cases {
        assert_eq!(ComfortClass::from_weighted_rms(a).unwrap(), c, "{a}");
    }
    assert!(ComfortClass::from_weighted_rms(f64::NAN).is_err());
    assert!(ComfortClass::from_weighted_rms(-1.0).is_err());
    assert_eq!(
        ComfortClass::FairlyUncomfortable.label(),
        "fairly uncomfortable"
    );
}

#[test]
fn comfort_metrics_of_a_weighted_sine() {
    // A 4 Hz unit sine through Wk at 1 kHz: weighted rms 0.683900 (table) within the filter's
    // 0.5 %; crest factor sqrt2 within the same (the weighted sine is sampled near its crest:
    // 250 samples per period, max miss 1 - cos(pi/250) = 8e-5); a steady sine needs no
    // additional methods (MTVV/a_w = 1.0079 at 4 Hz, VDV ratio (3/8)^(1/4) sqrt2 = 1.107,
    // crest sqrt2).
    let fs = 1000.0;
    let mut x = sine(4.0, fs, 32.0);
    WeightingFilter::standard(Weighting::Wk, fs)
        .unwrap()
        .apply(&mut x);
    let steady = &x[12_000..];
    let m = ComfortMetrics::compute(steady, fs, &ComfortOptions::default()).unwrap();
    assert!((m.weighted_rms_mps2 / 0.683900 - 1.0).abs() < 0.005);
    assert!((m.crest_factor / 2f64.sqrt() - 1.0).abs() < 0.005);
    assert_eq!(m.comfort_class, ComfortClass::FairlyUncomfortable);
    assert!(!m.additional_methods_advised);
    assert!((m.duration_s - 20.0).abs() < 1e-12);

    // A single shock in silence: crest factor sqrt(N) > 9: additional methods advised.
    let mut shock = vec![0.0; 10_000];
    shock[5000] = 1.0;
    let m = ComfortMetrics::compute(&shock, fs, &ComfortOptions::default()).unwrap();
    assert!((m.crest_factor - 100.0).abs() < 1e-9);
    assert!(m.additional_methods_advised);
}

#[test]
fn non_finite_and_empty_records_are_errors() {
    let mut x = vec![0.1; 100];
    x[42] = f64::NAN;
    let err = ComfortMetrics::compute(&x, 100.0, &ComfortOptions::default()).unwrap_err();
    assert!(
        matches!(err, SignalError::NonFinite { index: 42, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("sample 42"));
    assert!(ComfortMetrics::compute(&[], 100.0, &ComfortOptions::default()).is_err());
    assert!(crest_factor(&[0.0; 4]).is_err());
    assert!(running_rms(&x, 100.0, 0.0, Integration::Exponential).is_err());
}

#[test]
fn every_record_function_names_the_first_non_finite_sample() {
    use wvbi::signal::{
        Weighting, Window, amplitude_spectrum, band_rms_fft, third_octave_bands,
        weight_in_frequency_domain, welch_psd,
    };
    let mut x = vec![0.5; 64];
    x[9] = f64::INFINITY;
    let bands = third_octave_bands(1.0, 10.0).unwrap();
    let is_nine = |e: SignalError| matches!(e, SignalError::NonFinite { index: 9, .. });
    assert!(is_nine(band_rms_fft(&x, 100.0, &bands).unwrap_err()));
    assert!(is_nine(
        amplitude_spectrum(&x, 100.0, Window::Hann).unwrap_err()
    ));
    assert!(is_nine(welch_psd(&x, 100.0, 16).unwrap_err()));
    assert!(is_nine(
        weight_in_frequency_domain(&Weighting::Wd.params(), &x, 100.0).unwrap_err()
    ));
    assert!(is_nine(vdv(&x, 100.0).unwrap_err()));
    assert!(is_nine(crest_factor(&x).unwrap_err()));
    assert!(is_nine(
        mtvv(&x, 100.0, 1.0, Integration::Exponential).unwrap_err()
    ));
}

#[test]
fn comfort_metrics_in_one_call_with_either_realisation() {
    // Raw 6.3 Hz unit sine over 20 s (126 periods: periodic record), Wk: a_w = 0.745557
    // (table). Frequency domain: exact (1e-6, the table's rounding). Biquads: the filter's
    // 0.5 % plus the start from rest, a transient of finite energy whose share of the mean
    // square falls as 1/T (it decays with the 0.4 Hz high-pass, rate 1.78 /s); allowance 0.3 %
    // at T = 20 s (about 0.1 % is seen).
    use wvbi::signal::{FilterDesign, Realisation, comfort_metrics};
    let fs = 1000.0;
    let x = sine(6.3, fs, 20.0);
    let wk = Weighting::Wk.params();
    let fd = ComfortOptions {
        realisation: Realisation::FrequencyDomain,
        ..ComfortOptions::default()
    };
    let m = comfort_metrics(&x, fs, &wk, &fd).unwrap();
    assert!((m.weighted_rms_mps2 - 0.745557).abs() < 1e-6);
    for design in [FilterDesign::Matched, FilterDesign::Bilinear] {
        let opts = ComfortOptions {
            realisation: Realisation::Biquads(design),
            ..ComfortOptions::default()
        };
        let m = comfort_metrics(&x, fs, &wk, &opts).unwrap();
        assert!(
            (m.weighted_rms_mps2 / 0.745557 - 1.0).abs() < 0.008,
            "{design:?}"
        );
    }
}
