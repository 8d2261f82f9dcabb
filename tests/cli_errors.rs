//! The CLI's contract for failures, as a user meets it: exit code 3 whenever some inputs failed
//! (`run`, and `analyze` too), `--only` matching no run is an error that lists the values that
//! exist, and every error is printed once with its cause (a missing file's OS error once, not
//! twice: library errors return their cause from `source()` and do not repeat it in their text).

use std::path::PathBuf;
use std::process::Command;

use wvbi::log::example::ExampleLog;

fn wvbi(args: &[&std::ffi::OsStr]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("wvbi-cli-errors-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The OS's text for a missing file, as std renders it.
fn not_found_text() -> String {
    std::fs::read("/definitely/not/here")
        .unwrap_err()
        .to_string()
}

#[test]
fn a_missing_file_is_reported_once_with_its_cause() {
    let os = not_found_text();
    for args in [
        vec!["modes", "no_such_bridge.toml"],
        vec!["mesh", "no_such_bridge.toml", "--json"],
        vec![
            "run",
            "no_such_pipeline.toml",
            "--out",
            "/tmp/wvbi-never-written",
        ],
    ] {
        let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_ref()).collect();
        let (code, err) = wvbi(&args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert_eq!(err.matches(&os).count(), 1, "{args:?}: {err}");
        assert_eq!(err.matches("no_such_").count(), 1, "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    }
}

#[test]
fn analyze_exits_3_when_some_logs_failed() {
    let dir = temp("analyze");
    let good = dir.join("good.mcap");
    ExampleLog::default().write(&good).unwrap();
    let broken = dir.join("broken.mcap");
    std::fs::write(&broken, b"not an mcap file").unwrap();
    let missing = dir.join("missing.mcap");
    let out = dir.join("out");

    let (code, err) = wvbi(&[
        "analyze".as_ref(),
        good.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_eq!(code, 0, "{err}");

    let (code, err) = wvbi(&[
        "analyze".as_ref(),
        good.as_os_str(),
        broken.as_os_str(),
        missing.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("2 failed"), "{err}");
    // The missing log's cause once, on its own line.
    assert_eq!(err.matches(&not_found_text()).count(), 1, "{err}");

    let (code, err) = wvbi(&[
        "analyze".as_ref(),
        broken.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("every log failed"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn only_matching_no_run_lists_the_values() {
    let dir = temp("only");
    let (code, err) = wvbi(&[
        "simulate".as_ref(),
        "pipelines/quick.toml".as_ref(),
        "--only".as_ref(),
        "basic_wind_speed_mps=17,vehicle_speed_kmh=80".as_ref(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("no planned run matches"), "{err}");
    // Every value the sweep has for each named key (the baseline's 0 included).
    assert!(
        err.contains("basic_wind_speed_mps = 0, 10, 20, 30"),
        "{err}"
    );
    assert!(err.contains("vehicle_speed_kmh = 80, 120"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    // Nothing was written.
    assert!(!dir.join("logs").exists());

    let (code, err) = wvbi(&[
        "simulate".as_ref(),
        "pipelines/quick.toml".as_ref(),
        "--only".as_ref(),
        "wind=17".as_ref(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("not a sweep key"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A `[simulation]`, `[wind]` or `[road]` setting no run can use is refused when the sweep plans, naming the first run
/// that has it, the field, the value and what was expected; nothing is simulated or written
/// (before, `--set simulation.log_rate_hz=300` planned and then every run failed).
#[test]
fn a_setting_no_run_can_use_is_refused_at_planning() {
    let dir = temp("settings");
    for (set, field, expected) in [
        (
            "simulation.log_rate_hz=300",
            "simulation.log_rate_hz",
            "300 Hz: expected the integration rate 1000 Hz divided by a whole number",
        ),
        (
            "simulation.sidewalk_spacing_m=-1",
            "simulation.sidewalk_spacing_m",
            "-1: expected a positive spacing, m",
        ),
        (
            "simulation.hht_alpha=0.2",
            "simulation.hht_alpha",
            "in [-1/3, 0]",
        ),
        (
            r#"sweep."simulation.log_rate_hz"=[250.0,300.0]"#,
            "simulation.log_rate_hz",
            "300 Hz: expected",
        ),
        (
            r#"wind.terrain="bogus""#,
            "wind.mean_wind.terrain",
            r#"unknown terrain category "bogus""#,
        ),
        (
            r#"road.spectrum.class="Z""#,
            "road.spectrum.class",
            r#"unknown road class "Z""#,
        ),
        (
            "wind.air_density_kgpm3=0",
            "wind.air_density_kgpm3",
            "0: expected a positive density",
        ),
    ] {
        let (code, err) = wvbi(&[
            "run".as_ref(),
            "pipelines/quick.toml".as_ref(),
            "--quiet".as_ref(),
            "--set".as_ref(),
            set.as_ref(),
            "--out".as_ref(),
            dir.as_os_str(),
        ]);
        assert_eq!(code, 1, "{set}: {err}");
        assert!(err.contains("run "), "{set}: {err}");
        assert!(err.contains(&format!("{field}: ")), "{set}: {err}");
        assert!(err.contains(expected), "{set}: {err}");
        assert!(
            !dir.join("logs").exists() && !dir.join("plan.json").exists(),
            "{set}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A reader that stops early (`wvbi mesh BRIDGE | head`) ends the program quietly with
/// success, not with a panic about a broken pipe: the read end is closed before the 132 kB of
/// JSON (twice a pipe's buffer) are written.
#[test]
fn a_closed_stdout_is_not_a_panic() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["mesh", "data/bridges/wild_bridge.toml"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.status.success(), "{:?}: {stderr}", out.status);
    assert!(stderr.is_empty(), "{stderr}");
}
