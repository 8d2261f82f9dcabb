//! A full disk and a read-only output folder during a sweep: the sweep stops with a clear error
//! (the path and the OS's reason), leaves no partial file under a finished name (every part and
//! marker there is complete), and resumes once the disk allows, to the same bytes as a sweep that
//! never failed.
//!
//! The full disk is injected without root or a mount: the temporary file a writer is about to
//! create is made a symbolic link to `/dev/full` (every write to it fails with ENOSPC), so the
//! writer's real error path runs. The read-only folder needs a user whom permissions stop (not
//! root); under root that case prints a skip notice.

use std::path::{Path, PathBuf};

use wvbi::log::RunMetadata;
use wvbi::log::example::ExampleLog;
use wvbi::pipeline::layout::RUN_TABLES;
use wvbi::pipeline::{self, Layout, NoProgress, Pipeline, RunOptions, Stages};
use wvbi::table;

fn dev_full() -> bool {
    use std::io::Write;
    let ok = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .and_then(|mut f| f.write_all(&[0u8; 16]).and_then(|_| f.flush()))
        .is_err_and(|e| e.raw_os_error() == Some(28));
    if !ok {
        eprintln!("SKIPPED: no /dev/full that fails writes with ENOSPC on this system");
    }
    ok
}

/// A synthetic log (src/log/example.rs) for every planned run, standing in for the simulator's.
fn synthetic_logs(p: &Pipeline, dir: &Path) {
    let plan = pipeline::plan(p).unwrap();
    let layout = Layout::new(dir);
    std::fs::create_dir_all(layout.logs()).unwrap();
    for r in &plan.runs {
        let meta = RunMetadata {
            run_id: r.run_id.clone(),
            seed: r.config.seed,
            solver: "synthetic".into(),
            parameters: r.parameter_texts(),
            log_epoch_ns: r.config.simulation.log_epoch_utc.unix_ns(),
        };
        ExampleLog {
            duration_s: 4.0,
            ..ExampleLog::default()
        }
        .write_run(layout.log(&r.run_id), &meta, &r.config.to_toml())
        .unwrap();
    }
}

fn options(stages: &str) -> RunOptions {
    RunOptions {
        jobs: 1,
        stages: Stages::parse(stages).unwrap(),
        ..RunOptions::default()
    }
}

fn tables(dir: &Path) -> Vec<(String, Vec<u8>)> {
    RUN_TABLES
        .iter()
        .map(|t| {
            let p = dir.join("tables").join(format!("{t}.parquet"));
            (t.to_string(), std::fs::read(&p).unwrap())
        })
        .collect()
}

/// Every file under a finished name is complete: parts have their footer, markers parse.
fn no_partial_files(dir: &Path) {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(dir, &mut files);
    for f in files {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        if name.ends_with(".parquet") {
            assert!(table::is_readable(&f), "{} is partial", f.display());
        } else if name.ends_with(".json") {
            let text = std::fs::read_to_string(&f).unwrap();
            serde_json::from_str::<serde_json::Value>(&text)
                .unwrap_or_else(|e| panic!("{} is partial: {e}", f.display()));
        } else if name.ends_with(".mcap") {
            let r = wvbi::log::LogReader::open(&f).unwrap();
            assert!(r.truncation().is_none(), "{} is partial", f.display());
        }
    }
}

#[test]
fn a_full_disk_while_writing_parts_stops_cleanly_and_resumes() {
    if !dev_full() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let p = Pipeline::quick(&[]).unwrap();
    // The reference: the same sweep without a failure.
    let clean = tmp.path().join("clean");
    synthetic_logs(&p, &clean);
    pipeline::run_sweep(&p, &clean, &options("analyze,aggregate"), &NoProgress).unwrap();

    let dir = tmp.path().join("full");
    synthetic_logs(&p, &dir);
    let layout = Layout::new(&dir);
    let victim = &pipeline::plan(&p).unwrap().runs[3].run_id;
    let part = layout.part("comfort", victim);
    std::fs::create_dir_all(part.parent().unwrap()).unwrap();
    let tmp_part = part.with_file_name("part.parquet.tmp");
    std::os::unix::fs::symlink("/dev/full", &tmp_part).unwrap();
    let e = pipeline::run_sweep(&p, &dir, &options("analyze,aggregate"), &NoProgress).unwrap_err();
    // The error and its causes, as the CLI prints them.
    let e = wvbi::error_text(&e);
    assert!(e.contains("No space left on device"), "{e}");
    assert!(e.contains(victim.as_str()), "the error names the file: {e}");
    assert!(!part.exists(), "no part under the finished name");
    assert!(
        !layout.marker(victim).exists(),
        "the run is not marked done"
    );
    assert!(
        !dir.join("tables/comfort.parquet").exists(),
        "no sweep table from an incomplete sweep"
    );
    no_partial_files(&dir);
    // Space is back (the writer removed its temporary file; make sure), and the sweep resumes:
    // only the failed run is analysed again, and the tables are those of the clean sweep.
    let _ = std::fs::remove_file(&tmp_part);
    let s = pipeline::run_sweep(&p, &dir, &options("analyze,aggregate"), &NoProgress).unwrap();
    assert_eq!((s.ok, s.failed, s.analysed), (8, 0, 1), "{s:?}");
    no_partial_files(&dir);
    assert_eq!(tables(&dir), tables(&clean));
}

#[test]
fn a_full_disk_while_writing_a_log_stops_cleanly_and_resumes() {
    if !dev_full() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    // One real run (the quick pipeline's baseline at its first vehicle speed): the simulator's
    // log writer meets the full disk.
    let p = Pipeline::quick(&[]).unwrap();
    let run = pipeline::plan(&p)
        .unwrap()
        .runs
        .into_iter()
        .find(|r| r.config.basic_wind_speed_mps == 0.0)
        .unwrap();
    let o = RunOptions {
        only: run
            .parameter_texts()
            .into_iter()
            .filter(|(k, _)| k == "basic_wind_speed_mps" || k == "vehicle_speed_kmh")
            .collect(),
        ..options("simulate,analyze")
    };
    let dir = tmp.path().join("out");
    let layout = Layout::new(&dir);
    std::fs::create_dir_all(layout.logs()).unwrap();
    let log = layout.log(&run.run_id);
    let tmp_log = wvbi::log::writer::temporary_path(&log);
    std::os::unix::fs::symlink("/dev/full", &tmp_log).unwrap();
    let e = pipeline::run_sweep(&p, &dir, &o, &NoProgress).unwrap_err();
    // The error and its causes, as the CLI prints them.
    let e = wvbi::error_text(&e);
    assert!(e.contains("cannot write the log"), "{e}");
    // The path of the temporary log; the mcap crate's I/O error text does not carry the OS
    // reason (see the report: `LogError::Mcap { source: McapError::Io }` could become `Io`).
    assert!(e.contains(tmp_log.to_str().unwrap()), "{e}");
    assert!(e.contains("I/O error"), "{e}");
    assert!(!log.exists(), "no log under the finished name");
    assert!(
        !layout.marker(&run.run_id).exists(),
        "a full disk is not a failed run: no marker"
    );
    no_partial_files(&dir);
    std::fs::remove_file(&tmp_log).unwrap();
    let s = pipeline::run_sweep(&p, &dir, &o, &NoProgress).unwrap();
    assert_eq!((s.ok, s.failed, s.simulated), (1, 0, 1), "{s:?}");
    no_partial_files(&dir);
}

#[test]
fn a_read_only_output_folder_is_a_clear_error_and_resumes() {
    use std::os::unix::fs::PermissionsExt;
    let tmp = tempfile::tempdir().unwrap();
    let p = Pipeline::quick(&[]).unwrap();
    let dir = tmp.path().join("out");
    synthetic_logs(&p, &dir);
    let parts = dir.join("parts");
    std::fs::create_dir_all(&parts).unwrap();
    std::fs::set_permissions(&parts, std::fs::Permissions::from_mode(0o555)).unwrap();
    if std::fs::write(parts.join("probe"), b"x").is_ok() {
        let _ = std::fs::remove_file(parts.join("probe"));
        std::fs::set_permissions(&parts, std::fs::Permissions::from_mode(0o755)).unwrap();
        eprintln!(
            "SKIPPED: permissions do not stop this user's writes (root); the read-only case needs another user"
        );
        return;
    }
    let e = pipeline::run_sweep(&p, &dir, &options("analyze,aggregate"), &NoProgress).unwrap_err();
    // The error and its causes, as the CLI prints them.
    let e = wvbi::error_text(&e);
    assert!(e.contains("Permission denied"), "{e}");
    no_partial_files(&dir);
    std::fs::set_permissions(&parts, std::fs::Permissions::from_mode(0o755)).unwrap();
    let s = pipeline::run_sweep(&p, &dir, &options("analyze,aggregate"), &NoProgress).unwrap();
    assert_eq!((s.ok, s.failed), (8, 0), "{s:?}");
    no_partial_files(&dir);
}
