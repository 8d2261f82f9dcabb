//! The critical wind by root search (issue 26 part 5): on the quick pipeline's truck at 120 km/h
//! the search finds the grid's critical wind to within the grid's step in a fraction of its runs,
//! a bracket without a crossing is a row that says so, a second run re-simulates nothing, and a
//! bad `[critical_search]` is refused naming its field.

use std::path::Path;
use std::process::Command;

use wvbi::table::{self, CriticalSearchRow, CriticalWindRow};

fn wvbi(out: &Path, sets: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["run", "pipelines/quick.toml", "--out"])
        .arg(out)
        .args(sets.iter().flat_map(|s| ["--set", s]))
        .output()
        .unwrap()
}

fn ok(o: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{err}");
    err
}

#[test]
fn the_search_finds_the_grids_critical_wind_in_fewer_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("search");
    let sets = [
        "sweep.basic_wind_speed_mps={ from = 12.0, to = 19.0, step = 0.5 }",
        "sweep.vehicle_speed_kmh=[120.0]",
        "baseline.no_wind=false",
        "critical_search={ low_mps = 5.0, high_mps = 30.0 }",
    ];
    ok(&wvbi(&out, &sets));
    let search: Vec<CriticalSearchRow> =
        table::read_rows(&table::table_path(&out, "critical_search")).unwrap();
    let grid: Vec<CriticalWindRow> =
        table::read_rows(&table::table_path(&out, "critical_wind")).unwrap();
    assert_eq!(search.len(), 1);
    let s = &search[0];
    assert_eq!(
        (s.status.as_str(), s.criterion.as_str()),
        ("converged", "stated")
    );
    let (lower, upper) = (
        s.lower_basic_wind_speed_mps.unwrap(),
        s.upper_basic_wind_speed_mps.unwrap(),
    );
    assert!(
        upper - lower <= 0.25 && s.criterion_at_lower.unwrap() < 1.0,
        "{s:?}"
    );
    assert!(s.criterion_at_upper.unwrap() >= 1.0, "{s:?}");
    let found = s.critical_basic_wind_speed_mps.unwrap();
    assert!(lower <= found && found <= upper, "{s:?}");
    // The grid's curve at the same criterion: within the grid's step (its own resolution; the
    // search's bracket is narrower).
    let g = grid
        .iter()
        .find(|g| g.criterion == "stated" && g.statistic == "seed")
        .unwrap();
    let on_grid = g.critical_basic_wind_speed_mps.unwrap();
    assert!(
        (found - on_grid).abs() <= 0.5,
        "search {found}, grid {on_grid}"
    );
    // The grid took 15 runs over 7 m/s; the search 12 at most over 25 m/s.
    assert!(s.n_runs <= 12, "{s:?}");
    let points: Vec<(f64, f64)> = serde_json::from_str(&s.points_json).unwrap();
    assert_eq!(points.len() as i64, s.n_runs);
    assert_eq!((points[0].0, points[1].0), (5.0, 30.0));
    // Resumed: every search run is kept, nothing is searched again.
    let err = ok(&wvbi(&out, &sets));
    assert!(!err.contains("critical search:"), "{err}");
    let again: Vec<CriticalSearchRow> =
        table::read_rows(&table::table_path(&out, "critical_search")).unwrap();
    assert_eq!(&again, &search);
    // Another threshold judges every run again (the folder's plan replaced, its search files
    // kept): the bracket is the new level's.
    let mut lower_level: Vec<&str> = sets.to_vec();
    lower_level.push("analysis.ltr_threshold=0.9");
    let o = Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["run", "pipelines/quick.toml", "--replace", "--out"])
        .arg(&out)
        .args(lower_level.iter().flat_map(|s| ["--set", s]))
        .output()
        .unwrap();
    ok(&o);
    let rows: Vec<CriticalSearchRow> =
        table::read_rows(&table::table_path(&out, "critical_search")).unwrap();
    let r = &rows[0];
    assert_eq!((r.threshold, r.status.as_str()), (0.9, "converged"));
    assert!(
        r.criterion_at_lower.unwrap() < 0.9 && r.criterion_at_upper.unwrap() >= 0.9,
        "{r:?}"
    );
    assert!(r.critical_basic_wind_speed_mps.unwrap() < found, "{r:?}");
}

#[test]
fn a_bracket_without_a_crossing_is_a_row_that_says_so() {
    let dir = tempfile::tempdir().unwrap();
    for (name, bracket, status) in [
        ("low", "{ low_mps = 2.0, high_mps = 6.0 }", "no_crossing"),
        (
            "high",
            "{ low_mps = 28.0, high_mps = 35.0 }",
            "at_or_below_low",
        ),
    ] {
        let out = dir.path().join(name);
        ok(&wvbi(
            &out,
            &[
                "sweep.basic_wind_speed_mps=[10.0]",
                "sweep.vehicle_speed_kmh=[120.0]",
                "baseline.no_wind=false",
                &format!("critical_search={bracket}"),
            ],
        ));
        let rows: Vec<CriticalSearchRow> =
            table::read_rows(&table::table_path(&out, "critical_search")).unwrap();
        assert_eq!(rows[0].status, status, "{rows:?}");
        assert!(!rows[0].note.is_empty());
        match status {
            "no_crossing" => {
                assert_eq!(rows[0].critical_basic_wind_speed_mps, None);
                assert_eq!(rows[0].n_runs, 2);
                assert!(
                    rows[0].note.contains("holds no crossing"),
                    "{}",
                    rows[0].note
                );
            }
            _ => {
                assert_eq!(rows[0].critical_basic_wind_speed_mps, Some(28.0));
                assert_eq!(rows[0].n_runs, 1);
            }
        }
    }
}

#[test]
fn bad_searches_name_their_field() {
    let dir = tempfile::tempdir().unwrap();
    for (search, field, says) in [
        (
            "{ low_mps = 20.0, high_mps = 10.0 }",
            "critical_search.high_mps",
            "above low_mps",
        ),
        (
            "{ low_mps = -1.0, high_mps = 10.0 }",
            "critical_search.low_mps",
            ">= 0",
        ),
        (
            "{ low_mps = 5.0, high_mps = 10.0, tolerance_mps = 6.0 }",
            "critical_search.tolerance_mps",
            "below the bracket",
        ),
        (
            "{ low_mps = 5.0, high_mps = 10.0, max_runs = 1 }",
            "critical_search.max_runs",
            "at least 2",
        ),
        (
            "{ low_mps = 5.0, high_mps = 10.0, criterion = \"peak\" }",
            "critical_search.criterion",
            "`stated` or `raw`",
        ),
    ] {
        let o = wvbi(
            &dir.path().join("bad"),
            &[&format!("critical_search={search}")],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{search}");
        assert!(err.contains(field) && err.contains(says), "{search}: {err}");
    }
}

/// `only` (the library's `RunOptions::only`) narrows the search to the configurations it
/// selects, its value on the basic wind speed left out (the search varies it); the others are
/// searched when their runs are.
#[test]
fn only_narrows_the_search_to_its_configurations() {
    use wvbi::pipeline::{self, NoProgress, Override, Pipeline, RunOptions, Stages};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("only");
    let sets: Vec<Override> = [
        "sweep.basic_wind_speed_mps=[10.0]",
        "sweep.vehicle_speed_kmh=[100.0, 120.0]",
        "baseline.no_wind=false",
        "critical_search={ low_mps = 5.0, high_mps = 30.0, tolerance_mps = 2.0 }",
    ]
    .iter()
    .map(|s| Override::parse(s).unwrap())
    .collect();
    let p = Pipeline::read(Path::new("pipelines/quick.toml"), &sets).unwrap();
    let plan = pipeline::plan(&p).unwrap();
    let results = |out: &Path| -> Vec<String> {
        let mut found: Vec<String> = std::fs::read_dir(out.join("search"))
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".json"))
            .collect();
        found.sort();
        found
    };
    let template = |kmh: f64| -> String {
        let r = plan
            .runs
            .iter()
            .find(|r| r.config.vehicle_speed_kmh == kmh)
            .unwrap();
        format!("{}.json", r.run_id)
    };
    let options = RunOptions {
        stages: Stages {
            aggregate: false,
            report: false,
            ..Stages::ALL
        },
        only: vec![
            ("vehicle_speed_kmh".into(), "120".into()),
            ("basic_wind_speed_mps".into(), "10".into()),
        ],
        ..RunOptions::default()
    };
    pipeline::run_sweep(&p, &out, &options, &NoProgress).unwrap();
    assert_eq!(results(&out), vec![template(120.0)]);
    // The whole sweep searches the other configuration, and keeps the first.
    pipeline::run_sweep(&p, &out, &RunOptions::default(), &NoProgress).unwrap();
    let mut both = vec![template(100.0), template(120.0)];
    both.sort();
    assert_eq!(results(&out), both);
    let rows: Vec<CriticalSearchRow> =
        table::read_rows(&table::table_path(&out, "critical_search")).unwrap();
    assert_eq!(rows.len(), 2);
}
