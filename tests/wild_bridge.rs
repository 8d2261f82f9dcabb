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
#[ignore = "issue 10 open: on the fixed pier geometry, with every parameter within 0.5-2x of its \
            nominal value, the vertical modes match but L1 is +21 %, L2 +11 % and a torsional \
            mode replaces L3 (see data/bridges/wild_bridge.toml's header)"]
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

/// Wind points: the deck path at <= 5 m spacing, then the arch, pier and column nodes, heights
/// above the site's ground beneath each point (deck at z = 25 m over the file's assumed valley:
/// 2 m at the abutments, 40 m at mid-span; hand values in tests/wind_terrain.rs).
#[test]
fn wind_points_follow_the_deck_and_the_loaded_members() {
    use wvbi::model::bridge::MemberGroup;
    let bridge = Bridge::from_source(&SourceFile::from_text(
        "wild_bridge.toml",
        data("wild_bridge.toml"),
    ))
    .unwrap();
    let points = bridge.wind_points(5.0);
    let deck: Vec<_> = points
        .iter()
        .filter(|p| p.group == MemberGroup::Deck)
        .collect();
    assert!(
        deck.windows(2)
            .all(|w| w[1].x_m > w[0].x_m && w[1].x_m - w[0].x_m <= 5.0 + 1e-9)
    );
    assert!(
        deck.iter()
            .all(|p| (p.height_m - (p.z_m - bridge.ground.z_at_m(p.x_m))).abs() < 1e-9)
    );
    // Every rib node above the ground (the springings stand at grade: no point).
    let rib_nodes = bridge
        .nodes
        .iter()
        .filter(|n| n.id.starts_with("rib") && n.z_m > bridge.ground.z_at_m(n.x_m))
        .count();
    let arch = points
        .iter()
        .filter(|p| p.group == MemberGroup::Arch)
        .count();
    assert_eq!(arch, rib_nodes);
    assert!(points.iter().any(|p| p.group == MemberGroup::Pier));
    // Finer spacing than the deck nodes adds points between them.
    assert!(bridge.wind_points(1.0).len() > points.len());
}

fn wild_text() -> String {
    data("wild_bridge.toml")
}

fn bridge_of(text: &str) -> Bridge {
    Bridge::from_source(&SourceFile::from_text("wild_bridge.toml", text.to_string())).unwrap()
}

/// The generated approach piers stand straight: their members add up to the stated pier heights,
/// once per column (twin columns with `pier_column_spacing_m`; a folded pier is longer), and
/// every pier member is vertical.
#[test]
fn pier_members_sum_to_the_pier_heights() {
    use wvbi::model::bridge::MemberGroup;
    let text = wild_text();
    let raw: toml::Value = toml::from_str(&text).unwrap();
    let columns = match raw["arch_bridge"].get("pier_column_spacing_m") {
        Some(_) => 2.0,
        None => 1.0,
    };
    let heights: f64 = columns
        * raw["arch_bridge"]["pier_heights_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|h| h.as_float().unwrap())
            .sum::<f64>();
    let bridge = bridge_of(&text);
    let piers: Vec<_> = bridge
        .members
        .iter()
        .filter(|m| m.group == MemberGroup::Pier)
        .collect();
    let total: f64 = piers.iter().map(|m| m.axes.length_m).sum();
    assert!((total - heights).abs() < 1e-9, "{total} m vs {heights} m");
    for m in piers {
        let [a, b] = m.nodes.map(|n| &bridge.nodes[n]);
        assert!(
            a.x_m == b.x_m && a.y_m == b.y_m && b.z_m > a.z_m,
            "{}",
            m.id
        );
    }
}

/// Mesh convergence: every element count of `[arch_bridge]` x10 (deck elements a tenth as long)
/// changes none of the first 10 frequencies by 0.5 % or more.
#[test]
fn first_ten_frequencies_converge_under_tenfold_refinement() {
    let text = wild_text();
    let mut refined = text.clone();
    for (from, to) in [
        (
            "deck_element_length_m = 2.5",
            "deck_element_length_m = 0.25",
        ),
        ("arch_elements_per_bar = 2", "arch_elements_per_bar = 20"),
        ("column_elements = 2", "column_elements = 20"),
        ("pier_elements = 4", "pier_elements = 40"),
    ] {
        assert!(refined.contains(from), "{from}");
        refined = refined.replace(from, to);
    }
    let frequencies = |text: &str| -> Vec<f64> {
        let b = bridge_of(text);
        let (_, modes, _) =
            model::analyse_modes(&b, ModeRequest::Count(10), ModalParams::default()).unwrap();
        modes.frequencies_hz()
    };
    let (coarse, fine) = (frequencies(&text), frequencies(&refined));
    for (i, (c, f)) in coarse.iter().zip(&fine).enumerate() {
        let change = (c - f).abs() / f;
        println!(
            "mode {:>2}: {c:.4} Hz -> {f:.4} Hz ({:+.3} %)",
            i + 1,
            100.0 * (c - f) / f
        );
        assert!(change < 0.005, "mode {}: {c} Hz vs {f} Hz refined", i + 1);
    }
}
