//! Run folders as archives, end to end with the real simulator on a small sweep of the quick
//! pipeline: a finished folder moved elsewhere reruns from its own pipeline.toml (nothing to
//! redo), verifies (manifest, logs, sweep tables, re-simulation), and a fresh run from it gives
//! the same bytes, file for file; `wvbi verify DIR` names each file that differs; a run into a
//! folder holding another plan is refused naming both, `--replace` removes the old plan's files
//! and keeps the runs both plans share; every reader opens the sweep tables with their typed
//! parameter columns.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn wvbi() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_wvbi"));
    c.env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT");
    c
}

fn text(out: &Output) -> String {
    format!(
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

fn ok(out: &Output) {
    assert!(out.status.success(), "{}", text(out));
}

/// The small sweep: U_b 0 (baseline) and 20 m/s at the given vehicle speeds, one road class
/// swept by its dotted key (a parameter column with a dot in its name).
fn small(vehicle: &str) -> Vec<String> {
    [
        "--set",
        // A wind in which the truck stands at both speeds (at 20 m/s it overturns at 120 km/h).
        "sweep.basic_wind_speed_mps=[10.0]",
        "--set",
        &format!("sweep.vehicle_speed_kmh={vehicle}"),
        "--set",
        "sweep.\"road.spectrum.class\"=[\"B\"]",
    ]
    .map(String::from)
    .to_vec()
}

fn run(pipeline: Option<&Path>, dir: &Path, extra: &[String]) -> Output {
    let mut c = wvbi();
    c.args(["run", "--quiet", "--jobs", "2", "--json"]);
    if let Some(p) = pipeline {
        c.arg(p);
    }
    c.arg("--out").arg(dir).args(extra).output().unwrap()
}

fn summary(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(out)))
}

/// Every file under `dir` but the lock files, relative path and bytes, sorted.
fn files(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    fn walk(base: &Path, d: &Path, out: &mut Vec<(PathBuf, Vec<u8>)>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, out);
            } else if !p.to_string_lossy().ends_with(".lock") {
                let rel = p.strip_prefix(base).unwrap().to_path_buf();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

fn copy_dir(from: &Path, to: &Path) {
    for (rel, bytes) in files(from) {
        let p = to.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, bytes).unwrap();
    }
}

fn verify(dir: &Path, extra: &[&str]) -> Output {
    wvbi().arg("verify").arg(dir).args(extra).output().unwrap()
}

fn count(dir: &Path, sub: &str) -> usize {
    std::fs::read_dir(dir.join(sub)).map_or(0, |d| d.count())
}

/// A finished folder of the small sweep at 80 km/h (made once, shared).
fn finished() -> &'static Path {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        // A static is never dropped, so a TempDir here would leak one folder per test run into
        // /tmp: the folder lives in cargo's per-target scratch space instead, emptied first.
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("pipeline_archive/finished");
        let _ = std::fs::remove_dir_all(&dir);
        ok(&run(None, &dir, &small("[80.0]")));
        dir
    })
}

#[test]
fn a_moved_folder_reruns_and_verifies_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let moved = tmp.path().join("elsewhere/archive");
    std::fs::create_dir_all(moved.parent().unwrap()).unwrap();
    copy_dir(finished(), &moved);
    // The folder's pipeline names its own copies of the inputs, nothing outside.
    let pipeline = std::fs::read_to_string(moved.join("pipeline.toml")).unwrap();
    assert!(
        pipeline.contains("bridge = \"inputs/bridge/wild_bridge.toml\""),
        "{pipeline}"
    );
    assert!(
        pipeline.contains("limits_dir = \"inputs/limits\""),
        "{pipeline}"
    );
    assert!(!pipeline.contains(".."), "{pipeline}");
    for f in [
        "inputs/bridge/wild_bridge.toml",
        "inputs/vehicle/high_sided_truck.toml",
        "inputs/limits/iso2631_2_base_vertical.csv",
        "manifest.json",
    ] {
        assert!(moved.join(f).is_file(), "{f}");
    }
    // Rerun in place from its own pipeline.toml, from another working directory: resume,
    // nothing to redo, nothing changed.
    let before = files(&moved);
    let out = wvbi()
        .current_dir(tmp.path())
        .args([
            "run",
            "--quiet",
            "--json",
            "elsewhere/archive/pipeline.toml",
        ])
        .args(["--out", "elsewhere/archive"])
        .output()
        .unwrap();
    ok(&out);
    let s = summary(&out);
    assert_eq!(
        (s["skipped"].as_u64(), s["simulated"].as_u64()),
        (Some(2), Some(0)),
        "{s}"
    );
    let after = files(&moved);
    assert!(before == after, "a resumed run changed the folder");
    // Verify the whole folder, the logs re-simulated too.
    let out = verify(&moved, &["--resimulate"]);
    ok(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(" 0 failed"), "{err}");
    for check in ["manifest", "log", "table", "resimulate"] {
        assert!(err.contains(&format!("ok   {check}")), "{check}: {err}");
    }
    // A fresh run from the archived pipeline: the same bytes, file for file (manifest too).
    let fresh = tmp.path().join("fresh");
    ok(&run(Some(&moved.join("pipeline.toml")), &fresh, &[]));
    let (a, b) = (files(&moved), files(&fresh));
    let names = |f: &[(PathBuf, Vec<u8>)]| f.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b));
    for (x, y) in a.iter().zip(&b) {
        assert!(x.1 == y.1, "{}: different bytes", x.0.display());
    }
}

#[test]
fn verify_names_each_file_that_differs() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("tampered");
    copy_dir(finished(), &dir);
    let log = std::fs::read_dir(dir.join("logs"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let mut bytes = std::fs::read(&log).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 1;
    std::fs::write(&log, bytes).unwrap();
    let mut comfort = std::fs::read(dir.join("tables/comfort.parquet")).unwrap();
    comfort.push(0);
    std::fs::write(dir.join("tables/comfort.parquet"), comfort).unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let out = verify(&dir, &[]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    let rel = format!("logs/{}", log.file_name().unwrap().to_string_lossy());
    for line in [
        format!("FAIL manifest   {rel}: sha256"),
        format!("FAIL log        {rel}: sha256"),
        "FAIL manifest   tables/comfort.parquet".to_string(),
        "FAIL table      tables/comfort.parquet: differs".to_string(),
        "FAIL manifest   notes.txt: not in the manifest".to_string(),
        "ok   table      tables/safety.parquet".to_string(),
    ] {
        assert!(err.contains(&line), "{line}\n{err}");
    }
    assert!(err.contains(" 5 failed"), "{err}");
}

#[test]
fn another_plan_is_refused_and_replace_keeps_the_shared_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("folder");
    copy_dir(finished(), &dir);
    // Another plan: refused, both plans named, the way out said; the folder untouched.
    let before = files(&dir);
    let out = run(None, &dir, &small("[80.0, 120.0]"));
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("holds the plan `quick` (2 runs"), "{err}");
    assert!(err.contains("this run's plan is `quick` (4 runs"), "{err}");
    assert!(
        err.contains("--replace") && err.contains("another --out"),
        "{err}"
    );
    assert!(before == files(&dir), "a refused run changed the folder");
    // --replace: the two shared runs are kept, the two new ones simulated.
    let mut extra = small("[80.0, 120.0]");
    extra.push("--replace".into());
    let s = summary(&run(None, &dir, &extra));
    assert_eq!(
        (s["skipped"].as_u64(), s["simulated"].as_u64()),
        (Some(2), Some(2)),
        "{s}"
    );
    assert_eq!(count(&dir, "logs"), 4);
    // Down to 120 km/h: the 80 km/h runs' logs and parts go.
    let mut extra = small("[120.0]");
    extra.push("--replace".into());
    let s = summary(&run(None, &dir, &extra));
    assert_eq!(
        (s["skipped"].as_u64(), s["simulated"].as_u64()),
        (Some(2), Some(0)),
        "{s}"
    );
    assert_eq!(count(&dir, "logs"), 2);
    assert_eq!(count(&dir, "parts/comfort"), 2);
    assert_eq!(count(&dir, "parts/_done"), 2);
    ok(&verify(&dir, &[]));
}

#[test]
fn every_reader_opens_the_sweep_tables_with_their_parameter_columns() {
    let ready = Command::new("python3")
        .args(["-c", "import pyarrow"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ready {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but python3 cannot import pyarrow: install .ci/requirements.txt"
        );
        eprintln!("SKIPPED: python3 cannot import pyarrow (pip install -r .ci/requirements.txt)");
        return;
    }
    let root = env!("CARGO_MANIFEST_DIR");
    let mut c = Command::new("python3");
    c.arg(format!("{root}/tests/python/check_tables.py"))
        .arg(finished().join("tables"))
        .arg(format!("{root}/schemas/tables"))
        .args([
            "--expect-parameters",
            "basic_wind_speed_mps,vehicle_speed_kmh,seed,solver,direction,lane,road.spectrum.class,vehicle_class",
        ])
        // Written only for a wind management plan or a design (checked in tests/design_axis.rs);
        // `wvbi identify`'s tables are not a sweep's.
        .args([
            "--optional",
            &format!(
                "{},{},{},{},{},identified_modes,stabilization,setup_modes",
                wvbi::table::WIND_MANAGEMENT_TABLES.join(","),
                wvbi::table::DESIGN_TABLES.join(","),
                wvbi::table::SEARCH_TABLES.join(","),
                wvbi::table::YEAR_TABLES.join(","),
                wvbi::table::LADDER_TABLES.join(",")
            ),
        ]);
    if std::env::var_os("CI").is_some() {
        c.arg("--require-all");
    }
    let out = c.output().unwrap();
    ok(&out);
    println!("{}", String::from_utf8_lossy(&out.stdout));
}
