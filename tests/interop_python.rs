//! Interoperability with other readers: the Python `mcap` reader with `mcap-ros2-support` decodes
//! our logs and finds the same values; pyarrow, DuckDB, polars, pandas and fastparquet read every
//! table with the documented types and its parameter block. The Python packages are in .ci/requirements.txt (CI installs them). Without them the
//! test fails when `CI` is set and prints a skip notice otherwise.

mod chain_oracle;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::json;

use wvbi::analysis::{self, AnalysisOptions};
use wvbi::log::LogReader;
use wvbi::log::example::ExampleLog;

fn python_ready(modules: &str) -> bool {
    let ok = Command::new("python3")
        .args(["-c", &format!("import {modules}")])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ok {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but python3 cannot import {modules}: install .ci/requirements.txt");
        }
        eprintln!(
            "SKIPPED: python3 cannot import {modules}; `python3 -m pip install -r .ci/requirements.txt` to run this interoperability test"
        );
    }
    ok
}

fn run_script(script: &str, args: &[&std::ffi::OsStr]) {
    let path = format!("{}/tests/python/{script}", env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("python3")
        .arg(&path)
        .args(args)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{script} failed:\n{stdout}\n{stderr}");
    println!("{stdout}");
}

/// What the Rust side reads back, written as the expectation for the Python side.
fn expectation(log: &Path) -> serde_json::Value {
    let reader = LogReader::open(log).unwrap();
    let mut channels = BTreeMap::new();
    for c in reader.channels() {
        let d = reader.read_channel(&c.topic).unwrap();
        let mut fields = serde_json::Map::new();
        for f in d.spec.message.fields() {
            let per_message: Vec<serde_json::Value> = d
                .values
                .chunks_exact(d.width)
                .map(|m| {
                    if f.per_entry {
                        let n = d.spec.labels.len();
                        let start = d.spec.value_index(f.name, 0).unwrap();
                        json!(m[start..start + n])
                    } else {
                        json!(m[d.spec.value_index(f.name, 0).unwrap()])
                    }
                })
                .collect();
            fields.insert(f.name.to_string(), serde_json::Value::Array(per_message));
        }
        channels.insert(
            c.topic.clone(),
            json!({
                "schema": c.schema_name,
                "metadata": c.metadata,
                "times": d.time_ns,
                "fields": fields,
            }),
        );
    }
    let run = reader.run_entries().unwrap().clone();
    json!({
        "run": run,
        "config": reader.resolved_config().unwrap().unwrap(),
        "channels": channels,
    })
}

#[test]
fn python_mcap_reader_decodes_our_logs() {
    if !python_ready("mcap, mcap_ros2") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("example.mcap");
    ExampleLog {
        duration_s: 2.5,
        ..ExampleLog::default()
    }
    .write(&log)
    .unwrap();
    let expected = dir.path().join("expected.json");
    std::fs::write(&expected, serde_json::to_vec(&expectation(&log)).unwrap()).unwrap();
    run_script("check_log.py", &[log.as_os_str(), expected.as_os_str()]);
}

/// A log cut at 25 %, 50 % and 75 % of its bytes: wvbi's reader and the Python stream reader
/// find every channel up to about the cut (the chunks follow time across channels: within one
/// writer window of 1 s and two samples of the latest message read), and wvbi's analysis calls
/// the run `partial`, with the time each channel covers. The Python side runs when its
/// packages are there (always in CI).
fn check_cuts(log: &Path, rate_hz: f64) {
    let python = python_ready("mcap, mcap_ros2");
    let reader = LogReader::open(log).unwrap();
    let mut channels = BTreeMap::new();
    for c in reader.channels() {
        channels.insert(
            c.topic.clone(),
            reader.read_channel(&c.topic).unwrap().time_ns,
        );
    }
    assert!(channels.len() >= 3, "{channels:?}");
    let tolerance_ns = 1_000_000_000 + 2 * wvbi::log::step_time_ns(1, rate_hz);
    let dir = tempfile::tempdir().unwrap();
    let expected = dir.path().join("expected.json");
    std::fs::write(
        &expected,
        serde_json::to_vec(&json!({"tolerance_ns": tolerance_ns, "channels": channels})).unwrap(),
    )
    .unwrap();
    let bytes = std::fs::read(log).unwrap();
    for percent in [25, 50, 75] {
        let cut = dir.path().join(format!("cut{percent}.mcap"));
        std::fs::write(&cut, &bytes[..bytes.len() * percent / 100]).unwrap();
        let r = LogReader::open(&cut).unwrap();
        assert!(r.truncation().is_some(), "{percent} %");
        let ends: BTreeMap<&String, u64> = channels
            .keys()
            .map(|topic| {
                let t = r.read_channel(topic).unwrap().time_ns;
                assert!(!t.is_empty(), "{percent} %: {topic} has no message");
                assert_eq!(t[..], channels[topic][..t.len()], "{percent} %: {topic}");
                (topic, *t.last().unwrap())
            })
            .collect();
        let latest = *ends.values().max().unwrap();
        for (topic, end) in &ends {
            assert!(
                *end + tolerance_ns >= latest,
                "{percent} %: {topic} ends at {end} ns, the latest channel at {latest} ns"
            );
        }
        if python {
            run_script(
                "check_truncated_log.py",
                &[cut.as_os_str(), expected.as_os_str()],
            );
        }
        let t = analysis::analyze_logs(&[cut], None, &AnalysisOptions::default());
        let run = &t.runs[0];
        assert_eq!(run.status, "partial", "{percent} %: {:?}", run.error);
        // The channels the analysis reads, each with the time it covers.
        let notes = run.notes.as_deref().unwrap();
        for topic in [
            "/bridge/sidewalk/acceleration",
            "/bridge/control/acceleration",
            "/vehicle/seat/acceleration",
            "/vehicle/tyre/force",
            "/vehicle/position",
        ] {
            assert!(notes.contains(&format!("{topic} 0.000 to ")), "{notes}");
        }
    }
}

#[test]
fn a_cut_example_log_keeps_every_channel_up_to_the_cut() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("example.mcap");
    let example = ExampleLog {
        duration_s: 8.0,
        ..ExampleLog::default()
    };
    example.write(&log).unwrap();
    check_cuts(&log, example.rate_hz);
}

/// The log of one run of a shipped pipeline, as the sweep's simulator writes it.
fn simulator_log(pipeline: &str, wind_mps: f64, vehicle_kmh: f64, dir: &Path) -> (PathBuf, f64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(pipeline);
    let p = wvbi::pipeline::Pipeline::read(&path, &[]).unwrap();
    let plan = wvbi::pipeline::plan(&p).unwrap();
    let run = plan
        .runs
        .iter()
        .find(|r| {
            r.config.basic_wind_speed_mps == wind_mps && r.config.vehicle_speed_kmh == vehicle_kmh
        })
        .unwrap_or_else(|| panic!("{pipeline} has no run at {wind_mps} m/s, {vehicle_kmh} km/h"));
    let log = dir.join(format!("{}.mcap", run.run_id));
    wvbi::simulate::simulate_run(&run.config, &log).unwrap();
    (log, run.config.simulation.log_rate_hz)
}

/// The defect of log schema version 1: the simulator wrote one channel after the other, so a
/// cut log kept only the first. Its own logs, quick and paper, cut at 25, 50 and 75 %.
#[test]
fn a_cut_simulator_log_keeps_every_channel_up_to_the_cut() {
    let dir = tempfile::tempdir().unwrap();
    for (pipeline, wind, vehicle) in [
        ("pipelines/quick.toml", 20.0, 80.0),
        ("pipelines/paper.toml", 15.0, 100.0),
    ] {
        let (log, rate_hz) = simulator_log(pipeline, wind, vehicle, dir.path());
        check_cuts(&log, rate_hz);
        // Every message decodes with the Python ROS 2 decoder (Foxglove's schema and encoding).
        if python_ready("mcap, mcap_ros2") {
            let expected = dir.path().join("expected.json");
            std::fs::write(&expected, serde_json::to_vec(&expectation(&log)).unwrap()).unwrap();
            run_script("check_log.py", &[log.as_os_str(), expected.as_os_str()]);
        }
    }
}

#[test]
fn every_reader_reads_every_table_with_the_documented_types() {
    if !python_ready("pyarrow") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("example.mcap");
    ExampleLog::default().write(&log).unwrap();
    let bad = dir.path().join("bad.mcap");
    std::fs::write(&bad, "not a log").unwrap();
    let out = dir.path().join("out");
    let tables = analysis::analyze_logs(
        &[log, bad],
        None,
        &AnalysisOptions {
            vertical_f0_hz: Some(2.586),
            ..AnalysisOptions::default()
        },
    );
    // Every table has rows, so that the types are exercised, not only declared.
    assert!(!tables.comfort.is_empty() && !tables.third_octave.is_empty());
    assert!(!tables.peak_envelope.is_empty() && !tables.spectra.is_empty());
    assert!(!tables.safety.is_empty() && !tables.run_parameters.is_empty());
    tables.write(&out).unwrap();
    // The aggregate stage's table too, with a crossing and a censored seed (nulls).
    use wvbi::pipeline::tables::critical::{
        CriterionColumns, CriticalOptions, CurvePoint, critical_wind,
    };
    let points: Vec<CurvePoint> = [("0", 1.0), ("1", 0.3)]
        .into_iter()
        .flat_map(|(seed, scale)| {
            [0.0, 10.0, 20.0].map(|u| CurvePoint {
                group_json: "{}".into(),
                vehicle_speed_kmh: 100.0,
                seed: seed.into(),
                basic_wind_speed_mps: u,
                max_abs_ltr: Some(scale * u / 15.0),
            })
        })
        .collect();
    let columns = CriterionColumns {
        criterion: "raw".into(),
        axle: "any".into(),
        lowpass_hz: None,
        min_duration_s: 0.0,
        zone: "path".into(),
    };
    let critical = critical_wind(
        &points,
        &CriticalOptions {
            thresholds: vec![1.0],
            criterion: columns.clone(),
            quantile: 0.05,
        },
    );
    // Its parameter block: the group's solver.
    let group = wvbi::table::ParameterBlock::new(
        "group_json",
        [(
            "{}".to_string(),
            [(
                "solver".to_string(),
                wvbi::table::ParameterValue::Text("synthetic".into()),
            )]
            .into_iter()
            .collect(),
        )],
    )
    .unwrap();
    let ctx = wvbi::table::FileContext {
        parameters: group,
        ..wvbi::table::FileContext::none()
    };
    wvbi::table::write_table_with(&out, &critical, &ctx).unwrap();
    // And the probability tables of the same outcomes (two seeds: fractions and a fit).
    let (probability, fragility, _) =
        wvbi::pipeline::tables::probability::probability_tables(&points, &[1.0], &columns, 0.05);
    wvbi::table::write_table_with(&out, &probability, &ctx).unwrap();
    wvbi::table::write_table_with(&out, &fragility, &ctx).unwrap();
    // The report stage's comparison with the paper, on these tables: evaluated claims (a bool)
    // and not evaluable ones (nulls).
    let claims = wvbi::report::comparison::shipped_claims().unwrap();
    let comparison = wvbi::report::comparison::evaluate(
        &out,
        &claims,
        &wvbi::report::comparison::On::model(&wvbi::report::ModelSpec::default()),
    )
    .unwrap();
    assert!(comparison.iter().any(|r| r.reproduced.is_some()));
    assert!(comparison.iter().any(|r| r.reproduced.is_none()));
    wvbi::table::write_table(&out, &comparison).unwrap();
    write_identification_tables(&out);
    // What a folder stands on: the quick pipeline's declared inputs (numbers and nulls).
    let quick = wvbi::pipeline::Pipeline::read(Path::new("pipelines/quick.toml"), &[]).unwrap();
    let inputs: Vec<wvbi::table::InputRow> = (quick.declared_inputs.iter())
        .map(wvbi::pipeline::tables::inputs::row)
        .collect();
    wvbi::table::write_table(&out, &inputs).unwrap();
    // The modes of the Wild Bridge against paper Table 2 (targets paired and not: nulls).
    let bridge = std::fs::read_to_string("data/bridges/wild_bridge.toml").unwrap();
    let modes = wvbi::pipeline::runs::modes::ModeTable::new(
        "wild_bridge.toml",
        &bridge,
        &wvbi::analysis::ModesOptions {
            targets: Some("data/bridges/wild_bridge_modes.csv".into()),
            ..Default::default()
        },
    )
    .unwrap()
    .rows(&tables.runs[0].run_id, &bridge);
    assert!(
        modes.iter().any(|m| m.target_mode.is_some())
            && modes.iter().any(|m| m.target_mode.is_none())
    );
    let ctx = wvbi::table::FileContext {
        parameters: wvbi::table::ParameterBlock::from_text_rows(
            &tables.runs,
            &tables.run_parameters,
        )
        .unwrap(),
        ..wvbi::table::FileContext::none()
    };
    wvbi::table::write_table_with(&out, &modes, &ctx).unwrap();
    let docs = format!("{}/schemas/tables", env!("CARGO_MANIFEST_DIR"));
    // The example log states two parameters and its solver; the bad one none (nulls).
    let mut args: Vec<std::ffi::OsString> = vec![
        out.join("tables").into(),
        docs.into(),
        "--expect-parameters".into(),
        "basic_wind_speed_mps,vehicle_speed_kmh,solver".into(),
        "--optional".into(),
        // A design's and a search's tables are checked on a real study (tests/design_axis.rs),
        // the year's on tests/operator_year.rs's.
        format!(
            "{},{},{},{},{}",
            wvbi::table::WIND_MANAGEMENT_TABLES.join(","),
            wvbi::table::DESIGN_TABLES.join(","),
            wvbi::table::SEARCH_TABLES.join(","),
            wvbi::table::YEAR_TABLES.join(","),
            wvbi::table::LADDER_TABLES.join(",")
        )
        .into(),
    ];
    if std::env::var_os("CI").is_some() {
        args.push("--require-all".into());
    }
    let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    run_script("check_tables.py", &refs);
}

/// The chain of tests/oma_chain.rs (700 s at 20 Hz, 2 % sensor noise, realisation `seed`)
/// identified at the masses `masses` (1-based), as record `record`.
fn chain_log(record: &str, masses: &[usize], seed: u64) -> wvbi::analysis::identify::IdentifiedLog {
    use wvbi::analysis::map::Axis;
    use wvbi::analysis::model_match::ChannelOrigin;
    let c = chain_oracle::chain();
    let all = chain_oracle::simulate(&c, 700.0, 0.02, seed);
    let names: Vec<String> = masses
        .iter()
        .map(|i| format!("mass_{i} vertical"))
        .collect();
    let samples = masses.iter().map(|i| all[i - 1].clone()).collect();
    let record_data =
        wvbi::oma::Record::new(names.clone(), samples, chain_oracle::SAMPLE_RATE_HZ).unwrap();
    let params = wvbi::oma::OmaParams {
        max_frequency_hz: Some(9.0),
        ..wvbi::oma::OmaParams::new(0.8)
    };
    let origins = (masses.iter())
        .map(|i| ChannelOrigin {
            location: format!("mass_{i}"),
            axis: Axis::Vertical,
            label: None,
            x_m: Some(*i as f64),
            offset_m: None,
        })
        .collect();
    wvbi::analysis::identify::IdentifiedLog {
        record: record.into(),
        log_path: format!("{record}.mcap"),
        origins,
        channels: names,
        duration_s: record_data.duration_s(),
        sample_rate_hz: record_data.sample_rate_hz(),
        decimation: 1,
        identification: wvbi::oma::identify(&record_data, &params).unwrap(),
    }
}

/// `wvbi identify`'s tables from real identifications: the oracle chain of tests/oma_chain.rs
/// (`identified_modes`, `stabilization`), and the same chain measured in two setups (masses 1,
/// 2 and 3 roving, 4 and 5 the references, each setup its own realisation) merged by PoSER
/// (`setup_modes`).
fn write_identification_tables(out: &std::path::Path) {
    use wvbi::analysis::identify::{mode_rows, stabilization_rows};
    let log = chain_log("chain", &[1, 2, 3, 4, 5], 27);
    let (modes, poles) = (mode_rows(&log, None), stabilization_rows(&log));
    // Rows, and nulls in the nullable columns (the first order has no previous one).
    assert!(!modes.is_empty() && poles.iter().any(|p| p.frequency_change.is_none()));
    wvbi::table::write_table(out, &modes).unwrap();
    wvbi::table::write_table(out, &poles).unwrap();
    let setups = vec![
        chain_log("chain_a", &[1, 2, 4, 5], 28),
        chain_log("chain_b", &[3, 4, 5], 29),
    ];
    let merged = wvbi::analysis::multisetup::merge_logs(setups, &Default::default()).unwrap();
    let rows = wvbi::analysis::multisetup::setup_rows(&merged);
    assert!(rows.iter().any(|r| r.reference) && rows.iter().any(|r| !r.reference));
    wvbi::table::write_table(out, &rows).unwrap();
}
