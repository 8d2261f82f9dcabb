//! `wvbi identify` end to end: a measured-style MCAP log (JSON messages, read through a channel
//! map) of the chain of `chain_oracle/mod.rs` at 40 Hz, decimated by 2 to 20 Hz, gives the
//! chain's exact modes in the `identified_modes` table (frequency within 1 %, damping within
//! 30 %, MAC >= 0.95, as tests/oma_chain.rs) and a `stabilization` table; and every kind of bad
//! input is a typed error naming what is wrong (the channel, the topic, the record length).

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;
use std::process::Command;

use mcap::records::MessageHeader;

use wvbi::analysis::ChannelMap;
use wvbi::analysis::identify::{IdentifyError, IdentifyOptions, identify_log};
use wvbi::config::SourceFile;
use wvbi::oma::{OmaError, OmaParams};
use wvbi::table::{self, IdentifiedModeRow, StabilizationRow};

mod chain_oracle;
use chain_oracle::{MASSES, chain, simulate_at};

const RATE_HZ: f64 = 40.0;
/// Log times start at an arbitrary epoch (a measured log's Unix time).
const EPOCH_NS: u64 = 1_766_000_000_000_000_000;

/// Writes the channels as one JSON topic `/deck/accel` with fields `a1` .. `a5`.
fn write_log(path: &Path, samples: &[Vec<f64>]) {
    let file = std::fs::File::create(path).unwrap();
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .create(BufWriter::new(file))
        .unwrap();
    let id = w
        .add_channel(0, "/deck/accel", "json", &BTreeMap::new())
        .unwrap();
    for step in 0..samples[0].len() {
        let fields: Vec<String> = samples
            .iter()
            .enumerate()
            .map(|(i, s)| match s[step] {
                // JSON has no NaN: a logger writes null (the map reads it as NaN).
                v if v.is_finite() => format!("\"a{}\":{v}", i + 1),
                _ => format!("\"a{}\":null", i + 1),
            })
            .collect();
        let t = EPOCH_NS + (step as f64 * 1e9 / RATE_HZ).round() as u64;
        let header = MessageHeader {
            channel_id: id,
            sequence: step as u32,
            log_time: t,
            publish_time: t,
        };
        let body = format!("{{{}}}", fields.join(","));
        w.write_to_known_channel(&header, body.as_bytes()).unwrap();
    }
    w.finish().unwrap();
}

/// The channel map of the log: `mass_i`, deck, vertical; `topic` for the first signal.
fn map_text(first_topic: &str) -> String {
    (1..=MASSES)
        .map(|i| {
            let topic = if i == 1 { first_topic } else { "/deck/accel" };
            format!(
                "[[signal]]\ntopic = \"{topic}\"\nfield = \"a{i}\"\nlocation = \"mass_{i}\"\nkind = \"deck\"\naxis = \"vertical\"\nunit = \"m/s2\"\n\n"
            )
        })
        .collect()
}

fn map(first_topic: &str) -> ChannelMap {
    ChannelMap::parse(&SourceFile::from_text("map.toml", map_text(first_topic))).unwrap()
}

fn options() -> IdentifyOptions {
    IdentifyOptions::new(OmaParams {
        max_frequency_hz: Some(8.0),
        ..OmaParams::new(0.8)
    })
}

#[test]
fn cli_identify_finds_the_chain_modes_in_a_mapped_log() {
    let dir = tempfile::tempdir().unwrap();
    let c = chain();
    let log = dir.path().join("chain.mcap");
    write_log(&log, &simulate_at(&c, RATE_HZ, 1200.0, 0.02, 5));
    let map_path = dir.path().join("map.toml");
    std::fs::write(&map_path, map_text("/deck/accel")).unwrap();
    let out = dir.path().join("out");
    let run = Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["identify", log.to_str().unwrap(), "--map"])
        .arg(&map_path)
        .arg("--out")
        .arg(&out)
        .args(["--min-frequency-hz", "0.8", "--max-frequency-hz", "8"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    eprintln!("{stdout}{}", String::from_utf8_lossy(&run.stderr));
    assert!(run.status.success());
    assert!(stdout.contains("decimated by 2"), "{stdout}");
    let rows: Vec<IdentifiedModeRow> =
        table::read_rows(&table::table_path(&out, "identified_modes")).unwrap();
    assert_eq!(rows.len(), MASSES * MASSES, "five modes at five channels");
    for j in 0..MASSES {
        let mode: Vec<&IdentifiedModeRow> =
            rows.iter().filter(|r| r.mode == j as i64 + 1).collect();
        let m = mode[0];
        assert_eq!(m.record, "chain");
        assert!(
            (m.sample_rate_hz - 20.0).abs() < 1e-6,
            "{}",
            m.sample_rate_hz
        );
        let f_exact = c.omegas[j] / std::f64::consts::TAU;
        let f_err = m.frequency_hz / f_exact - 1.0;
        let z_err = m.damping_ratio / c.zetas[j] - 1.0;
        // The rows' shape against the exact one, channel by channel in the map's order.
        let channels: Vec<&str> = mode.iter().map(|r| r.channel.as_str()).collect();
        let want: Vec<String> = (1..=MASSES).map(|i| format!("mass_{i} vertical")).collect();
        assert_eq!(channels, want);
        let shape: Vec<faer::c64> = mode
            .iter()
            .map(|r| faer::c64::new(r.shape, r.shape_imag))
            .collect();
        let mac = wvbi::oma::mac_real(&shape, &c.shapes[j]);
        eprintln!(
            "mode {}: {:.4} Hz ({:+.3} %), zeta {:.4} ({:+.1} %), MAC {:.5}",
            j + 1,
            m.frequency_hz,
            100.0 * f_err,
            m.damping_ratio,
            100.0 * z_err,
            mac
        );
        assert!(f_err.abs() < 0.01 && z_err.abs() < 0.30 && mac >= 0.95);
        assert!(m.fdd_frequency_hz.is_some());
    }
    let poles: Vec<StabilizationRow> =
        table::read_rows(&table::table_path(&out, "stabilization")).unwrap();
    assert!(poles.iter().any(|p| p.stable) && poles.iter().any(|p| !p.stable));
    assert_eq!(poles.iter().map(|p| p.model_order).max(), Some(60));
}

fn good_channels(seconds: f64) -> Vec<Vec<f64>> {
    simulate_at(&chain(), RATE_HZ, seconds, 0.02, 9)
}

fn identify(samples: &[Vec<f64>], topic: &str) -> Result<(), IdentifyError> {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("bad.mcap");
    write_log(&log, samples);
    identify_log(&log, Some(&map(topic)), &options()).map(|_| ())
}

#[test]
fn bad_input_is_a_typed_error_naming_the_channel() {
    // A record of 300 s holds 240 periods of 0.8 Hz: fewer than 500.
    let e = identify(&good_channels(300.0), "/deck/accel").unwrap_err();
    assert!(
        matches!(
            &e,
            IdentifyError::Oma {
                source: OmaError::TooShort { .. },
                ..
            }
        ),
        "{e:?}"
    );
    let mut nan = good_channels(700.0);
    nan[2][1234] = f64::NAN;
    let e = identify(&nan, "/deck/accel").unwrap_err();
    assert!(
        matches!(&e, IdentifyError::Oma { source: OmaError::NonFinite { channel, .. }, .. } if channel == "mass_3 vertical"),
        "{e:?}"
    );
    let mut dead = good_channels(700.0);
    dead[4] = vec![0.0; dead[4].len()];
    let e = identify(&dead, "/deck/accel").unwrap_err();
    assert!(
        matches!(&e, IdentifyError::Oma { source: OmaError::Dead { channel, .. }, .. } if channel == "mass_5 vertical"),
        "{e:?}"
    );
    let mut clipped = good_channels(700.0);
    let limit = 0.5 * clipped[1].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    clipped[1]
        .iter_mut()
        .for_each(|v| *v = v.clamp(-limit, limit));
    let e = identify(&clipped, "/deck/accel").unwrap_err();
    assert!(
        matches!(&e, IdentifyError::Oma { source: OmaError::Clipped { channel, .. }, .. } if channel == "mass_2 vertical"),
        "{e:?}"
    );
    // A map naming a topic the log lacks: the error names the map's signal and the topic.
    let e = identify(&good_channels(700.0), "/deck/missing").unwrap_err();
    let text = wvbi::error_text(&e);
    assert!(
        matches!(&e, IdentifyError::Log { .. }) && text.contains("/deck/missing"),
        "{text}"
    );
}

#[test]
fn cli_identify_reports_a_short_record_as_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("short.mcap");
    write_log(&log, &good_channels(300.0));
    let map_path = dir.path().join("map.toml");
    std::fs::write(&map_path, map_text("/deck/accel")).unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["identify", log.to_str().unwrap(), "--map"])
        .arg(&map_path)
        .arg("--out")
        .arg(dir.path().join("out"))
        .args(["--min-frequency-hz", "0.8"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("240 periods") && stderr.contains("625 s"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn a_sensor_without_a_position_is_an_error_naming_the_map_field() {
    use wvbi::analysis::model_match::{self, ModelMatchError};
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("chain.mcap");
    write_log(&log, &good_channels(700.0));
    let m = map("/deck/accel");
    let identified = identify_log(&log, Some(&m), &options()).unwrap();
    let source = SourceFile::read(Path::new("data/bridges/wild_bridge.toml")).unwrap();
    let bridge = wvbi::model::Bridge::from_source(&source).unwrap();
    let record = (
        "chain.mcap",
        &identified.channels[..],
        &identified.origins[..],
    );
    let e = model_match::sensors(record, &bridge, "wild_bridge.toml", Some(&m)).unwrap_err();
    match &e {
        ModelMatchError::NoPosition {
            file,
            field,
            channel,
            ..
        } => {
            assert_eq!(
                (file.as_str(), field.as_str()),
                ("map.toml", "signal[0].x_m")
            );
            assert_eq!(channel, "mass_1 vertical");
        }
        other => panic!("{other}"),
    }
    eprintln!("{e}");
}
