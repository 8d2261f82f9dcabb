//! The pipeline file: the shipped pipelines parse and plan to the documented run counts; errors
//! name the file, line, field and value (also for `--set` and sweep axes); run ids and seeds are
//! content-derived (not from the shard or the order); shards partition the plan evenly.

use std::collections::HashSet;
use std::path::Path;

use wvbi::pipeline::{self, Override, Pipeline, Shard};

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(name: &str, sets: &[&str]) -> Result<Pipeline, pipeline::PipelineError> {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Pipeline::read(&repo().join("pipelines").join(name), &overrides)
}

/// A pipeline text in the repository's pipelines/ folder (so the data paths resolve).
fn from_text(text: &str, sets: &[&str]) -> Result<Pipeline, pipeline::PipelineError> {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Pipeline::from_text("t.toml", text, &repo().join("pipelines"), &overrides)
}

const MINIMAL: &str = "name = \"t\"\nbridge = \"../data/bridges/wild_bridge.toml\"\nvehicle = \"../data/vehicles/high_sided_truck.toml\"\nseed = 1\n[sweep]\nbasic_wind_speed_mps = [10.0, 20.0]\nvehicle_speed_kmh = [80.0]\n";

fn err(r: Result<Pipeline, pipeline::PipelineError>) -> String {
    r.expect_err("an error").to_string()
}

#[test]
fn shipped_pipelines_plan_to_their_documented_sizes() {
    let paper = read("paper.toml", &[]).unwrap();
    let plan = pipeline::plan(&paper).unwrap();
    assert_eq!(plan.runs.len(), 357 + 7);
    let baselines = plan
        .runs
        .iter()
        .filter(|r| r.config.basic_wind_speed_mps == 0.0)
        .count();
    assert_eq!(baselines, 7);
    let ids: HashSet<&str> = plan.runs.iter().map(|r| r.run_id.as_str()).collect();
    assert_eq!(ids.len(), plan.runs.len());
    // Winds 5, 5.5, ..., 30 exactly (no 5.499999).
    let winds: HashSet<String> = plan
        .runs
        .iter()
        .map(|r| r.config.basic_wind_speed_mps.to_string())
        .collect();
    assert!(winds.contains("27.5") && winds.contains("30") && winds.contains("0"));
    let mc = read("monte_carlo.toml", &[]).unwrap();
    assert_eq!(pipeline::plan(&mc).unwrap().runs.len(), 12 * 4 * 20);
    let quick = Pipeline::quick(&[]).unwrap();
    let on_disk = read("quick.toml", &[]).unwrap();
    let (a, b) = (
        pipeline::plan(&quick).unwrap(),
        pipeline::plan(&on_disk).unwrap(),
    );
    assert_eq!(a.runs.len(), 8);
    // The embedded pipeline and the file plan the same runs (same ids: same configurations).
    let ids = |p: &pipeline::Plan| p.runs.iter().map(|r| r.run_id.clone()).collect::<Vec<_>>();
    assert_eq!(ids(&a), ids(&b));
}

#[test]
fn seeds_derive_from_the_sweep_seed_and_the_seed_parameters() {
    let p = from_text(MINIMAL, &["sweep.seed=[0, 1]"]).unwrap();
    let plan = pipeline::plan(&p).unwrap();
    // Default seed_from = ["seed"]: common random numbers across the speeds.
    let seeds: Vec<(String, u64)> = plan
        .runs
        .iter()
        .map(|r| (r.parameter_texts()["seed"].clone(), r.config.seed))
        .collect();
    for (s, seed) in &seeds {
        let same: Vec<u64> = seeds.iter().filter(|x| &x.0 == s).map(|x| x.1).collect();
        assert!(same.iter().all(|x| x == seed));
    }
    assert_ne!(seeds[0].1, seeds.last().unwrap().1);
    let expected = pipeline::derive_seed(1, &[("seed".to_string(), "0".to_string())].into());
    assert_eq!(plan.runs[0].config.seed, expected);
    // seed_from = "all": every run its own seed.
    let all = from_text(
        &MINIMAL.replace("seed = 1\n", "seed = 1\nseed_from = \"all\"\n"),
        &[],
    )
    .unwrap();
    let plan = pipeline::plan(&all).unwrap();
    let distinct: HashSet<u64> = plan.runs.iter().map(|r| r.config.seed).collect();
    assert_eq!(distinct.len(), plan.runs.len());
    // Another sweep seed, other seeds and ids.
    let other = from_text(MINIMAL, &["seed=2"]).unwrap();
    let o = pipeline::plan(&other).unwrap();
    assert_ne!(
        o.runs[0].config.seed,
        pipeline::plan(&p).unwrap().runs[0].config.seed
    );
    assert_ne!(o.runs[0].run_id, plan.runs[0].run_id);
}

#[test]
fn any_settings_field_can_be_a_sweep_axis() {
    let p = from_text(
        &format!("{MINIMAL}\"road.spectrum.class\" = [\"A\", \"C\"]\n\"analysis.ltr_threshold\" = [0.8, 1.0]\n"),
        &[],
    )
    .unwrap();
    let plan = pipeline::plan(&p).unwrap();
    // (0, 10, 20) winds x 1 vehicle x 2 classes; thresholds do not multiply runs.
    assert_eq!(plan.runs.len(), 6);
    assert_eq!(p.thresholds, vec![0.8, 1.0]);
    let classes: HashSet<String> = plan
        .runs
        .iter()
        .map(|r| r.config.road.spectrum.class.clone().unwrap())
        .collect();
    assert_eq!(classes, ["A".to_string(), "C".to_string()].into());
    assert_eq!(plan.runs[0].parameter_texts()["road.spectrum.class"], "A");
    // The same axis by --set, with a quoted dotted key.
    let q = from_text(
        MINIMAL,
        &["sweep.\"simulation.solver\"=[\"modal\", \"direct\"]"],
    )
    .unwrap();
    assert_eq!(pipeline::plan(&q).unwrap().runs.len(), 6);
}

#[test]
fn errors_name_file_line_field_and_value() {
    // Unknown key in a settings table.
    let e = err(from_text(
        &format!("{MINIMAL}[simulation]\nsolvr = \"modal\"\n"),
        &[],
    ));
    assert!(e.starts_with("t.toml:9:1"), "{e}");
    assert!(e.contains("solvr"), "{e}");
    // Wrong type.
    let e = err(from_text(
        &format!("{MINIMAL}[simulation]\ntime_step_s = \"fast\"\n"),
        &[],
    ));
    assert!(
        e.contains("t.toml:9:15") && e.contains("simulation.time_step_s"),
        "{e}"
    );
    // A sweep key that is no setting: located at the key.
    let e = err(from_text(
        &format!("{MINIMAL}\"road.spectrum.klass\" = [\"A\"]\n"),
        &[],
    ));
    assert!(e.starts_with("t.toml:8:1"), "{e}");
    assert!(e.contains("klass"), "{e}");
    // A sweep value of the wrong type.
    let e = err(from_text(
        &format!("{MINIMAL}\"simulation.time_step_s\" = [\"x\"]\n"),
        &[],
    ));
    assert!(e.contains("t.toml:8:1") && e.contains("\"x\""), "{e}");
    // A negative speed.
    let e = err(from_text(&MINIMAL.replace("[80.0]", "[-80.0]"), &[]));
    assert!(e.contains("t.toml:7:1") && e.contains("-80"), "{e}");
    // A missing axis.
    let e = err(from_text(
        &MINIMAL.replace("vehicle_speed_kmh = [80.0]\n", ""),
        &[],
    ));
    assert!(e.contains("vehicle_speed_kmh"), "{e}");
    // A missing bridge file.
    let e = err(from_text(
        &MINIMAL.replace("wild_bridge.toml", "nope.toml"),
        &[],
    ));
    assert!(e.contains("t.toml:2:10") && e.contains("nope.toml"), "{e}");
    // A bad range.
    let e = err(from_text(
        &MINIMAL.replace("[80.0]", "{ from = 60.0, to = 50.0, step = 10.0 }"),
        &[],
    ));
    assert!(e.contains("to >= from"), "{e}");
    // An analysis setting cannot be swept (except the threshold).
    let e = err(from_text(
        &format!("{MINIMAL}\"analysis.spectra\" = [true]\n"),
        &[],
    ));
    assert!(e.contains("only `analysis.ltr_threshold`"), "{e}");
}

#[test]
fn mode_table_settings_are_checked_at_reading() {
    let e = err(from_text(MINIMAL, &["analysis.modes.count=0"]));
    assert!(
        e.contains("analysis.modes.count") && e.contains("expected 1 to 100"),
        "{e}"
    );
    let e = err(from_text(MINIMAL, &["analysis.modes.min_mac=1.5"]));
    assert!(
        e.contains("analysis.modes.min_mac") && e.contains("1.5"),
        "{e}"
    );
    let e = err(from_text(MINIMAL, &["analysis.modes.targets=\"nope.csv\""]));
    assert!(
        e.contains("analysis.modes.targets") && e.contains("nope.csv"),
        "{e}"
    );
    // A targets file that is no target list: its line named.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("t.csv"),
        "mode,frequency_hz,kind\n1,0.9,sideways\n",
    )
    .unwrap();
    let at = dir.path().join("t.csv");
    let e = err(from_text(
        MINIMAL,
        &[&format!(
            "analysis.modes.targets={:?}",
            at.display().to_string()
        )],
    ));
    assert!(e.contains("t.csv") && e.contains("sideways"), "{e}");
    // A good one is the run folder's input, its path the copy's.
    let p = from_text(
        MINIMAL,
        &["analysis.modes.targets=\"../data/bridges/wild_bridge_modes.csv\""],
    )
    .unwrap();
    assert_eq!(
        p.analysis.modes.targets.as_deref(),
        Some("inputs/mode_targets.csv")
    );
    assert!(
        p.inputs
            .iter()
            .any(|(path, text)| path == "inputs/mode_targets.csv" && text.contains("0.874"))
    );
}

#[test]
fn overrides_go_through_the_same_validation() {
    let p = from_text(
        MINIMAL,
        &["simulation.solver=direct", "analysis.ltr_threshold=0.9"],
    )
    .unwrap();
    assert_eq!(p.thresholds, vec![0.9]);
    let plan = pipeline::plan(&p).unwrap();
    assert_eq!(
        plan.runs[0].config.simulation.solver,
        wvbi::simulate::Solver::Direct
    );
    let e = err(from_text(MINIMAL, &["simulation.solver=fastest"]));
    assert!(e.starts_with("--set simulation.solver=fastest"), "{e}");
    assert!(
        e.contains("simulation.solver") && e.contains("fastest"),
        "{e}"
    );
    let e = err(from_text(MINIMAL, &["simulation.solvr=direct"]));
    assert!(
        e.starts_with("--set simulation.solvr=direct") && e.contains("solvr"),
        "{e}"
    );
    // An error elsewhere is still located in the file.
    let e = err(from_text(
        &format!("{MINIMAL}[road]\nstep_m = \"x\"\n"),
        &["seed=3"],
    ));
    assert!(e.contains("t.toml:9") && e.contains("road.step_m"), "{e}");
    assert!(Override::parse("no-equals-sign").is_err());
}

#[test]
fn shards_partition_the_plan_evenly() {
    let paper = read("paper.toml", &[]).unwrap();
    let plan = pipeline::plan(&paper).unwrap();
    let n = 4;
    let mut seen = vec![0usize; plan.runs.len()];
    for k in 0..n {
        let shard = Shard { index: k, count: n };
        let mine: Vec<_> = plan.runs.iter().filter(|r| shard.owns(r.index)).collect();
        assert_eq!(mine.len(), plan.runs.len() / n);
        // Every vehicle speed equally in every shard (the cost of a run grows with 1/V).
        for v in [60.0, 90.0, 120.0] {
            let count = mine
                .iter()
                .filter(|r| r.config.vehicle_speed_kmh == v)
                .count();
            assert_eq!(count, 13, "shard {k}, V = {v}");
        }
        for r in mine {
            seen[r.index] += 1;
        }
    }
    assert!(seen.iter().all(|&c| c == 1));
    assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
    assert!(Shard::parse("4/4").is_err() && Shard::parse("x").is_err());
    let env = |k: &str| match k {
        "SLURM_ARRAY_TASK_ID" => Some("5".to_string()),
        "SLURM_ARRAY_TASK_MIN" => Some("4".to_string()),
        "SLURM_ARRAY_TASK_COUNT" => Some("4".to_string()),
        _ => None,
    };
    assert_eq!(
        Shard::from_slurm_env(env).unwrap(),
        Some(Shard { index: 1, count: 4 })
    );
    assert_eq!(Shard::from_slurm_env(|_| None).unwrap(), None);
}

/// `[analysis.safety]`: the defaults of data/safety/criterion.toml, zones resolved from the
/// bridge file, and each bad setting an error naming the setting and its value.
#[test]
fn safety_settings_resolve_and_bad_ones_are_named() {
    use wvbi::analysis::safety::ZoneSetting;
    let p = from_text(MINIMAL, &[]).unwrap();
    let s = &p.analysis.safety;
    assert_eq!(s.axles, ["front", "rear"]);
    assert_eq!(s.cutoff_hz(), Some(2.0));
    // The Wild Bridge's deck path runs from x = 0 to 157 m.
    assert_eq!(
        s.zone,
        ZoneSetting::Range {
            name: Some("bridge".into()),
            from_m: 0.0,
            to_m: 157.0
        }
    );
    let arch = from_text(MINIMAL, &["analysis.safety.zone=arch_span"]).unwrap();
    assert_eq!(
        arch.analysis.safety.criterion().zone,
        wvbi::analysis::safety::Zone {
            name: "arch_span".into(),
            from_m: Some(43.5),
            to_m: Some(113.5)
        }
    );
    let none = from_text(MINIMAL, &["analysis.safety.lowpass_hz=none"]).unwrap();
    assert_eq!(none.analysis.safety.criterion().lowpass_hz, None);
    let text = |extra: &str| format!("{MINIMAL}[analysis.safety]\n{extra}\n");
    for (extra, field, value) in [
        ("lowpass_hz = 125.0", "analysis.safety.lowpass_hz", "125"),
        (
            "lowpass_hz = \"sometimes\"",
            "analysis.safety.lowpass_hz",
            "sometimes",
        ),
        (
            "zone = { from_m = 300.0, to_m = 400.0 }",
            "analysis.safety.zone",
            "300",
        ),
        ("zone = \"pylon\"", "analysis.safety.zone", "pylon"),
        (
            "min_duration_s = 60.0",
            "analysis.safety.min_duration_s",
            "60",
        ),
        ("probability = 1.0", "analysis.safety.probability", "1"),
        ("probability = 0.0", "analysis.safety.probability", "0"),
        ("axles = []", "analysis.safety.axles", "[]"),
    ] {
        let e = err(from_text(&text(extra), &[]));
        assert!(
            e.contains(field) && e.contains(value) && e.contains("t.toml"),
            "{extra}: {e}"
        );
    }
    // The log rate's Nyquist follows the simulation setting.
    let e = err(from_text(
        MINIMAL,
        &[
            "simulation.log_rate_hz=100",
            "analysis.safety.lowpass_hz=50",
        ],
    ));
    assert!(
        e.contains("analysis.safety.lowpass_hz") && e.contains("50"),
        "{e}"
    );
}

/// The replication ladder plans its rungs as one axis: rung 0 is the paper's model (each run
/// the configuration `paper.toml` plans at the same speeds: the same seed, files and settings;
/// only the parameters that name them differ), each next value switches one more key.
#[test]
fn the_ladder_starts_at_the_paper_model_and_switches_one_key_per_rung() {
    let ladder = read("ladder.toml", &[]).unwrap();
    let plan = pipeline::plan(&ladder).unwrap();
    assert_eq!(plan.runs.len(), 5 * (26 * 3 + 3));
    assert_eq!(ladder.ladder.len(), 6);
    let paper = pipeline::plan(&read("paper.toml", &[]).unwrap()).unwrap();
    let rung = |r: &pipeline::PlannedRun| r.parameter_texts()["ladder_rung"].clone();
    let rung0: Vec<_> = plan.runs.iter().filter(|r| rung(r) == "0").collect();
    assert_eq!(rung0.len(), 81);
    for r in &rung0 {
        let a = &r.config;
        let b = &paper
            .runs
            .iter()
            .find(|p| {
                p.config.basic_wind_speed_mps == a.basic_wind_speed_mps
                    && p.config.vehicle_speed_kmh == a.vehicle_speed_kmh
            })
            .unwrap()
            .config;
        assert_eq!(a.seed, b.seed);
        assert_eq!(a.bridge.text, b.bridge.text);
        assert_eq!(a.vehicle.text, b.vehicle.text);
        assert_eq!(a.wind, b.wind);
        assert_eq!(a.road, b.road);
        assert_eq!(a.simulation, b.simulation);
    }
    // Rung 4 (unilateral contact) against rung 3 at one wind and speed: the contact alone.
    let at = |k: &str| {
        plan.runs
            .iter()
            .find(|r| {
                rung(r) == k
                    && r.config.basic_wind_speed_mps == 20.0
                    && r.config.vehicle_speed_kmh == 60.0
            })
            .unwrap()
    };
    let (three, four) = (at("3"), at("4"));
    let (p3, p4) = (three.parameter_texts(), four.parameter_texts());
    let differ: Vec<&String> = p4
        .iter()
        .filter(|(k, v)| p3.get(*k) != Some(v))
        .map(|(k, _)| k)
        .collect();
    assert_eq!(differ, ["ladder_rung", "simulation.contact"]);
}

#[test]
fn a_ladder_rung_whose_setting_does_not_exist_names_its_field() {
    let text = std::fs::read_to_string(repo().join("pipelines/ladder.toml")).unwrap();
    let e = err(from_text(
        &text.replace(
            "key = \"simulation.contact\"",
            "key = \"simulation.contacts\"",
        ),
        &[],
    ));
    assert!(
        e.contains("t.toml")
            && e.contains("ladder.rung[3].key")
            && e.contains("simulation.contacts"),
        "{e}"
    );
    let e = err(from_text(
        &text.replace("wvbi = \"unilateral\"", "wvbi = \"sticky\""),
        &[],
    ));
    assert!(
        e.contains("ladder.rung[3].key") && e.contains("sticky"),
        "{e}"
    );
    let e = err(from_text(
        &text,
        &["sweep.\"simulation.contact\"=[\"guided\"]"],
    ));
    assert!(e.contains("also a [sweep] axis"), "{e}");
    let e = err(from_text(
        &text.replace("criterion = \"stated\"", "criterion = \"eq15\""),
        &[],
    ));
    assert!(
        e.contains("ladder.rung[4].criterion") && e.contains("`eq15`"),
        "{e}"
    );
}
