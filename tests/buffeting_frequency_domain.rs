//! The deck's buffeting response computed independently in the frequency domain against the
//! time-domain run (issue 25 part 4): it tells a solver defect from an input assumption.
//!
//! The run: the Wild Bridge in the turbulent wind alone (the truck parked off the deck), after a
//! spin-up long enough for the start to be forgotten, one period of the wind field logged. The
//! frequency-domain solution takes the same inputs and nothing of the integration: the modes
//! the modal solver keeps, their Rayleigh damping, the aeroelastic matrices projected on them
//! (quasi-steady: C_ae, K_ae of eqs. 12c-d), and the buffeting force of each wind sample (eq.
//! 12b, the same wind field, which is periodic). Its Fourier coefficients, with the factor
//! sinc^2(f dt_w) of the linear interpolation between the field's samples that the integration
//! applies, go through the modal receptance
//! [-omega^2 I + i omega (C - C_ae) + (Lambda - K_ae)]^-1 (all modes coupled) to the deck's
//! acceleration at C1, the steady periodic response, evaluated at the log's instants.
//!
//! Davenport's method proper (the target spectra and coherence instead of one realisation)
//! would compare a mean over seeds within the sampling error; with one realisation solved
//! exactly the comparison is sample by sample, and the only difference left is the HHT-alpha
//! scheme's own error at dt = 1 ms (period error and algorithmic damping of order
//! (omega dt)^2 and |alpha| omega dt / 2: below 0.2 % of the damping at 1 Hz) and the transient
//! of the start, decayed by exp(-zeta omega S) over the spin-up S.

use std::f64::consts::{PI, TAU};
use std::path::Path;

use nalgebra::{Complex, DMatrix, DVector};
use rustfft::FftPlanner;
use wvbi::excitation::Component;
use wvbi::log::LogReader;
use wvbi::model::modal::{self, ModalParams};
use wvbi::pipeline::{self, Override, Pipeline};
use wvbi::simulate::prepare::RunModel;

const SPIN_UP_S: f64 = 150.0;

fn c64(re: f64, im: f64) -> Complex<f64> {
    Complex::new(re, im)
}

#[test]
fn the_time_domain_deck_response_is_the_frequency_domain_solution() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("parked");
    // One period of the default wind field (1024 frequencies up to 12 Hz: 1 / df = 85.33 s).
    let sets: Vec<String> = vec![
        "sweep.basic_wind_speed_mps=[25.0]".into(),
        "sweep.vehicle_speed_kmh=[0.0]".into(),
        "baseline.no_wind=false".into(),
        "simulation.contact=\"guided\"".into(),
        "analysis.safety.zone=\"path\"".into(),
        format!("simulation.spin_up_s={SPIN_UP_S:.1}"),
        "simulation.duration_s=60.0".into(),
    ];
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let p = Pipeline::read(Path::new("pipelines/quick.toml"), &overrides).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["run", "pipelines/quick.toml", "--out"])
        .arg(&out)
        .args(sets.iter().flat_map(|s| ["--set", s.as_str()]))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan = pipeline::plan(&p).unwrap();
    let config = &plan.runs[0].config;
    let log = LogReader::open(
        out.join("logs")
            .join(format!("{}.mcap", plan.runs[0].run_id)),
    )
    .unwrap();
    let data = log.read_channel("/bridge/control/acceleration").unwrap();
    let times_s: Vec<f64> = data
        .time_ns
        .iter()
        .map(|t| (t - data.time_ns[0]) as f64 * 1e-9)
        .collect();
    let logged = [
        data.series("vertical", 0).unwrap(),
        data.series("lateral", 0).unwrap(),
    ];

    // The same inputs, solved in the frequency domain.
    let run = RunModel::new(config).unwrap();
    let wind = run.wind.as_ref().unwrap();
    let request = config.simulation.mode_request().unwrap();
    let modes = modal::solve(&run.model, request, ModalParams::default(), |i| {
        run.model.dof_name(&run.bridge, i)
    })
    .unwrap();
    let (n, m) = (modes.shapes.nrows(), modes.shapes.ncols());
    let phi = DMatrix::from_fn(n, m, |i, j| modes.shapes[(i, j)]);
    let project = |matrix: &wvbi::model::assembly::SparseMatrix| -> DMatrix<f64> {
        // Phi^T A Phi from A's columns.
        let mut a_phi = DMatrix::<f64>::zeros(n, m);
        for col in 0..matrix.ncols() {
            for (r, v) in matrix
                .row_idx_of_col_raw(col)
                .iter()
                .zip(matrix.val_of_col(col))
            {
                for j in 0..m {
                    a_phi[(*r, j)] += v * phi[(col, j)];
                }
            }
        }
        phi.transpose() * a_phi
    };
    let (c_ae, k_ae) = (project(wind.aero.damping()), project(wind.aero.stiffness()));
    let damping = &run.bridge.damping;
    // The modal forces of every wind sample.
    let grid = &wind.field.grid;
    let points = wind.points.len();
    let mut force = vec![0.0; n];
    let per_sample: Vec<DVector<f64>> = (0..grid.steps)
        .map(|k| {
            let at = |c: Component| -> Vec<f64> {
                (0..points).map(|p| wind.field.series(c, p)[k]).collect()
            };
            force.fill(0.0);
            wind.aero
                .add_buffeting_force(&at(Component::U), &at(Component::W), &mut force);
            phi.tr_mul(&DVector::from_column_slice(&force))
        })
        .collect();
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(grid.steps);
    let spectra: Vec<Vec<Complex<f64>>> = (0..m)
        .map(|j| {
            let mut buf: Vec<Complex<f64>> = per_sample.iter().map(|f| c64(f[j], 0.0)).collect();
            fft.process(&mut buf);
            buf
        })
        .collect();
    // The control point's output rows on the modes.
    let deck = run.bridge.deck.as_ref().unwrap();
    let c1 = deck.control_points.iter().find(|c| c.name == "C1").unwrap();
    let point = run
        .deck
        .points(&run.bridge, &run.model, c1.x_m, &[c1.offset_m])
        .unwrap()
        .remove(0);
    let on_modes = |row: &wvbi::model::field::SparseRow| -> DVector<f64> {
        DVector::from_fn(m, |j, _| row.iter().map(|(i, c)| c * phi[(*i, j)]).sum())
    };
    let outputs = [on_modes(&point.vertical), on_modes(&point.lateral)];
    // Per frequency bin below the field's cut-off: the steady response's acceleration at C1.
    let period_s = grid.steps as f64 * grid.dt_s;
    let mut terms: Vec<(f64, [Complex<f64>; 2])> = Vec::new();
    for l in 1..=grid.freq_count {
        let omega = TAU * l as f64 / period_s;
        let x = l as f64 / grid.steps as f64;
        let interpolation = (PI * x).sin().powi(2) / (PI * x).powi(2);
        let z = DMatrix::from_fn(m, m, |r, c| {
            let diagonal = if r == c {
                let w2 = modes.eigenvalues[r];
                c64(
                    w2 - omega * omega,
                    omega * (damping.mass_coefficient_per_s + damping.stiffness_coefficient_s * w2),
                )
            } else {
                c64(0.0, 0.0)
            };
            diagonal - c64(k_ae[(r, c)], omega * c_ae[(r, c)])
        });
        let scale = interpolation / grid.steps as f64;
        let rhs = DVector::from_iterator(m, spectra.iter().map(|s| s[l] * scale));
        let q = z.lu().solve(&rhs).unwrap();
        let acc = q * c64(-omega * omega, 0.0);
        let at = |o: &DVector<f64>| -> Complex<f64> {
            o.iter().zip(acc.iter()).map(|(a, b)| b * *a).sum()
        };
        terms.push((omega, [at(&outputs[0]), at(&outputs[1])]));
    }
    // The series at the log's instants (the field's time runs on from the spin-up), away from
    // the ends where the log's zero-phase decimation sees the record's edge.
    let spin = (SPIN_UP_S / config.simulation.time_step_s).round() * config.simulation.time_step_s;
    for (axis, series) in ["vertical", "lateral"].iter().zip(&logged) {
        let a = if *axis == "vertical" { 0 } else { 1 };
        let (mut err2, mut ref2, mut count) = (0.0, 0.0, 0);
        for (t, v) in times_s.iter().zip(series).step_by(5) {
            if *t < 1.0 || *t > times_s[times_s.len() - 1] - 1.0 {
                continue;
            }
            let tf = spin + t;
            let fd: f64 = terms
                .iter()
                .map(|(omega, c)| 2.0 * (c[a] * Complex::from_polar(1.0, omega * tf)).re)
                .sum();
            err2 += (v - fd).powi(2);
            ref2 += fd * fd;
            count += 1;
        }
        let (rms_fd, rms_err) = ((ref2 / count as f64).sqrt(), (err2 / count as f64).sqrt());
        println!(
            "C1 {axis}: rms {rms_fd:.5} m/s2 (frequency domain), difference rms {rms_err:.2e} ({:.3} %)",
            100.0 * rms_err / rms_fd
        );
        assert!(rms_fd > 1e-3, "{axis}: {rms_fd}");
        assert!(
            rms_err <= 0.02 * rms_fd,
            "{axis}: {rms_err} against {rms_fd}"
        );
    }
}
