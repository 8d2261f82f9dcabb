//! `wvbi run` end to end with the real simulator on the quick pipeline: logs, tables and report;
//! killed with SIGKILL at two moments and run again, the same bytes as an uninterrupted run;
//! --jobs 1 and 2 give the same logs and tables; 4 shards (from the Slurm environment
//! variables) then `wvbi aggregate` give the same tables; a second run on a busy folder is
//! refused; a failing run is a row and the exit code says so; `wvbi verify` confirms a log.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn wvbi() -> Command {
    Command::new(env!("CARGO_BIN_EXE_wvbi"))
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn run_quick(dir: &Path, jobs: usize, extra: &[&str]) -> Output {
    wvbi()
        .args(["run", "--quiet", "--jobs", &jobs.to_string(), "--out"])
        .arg(dir)
        .args(extra)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .output()
        .unwrap()
}

/// Every file under `dir/sub`, relative path and bytes, sorted.
fn files(dir: &Path, sub: &str) -> Vec<(PathBuf, Vec<u8>)> {
    fn walk(base: &Path, d: &Path, out: &mut Vec<(PathBuf, Vec<u8>)>) {
        let Ok(entries) = std::fs::read_dir(d) else {
            return;
        };
        for e in entries {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, out);
            } else {
                out.push((
                    p.strip_prefix(base).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                ));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, &dir.join(sub), &mut out);
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

fn same_files(a: &Path, b: &Path, sub: &str) {
    let (fa, fb) = (files(a, sub), files(b, sub));
    let names = |f: &[(PathBuf, Vec<u8>)]| f.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fa), names(&fb), "{sub}: different files");
    for (x, y) in fa.iter().zip(&fb) {
        assert!(x.1 == y.1, "{}: different bytes", x.0.display());
    }
    assert!(!fa.is_empty(), "{sub}: no files");
}

/// The reference: one uninterrupted run with 2 jobs (shared by the tests, made once).
fn reference() -> &'static Path {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        // A static is never dropped, so a TempDir here would leak one folder per test run into
        // /tmp: the folder lives in cargo's per-target scratch space instead, emptied first.
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("pipeline_end_to_end/reference");
        let _ = std::fs::remove_dir_all(&dir);
        let out = run_quick(&dir, 2, &[]);
        ok(&out);
        dir
    })
}

#[test]
fn quick_pipeline_writes_logs_tables_and_report() {
    let dir = reference();
    let runs: Vec<wvbi::table::RunRow> =
        wvbi::table::read_rows(&dir.join("tables/runs.parquet")).unwrap();
    assert_eq!(runs.len(), 8);
    // At U_b = 30 m/s (and 20 m/s at 120 km/h) the truck overturns on the bridge: no log, the
    // run `overturned` with where and when in its notes; every other run is ok with its log.
    let overturned: Vec<&wvbi::table::RunRow> =
        runs.iter().filter(|r| r.status == "overturned").collect();
    assert!(!overturned.is_empty(), "{runs:?}");
    for r in &overturned {
        let notes = r.notes.as_deref().unwrap_or_default();
        assert!(notes.contains("the vehicle overturns"), "{r:?}");
        assert!(r.error.is_none() && r.log_sha256.is_none(), "{r:?}");
    }
    assert!(
        runs.iter()
            .all(|r| r.status == "ok" || r.status == "overturned"),
        "{runs:?}"
    );
    // Each overturned run counts as reaching LTR = 1: the critical wind at its vehicle speed
    // (every criterion) is at most its wind.
    let critical: Vec<wvbi::table::CriticalWindRow> =
        wvbi::table::read_rows(&dir.join("tables/critical_wind.parquet")).unwrap();
    for r in &overturned {
        let p: std::collections::BTreeMap<String, String> =
            serde_json::from_str(&r.parameters_json).unwrap();
        let num = |k: &str| p[k].trim_matches('"').parse::<f64>().unwrap();
        let (u, v) = (num("basic_wind_speed_mps"), num("vehicle_speed_kmh"));
        let rows: Vec<_> = critical
            .iter()
            .filter(|c| c.statistic == "seed" && c.vehicle_speed_kmh == v)
            .collect();
        assert!(!rows.is_empty(), "no critical wind row at {v} km/h");
        for c in rows {
            let crit = c.critical_basic_wind_speed_mps;
            assert!(
                crit.is_some_and(|c| c <= u),
                "{v} km/h, {u} m/s overturned: {c:?}"
            );
        }
    }
    let logs = files(dir, "logs");
    assert_eq!(logs.len(), 8 - overturned.len());
    assert!(logs.iter().all(|(p, _)| p.extension().unwrap() == "mcap"));
    for t in [
        "runs",
        "run_parameters",
        "comfort",
        "third_octave",
        "peak_envelope",
        "spectra",
        "safety",
        "critical_wind",
        "paper_comparison",
    ] {
        assert!(dir.join(format!("tables/{t}.parquet")).is_file(), "{t}");
    }
    let index = std::fs::read_to_string(dir.join("report/index.html")).unwrap();
    assert!(index.contains("fig15b_critical_wind_curve.png"));
    assert!(index.contains("The paper, claim by claim"));
    // The second time: nothing to simulate.
    let again = tempfile::tempdir().unwrap();
    let copy = again.path().join("copy");
    copy_dir(dir, &copy);
    let out = run_quick(&copy, 2, &["--json"]);
    ok(&out);
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["skipped"], 8, "{s}");
    assert_eq!(s["simulated"], 0);
    same_files(dir, &copy, "tables");
}

fn copy_dir(from: &Path, to: &Path) {
    for (rel, bytes) in files(from, "") {
        let p = to.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, bytes).unwrap();
    }
}

fn markers(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("parts/_done"))
        .map(|d| {
            d.filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "json"))
            })
            .count()
        })
        .unwrap_or(0)
}

/// Starts `wvbi run` and kills it with SIGKILL once `markers` runs are complete (or after the
/// deadline).
fn run_and_kill(dir: &Path, after_markers: usize) {
    let mut child = wvbi()
        .args(["run", "--quiet", "--jobs", "2", "--out"])
        .arg(dir)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while markers(dir) < after_markers && t0.elapsed() < Duration::from_secs(120) {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
}

#[test]
fn killed_and_run_again_gives_the_uninterrupted_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("killed");
    run_and_kill(&dir, 1);
    run_and_kill(&dir, 5);
    let out = run_quick(&dir, 2, &[]);
    ok(&out);
    same_files(reference(), &dir, "logs");
    same_files(reference(), &dir, "tables");
    // No temporary is left to be taken for a finished file.
    let leftovers: Vec<PathBuf> = files(&dir, "logs")
        .into_iter()
        .chain(files(&dir, "tables"))
        .map(|f| f.0)
        .filter(|p| p.to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn one_job_and_two_jobs_give_the_same_logs_and_tables() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("one");
    // With the report: it adds `paper_comparison` to the tables.
    ok(&run_quick(
        &dir,
        1,
        &["--stages", "simulate,analyze,aggregate,report"],
    ));
    same_files(reference(), &dir, "logs");
    same_files(reference(), &dir, "tables");
}

#[test]
fn four_shards_from_the_slurm_environment_give_the_same_tables() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sharded");
    for k in 0..4 {
        let out = wvbi()
            .args(["run", "--quiet", "--jobs", "1", "--out"])
            .arg(&dir)
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "4")
            .output()
            .unwrap();
        ok(&out);
        assert!(dir.join(format!(".wvbi-shard-{k}-of-4.lock")).exists());
    }
    // The parts alone are the layout DuckDB reads; aggregate makes the sweep tables.
    assert_eq!(files(&dir, "parts/runs").len(), 8);
    assert!(!dir.join("tables").exists());
    ok(&wvbi().arg("aggregate").arg(&dir).output().unwrap());
    // The report stage adds `paper_comparison` to the tables.
    ok(&wvbi().arg("report").arg(&dir).output().unwrap());
    same_files(reference(), &dir, "logs");
    same_files(reference(), &dir, "tables");
}

#[test]
fn a_second_run_on_a_busy_folder_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("busy");
    let mut first = wvbi()
        .args(["run", "--quiet", "--jobs", "1", "--out"])
        .arg(&dir)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !dir.join("plan.json").exists() && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(10));
    }
    let second = run_quick(&dir, 1, &[]);
    let finished_first = first.try_wait().unwrap().is_some();
    first.kill().ok();
    first.wait().unwrap();
    if finished_first {
        eprintln!("the first run finished before the second started; the lock was not exercised");
        return;
    }
    assert_eq!(second.status.code(), Some(1));
    let err = String::from_utf8_lossy(&second.stderr);
    assert!(err.contains("is in use by another wvbi run"), "{err}");
    assert!(err.contains(&format!("pid={}", first.id())), "{err}");
}

#[test]
fn a_failing_run_is_a_row_and_the_exit_code_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("failing");
    let out = run_quick(
        &dir,
        2,
        &[
            "--set",
            "sweep.basic_wind_speed_mps=[10.0]",
            "--set",
            "sweep.vehicle_speed_kmh=[120.0]",
            "--set",
            // A gravity too strong for the truck's roll stiffness: the simulator refuses the
            // run (an unknown lane is refused with the pipeline, before any run).
            "sweep.\"simulation.gravity_mps2\"=[9.80665, 1e306]",
            "--stages",
            "simulate,analyze,aggregate",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let runs: Vec<wvbi::table::RunRow> =
        wvbi::table::read_rows(&dir.join("tables/runs.parquet")).unwrap();
    assert_eq!(runs.len(), 4);
    let failed: Vec<_> = runs.iter().filter(|r| r.status == "failed").collect();
    assert_eq!(failed.len(), 2);
    for r in failed {
        let e = r.error.as_deref().unwrap();
        assert!(e.contains("not stable under gravity"), "{e}");
    }
}

#[test]
fn verify_confirms_a_log() {
    let dir = reference();
    let log = files(dir, "logs").remove(0).0;
    let out = wvbi().arg("verify").arg(dir.join(&log)).output().unwrap();
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stderr).contains("identical"));
}

#[test]
fn duckdb_reads_the_parts_and_the_sweep_tables() {
    let ready = Command::new("python3")
        .args(["-c", "import duckdb"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ready {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but python3 cannot import duckdb: install .ci/requirements.txt"
        );
        eprintln!("SKIPPED: python3 cannot import duckdb (pip install -r .ci/requirements.txt)");
        return;
    }
    let script = format!("{}/tests/python/check_sweep.py", env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("python3")
        .arg(script)
        .arg(reference())
        .args(["8", "2"])
        .output()
        .unwrap();
    ok(&out);
    println!("{}", String::from_utf8_lossy(&out.stdout));
}
