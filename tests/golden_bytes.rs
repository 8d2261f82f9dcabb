//! The bytes of the embedded quick pipeline, pinned: the sha256 of one of its logs and of every
//! sweep table (`runs` holds every log's sha256), in `tests/golden/quick.toml`. A change of
//! bytes fails here with its first difference: for the log, the metadata key, the channel list
//! or the first channel and 1 s window whose messages differ (per-window digests of the times
//! and the values' bits are pinned too), or that the messages are the same and only the layout
//! or the codec changed; for a table, the columns whose values differ.
//!
//! An intended change (a new log schema version, a fix that moves numbers) updates the pin in
//! the same commit: `WVBI_UPDATE_GOLDEN=1 cargo test --release --test golden_bytes`, and the
//! diff of `tests/golden/quick.toml` shows what moved.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use wvbi::log::LogReader;
use wvbi::pipeline::{self, NoProgress, Pipeline, RunOptions};

/// The run whose log is pinned in detail.
const WIND_MPS: f64 = 20.0;
const VEHICLE_KMH: f64 = 80.0;
/// The window of the per-window digests, ns (the writer's).
const WINDOW_NS: u64 = 1_000_000_000;

#[derive(Debug, Serialize, Deserialize, PartialEq)]
struct Golden {
    log: LogPin,
    /// Per table file name.
    tables: BTreeMap<String, TablePin>,
}

#[derive(Debug, Serialize, Deserialize, PartialEq)]
struct LogPin {
    run_id: String,
    sha256: String,
    bytes: u64,
    /// The `wvbi.run` record.
    run: BTreeMap<String, String>,
    /// Per channel, in the log's order: the digest of each 1 s window.
    channels: BTreeMap<String, Vec<String>>,
}

#[derive(Debug, Serialize, Deserialize, PartialEq)]
struct TablePin {
    sha256: String,
    rows: usize,
    /// Per column: the digest of its values (the Arrow buffers).
    columns: BTreeMap<String, String>,
}

fn short(h: Sha256) -> String {
    h.finalize()[..8]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn sha256_file(path: &Path) -> (String, u64) {
    let bytes = std::fs::read(path).unwrap();
    (wvbi::log::run::sha256_hex(&bytes), bytes.len() as u64)
}

fn log_pin(path: &Path, run_id: &str) -> LogPin {
    let (sha256, bytes) = sha256_file(path);
    let log = LogReader::open(path).unwrap();
    let run = log.run_entries().unwrap().clone();
    let channels = log
        .channels()
        .iter()
        .map(|c| {
            let d = log.read_channel(&c.topic).unwrap();
            let mut windows: Vec<Sha256> = Vec::new();
            let first = d.time_ns.first().copied().unwrap_or(0);
            for (m, t) in d.time_ns.iter().enumerate() {
                let w = ((t - first) / WINDOW_NS) as usize;
                while windows.len() <= w {
                    windows.push(Sha256::new());
                }
                windows[w].update(t.to_le_bytes());
                for v in &d.values[m * d.width..(m + 1) * d.width] {
                    windows[w].update(v.to_bits().to_le_bytes());
                }
            }
            (c.topic.clone(), windows.into_iter().map(short).collect())
        })
        .collect();
    LogPin {
        run_id: run_id.into(),
        sha256,
        bytes,
        run,
        channels,
    }
}

fn table_pin(path: &Path) -> TablePin {
    let (sha256, _) = sha256_file(path);
    let mut columns: BTreeMap<String, Sha256> = BTreeMap::new();
    let mut rows = 0;
    for batch in wvbi::table::batches(path).unwrap() {
        let batch = batch.unwrap();
        rows += batch.num_rows();
        for (field, array) in batch.schema().fields().iter().zip(batch.columns()) {
            let h = columns.entry(field.name().clone()).or_default();
            let data = array.to_data();
            for buffer in data.buffers() {
                h.update(buffer.as_slice());
            }
            if let Some(nulls) = data.nulls() {
                h.update(nulls.buffer().as_slice());
            }
        }
    }
    TablePin {
        sha256,
        rows,
        columns: columns.into_iter().map(|(k, h)| (k, short(h))).collect(),
    }
}

/// The quick pipeline's folder, pinned as it is now.
fn current(dir: &Path) -> Golden {
    let p = Pipeline::quick(&[]).unwrap();
    let options = RunOptions {
        jobs: 2,
        ..RunOptions::default()
    };
    pipeline::run_sweep(&p, dir, &options, &NoProgress).unwrap();
    let plan = pipeline::plan(&p).unwrap();
    let run = plan
        .runs
        .iter()
        .find(|r| {
            r.config.basic_wind_speed_mps == WIND_MPS && r.config.vehicle_speed_kmh == VEHICLE_KMH
        })
        .unwrap();
    let log = dir.join("logs").join(format!("{}.mcap", run.run_id));
    let mut tables = BTreeMap::new();
    let mut names: Vec<PathBuf> = std::fs::read_dir(dir.join("tables"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "parquet"))
        .collect();
    names.sort();
    for path in names {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        tables.insert(name, table_pin(&path));
    }
    Golden {
        log: log_pin(&log, &run.run_id),
        tables,
    }
}

/// The first difference between the pinned and the current log, one line.
fn log_difference(pinned: &LogPin, now: &LogPin) -> Option<String> {
    if pinned.sha256 == now.sha256 {
        return None;
    }
    if pinned.run_id != now.run_id {
        return Some(format!(
            "the run's id: {} pinned, {} now (its configuration changed)",
            pinned.run_id, now.run_id
        ));
    }
    for (key, value) in &pinned.run {
        let got = now.run.get(key);
        if got != Some(value) {
            return Some(format!(
                "`wvbi.run` key `{key}`: `{value}` pinned, `{}` now",
                got.map_or("(absent)", String::as_str)
            ));
        }
    }
    if let Some(key) = now.run.keys().find(|k| !pinned.run.contains_key(*k)) {
        return Some(format!("`wvbi.run` key `{key}` is new"));
    }
    let (a, b): (Vec<_>, Vec<_>) = (
        pinned.channels.keys().collect(),
        now.channels.keys().collect(),
    );
    if a != b {
        return Some(format!("the channels: {a:?} pinned, {b:?} now"));
    }
    for (topic, windows) in &pinned.channels {
        let got = &now.channels[topic];
        if let Some(w) = (0..windows.len().max(got.len())).find(|&w| windows.get(w) != got.get(w)) {
            return Some(format!(
                "channel `{topic}`: its messages first differ in window {w} ({w} to {} s of \
                 simulation time; {} windows pinned, {} now)",
                w + 1,
                windows.len(),
                got.len()
            ));
        }
    }
    Some(format!(
        "every message is the same (times and values, bit for bit), the file is not ({} bytes \
         pinned, {} now): the chunks' layout, the codec or an index changed",
        pinned.bytes, now.bytes
    ))
}

fn table_differences(
    pinned: &BTreeMap<String, TablePin>,
    now: &BTreeMap<String, TablePin>,
) -> Vec<String> {
    let mut out = Vec::new();
    for name in pinned
        .keys()
        .chain(now.keys().filter(|k| !pinned.contains_key(*k)))
    {
        match (pinned.get(name), now.get(name)) {
            (Some(a), Some(b)) if a.sha256 != b.sha256 => {
                let columns: Vec<&String> = a
                    .columns
                    .keys()
                    .chain(b.columns.keys().filter(|k| !a.columns.contains_key(*k)))
                    .filter(|c| a.columns.get(*c) != b.columns.get(*c))
                    .collect();
                out.push(format!(
                    "table {name}: {} rows pinned, {} now; the columns that differ: {}",
                    a.rows,
                    b.rows,
                    if columns.is_empty() {
                        "none (the file's encoding or metadata changed)".to_string()
                    } else {
                        columns
                            .iter()
                            .map(|c| c.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    }
                ));
            }
            (Some(_), None) => out.push(format!("table {name} is gone")),
            (None, Some(_)) => out.push(format!("table {name} is new")),
            _ => {}
        }
    }
    out
}

#[test]
fn the_quick_pipelines_bytes_are_the_pinned_ones() {
    let pin_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/quick.toml");
    let dir = tempfile::tempdir().unwrap();
    let now = current(dir.path());
    if std::env::var_os("WVBI_UPDATE_GOLDEN").is_some() {
        let text = format!(
            "# The pinned bytes of the embedded quick pipeline: tests/golden_bytes.rs. Written by\n\
             # `WVBI_UPDATE_GOLDEN=1 cargo test --release --test golden_bytes`; commit it with the\n\
             # change that moved the bytes, and say why.\n\n{}",
            toml::to_string(&now).unwrap()
        );
        std::fs::create_dir_all(pin_path.parent().unwrap()).unwrap();
        std::fs::write(&pin_path, text).unwrap();
        eprintln!("wrote {}", pin_path.display());
        return;
    }
    let pinned: Golden = toml::from_str(&std::fs::read_to_string(&pin_path).unwrap()).unwrap();
    let mut differences = Vec::new();
    if let Some(d) = log_difference(&pinned.log, &now.log) {
        differences.push(format!("log {}: {d}", pinned.log.run_id));
    }
    differences.extend(table_differences(&pinned.tables, &now.tables));
    assert!(
        differences.is_empty(),
        "the quick pipeline's bytes changed:\n  {}\nIf the change is intended, update the pin in \
         the same commit: WVBI_UPDATE_GOLDEN=1 cargo test --release --test golden_bytes",
        differences.join("\n  ")
    );
    // The pin says what it pins.
    assert_eq!(pinned, now);
}

/// The diagnosis finds what it is meant to: a value, a key, the layout, a column.
#[test]
fn the_first_difference_is_named() {
    let window = |h: &str| vec![h.to_string(), "b".into()];
    let log = LogPin {
        run_id: "r".into(),
        sha256: "s".into(),
        bytes: 10,
        run: [("seed".to_string(), "1".to_string())].into(),
        channels: [
            ("/a".to_string(), window("a")),
            ("/b".to_string(), window("a")),
        ]
        .into(),
    };
    let changed = |f: &dyn Fn(&mut LogPin)| {
        let mut l = LogPin {
            sha256: "t".into(),
            run: log.run.clone(),
            channels: log.channels.clone(),
            run_id: log.run_id.clone(),
            bytes: log.bytes,
        };
        f(&mut l);
        log_difference(&log, &l).unwrap()
    };
    assert_eq!(log_difference(&log, &log), None);
    assert!(
        changed(&|l| {
            l.run.insert("seed".into(), "2".into());
        })
        .contains("key `seed`")
    );
    assert!(
        changed(&|l| l.channels.get_mut("/b").unwrap()[1] = "c".into())
            .contains("channel `/b`: its messages first differ in window 1")
    );
    assert!(changed(&|l| l.bytes = 11).contains("every message is the same"));
    let table = |c: &str| TablePin {
        sha256: c.into(),
        rows: 1,
        columns: [
            ("x".to_string(), c.to_string()),
            ("y".to_string(), "0".to_string()),
        ]
        .into(),
    };
    let a = [("t.parquet".to_string(), table("1"))].into();
    let b = [("t.parquet".to_string(), table("2"))].into();
    assert_eq!(
        table_differences(&a, &b),
        ["table t.parquet: 1 rows pinned, 1 now; the columns that differ: x"]
    );
}
