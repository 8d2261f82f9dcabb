//! Acceptance: the Wild Bridge file as shipped gives the first six modes in the order and kind of
//! the paper's Table 2, each within 5 % of its frequency.

use wvbi::config::SourceFile;
use wvbi::model::calibrate::parse_targets;
use wvbi::model::{self, Bridge, ModalParams, ModeRequest};

fn data(path: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/data/bridges/{path}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

#[test]
fn first_six_modes_match_paper_table_2() {
    let targets = parse_targets("wild_bridge_modes.csv", &data("wild_bridge_modes.csv")).unwrap();
    assert_eq!(targets.len(), 6);
    let bridge = Bridge::from_source(
        &SourceFile::read(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/bridges/wild_bridge.toml"
        ))
        .unwrap(),
    )
    .unwrap();
    let (_, _, modes) =
        model::analyse_modes(&bridge, ModeRequest::Count(6), ModalParams::default()).unwrap();
    for (computed, target) in modes.iter().zip(&targets) {
        let error = (computed.frequency_hz - target.frequency_hz) / target.frequency_hz;
        assert_eq!(
            computed.kind, target.kind,
            "mode {}: {computed:?} vs {target:?}",
            computed.index
        );
        assert!(
            error.abs() < 0.05,
            "mode {}: {} Hz vs {} Hz",
            computed.index,
            computed.frequency_hz,
            target.frequency_hz
        );
    }
}

/// The deck path, control point C1 and the lanes are there for the later stages.
#[test]
fn deck_description_is_complete() {
    let bridge = Bridge::from_source(&SourceFile::from_text(
        "wild_bridge.toml",
        data("wild_bridge.toml"),
    ))
    .unwrap();
    let deck = bridge.deck.as_ref().unwrap();
    let x: Vec<f64> = deck.path.iter().map(|n| bridge.nodes[*n].x_m).collect();
    assert_eq!(x.first().copied(), Some(0.0));
    assert_eq!(x.last().copied(), Some(157.0));
    assert!(
        x.windows(2).all(|w| w[1] - w[0] <= 2.5 + 1e-9),
        "deck elements at most 2.5 m"
    );
    assert!(deck.control_points.iter().any(|c| c.name == "C1"));
    assert_eq!(deck.lanes.len(), 2);
}
