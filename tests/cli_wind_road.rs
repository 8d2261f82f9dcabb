//! `wvbi wind` and `wvbi road` end to end: the files they write hold exactly the library's field
//! and profiles, and bad input fails with a message naming the field.

use std::path::Path;
use std::process::Command;

use wvbi::config::SourceFile;
use wvbi::excitation::Component;
use wvbi::excitation::road;
use wvbi::excitation::road_config::RoadConfig;
use wvbi::excitation::veers;
use wvbi::excitation::wind_config::WindConfig;
use wvbi::log::LogReader;

/// `wvbi COMMAND CONFIG --out OUT`.
fn wvbi(command: &str, config: &Path, out: &Path) -> std::process::Output {
    wvbi_with(command, config, out, &[])
}

/// `wvbi COMMAND CONFIG --out OUT ARGS...`.
fn wvbi_with(command: &str, config: &Path, out: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .arg(command)
        .arg(config)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .expect("run wvbi")
}

/// The compression of every chunk of an MCAP file, from its summary.
fn chunk_compressions(path: &Path) -> Vec<String> {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    summary
        .chunk_indexes
        .iter()
        .map(|c| c.compression.clone())
        .collect()
}

const WIND: &str = "seed = 4\n[time]\ndt_s = 0.05\nsteps = 600\n[mean_wind]\nterrain = \"III\"\n\
                    basic_speed_mps = 25.0\n[points]\n\
                    list = [[0.0, 0.0, 20.0], [5.0, 0.0, 21.0], [10.0, 1.0, 35.0]]\n";

/// Writes `text` as `w.toml` in `dir`, runs `wvbi wind` on it into `w.mcap`, checks success.
fn wind_ok(dir: &Path, text: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let cfg_path = dir.join("w.toml");
    std::fs::write(&cfg_path, text).unwrap();
    let out_path = dir.join("w.mcap");
    let out = wvbi("wind", &cfg_path, &out_path);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (cfg_path, out_path)
}

#[test]
fn wind_log_holds_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let (cfg_path, out_path) = wind_ok(dir.path(), WIND);
    let cfg = WindConfig::from_source(&SourceFile::read(&cfg_path).unwrap()).unwrap();
    let field = veers::generate(&cfg.spec, cfg.seed).unwrap();
    let log = LogReader::open(&out_path).unwrap();
    assert_eq!(log.resolved_config().unwrap().unwrap(), cfg.resolved_toml);
    for (c, topic) in
        Component::ALL
            .into_iter()
            .zip(["/wind/field/u", "/wind/field/v", "/wind/field/w"])
    {
        let data = log.read_channel(topic).unwrap();
        assert_eq!(data.len(), 600);
        assert_eq!(data.width, 3);
        // Stamped on the default log epoch (2000-01-01), one wind step (0.05 s) apart.
        let epoch_ns = wvbi::log::LogEpoch::default().unix_ns();
        assert_eq!(data.time_ns[0], epoch_ns);
        assert_eq!(data.time_ns[1] - epoch_ns, 50_000_000);
        for j in 0..3 {
            let mean = if c == Component::U {
                field.mean_speed_mps[j]
            } else {
                0.0
            };
            for (step, v) in field.series(c, j).iter().enumerate() {
                assert_eq!(
                    data.values[step * 3 + j],
                    v + mean,
                    "{topic} point {j} step {step}"
                );
            }
        }
        assert_eq!(data.spec.z_m.as_deref(), Some(&[20.0, 21.0, 35.0][..]));
        let speeds: Vec<f64> = serde_json::from_str(&data.spec.extra["mean_speed_mps"]).unwrap();
        assert_eq!(speeds, field.mean_speed_mps);
    }
}

/// The field log is uncompressed unless `--zstd-level` asks (the field's floats barely
/// compress); either way it holds the same messages.
#[test]
fn wind_log_is_compressed_only_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let (cfg_path, plain_path) = wind_ok(dir.path(), WIND);
    let zstd_path = dir.path().join("w-zstd.mcap");
    let out = wvbi_with("wind", &cfg_path, &zstd_path, &["--zstd-level", "3"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let plain = chunk_compressions(&plain_path);
    let zstd = chunk_compressions(&zstd_path);
    assert!(
        !plain.is_empty() && plain.iter().all(|c| c.is_empty()),
        "{plain:?}"
    );
    assert!(
        zstd.len() == plain.len() && zstd.iter().all(|c| c == "zstd"),
        "{zstd:?}"
    );
    let (plain, zstd) = (
        LogReader::open(&plain_path).unwrap(),
        LogReader::open(&zstd_path).unwrap(),
    );
    for topic in ["/wind/field/u", "/wind/field/v", "/wind/field/w"] {
        let (a, b) = (
            plain.read_channel(topic).unwrap(),
            zstd.read_channel(topic).unwrap(),
        );
        assert_eq!(a.time_ns, b.time_ns, "{topic}");
        assert_eq!(a.values, b.values, "{topic}");
    }
    // A level zstd does not have is refused by name.
    let out = wvbi_with("wind", &cfg_path, &zstd_path, &["--zstd-level", "0"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("--zstd-level"),
        "{err}"
    );
}

#[test]
fn road_csv_holds_the_profiles() {
    let dir = tempfile::tempdir().unwrap();
    let cfg_path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/road/example.toml");
    let out_path = dir.path().join("r.csv");
    let out = wvbi("road", Path::new(cfg_path), &out_path);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cfg = RoadConfig::from_source(&SourceFile::read(cfg_path).unwrap()).unwrap();
    let profile = road::generate(&cfg.spec, cfg.seed).unwrap();
    let text = std::fs::read_to_string(&out_path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x_m,track_1_m,track_2_m"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), profile.covered);
    for (k, row) in rows.iter().enumerate().step_by(101) {
        assert!((row[0] - (-60.0 + 0.02 * k as f64)).abs() < 1e-9);
        assert_eq!(row[1], profile.tracks[0][k]);
        assert_eq!(row[2], profile.tracks[1][k]);
    }
}

#[test]
fn bad_input_fails_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let cfg_path = dir.path().join("w.toml");
    std::fs::write(
        &cfg_path,
        WIND.replace("terrain = \"III\"", "terrain = \"V\""),
    )
    .unwrap();
    let out_path = dir.path().join("w.mcap");
    let out = wvbi("wind", &cfg_path, &out_path);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("mean_wind.terrain") && err.contains("\"V\""),
        "{err}"
    );
    assert!(!out_path.exists());
}

/// Points from the Wild Bridge file: the deck path at <= 5 m plus arch, pier and column nodes,
/// heights above a ground 40 m below the deck axis (the file's deck is at z = 25 m).
#[test]
fn wind_points_from_a_bridge_file() {
    let dir = tempfile::tempdir().unwrap();
    let bridge = concat!(env!("CARGO_MANIFEST_DIR"), "/data/bridges/wild_bridge.toml");
    let text = WIND.replace(
        "list = [[0.0, 0.0, 20.0], [5.0, 0.0, 21.0], [10.0, 1.0, 35.0]]",
        &format!("bridge = {{ file = \"{bridge}\", ground_z_m = -15.0 }}"),
    );
    let (_, out_path) = wind_ok(dir.path(), &text);
    let log = LogReader::open(&out_path).unwrap();
    let u = log.read_channel("/wind/field/u").unwrap();
    let x = u.spec.x_m.clone().unwrap();
    let z = u.spec.z_m.clone().unwrap();
    // Deck points first, west to east, at most 5 m apart, 40 m above the ground, on the axis.
    let y = u.spec.y_m.clone().unwrap();
    let deck = (1..x.len()).take_while(|&i| x[i] > x[i - 1]).count() + 1;
    assert!(deck > 10);
    for i in 1..deck {
        let dx = x[i] - x[i - 1];
        assert!(dx <= 5.0 + 1e-9, "deck spacing {dx} at {i}");
        assert!((z[i] - 40.0).abs() < 1e-9 && y[i].abs() < 1e-9, "point {i}");
    }
    // Structure nodes below the deck are there too, all above ground.
    assert!(z.iter().any(|&h| h < 39.0));
    assert!(z.iter().all(|&h| h > 0.0));
    // The resolved configuration lists the points: it reproduces the field alone.
    let resolved = log.resolved_config().unwrap().unwrap();
    assert!(
        resolved.contains("list") && !resolved.contains("bridge"),
        "{resolved}"
    );
}
