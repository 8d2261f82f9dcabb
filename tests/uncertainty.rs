//! Declared uncertainty (issue 26 part 2): the shipped bridge and vehicle files declare what
//! their assumed values stand on, a pipeline can declare or replace a declaration, every run
//! folder's `inputs` table lists each input with its status, range and source, the runs do not
//! embed the declarations (their ids do not move), and every bad declaration is refused naming
//! the file, the field and the value.

use std::path::Path;

use wvbi::pipeline::spec::uncertainty::DeclaredInput;
use wvbi::pipeline::tables::inputs::row;
use wvbi::pipeline::{Override, Pipeline, PipelineError, plan};
use wvbi::sensitivity::Distribution;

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

fn input<'a>(p: &'a Pipeline, key: &str) -> &'a DeclaredInput {
    p.declared_inputs
        .iter()
        .find(|d| d.key == key)
        .unwrap_or_else(|| panic!("no input {key}"))
}

#[test]
fn the_shipped_files_declare_their_assumptions() {
    let p = quick(&[]).unwrap();
    let drag = input(&p, "bridge.aerodynamics.deck.drag");
    assert_eq!(drag.nominal, Some(1.3));
    assert_eq!(drag.status().unwrap().name(), "assumed");
    assert_eq!(
        drag.distribution(),
        Some(Distribution::Uniform {
            low: 0.8,
            high: 1.6
        })
    );
    assert!(!drag.swept);
    let r = row(drag);
    assert_eq!((r.range_low, r.range_high), (Some(0.8), Some(1.6)));
    assert_eq!(r.file, "inputs/bridge/wild_bridge.toml");
    // A factor's nominal is 1; the truck's mass is the paper's.
    assert_eq!(
        input(&p, "vehicle.aerodynamics.coefficients.roll:scale").nominal,
        Some(1.0)
    );
    let mass = input(&p, "vehicle.body.mass_kg");
    assert_eq!(
        (mass.nominal, mass.status().unwrap().name()),
        (Some(4480.0), "paper")
    );
    // The calibrated parameters, declared nowhere, are listed as such.
    let calibrated: Vec<&DeclaredInput> = p
        .declared_inputs
        .iter()
        .filter(|d| d.declared_in == "calibration")
        .collect();
    let shipped: toml::Value =
        toml::from_str(&std::fs::read_to_string("data/bridges/wild_bridge.toml").unwrap()).unwrap();
    let parameters = shipped["calibration"]["parameters"].as_array().unwrap();
    assert_eq!(calibrated.len(), parameters.len());
    assert_eq!(
        input(&p, "bridge.sections.deck.second_moment_z_m4").nominal,
        shipped["sections"]["deck"]["second_moment_z_m4"].as_float()
    );
    // Every declared range holds its nominal value.
    for d in &p.declared_inputs {
        if let (Some(dist), Some(x)) = (d.distribution(), d.nominal) {
            assert!(dist.contains(x), "{}", d.key);
        }
    }
}

#[test]
fn the_runs_embed_the_files_without_the_declarations_and_keep_their_ids() {
    let p = quick(&[]).unwrap();
    let run = plan(&p).unwrap().runs.remove(0);
    assert!(!run.config.bridge.text.contains("[uncertainty]"));
    assert!(!run.config.vehicle.text.contains("[uncertainty]"));
    assert!(!run.config.bridge.text.contains("[site_facts]"));
    // ... byte for byte the rest of the file: the text before the site's facts (with their
    // comment) and between them and the declarations.
    let full = &p.bridge.text;
    let facts = full.find("# What is known of the site").unwrap();
    let after_facts = facts + full[facts..].find("\n\n").unwrap() + 2;
    let cut = full.find("\n# What the assumed values stand on").unwrap();
    assert_eq!(
        run.config.bridge.text,
        format!("{}{}", &full[..facts], &full[after_facts..cut])
    );
    // The folder's copy keeps them (its pipeline.toml plans the same inputs).
    let (_, copy) = p
        .inputs
        .iter()
        .find(|(path, _)| path.starts_with("inputs/bridge/"))
        .unwrap();
    assert!(copy.contains("[uncertainty]"));
}

#[test]
fn a_pipeline_declaration_replaces_a_files_and_swept_keys_are_marked() {
    let p = quick(&[
        "uncertainty.inputs=[{ path = \"bridge.aerodynamics.deck.drag\", status = \"measured\", distribution = \"normal\", mean = 1.3, sd = 0.1, truncate = [1.0, 1.6], source = \"wind tunnel\" }, { path = \"wind.air_density_kgpm3\", status = \"assumed\", distribution = \"lognormal\", median = 1.225, log_sd = 0.05, source = \"ISA\" }]",
        "sweep.\"bridge.aerodynamics.deck.drag\"=[1.2, 1.4]",
        "sweep.\"vehicle.body.yaw_inertia_kgm2\"=[90000.0, 100000.0]",
    ])
    .unwrap();
    let drag: Vec<&DeclaredInput> = p
        .declared_inputs
        .iter()
        .filter(|d| d.key == "bridge.aerodynamics.deck.drag")
        .collect();
    assert_eq!(drag.len(), 1, "the file's declaration is replaced");
    let drag = drag[0];
    assert_eq!(
        (drag.declared_in.as_str(), drag.status().unwrap().name()),
        ("pipeline", "measured")
    );
    assert!(drag.swept);
    let r = row(drag);
    assert_eq!((r.range_low, r.range_high), (Some(1.0), Some(1.6)));
    assert_eq!(
        r.distribution.as_deref(),
        Some("normal(mean 1.3, sd 0.1) truncated to [1, 1.6]")
    );
    // A setting's nominal comes from the pipeline; an unbounded range is its central 95 %.
    let rho = input(&p, "wind.air_density_kgpm3");
    assert_eq!((rho.file.as_str(), rho.nominal), ("pipeline", Some(1.225)));
    let r = row(rho);
    let z = 1.959_963_984_540_054;
    assert!((r.range_low.unwrap() - 1.225 * (-z * 0.05f64).exp()).abs() < 1e-9);
    assert!((r.range_high.unwrap() - 1.225 * (z * 0.05f64).exp()).abs() < 1e-9);
    // A swept key declared nowhere has a row of its own.
    let yaw = input(&p, "vehicle.body.yaw_inertia_kgm2");
    assert_eq!(
        (yaw.declared_in.as_str(), yaw.nominal, yaw.swept),
        ("sweep", Some(100000.0), true)
    );
    assert!(yaw.declaration.is_none());
}

fn pipeline_error(declaration: &str) -> String {
    let arg = format!("uncertainty.inputs=[{declaration}]");
    match quick(&[&arg]) {
        Ok(_) => panic!("{declaration} was accepted"),
        Err(e) => wvbi::error_text(&e),
    }
}

#[test]
fn bad_pipeline_declarations_are_refused_naming_the_field_and_value() {
    for (declaration, expected) in [
        (
            "{ path = \"bridge.aerodynamics.deck.drag\", status = \"assumed\", low = 1.4, high = 1.6, source = \"x\" }",
            &[
                "uncertainty.inputs[0].low",
                "excludes the nominal value 1.3",
            ][..],
        ),
        (
            "{ path = \"bridge.aerodynamics.deck.drag\", status = \"assumed\", distribution = \"normal\", mean = 1.3, sd = -0.1, source = \"x\" }",
            &["uncertainty.inputs[0].mean", "-0.1"],
        ),
        (
            "{ path = \"bridge.aerodynamics.deck.nothing\", status = \"assumed\", low = 1.0, high = 2.0, source = \"x\" }",
            &["uncertainty.inputs[0].path", "names no number"],
        ),
        (
            "{ path = \"bridge.aerodynamics.deck.drag\", status = \"assumed\", distribution = \"normal\", mean = 1.3, sd = 0.1, low = 1.0, source = \"x\" }",
            &["uncertainty.inputs[0].low", "not a parameter of a normal"],
        ),
        (
            "{ path = \"bridge.aerodynamics.deck.drag\", status = \"assumed\", sd = 0.1, source = \"x\" }",
            &["uncertainty.inputs[0].sd", "without a `distribution`"],
        ),
        (
            "{ path = \"bridge.aerodynamics.deck.drag\", status = \"assumed\", distribution = \"lognormal\", median = 1.3, source = \"x\" }",
            &["needs `log_sd`"],
        ),
        (
            "{ path = \"bridge.aerodynamics.deck.drag\", status = \"guessed\", source = \"x\" }",
            &["uncertainty", "guessed"],
        ),
        (
            "{ path = \"simulation.nothing\", status = \"assumed\", source = \"x\" }",
            &["uncertainty.inputs[0].path", "names no setting"],
        ),
        (
            "{ path = \"vehicle.body.mass_kg\", status = \"assumed\", distribution = \"normal\", mean = 4480.0, sd = 100.0, truncate = [5000.0, 6000.0], source = \"x\" }",
            &["uncertainty.inputs[0].truncate"],
        ),
    ] {
        let e = pipeline_error(declaration);
        for part in expected {
            assert!(e.contains(part), "{declaration}: `{part}` not in: {e}");
        }
    }
}

/// A copy of the repository's pipelines and data in a temporary folder, with the bridge file's
/// `[uncertainty]` replaced by `declarations`.
fn with_bridge_declarations(declarations: &str) -> Result<Pipeline, PipelineError> {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["pipelines", "data/bridges", "data/vehicles"] {
        std::fs::create_dir_all(dir.path().join(sub)).unwrap();
    }
    let bridge = std::fs::read_to_string("data/bridges/wild_bridge.toml").unwrap();
    let cut = bridge.find("\n[uncertainty]\n").unwrap();
    let text = format!(
        "{}\n[uncertainty]\ninputs = [\n  {declarations},\n]\n",
        &bridge[..cut]
    );
    std::fs::write(dir.path().join("data/bridges/wild_bridge.toml"), text).unwrap();
    std::fs::copy(
        "data/bridges/wild_bridge_modes.csv",
        dir.path().join("data/bridges/wild_bridge_modes.csv"),
    )
    .unwrap();
    std::fs::copy(
        "data/vehicles/high_sided_truck.toml",
        dir.path().join("data/vehicles/high_sided_truck.toml"),
    )
    .unwrap();
    let pipeline = std::fs::read_to_string("pipelines/quick.toml").unwrap();
    Pipeline::from_text(
        "quick.toml",
        &pipeline,
        &dir.path().join("pipelines"),
        &sets(&ONE_POINT),
    )
}

#[test]
fn a_bad_file_declaration_is_located_in_the_file() {
    let e = with_bridge_declarations(
        "{ path = \"aerodynamics.deck.lift\", status = \"assumed\", low = 0.0, high = 0.2, source = \"x\" }",
    )
    .unwrap_err();
    let e = wvbi::error_text(&e);
    for part in [
        "wild_bridge.toml:",
        "uncertainty.inputs[0].low",
        "excludes the nominal value -0.05",
    ] {
        assert!(e.contains(part), "`{part}` not in: {e}");
    }
    let e = with_bridge_declarations(
        "{ path = \"aerodynamics.deck.drag\", status = \"assumed\", source = \"x\" }, { path = \"aerodynamics.deck.drag\", status = \"paper\", source = \"y\" }",
    )
    .unwrap_err();
    assert!(wvbi::error_text(&e).contains("declared twice"), "{e}");
    let e = with_bridge_declarations(
        "{ path = \"aerodynamics.deck.drag\", status = \"assumed\", source = \"x\", range = 2 }",
    )
    .unwrap_err();
    assert!(
        wvbi::error_text(&e).contains("unknown field `range`"),
        "{e}"
    );
    // A declaration with a status only is taken, without a range.
    let p = with_bridge_declarations(
        "{ path = \"aerodynamics.deck.drag\", status = \"assumed\", source = \"EN 1991-1-4\" }",
    )
    .unwrap();
    let drag = input(&p, "bridge.aerodynamics.deck.drag");
    assert!(drag.distribution().is_none());
    assert_eq!(row(drag).range_low, None);
}
