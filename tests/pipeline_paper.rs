//! The paper pipeline end to end (364 runs: simulate, analyze, aggregate, report) with the time
//! it takes, and its tables read with DuckDB. Slow (minutes on 2 cores): ignored by default; CI
//! runs it with `cargo test --release --test pipeline_paper -- --ignored --nocapture
//! --test-threads 1` (one study at a time: each takes both cores). The shipped sensitivity study
//! (pipelines/sensitivity.toml) runs here too.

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
    let s = wvbi_run(
        &pipeline,
        &dir,
        &[&format!("simulation.solver={solver}")],
        false,
    );
    let wall = t0.elapsed().as_secs_f64();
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
    // The paper's model (guided contact) crosses at every wind: every curve of every figure is
    // drawn, and every claim is measured on model `paper`.
    assert_eq!(overturned, 0, "{s}");
    every_curve_drawn(&s);
    let paper = comparison(&dir);
    assert!(paper.iter().all(|r| r.model == "paper"));
    assert!(
        paper.iter().all(|r| r.status != "not_evaluable"),
        "{paper:?}"
    );
    let fig15b = paper
        .iter()
        .find(|r| r.claim_id == "fig15b_no_restriction_below_15");
    assert_eq!(fig15b.unwrap().criterion.as_deref(), Some("raw"));
    critical_winds_by_search_are_the_grids(&dir, &pipeline, &solver);
    ladder_starts_at_the_paper_model(&paper);
}

/// The ladder (pipelines/ladder.toml) end to end: every claim on every rung, and its rung 0 is
/// the paper's model: the same runs (the same seed, files and settings: the same physics),
/// so each claim measured on runs both grids have equals the paper pipeline's value.
fn ladder_starts_at_the_paper_model(paper: &[wvbi::table::PaperComparisonRow]) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ladder");
    let pipeline = format!("{}/pipelines/ladder.toml", env!("CARGO_MANIFEST_DIR"));
    let t0 = Instant::now();
    let s = wvbi_run(&pipeline, &dir, &[], false);
    println!(
        "ladder pipeline: {} runs in {:.1} s wall",
        s["ok"].as_u64().unwrap() + s["overturned"].as_u64().unwrap(),
        t0.elapsed().as_secs_f64()
    );
    assert_eq!(s["failed"], 0, "{s}");
    let rows: Vec<wvbi::table::ReplicationLadderRow> =
        wvbi::table::read_rows(&dir.join("tables/replication_ladder.parquet")).unwrap();
    let claims = paper.len();
    assert_eq!(rows.len(), 6 * claims);
    assert!(dir.join("report/ladder.html").is_file());
    for p in paper.iter().filter(|p| {
        // Claims on the three speeds and the integer winds of both grids.
        !p.claim_id.starts_with("fig15b") && !p.claim_id.starts_with("fig12")
    }) {
        let r = rows
            .iter()
            .find(|r| r.rung_index == 0 && r.claim_id == p.claim_id)
            .unwrap();
        assert_eq!(
            (r.value, r.reproduced),
            (p.wvbi_value, p.reproduced),
            "{}: ladder rung 0 {} against the paper pipeline's {}",
            p.claim_id,
            r.why,
            p.why
        );
    }
    for r in &rows {
        println!(
            "ladder {} {:<28} {:<48} {:>10} {}",
            r.rung_index,
            r.rung,
            r.claim_id,
            r.value.map_or("-".to_string(), |v| format!("{v:.4}")),
            r.status
        );
    }
}

/// wvbi's engineering model (pipelines/engineering.toml) end to end: its report draws every
/// curve of every figure it shows, and its claims are measured on model `engineering` with the
/// stated criterion.
#[test]
#[ignore = "the engineering sweep: minutes; run with --ignored"]
fn engineering_pipeline_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("engineering");
    let pipeline = format!("{}/pipelines/engineering.toml", env!("CARGO_MANIFEST_DIR"));
    let t0 = Instant::now();
    let s = wvbi_run(&pipeline, &dir, &[], false);
    let (ok, overturned) = (s["ok"].as_u64().unwrap(), s["overturned"].as_u64().unwrap());
    println!(
        "engineering pipeline: 567 runs ({ok} ok, {overturned} overturned) in {:.1} s wall; stages {}",
        t0.elapsed().as_secs_f64(),
        s["seconds"]
    );
    assert_eq!(s["failed"], 0, "{s}");
    assert_eq!(ok + overturned, 567, "{s}");
    every_curve_drawn(&s);
    let rows = comparison(&dir);
    assert!(rows.iter().all(|r| r.model == "engineering"));
    let fig15b = rows
        .iter()
        .find(|r| r.claim_id == "fig15b_no_restriction_below_15");
    assert_eq!(fig15b.unwrap().criterion.as_deref(), Some("stated"));
    for r in &rows {
        println!(
            "engineering {:<48} {:>10} {} {}",
            r.claim_id,
            r.wvbi_value.map_or("-".to_string(), |v| format!("{v:.4}")),
            r.status,
            r.why
        );
    }
}

/// No figure of the report lacks a curve (`wvbi run`'s notes name any that does).
fn every_curve_drawn(summary: &serde_json::Value) {
    let notes = summary["notes"].to_string();
    assert!(
        !notes.contains("has no data") && !notes.contains("no data in the tables"),
        "{notes}"
    );
}

fn comparison(dir: &std::path::Path) -> Vec<wvbi::table::PaperComparisonRow> {
    wvbi::table::read_rows(&dir.join("tables/paper_comparison.parquet")).unwrap()
}

/// The paper's critical wind curve by root search (issue 26 part 5) on the folder of the grid:
/// the grid's runs are kept (`--replace` keeps the runs both plans have), the search adds its
/// own; each vehicle speed's critical wind within the grid's step of the grid curve's, in at
/// most 60 runs for the 7 speeds (the grid: 357).
fn critical_winds_by_search_are_the_grids(dir: &std::path::Path, pipeline: &str, solver: &str) {
    use wvbi::table::{self, CriticalSearchRow, CriticalWindRow};
    let s = wvbi_run(
        pipeline,
        dir,
        &[
            &format!("simulation.solver={solver}"),
            "critical_search={ low_mps = 5.0, high_mps = 30.0 }",
        ],
        true,
    );
    assert_eq!(s["simulated"], 0, "the grid's runs are kept: {s}");
    let search: Vec<CriticalSearchRow> =
        table::read_rows(&table::table_path(dir, "critical_search")).unwrap();
    let grid: Vec<CriticalWindRow> =
        table::read_rows(&table::table_path(dir, "critical_wind")).unwrap();
    assert_eq!(search.len(), 7);
    let runs: i64 = search.iter().map(|r| r.n_runs).sum();
    for r in &search {
        let g = grid
            .iter()
            .find(|g| {
                g.criterion == "stated"
                    && g.statistic == "seed"
                    && g.vehicle_speed_kmh == r.vehicle_speed_kmh
            })
            .unwrap();
        let (found, on_grid) = (
            r.critical_basic_wind_speed_mps.unwrap(),
            g.critical_basic_wind_speed_mps.unwrap(),
        );
        println!(
            "critical wind at {} km/h: search {found:.2} m/s in {} runs, grid {on_grid:.2} m/s",
            r.vehicle_speed_kmh, r.n_runs
        );
        assert!((found - on_grid).abs() <= 0.5, "{r:?} against {g:?}");
    }
    println!("critical wind curve by search: {runs} runs (grid: 357)");
    assert!(runs <= 60, "{runs} runs");
}

/// The shipped sensitivity study end to end (pipelines/sensitivity.toml: Morris r = 10 over
/// the declared inputs at 120 km/h, root-searched critical winds), with its time and the three
/// inputs that dominate each measure.
#[test]
#[ignore = "the sensitivity study: about 1.5 minutes on 2 cores; run with --ignored"]
fn sensitivity_study_end_to_end() {
    use wvbi::table::{self, CriticalSearchRow, SensitivityRow};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sensitivity");
    let pipeline = format!("{}/pipelines/sensitivity.toml", env!("CARGO_MANIFEST_DIR"));
    let t0 = Instant::now();
    wvbi_run(&pipeline, &dir, &[], false);
    let wall = t0.elapsed().as_secs_f64();
    let search: Vec<CriticalSearchRow> =
        table::read_rows(&table::table_path(&dir, "critical_search")).unwrap();
    let runs: i64 = search.iter().map(|r| r.n_runs).sum();
    assert!(search.iter().all(|r| r.status == "converged"), "{search:?}");
    let rows: Vec<SensitivityRow> =
        table::read_rows(&table::table_path(&dir, "sensitivity")).unwrap();
    assert!(rows.iter().all(|r| r.used == 10 && r.note.is_empty()));
    println!(
        "sensitivity study: {} design points, {runs} search runs, in {wall:.1} s wall",
        search.len()
    );
    let mut measures: Vec<&str> = rows.iter().map(|r| r.measure.as_str()).collect();
    measures.dedup();
    for m in measures {
        let mut of: Vec<&SensitivityRow> = rows.iter().filter(|r| r.measure == m).collect();
        of.sort_by(|a, b| b.mu_star.unwrap().total_cmp(&a.mu_star.unwrap()));
        let top: Vec<String> = (of.iter().take(3))
            .map(|r| {
                format!(
                    "{} (mu* {:.4}, mu {:.4})",
                    r.input,
                    r.mu_star.unwrap(),
                    r.mu.unwrap()
                )
            })
            .collect();
        println!("  {m}: {}", top.join("; "));
    }
    // A larger rolling-moment coefficient lowers the critical wind at every step.
    let roll = (rows.iter())
        .find(|r| {
            r.measure == "critical_wind_120_kmh"
                && r.input == "vehicle.aerodynamics.coefficients.roll:scale"
        })
        .unwrap();
    assert_eq!(roll.mu.unwrap(), -roll.mu_star.unwrap(), "{roll:?}");
    // The bridge's frequency moves with its structure only: no aerodynamic, damping, wind,
    // road or truck input changes it at all; shorter approach piers stiffen it.
    for r in rows
        .iter()
        .filter(|r| r.measure == "first_lateral_frequency")
    {
        if r.input == "bridge.arch_bridge.pier_heights_m[0,1,4,5]:scale" {
            assert!(
                r.mu.unwrap() < 0.0 && r.mu == r.mu_star.map(|m| -m),
                "{r:?}"
            );
        } else {
            assert_eq!(r.mu_star, Some(0.0), "{r:?}");
        }
    }
}

/// `wvbi run PIPELINE --json --jobs 2 --out DIR` with `--set` for each of `sets` (and
/// `--replace`), outside any Slurm array; its JSON summary (a failure is the test's).
fn wvbi_run(
    pipeline: &str,
    dir: &std::path::Path,
    sets: &[&str],
    replace: bool,
) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(["run", pipeline, "--json", "--jobs", "2"])
        .args(replace.then_some("--replace"))
        .args(sets.iter().flat_map(|s| ["--set", *s]))
        .arg("--out")
        .arg(dir)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The explanations (pipelines/explain.toml): every unreproduced claim of the paper's model as a
/// design measure over the declared inputs, measured at every Morris point and weighed.
#[test]
#[ignore = "the explanations study: about 2 minutes on 2 cores; run with --ignored"]
fn explain_study_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("explain");
    let pipeline = format!("{}/pipelines/explain.toml", env!("CARGO_MANIFEST_DIR"));
    let t0 = Instant::now();
    let s = wvbi_run(&pipeline, &dir, &[], false);
    println!(
        "explain study: {} runs in {:.1} s wall",
        s["ok"].as_u64().unwrap() + s["overturned"].as_u64().unwrap(),
        t0.elapsed().as_secs_f64()
    );
    assert_eq!(s["failed"], 0, "{s}");
    let outputs: Vec<wvbi::table::DesignOutputRow> =
        wvbi::table::read_rows(&dir.join("tables/design_outputs.parquet")).unwrap();
    let page = std::fs::read_to_string(dir.join("report/sensitivity.html")).unwrap();
    let mut claims: Vec<&str> = Vec::new();
    for o in &outputs {
        let id = o.claim_id.as_deref().expect("every measure is a claim");
        if !claims.contains(&id) {
            claims.push(id);
        }
    }
    assert_eq!(claims.len(), 6);
    for id in claims {
        let of: Vec<_> = outputs
            .iter()
            .filter(|o| o.claim_id.as_deref() == Some(id))
            .collect();
        assert!(
            of.iter()
                .all(|o| o.value.is_some() && o.reproduced.is_some()),
            "{id}"
        );
        let yes = of.iter().filter(|o| o.reproduced == Some(true)).count();
        assert!(page.contains(&format!("Claim <code>{id}</code>")), "{id}");
        println!("explain {id}: reproduced at {yes} of {} points", of.len());
    }
}
