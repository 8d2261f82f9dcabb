//! `wvbi identify --setups` (PoSER) on a simulated multi-setup survey of the Wild Bridge: the
//! monitoring campaign (`pipelines/monitoring.toml`: the turbulent wind alone, 600 s, 2 % sensor
//! noise) recorded in three setups, each its own run with its own seed (so its own wind), each
//! holding the reference stations S3 (x = 55.2 m) and S8 (x = 120.75 m) and its own roving
//! stations (S1, S2, S4; S5, S6; S7, S9), set through the pipeline's `sensors`; and a fourth
//! run holding all nine stations at once (the campaign's own sensors and seed, the record
//! tests/oma_monitoring.rs identifies).
//!
//! The oracles are not the merge's: the all-sensor record's own identification (one setup, no
//! scaling), and the bridge model's frequencies and shapes at the sensors (the modal solver's,
//! taken from the nodes the sensors sit on as tests/oma_monitoring.rs does). The bounds: for
//! the first six model modes (L1, V1, L2, V2, V3, T1) the merged frequency within 1 % of the
//! model's and the merged shape's MAC with the model's at least 0.95 (the single-setup test's
//! bounds); for the well-identified ones (the all-sensor record's shape at MAC >= 0.99 with the
//! model), the merged shape's MAC with the all-sensor shape at least 0.99, over all 27 channels.
//! The references sit off the arch's symmetry axis (x = 78.5 m) so that the antisymmetric
//! modes move them too (a mode still at a reference leaves the scale undetermined).
//!
//! Measured (these seeds; not the test's bounds): merged frequencies within 0.17 % of the
//! model's (spreads over the setups 0.0001-0.0074 Hz); merged MAC with the model 0.9999,
//! 0.9999, 0.988, 0.9998, 0.997, 0.9996; merged vs all-sensor MAC 0.9998, 0.9998, (0.906),
//! 0.9997, 0.999, 0.9986. Mode 3, the second lateral mode 3 % above the first vertical one, is
//! the one the all-sensor record identifies at MAC 0.952 with the model only (as in
//! tests/oma_monitoring.rs): not well identified there, so not an oracle for the merge (whose
//! MAC with the model is 0.988; its reference MACs in setups 2 and 3 are 0.964, 0.967, the
//! others' above 0.997). The simulations take about 5 s each (two at a time), the whole test
//! about 21 s (release), a fourth setup whose reference S3L moved under its name (an error
//! naming both setups) among them.

use std::path::{Path, PathBuf};

use wvbi::config::SourceFile;
use wvbi::model::{self, Bridge, DeckSensor, ModalParams, ModeRequest};
use wvbi::table::{self, IdentifiedModeRow, SetupModeRow};

mod monitoring_campaign;
use monitoring_campaign::{campaign_sensors, node_shape, wvbi};

const BRIDGE: &str = "data/bridges/wild_bridge.toml";
const REFERENCES: [&str; 2] = ["S3", "S8"];
const SETUPS: [(&[&str], u64); 3] = [
    (&["S1", "S2", "S4"], 1),
    (&["S5", "S6"], 2),
    (&["S7", "S9"], 3),
];
/// The model modes checked: L1, V1, L2, V2, V3, T1 (the single-setup test's six).
const MODES: usize = 6;

/// The `sensors = [...]` override of the stations `stations` (`S1` holds S1L and S1W).
fn sensors_override(all: &[DeckSensor], stations: &[&str]) -> String {
    let entries: Vec<String> = (all.iter())
        .filter(|s| stations.contains(&&s.name[..2]))
        .map(|s| {
            let dirs: Vec<String> = s
                .directions
                .iter()
                .map(|d| format!("\"{}\"", d.name()))
                .collect();
            format!(
                "{{ name = \"{}\", x_m = {:?}, offset_m = {:?}, directions = [{}] }}",
                s.name,
                s.x_m,
                s.offset_m,
                dirs.join(", ")
            )
        })
        .collect();
    format!("sensors=[{}]", entries.join(", "))
}

/// Simulates one setup into `out` (its own pipeline name, so its own run id).
fn simulate_setup(out: &Path, name: &str, sensors: &str, seed: u64) -> PathBuf {
    let name = format!("name=\"{name}\"");
    let seed = format!("sweep.seed=[{seed}]");
    monitoring_campaign::simulate(out, &[&name, sensors, &seed])
}

/// The rows of mode `m`, as (channel, complex shape) pairs.
fn shape_of(rows: &[IdentifiedModeRow], m: i64) -> Vec<(String, faer::c64)> {
    (rows.iter().filter(|r| r.mode == m))
        .map(|r| (r.channel.clone(), faer::c64::new(r.shape, r.shape_imag)))
        .collect()
}

/// The identified mode of the highest MAC with the model's shape, and that MAC.
fn best(rows: &[IdentifiedModeRow], model: impl Fn(&[String]) -> Vec<f64>) -> (i64, f64) {
    let modes = rows.iter().map(|r| r.mode).max().unwrap();
    (1..=modes)
        .map(|m| {
            let s = shape_of(rows, m);
            let channels: Vec<String> = s.iter().map(|(c, _)| c.clone()).collect();
            let shape: Vec<faer::c64> = s.iter().map(|(_, v)| *v).collect();
            (m, wvbi::oma::mac_real(&shape, &model(&channels)))
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
}

/// MAC of two identified shapes over the same channels (matched by name).
fn mac_by_channel(a: &[(String, faer::c64)], b: &[(String, faer::c64)]) -> f64 {
    assert_eq!(a.len(), b.len());
    let b: Vec<faer::c64> = (a.iter())
        .map(|(c, _)| {
            b.iter()
                .find(|(d, _)| d == c)
                .unwrap_or_else(|| panic!("{c}"))
                .1
        })
        .collect();
    let a: Vec<faer::c64> = a.iter().map(|(_, v)| *v).collect();
    wvbi::oma::mac(&a, &b)
}

/// The `setup_modes` rows say where each channel came from: the references in every setup,
/// each roving channel in its own setup only.
fn check_setup_rows(rows: &[SetupModeRow], all: &[DeckSensor]) {
    assert!(!rows.is_empty());
    for r in rows.iter().filter(|r| r.mode == 1) {
        let station = &r.channel[..2];
        assert_eq!(r.reference, REFERENCES.contains(&station), "{}", r.channel);
        if !r.reference {
            let (stations, _) = SETUPS[(r.setup - 1) as usize];
            assert!(
                stations.contains(&station),
                "{} in setup {}",
                r.channel,
                r.setup
            );
        }
        if r.setup == 1 {
            assert_eq!((r.scale, r.scale_imag, r.reference_mac), (1.0, 0.0, 1.0));
        }
    }
    let channels: usize = all.iter().map(|s| s.directions.len()).sum();
    let refs = 6;
    assert_eq!(
        rows.iter().filter(|r| r.mode == 1).count(),
        channels + 2 * refs
    );
}

#[test]
fn setups_merged_by_poser_give_the_all_sensor_shapes_and_the_model_frequencies() {
    let dir = tempfile::tempdir().unwrap();
    let all = campaign_sensors();
    let runs: Vec<(PathBuf, String, String, u64)> = (SETUPS.iter().enumerate())
        .map(|(k, (stations, seed))| {
            let mut with_refs = stations.to_vec();
            with_refs.extend(REFERENCES);
            let sensors = sensors_override(&all, &with_refs);
            let out = dir.path().join(format!("setup{}", k + 1));
            (out, format!("setup{}", k + 1), sensors, *seed)
        })
        .collect();
    // Two at a time: the all-sensor record beside setup 1, then setups 2 and 3.
    let simulate = |(out, name, sensors, seed): &(PathBuf, String, String, u64)| {
        simulate_setup(out, name, sensors, *seed)
    };
    let (full_log, mut logs) = std::thread::scope(|scope| {
        let full = scope.spawn(|| monitoring_campaign::simulate(&dir.path().join("full"), &[]));
        let first = simulate(&runs[0]);
        (full.join().unwrap(), vec![first])
    });
    logs.extend(std::thread::scope(|scope| {
        let second = scope.spawn(|| simulate(&runs[1]));
        let third = simulate(&runs[2]);
        [second.join().unwrap(), third]
    }));
    let (full_out, merged_out) = (dir.path().join("id_full"), dir.path().join("id_setups"));
    monitoring_campaign::identify(&full_log, &full_out, Path::new(BRIDGE));
    let mut args = vec!["identify", "--setups"];
    args.extend(logs.iter().map(|p| p.to_str().unwrap()));
    args.extend(["--out", merged_out.to_str().unwrap()]);
    let [min, max] = monitoring_campaign::band_hz();
    args.extend(["--min-frequency-hz", &min, "--max-frequency-hz", &max]);
    args.extend(["--bridge", BRIDGE]);
    let stdout = wvbi(&args);
    assert!(stdout.contains("3 setups merged"), "{stdout}");
    // The page: each setup's section and figures, and the merged record's section.
    let page = std::fs::read_to_string(merged_out.join("report/identify.html")).unwrap();
    assert!(page.contains("(merged, PoSER)"), "the merged section");
    assert_eq!(
        page.matches("_stabilization.svg\" alt").count(),
        3,
        "each setup's diagram"
    );

    let read = |out: &Path| -> Vec<IdentifiedModeRow> {
        table::read_rows(&table::table_path(out, "identified_modes")).unwrap()
    };
    let (full, merged) = (read(&full_out), read(&merged_out));
    let setup_rows: Vec<SetupModeRow> =
        table::read_rows(&table::table_path(&merged_out, "setup_modes")).unwrap();
    check_setup_rows(&setup_rows, &all);
    assert_eq!(
        shape_of(&merged, 1).len(),
        shape_of(&full, 1).len(),
        "every channel merged"
    );

    let bridge = Bridge::from_source(&SourceFile::read(Path::new(BRIDGE)).unwrap()).unwrap();
    let (fe, modes, _) =
        model::analyse_modes(&bridge, ModeRequest::Count(MODES), ModalParams::default()).unwrap();
    let nodes = model::export::node_shapes(&fe, &modes);
    for (k, f_model) in modes.frequencies_hz().iter().enumerate() {
        let model = |channels: &[String]| node_shape(&bridge, &all, &nodes[k], channels);
        let (fm, full_mac) = best(&full, model);
        let (mm, merged_mac) = best(&merged, model);
        let r = merged.iter().find(|r| r.mode == mm).unwrap();
        let per_setup: Vec<String> = (setup_rows.iter())
            .filter(|s| s.mode == mm && s.channel == "S3L vertical")
            .map(|s| format!("{:.4} Hz (ref MAC {:.4})", s.frequency_hz, s.reference_mac))
            .collect();
        let f_err = r.frequency_hz / f_model - 1.0;
        let between = mac_by_channel(&shape_of(&merged, mm), &shape_of(&full, fm));
        let f_full = full.iter().find(|r| r.mode == fm).unwrap().frequency_hz;
        eprintln!(
            "model mode {}: {f_model:.4} Hz; merged mode {mm}: {:.4} Hz ({:+.3} %, spread {:.4}), MAC with the model {merged_mac:.4}; all-sensor mode {fm}: {f_full:.4} Hz, MAC with the model {full_mac:.4}; merged vs all-sensor MAC {between:.4}; setups: {}",
            k + 1,
            r.frequency_hz,
            100.0 * f_err,
            r.frequency_sd_hz,
            per_setup.join(", ")
        );
        assert!(f_err.abs() < 0.01, "mode {}: frequency", k + 1);
        assert!(merged_mac >= 0.95, "mode {}: MAC with the model", k + 1);
        if full_mac >= 0.99 {
            assert!(
                between >= 0.99,
                "mode {}: MAC with the all-sensor shape",
                k + 1
            );
        }
        assert_eq!(
            r.model_mode,
            Some(k as i64 + 1),
            "--bridge pairs it with its model mode"
        );
    }
    a_moved_reference_is_an_error_naming_both_setups(dir.path(), &all, &logs[0]);
}

/// A reference sensor moved under its name (S3L to S2's station) in a fourth setup: merging it
/// with setup 1 is an error naming the channel, both logs and both positions, after each log
/// was identified (no tables written).
fn a_moved_reference_is_an_error_naming_both_setups(dir: &Path, all: &[DeckSensor], first: &Path) {
    let moved = sensors_override(all, &["S3", "S5", "S8"]).replace("x_m = 55.1667", "x_m = 36.25");
    let log = simulate_setup(&dir.join("moved"), "moved", &moved, 4);
    let out = dir.join("id_moved");
    let [min, max] = monitoring_campaign::band_hz();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args([
            "identify",
            "--setups",
            first.to_str().unwrap(),
            log.to_str().unwrap(),
        ])
        .args([
            "--min-frequency-hz",
            &min,
            "--max-frequency-hz",
            &max,
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    eprintln!("{stderr}");
    let (a, b) = (first.display().to_string(), log.display().to_string());
    for part in [
        "channel `S3L vertical`",
        "x = 55.1667 m",
        "x = 36.25 m",
        &a,
        &b,
    ] {
        assert!(stderr.contains(part), "{part}: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!table::table_path(&out, "identified_modes").exists());
}

#[test]
fn one_setup_is_an_error_before_any_log_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args([
            "identify",
            "--setups",
            "only.mcap",
            "--min-frequency-hz",
            "0.9",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("--setups") && stderr.contains("at least two setups, got 1: only.mcap"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}
