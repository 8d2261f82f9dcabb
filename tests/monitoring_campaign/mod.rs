//! The simulated monitoring campaign of `pipelines/monitoring.toml` and its identification, as
//! tests/oma_monitoring.rs and tests/oma_closed_loop.rs run them: the shipped binary on the
//! shipped pipeline, the log the simulator writes.

use std::path::{Path, PathBuf};
use std::process::Command;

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

/// Identifies `log` into `out` against `bridge` (the band of the first six Wild Bridge modes:
/// 0.9 to 4.5 Hz).
pub fn identify(log: &Path, out: &Path, bridge: &Path) {
    wvbi(&[
        "identify",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--min-frequency-hz",
        "0.9",
        "--max-frequency-hz",
        "4.5",
        "--bridge",
        bridge.to_str().unwrap(),
    ]);
}
