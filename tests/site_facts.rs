//! What is known of the site (`[site_facts]`, issue 25 part 5): the shipped Wild Bridge agrees
//! with every fact; a model that breaks one, and a calibration bound at which the model would,
//! are errors naming the file, the field and the value. Runs do not read the facts: the text a
//! run embeds leaves them out.

use wvbi::config::SourceFile;
use wvbi::model::Bridge;
use wvbi::model::calibrate::{self, CalibrationError, CalibrationParams};

fn shipped() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/bridges/wild_bridge.toml"
    ))
    .unwrap()
}

/// `text` with the approach piers at their assumed heights (the valley these tests compute by
/// hand), whatever heights and comment the shipped line has.
fn assumed_heights(text: &str) -> String {
    let at = text
        .find("\npier_heights_m = ")
        .expect("a pier_heights_m line")
        + 1;
    let end = at + text[at..].find('\n').unwrap();
    format!(
        "{}pier_heights_m = [7.0, 12.0, 16.0, 16.0, 12.0, 7.0]{}",
        &text[..at],
        &text[end..]
    )
}

fn read(text: &str) -> Result<Bridge, wvbi::config::ConfigError> {
    Bridge::from_source(&SourceFile::from_text("wild.toml", text))
}

#[test]
fn the_shipped_bridge_agrees_with_the_site() {
    read(&shipped()).unwrap();
}

#[test]
fn a_model_that_breaks_a_fact_is_an_error_naming_it() {
    let text = assumed_heights(&shipped());
    // The arch span: 60 m against the site's 70 +- 0.5 m.
    let e = read(&text.replace("arch_span_m = 70.0   ", "arch_span_m = 60.0   "))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("wild.toml") && e.contains("site_facts.arch_span_m") && e.contains("60 m"),
        "{e}"
    );
    // The deck and the slopes 10 m lower over the same valley floor (z = -15 m): the deck 30 m
    // above the floor, not 40 +- 5.
    let lower = text
        .replace("pier_height_m = 25.0 ", "pier_height_m = 15.0 ")
        .replace("[0.0, 23.0]", "[0.0, 13.0]")
        .replace("[157.0, 23.0]", "[157.0, 13.0]");
    let e = read(&lower).unwrap_err().to_string();
    assert!(
        e.contains("site_facts.deck_above_valley_floor_m") && e.contains("is 30 m"),
        "{e}"
    );
    // Over an explicit profile (no footings: the ground does not follow the piers), a pier 4 m
    // shorter than its slope allows: its base 4 m above the ground.
    let explicit = text
        .replace(
            "ground_profile = [[0.0, 23.0], [78.5, -15.0], [157.0, 23.0]]",
            "ground_profile = [\n  [0.0, 23.0], [14.5, 18.0], [29.0, 13.0], [43.5, 7.0], [78.5, -15.0],\n  [113.5, 7.0], [128.0, 13.0], [142.5, 18.0], [157.0, 23.0],\n]",
        )
        .replace("pier_footings_m = [0.0, 0.0, 2.0, 2.0, 0.0, 0.0]\n", "");
    assert_eq!(read(&explicit).unwrap().ground, read(&text).unwrap().ground);
    let e = read(&explicit.replace(
        "pier_heights_m = [7.0, 12.0, 16.0, 16.0, 12.0, 7.0]",
        "pier_heights_m = [7.0, 8.0, 16.0, 16.0, 12.0, 7.0]",
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("site_facts.pier_base_above_ground_m")
            && e.contains("x = 29 m")
            && e.contains("is 4 m"),
        "{e}"
    );
}

/// With `[site] pier_footings_m` the valley follows the pier heights: a shorter pier raises the
/// ground under it by as much, so every site fact still holds; a springing pier moved without
/// its arch leaves the arch springing off the ground, which the site rules out.
#[test]
fn the_valley_follows_the_pier_heights() {
    let text = assumed_heights(&shipped());
    let shorter = text.replace(
        "pier_heights_m = [7.0, 12.0, 16.0, 16.0, 12.0, 7.0]",
        "pier_heights_m = [7.0, 8.0, 16.0, 16.0, 12.0, 7.0]",
    );
    let (a, b) = (read(&text).unwrap(), read(&shorter).unwrap());
    assert_eq!(a.ground.z_at_m(29.0), 13.0);
    assert_eq!(b.ground.z_at_m(29.0), 17.0, "the ground under the 8 m pier");
    assert_eq!(b.ground.z_at_m(128.0), 13.0, "the other side unchanged");
    assert_eq!(
        b.ground.z_at_m(78.5),
        -15.0,
        "the valley floor is the site's"
    );
    let e = read(&text.replace(
        "pier_heights_m = [7.0, 12.0, 16.0, 16.0, 12.0, 7.0]",
        "pier_heights_m = [7.0, 12.0, 19.0, 16.0, 12.0, 7.0]",
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("site_facts.springing_above_ground_m")
            && e.contains("x = 43.5 m")
            && e.contains("is 3 m"),
        "{e}"
    );
    // A profile point at a pier, or footings without piers, are errors naming the field.
    let e = read(&text.replace("[78.5, -15.0]", "[29.0, 13.0], [78.5, -15.0]"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("site.ground_profile[1]") && e.contains("where pier 1 stands"),
        "{e}"
    );
    let e = read(&text.replace(
        "pier_footings_m = [0.0, 0.0, 2.0, 2.0, 0.0, 0.0]",
        "pier_footings_m = [0.0, 0.0, 2.0, 2.0, 0.0]",
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("site.pier_footings_m") && e.contains("has 5 values"),
        "{e}"
    );
    let e = read(&text.replace(
        "ground_profile = [[0.0, 23.0], [78.5, -15.0], [157.0, 23.0]]",
        "ground_z_m = -15.0",
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("site.pier_footings_m") && e.contains("expected a ground_profile"),
        "{e}"
    );
}

#[test]
fn a_calibration_bound_the_site_rules_out_is_an_error_naming_its_field_and_value() {
    // The springing piers' height as a parameter: at 0.8 x 16 m the ground under them (their
    // base less the 2 m block) is 3.2 m above the arch springing.
    let text = shipped().replace(
        "[calibration]\nparameters = [\n",
        "[calibration]\nparameters = [\n  { path = \"arch_bridge.pier_heights_m[2]\", nominal = 16.0, min_ratio = 0.8, max_ratio = 1.1, source = \"test\" },\n",
    );
    let source = SourceFile::from_text("wild.toml", &text);
    let targets = calibrate::parse_targets("t.csv", "frequency_hz,kind\n0.874,lateral\n").unwrap();
    let e = calibrate::calibrate(&source, &targets, CalibrationParams::default()).unwrap_err();
    let CalibrationError::SiteBound {
        field, value, fact, ..
    } = &e
    else {
        panic!("{e}");
    };
    assert_eq!(field, "calibration.parameters[0].min_ratio");
    assert!((value - 12.8).abs() < 1e-9, "{value}");
    assert!(fact.contains("springing_above_ground_m"), "{fact}");
    let shown = e.to_string();
    assert!(
        shown.contains("wild.toml") && shown.contains("value 12.8"),
        "{shown}"
    );
    // Bounds inside the facts: from 0.98 x 16 = 15.68 m (the springing 0.32 m below the ground,
    // within 0.5) to 1.02 x 16 = 16.32 m.
    let ok = shipped().replace(
        "[calibration]\nparameters = [\n",
        "[calibration]\nparameters = [\n  { path = \"arch_bridge.pier_heights_m[2]\", nominal = 16.0, min_ratio = 0.98, max_ratio = 1.02, source = \"test\" },\n",
    );
    let bridge = read(&ok).unwrap();
    let doc: toml_edit::DocumentMut = ok.parse().unwrap();
    let paths: Vec<_> = bridge
        .calibration
        .iter()
        .map(|p| wvbi::config::FieldPath::parse(&p.path).unwrap())
        .collect();
    calibrate::check_bounds_against_site(
        &SourceFile::from_text("wild.toml", &ok),
        &bridge,
        &doc,
        &paths,
    )
    .unwrap();
}

#[test]
fn runs_do_not_read_the_facts() {
    let text = shipped();
    let run = wvbi::pipeline::spec::file_values::run_text(&text);
    assert!(text.contains("[site_facts]") && !run.contains("[site_facts]"));
    // Without its facts the file is the same model.
    let (a, b) = (read(&text).unwrap(), read(&run).unwrap());
    assert_eq!(a.nodes.len(), b.nodes.len());
    assert_eq!(a.ground, b.ground);
}
