//! Any value of the bridge and vehicle files is a sweep axis (issue 26 part 1): the value reaches
//! the run's model (checked against a closed form: four times every mass halves every natural
//! frequency), it is a typed parameter column, the runs that sweep nothing keep their ids, and
//! each bad key or value is refused at planning naming the file, the field and the value.

use std::path::Path;

use wvbi::config::SourceFile;
use wvbi::model::{self, Bridge, ModalParams, ModeRequest};
use wvbi::pipeline::{Override, Pipeline, PipelineError, plan};
use wvbi::table::ParameterValue;
use wvbi::vehicle::Truck;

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

fn error_text(extra: &[&str]) -> String {
    match quick(extra).and_then(|p| plan(&p).map(drop)) {
        Ok(()) => panic!("{extra:?} was accepted"),
        Err(e) => wvbi::error_text(&e),
    }
}

fn frequencies_hz(bridge: &Bridge) -> Vec<f64> {
    let (_, modes, _) =
        model::analyse_modes(bridge, ModeRequest::Count(6), ModalParams::default()).unwrap();
    modes.frequencies_hz()
}

fn bridge_of(c: &wvbi::simulate::RunConfig) -> Bridge {
    Bridge::from_source(&SourceFile::from_text(
        &c.bridge.file,
        c.bridge.text.clone(),
    ))
    .unwrap()
}

/// Every mass of the Wild Bridge file (four densities, the deck's non-structural mass and
/// rotary inertia) scaled by 4 through `:scale` axes: K unchanged, M four times, so every
/// frequency of K phi = omega^2 M phi halves.
#[test]
fn four_times_every_mass_halves_every_frequency_of_the_run_bridge() {
    let keys = [
        "materials.arch.density_kgpm3",
        "materials.pier.density_kgpm3",
        "materials.deck.density_kgpm3",
        "materials.column.density_kgpm3",
        "sections.deck.nonstructural_mass_kgpm",
        "sections.deck.nonstructural_rotary_inertia_kgm2pm",
    ];
    let args: Vec<String> = keys
        .iter()
        .map(|k| format!("sweep.\"bridge.{k}:scale\"=[4.0]"))
        .collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let scaled = plan(&quick(&args).unwrap()).unwrap().runs.remove(0);
    let nominal = plan(&quick(&[]).unwrap()).unwrap().runs.remove(0);
    let f_nominal = frequencies_hz(&bridge_of(&nominal.config));
    let f_scaled = frequencies_hz(&bridge_of(&scaled.config));
    for (a, b) in f_nominal.iter().zip(&f_scaled) {
        assert!((b / a - 0.5).abs() < 1e-9, "{a} Hz became {b} Hz");
    }
    // The factor is a typed column; the run is another run.
    let t = scaled.typed_parameters();
    assert_eq!(
        t["bridge.materials.deck.density_kgpm3:scale"],
        ParameterValue::Float(4.0)
    );
    assert_ne!(scaled.run_id, nominal.run_id);
}

#[test]
fn a_vehicle_value_reaches_every_fleet_vehicle_and_its_column() {
    let p = quick(&[
        "sweep.vehicle=[\"../data/vehicles/high_sided_truck.toml\", \"../data/vehicles/box_van.toml\"]",
        "sweep.\"vehicle.geometry.half_track_m\"=[0.9, 1.2]",
    ])
    .unwrap();
    let runs = plan(&p).unwrap().runs;
    assert_eq!(runs.len(), 4);
    for r in &runs {
        let c = &r.config;
        let truck = Truck::from_source(&SourceFile::from_text(
            &c.vehicle.file,
            c.vehicle.text.clone(),
        ))
        .unwrap();
        let ParameterValue::Float(track) = r.typed_parameters()["vehicle.geometry.half_track_m"]
        else {
            panic!("not a float column")
        };
        assert_eq!(truck.geometry.half_track_m, track, "{}", c.vehicle.file);
    }
}

#[test]
fn an_array_element_and_a_whole_array_are_axes() {
    let p = quick(&[
        "sweep.\"bridge.arch_bridge.pier_heights_m[0]\"=[6.0, 8.0]",
        "sweep.\"bridge.damping.target_ratios\"=[[[0.01, 0.874], [0.01, 4.607]], [[0.02, 0.874], [0.02, 4.607]]]",
    ])
    .unwrap();
    let runs = plan(&p).unwrap().runs;
    assert_eq!(runs.len(), 4);
    let heights: Vec<String> = runs
        .iter()
        .map(|r| {
            (r.config.bridge.text.lines())
                .find(|l| l.starts_with("pier_heights_m"))
                .unwrap()
                .to_string()
        })
        .collect();
    // The first element swept, the others the shipped file's.
    let shipped = std::fs::read_to_string("data/bridges/wild_bridge.toml").unwrap();
    let line = (shipped.lines())
        .find(|l| l.starts_with("pier_heights_m = ["))
        .unwrap();
    let rest = &line[line.find(',').unwrap()..line.find(']').unwrap()];
    for (k, first) in [(0, "6.0"), (3, "8.0")] {
        let want = format!("pier_heights_m = [{first}{rest}]");
        assert!(heights[k].starts_with(&want), "{want}: {heights:?}");
    }
    assert!(
        runs[3]
            .config
            .bridge
            .text
            .contains("target_ratios = [[0.02, 0.874]")
    );
    // The comments of the file are kept, the swept line's too.
    let comment = &line[line.find('#').unwrap()..];
    assert!(heights[3].ends_with(comment), "{comment}: {heights:?}");
}

#[test]
fn a_pipeline_that_sweeps_no_file_value_embeds_the_files_unchanged() {
    let p = quick(&[]).unwrap();
    // The runs embed the files without the study's `[uncertainty]` declarations, byte for byte
    // the rest (so declaring an input moves no run id).
    for text in [&p.bridge.text, &p.vehicles[0].file.text] {
        assert!(text.contains("\n[uncertainty]\n"));
    }
    // The same values but the study's tables (`[uncertainty]`, `[site_facts]`), and the same
    // bytes otherwise: the embedded lines are the file's, in order (only lines left out, and
    // with the same values only the study's tables and comments), up to the declarations
    // (which the shipped files put last).
    let check = |embedded: &str, file: &str| {
        let mut whole: toml::Table = toml::from_str(file).unwrap();
        for t in wvbi::pipeline::spec::file_values::STUDY_TABLES {
            whole.remove(t);
        }
        assert_eq!(toml::from_str::<toml::Table>(embedded).unwrap(), whole);
        let declarations = file.find("\n[uncertainty]\n").unwrap();
        let mut lines = file[..declarations].lines();
        for line in embedded.trim_end().lines() {
            assert!(
                lines.any(|l| l == line),
                "`{line}` is not the file's next line"
            );
        }
    };
    for r in plan(&p).unwrap().runs {
        check(&r.config.bridge.text, &p.bridge.text);
        check(&r.config.vehicle.text, &p.vehicles[0].file.text);
    }
}

#[test]
fn bad_file_keys_and_values_are_refused_at_planning() {
    for (args, expected) in [
        (
            "sweep.\"bridge.sections.deck.area_m2\"=[1.0, -1.0]",
            &[
                "sweep.bridge.sections.deck.area_m2",
                "value -1.0",
                "wild_bridge.toml",
                "sections.deck.area_m2",
            ][..],
        ),
        (
            "sweep.\"vehicle.body.mas_kg\"=[1.0]",
            &["high_sided_truck.toml", "unknown field `mas_kg`", "mass_kg"],
        ),
        (
            "sweep.\"bridge.nothing.here\"=[1.0]",
            &["`nothing.here` names no field of the file"],
        ),
        (
            "sweep.\"bridge.arch_bridge.pier_heights_m[9]\"=[1.0]",
            &["index 9 is past the end of `arch_bridge.pier_heights_m`"],
        ),
        (
            "sweep.\"bridge.arch_bridge.arch_segments:scale\"=[2.0]",
            &["holds the integer 6"],
        ),
        (
            "sweep.\"vehicle.body.mass_kg:scale\"=[-1.0]",
            &["scale -1: expected a finite factor > 0"],
        ),
        (
            "sweep.\"bridge.sections.deck[0]\"=[1.0]",
            &["names no field"],
        ),
        ("sweep.\"bridge.sections..x\"=[1.0]", &["is not a key"]),
        ("sweep.\"bridge.sections.deck\"=[1.0]", &["is a table"]),
    ] {
        let e = error_text(&[args]);
        for part in expected {
            assert!(e.contains(part), "{args}: `{part}` not in: {e}");
        }
    }
    let e = error_text(&[
        "sweep.\"vehicle.body.mass_kg\"=[4000.0]",
        "sweep.\"vehicle.body.mass_kg:scale\"=[1.1]",
    ]);
    assert!(e.contains("already sweeps this field"), "{e}");
}

/// A settings key takes array elements and `:scale` too (issue 26 part 1: the coherence decay
/// constants are an array): `wind.coherence.u[0]` sets one, `wind.coherence.u:scale` multiplies
/// all three; a declaration of a factor has the nominal 1; a path that names no setting or a
/// factor of a text is refused at planning.
#[test]
fn settings_take_array_elements_and_factors() {
    let p = quick(&[
        "sweep.\"wind.coherence.u:scale\"=[0.5, 1.0]",
        "sweep.\"wind.coherence.w[2]\"=[4.5]",
    ])
    .unwrap();
    let runs = plan(&p).unwrap().runs;
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0].config.wind.coherence.u, [1.5, 5.0, 5.0]);
    assert_eq!(runs[1].config.wind.coherence.u, [3.0, 10.0, 10.0]);
    for r in &runs {
        assert_eq!(r.config.wind.coherence.w, [3.0, 6.5, 4.5]);
        assert_eq!(r.config.wind.coherence.v, [6.0, 6.5, 6.5]);
    }
    assert_eq!(
        runs[0].typed_parameters()["wind.coherence.u:scale"],
        ParameterValue::Float(0.5)
    );
    // Declared as a factor (nominal 1) and sampled by a design.
    let p = quick(&[
        "uncertainty.inputs=[{ path = \"wind.coherence.u:scale\", status = \"assumed\", low = 0.5, high = 1.5, source = \"test\" }]",
        "design.method=\"latin_hypercube\"",
        "design.samples=3",
        "design.inputs=[\"wind.coherence.u:scale\"]",
    ])
    .unwrap();
    let d = p
        .declared_inputs
        .iter()
        .find(|d| d.key == "wind.coherence.u:scale")
        .unwrap();
    assert_eq!(d.nominal, Some(1.0));
    for r in plan(&p).unwrap().runs {
        let f = match r.typed_parameters()["wind.coherence.u:scale"] {
            ParameterValue::Float(f) => f,
            ref other => panic!("{other:?}"),
        };
        assert!((r.config.wind.coherence.u[1] - 10.0 * f).abs() < 1e-9);
    }
    for (set, says) in [
        ("sweep.\"wind.coherence.q:scale\"=[0.5]", "coherence.q"),
        (
            "sweep.\"wind.terrain:scale\"=[0.5]",
            "a scale applies to numbers",
        ),
        ("sweep.\"wind.coherence.u[3]\"=[1.0]", "u[3]"),
    ] {
        let e = error_text(&[set]);
        assert!(e.contains(says), "{set}: {e}");
    }
}
