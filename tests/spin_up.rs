//! The spin-up (`simulation.spin_up_s`) and the parked vehicle (`vehicle_speed_kmh = 0` with
//! `simulation.duration_s`): the bridge in the wind before the log starts, and a record of the
//! bridge in the wind alone.
//!
//! The oracle is the integration's own continuity: with the vehicle parked off the deck the
//! bridge never feels it, so a run with a spin-up of S seconds logs the same bridge motion as a
//! run with a spin-up of S - a seconds logs a seconds later (the same steps under the same
//! wind): the deck channels agree sample for sample away from the log's ends (where the
//! zero-phase decimation filter sees the record's edge).

use std::path::Path;
use std::process::Command;

use wvbi::log::LogReader;

fn run(out: &Path, sets: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["run", "pipelines/quick.toml", "--out"])
        .arg(out)
        .args(sets.iter().flat_map(|s| ["--set", *s]))
        .output()
        .unwrap()
}

/// The lateral and vertical series of the control point C1 and the time step of the only log
/// of `out`.
fn c1(out: &Path) -> (Vec<f64>, Vec<f64>, f64) {
    let log = std::fs::read_dir(out.join("logs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "mcap"))
        .unwrap();
    let log = LogReader::open(log).unwrap();
    let data = log.read_channel("/bridge/control/acceleration").unwrap();
    let dt_s = (data.time_ns[1] - data.time_ns[0]) as f64 * 1e-9;
    (
        data.series("lateral", 0).unwrap(),
        data.series("vertical", 0).unwrap(),
        dt_s,
    )
}

const PARKED: [&str; 6] = [
    "sweep.basic_wind_speed_mps=[25.0]",
    "sweep.vehicle_speed_kmh=[0.0]",
    "baseline.no_wind=false",
    "simulation.contact=\"guided\"",
    "analysis.safety.zone=\"path\"",
    "output.keep_logs=\"all\"",
];

#[test]
fn a_spin_up_continues_the_same_bridge_motion() {
    let dir = tempfile::tempdir().unwrap();
    let (long, short) = (dir.path().join("long"), dir.path().join("short"));
    // Spin-up 10 s then 10 s logged; spin-up 6 s then 14 s logged: the same 20 s of wind.
    let mut a: Vec<&str> = PARKED.to_vec();
    a.extend(["simulation.spin_up_s=10.0", "simulation.duration_s=10.0"]);
    let mut b: Vec<&str> = PARKED.to_vec();
    b.extend(["simulation.spin_up_s=6.0", "simulation.duration_s=14.0"]);
    for (out, sets) in [(&long, &a), (&short, &b)] {
        let o = run(out, sets);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (lat_a, vert_a, dt) = c1(&long);
    let (lat_b, vert_b, _) = c1(&short);
    let shift = (4.0 / dt).round() as usize;
    // Away from the ends (1 s of samples: the decimation filter is far shorter).
    let edge = (1.0 / dt) as usize;
    let mut largest = 0.0_f64;
    for i in edge..lat_a.len() - edge {
        for (x, y) in [(lat_a[i], lat_b[i + shift]), (vert_a[i], vert_b[i + shift])] {
            largest = largest.max((x - y).abs());
        }
    }
    let scale = lat_a
        .iter()
        .chain(&vert_a)
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(scale > 0.01, "the deck moves: {scale}");
    assert!(
        largest <= 1e-12 * scale,
        "largest difference {largest} m/s2 of {scale}"
    );
    // Without a spin-up the same log's first seconds are quieter: the bridge starts at rest.
    let none = dir.path().join("none");
    let mut c: Vec<&str> = PARKED.to_vec();
    c.push("simulation.duration_s=10.0");
    assert!(run(&none, &c).status.success());
    let (lat_c, _, _) = c1(&none);
    let rms = |s: &[f64]| (s.iter().map(|x| x * x).sum::<f64>() / s.len() as f64).sqrt();
    let first = (2.0 / dt) as usize;
    assert!(
        rms(&lat_c[..first]) < rms(&lat_a[..first]),
        "{} vs {}",
        rms(&lat_c[..first]),
        rms(&lat_a[..first])
    );
}

#[test]
fn a_parked_vehicle_needs_a_duration_and_a_duration_a_parked_vehicle() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(&dir.path().join("a"), &PARKED);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("sweep.vehicle_speed_kmh") && e.contains("simulation.duration_s"),
        "{e}"
    );
    let o = run(
        &dir.path().join("b"),
        &[
            "sweep.vehicle_speed_kmh=[80.0]",
            "simulation.duration_s=10.0",
        ],
    );
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("simulation.duration_s") && e.contains("parked vehicle"),
        "{e}"
    );
    for (set, field) in [
        ("simulation.spin_up_s=-1.0", "spin_up_s"),
        ("simulation.duration_s=0.0", "duration_s"),
    ] {
        let o = run(&dir.path().join(field), &[set]);
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(field), "{e}");
    }
}
