//! Planning at scale (issue 14 parts 1-2): the compact plan's ids are the resolved
//! configurations' own (`RunConfig::run_id`, the sha256 of the whole `run.toml`), the streamed
//! `plan.json` has the bytes of the whole plan file pretty-printed at once (the format readers
//! know), and a plan of 100,100 runs is planned, sharded, resumed and aggregated (`--partial`)
//! at full size with only three runs analysed (synthetic logs stand in for the simulator's).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;
use wvbi::log::RunMetadata;
use wvbi::log::example::ExampleLog;
use wvbi::log::run::sha256_hex;
use wvbi::pipeline::folder::plan_file::PlanFile;
use wvbi::pipeline::folder::plan_json::PlanJson;
use wvbi::pipeline::{
    self, AnalysisSettings, Layout, NoProgress, Override, Pipeline, RunOptions, Shard, Stages,
    SweepPlan,
};
use wvbi::report::ReportSettings;
use wvbi::table::{self, ParameterValue, RunRow};

fn read(name: &str, sets: &[&str]) -> Pipeline {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Pipeline::read(Path::new(&format!("pipelines/{name}")), &overrides).unwrap()
}

/// Pipelines that sweep every kind of axis: the shipped three, a fleet with lanes and
/// directions, settings in all three tables, a table-valued setting, and seeds from every key.
fn pipelines() -> Vec<Pipeline> {
    vec![
        read("quick.toml", &[]),
        read("paper.toml", &[]),
        read("monte_carlo.toml", &[]),
        read(
            "quick.toml",
            &[
                "sweep.vehicle=[\"../data/vehicles/high_sided_truck.toml\", \"../data/vehicles/box_van.toml\"]",
                "sweep.\"simulation.direction\"=[\"eastbound\", \"westbound\"]",
                "sweep.\"simulation.solver\"=[\"modal\", \"direct\"]",
            ],
        ),
        read(
            "quick.toml",
            &[
                "sweep.\"road.spectrum.class\"=[\"A\", \"C\"]",
                "sweep.\"wind.orography\"=[1.0, 1.2]",
                "sweep.\"road.tyre\"=[{ contact_length_m = 0.2 }, { contact_length_m = 0.3 }]",
                "seed_from=\"all\"",
            ],
        ),
    ]
}

#[test]
fn compact_ids_are_the_resolved_configurations_hashes() {
    for p in pipelines() {
        let plan = SweepPlan::new(&p).unwrap();
        assert_eq!(plan.len(), p.run_count());
        for i in 0..plan.len() {
            let config = plan.config(i);
            let text = config.to_toml();
            assert_eq!(plan.run_id(i), config.run_id(), "{} run {i}", p.name);
            assert_eq!(plan.config_sha256(i), sha256_hex(text.as_bytes()));
            assert_eq!(plan.seed(i), config.seed);
            assert_eq!(plan.index_of(&plan.choice(i)), i);
        }
    }
}

/// `plan.json` as the whole-file writer had it (`wvbi-plan/2`, every field in this order).
#[derive(Serialize)]
struct WholePlanFile {
    format: String,
    pipeline: String,
    thresholds: Vec<f64>,
    analysis: AnalysisSettings,
    limits_dir: Option<String>,
    report: ReportSettings,
    axes: Vec<(String, Vec<String>)>,
    runs: Vec<WholeRun>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    inputs: Vec<wvbi::pipeline::spec::uncertainty::DeclaredInput>,
    #[serde(skip_serializing_if = "Option::is_none")]
    model: Option<wvbi::report::ModelSpec>,
}

#[derive(Serialize)]
struct WholeRun {
    index: usize,
    run_id: String,
    seed: String,
    config_sha256: String,
    parameters: BTreeMap<String, String>,
    typed_parameters: BTreeMap<String, ParameterValue>,
}

#[test]
fn streamed_plan_json_has_the_whole_files_bytes() {
    for p in pipelines() {
        let runs = pipeline::plan(&p).unwrap().runs;
        let whole = WholePlanFile {
            format: "wvbi-plan/2".into(),
            pipeline: p.name.clone(),
            thresholds: p.thresholds.clone(),
            analysis: p.analysis.clone(),
            limits_dir: Some("inputs/limits".into()),
            report: p.report.clone(),
            axes: p
                .axes
                .iter()
                .map(|a| {
                    (
                        a.key.clone(),
                        a.values.iter().map(pipeline::parameter_text).collect(),
                    )
                })
                .collect(),
            runs: runs
                .iter()
                .map(|r| WholeRun {
                    index: r.index,
                    run_id: r.run_id.clone(),
                    seed: r.config.seed.to_string(),
                    config_sha256: sha256_hex(r.config.to_toml().as_bytes()),
                    parameters: r.parameter_texts(),
                    typed_parameters: r.typed_parameters(),
                })
                .collect(),
            inputs: p.declared_inputs.clone(),
            model: p.model.clone(),
        };
        let expected = serde_json::to_string_pretty(&whole).unwrap();
        let sweep = SweepPlan::new(&p).unwrap();
        let json = PlanJson::new(&sweep, "inputs/limits");
        assert_eq!(json.to_text(), expected, "{}", p.name);
        // The scan hashes the same bytes and sees a file with them as unchanged.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("plan.json");
        let scan = json.scan(&path).unwrap();
        assert_eq!(scan.sha256, sha256_hex(expected.as_bytes()));
        assert!(!scan.unchanged);
        json.write(&path).unwrap();
        assert!(json.scan(&path).unwrap().unchanged);
        std::fs::write(&path, format!("{expected} ")).unwrap();
        assert!(
            !json.scan(&path).unwrap().unchanged,
            "a longer file differs"
        );
    }
}

/// Writes synthetic logs (standing in for the simulator's) for runs `indices` of a plan.
fn synthetic_logs(plan: &SweepPlan, dir: &Path, indices: &[usize]) {
    let layout = Layout::new(dir);
    std::fs::create_dir_all(layout.logs()).unwrap();
    for &i in indices {
        let r = plan.run(i);
        let meta = RunMetadata {
            run_id: r.run_id.clone(),
            seed: r.config.seed,
            solver: "synthetic".into(),
            parameters: r.parameter_texts(),
            log_epoch_ns: r.config.simulation.log_epoch_utc.unix_ns(),
        };
        ExampleLog::default()
            .write_run(layout.log(&r.run_id), &meta, &r.config.to_toml())
            .unwrap();
    }
}

#[test]
fn a_hundred_thousand_runs_plan_shard_resume_and_aggregate_at_full_size() {
    // The paper sweep with 275 seeds: 364 x 275 = 100,100 runs over 100 shards.
    let p = read(
        "paper.toml",
        &["sweep.seed={ from = 0, to = 274, step = 1 }"],
    );
    let plan = SweepPlan::new(&p).unwrap();
    assert_eq!(plan.len(), 100_100);
    let pick = |seed: &str, v: &str, u: &str| -> (usize, Vec<(String, String)>) {
        let only: Vec<(String, String)> = [
            ("seed", seed),
            ("vehicle_speed_kmh", v),
            ("basic_wind_speed_mps", u),
        ]
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
        let index = (0..plan.len())
            .find(|&i| {
                let t = plan.parameter_texts(i);
                only.iter().all(|(k, v)| &t[k] == v)
            })
            .unwrap();
        (index, only)
    };
    let picks = [
        pick("7", "100", "25"),
        pick("200", "60", "0"),
        pick("274", "120", "30"),
    ];
    let dir = tempfile::tempdir().unwrap();
    synthetic_logs(
        &plan,
        dir.path(),
        &picks.iter().map(|(i, _)| *i).collect::<Vec<_>>(),
    );
    let run = |index: usize, only: &[(String, String)]| {
        let o = RunOptions {
            jobs: 1,
            shard: Shard {
                index: index % 100,
                count: 100,
            },
            stages: Stages::parse("simulate,analyze").unwrap(),
            only: only.to_vec(),
            ..RunOptions::default()
        };
        pipeline::run_sweep(&p, dir.path(), &o, &NoProgress).unwrap()
    };
    let layout = Layout::new(dir.path());
    for (n, (index, only)) in picks.iter().enumerate() {
        let s = run(*index, only);
        assert_eq!(
            (s.runs_planned, s.runs_selected, s.analysed, s.simulated),
            (100_100, 1, 1, 0),
            "{s:?}"
        );
        println!("shard {}: {:?}", s.shard, s.seconds);
        let stamp = std::fs::metadata(layout.plan())
            .unwrap()
            .modified()
            .unwrap();
        // Resume: the run is complete, nothing is redone, plan.json is not rewritten.
        let again = run(*index, only);
        assert_eq!((again.skipped, again.analysed), (1, 0), "{again:?}");
        let after = std::fs::metadata(layout.plan())
            .unwrap()
            .modified()
            .unwrap();
        assert_eq!(stamp, after, "pick {n}: plan.json rewritten");
    }
    let (read_back, _) = PlanFile::read_with_sha256(&layout).unwrap();
    assert_eq!(read_back.runs.len(), 100_100);
    for (index, _) in &picks {
        assert_eq!(read_back.runs[*index].run_id, plan.run_id(*index));
        assert_eq!(
            read_back.runs[*index].config_sha256,
            plan.config_sha256(*index)
        );
    }
    let a = pipeline::tables::aggregate::aggregate(
        &pipeline::folder::RunFolder::open(dir.path()).unwrap(),
        true,
        &NoProgress,
    )
    .unwrap();
    assert_eq!((a.runs, a.missing.len()), (3, 100_097));
    let rows: Vec<RunRow> = table::read_rows(&layout.tables().join("runs.parquet")).unwrap();
    let mut expected: Vec<usize> = picks.iter().map(|(i, _)| *i).collect();
    expected.sort();
    assert_eq!(
        rows.iter().map(|r| r.run_id.clone()).collect::<Vec<_>>(),
        expected.iter().map(|&i| plan.run_id(i)).collect::<Vec<_>>(),
        "the runs in plan order"
    );
}
