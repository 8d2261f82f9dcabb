//! FDD near two close modes against their closed-form shapes.
//!
//! Oracle: two uncoupled modes 4 % apart (2.00 and 2.08 Hz, 1 % damping: two half-power
//! bandwidths apart) with the first two discrete sine shapes on six channels, phi_j(i) =
//! sin(i j pi / 7), orthogonal (MAC 0), the lower one driven three times as hard (its s1 peak
//! nine times the other's), simulated exactly (`chain_oracle::simulate_modes`), 1200 s at 20 Hz,
//! 2 % sensor noise. The window FDD searches around 2.08 Hz (+-5 %) holds the 2.00 Hz peak, the
//! highest s1 there: the peak of s1 alone is the other mode's (MAC 0 with the shape asked for).
//! The mode's own peak is where a singular vector (s1 or, beside a stronger neighbour, s2)
//! matches the shape: its frequency within zeta f + df of the exact one, its MAC >= 0.95.

mod chain_oracle;
use chain_oracle::{Mode, simulate_modes};
use faer::c64;
use wvbi::oma::{self, FddParams, Record};

const CHANNELS: usize = 6;
const RATE_HZ: f64 = 20.0;
const ZETA: f64 = 0.01;

fn sine_shape(j: usize) -> Vec<f64> {
    (1..=CHANNELS)
        .map(|i| (i as f64 * j as f64 * std::f64::consts::PI / (CHANNELS + 1) as f64).sin())
        .collect()
}

fn complex(shape: &[f64]) -> Vec<c64> {
    shape.iter().map(|&v| c64::new(v, 0.0)).collect()
}

#[test]
fn fdd_finds_each_of_two_close_modes_at_its_own_peak() {
    let frequencies_hz = [2.00, 2.08];
    let modes: Vec<Mode> = (0..2)
        .map(|j| Mode {
            omega: std::f64::consts::TAU * frequencies_hz[j],
            zeta: ZETA,
            shape: sine_shape(j + 1),
            force_rms: if j == 0 { 3.0 } else { 1.0 },
        })
        .collect();
    assert!(oma::mac_real(&complex(&modes[0].shape), &modes[1].shape) < 1e-12);
    let samples = simulate_modes(&modes, RATE_HZ, 1200.0, 0.02, 27);
    let names = (1..=CHANNELS).map(|i| format!("s{i}")).collect();
    let record = Record::new(names, samples, RATE_HZ).unwrap();
    let spectrum = oma::fdd(&record, 1024).unwrap();
    let params = FddParams::default();
    for (j, m) in modes.iter().enumerate() {
        let f_exact = frequencies_hz[j];
        let shape = complex(&m.shape);
        let peak = oma::peak_near(&spectrum, f_exact, &shape, &params).expect("a peak");
        eprintln!(
            "mode {}: exact {f_exact} Hz, FDD {:.4} Hz, MAC {:.4}, s2/s1 {:.3}",
            j + 1,
            peak.frequency_hz,
            peak.mac,
            peak.second_ratio
        );
        assert!(
            (peak.frequency_hz - f_exact).abs() <= ZETA * f_exact + spectrum.df_hz,
            "mode {}: FDD at {} Hz, exact {f_exact} Hz",
            j + 1,
            peak.frequency_hz
        );
        assert!(peak.mac >= 0.95, "mode {}: MAC {}", j + 1, peak.mac);
        // The peak's shape is the exact one (not only the shape asked for).
        assert!(oma::mac_real(&peak.shape, &m.shape) >= 0.95);
    }
}
