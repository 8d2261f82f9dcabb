//! Operational modal analysis against a system with known modes: the chain of
//! `chain_oracle/mod.rs` (closed-form modes, Rayleigh damping, exact simulation of its response
//! to white noise, 2 % sensor noise).
//!
//! Tolerances (issue 27, oma.md section 6): frequency within 1 %, damping within 30 % (the
//! damping floor sd(zeta)/zeta ~ 1/sqrt(zeta omega T) is 8 % for mode 1 at 1200 s), MAC >= 0.95.
//! Measured (seed 27, 1200 s at 20 Hz, 2 % noise; `-- --nocapture` prints every seed):
//!
//! ```text
//! mode  f_exact  f_ssi   err %   zeta_exact  zeta_ssi  err %  MAC      f_fdd   MAC_fdd
//! 1     1.0000   0.9972  -0.278  0.0200      0.0197    -1.6   0.99999  0.9945  1.0000
//! 2     2.9190   2.9151  -0.135  0.0135      0.0152    +12.4  0.99998  2.9026  0.9998
//! 3     4.6015   4.5985  -0.065  0.0157      0.0151    -3.9   0.99995  4.6264  0.9999
//! 4     5.9112   5.9093  -0.032  0.0182      0.0178    -2.1   0.99992  5.8495  0.9994
//! 5     6.7420   6.7307  -0.168  0.0200      0.0193    -3.6   0.99957  6.8460  0.9990
//! ```

mod chain_oracle;
use chain_oracle::{MASSES, SAMPLE_RATE_HZ, chain, simulate};
use wvbi::oma::{self, OmaError, OmaParams, Record};

fn record(samples: Vec<Vec<f64>>) -> Record {
    let names = (1..=MASSES).map(|i| format!("mass_{i}")).collect();
    Record::new(names, samples, SAMPLE_RATE_HZ).unwrap()
}

fn params() -> OmaParams {
    OmaParams {
        max_frequency_hz: Some(9.0),
        ..OmaParams::new(0.8)
    }
}

/// Four seeds: the tolerances hold for each record, not for one lucky draw.
#[test]
fn the_chain_modes_come_back_within_the_physics_tolerances() {
    for seed in [27, 1, 2, 3] {
        eprintln!("seed {seed}");
        check_seed(seed);
    }
}

fn check_seed(seed: u64) {
    let c = chain();
    let r = record(simulate(&c, 1200.0, 0.02, seed));
    let started = std::time::Instant::now();
    let id = oma::identify(&r, &params()).unwrap();
    let seconds = started.elapsed().as_secs_f64();
    eprintln!(
        "identified in {seconds:.3} s: block rows {}, {} orders, FDD {} segments of df {:.4} Hz",
        id.block_rows,
        id.orders.len(),
        id.spectrum.segments,
        id.spectrum.df_hz
    );
    eprintln!(
        "mode  f_exact  f_ssi (sd)  err%  zeta_exact  zeta_ssi (sd)  err%  MAC  f_fdd  MAC_fdd"
    );
    let found: Vec<String> = id
        .modes
        .iter()
        .map(|m| format!("{:.4} Hz", m.ssi.frequency_hz))
        .collect();
    assert_eq!(id.modes.len(), MASSES, "modes found: {found:?}");
    for (j, m) in id.modes.iter().enumerate() {
        let f_exact = c.omegas[j] / std::f64::consts::TAU;
        let z_exact = c.zetas[j];
        let phi: Vec<f64> = c.shapes[j].clone();
        let mac = oma::mac_real(&m.ssi.shape, &phi);
        let fdd = m.fdd.as_ref().expect("an FDD peak near every mode");
        let f_err = (m.ssi.frequency_hz - f_exact) / f_exact;
        let z_err = (m.ssi.damping_ratio - z_exact) / z_exact;
        eprintln!(
            "{}  {:.4}  {:.4} ({:.4})  {:+.3}  {:.4}  {:.4} ({:.4})  {:+.1}  {:.5}  {:.4}  {:.4}",
            j + 1,
            f_exact,
            m.ssi.frequency_hz,
            m.ssi.frequency_sd_hz,
            100.0 * f_err,
            z_exact,
            m.ssi.damping_ratio,
            m.ssi.damping_ratio_sd,
            100.0 * z_err,
            mac,
            fdd.frequency_hz,
            fdd.mac
        );
        assert!(f_err.abs() < 0.01, "mode {}: frequency {f_err:+.4}", j + 1);
        assert!(z_err.abs() < 0.30, "mode {}: damping {z_err:+.3}", j + 1);
        assert!(mac >= 0.95, "mode {}: MAC {mac}", j + 1);
        // FDD: the peak of s_1 within the half-power half-width zeta f of the exact frequency
        // plus one line (the lines near the peak stay within 3 dB of it, and the Welch
        // estimate's scatter, 1/sqrt(segments) ~ 20 % here, is below 3 dB), its shape the
        // SSI one.
        assert!(
            (fdd.frequency_hz - f_exact).abs() <= z_exact * f_exact + id.spectrum.df_hz,
            "mode {}: FDD {} Hz",
            j + 1,
            fdd.frequency_hz
        );
        assert!(fdd.mac >= 0.95, "mode {}: FDD MAC {}", j + 1, fdd.mac);
    }
    // Same record, same bits.
    let again = oma::identify(&r, &params()).unwrap();
    assert_eq!(again, id);
}

#[test]
fn a_record_shorter_than_500_periods_of_the_lowest_mode_is_refused() {
    let c = chain();
    let r = record(simulate(&c, 300.0, 0.02, 1));
    let e = oma::identify(&r, &params()).unwrap_err();
    assert!(
        matches!(e, OmaError::TooShort { min_periods, periods, .. } if min_periods == 500.0 && (periods - 240.0).abs() < 1e-9),
        "{e}"
    );
    assert!(e.to_string().contains("625 s"), "{e}");
}
