//! The paper pipeline end to end (364 runs: simulate, analyze, aggregate, report) with the time
//! it takes, and its tables read with DuckDB. Slow (minutes on 2 cores): ignored by default; CI
//! runs it with `cargo test --release --test pipeline_paper -- --ignored --nocapture`.

use std::process::Command;
use std::time::Instant;

#[test]
#[ignore = "the full paper sweep: minutes; run with --ignored"]
fn paper_pipeline_end_to_end_and_read_with_duckdb() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("paper");
    let pipeline = format!("{}/pipelines/paper.toml", env!("CARGO_MANIFEST_DIR"));
    let solver = std::env::var("WVBI_PAPER_SOLVER").unwrap_or_else(|_| "modal".into());
    let t0 = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["run", &pipeline, "--json", "--jobs", "2", "--set"])
        .arg(format!("simulation.solver={solver}"))
        .arg("--out")
        .arg(&dir)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .output()
        .unwrap();
    let wall = t0.elapsed().as_secs_f64();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Every run is analysed, or its truck overturned (no log: it counts with LTR = 1).
    assert_eq!(s["failed"], 0, "{s}");
    let (ok, overturned) = (s["ok"].as_u64().unwrap(), s["overturned"].as_u64().unwrap());
    assert_eq!(ok + overturned, 364, "{s}");
    println!(
        "paper pipeline ({solver}): 364 runs ({ok} ok, {overturned} overturned) in {wall:.1} s wall; stages {}",
        s["seconds"]
    );
    let script = format!("{}/tests/python/check_sweep.py", env!("CARGO_MANIFEST_DIR"));
    let py = Command::new("python3")
        .arg(script)
        .arg(&dir)
        .args(["364", "7"])
        .output()
        .unwrap();
    assert!(
        py.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&py.stdout),
        String::from_utf8_lossy(&py.stderr)
    );
    println!("{}", String::from_utf8_lossy(&py.stdout));
    assert!(dir.join("report/index.html").is_file());
}
