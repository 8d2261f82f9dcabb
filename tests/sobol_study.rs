//! A Sobol study end to end on the real pipeline (issue 26 part 3): Saltelli points as a design
//! axis, simulated and analysed as any sweep, the Jansen indices in `sensitivity` against what
//! the physics says for a measure that only one input can move. The bridge's first lateral
//! frequency (table `modes`) depends on the approach pier heights and not at all on the
//! truck's mass; for such a measure f(x1) Jansen's estimators are exact where the pick-freeze
//! pairs hold equal values: S1 = 1 for x1 (f(A_B^1) = f(B)) and ST = 0 for x2
//! (f(A_B^2) = f(A)); ST of x1 is 1 and S1 of x2 is 0 up to sampling error (inside their
//! bootstrap intervals).

use std::path::Path;

use wvbi::table::{self, DesignOutputRow, SensitivityRow};

const PIERS: &str = "bridge.arch_bridge.pier_heights_m[0,1,4,5]:scale";
const MASS: &str = "vehicle.body.mass_kg";

#[test]
fn a_sobol_study_of_the_bridge_frequency_finds_the_pier_heights_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sobol");
    let sets = [
        "sweep.basic_wind_speed_mps=[10.0]".to_string(),
        "sweep.vehicle_speed_kmh=[120.0]".into(),
        "baseline.no_wind=false".into(),
        "simulation.contact=\"guided\"".into(),
        "design.method=\"sobol\"".into(),
        "design.samples=8".into(),
        format!("design.inputs=[\"{PIERS}\", \"{MASS}\"]"),
        "design.measure=[{ name = \"f1\", measure = { table = \"modes\", column = \"frequency_hz\", where = { reference_mode = \"1\" }, reduce = \"min\" } }]".into(),
    ];
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["run", "pipelines/quick.toml", "--jobs", "2", "--out"])
        .arg(&out)
        .args(sets.iter().flat_map(|s| ["--set", s.as_str()]))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let outputs: Vec<DesignOutputRow> =
        table::read_rows(&table::table_path(&out, "design_outputs")).unwrap();
    // n (k + 2) = 8 x 4 points, every one measured, the frequency moving with the piers.
    assert_eq!(outputs.len(), 32);
    let values: Vec<f64> = outputs.iter().map(|r| r.value.unwrap()).collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    assert!(hi - lo > 0.05, "{values:?}");
    let rows: Vec<SensitivityRow> =
        table::read_rows(&table::table_path(&out, "sensitivity")).unwrap();
    let get = |input: &str| rows.iter().find(|r| r.input == input).unwrap();
    let (piers, mass) = (get(PIERS), get(MASS));
    for r in [piers, mass] {
        assert_eq!((r.method.as_str(), r.used), ("sobol", 8), "{r:?}");
        assert_eq!((r.mu, r.mu_star), (None, None), "{r:?}");
    }
    // Exact: the pick-freeze pairs hold equal frequencies.
    assert!((piers.s1.unwrap() - 1.0).abs() < 1e-12, "{piers:?}");
    assert_eq!(mass.st, Some(0.0), "{mass:?}");
    // Up to sampling error: inside the bootstrap intervals.
    let within =
        |v: f64, low: Option<f64>, high: Option<f64>| low.unwrap() <= v && v <= high.unwrap();
    assert!(within(1.0, piers.st_low, piers.st_high), "{piers:?}");
    assert!(within(0.0, mass.s1_low, mass.s1_high), "{mass:?}");
}

/// A design with root-searched critical winds, sharded over two jobs and aggregated, gives the
/// same bytes as one run: the design's points and the searches are split between the shards,
/// each done once.
#[test]
fn a_sharded_design_with_searches_gives_the_unsharded_tables() {
    let dir = tempfile::tempdir().unwrap();
    let sets = [
        "sweep.basic_wind_speed_mps=[15.0]".to_string(),
        "sweep.vehicle_speed_kmh=[120.0]".into(),
        "baseline.no_wind=false".into(),
        "simulation.contact=\"guided\"".into(),
        "design.method=\"morris\"".into(),
        "design.trajectories=2".into(),
        format!("design.inputs=[\"{MASS}\", \"vehicle.aerodynamics.coefficients.roll:scale\"]"),
        "design.measure=[{ name = \"critical\", measure = { table = \"critical_search\", column = \"critical_basic_wind_speed_mps\", where = { vehicle_speed_kmh = \"120\" }, reduce = \"max\" } }]".into(),
        "critical_search={ low_mps = 5.0, high_mps = 30.0, tolerance_mps = 0.5 }".into(),
    ];
    let wvbi = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_wvbi"))
            .args(args)
            .args(sets.iter().flat_map(|s| ["--set", s.as_str()]))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let whole = dir.path().join("whole");
    let sharded = dir.path().join("sharded");
    let (w, s) = (whole.to_str().unwrap(), sharded.to_str().unwrap());
    wvbi(&["run", "pipelines/quick.toml", "--out", w]);
    let mut searched = 0;
    for shard in ["0/2", "1/2"] {
        let err = wvbi(&["run", "pipelines/quick.toml", "--out", s, "--shard", shard]);
        searched += err.matches("critical search: run").count();
    }
    // 2 trajectories x 3 points: 6 configurations, each searched by one shard.
    assert_eq!(searched, 6);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["aggregate", s])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for t in [
        "critical_search",
        "design_outputs",
        "sensitivity",
        "modes",
        "safety",
    ] {
        let read = |d: &Path| std::fs::read(table::table_path(d, t)).unwrap();
        assert!(read(&whole) == read(&sharded), "{t} differs");
    }
}
