//! The closed loop of issue 27: perturb one bridge parameter by 20 %, simulate the monitoring
//! campaign (`pipelines/monitoring.toml`) on the perturbed bridge, identify its modes against
//! the unperturbed file (`wvbi identify --bridge`), calibrate the unperturbed file against them
//! (`wvbi calibrate --identified`): the parameter comes back within 5 % of its perturbed value.
//!
//! The parameter: the deck's lateral second moment (`sections.deck.second_moment_z_m4`, which
//! moves the lateral modes 1 and 3 by 2.7 and 5.5 %), the only one the copy of the bridge file
//! declares in `[calibration]` (the shipped file declares nine, more than the five or six
//! identified modes can separate: `wvbi calibrate --identifiability`). The truth is the
//! simulated bridge's value; nothing of the identification or the calibration is an input.

mod monitoring_campaign;
use monitoring_campaign::wvbi;

const PARAMETER: &str = "sections.deck.second_moment_z_m4";
const FACTOR: f64 = 1.2;

/// The shipped bridge file with `[calibration]` declaring only `PARAMETER`.
fn one_parameter_bridge() -> String {
    let text = std::fs::read_to_string("data/bridges/wild_bridge.toml").unwrap();
    let start = text.find("[calibration]\nparameters = [").unwrap();
    let end = start + text[start..].find("\n]\n").unwrap() + 3;
    let line = (text[start..end].lines())
        .find(|l| l.contains(&format!("path = \"{PARAMETER}\"")))
        .unwrap();
    format!(
        "{}[calibration]\nparameters = [\n{line}\n]\n{}",
        &text[..start],
        &text[end..]
    )
}

#[test]
fn a_perturbed_deck_stiffness_comes_back_from_the_monitoring_campaign() {
    let dir = tempfile::tempdir().unwrap();
    let bridge = dir.path().join("bridge.toml");
    std::fs::write(&bridge, one_parameter_bridge()).unwrap();
    let run = dir.path().join("run");
    let axis = format!("sweep.\"bridge.{PARAMETER}:scale\"=[{FACTOR:.1}]");
    let log = monitoring_campaign::simulate(&run, &[&axis]);
    let id = dir.path().join("identify");
    monitoring_campaign::identify(&log, &id, &bridge);
    let table = id.join("tables").join("identified_modes.parquet");
    comes_back(&bridge, &table, "all six identified");
    // A record that misses a mode: the second lateral one (model mode 3, which the parameter
    // moves by 5.5 %) taken out of the table. Its absence is no evidence against the model's
    // mode, so the calibration must not push that mode out of the band to hide it (before
    // 2026-12-25 it did: an unpaired model mode below the highest target was penalised as
    // spurious, and the deck's lateral I came back at +114 % on the corrected bridge's campaign,
    // which missed its L2).
    let rows: Vec<wvbi::table::IdentifiedModeRow> = wvbi::table::read_rows(&table).unwrap();
    let missed = (rows.iter().find(|r| r.model_mode == Some(3)))
        .expect("the campaign identifies model mode 3")
        .mode;
    let kept: Vec<_> = rows.into_iter().filter(|r| r.mode != missed).collect();
    let fewer = dir.path().join("identified_without_mode_3.parquet");
    wvbi::table::write_table_to(&fewer, &kept).unwrap();
    comes_back(&bridge, &fewer, "model mode 3 not identified");
}

/// `wvbi calibrate --identified TABLE` on `bridge` brings `PARAMETER` back within 5 % of the
/// simulated bridge's value, inside its bounds.
fn comes_back(bridge: &std::path::Path, table: &std::path::Path, label: &str) {
    let json = wvbi(&[
        "calibrate",
        bridge.to_str().unwrap(),
        "--identified",
        table.to_str().unwrap(),
        "--json",
    ]);
    let result: serde_json::Value = serde_json::from_str(&json).unwrap();
    let p = &result["parameters"][0];
    assert_eq!(p["path"], PARAMETER);
    let start = p["start"].as_f64().unwrap();
    let calibrated = p["calibrated"].as_f64().unwrap();
    let truth = FACTOR * start;
    let error = calibrated / truth - 1.0;
    eprintln!(
        "{label}: {PARAMETER}: file {start}, simulated {truth}, calibrated {calibrated} ({:+.2} %)",
        100.0 * error
    );
    assert!(error.abs() < 0.05, "{label}");
    assert!(p["at_bound"].is_null(), "{label}");
}
