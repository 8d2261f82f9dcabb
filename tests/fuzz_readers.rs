//! Readers that survive anything: a bounded, deterministic mutation fuzz of every input format
//! wvbi reads (the MCAP log reader and the analysis on top of it, the channel map, the pipeline,
//! bridge, vehicle, wind and road TOML formats, the limit-curve CSVs). Each valid file is mutated
//! (bit flips, interesting bytes and integers, inserted, deleted, duplicated and cut ranges, and
//! for text formats token swaps of values and lines) and read back: the reader must return a value
//! or a typed error, never panic. A hang would stop the test (CI's time limit catches it); the
//! iteration counts keep the whole file well under a minute in release mode.
//!
//! The generator is a fixed splitmix64 stream, so a failure names its target, iteration and seed
//! and reproduces exactly. `WVBI_FUZZ_ITERATIONS` multiplies the counts for a longer local run.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use wvbi::analysis::{self, AnalysisOptions, ChannelMap};
use wvbi::config::SourceFile;
use wvbi::log::LogReader;
use wvbi::log::example::ExampleLog;

mod measured_map;
use measured_map::MAP;

/// splitmix64: small, fast, and the same numbers everywhere.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

fn scale() -> usize {
    std::env::var("WVBI_FUZZ_ITERATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1)
}

/// One to four byte-level mutations.
fn mutate_bytes(input: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = input.to_vec();
    for _ in 0..1 + rng.below(4) {
        let n = b.len();
        match rng.below(8) {
            0 if n > 0 => {
                let i = rng.below(n);
                b[i] ^= 1 << rng.below(8);
            }
            1 if n > 0 => {
                let i = rng.below(n);
                b[i] = [0u8, 0xff, 0x7f, 0x80, b'0', b'"', b'[', b'\n'][rng.below(8)];
            }
            2 if n >= 8 => {
                // An interesting little-endian integer over a length or an id.
                let i = rng.below(n - 7);
                let v: u64 = [0, 1, u64::MAX, u32::MAX as u64, 1 << 31, 1 << 40][rng.below(6)];
                let width = [1usize, 2, 4, 8][rng.below(4)];
                b[i..i + width].copy_from_slice(&v.to_le_bytes()[..width]);
            }
            3 => {
                let i = rng.below(n + 1);
                let extra: Vec<u8> = (0..1 + rng.below(16)).map(|_| rng.next() as u8).collect();
                b.splice(i..i, extra);
            }
            4 if n > 0 => {
                let i = rng.below(n);
                let len = 1 + rng.below((n - i).min(256));
                b.drain(i..i + len);
            }
            5 if n > 0 => {
                let i = rng.below(n);
                let len = 1 + rng.below((n - i).min(256));
                let copy = b[i..i + len].to_vec();
                let at = rng.below(n + 1);
                b.splice(at..at, copy);
            }
            6 if n > 0 => b.truncate(rng.below(n)),
            _ if n > 0 => {
                // A zeroed range (a hole from a failed copy).
                let i = rng.below(n);
                let len = 1 + rng.below((n - i).min(64));
                b[i..i + len].fill(0);
            }
            _ => b.push(rng.next() as u8),
        }
    }
    b
}

/// Token-level mutations of a text format: a value replaced by an odd one, a line deleted,
/// duplicated or swapped; then sometimes a byte mutation on top.
fn mutate_text(input: &str, rng: &mut Rng) -> Vec<u8> {
    const ODD: [&str; 16] = [
        "-1",
        "0",
        "1e308",
        "-1e308",
        "nan",
        "inf",
        "-inf",
        "18446744073709551615",
        "-9223372036854775808",
        "\"\"",
        "[]",
        "{}",
        "true",
        "\"x\"",
        "1e-320",
        "[0.0, -1.0]",
    ];
    let mut lines: Vec<String> = input.lines().map(str::to_string).collect();
    for _ in 0..1 + rng.below(3) {
        if lines.is_empty() {
            break;
        }
        let i = rng.below(lines.len());
        match rng.below(4) {
            0 => {
                if let Some(eq) = lines[i].find('=') {
                    lines[i] = format!("{}= {}", &lines[i][..eq], ODD[rng.below(ODD.len())]);
                }
            }
            1 => {
                lines.remove(i);
            }
            2 => {
                let l = lines[i].clone();
                lines.insert(rng.below(lines.len() + 1), l);
            }
            _ => {
                let j = rng.below(lines.len());
                lines.swap(i, j);
            }
        }
    }
    let text = lines.join("\n");
    if rng.below(3) == 0 {
        mutate_bytes(text.as_bytes(), rng)
    } else {
        text.into_bytes()
    }
}

/// Runs `read` on `iterations` mutations of `seed_input`; fails on the first panic with the
/// target, the iteration and the input written next to the test's temporary files.
fn fuzz(
    target: &str,
    seed_input: &[u8],
    text: bool,
    iterations: usize,
    dir: &Path,
    mut read: impl FnMut(&Path, &[u8]),
) {
    let mut rng = Rng(0x5eed ^ (target.len() as u64) ^ ((seed_input.len() as u64) << 20));
    let file = dir.join(format!("{}.input", target.replace(['/', ' '], "_")));
    for i in 0..iterations * scale() {
        let state = rng.0;
        let input = match (text, std::str::from_utf8(seed_input)) {
            (true, Ok(s)) if i % 4 != 3 => mutate_text(s, &mut rng),
            _ => mutate_bytes(seed_input, &mut rng),
        };
        std::fs::write(&file, &input).unwrap();
        let outcome = catch_unwind(AssertUnwindSafe(|| read(&file, &input)));
        if outcome.is_err() {
            let kept = dir.join(format!("{}.panic-{i}", target.replace(['/', ' '], "_")));
            std::fs::write(&kept, &input).unwrap();
            panic!(
                "{target}: iteration {i} (rng state {state:#x}) panicked; input kept at {}",
                kept.display()
            );
        }
    }
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn read_repo(path: &str) -> String {
    std::fs::read_to_string(repo(path)).unwrap()
}

/// Everything a reader of a log does: channels, ranges, decoded channels, metadata, config.
fn exercise_log(path: &Path, bytes: &[u8]) {
    let Ok(reader) = LogReader::from_bytes(path.to_path_buf(), bytes.to_vec()) else {
        return;
    };
    let _ = reader.run_record();
    let _ = reader.resolved_config();
    let topics: Vec<String> = reader.channels().iter().map(|c| c.topic.clone()).collect();
    for t in &topics {
        let _ = reader.time_range(t);
        let _ = reader.read_channel(t);
        let _ = reader.for_each_message(&[t.as_str()], |_, _, _| Ok(()));
    }
    let _ = analysis::extract::from_wvbi_log(&reader, None);
}

#[test]
fn log_reader_and_analysis_survive_mutations() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("seed.mcap");
    ExampleLog {
        duration_s: 2.0,
        rate_hz: 50.0,
        sidewalk_points: 4,
        ..ExampleLog::default()
    }
    .write(&log)
    .unwrap();
    let bytes = std::fs::read(&log).unwrap();
    fuzz("log", &bytes, false, 1500, dir.path(), exercise_log);
    // The whole analysis of a log file (rows and notes), on fewer mutations: it costs more.
    let options = AnalysisOptions::default();
    fuzz("analyze", &bytes, false, 150, dir.path(), |p, _| {
        let t = analysis::analyze_log(p, None, &options);
        assert_eq!(t.runs.len(), 1, "every log gets one runs row");
    });
}

#[test]
fn channel_map_survives_mutations() {
    let dir = tempfile::tempdir().unwrap();
    // The example log read through mutated maps, too (field paths into the wvbi messages).
    let log = dir.path().join("seed.mcap");
    ExampleLog {
        duration_s: 1.0,
        rate_hz: 50.0,
        sidewalk_points: 2,
        ..ExampleLog::default()
    }
    .write(&log)
    .unwrap();
    let reader = LogReader::open(&log).unwrap();
    let on_log = MAP
        .replace("/imu/seat", "/vehicle/seat/acceleration")
        .replace("accel.z", "vertical")
        .replace("time_field = \"stamp\"\n", "")
        .replace("/deck/mid", "/bridge/sidewalk/acceleration");
    for (name, seed) in [("map", MAP), ("map_on_log", on_log.as_str())] {
        fuzz(name, seed.as_bytes(), true, 400, dir.path(), |p, _| {
            if let Ok(map) = ChannelMap::read(p) {
                let _ = analysis::extract::from_map(&reader, &map);
            }
        });
    }
}

#[test]
fn toml_formats_survive_mutations() {
    let dir = tempfile::tempdir().unwrap();
    // Pipelines: the shipped quick pipeline with its data files copied beside it.
    let data = dir.path().join("data");
    for sub in ["bridges", "vehicles"] {
        std::fs::create_dir_all(data.join(sub)).unwrap();
    }
    let bridge = read_repo("data/bridges/wild_bridge.toml");
    let vehicle = read_repo("data/vehicles/high_sided_truck.toml");
    std::fs::write(data.join("bridges/wild_bridge.toml"), &bridge).unwrap();
    std::fs::write(data.join("vehicles/high_sided_truck.toml"), &vehicle).unwrap();
    let pipelines = dir.path().join("pipelines");
    std::fs::create_dir_all(&pipelines).unwrap();
    let quick = read_repo("pipelines/quick.toml");
    fuzz(
        "pipeline",
        quick.as_bytes(),
        true,
        300,
        &pipelines,
        |p, _| {
            let _ = wvbi::pipeline::Pipeline::read(p, &[]);
        },
    );
    fuzz(
        "bridge",
        bridge.as_bytes(),
        true,
        200,
        dir.path(),
        |p, _| {
            if let Ok(src) = SourceFile::read(p) {
                let _ = wvbi::model::Bridge::from_source(&src);
            }
        },
    );
    fuzz(
        "vehicle",
        vehicle.as_bytes(),
        true,
        300,
        dir.path(),
        |p, _| {
            if let Ok(src) = SourceFile::read(p) {
                let _ = wvbi::vehicle::Truck::from_source(&src);
            }
        },
    );
    for wind in ["data/wind/example.toml", "data/wind/line53.toml"] {
        let text = read_repo(wind);
        fuzz(wind, text.as_bytes(), true, 300, dir.path(), |p, _| {
            if let Ok(src) = SourceFile::read(p) {
                let _ = wvbi::excitation::wind_config::WindConfig::from_source(&src);
            }
        });
    }
    let road = read_repo("data/road/example.toml");
    fuzz("road", road.as_bytes(), true, 300, dir.path(), |p, _| {
        if let Ok(src) = SourceFile::read(p) {
            let _ = wvbi::excitation::road_config::RoadConfig::from_source(&src);
        }
    });
}

#[test]
fn limit_curves_survive_mutations() {
    let dir = tempfile::tempdir().unwrap();
    let curve = read_repo("data/limits/iso2631_2_base_vertical.csv");
    fuzz(
        "limit_curve",
        curve.as_bytes(),
        true,
        500,
        dir.path(),
        |_, b| {
            let text = String::from_utf8_lossy(b);
            let _ = wvbi::signal::LimitCurve::parse_csv("curve.csv", &text);
        },
    );
    let peaks = read_repo("data/limits/deck_peak_limits.csv");
    fuzz(
        "peak_limits",
        peaks.as_bytes(),
        true,
        500,
        dir.path(),
        |_, b| {
            let text = String::from_utf8_lossy(b);
            let _ = wvbi::signal::PeakLimits::parse_csv("peaks.csv", &text);
        },
    );
    // A limits folder with a mutated curve, as `--limits` reads it.
    let limits = dir.path().join("limits");
    std::fs::create_dir_all(&limits).unwrap();
    fuzz(
        "limits_dir",
        curve.as_bytes(),
        true,
        200,
        dir.path(),
        |_, b| {
            std::fs::write(limits.join("iso2631_2_base_vertical.csv"), b).unwrap();
            let _ = wvbi::analysis::limits::Limits::load(Some(&limits), &[1.0]);
        },
    );
}
