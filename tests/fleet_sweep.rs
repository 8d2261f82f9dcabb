//! The fleet, the lanes and the directions of travel as sweep axes (issue 13 part 2): the plan
//! and its typed parameter columns, the alias, the bad inputs, and the shipped pipelines' run ids
//! pinned (the new settings stay out of the canonical run configuration at their defaults).

use std::collections::BTreeSet;
use std::path::Path;

use wvbi::pipeline::{Override, Pipeline, PipelineError, plan};
use wvbi::table::{ColumnType, ParameterBlock, ParameterValue};

/// sha256 of each shipped pipeline's run ids in plan order (one per line), pinned with the code
/// before issue 13 part 2: the fleet, lane and direction settings must not move them. `paper`
/// re-pinned on 2026-12-24, deliberately: pipelines/paper.toml became the paper's model (guided
/// contact, the wind at the vehicle point, the field at 0.002 s; issue 25 part 1), so its runs
/// are other runs; again on 2026-12-25, when its mean wind's heights became the ground's under
/// each point (`wind.exposure` back to its default, from the paper's l. 348-350 and 472-474);
/// quick and monte_carlo keep the pins of issue 13.
const SHIPPED_RUN_IDS: [(&str, usize, &str); 3] = [
    (
        "quick",
        8,
        "6a2eee2ee4383d0c9c96f0a4c32a760749c3d0d416aa3d6d5aa186f349b1bbbe",
    ),
    (
        "paper",
        364,
        "37ed67cb8dcbc3d68b18d04930c64381db5e658830ecb55be4d5b3cb7d139aca",
    ),
    (
        "monte_carlo",
        960,
        "a3ba6f54889043afd4b75b94347a5df85c86322d121696565b80b64397e41a35",
    ),
];

#[test]
fn the_shipped_pipelines_keep_their_run_ids() {
    for (name, count, sha) in SHIPPED_RUN_IDS {
        let p = Pipeline::read(Path::new(&format!("pipelines/{name}.toml")), &[]).unwrap();
        let ids: Vec<String> = plan(&p)
            .unwrap()
            .runs
            .into_iter()
            .map(|r| r.run_id)
            .collect();
        assert_eq!(ids.len(), count, "{name}");
        assert_eq!(
            wvbi::log::run::sha256_hex(ids.join("\n").as_bytes()),
            sha,
            "{name}: run ids changed"
        );
    }
}

fn sets(args: &[&str]) -> Vec<Override> {
    args.iter().map(|a| Override::parse(a).unwrap()).collect()
}

const ONE_POINT: [&str; 3] = [
    "sweep.basic_wind_speed_mps=[20.0]",
    "sweep.vehicle_speed_kmh=[100.0]",
    "baseline.no_wind=false",
];

fn quick(extra: &[&str]) -> Result<Pipeline, PipelineError> {
    let mut args: Vec<&str> = ONE_POINT.to_vec();
    args.extend_from_slice(extra);
    Pipeline::read(Path::new("pipelines/quick.toml"), &sets(&args))
}

const FLEET: &str =
    "sweep.vehicle=[\"../data/vehicles/high_sided_truck.toml\", \"../data/vehicles/box_van.toml\"]";
const LANES: &str = "sweep.\"simulation.lane\"=[\"lane1\", \"lane2\"]";
const DIRECTIONS: &str = "sweep.\"simulation.direction\"=[\"eastbound\", \"westbound\"]";

fn text(v: &ParameterValue) -> &str {
    match v {
        ParameterValue::Text(t) => t,
        other => panic!("{other:?} is not text"),
    }
}

#[test]
fn two_vehicles_two_lanes_two_directions_plan_eight_runs_with_typed_columns() {
    let p = quick(&[FLEET, LANES, DIRECTIONS]).unwrap();
    let runs = plan(&p).unwrap().runs;
    assert_eq!(runs.len(), 8);
    let mut combos = BTreeSet::new();
    for r in &runs {
        let t = r.typed_parameters();
        let (class, lane, direction) = (
            text(&t["vehicle_class"]),
            text(&t["lane"]),
            text(&t["direction"]),
        );
        // The run is what its columns say.
        let c = &r.config;
        assert_eq!(lane, c.simulation.lane);
        assert_eq!(direction, c.simulation.direction.name());
        assert!(
            c.vehicle.file.ends_with(&format!("{class}.toml")),
            "{class} {}",
            c.vehicle.file
        );
        assert_eq!(c.parameters["vehicle"].as_str(), Some(class));
        // The swept keys are shown under the facts' names only.
        for k in ["vehicle", "simulation.lane", "simulation.direction"] {
            assert!(!t.contains_key(k), "{k} repeated");
        }
        combos.insert((class.to_string(), lane.to_string(), direction.to_string()));
    }
    let expected: BTreeSet<(String, String, String)> = ["box_van", "high_sided_truck"]
        .iter()
        .flat_map(|v| {
            ["lane1", "lane2"].iter().flat_map(move |l| {
                ["eastbound", "westbound"]
                    .iter()
                    .map(move |d| (v.to_string(), l.to_string(), d.to_string()))
            })
        })
        .collect();
    assert_eq!(combos, expected);
    let ids: BTreeSet<&String> = runs.iter().map(|r| &r.run_id).collect();
    assert_eq!(ids.len(), 8);
    // The block every per-run table carries (PlanFile::run_parameter_block's input).
    let block = ParameterBlock::new(
        "run_id",
        runs.iter()
            .map(|r| (r.run_id.clone(), r.typed_parameters())),
    )
    .unwrap();
    for name in ["vehicle_class", "lane", "direction"] {
        let col = block
            .columns()
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("no {name} column"));
        assert_eq!(col.ty, ColumnType::String, "{name}");
    }
    // The axes: the fleet by class, in the sweep's order.
    let fleet = p.axes.iter().find(|a| a.key == "vehicle").unwrap();
    assert_eq!(
        fleet.values,
        vec![
            toml::Value::String("high_sided_truck".into()),
            toml::Value::String("box_van".into())
        ]
    );
    // A single-vehicle pipeline still carries the three facts.
    let one = plan(&quick(&[]).unwrap()).unwrap().runs;
    let t = one[0].typed_parameters();
    assert_eq!(text(&t["vehicle_class"]), "high_sided_truck");
    assert_eq!(text(&t["lane"]), "lane1");
    assert_eq!(text(&t["direction"]), "eastbound");
}

#[test]
fn a_top_level_list_is_the_fleet_axis() {
    let swept = plan(&quick(&[FLEET]).unwrap()).unwrap();
    let alias = plan(
        &quick(&["vehicle=[\"../data/vehicles/high_sided_truck.toml\", \"../data/vehicles/box_van.toml\"]"])
            .unwrap(),
    )
    .unwrap();
    let ids =
        |p: &wvbi::pipeline::Plan| p.runs.iter().map(|r| r.run_id.clone()).collect::<Vec<_>>();
    assert_eq!(ids(&swept), ids(&alias));
    assert_eq!(swept.runs.len(), 2);
    // The effective pipeline names the fleet under the sweep key, as copies in inputs/.
    let p = quick(&[FLEET]).unwrap();
    let doc: toml::Table = toml::from_str(&p.effective_toml).unwrap();
    assert!(!doc.contains_key("vehicle"));
    assert_eq!(
        doc["sweep"]["vehicle"],
        toml::Value::Array(vec![
            "inputs/vehicle/high_sided_truck.toml".into(),
            "inputs/vehicle/box_van.toml".into()
        ])
    );
}

fn message(e: PipelineError) -> String {
    wvbi::error_text(&e)
}

#[test]
fn bad_fleet_lane_and_direction_are_errors_naming_file_field_and_value() {
    let dir = tempfile::tempdir().unwrap();
    // A fleet entry whose file fails to load: the vehicle file's line, field and value.
    let good = std::fs::read_to_string("data/vehicles/box_van.toml").unwrap();
    let bad = good.replacen("mass_kg = 2680.0", "mass_kg = -5.0", 1);
    assert_ne!(good, bad);
    let bad_path = dir.path().join("broken_van.toml");
    std::fs::write(&bad_path, bad).unwrap();
    let arg = format!(
        "sweep.vehicle=[\"../data/vehicles/high_sided_truck.toml\", \"{}\"]",
        bad_path.display()
    );
    let e = message(quick(&[&arg]).unwrap_err());
    assert!(
        e.contains("broken_van.toml") && e.contains("body.mass_kg") && e.contains("-5"),
        "{e}"
    );
    // A missing file.
    let e = message(
        quick(&["sweep.vehicle=[\"../data/vehicles/high_sided_truck.toml\", \"../data/vehicles/no_such.toml\"]"])
            .unwrap_err(),
    );
    assert!(e.contains("no_such.toml") && e.contains("vehicle"), "{e}");
    // An unknown lane, swept or set.
    let e = message(quick(&["sweep.\"simulation.lane\"=[\"lane1\", \"lane9\"]"]).unwrap_err());
    assert!(
        e.contains("simulation.lane") && e.contains("lane9") && e.contains("wild_bridge.toml"),
        "{e}"
    );
    let e = message(quick(&["simulation.lane=lane7"]).unwrap_err());
    assert!(e.contains("lane") && e.contains("lane7"), "{e}");
    // A bad direction, swept or set.
    let e =
        message(quick(&["sweep.\"simulation.direction\"=[\"eastbound\", \"north\"]"]).unwrap_err());
    assert!(
        e.contains("simulation.direction") && e.contains("north"),
        "{e}"
    );
    let e = message(quick(&["simulation.direction=up"]).unwrap_err());
    assert!(e.contains("direction") && e.contains("up"), "{e}");
    // The fleet twice: a top-level list and the sweep key.
    let e = message(quick(&[FLEET, "vehicle=[\"../data/vehicles/box_van.toml\"]"]).unwrap_err());
    assert!(e.contains("twice"), "{e}");
    // Two files of one class.
    let twin = dir.path().join("van_copy.toml");
    std::fs::write(&twin, &good).unwrap();
    let arg = format!(
        "sweep.vehicle=[\"../data/vehicles/box_van.toml\", \"{}\"]",
        twin.display()
    );
    let e = message(quick(&[&arg]).unwrap_err());
    assert!(e.contains("box_van") && e.contains("class"), "{e}");
}
