//! `analyze` on wvbi's own logs (no map): every table from the reserved channels, with the
//! example log's known signals as oracles; a truncated log; NaN samples.

use std::f64::consts::PI;

use wvbi::analysis::{self, AnalysisOptions};
use wvbi::log::example::{self, ExampleLog};
use wvbi::log::{ChannelSpec, Reserved, RunLogWriter, RunMetadata};

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, want {want} (+-{tol})"
    );
}

#[test]
fn example_log_gives_its_oracle_values() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("example.mcap");
    let ex = ExampleLog {
        duration_s: 20.0,
        ..ExampleLog::default()
    };
    ex.write(&log).unwrap();
    let t = analysis::analyze_logs(
        std::slice::from_ref(&log),
        None,
        &AnalysisOptions {
            vertical_f0_hz: Some(2.586),
            irwin_multipliers: vec![1.0, 60.0],
            ..AnalysisOptions::default()
        },
    );
    let run = &t.runs[0];
    assert_eq!(run.status, "ok", "{:?}", run.error);
    assert_eq!(run.run_id, "example");
    assert_eq!(run.run_seed, Some(1));
    assert!(run.notes.is_none(), "{:?}", run.notes);
    assert_eq!(t.run_parameters.len(), 2);
    let speed = t
        .run_parameters
        .iter()
        .find(|p| p.parameter == "vehicle_speed_kmh")
        .unwrap();
    assert_eq!(speed.value_number, Some(60.0));

    // Seat: a 1 m/s2 sine at 4 Hz vertically (Wk), 0.5 m/s2 at 1 Hz laterally (Wd); at 200 Hz the
    // filter's accuracy is signal's business: 1.5 % here.
    let seat_v = t.comfort.iter().find(|r| r.axis == "vertical").unwrap();
    assert_eq!(seat_v.weighting, "Wk");
    close(
        seat_v.weighted_rms_mps2,
        0.683900,
        0.015 * 0.6839,
        "seat Wk",
    );
    let seat_l = t.comfort.iter().find(|r| r.axis == "lateral").unwrap();
    assert_eq!(seat_l.weighting, "Wd");
    close(
        seat_l.weighted_rms_mps2,
        0.5 * 0.714897,
        0.015 * 0.357,
        "seat Wd",
    );

    // Sidewalk envelope: a sin(pi x / L); both tones put a crest on a sample at 200 Hz.
    let xs = ex.sidewalk_x_m();
    for (i, x) in xs.iter().enumerate() {
        let shape = (PI * x / ex.deck_length_m).sin();
        for (axis, amp) in [
            ("vertical", example::SIDEWALK_VERTICAL_MPS2),
            ("lateral", example::SIDEWALK_LATERAL_MPS2),
        ] {
            let r = t
                .peak_envelope
                .iter()
                .find(|r| r.location == "sidewalk" && r.point_index == i as i64 && r.axis == axis)
                .unwrap();
            close(r.peak_mps2, amp * shape, 1e-12, "envelope");
            assert_eq!(r.x_m, Some(*x));
        }
    }
    let v = t
        .peak_envelope
        .iter()
        .find(|r| r.axis == "vertical")
        .unwrap();
    close(
        v.limit_mps2.unwrap(),
        0.5 * 2.586f64.sqrt(),
        1e-12,
        "vertical a_lim",
    );
    let l = t
        .peak_envelope
        .iter()
        .find(|r| r.axis == "lateral")
        .unwrap();
    assert_eq!(l.limit_mps2, Some(0.8));
    // Control points are in the envelope too, under their own names.
    assert!(t.peak_envelope.iter().any(|r| r.location == "mid"));

    // Control point `mid`: its 2.5 Hz tone in the 2.51 Hz band, against the ISO 2631-2 base curve
    // and its x60 multiple.
    let band = |curve: &str| {
        t.third_octave
            .iter()
            .find(|r| {
                r.location == "mid"
                    && r.axis == "vertical"
                    && r.limit_curve.as_deref() == Some(curve)
                    && (r.band_center_hz - 10f64.powf(0.4)).abs() < 1e-9
            })
            .unwrap_or_else(|| panic!("no band for {curve}"))
    };
    let base = band("iso2631_2_base_vertical");
    close(base.rms_mps2, 0.5 / 2f64.sqrt(), 1e-9, "mid band rms");
    let x60 = band("iso2631_2_base_verticalx60");
    close(
        x60.limit_mps2.unwrap(),
        60.0 * base.limit_mps2.unwrap(),
        1e-12,
        "x60",
    );
    // Seat bands against the FDP curves; the sidewalk has no bands.
    assert!(t.third_octave.iter().any(|r| r.location == "seat"
        && r.limit_curve.as_deref() == Some("iso2631_1978_fdp_1min_vertical")));
    assert!(!t.third_octave.iter().any(|r| r.location == "sidewalk"));
    // Spectra: seat and control points, not the sidewalk.
    assert!(t.spectra.iter().any(|r| r.location == "seat"));
    assert!(!t.spectra.iter().any(|r| r.location == "sidewalk"));

    // Safety: LTR = 0.2 sin(0.5 t) on both axles: extremes +-0.2, the largest |LTR| where
    // |sin(0.5 t)| = 1 (t = pi or 3 pi s), x = 60 km/h x t.
    assert_eq!(
        t.safety.iter().map(|r| r.axle.as_str()).collect::<Vec<_>>(),
        vec!["front", "rear", "vehicle"]
    );
    for r in &t.safety {
        close(r.ltr_max, 0.2, 1e-5, "ltr max");
        close(r.ltr_min, -0.2, 1e-5, "ltr min");
        close(
            (0.5 * r.time_of_max_s).sin().abs(),
            1.0,
            1e-5,
            "time of max",
        );
        close(
            r.x_of_max_m.unwrap(),
            60.0 / 3.6 * r.time_of_max_s,
            1e-9,
            "x of max",
        );
        assert!(!r.lift_off);
    }
}

#[test]
fn truncated_log_is_analysed_and_flagged() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("full.mcap");
    ExampleLog {
        duration_s: 10.0,
        ..ExampleLog::default()
    }
    .write(&log)
    .unwrap();
    let bytes = std::fs::read(&log).unwrap();
    let cut = dir.path().join("crashed.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 7 / 10]).unwrap();
    let t = analysis::analyze_logs(&[cut], None, &AnalysisOptions::default());
    let run = &t.runs[0];
    // Analysed over what the log keeps, but never `ok`: the rows cover only part of the run.
    assert_eq!(run.status, "partial", "{:?}", run.error);
    assert!(run.truncated);
    let notes = run.notes.as_deref().unwrap();
    assert!(notes.contains("partial run"), "{notes}");
    // Every channel is kept up to about the cut (chunks follow time across channels): each one
    // covers more than half of the 10 s run.
    for topic in [
        "/bridge/sidewalk/acceleration",
        "/bridge/control/acceleration",
        "/vehicle/seat/acceleration",
        "/vehicle/tyre/force",
        "/vehicle/position",
    ] {
        let at = notes
            .find(&format!("{topic} 0.000 to "))
            .unwrap_or_else(|| panic!("{topic}: {notes}"));
        let rest = &notes[at + topic.len() + " 0.000 to ".len()..];
        let end_s: f64 = rest[..rest.find(' ').unwrap()].parse().unwrap();
        assert!(
            end_s > 5.0 && end_s < 7.5,
            "{topic} ends at {end_s} s: {notes}"
        );
    }
    assert_eq!(
        run.run_id, "example",
        "the run's identity survives at the start of the file"
    );
    assert!(run.notes.as_deref().unwrap().contains("truncated"));
    let seat = t.comfort.iter().find(|r| r.axis == "vertical").unwrap();
    assert!(
        seat.duration_s < 10.0 && seat.duration_s > 2.0,
        "{}",
        seat.duration_s
    );
}

#[test]
fn nan_in_a_wvbi_log_leaves_that_signal_out() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("diverged.mcap");
    let mut w = RunLogWriter::create(
        &log,
        &RunMetadata {
            run_id: "d".into(),
            ..Default::default()
        },
        "",
    )
    .unwrap();
    let seat = w
        .add_channel(ChannelSpec::reserved(
            Reserved::SeatAcceleration,
            100.0,
            vec![],
        ))
        .unwrap();
    for k in 0..1000u64 {
        let t = k as f64 / 100.0;
        let lateral = if k >= 700 {
            f64::NAN
        } else {
            (2.0 * PI * t).sin()
        };
        w.write(
            seat,
            wvbi::log::step_time_ns(k, 100.0),
            &[(8.0 * t).sin(), lateral],
        )
        .unwrap();
    }
    w.finish().unwrap();
    let t = analysis::analyze_logs(&[log], None, &AnalysisOptions::default());
    assert_eq!(t.runs[0].status, "ok");
    let notes = t.runs[0].notes.clone().unwrap();
    assert!(
        notes.contains(
            "/vehicle/seat/acceleration lateral: 300 non-finite samples (first at 7.000000 s)"
        ),
        "{notes}"
    );
    assert_eq!(t.comfort.len(), 1);
    assert_eq!(t.comfort[0].axis, "vertical");
}

#[test]
fn fast_logs_can_be_decimated_first() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("fast.mcap");
    ExampleLog {
        duration_s: 20.0,
        rate_hz: 1000.0,
        ..ExampleLog::default()
    }
    .write(&log)
    .unwrap();
    let options = AnalysisOptions {
        max_rate_hz: Some(250.0),
        ..AnalysisOptions::default()
    };
    let t = analysis::analyze_logs(std::slice::from_ref(&log), None, &options);
    let notes = t.runs[0].notes.clone().unwrap();
    assert!(
        notes.contains("decimated from 1000 Hz to 250 Hz"),
        "{notes}"
    );
    let seat = t.comfort.iter().find(|r| r.axis == "vertical").unwrap();
    assert_eq!(seat.sample_rate_hz, 250.0);
    assert_eq!(seat.weighting_method, "frequency_domain");
    close(
        seat.weighted_rms_mps2,
        0.683900,
        0.01 * 0.6839,
        "seat Wk after decimation",
    );
    // The sidewalk's 2.5 Hz crest is far inside the passband: the peak barely moves.
    let p = t
        .peak_envelope
        .iter()
        .find(|r| r.location == "sidewalk" && r.axis == "vertical" && r.point_index == 5)
        .unwrap();
    close(
        p.peak_mps2,
        example::SIDEWALK_VERTICAL_MPS2 * (PI * 77.0 / 154.0).sin(),
        1e-3,
        "decimated peak",
    );
}

#[test]
fn a_log_without_analysed_channels_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("wind_only.mcap");
    let mut w = RunLogWriter::create(
        &log,
        &RunMetadata {
            run_id: "w".into(),
            ..Default::default()
        },
        "",
    )
    .unwrap();
    let u = w
        .add_channel(
            ChannelSpec::reserved(Reserved::WindFieldU, 10.0, vec!["p0".into()])
                .with_x_m(vec![0.0]),
        )
        .unwrap();
    for k in 0..50 {
        w.write(u, wvbi::log::step_time_ns(k, 10.0), &[20.0])
            .unwrap();
    }
    w.finish().unwrap();
    let t = analysis::analyze_logs(&[log], None, &AnalysisOptions::default());
    assert_eq!(t.runs[0].status, "ok");
    assert!(
        t.runs[0]
            .notes
            .as_deref()
            .unwrap()
            .contains("none of the channels")
    );
}

/// The same example log stamped at the default epoch (2000-01-01) and at the Unix epoch: the log
/// times differ by the epoch, and every analysis row is the same (the analysis counts time from
/// the run's epoch, exactly).
#[test]
fn an_absolute_epoch_changes_no_result() {
    use wvbi::log::{LogEpoch, LogReader};
    let dir = tempfile::tempdir().unwrap();
    let ex = ExampleLog {
        duration_s: 6.0,
        ..ExampleLog::default()
    };
    let at_zero = dir.path().join("zero.mcap");
    ex.write(&at_zero).unwrap();
    let epoch = LogEpoch::default();
    assert_eq!(epoch.as_str(), "2000-01-01T00:00:00Z");
    let mut meta = ex.run_metadata();
    meta.log_epoch_ns = epoch.unix_ns();
    let stamped = dir.path().join("stamped.mcap");
    ex.write_run(&stamped, &meta, &ex.config_toml()).unwrap();
    let reader = LogReader::open(&stamped).unwrap();
    let seat = reader.read_channel("/vehicle/seat/acceleration").unwrap();
    assert_eq!(seat.time_ns[0], 946_684_800_000_000_000);
    assert_eq!(
        seat.time_ns[1],
        946_684_800_000_000_000 + wvbi::log::step_time_ns(1, ex.rate_hz)
    );
    assert_eq!(reader.attachments()[0].log_time, 946_684_800_000_000_000);
    assert_eq!(
        reader.run_record().unwrap().unwrap().run.log_epoch_ns,
        epoch.unix_ns()
    );
    let options = AnalysisOptions::default();
    let a = analysis::analyze_logs(&[at_zero], None, &options);
    let b = analysis::analyze_logs(&[stamped], None, &options);
    assert_eq!(a.runs[0].status, "ok");
    assert_eq!(b.runs[0].status, "ok", "{:?}", b.runs[0].notes);
    assert_eq!(a.runs[0].notes, b.runs[0].notes);
    let rows = |t: &analysis::Tables| {
        format!(
            "{:?}{:?}{:?}{:?}{:?}",
            t.comfort, t.third_octave, t.peak_envelope, t.spectra, t.safety
        )
    };
    assert!(!a.comfort.is_empty() && !a.safety.is_empty());
    assert_eq!(rows(&a), rows(&b));
}

/// A complete log whose seat channel stops early (the writer wrote less of it) is `partial`,
/// with the channel named.
#[test]
fn a_channel_ending_early_makes_the_run_partial() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("short_seat.mcap");
    let mut w = RunLogWriter::create(&path, &RunMetadata::default(), "").unwrap();
    let seat = w
        .add_channel(ChannelSpec::reserved(
            Reserved::SeatAcceleration,
            100.0,
            vec![],
        ))
        .unwrap();
    let position = w
        .add_channel(ChannelSpec::reserved(
            Reserved::VehiclePosition,
            100.0,
            vec![],
        ))
        .unwrap();
    for k in 0..1000u64 {
        let t = wvbi::log::step_time_ns(k, 100.0);
        if k < 600 {
            let s = (2.0 * PI * 4.0 * k as f64 / 100.0).sin();
            w.write(seat, t, &[s, 0.5 * s]).unwrap();
        }
        w.write(position, t, &[k as f64 * 0.1]).unwrap();
    }
    w.finish().unwrap();
    let t = analysis::analyze_logs(&[path], None, &AnalysisOptions::default());
    let run = &t.runs[0];
    assert_eq!(run.status, "partial", "{:?}", run.error);
    assert!(!run.truncated);
    let notes = run.notes.as_deref().unwrap();
    assert!(
        notes.contains(
            "channels end early: /vehicle/seat/acceleration 0.000 to 5.990 s (600 messages)"
        ),
        "{notes}"
    );
}
