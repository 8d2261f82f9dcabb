//! The stated safety criterion's numerics (src/signal/lowpass.rs, src/signal/ltr.rs): the
//! zero-phase low-pass against its formula on sinusoids, and the held level of |LTR| and the
//! lift-off events on records built by hand.

use std::f64::consts::PI;

use wvbi::signal::{
    LtrOptions, Side, Wheel, held_abs_max, hold_samples, lift_offs, load_transfer, lowpass_gain,
    lowpass_zero_phase,
};

/// A sinusoid through the filter: in the middle of a long record (the ends held, far from
/// them), the amplitude is the input's times |H|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi fc /
/// fs))^4) and the phase is zero (the output peaks where the input does).
#[test]
fn lowpass_gain_and_phase_on_sinusoids() {
    let (fs, fc) = (250.0, 2.0);
    for f in [0.2, 1.0, 2.0, 2.5, 5.0, 25.0] {
        // fs / f whole: the projection below spans whole periods.
        let n = (200.0 * fs) as usize;
        let x: Vec<f64> = (0..n)
            .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
            .collect();
        let y = lowpass_zero_phase(&x, fs, fc).unwrap();
        // Over whole periods in the middle: the projection on sin and cos.
        let period = (fs / f).round() as usize;
        let cycles = (40.0 * f).max(1.0) as usize;
        let start = n / 2 - (cycles * period) / 2;
        let (mut s, mut c) = (0.0, 0.0);
        for (i, yi) in y.iter().enumerate().skip(start).take(cycles * period) {
            let ph = 2.0 * PI * f * i as f64 / fs;
            s += yi * ph.sin();
            c += yi * ph.cos();
        }
        let m = (cycles * period) as f64 / 2.0;
        let (gain, quadrature) = (s / m, c / m);
        let want = lowpass_gain(f, fs, fc);
        eprintln!("f {f} Hz: gain {gain:.6e} (formula {want:.6e}), quadrature {quadrature:.1e}");
        assert!(
            (gain - want).abs() < 1e-6 + 1e-4 * want,
            "f {f}: {gain} vs {want}"
        );
        assert!(
            quadrature.abs() < 1e-6 + 1e-4 * want,
            "f {f}: phase {quadrature}"
        );
    }
    assert!((lowpass_gain(2.0, 250.0, 2.0) - 0.5).abs() < 1e-15);
}

/// A load step held for 1 s: a 2 Hz filter leaves the level, a short 20 ms spike is cut to a
/// small fraction, and a cut-off at or above the Nyquist frequency is refused.
#[test]
fn lowpass_removes_short_peaks_and_checks_the_cutoff() {
    let fs = 250.0;
    let mut x = vec![0.0; 2000];
    x[500..750].fill(1.0);
    x[1500..1505].fill(1.0);
    let y = lowpass_zero_phase(&x, fs, 2.0).unwrap();
    assert!((y[625] - 1.0).abs() < 0.03, "{}", y[625]);
    assert!(y[1502] < 0.1, "{}", y[1502]);
    assert!(lowpass_zero_phase(&x, fs, 125.0).is_err());
    assert!(lowpass_zero_phase(&x, fs, f64::NAN).is_err());
}

/// Two axles; the rear right (windward) wheel off between samples 4 and 7 (force 0): one event
/// with its start time and position; the held LTR at 1, 2, 3 samples by hand.
#[test]
fn lift_off_events_carry_their_position_and_the_held_level() {
    let fs = 10.0;
    let rl = [5.0, 5.0, 6.0, 8.0, 10.0, 10.0, 10.0, 8.0, 6.0, 5.0];
    let rr = [5.0, 5.0, 4.0, 2.0, 0.0, 0.0, 0.0, 2.0, 4.0, 5.0];
    let fl = [5.0; 10];
    let fr = [5.0; 10];
    let x: Vec<f64> = (0..10).map(|i| 100.0 + 2.0 * i as f64).collect();
    let wheels = [
        Wheel {
            name: "rear_left",
            axle: "rear",
            side: Side::Leeward,
            vertical_n: &rl,
        },
        Wheel {
            name: "rear_right",
            axle: "rear",
            side: Side::Windward,
            vertical_n: &rr,
        },
        Wheel {
            name: "front_left",
            axle: "front",
            side: Side::Leeward,
            vertical_n: &fl,
        },
        Wheel {
            name: "front_right",
            axle: "front",
            side: Side::Windward,
            vertical_n: &fr,
        },
    ];
    let out = load_transfer(&wheels, fs, 1.0, Some(&x), &LtrOptions::default()).unwrap();
    let rear = &out[0];
    assert_eq!(rear.lift_offs.len(), 1);
    let l = &rear.lift_offs[0];
    assert_eq!((l.start_index, l.end_index), (4, 7));
    assert!((l.start_time_s - 1.4).abs() < 1e-12 && (l.duration_s - 0.3).abs() < 1e-12);
    assert_eq!(l.start_x_m, Some(108.0));
    assert!(rear.ltr.iter().all(|v| v.abs() <= 1.0));
    // Rear LTR: 0 0 0.2 0.6 1 1 1 0.6 0.2 0.
    let all = [true; 10];
    assert_eq!(held_abs_max(&rear.ltr, &all, 3).map(|h| h.1), Some(4));
    assert!((held_abs_max(&rear.ltr, &all, 4).unwrap().0 - 0.6).abs() < 1e-12);
    assert!((held_abs_max(&rear.ltr, &all, 6).unwrap().0 - 0.2).abs() < 1e-12);
    // Only x <= 106 m (samples 0-3) judged.
    let zone: Vec<bool> = x.iter().map(|x| *x <= 106.0).collect();
    assert!((held_abs_max(&rear.ltr, &zone, 1).unwrap().0 - 0.6).abs() < 1e-12);
    assert_eq!(hold_samples(0.3, fs), 3);
    let again = lift_offs("rear_right", &rr, 0.0, fs, 1.0, None);
    assert_eq!(again[0].start_x_m, None);
}
