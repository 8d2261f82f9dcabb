//! Log schema versions: a version 1 log (`tests/log_v1/quick_20hz.mcap`, written by wvbi 0.1.0)
//! is still inspected, analysed and checked, its messages are those this wvbi simulates again
//! from its embedded configuration (only the chunks' layout and codec level changed for it),
//! `wvbi verify` says clearly that it cannot make its bytes again, and a log of a later version
//! is refused with a message naming both versions.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use wvbi::analysis::{self, AnalysisOptions};
use wvbi::config::SourceFile;
use wvbi::log::{LOG_SCHEMA_VERSION, LogError, LogReader};
use wvbi::pipeline::verify::log::{Verdict, verify_log};
use wvbi::simulate::{RunConfig, simulate_run};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/log_v1/quick_20hz.mcap")
}

/// Every channel's log times and values.
fn messages(log: &LogReader) -> BTreeMap<String, (Vec<u64>, Vec<u64>)> {
    log.channels()
        .iter()
        .map(|c| {
            let d = log.read_channel(&c.topic).unwrap();
            let bits = d.values.iter().map(|v| v.to_bits()).collect();
            (c.topic.clone(), (d.time_ns, bits))
        })
        .collect()
}

#[test]
fn a_version_1_log_reads_as_its_resimulation_by_this_version() {
    let v1 = LogReader::open(fixture()).unwrap();
    let record = v1.run_record().unwrap().unwrap();
    assert_eq!(record.log_schema_version, "1");
    assert_eq!(record.program_version, "0.1.0");
    assert_eq!(v1.channels().len(), 8);
    // Again from its own configuration, by this version.
    let text = v1.resolved_config().unwrap().unwrap();
    let config = RunConfig::from_source(&SourceFile::from_text("run.toml", text)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let again = dir.path().join("again.mcap");
    simulate_run(&config, &again).unwrap();
    let v2 = LogReader::open(&again).unwrap();
    let record2 = v2.run_record().unwrap().unwrap();
    assert_eq!(record2.log_schema_version, LOG_SCHEMA_VERSION.to_string());
    assert_eq!(record2.config_sha256, record.config_sha256);
    // Its five sidewalk points are fewer than the modes: the rows are decimated as in version 1,
    // so every message is the same, bit for bit; the files are not.
    assert_eq!(messages(&v1), messages(&v2));
    assert_ne!(
        std::fs::read(fixture()).unwrap(),
        std::fs::read(&again).unwrap()
    );
    // And the analysis of both gives the same rows.
    let options = AnalysisOptions {
        spectrum_max_hz: 10.0,
        ..AnalysisOptions::default()
    };
    let a = analysis::analyze_logs(&[fixture()], None, &options);
    let b = analysis::analyze_logs(&[again], None, &options);
    assert_eq!(a.runs[0].status, "ok", "{:?}", a.runs[0].error);
    assert!(!a.comfort.is_empty() && !a.safety.is_empty());
    assert_eq!(format!("{:?}", a.comfort), format!("{:?}", b.comfort));
    assert_eq!(format!("{:?}", a.safety), format!("{:?}", b.safety));
    assert_eq!(
        format!("{:?}", a.peak_envelope),
        format!("{:?}", b.peak_envelope)
    );
}

#[test]
fn verify_says_that_a_version_1_log_cannot_be_made_again() {
    let verdict = verify_log(&fixture()).unwrap();
    let Verdict::OlderVersion {
        log_version,
        writer,
    } = &verdict
    else {
        panic!("{verdict:?}");
    };
    assert_eq!((*log_version, writer.as_str()), (1, "0.1.0"));
    let text = Verdict::older_version_text(*log_version, writer);
    assert!(
        text.contains("version 1 (written by wvbi 0.1.0)")
            && text.contains(&format!("writes version {LOG_SCHEMA_VERSION}")),
        "{text}"
    );
}

/// A log whose `wvbi.run` record (or a channel) says `version`.
fn log_of_version(dir: &Path, run_version: &str, channel_version: &str) -> PathBuf {
    let path = dir.join(format!("v{run_version}_{channel_version}.mcap"));
    let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    let mut w = mcap::Writer::new(file).unwrap();
    let record: BTreeMap<String, String> = [
        ("run_id", "r"),
        ("seed", "1"),
        ("solver", "none"),
        ("program_version", "9.0.0"),
        ("log_schema_version", run_version),
        ("config_sha256", "0"),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    w.write_metadata(&mcap::records::Metadata {
        name: "wvbi.run".into(),
        metadata: record,
    })
    .unwrap();
    let schema = w
        .add_schema("wvbi_msgs/msg/VehiclePosition", "ros2msg", b"float64 x\n")
        .unwrap();
    let channel = w
        .add_channel(
            schema,
            "/vehicle/position",
            "cdr",
            &[(
                "wvbi.schema_version".to_string(),
                channel_version.to_string(),
            )]
            .into(),
        )
        .unwrap();
    let mut data = vec![0, 1, 0, 0];
    data.extend(1.5f64.to_le_bytes());
    w.write_to_known_channel(
        &mcap::records::MessageHeader {
            channel_id: channel,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        },
        &Cow::Owned::<[u8]>(data),
    )
    .unwrap();
    w.finish().unwrap();
    path
}

#[test]
fn a_log_of_a_later_version_is_refused_naming_both_versions() {
    let dir = tempfile::tempdir().unwrap();
    let current = LOG_SCHEMA_VERSION.to_string();
    let later = (LOG_SCHEMA_VERSION + 1).to_string();
    // The control: this version's number reads.
    LogReader::open(log_of_version(dir.path(), &current, &current)).unwrap();
    for (run, channel) in [(&later, &current), (&current, &later)] {
        let path = log_of_version(dir.path(), run, channel);
        let Err(e) = LogReader::open(&path) else {
            panic!("{} was read", path.display())
        };
        assert!(matches!(e, LogError::UnreadableVersion { .. }), "{e:?}");
        let text = e.to_string();
        assert!(
            text.contains(&format!("log schema version {later} is newer"))
                && text.contains(&format!("versions 1 to {LOG_SCHEMA_VERSION}"))
                && text.contains("written by wvbi 9.0.0")
                && text.contains(&path.display().to_string()),
            "{text}"
        );
        // The analysis records it as the run's error, and goes on.
        let t = analysis::analyze_logs(&[path], None, &AnalysisOptions::default());
        assert_eq!(t.runs[0].status, "failed");
        assert!(t.runs[0].error.as_deref().unwrap().contains("is newer"));
    }
    let Err(e) = LogReader::open(log_of_version(dir.path(), "two", &current)) else {
        panic!("version `two` was read")
    };
    assert!(
        e.to_string()
            .contains("log schema version `two` is not a version"),
        "{e}"
    );
}

/// The defect version 2 fixes, on the version 1 log: cut at half its bytes, it keeps the
/// sidewalk's first half and nothing of the channels written after it.
#[test]
fn a_version_1_log_cut_in_half_loses_the_channels_written_last() {
    let bytes = std::fs::read(fixture()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let r = LogReader::open(&cut).unwrap();
    let count = |topic: &str| r.read_channel(topic).map_or(0, |d| d.time_ns.len());
    assert!(count("/bridge/sidewalk/acceleration") > 0);
    for topic in ["/vehicle/position", "/wind/vehicle", "/vehicle/tyre/force"] {
        assert_eq!(count(topic), 0, "{topic}");
    }
}

/// The CLI on the version 1 log: `wvbi inspect` shows it, `wvbi verify` says why it cannot.
#[test]
fn the_cli_inspects_a_version_1_log_and_verify_says_it_cannot_make_it_again() {
    let wvbi = env!("CARGO_BIN_EXE_wvbi");
    let out = std::process::Command::new(wvbi)
        .arg("inspect")
        .arg(fixture())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("log_schema_version = 1"), "{text}");
    assert!(text.contains("/vehicle/body/state"), "{text}");
    let out = std::process::Command::new(wvbi)
        .arg("verify")
        .arg(fixture())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        text.contains("log schema version 1 (written by wvbi 0.1.0) cannot be re-simulated"),
        "{text}"
    );
}
