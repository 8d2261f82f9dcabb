//! The analyze, aggregate and report stages on synthetic logs (src/log/example.rs standing in for
//! the simulator's, one per planned run, with a known LTR): the tables, the critical wind curve
//! against hand-computed crossings, byte-identical tables for --jobs 1 and 2 and for 4 shards,
//! resume after lost parts, the lock, a failed run as a row. The same properties with the real
//! simulator are in tests/pipeline_end_to_end.rs.

use std::path::{Path, PathBuf};

use wvbi::log::RunMetadata;
use wvbi::log::example::ExampleLog;
use wvbi::pipeline::layout::RUN_TABLES;
use wvbi::pipeline::{
    self, Layout, NoProgress, Override, Pipeline, PipelineError, RunOptions, Shard, Stages,
};
use wvbi::table::{self, CriticalWindRow, RunRow, SafetyRow};

fn quick(sets: &[&str]) -> Pipeline {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Pipeline::quick(&overrides).unwrap()
}

/// The synthetic LTR amplitude of a run: U_b V / 2000 (so 1.0 is crossed at 25 m/s at 80 km/h
/// and at 16.67 m/s at 120 km/h).
fn amplitude(u: f64, v: f64) -> f64 {
    u * v / 2000.0
}

/// Writes a synthetic log for every planned run of `p` (except `skip`) into `dir/logs`.
fn synthetic_logs(p: &Pipeline, dir: &Path, skip: &[usize]) {
    let plan = pipeline::plan(p).unwrap();
    let layout = Layout::new(dir);
    std::fs::create_dir_all(layout.logs()).unwrap();
    for r in plan.runs.iter().filter(|r| !skip.contains(&r.index)) {
        let meta = RunMetadata {
            run_id: r.run_id.clone(),
            seed: r.config.seed,
            solver: "synthetic".into(),
            parameters: r.parameter_texts(),
            log_epoch_ns: r.config.simulation.log_epoch_utc.unix_ns(),
        };
        ExampleLog {
            ltr_amplitude: amplitude(r.config.basic_wind_speed_mps, r.config.vehicle_speed_kmh),
            ..ExampleLog::default()
        }
        .write_run(layout.log(&r.run_id), &meta, &r.config.to_toml())
        .unwrap();
    }
}

/// Analyze + aggregate (+ report) without simulating.
fn stages(report: bool) -> Stages {
    Stages::parse(if report {
        "analyze,aggregate,report"
    } else {
        "analyze,aggregate"
    })
    .unwrap()
}

fn options(jobs: usize, stages: Stages) -> RunOptions {
    RunOptions {
        jobs,
        stages,
        ..RunOptions::default()
    }
}

fn table_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut names: Vec<String> = RUN_TABLES.iter().map(|s| s.to_string()).collect();
    names.push("critical_wind".into());
    names
        .into_iter()
        .map(|n| {
            let p = dir.join("tables").join(format!("{n}.parquet"));
            let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (n, bytes)
        })
        .collect()
}

/// The raw criterion's rows (the synthetic LTR is the oracle of the raw max abs(LTR); the
/// stated criterion's rows are checked in `stated_criterion_rows_carry_their_settings`).
fn critical(dir: &Path) -> Vec<CriticalWindRow> {
    let all: Vec<CriticalWindRow> =
        table::read_rows(&dir.join("tables/critical_wind.parquet")).unwrap();
    all.into_iter().filter(|r| r.criterion == "raw").collect()
}

fn close(got: Option<f64>, want: f64, tol: f64, what: &str) {
    let g = got.unwrap_or_else(|| panic!("{what}: null, want {want}"));
    assert!((g - want).abs() <= tol, "{what}: got {g}, want {want}");
}

#[test]
fn synthetic_sweep_gives_tables_critical_wind_and_report() {
    let tmp = tempfile::tempdir().unwrap();
    // WVBI_TEST_OUT=DIR keeps the folder (to look at the report).
    let dir = std::env::var_os("WVBI_TEST_OUT")
        .map(PathBuf::from)
        .unwrap_or_else(|| tmp.path().join("out"));
    let _ = std::fs::remove_dir_all(&dir);
    let p = quick(&[]);
    synthetic_logs(&p, &dir, &[]);
    let s = pipeline::run_sweep(&p, &dir, &options(2, stages(true)), &NoProgress).unwrap();
    assert_eq!(
        (s.ok, s.failed, s.analysed, s.simulated),
        (8, 0, 8, 0),
        "{s:?}"
    );
    let runs: Vec<RunRow> = table::read_rows(&dir.join("tables/runs.parquet")).unwrap();
    assert_eq!(runs.len(), 8);
    // Rows in plan order, log paths relative to the folder.
    let plan = pipeline::plan(&p).unwrap();
    for (row, planned) in runs.iter().zip(&plan.runs) {
        assert_eq!(row.run_id, planned.run_id);
        assert_eq!(row.log_path, format!("logs/{}.mcap", planned.run_id));
        assert_eq!(row.status, "ok");
    }
    let safety: Vec<SafetyRow> = table::read_rows(&dir.join("tables/safety.parquet")).unwrap();
    assert!(!safety.is_empty());

    // Critical wind: 1.0 crossed between 20 (0.8) and 30 (1.2) m/s at 80 km/h: 25 m/s; between
    // 10 (0.6) and 20 (1.2) at 120 km/h: 16.667 m/s (the sampled sine peaks at 1 - 3e-7).
    let rows = critical(&dir);
    let seed_rows: Vec<&CriticalWindRow> = rows.iter().filter(|r| r.statistic == "seed").collect();
    assert_eq!(seed_rows.len(), 2);
    let at = |v: f64| seed_rows.iter().find(|r| r.vehicle_speed_kmh == v).unwrap();
    close(
        at(80.0).critical_basic_wind_speed_mps,
        25.0,
        1e-4,
        "80 km/h",
    );
    assert_eq!(at(80.0).lower_basic_wind_speed_mps, Some(20.0));
    assert_eq!(at(80.0).upper_basic_wind_speed_mps, Some(30.0));
    close(
        at(120.0).critical_basic_wind_speed_mps,
        10.0 + 10.0 * 0.4 / 0.6,
        1e-4,
        "120 km/h",
    );
    assert_eq!(at(120.0).n_runs, 4);
    assert_eq!(at(80.0).group_json, "{}");
    // One seed: the statistics equal it.
    let mean = rows
        .iter()
        .find(|r| r.statistic == "mean" && r.vehicle_speed_kmh == 80.0)
        .unwrap();
    close(mean.critical_basic_wind_speed_mps, 25.0, 1e-4, "mean");
    // The stated criterion (defaults: front+rear, 2 Hz low-pass, zone bridge): the synthetic
    // transfer (0.08 Hz, the same on both axles) passes the filter at gain 1 - 3e-6 and the
    // vehicle stays on the bridge (0-67 m), so the crossing is the raw one's.
    let all: Vec<CriticalWindRow> =
        table::read_rows(&dir.join("tables/critical_wind.parquet")).unwrap();
    let stated = all
        .iter()
        .find(|r| r.criterion == "stated" && r.statistic == "seed" && r.vehicle_speed_kmh == 80.0)
        .unwrap();
    assert_eq!(
        (
            stated.axle.as_str(),
            stated.lowpass_hz,
            stated.min_duration_s,
            stated.zone.as_str()
        ),
        ("front+rear", Some(2.0), 0.0, "bridge")
    );
    close(
        stated.critical_basic_wind_speed_mps,
        25.0,
        1e-3,
        "stated, 80 km/h",
    );
    assert!(
        safety
            .iter()
            .all(|r| r.criterion_zone == "bridge" && r.judged == (r.axle != "vehicle"))
    );
    assert!(all.iter().any(|r| r.statistic == "fragility_p05"));

    // The report: every figure in both formats and an index naming them.
    let index = std::fs::read_to_string(dir.join("report/index.html")).unwrap();
    for stem in [
        "fig09a_sidewalk_peak_vertical",
        "fig10b_third_octave_lateral_C1",
        "fig12b_seat_weighted_rms_vertical",
        "fig15a_ltr_along_deck",
        "fig15b_critical_wind_curve",
        "fig15c_fragility_curves",
        "fig15d_probabilistic_critical_wind",
    ] {
        assert!(index.contains(stem), "{stem} not in index.html");
        let png = std::fs::read(dir.join(format!("report/{stem}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(dir.join(format!("report/{stem}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("(m"),
            "{stem}.svg has no unit label"
        );
    }
    // The synthetic example has no C1 control point: those figures have no data, and say so.
    assert!(
        s.notes.iter().any(|n| n.contains("fig11a")),
        "{:?}",
        s.notes
    );

    // A threshold above every LTR: no crossing, reported as null with the top speed as bracket.
    let p2 = quick(&["analysis.ltr_threshold=2.0"]);
    pipeline::run_sweep(&p2, &dir, &options(1, stages(false)), &NoProgress).unwrap();
    let rows = critical(&dir);
    let r = rows
        .iter()
        .find(|r| r.statistic == "seed" && r.vehicle_speed_kmh == 120.0)
        .unwrap();
    assert_eq!(r.threshold, 2.0);
    assert_eq!(r.critical_basic_wind_speed_mps, None);
    assert_eq!(r.lower_basic_wind_speed_mps, Some(30.0));
    assert_eq!(r.upper_basic_wind_speed_mps, None);
    assert_eq!(r.n_no_crossing, 1);
    assert!(r.note.as_deref().unwrap().contains("not reached"));
}

#[test]
fn jobs_and_shards_give_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let p = quick(&["sweep.seed=[0, 1]"]);
    let one = tmp.path().join("one");
    let two = tmp.path().join("two");
    let sharded = tmp.path().join("sharded");
    for d in [&one, &two, &sharded] {
        synthetic_logs(&p, d, &[]);
    }
    pipeline::run_sweep(&p, &one, &options(1, stages(false)), &NoProgress).unwrap();
    pipeline::run_sweep(&p, &two, &options(2, stages(false)), &NoProgress).unwrap();
    for k in 0..4 {
        let o = RunOptions {
            shard: Shard { index: k, count: 4 },
            stages: Stages::parse("analyze").unwrap(),
            ..RunOptions::default()
        };
        let s = pipeline::run_sweep(&p, &sharded, &o, &NoProgress).unwrap();
        assert_eq!(s.runs_selected, 4);
    }
    // Before aggregation the parts are queryable; aggregate builds the same tables.
    pipeline::tables::aggregate::aggregate(
        &pipeline::folder::RunFolder::open(&sharded).unwrap(),
        false,
        &NoProgress,
    )
    .unwrap();
    let (a, b, c) = (table_bytes(&one), table_bytes(&two), table_bytes(&sharded));
    for ((x, y), z) in a.iter().zip(&b).zip(&c) {
        assert!(x.1 == y.1, "table {}: --jobs 1 and 2 differ", x.0);
        assert!(x.1 == z.1, "table {}: sharded and unsharded differ", x.0);
    }
    // Two seeds: per-seed rows and statistics.
    let rows = critical(&one);
    assert_eq!(rows.iter().filter(|r| r.statistic == "seed").count(), 4);
    assert!(rows.iter().any(|r| r.statistic == "q05"));
}

#[test]
fn resume_redoes_exactly_what_is_missing() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let p = quick(&[]);
    synthetic_logs(&p, &dir, &[]);
    pipeline::run_sweep(&p, &dir, &options(2, stages(false)), &NoProgress).unwrap();
    let before = table_bytes(&dir);
    // Nothing to do the second time.
    let s = pipeline::run_sweep(&p, &dir, &options(2, stages(false)), &NoProgress).unwrap();
    assert_eq!((s.skipped, s.analysed), (8, 0));
    // A lost part, a lost marker, a half-written temporary: those runs are analysed again.
    let plan = pipeline::plan(&p).unwrap();
    let layout = Layout::new(&dir);
    std::fs::remove_file(layout.part("comfort", &plan.runs[2].run_id)).unwrap();
    std::fs::remove_file(layout.marker(&plan.runs[5].run_id)).unwrap();
    let part = layout.part("safety", &plan.runs[6].run_id);
    std::fs::rename(&part, part.with_extension("parquet.tmp")).unwrap();
    let s = pipeline::run_sweep(&p, &dir, &options(2, stages(false)), &NoProgress).unwrap();
    assert_eq!((s.skipped, s.analysed), (5, 3), "{s:?}");
    assert_eq!(table_bytes(&dir), before);
    // Another analysis setting: every run is analysed again, the logs are kept.
    let p2 = quick(&["analysis.spectrum_max_hz=10.0"]);
    let s = pipeline::run_sweep(&p2, &dir, &options(2, stages(false)), &NoProgress).unwrap();
    assert_eq!((s.skipped, s.analysed, s.simulated), (0, 8, 0));
}

#[test]
fn aggregate_refuses_missing_runs_unless_partial() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let p = quick(&[]);
    synthetic_logs(&p, &dir, &[]);
    let o = RunOptions {
        shard: Shard { index: 0, count: 2 },
        stages: Stages::parse("analyze").unwrap(),
        ..RunOptions::default()
    };
    pipeline::run_sweep(&p, &dir, &o, &NoProgress).unwrap();
    let e = pipeline::tables::aggregate::aggregate(
        &pipeline::folder::RunFolder::open(&dir).unwrap(),
        false,
        &NoProgress,
    )
    .unwrap_err();
    assert!(e.to_string().contains("4 of 8 planned runs"), "{e}");
    let a = pipeline::tables::aggregate::aggregate(
        &pipeline::folder::RunFolder::open(&dir).unwrap(),
        true,
        &NoProgress,
    )
    .unwrap();
    assert_eq!((a.runs, a.missing.len()), (4, 4));
}

#[test]
fn a_second_run_on_the_same_folder_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let layout = Layout::new(&dir);
    let _held = pipeline::DirLock::acquire(&layout.lock(None)).unwrap();
    let p = quick(&[]);
    let e = pipeline::run_sweep(&p, &dir, &options(1, stages(false)), &NoProgress).unwrap_err();
    assert!(matches!(e, PipelineError::Locked { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("in use by another wvbi run")
            && text.contains(&format!("pid={}", std::process::id())),
        "{text}"
    );
    // Another shard has its own lock.
    let o = RunOptions {
        shard: Shard { index: 1, count: 2 },
        stages: Stages::parse("analyze").unwrap(),
        ..RunOptions::default()
    };
    pipeline::run_sweep(&p, &dir, &o, &NoProgress).unwrap();
}

#[test]
fn a_run_without_a_log_is_a_failed_row_and_the_sweep_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    let dir: PathBuf = tmp.path().join("out");
    // A gravity too strong for the truck's roll stiffness: the simulator refuses the run. Every
    // run but run 3 has a synthetic log (so it is analysed without simulating); run 3 is
    // simulated and fails.
    let p = quick(&["simulation.gravity_mps2=1e306"]);
    synthetic_logs(&p, &dir, &[3]);
    let s = pipeline::run_sweep(&p, &dir, &options(2, Stages::ALL), &NoProgress).unwrap();
    assert_eq!((s.ok, s.failed), (7, 1), "{s:?}");
    assert!(
        s.failed_runs[0].error.contains("not stable under gravity"),
        "{s:?}"
    );
    let runs: Vec<RunRow> = table::read_rows(&dir.join("tables/runs.parquet")).unwrap();
    assert_eq!(runs.len(), 8);
    for f in &s.failed_runs {
        let row = runs.iter().find(|r| r.run_id == f.run_id).unwrap();
        assert_eq!(row.status, "failed");
        assert!(
            row.error.as_deref().unwrap().starts_with("simulate: "),
            "{row:?}"
        );
        assert!(row.config_sha256.is_some() && row.run_seed.is_some());
    }
}

#[test]
fn compare_logs_names_the_first_differing_channel_and_time() {
    use wvbi::pipeline::verify::log::compare_logs;
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        tmp.path().join("a.mcap"),
        tmp.path().join("b.mcap"),
        tmp.path().join("c.mcap"),
    );
    let ex = ExampleLog::default();
    ex.write(&a).unwrap();
    ex.write(&b).unwrap();
    assert_eq!(compare_logs(&a, &b).unwrap(), None);
    // Only the tyre forces differ (another load transfer), from the second message on (the
    // first is at t = 0 where sin(0.5 t) = 0).
    ExampleLog {
        ltr_amplitude: 0.3,
        ..ExampleLog::default()
    }
    .write(&c)
    .unwrap();
    let d = compare_logs(&a, &c).unwrap().expect("a difference");
    assert_eq!(d.topic.as_deref(), Some("/vehicle/tyre/force"), "{d}");
    assert_eq!(d.time_ns, Some(5_000_000), "{d}");
    assert!(d.message.contains("message 1 at t = 0.005000 s"), "{d}");
    assert!(
        d.message.contains("field `vertical`, entry 0 `front_left`"),
        "{d}"
    );
}
