//! `wvbi inspect` on a log: text and JSON.

use std::process::Command;

use wvbi::log::example::ExampleLog;

fn wvbi(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(args)
        .output()
        .expect("run wvbi")
}

#[test]
fn inspect_text_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ex.mcap");
    ExampleLog::default().write(&path).unwrap();
    let out = wvbi(&["inspect".as_ref(), path.as_os_str()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for needle in [
        "/bridge/sidewalk/acceleration",
        "wvbi_msgs/msg/VerticalLateral",
        "ros2msg/cdr",
        "wvbi.run",
        "run_id = example",
        "run.toml  application/toml",
        "m/s2",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    let out = wvbi(&["inspect".as_ref(), path.as_os_str(), "--json".as_ref()]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let channels = v["channels"].as_array().unwrap();
    assert_eq!(channels.len(), 11);
    let seat = channels
        .iter()
        .find(|c| c["topic"] == "/vehicle/seat/acceleration")
        .unwrap();
    assert_eq!(seat["message_count"], 800);
    assert_eq!(seat["sample_rate_hz"], 200.0);
    assert!((seat["measured_rate_hz"].as_f64().unwrap() - 200.0).abs() < 1e-6);
    assert_eq!(seat["start_time_s"], 0.0);
    assert_eq!(v["truncated"], serde_json::Value::Null);
    assert_eq!(v["attachments"][0]["name"], "run.toml");
}

#[test]
fn inspect_truncated_and_foreign_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ex.mcap");
    ExampleLog::default().write(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out = wvbi(&["inspect".as_ref(), cut.as_os_str()]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("warning: the log is truncated"), "{text}");

    let not = dir.path().join("not.mcap");
    std::fs::write(&not, "plain text").unwrap();
    let out = wvbi(&["inspect".as_ref(), not.as_os_str()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("is not an MCAP file"), "{err}");
}
