//! Sweeps at scale (issue 14): planning 10^3, 10^4 and 10^5 runs, a shard's fixed cost in a
//! 10^5-run folder, and `aggregate` of 10^4 and 10^5 synthetic complete runs
//! (`pipeline::runs::synthetic`), each timed by divan (linearity: the 10^5 / 10^4 ratio) and, first,
//! once with its peak resident memory (VmHWM, reset through /proc/self/clear_refs before each).
//!
//! `cargo bench --bench scale`. Environment: `WVBI_SCALE_MAX=10000` leaves out the 10^5-run
//! folder (its 700,000 parts take minutes to write and ~3 GB); `WVBI_SCALE_PAPER=1` also runs
//! the paper sweep and prints its per-phase breakdown ([`paper_sweep_breakdown`], issue 14
//! part 3). `WVBI_SCALE_DIR=D WVBI_SCALE_SETUP=1` only writes the synthetic folders under `D`
//! (kept; for timing `wvbi aggregate D/runs-N` of two builds back to back).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Instant;

use wvbi::pipeline::folder::plan_json::PlanJson;
use wvbi::pipeline::{self, NoProgress, Override, Pipeline, RunOptions, Shard, Stages, SweepPlan};

/// The paper pipeline resized to `runs` (10 vehicle speeds x 100 wind speeds x `runs / 1000`
/// seeds, no baselines).
fn pipeline(runs: usize) -> Pipeline {
    assert!(runs.is_multiple_of(1000) && runs >= 1000);
    let sets = [
        "sweep.vehicle_speed_kmh={ from = 30.0, to = 120.0, step = 10.0 }".to_string(),
        "sweep.basic_wind_speed_mps={ from = 0.5, to = 50.0, step = 0.5 }".to_string(),
        "baseline.no_wind=false".to_string(),
        format!(
            "sweep.seed={{ from = 0, to = {}, step = 1 }}",
            runs / 1000 - 1
        ),
    ];
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipelines/paper.toml");
    let p = Pipeline::read(&path, &overrides).unwrap();
    assert_eq!(p.run_count(), runs);
    p
}

fn largest() -> usize {
    std::env::var("WVBI_SCALE_MAX")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000)
}

/// VmHWM and VmRSS of this process, MB.
fn memory_mb() -> (f64, f64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<f64>().ok())
            .map_or(f64::NAN, |kb| kb / 1024.0)
    };
    (field("VmHWM:"), field("VmRSS:"))
}

/// Runs `f` once; prints its time and the peak resident memory while it ran.
fn measured<T>(what: &str, f: impl FnOnce() -> T) -> T {
    // "5" resets the peak to the current resident set (Linux >= 4.0).
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let (_, before) = memory_mb();
    let t = Instant::now();
    let out = f();
    let s = t.elapsed().as_secs_f64();
    let (peak, _) = memory_mb();
    println!(
        "{what:<44} {s:>8.2} s   peak RSS {peak:>7.1} MB ({:+.1} MB over the {before:.1} MB before)",
        peak - before
    );
    out
}

/// A shard's planning: the plan and its `plan.json` hash (what every shard does first).
fn plan_and_hash(p: &Pipeline) -> String {
    let plan = SweepPlan::new(p).unwrap();
    PlanJson::new(&plan, "inputs/limits")
        .scan(Path::new("/nonexistent/plan.json"))
        .unwrap()
        .sha256
}

/// The temporary root of the synthetic folders (removed at the end of `main`).
static TEMP: OnceLock<tempfile::TempDir> = OnceLock::new();

/// The synthetic folders, made once per size (every run complete): under `WVBI_SCALE_DIR` when
/// set (kept, and reused when complete), else temporary.
fn folder(runs: usize) -> PathBuf {
    static DIRS: OnceLock<std::sync::Mutex<BTreeMap<usize, PathBuf>>> = OnceLock::new();
    let dirs = DIRS.get_or_init(Default::default);
    let mut dirs = dirs.lock().unwrap();
    dirs.entry(runs)
        .or_insert_with(|| {
            let root = match std::env::var("WVBI_SCALE_DIR") {
                Ok(d) => PathBuf::from(d),
                Err(_) => TEMP
                    .get_or_init(|| tempfile::tempdir().unwrap())
                    .path()
                    .to_path_buf(),
            };
            let dir = root.join(format!("runs-{runs}"));
            let done = dir.join(".synthetic-complete");
            if !done.exists() {
                let p = pipeline(runs);
                let plan = SweepPlan::new(&p).unwrap();
                let t = Instant::now();
                let all: Vec<usize> = (0..plan.len()).collect();
                pipeline::runs::synthetic::complete_runs(&plan, &dir, &all).unwrap();
                std::fs::write(&done, b"").unwrap();
                println!(
                    "(setup: {runs} synthetic complete runs written in {:.1} s)",
                    t.elapsed().as_secs_f64()
                );
            }
            dir
        })
        .clone()
}

/// What `wvbi aggregate DIR` does: the sweep tables, then the folder's manifest (which hashes
/// every file of the folder).
fn aggregate(dir: &Path) -> pipeline::tables::aggregate::AggregateSummary {
    let summary = pipeline::tables::aggregate::aggregate(
        &pipeline::folder::RunFolder::open(dir).unwrap(),
        false,
        &NoProgress,
    )
    .unwrap();
    pipeline::folder::manifest::write_manifest(&pipeline::Layout::new(dir)).unwrap();
    summary
}

/// Shard 3 of 100 of a complete folder: plan, lock, plan.json scan, the resume scan of its runs
/// (all complete: nothing simulated).
fn shard_fixed_cost(p: &Pipeline, dir: &Path) -> pipeline::SweepSummary {
    let o = RunOptions {
        jobs: 2,
        shard: Shard {
            index: 3,
            count: 100,
        },
        stages: Stages::parse("simulate,analyze").unwrap(),
        ..RunOptions::default()
    };
    let s = pipeline::run_sweep(p, dir, &o, &NoProgress).unwrap();
    assert_eq!(s.skipped, s.runs_selected);
    s
}

/// The paper sweep's per-phase breakdown (issue 14 part 3): `wvbi run pipelines/paper.toml
/// --jobs 2`, its stage times (`SweepSummary::seconds`, wall) and its runs' phases
/// (`SweepSummary::phases_s`: thread seconds summed over the runs, up to 2x the wall time of
/// simulate+analyze).
fn paper_sweep_breakdown() {
    let dir = tempfile::tempdir().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipelines/paper.toml");
    let p = Pipeline::read(&path, &[]).unwrap();
    let o = RunOptions {
        jobs: 2,
        ..RunOptions::default()
    };
    let s = measured("paper sweep (364 runs, all stages, 2 jobs)", || {
        pipeline::run_sweep(&p, dir.path(), &o, &NoProgress).unwrap()
    });
    println!("  stages (wall s): {:?}", s.seconds);
    let phases = s.phases_s.named();
    let total: f64 = phases.iter().map(|(_, v)| v).sum();
    println!(
        "  run phases (thread s, summed over the {} runs):",
        s.runs_selected
    );
    for (name, v) in phases {
        println!("    {name:<14} {v:>7.1} s  {:>5.1} %", 100.0 * v / total);
    }
}

fn main() {
    let sizes: Vec<usize> = [1_000, 10_000, 100_000]
        .into_iter()
        .filter(|&n| n <= largest())
        .collect();
    if std::env::var("WVBI_SCALE_SETUP").is_ok_and(|v| v == "1") {
        for &n in sizes.iter().filter(|&&n| n >= 10_000) {
            println!("{}", folder(n).display());
        }
        return;
    }
    println!("once each, with the peak resident memory:");
    for &n in &sizes {
        let p = pipeline(n);
        measured(&format!("plan + plan.json hash, {n} runs"), || {
            plan_and_hash(&p)
        });
    }
    for &n in sizes.iter().filter(|&&n| n >= 10_000) {
        let dir = folder(n);
        let a = measured(&format!("aggregate + manifest, {n} synthetic runs"), || {
            aggregate(&dir)
        });
        assert_eq!(a.runs, n);
        println!("  phases (s): {:?}", a.seconds);
        let p = pipeline(n);
        let s = measured(&format!("shard 3/100 fixed cost, {n} runs"), || {
            shard_fixed_cost(&p, &dir)
        });
        println!(
            "  its {} runs (all complete, skipped); stages (s): {:?}",
            s.runs_selected, s.seconds
        );
    }
    if std::env::var("WVBI_SCALE_PAPER").is_ok_and(|v| v == "1") {
        paper_sweep_breakdown();
    }
    divan::main();
    if let Some(t) = TEMP.get() {
        let _ = std::fs::remove_dir_all(t.path());
    }
}

#[divan::bench(args = [1_000, 10_000, 100_000], sample_count = 3, sample_size = 1)]
fn plan(bencher: divan::Bencher, runs: usize) {
    if runs > largest() {
        return;
    }
    let p = pipeline(runs);
    bencher.bench(|| plan_and_hash(&p));
}

#[divan::bench(args = [10_000, 100_000], sample_count = 2, sample_size = 1)]
fn aggregate_synthetic(bencher: divan::Bencher, runs: usize) {
    if runs > largest() {
        return;
    }
    let dir = folder(runs);
    bencher.bench(|| aggregate(&dir).runs);
}
