//! `[deck] sensors` (issue 27 part 2): the bridge file's accelerometers, checked when the file is
//! read, set by a pipeline's `sensors`, and recorded by the simulator as a control point is.
//!
//! The oracles are other outputs of the same run, through other code: a sensor at a deck node on
//! the sidewalk line records the sidewalk channel's entry of that node bit for bit (the sidewalk's
//! node rows, dotted in blocks of four), and a sensor between two nodes the control point at the
//! same x and offset (the deck line's interpolation, oracle-tested against the closed-form beam
//! under a moving mass in tests/sprung_mass.rs); with `sensor_noise` the noise is added to them
//! too (a relative 2 % of each channel's RMS, measured against the noiseless run).

use std::path::Path;

use wvbi::config::SourceFile;
use wvbi::log::{LogReader, Reserved};
use wvbi::model::Bridge;
use wvbi::pipeline::{self, NoProgress, Override, Pipeline, RunOptions, plan};

const BRIDGE: &str = "data/bridges/wild_bridge.toml";

/// The shipped bridge with `line` added to its `[deck]` table.
fn bridge_with(line: &str) -> String {
    let text = std::fs::read_to_string(BRIDGE).unwrap();
    let at = "[deck]\nhalf_width_m = 6.5\n";
    assert!(text.contains(at));
    text.replace(at, &format!("{at}{line}\n"))
}

fn refused(line: &str) -> String {
    let src = SourceFile::from_text("wild_bridge.toml", bridge_with(line));
    let e = Bridge::from_source(&src).unwrap_err();
    wvbi::error_text(&e)
}

#[test]
fn bad_sensors_are_errors_naming_the_file_the_field_and_the_value() {
    let ok = r#"{ name = "A", x_m = 10.0, offset_m = 5.5, directions = ["vertical", "lateral"] }"#;
    let cases = [
        (
            r#"{ name = "B", x_m = 200.0, directions = ["vertical"] }"#,
            "deck.sensors[1].x_m",
            "value 200 lies outside the deck path [0, 157] m",
        ),
        (
            r#"{ name = "A", x_m = 20.0, directions = ["vertical"] }"#,
            "deck.sensors[1].name",
            "`A`: expected a unique non-empty sensor name",
        ),
        (
            r#"{ name = "B", x_m = 20.0, directions = ["vertical", "longitudinal"] }"#,
            "deck.sensors[1].directions[1]",
            "`longitudinal`: expected \"vertical\" or \"lateral\"",
        ),
        (
            r#"{ name = "B", x_m = 20.0, directions = ["lateral", "lateral"] }"#,
            "deck.sensors[1].directions[1]",
            "`lateral`: expected \"vertical\" or \"lateral\", each once",
        ),
        (
            r#"{ name = "B", x_m = 20.0, directions = [] }"#,
            "deck.sensors[1].directions",
            "[]: expected at least one of \"vertical\", \"lateral\"",
        ),
    ];
    // The line the sensors are on (after `[deck]` and `half_width_m`).
    let line = std::fs::read_to_string(BRIDGE)
        .unwrap()
        .lines()
        .position(|l| l == "[deck]")
        .unwrap()
        + 3;
    for (bad, field, message) in cases {
        let e = refused(&format!("sensors = [{ok}, {bad}]"));
        let located = format!("wild_bridge.toml:{line}:");
        assert!(e.starts_with(&located), "{e}");
        assert!(e.contains(&format!("field `{field}`: {message}")), "{e}");
    }
    // A good list reads, in the file's order, each sensor's directions in its order.
    let src = SourceFile::from_text("b.toml", bridge_with(&format!("sensors = [{ok}]")));
    let bridge = Bridge::from_source(&src).unwrap();
    let deck = bridge.deck.as_ref().unwrap();
    let channels: Vec<String> = (deck.sensor_channels())
        .map(|(s, d)| format!("{} {} {} {}", s.name, s.x_m, s.offset_m, d.name()))
        .collect();
    assert_eq!(channels, ["A 10 5.5 vertical", "A 10 5.5 lateral"]);
}

#[test]
fn a_pipelines_sensors_are_checked_with_the_bridge() {
    let far = r#"sensors=[{ name = "far", x_m = 300.0, directions = ["vertical"] }]"#;
    let e = Pipeline::read(
        Path::new("pipelines/monitoring.toml"),
        &[Override::parse(far).unwrap()],
    )
    .unwrap_err();
    let e = wvbi::error_text(&e);
    assert!(
        e.contains("--set sensors=")
            && e.contains("field `sensors[0].x_m`: value 300 lies outside the deck path")
            && e.contains("checked with the bridge"),
        "{e}"
    );
    // In the pipeline file: the error points at the sensor's own field there (its line and
    // column), not into the bridge text the sensors were written into.
    let text = std::fs::read_to_string("pipelines/monitoring.toml")
        .unwrap()
        .replace(
            "\"../data/",
            &format!("\"{}/data/", env!("CARGO_MANIFEST_DIR")),
        );
    let line = 1 + text.lines().position(|l| l.contains("\"S2L\"")).unwrap();
    let bad = text.replacen("x_m = 36.25", "x_m = 2100.0", 1);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("layout.toml");
    std::fs::write(&file, &bad).unwrap();
    let e = wvbi::error_text(&Pipeline::read(&file, &[]).unwrap_err());
    let column = 1 + bad.lines().nth(line - 1).unwrap().find("2100.0").unwrap();
    assert!(
        e.contains(&format!(
            "layout.toml:{line}:{column}: field `sensors[2].x_m`: value 2100 lies outside"
        )),
        "{e}"
    );
}

/// A short record of the Wild Bridge in the wind (direct solver) with sensors on a node, between
/// two nodes (where a control point `CM` is added), and on the windward edge; without and with
/// 2 % noise.
fn pipeline(dir: &Path, node_x_m: f64, between_x_m: f64) -> String {
    let control =
        format!("control_points = [{{ name = \"CM\", x_m = {between_x_m}, offset_m = 5.5 }}]");
    let bridge = bridge_with("").replace(
        "control_points = [\n  { name = \"C1\", x_m = 78.5, offset_m = 5.5 },   # ASSUMED: arch crown, sidewalk line (paper: \"C1 in the arch span\")\n]",
        &control,
    );
    assert!(bridge.contains("CM"));
    std::fs::write(dir.join("bridge.toml"), bridge).unwrap();
    let vehicle = std::fs::canonicalize("data/vehicles/high_sided_truck.toml").unwrap();
    format!(
        r#"name = "sensors"
bridge = "bridge.toml"
vehicle = "{}"
seed = 3
sensors = [
  {{ name = "N", x_m = {node_x_m}, offset_m = 5.5, directions = ["vertical", "lateral"] }},
  {{ name = "M", x_m = {between_x_m}, offset_m = 5.5, directions = ["lateral", "vertical"] }},
  {{ name = "W", x_m = {node_x_m}, offset_m = -5.5, directions = ["vertical"] }},
]

[sweep]
basic_wind_speed_mps = [15.0]
vehicle_speed_kmh = [0.0]
"simulation.sensor_noise" = [0.0, 0.02]

[baseline]
no_wind = false

[wind]
time = {{ dt_s = 0.05, duration_s = 12.0, cutoff_hz = 8.0 }}

[simulation]
contact = "guided"
solver = "direct"
time_step_s = 0.005
log_rate_hz = 50.0
duration_s = 8.0
sidewalk_spacing_m = 2.5

[analysis]
spectra = false
safety = {{ zone = "path" }}
"#,
        vehicle.display()
    )
}

/// The values of `topic` per entry: (labels, series).
fn channel(log: &Path, topic: &str) -> (wvbi::log::ChannelSpec, Vec<Vec<f64>>) {
    let reader = LogReader::open(log).unwrap();
    let mut data = reader.read_channels(&[topic]).unwrap();
    let d = data.remove(0);
    let columns = d.columns();
    (d.spec, columns)
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

#[test]
fn the_simulator_records_the_sensors_as_the_nodes_and_the_control_points() {
    let bridge = Bridge::from_source(&SourceFile::read(Path::new(BRIDGE)).unwrap()).unwrap();
    let deck = bridge.deck.as_ref().unwrap();
    let (a, b) = (deck.path[20], deck.path[21]);
    let (node, xa, xb) = (
        &bridge.nodes[a].id,
        bridge.nodes[a].x_m,
        bridge.nodes[b].x_m,
    );
    let between = xa + 0.37 * (xb - xa);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sensors.toml");
    std::fs::write(&file, pipeline(dir.path(), xa, between)).unwrap();
    let out = dir.path().join("out");
    let p = Pipeline::read(&file, &[]).unwrap();
    pipeline::run_sweep(&p, &out, &RunOptions::default(), &NoProgress).unwrap();

    // The folder's own pipeline plans the same runs (its bridge copy carries the sensors).
    let ids = |p: &Path| -> Vec<String> {
        let p = Pipeline::read(p, &[]).unwrap();
        plan(&p)
            .unwrap()
            .runs
            .into_iter()
            .map(|r| r.run_id)
            .collect()
    };
    let runs = ids(&file);
    assert_eq!(runs.len(), 2);
    assert_eq!(ids(&out.join("pipeline.toml")), runs);
    let logs: Vec<_> = runs
        .iter()
        .map(|id| out.join("logs").join(format!("{id}.mcap")))
        .collect();

    let sensors = Reserved::SensorAcceleration.topic();
    let (spec, clean) = channel(&logs[0], sensors);
    assert_eq!(spec.labels, ["N", "N", "M", "M", "W"]);
    let direction: Vec<&str> = spec
        .direction
        .as_ref()
        .unwrap()
        .iter()
        .map(|s| s.as_str())
        .collect();
    assert_eq!(
        direction,
        ["vertical", "lateral", "lateral", "vertical", "vertical"]
    );
    assert_eq!(spec.x_m.as_ref().unwrap(), &[xa, xa, between, between, xa]);
    assert_eq!(spec.offset_m.as_ref().unwrap(), &[5.5, 5.5, 5.5, 5.5, -5.5]);

    // At the node: the sidewalk's entry of that node, bit for bit.
    let (side, sidewalk) = channel(&logs[0], Reserved::SidewalkAcceleration.topic());
    let i = side.labels.iter().position(|l| l == node).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    let vertical = side.value_index("vertical", i).unwrap();
    let lateral = side.value_index("lateral", i).unwrap();
    assert!(rms(&sidewalk[vertical]) > 0.0 && rms(&sidewalk[lateral]) > 0.0);
    assert_eq!(bits(&clean[0]), bits(&sidewalk[vertical]));
    assert_eq!(bits(&clean[1]), bits(&sidewalk[lateral]));
    // Between the nodes: the control point there, bit for bit.
    let (cp, control) = channel(&logs[0], Reserved::ControlAcceleration.topic());
    assert_eq!(cp.labels, ["CM"]);
    assert_eq!(
        bits(&clean[3]),
        bits(&control[cp.value_index("vertical", 0).unwrap()])
    );
    assert_eq!(
        bits(&clean[2]),
        bits(&control[cp.value_index("lateral", 0).unwrap()])
    );
    // The windward edge: u_z - 5.5 theta_x against the leeward u_z + 5.5 theta_x, so the
    // torsion is their half difference, not zero.
    let torsion: Vec<f64> = (clean[0].iter().zip(&clean[4]))
        .map(|(l, w)| (l - w) / 2.0)
        .collect();
    assert!(rms(&torsion) > 1e-3 * rms(&clean[0]), "{}", rms(&torsion));

    // With 2 % noise: each sensor channel is the clean one plus noise of 2 % of its RMS (the
    // sample's standard deviation within 20 % at 400 samples), and no channel is left clean.
    let (_, noisy) = channel(&logs[1], sensors);
    for (k, (n, c)) in noisy.iter().zip(&clean).enumerate() {
        let noise: Vec<f64> = n.iter().zip(c).map(|(a, b)| a - b).collect();
        let ratio = rms(&noise) / (0.02 * rms(c));
        assert!(
            (ratio - 1.0).abs() < 0.2,
            "channel {k}: noise {ratio} x 2 % of the RMS"
        );
    }
}
