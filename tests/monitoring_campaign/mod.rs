//! The simulated monitoring campaign of `pipelines/monitoring.toml` and its identification, as
//! tests/oma_monitoring.rs, tests/oma_closed_loop.rs and tests/oma_multisetup.rs run
//! them (with the campaign's sensors and the model's shape at them): the shipped binary on the
//! shipped pipeline, the log the simulator writes.

#![allow(dead_code)] // each test binary uses its part

use std::path::{Path, PathBuf};
use std::process::Command;

use wvbi::config::SourceFile;
use wvbi::model::{Bridge, DeckSensor};
use wvbi::pipeline::Pipeline;

/// Runs `wvbi ARGS`, requires success, returns stdout (stdout and stderr are echoed).
pub fn wvbi(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(args)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    eprintln!("{stdout}{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "wvbi {args:?}");
    stdout
}

/// Simulates the campaign into `out` with `--set` overrides `sets`; returns its one log.
pub fn simulate(out: &Path, sets: &[&str]) -> PathBuf {
    let mut args = vec![
        "run",
        "pipelines/monitoring.toml",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    wvbi(&args);
    let logs: Vec<PathBuf> = std::fs::read_dir(out.join("logs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(logs.len(), 1);
    logs[0].clone()
}

/// The band the campaign is identified in, as pipelines/monitoring.toml's comment gives it to
/// `wvbi identify` (`--min-frequency-hz A --max-frequency-hz B`): the tests run the documented
/// command, so a band the record cannot hold (500 periods of A) fails here.
pub fn band_hz() -> [String; 2] {
    let text = std::fs::read_to_string("pipelines/monitoring.toml").unwrap();
    let value = |flag: &str| {
        let at = text
            .find(flag)
            .unwrap_or_else(|| panic!("no {flag} in the comment"))
            + flag.len();
        let v = text[at..].split_whitespace().next().unwrap().to_string();
        v.parse::<f64>()
            .unwrap_or_else(|e| panic!("{flag} {v}: {e}"));
        v
    };
    [value("--min-frequency-hz"), value("--max-frequency-hz")]
}

/// Identifies `log` into `out` against `bridge` in the documented band ([`band_hz`]).
pub fn identify(log: &Path, out: &Path, bridge: &Path) {
    let [min, max] = band_hz();
    wvbi(&[
        "identify",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--min-frequency-hz",
        &min,
        "--max-frequency-hz",
        &max,
        "--bridge",
        bridge.to_str().unwrap(),
    ]);
}

/// The campaign's sensors, as its runs read them (the pipeline's `sensors` in the bridge text).
pub fn campaign_sensors() -> Vec<DeckSensor> {
    let p = Pipeline::read(Path::new("pipelines/monitoring.toml"), &[]).unwrap();
    let src = SourceFile::from_text("bridge", p.bridge.text);
    Bridge::from_source(&src).unwrap().deck.unwrap().sensors
}

/// The model's shape of a mode (`nodes`: its node translations and rotations) at the sensor
/// channels `channels` (`<sensor> vertical|lateral`) of `sensors`, from the translations of the
/// deck node each sensor sits on (within 1 mm): vertical u_z + theta_x e, lateral u_y.
pub fn node_shape(
    bridge: &Bridge,
    sensors: &[DeckSensor],
    nodes: &[[f64; 6]],
    channels: &[impl AsRef<str>],
) -> Vec<f64> {
    let path = &bridge.deck.as_ref().unwrap().path;
    (channels.iter())
        .map(|c| {
            let (name, axis) = c.as_ref().split_once(' ').unwrap();
            let s = sensors.iter().find(|s| s.name == name).unwrap();
            let n = *(path.iter())
                .find(|n| (bridge.nodes[**n].x_m - s.x_m).abs() < 1e-3)
                .unwrap_or_else(|| panic!("sensor {name} at x = {} m is on no node", s.x_m));
            let u = nodes[n];
            match axis {
                "vertical" => u[2] + u[3] * s.offset_m,
                "lateral" => u[1],
                other => panic!("axis {other}"),
            }
        })
        .collect()
}
