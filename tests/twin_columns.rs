//! Twin-column piers of `[arch_bridge]` (`pier_column_spacing_m`): the generated geometry, and a
//! pier's two columns with the deck node as a portal frame against the hand formulas (sway of
//! two fixed-base columns whose tops turn together, torsion from their axial stiffness). And a
//! pier on a foundation spring (`pier_foundation`): a cantilever on a rocking, swaying base.

use wvbi::config::SourceFile;
use wvbi::model::bridge::MemberGroup;
use wvbi::model::{self, Bridge, modal};

const E_PIER: f64 = 30e9;
const A_PIER: f64 = 0.8;
/// Longitudinal (about local y) and lateral (about local z) second moments of a column, m4.
const I_LONG: f64 = 0.05;
const I_LAT: f64 = 0.02;
const PIER_HEIGHT: f64 = 8.0;
const SPACING: f64 = 6.0;
const PIER_X: f64 = 10.0;
const DECK_Z: f64 = 10.0;

/// A small arch bridge with one pier at x = 10 m, 8 m tall, as twin columns `spacing` apart
/// (single stem when `None`). Everything but the pier is made of a material 3e12 times softer,
/// and the abutments carry the deck on 1 N/m springs, so the deck node at the pier feels the
/// pier alone (to about 1e-8).
fn small_bridge(spacing: Option<f64>, pier_positions: &str) -> String {
    let twin = spacing.map_or(String::new(), |s| format!("pier_column_spacing_m = {s}\n"));
    format!(
        r#"
[materials.stiff]
elastic_modulus_pa = {E_PIER:e}
poisson_ratio = 0.2
density_kgpm3 = 2500.0

[materials.soft]
elastic_modulus_pa = 0.01
poisson_ratio = 0.2
density_kgpm3 = 2500.0

[sections.deck]
area_m2 = 5.0
second_moment_y_m4 = 0.2
second_moment_z_m4 = 50.0
torsion_constant_m4 = 0.5

[sections.rib]
area_m2 = 0.3
second_moment_y_m4 = 0.03
second_moment_z_m4 = 0.09
torsion_constant_m4 = 0.07

[sections.pier]
area_m2 = {A_PIER}
second_moment_y_m4 = {I_LONG}
second_moment_z_m4 = {I_LAT}
torsion_constant_m4 = 0.04

[arch_bridge]
deck_length_m = 60.0
arch_span_m = 20.0
arch_rise_m = 5.0
arch_segments = 2
rib_spacing_m = 4.0
deck_height_above_springing_m = 6.0
pier_height_m = {DECK_Z}
pier_heights_m = [{PIER_HEIGHT}]
pier_positions_m = {pier_positions}
{twin}deck_element_length_m = 2.5
deck_section = "deck"
deck_material = "soft"
arch_section = "rib"
arch_material = "soft"
column_section = "rib"
column_material = "soft"
pier_section = "pier"
pier_material = "stiff"
abutment_torsion_fixed = false

[arch_bridge.abutment_bearing]
translational_npm = [1.0, 1.0, 1.0]
"#
    )
}

fn bridge(text: &str) -> Result<Bridge, String> {
    Bridge::from_source(&SourceFile::from_text("twin.toml", text.to_string()))
        .map_err(|e| e.to_string())
}

/// The deck node's displacements [ux, uy, uz, rx, ry, rz] under a unit load on its DOF `dof`.
fn deck_response(b: &Bridge, dof: usize) -> [f64; 6] {
    let deck = b
        .nodes
        .iter()
        .position(|n| n.id.starts_with("deck_") && (n.x_m - PIER_X).abs() < 1e-9)
        .unwrap();
    let m = model::assemble(b);
    let mut load = vec![0.0; m.dof_count()];
    for (r, c) in &m.dof_map[6 * deck + dof] {
        load[*r] += c;
    }
    let u = m.expand(&modal::static_solve(&m, &load).unwrap());
    std::array::from_fn(|k| u[6 * deck + k])
}

fn assert_close(what: &str, got: f64, expected: f64) {
    assert!(
        (got - expected).abs() < 1e-6 * expected.abs(),
        "{what}: {got:e} vs hand {expected:e}"
    );
}

/// Two columns at y = -/+ s/2, vertical, from the base to the deck level, each fixed at its base
/// and its top a slave of the deck node (not the deck node itself); without the option, one stem
/// shares its top with the deck as before.
#[test]
fn twin_columns_stand_under_the_deck_at_the_stated_spacing() {
    let b = bridge(&small_bridge(Some(SPACING), "[10.0]")).unwrap();
    let piers: Vec<_> = b
        .members
        .iter()
        .filter(|m| m.group == MemberGroup::Pier)
        .collect();
    assert_eq!(piers.len(), 2 * 4, "two columns of pier_elements = 4");
    let total: f64 = piers.iter().map(|m| m.axes.length_m).sum();
    assert!((total - 2.0 * PIER_HEIGHT).abs() < 1e-9, "{total}");
    for m in &piers {
        let [a, c] = m.nodes.map(|n| &b.nodes[n]);
        assert!(a.x_m == PIER_X && c.x_m == PIER_X && a.y_m == c.y_m && c.z_m > a.z_m);
        assert!((a.y_m.abs() - SPACING / 2.0).abs() < 1e-12, "{}", m.id);
    }
    let deck = b
        .nodes
        .iter()
        .position(|n| n.id.starts_with("deck_") && n.x_m == PIER_X)
        .unwrap();
    let link = b.rigid_links.iter().find(|l| l.master == deck).unwrap();
    let tops: Vec<&str> = link
        .slaves
        .iter()
        .map(|s| b.nodes[*s].id.as_str())
        .collect();
    assert_eq!(tops, ["pier0s1_4", "pier0s2_4"]);
    for s in &link.slaves {
        assert_eq!(b.nodes[*s].z_m, DECK_Z);
    }

    let single = bridge(&small_bridge(None, "[10.0]")).unwrap();
    let stems: Vec<_> = single
        .members
        .iter()
        .filter(|m| m.group == MemberGroup::Pier)
        .collect();
    assert_eq!(stems.len(), 4);
    assert!(stems.iter().all(|m| m.id.starts_with("pier0_")));
    assert_eq!(single.nodes[stems[3].nodes[1]].id, single.nodes[deck].id);
}

/// The portal's stiffness at the deck node, by hand (Euler-Bernoulli columns, nodally exact).
/// Per fixed-base column, in (u_y, r_x) at its top: EI/h^3 [[12, 6h], [6h, 4h^2]] (I lateral);
/// the rigid link turns both tops with the deck and lifts them by -/+ r_x s/2, adding
/// 2 EA/h (s/2)^2 to the torsional term. Lateral flexibility K_rr / det, torsional K_uu / det.
/// Longitudinally the two tops share r_y with the deck node, which nothing else restrains: the
/// pair sways like two cantilevers, 2 * 3 EI/h^3 (I longitudinal). Vertically 2 EA/h.
#[test]
fn twin_column_portal_matches_the_hand_stiffness() {
    let b = bridge(&small_bridge(Some(SPACING), "[10.0]")).unwrap();
    let h = PIER_HEIGHT;
    let ei = E_PIER * I_LAT;
    let k_uu = 2.0 * 12.0 * ei / h.powi(3);
    let k_ur = 2.0 * 6.0 * ei / h.powi(2);
    let k_axial = E_PIER * A_PIER / h;
    let k_rr = 2.0 * 4.0 * ei / h + 2.0 * k_axial * (SPACING / 2.0).powi(2);
    let det = k_uu * k_rr - k_ur * k_ur;

    let lateral = deck_response(&b, 1);
    assert_close("u_y / F_y", lateral[1], k_rr / det);
    assert_close("|r_x / F_y|", lateral[3].abs(), k_ur / det);
    let torsion = deck_response(&b, 3);
    assert_close("r_x / M_x", torsion[3], k_uu / det);
    assert_close("|u_y / M_x|", torsion[1].abs(), k_ur / det);
    // The axial term dominates: the torsional restraint is nearly k_axial s^2 / 2.
    assert!(2.0 * k_axial * (SPACING / 2.0).powi(2) > 10.0 * 8.0 * ei / h);

    let longitudinal = deck_response(&b, 0);
    assert_close(
        "u_x / F_x",
        longitudinal[0],
        h.powi(3) / (2.0 * 3.0 * E_PIER * I_LONG),
    );
    let vertical = deck_response(&b, 2);
    assert_close("u_z / F_z", vertical[2], 1.0 / (2.0 * k_axial));
}

/// A single stem on `[arch_bridge.pier_foundation]` (sway K_y, heave K_z, rocking K_rx about the
/// bridge axis; the other DOFs nearly rigid) instead of a fixed base: the top's flexibility is
/// the cantilever's plus the base's, by hand: u_y / F_y = h^3 / (3 EI) + h^2 / K_rx + 1 / K_y,
/// u_z / F_z = h / (EA) + 1 / K_z; the base node carries the spring and no fixed support.
#[test]
fn a_pier_on_a_foundation_spring_sways_and_rocks_on_it() {
    let (k_y, k_z, k_rx, rigid) = (1e7, 4e8, 5e8, 1e16);
    let text = format!(
        "{}\n[arch_bridge.pier_foundation]\ntranslational_npm = [{rigid:e}, {k_y:e}, {k_z:e}]\nrotational_nmprad = [{k_rx:e}, {rigid:e}, {rigid:e}]\n",
        small_bridge(None, "[10.0]")
    );
    let (b, fixed) = (
        bridge(&text).unwrap(),
        bridge(&small_bridge(None, "[10.0]")).unwrap(),
    );
    let base = b.nodes.iter().position(|n| n.id == "pier0_0").unwrap();
    assert!(b.fixed[base].iter().all(|f| !f), "the base is not fixed");
    let spring = b.springs.iter().find(|s| s.node == base).unwrap();
    assert_eq!(spring.to_node, None);
    assert_eq!(b.springs.len(), fixed.springs.len() + 1);
    let h = PIER_HEIGHT;
    let lateral = deck_response(&b, 1);
    assert_close(
        "u_y / F_y",
        lateral[1],
        h.powi(3) / (3.0 * E_PIER * I_LAT) + h * h / k_rx + 1.0 / k_y,
    );
    let vertical = deck_response(&b, 2);
    assert_close("u_z / F_z", vertical[2], h / (E_PIER * A_PIER) + 1.0 / k_z);
}

/// The single stem under the same load: a cantilever whose top turns with the deck (the deck's
/// torsion and the column's bending share r_x), so F_y alone gives h^3 / (3 EI), M_x alone
/// h / (EI) with the coupling: the single stem's torsional restraint is bending, not axial.
#[test]
fn single_stem_restrains_torsion_by_bending_only() {
    let b = bridge(&small_bridge(None, "[10.0]")).unwrap();
    let h = PIER_HEIGHT;
    let ei = E_PIER * I_LAT;
    let lateral = deck_response(&b, 1);
    assert_close("u_y / F_y", lateral[1], h.powi(3) / (3.0 * ei));
    let torsion = deck_response(&b, 3);
    assert_close("r_x / M_x", torsion[3], h / ei);
}

/// The loader's model checks still apply to generated columns: two piers at one x overlap, and
/// the error names the members; a spacing that is not positive names the field.
#[test]
fn twin_column_errors_name_the_members_and_the_field() {
    let two = small_bridge(Some(SPACING), "[10.0, 10.0]").replace(
        &format!("pier_heights_m = [{PIER_HEIGHT}]"),
        &format!("pier_heights_m = [{PIER_HEIGHT}, {PIER_HEIGHT}]"),
    );
    let e = bridge(&two).unwrap_err();
    assert!(
        e.contains("overlap") && e.contains("pier0s1_") && e.contains("pier1s1_"),
        "{e}"
    );
    for bad in ["0.0", "-2.0"] {
        let text = small_bridge(Some(SPACING), "[10.0]").replace(
            &format!("pier_column_spacing_m = {SPACING}"),
            &format!("pier_column_spacing_m = {bad}"),
        );
        let e = bridge(&text).unwrap_err();
        assert!(
            e.contains("twin.toml")
                && e.contains("arch_bridge.pier_column_spacing_m")
                && e.contains(&format!("value {}", bad.parse::<f64>().unwrap())),
            "{e}"
        );
    }
}
