//! The simulated monitoring campaign (`pipelines/monitoring.toml`: the Wild Bridge in the
//! turbulent wind alone, 600 s, 2 % accelerometer noise) identified by `wvbi identify --bridge`
//! from the log the simulator wrote, against the bridge model (issue 27 part 4).
//!
//! The oracles are not the identification's: the model's frequencies from the modal solver
//! (`wvbi modes`, checked against closed forms in tests/fe_oracles.rs), the damping from the
//! Rayleigh closed form zeta = alpha / (2 omega) + beta omega / 2 with the bridge's coefficients,
//! and the model's shape at the campaign's sensors (the pipeline's `sensors`, each at a deck path
//! node, positioned by `wvbi identify` from the log alone) from the node translations of the
//! nodes they sit on (vertical u_z + theta_x e at the sensor's offset e, lateral u_y), not from
//! the deck-line rows `--bridge` uses. Bounds (the issue's): the first six modes' frequencies
//! within 1 %, damping within 30 %, MAC at least 0.95.
//!
//! The figures `wvbi identify` writes (`DIR/report/*.svg`) are checked for what they must hold:
//! every physical pole drawn, each mode's figure naming its model partner.
//!
//! What the model leaves out and the record has: the aeroelastic forces of the 15 m/s wind
//! (stiffness and damping of their own), the HHT-alpha scheme's period error at dt = 2 ms
//! (below 0.02 % at 4 Hz) and its algorithmic damping.
//!
//! The pipeline's seed 0 is the test: with its 27 sensor channels the six MACs are 0.9998,
//! 0.9999, 0.952 (the second lateral mode, 3 % above the first vertical one: the closest to the
//! bound), 0.9998, 0.998, 0.999. The figures that follow were measured by hand (not a test) with
//! the campaign's former sensors, the sidewalk nodes every 10 m and C1; over seeds 1-9: every frequency within 0.35 % in all ten records, but 3 of the 60 mode checks miss a
//! bound: damping +38 % (seed 3, mode 6) and +57 % (seed 7, mode 4), and mode 3's MAC with C1
//! among the sensors 0.943 (seed 1). Mode 4's damping is above the model's in 9 of the 10
//! records (median +15 %). At U_b = 5 m/s the same seeds 0-4 give mode 4 +12, +9, -1, +21, -2 %
//! (at 15 m/s +17, +15, +5, +26, +2 %): about 4 points are the wind's aerodynamic damping,
//! which the model's Rayleigh ratio leaves out; the rest, like seed 3's mode 6 (+39 % at 5 m/s
//! as well), follows the realisation (the same wind phases at both speeds): the scatter of a
//! 600 s record, larger than the 1 / sqrt(zeta omega T) floor of oma.md (8 % for mode 6).

use std::path::Path;

use wvbi::config::SourceFile;
use wvbi::model::{self, Bridge, ModalParams, ModeRequest};
use wvbi::table::{self, IdentifiedModeRow, StabilizationRow};

mod monitoring_campaign;
use monitoring_campaign::{campaign_sensors, node_shape};

/// The figures: the stabilization diagram draws one circle per physical pole of the
/// `stabilization` table; one shape figure per identified mode, naming its model partner; the
/// page `identify.html` shows every figure and each mode's row of the table.
fn check_figures(id: &Path, rows: &[IdentifiedModeRow]) {
    let record = &rows[0].record;
    let report = id.join("report");
    let svg = std::fs::read_to_string(report.join(format!("{record}_stabilization.svg"))).unwrap();
    let poles: Vec<StabilizationRow> =
        table::read_rows(&table::table_path(id, "stabilization")).unwrap();
    let physical = poles.iter().filter(|p| p.physical).count();
    assert_eq!(svg.matches("<circle").count(), physical);
    assert!(svg.contains("model order") && svg.contains("s1, (m/s2)^2/Hz"));
    for m in 1..=rows.iter().map(|r| r.mode).max().unwrap() {
        let svg = std::fs::read_to_string(report.join(format!("{record}_mode_{m}.svg"))).unwrap();
        let r = rows.iter().find(|r| r.mode == m).unwrap();
        let partner = format!("vs model mode {} at", r.model_mode.unwrap());
        assert!(svg.contains(&partner), "mode {m}");
    }
    // The page: every figure, and each mode's row with the table's frequency and partner.
    let page = std::fs::read_to_string(report.join("identify.html")).unwrap();
    let figures = std::fs::read_dir(&report)
        .unwrap()
        .map(|e| e.unwrap().file_name());
    for f in figures.filter(|f| f.to_string_lossy().ends_with(".svg")) {
        let img = format!("<img src=\"{}\"", f.to_string_lossy());
        assert!(page.contains(&img), "{img}");
    }
    for m in 1..=rows.iter().map(|r| r.mode).max().unwrap() {
        let r = rows.iter().find(|r| r.mode == m).unwrap();
        let row = format!(
            "<tr><td>{m}</td><td>{:.4} ({:.4})</td>",
            r.frequency_hz, r.frequency_sd_hz
        );
        let partner = format!(
            "<td>{}</td><td>{}</td>",
            r.model_mode.unwrap(),
            r.model_kind.as_deref().unwrap()
        );
        assert!(
            page.contains(&row) && page.contains(&partner),
            "mode {m}: {row} {partner}"
        );
    }
}

/// The sensors are positioned from the log alone: a bridge file that knows nothing of them (the
/// shipped one, without sensors, its control point C1 renamed away: the lookup a log without
/// sensors needs) gives the same channels and model partners.
fn the_sensors_are_positioned_from_the_log(log: &Path, dir: &Path, rows: &[IdentifiedModeRow]) {
    let text = std::fs::read_to_string("data/bridges/wild_bridge.toml").unwrap();
    let renamed = text.replace("{ name = \"C1\", x_m = 78.5", "{ name = \"C9\", x_m = 78.5");
    assert_ne!(renamed, text);
    let bridge = dir.join("renamed.toml");
    std::fs::write(&bridge, renamed).unwrap();
    let again = dir.join("renamed");
    monitoring_campaign::identify(log, &again, &bridge);
    let other: Vec<IdentifiedModeRow> =
        table::read_rows(&table::table_path(&again, "identified_modes")).unwrap();
    let partners = |r: &[IdentifiedModeRow]| -> Vec<(String, Option<i64>)> {
        r.iter()
            .map(|r| (r.channel.clone(), r.model_mode))
            .collect()
    };
    assert_eq!(partners(&other), partners(rows));
}

#[test]
fn the_monitoring_campaign_identifies_the_wild_bridge_model_modes() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let id = dir.path().join("identify");
    let log = monitoring_campaign::simulate(&run, &[]);
    let bridge_path = "data/bridges/wild_bridge.toml";
    monitoring_campaign::identify(&log, &id, Path::new(bridge_path));
    let rows: Vec<IdentifiedModeRow> =
        table::read_rows(&table::table_path(&id, "identified_modes")).unwrap();
    check_figures(&id, &rows);
    the_sensors_are_positioned_from_the_log(&log, dir.path(), &rows);
    let sensors = campaign_sensors();
    // Exactly the campaign's sensor channels, in its order.
    let channels: Vec<&str> = (rows.iter())
        .filter(|r| r.mode == 1)
        .map(|r| r.channel.as_str())
        .collect();
    let expected: Vec<String> = (sensors.iter())
        .flat_map(|s| {
            s.directions
                .iter()
                .map(move |d| format!("{} {}", s.name, d.name()))
        })
        .collect();
    assert_eq!(channels, expected);

    let bridge = Bridge::from_source(&SourceFile::read(Path::new(bridge_path)).unwrap()).unwrap();
    let (fe, modes, _) =
        model::analyse_modes(&bridge, ModeRequest::Count(6), ModalParams::default()).unwrap();
    let nodes = model::export::node_shapes(&fe, &modes);
    let (alpha, beta) = (
        bridge.damping.mass_coefficient_per_s,
        bridge.damping.stiffness_coefficient_s,
    );
    let identified = rows.iter().map(|r| r.mode).max().unwrap();
    for (k, f_model) in modes.frequencies_hz().iter().enumerate() {
        let omega = std::f64::consts::TAU * f_model;
        let zeta_model = alpha / (2.0 * omega) + beta * omega / 2.0;
        // The identified mode of the highest MAC over the sensors.
        let (mut best, mut best_mac) = (0, -1.0);
        for m in 1..=identified {
            let mode: Vec<&IdentifiedModeRow> = (rows.iter()).filter(|r| r.mode == m).collect();
            let channels: Vec<&str> = mode.iter().map(|r| r.channel.as_str()).collect();
            let shape: Vec<faer::c64> = (mode.iter())
                .map(|r| faer::c64::new(r.shape, r.shape_imag))
                .collect();
            let model_shape = node_shape(&bridge, &sensors, &nodes[k], &channels);
            let mac = wvbi::oma::mac_real(&shape, &model_shape);
            if mac > best_mac {
                (best, best_mac) = (m, mac);
            }
        }
        let r = rows.iter().find(|r| r.mode == best).unwrap();
        let f_err = r.frequency_hz / f_model - 1.0;
        let z_err = r.damping_ratio / zeta_model - 1.0;
        eprintln!(
            "model mode {}: {f_model:.4} Hz, zeta {zeta_model:.4}; identified mode {best}: {:.4} Hz ({:+.3} %), zeta {:.4} ({:+.1} %), MAC {best_mac:.4} (table: model mode {:?}, MAC {:.4})",
            k + 1,
            r.frequency_hz,
            100.0 * f_err,
            r.damping_ratio,
            100.0 * z_err,
            r.model_mode,
            r.model_mac.unwrap_or(f64::NAN),
        );
        assert!(f_err.abs() < 0.01, "mode {}: frequency", k + 1);
        assert!(z_err.abs() < 0.30, "mode {}: damping", k + 1);
        assert!(best_mac >= 0.95, "mode {}: MAC", k + 1);
        // `--bridge` paired it with the same model mode, at the model's frequency and damping.
        assert_eq!(r.model_mode, Some(k as i64 + 1));
        assert!((r.model_frequency_hz.unwrap() / f_model - 1.0).abs() < 1e-9);
        assert!((r.model_damping_ratio.unwrap() / zeta_model - 1.0).abs() < 1e-9);
        assert!(r.model_mac.unwrap() >= 0.95);
    }
}
