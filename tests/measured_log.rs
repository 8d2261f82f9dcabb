//! Logs wvbi did not write: MCAP files made here with the `mcap` crate directly (JSON with and
//! without a jsonschema, CDR with a foreign ros2msg schema), analysed through a channel map, give
//! the oracle values in the Parquet tables; and every way a map or a log can be wrong gives a
//! clear error or a documented outcome.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::process::Command;

use arrow_array::{Array, BooleanArray, Float64Array, RecordBatch, StringArray};
use mcap::records::MessageHeader;

use wvbi::analysis::{self, AnalysisOptions, ChannelMap};
use wvbi::config::SourceFile;
use wvbi::table;

mod measured_map;
use measured_map::MAP;

const FS: f64 = 1000.0;
const SECONDS: f64 = 20.0;
/// Seat vertical: 1 m/s2 peak at 4 Hz (written in g). Wk weighted rms 0.683900 (reference sheet).
const SEAT_HZ: f64 = 4.0;
/// Deck: 0.3 m/s2 peak at 2.5 Hz (a peak falls on a sample at 1 kHz).
const DECK_AMP: f64 = 0.3;
const DECK_HZ: f64 = 2.5;

struct Channel {
    topic: &'static str,
    schema: Option<(&'static str, &'static str, Vec<u8>)>,
    encoding: &'static str,
}

/// Writes an MCAP with the given channels; `message(channel, step)` gives each payload and its
/// log time (None: no message at this step).
fn write_mcap(
    path: &Path,
    channels: &[Channel],
    steps: usize,
    mut message: impl FnMut(usize, usize) -> Option<(u64, Vec<u8>)>,
) {
    let file = std::fs::File::create(path).unwrap();
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .create(BufWriter::new(file))
        .unwrap();
    let mut ids = Vec::new();
    for c in channels {
        let schema_id = match &c.schema {
            Some((name, enc, data)) => w.add_schema(name, enc, data).unwrap(),
            None => 0,
        };
        ids.push(
            w.add_channel(schema_id, c.topic, c.encoding, &BTreeMap::new())
                .unwrap(),
        );
    }
    for step in 0..steps {
        for (k, id) in ids.iter().enumerate() {
            if let Some((t, data)) = message(k, step) {
                w.write_to_known_channel(
                    &MessageHeader {
                        channel_id: *id,
                        sequence: step as u32,
                        log_time: t,
                        publish_time: t,
                    },
                    &data,
                )
                .unwrap();
            }
        }
    }
    w.finish().unwrap();
}

fn seat_g(t: f64) -> f64 {
    (2.0 * PI * SEAT_HZ * t).sin() / wvbi::units::STANDARD_GRAVITY_MPS2
}

fn deck(t: f64) -> f64 {
    DECK_AMP * (2.0 * PI * DECK_HZ * t).sin()
}

const SEAT_SCHEMA: &str = r#"{"type":"object","properties":{"stamp":{"type":"number"},"accel":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}}}}"#;

/// A JSON log: `/imu/seat` with a jsonschema (acceleration in g, time in a field), `/deck/mid`
/// without a schema (m/s2, log time).
fn json_log(path: &Path, jitter: bool) {
    let steps = (FS * SECONDS) as usize;
    write_mcap(
        path,
        &[
            Channel {
                topic: "/imu/seat",
                schema: Some(("Seat", "jsonschema", SEAT_SCHEMA.as_bytes().to_vec())),
                encoding: "json",
            },
            Channel {
                topic: "/deck/mid",
                schema: None,
                encoding: "json",
            },
        ],
        steps,
        |k, step| {
            let mut t = step as f64 / FS;
            if jitter && k == 0 && step % 2 == 1 {
                t += 0.3 / FS;
            }
            let log_time = (step as f64 / FS * 1e9).round() as u64;
            let body = if k == 0 {
                format!(
                    r#"{{"stamp":{t},"accel":{{"x":0.0,"y":0.0,"z":{}}}}}"#,
                    seat_g(t)
                )
            } else {
                format!(r#"{{"values":[0.0,{}]}}"#, deck(t))
            };
            Some((log_time, body.into_bytes()))
        },
    );
}

fn map(text: &str) -> ChannelMap {
    ChannelMap::parse(&SourceFile::from_text("map.toml", text)).unwrap()
}

/// A table read back: its record batches.
struct Read(Vec<RecordBatch>);

impl Read {
    fn num_rows(&self) -> usize {
        self.0.iter().map(|b| b.num_rows()).sum()
    }
}

fn batch(dir: &Path, name: &str) -> Read {
    Read(
        table::read_table(&table::table_path(dir, name))
            .unwrap()
            .batches,
    )
}

fn strings(t: &Read, col: &str) -> Vec<Option<String>> {
    let mut out = Vec::new();
    for b in &t.0 {
        let a = b
            .column_by_name(col)
            .unwrap()
            .as_any()
            .downcast_ref::<StringArray>()
            .unwrap();
        out.extend((0..a.len()).map(|i| (!a.is_null(i)).then(|| a.value(i).to_string())));
    }
    out
}

fn floats(t: &Read, col: &str) -> Vec<Option<f64>> {
    let mut out = Vec::new();
    for b in &t.0 {
        let a = b
            .column_by_name(col)
            .unwrap()
            .as_any()
            .downcast_ref::<Float64Array>()
            .unwrap();
        out.extend((0..a.len()).map(|i| (!a.is_null(i)).then(|| a.value(i))));
    }
    out
}

fn bools(t: &Read, col: &str) -> Vec<bool> {
    let mut out = Vec::new();
    for b in &t.0 {
        let a = b
            .column_by_name(col)
            .unwrap()
            .as_any()
            .downcast_ref::<BooleanArray>()
            .unwrap();
        out.extend((0..a.len()).map(|i| a.value(i)));
    }
    out
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        ((got - want) / want).abs() <= rel,
        "{what}: got {got}, want {want} (rel. tolerance {rel})"
    );
}

#[test]
fn json_log_through_a_map_gives_the_oracle_values() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("field_trip_07.mcap");
    json_log(&log, false);
    let out = dir.path().join("out");
    let tables = analysis::analyze_logs(
        std::slice::from_ref(&log),
        Some(&map(MAP)),
        &AnalysisOptions {
            vertical_f0_hz: Some(2.586),
            ..AnalysisOptions::default()
        },
    );
    tables.write(&out).unwrap();

    let runs = batch(&out, "runs");
    assert_eq!(strings(&runs, "status"), vec![Some("ok".into())]);
    // No wvbi.run metadata: the file stem is the run id, and the notes say so.
    assert_eq!(strings(&runs, "run_id"), vec![Some("field_trip_07".into())]);
    let notes = strings(&runs, "notes")[0].clone().unwrap();
    assert!(notes.contains("file stem"), "{notes}");
    assert!(!notes.contains("resampled"), "{notes}");

    let comfort = batch(&out, "comfort");
    assert_eq!(comfort.num_rows(), 1);
    assert_eq!(strings(&comfort, "weighting"), vec![Some("Wk".into())]);
    assert_eq!(
        strings(&comfort, "weighting_method"),
        vec![Some("filter".into())]
    );
    assert_eq!(strings(&comfort, "location"), vec![Some("seat".into())]);
    // The reference sheet's |Wk(4 Hz)| / sqrt(2) for a 1 m/s2 sine (the log is in g).
    close(
        floats(&comfort, "weighted_rms_mps2")[0].unwrap(),
        0.683900,
        0.005,
        "a_w",
    );
    // 4 Hz at 1 kHz: the crest falls half a sample from the nearest sample.
    let sampled_peak = (PI * SEAT_HZ / FS).cos();
    close(
        floats(&comfort, "unweighted_peak_mps2")[0].unwrap(),
        sampled_peak,
        1e-9,
        "peak",
    );
    // The weighting filter starts from rest: its onset transient lifts max |a_w| a few percent
    // above the steady-state crest factor sqrt(2).
    close(
        floats(&comfort, "crest_factor")[0].unwrap(),
        2f64.sqrt(),
        0.05,
        "crest",
    );
    // VDV of a sine of amplitude A: A (3T/8)^(1/4), weighted: |Wk| (3T/8)^(1/4).
    let vdv = 0.967181 * (3.0 * SECONDS / 8.0).powf(0.25);
    close(floats(&comfort, "vdv_mps175")[0].unwrap(), vdv, 0.01, "vdv");
    close(
        floats(&comfort, "sample_rate_hz")[0].unwrap(),
        FS,
        1e-9,
        "fs",
    );

    let env = batch(&out, "peak_envelope");
    assert_eq!(env.num_rows(), 1);
    close(
        floats(&env, "peak_mps2")[0].unwrap(),
        DECK_AMP,
        1e-12,
        "deck peak",
    );
    close(
        floats(&env, "time_of_peak_s")[0].unwrap(),
        0.1,
        1e-9,
        "peak time",
    );
    assert_eq!(floats(&env, "x_m"), vec![Some(77.0)]);
    close(
        floats(&env, "limit_mps2")[0].unwrap(),
        0.5 * 2.586f64.sqrt(),
        1e-12,
        "a_lim",
    );

    // One-third-octave bands by FFT summation: an on-bin tone's band holds its rms exactly, and
    // every other band (nearly) nothing; limits at the exact mid-band frequency.
    let oct = batch(&out, "third_octave");
    let (ol, oc, of, orms, olim, orat) = (
        strings(&oct, "location"),
        strings(&oct, "limit_curve"),
        floats(&oct, "band_center_hz"),
        floats(&oct, "rms_mps2"),
        floats(&oct, "limit_mps2"),
        floats(&oct, "ratio_to_limit"),
    );
    let band = |loc: &str, curve: &str, index: i32| {
        let fc = 10f64.powf(index as f64 / 10.0);
        (0..oct.num_rows())
            .find(|&i| {
                ol[i].as_deref() == Some(loc)
                    && oc[i].as_deref() == Some(curve)
                    && (of[i].unwrap() - fc).abs() < 1e-9
            })
            .map(|i| (orms[i].unwrap(), olim[i], orat[i]))
            .unwrap_or_else(|| panic!("no band {index} of {loc} {curve}"))
    };
    let fdp = "iso2631_1978_fdp_1min_vertical";
    let (r, lim, ratio) = band("seat", fdp, 6); // 3.98 Hz holds the 4 Hz tone
    close(r, 1.0 / 2f64.sqrt(), 1e-9, "seat band rms");
    let fc = 10f64.powf(0.6);
    close(
        lim.unwrap(),
        2.8 * (4.0 / fc).sqrt(),
        1e-6,
        "FDP 1 min at 3.98 Hz",
    );
    close(ratio.unwrap(), r / lim.unwrap(), 1e-12, "ratio");
    assert!(band("seat", fdp, 10).0 < 1e-9, "no energy at 10 Hz");
    assert!(
        oc.iter()
            .any(|c| c.as_deref() == Some("iso2631_1978_reduced_comfort_1min_vertical"))
    );
    let (r, lim, _) = band("mid_span", "iso2631_2_base_vertical", 4); // 2.51 Hz holds 2.5 Hz
    close(r, DECK_AMP / 2f64.sqrt(), 1e-9, "deck band rms");
    close(
        lim.unwrap(),
        0.01 / 10f64.powf(0.4).sqrt(),
        1e-3,
        "ISO 2631-2 base at 2.51 Hz",
    );

    // Hann amplitude spectrum: an on-bin tone reads its amplitude.
    let spectra = batch(&out, "spectra");
    let loc = strings(&spectra, "location");
    let kind = strings(&spectra, "spectrum");
    let f = floats(&spectra, "frequency_hz");
    let a = floats(&spectra, "amplitude_mps2");
    let at = |l: &str, hz: f64| {
        (0..spectra.num_rows())
            .find(|&i| {
                loc[i].as_deref() == Some(l)
                    && kind[i].as_deref() == Some("amplitude")
                    && (f[i].unwrap() - hz).abs() < 1e-9
            })
            .and_then(|i| a[i])
            .unwrap()
    };
    close(at("seat", SEAT_HZ), 1.0, 1e-9, "seat amplitude");
    close(at("mid_span", DECK_HZ), DECK_AMP, 1e-9, "deck amplitude");
    assert!(kind.iter().any(|k| k.as_deref() == Some("psd")));
}

#[test]
fn irregular_timestamps_are_resampled_and_said() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("jitter.mcap");
    json_log(&log, true);
    let tables = analysis::analyze_logs(&[log], Some(&map(MAP)), &AnalysisOptions::default());
    let run = &tables.runs[0];
    assert_eq!(run.status, "ok", "{:?}", run.error);
    let notes = run.notes.clone().unwrap();
    assert!(notes.contains("irregular timestamps"), "{notes}");
    assert!(notes.contains("resampled to a uniform"), "{notes}");
    // Interpolation between jittered samples of a 4 Hz sine at 1 kHz barely changes a_w.
    close(
        tables.comfort[0].weighted_rms_mps2,
        0.683900,
        0.01,
        "a_w after resampling",
    );
}

const IMU_MSG: &str = "\
std_msgs/Header header
geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
";

/// A sensor_msgs/Imu-like CDR message, serialised by hand (independently of wvbi's encoder).
fn imu_cdr(sec: i32, nanosec: u32, z: f64) -> Vec<u8> {
    let mut b = vec![0x00, 0x01, 0x00, 0x00];
    b.extend_from_slice(&sec.to_le_bytes());
    b.extend_from_slice(&nanosec.to_le_bytes());
    b.extend_from_slice(&5u32.to_le_bytes());
    b.extend_from_slice(b"seat\0");
    while (b.len() - 4) % 8 != 0 {
        b.push(0);
    }
    for v in [0.0, 0.0, z] {
        b.extend_from_slice(&f64::to_le_bytes(v));
    }
    for _ in 0..9 {
        b.extend_from_slice(&0.0f64.to_le_bytes());
    }
    b
}

#[test]
fn cdr_log_with_a_foreign_ros2msg_schema() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("ros_bag.mcap");
    let steps = (FS * SECONDS) as usize;
    write_mcap(
        &log,
        &[Channel {
            topic: "/imu",
            schema: Some((
                "sensor_msgs/msg/Imu",
                "ros2msg",
                IMU_MSG.as_bytes().to_vec(),
            )),
            encoding: "cdr",
        }],
        steps,
        |_, step| {
            let ns = (step as f64 / FS * 1e9).round() as u64;
            let t = step as f64 / FS;
            let z = (2.0 * PI * SEAT_HZ * t).sin();
            Some((
                ns,
                imu_cdr((ns / 1_000_000_000) as i32, (ns % 1_000_000_000) as u32, z),
            ))
        },
    );
    let m = map(
        "[[signal]]\ntopic = \"/imu\"\nfield = \"linear_acceleration.z\"\nlocation = \"seat\"\nkind = \"seat\"\naxis = \"vertical\"\nunit = \"m/s2\"\ntime_field = \"header.stamp\"\n",
    );
    let tables = analysis::analyze_logs(&[log], Some(&m), &AnalysisOptions::default());
    assert_eq!(tables.runs[0].status, "ok", "{:?}", tables.runs[0].error);
    close(
        tables.comfort[0].weighted_rms_mps2,
        0.683900,
        0.005,
        "a_w via CDR",
    );
}

#[test]
fn map_and_log_errors_are_clear_and_one_bad_log_does_not_stop_the_others() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.mcap");
    json_log(&good, false);
    let not_mcap = dir.path().join("notes.mcap");
    std::fs::write(&not_mcap, "not a log").unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let corrupt = dir.path().join("corrupt.mcap");
    let mut damaged = bytes.clone();
    let n = damaged.len();
    // Damage the summary section (near the end, before the footer): the footer still ends it.
    for b in &mut damaged[n - 200..n - 60] {
        *b ^= 0xa5;
    }
    std::fs::write(&corrupt, &damaged).unwrap();
    let missing = dir.path().join("absent.mcap");

    let paths: Vec<PathBuf> = vec![good.clone(), not_mcap, corrupt, missing, good.clone()];
    let tables = analysis::analyze_logs(&paths, Some(&map(MAP)), &AnalysisOptions::default());
    let status: Vec<&str> = tables.runs.iter().map(|r| r.status.as_str()).collect();
    assert_eq!(status, vec!["ok", "failed", "failed", "failed", "ok"]);
    let errors: Vec<String> = tables
        .runs
        .iter()
        .map(|r| r.error.clone().unwrap_or_default())
        .collect();
    assert!(errors[1].contains("not an MCAP file"), "{}", errors[1]);
    assert!(errors[2].contains("damaged MCAP"), "{}", errors[2]);
    assert!(errors[3].contains("absent.mcap"), "{}", errors[3]);
    assert_eq!(tables.comfort.len(), 2);

    // A missing channel, a field that is not there (with and without a schema), a non-numeric
    // field: failed rows whose error names the signal, the topic and the field.
    let cases = [
        (
            MAP.replace("/deck/mid", "/deck/nowhere"),
            "no channel `/deck/nowhere`",
        ),
        (
            MAP.replace("accel.z", "accel.q"),
            "JSON schema has no property `q`",
        ),
        (
            MAP.replace("values[1]", "values[5]"),
            "index [5] is out of range",
        ),
        (MAP.replace("values[1]", "vals"), "no field `vals`"),
        (MAP.replace("\"accel.z\"", "\"accel\""), "not a number"),
    ];
    for (text, needle) in cases {
        let t = analysis::analyze_logs(
            std::slice::from_ref(&good),
            Some(&map(&text)),
            &AnalysisOptions::default(),
        );
        let e = t.runs[0].error.clone().unwrap_or_default();
        assert_eq!(t.runs[0].status, "failed");
        assert!(e.contains(needle), "want {needle:?} in {e:?}");
        assert!(e.contains("signal["), "{e}");
    }
    // An unknown unit is refused when the map is read, with its line.
    let e = ChannelMap::parse(&SourceFile::from_text(
        "m.toml",
        MAP.replace("\"g\"", "\"furlong/s2\""),
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("m.toml:8:") && e.contains("unit `furlong/s2` is not known"),
        "{e}"
    );
}

#[test]
fn nan_samples_leave_that_signal_out_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("nan.mcap");
    let steps = 4000;
    write_mcap(
        &log,
        &[
            Channel {
                topic: "/a",
                schema: None,
                encoding: "json",
            },
            Channel {
                topic: "/b",
                schema: None,
                encoding: "json",
            },
        ],
        steps,
        |k, step| {
            let t = step as f64 / FS;
            let v = if k == 0 && step == 1234 {
                "null".to_string()
            } else {
                format!("{}", deck(t))
            };
            Some((
                (t * 1e9).round() as u64,
                format!(r#"{{"v":{v}}}"#).into_bytes(),
            ))
        },
    );
    let m = map(
        "[[signal]]\ntopic = \"/a\"\nfield = \"v\"\nlocation = \"a\"\nkind = \"seat\"\naxis = \"vertical\"\nunit = \"m/s2\"\n\
         [[signal]]\ntopic = \"/b\"\nfield = \"v\"\nlocation = \"b\"\nkind = \"seat\"\naxis = \"vertical\"\nunit = \"m/s2\"\n",
    );
    let t = analysis::analyze_logs(&[log], Some(&m), &AnalysisOptions::default());
    assert_eq!(t.runs[0].status, "ok");
    let notes = t.runs[0].notes.clone().unwrap();
    assert!(
        notes.contains("1 non-finite samples (first at 1.234000 s)"),
        "{notes}"
    );
    assert!(notes.contains("not analysed"), "{notes}");
    let locations: Vec<&str> = t.comfort.iter().map(|r| r.location.as_str()).collect();
    assert_eq!(locations, vec!["b"]);
}

#[test]
fn cli_analyze_writes_every_table() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("m.mcap");
    json_log(&log, false);
    let map_path = dir.path().join("map.toml");
    std::fs::write(&map_path, MAP).unwrap();
    let bad = dir.path().join("bad.mcap");
    std::fs::write(&bad, "x").unwrap();
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .arg("analyze")
        .arg(&log)
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .arg("--map")
        .arg(&map_path)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    // Some inputs failed: exit code 3 (issue 12 part 7), the tables still written.
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("2 logs analysed, 1 failed"), "{err}");
    // Every table of the analyze stage (the tables over a sweep's runs are the aggregate
    // stage's; `identified_modes`, `stabilization` and `setup_modes` are `wvbi identify`'s).
    for (name, _) in table::all_tables() {
        if [
            "critical_wind",
            "overturning_probability",
            "fragility",
            "inputs",
            "paper_comparison",
            "identified_modes",
            "stabilization",
            "setup_modes",
            // A sweep's runs' bridge modes, from their bridge files (a log has none).
            "modes",
        ]
        .contains(&name)
            || table::WIND_MANAGEMENT_TABLES.contains(&name)
            || table::DESIGN_TABLES.contains(&name)
            || table::SEARCH_TABLES.contains(&name)
            || table::YEAR_TABLES.contains(&name)
            || table::LADDER_TABLES.contains(&name)
        {
            continue;
        }
        assert!(table::table_path(&out, name).exists(), "{name}");
    }
    let runs = batch(&out, "runs");
    assert_eq!(bools(&runs, "truncated"), vec![false, false]);
    // A bad map is an error before any log is read.
    std::fs::write(
        &map_path,
        MAP.replace("kind = \"deck\"", "kind = \"bridge\""),
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args([
            "analyze".as_ref(),
            log.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
            "--map".as_ref(),
            map_path.as_os_str(),
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("map.toml:") && err.contains("bridge"), "{err}");
}
