//! Expansion of the parametric arch bridge (`[arch_bridge]`) into explicit nodes and members.
//!
//! Geometry (x along the deck from the west abutment, y across, z up; z = 0 is the datum
//! `pier_height_m` below the deck axis): a deck spine at z = `pier_height_m` from x = 0 to
//! `deck_length_m`; approach piers (one straight stem each from its base at z = `pier_height_m` -
//! its own height up to the deck, its nodes evenly spaced on that axis, fixed at the base (or on
//! `pier_foundation`'s spring to the ground: a footing's sway, heave and rocking), sharing
//! its top node with the deck: the deck is fixed to the piers; or, with `pier_column_spacing_m`,
//! two such columns at y = -/+ spacing / 2 whose tops are tied to the deck node by a rigid link); two arch ribs at y = -/+ `rib_spacing_m / 2`, each a polygon of `arch_segments` straight
//! bars whose vertices lie on a parabola of the given span and rise, centred on the deck, fixed at
//! the springings; a column on every knee node (interior vertex) up to deck level, its top tied to
//! the deck spine node at the same x by a rigid link (the deck slab is rigid across its width);
//! knee nodes closer than 0.2 m below the deck axis are linked directly. The abutments carry the
//! deck on bearing springs.

use super::input::{
    RawArchBridge, RawBridge, RawMember, RawNode, RawRigidLink, RawSpring, RawSupport,
};

/// Columns shorter than this are replaced by a direct rigid link, m.
const MIN_COLUMN_HEIGHT_M: f64 = 0.2;

/// Why the parametric description cannot be expanded: (field, message).
pub type ExpandError = (String, String);

/// Appends the expanded arch bridge to `raw` (nodes, members, supports, springs, rigid links).
pub fn expand(raw: &mut RawBridge) -> Result<(), ExpandError> {
    let Some(arch) = raw.arch_bridge.clone() else {
        return Ok(());
    };
    check(&arch)?;
    let deck_z = arch.pier_height_m;
    let springing_z = deck_z - arch.deck_height_above_springing_m;
    let x_centre = arch.deck_length_m / 2.0;
    let x_springing = x_centre - arch.arch_span_m / 2.0;
    let segments = arch.arch_segments as usize;
    let vertex_x: Vec<f64> = (0..=segments)
        .map(|i| x_springing + arch.arch_span_m * i as f64 / segments as f64)
        .collect();
    let arch_z = |x: f64| {
        let s = 2.0 * (x - x_centre) / arch.arch_span_m;
        springing_z + arch.arch_rise_m * (1.0 - s * s)
    };

    // Deck stations: ends, piers, knees, subdivided to the element length.
    let mut stations = vec![0.0, arch.deck_length_m];
    stations.extend(arch.pier_positions_m.iter().copied());
    stations.extend(vertex_x[1..segments].iter().copied());
    stations.sort_by(f64::total_cmp);
    stations.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    let mut deck_x = vec![stations[0]];
    for pair in stations.windows(2) {
        let n = ((pair[1] - pair[0]) / arch.deck_element_length_m)
            .ceil()
            .max(1.0) as usize;
        for k in 1..=n {
            deck_x.push(pair[0] + (pair[1] - pair[0]) * k as f64 / n as f64);
        }
    }
    let deck_node = |x: f64| -> String {
        let i = deck_x
            .iter()
            .position(|d| (d - x).abs() < 1e-6)
            .expect("every station is a deck node by construction");
        format!("deck_{i}")
    };

    let mut nodes = Vec::new();
    let mut members = Vec::new();
    let mut supports = Vec::new();
    let mut springs = Vec::new();
    let mut links = Vec::new();
    let node = |nodes: &mut Vec<RawNode>, id: String, x: f64, y: f64, z: f64| {
        nodes.push(RawNode {
            id,
            x_m: x,
            y_m: y,
            z_m: z,
        });
    };
    let member =
        |id: String, a: String, b: String, section: &str, material: &str, group: &str| RawMember {
            id,
            nodes: [a, b],
            section: section.to_string(),
            material: material.to_string(),
            group: group.to_string(),
            reference_vector: None,
            roll_deg: 0.0,
        };

    for (i, x) in deck_x.iter().enumerate() {
        node(&mut nodes, format!("deck_{i}"), *x, 0.0, deck_z);
        if i > 0 {
            members.push(member(
                format!("deck_{}", i - 1),
                format!("deck_{}", i - 1),
                format!("deck_{i}"),
                &arch.deck_section,
                &arch.deck_material,
                "deck",
            ));
        }
    }
    // Abutments: bearings to ground, optionally torsion fixed.
    for end in [0, deck_x.len() - 1] {
        let spec = &arch.abutment_bearing;
        springs.push(RawSpring {
            node: format!("deck_{end}"),
            to_node: None,
            translational_npm: spec.translational_npm,
            rotational_nmprad: spec.rotational_nmprad,
            bearing: spec.bearing.clone(),
            count: spec.count,
        });
        if arch.abutment_torsion_fixed {
            supports.push(RawSupport {
                node: format!("deck_{end}"),
                fixed: vec!["rx".to_string()],
            });
        }
    }
    // Piers: fixed base (or a foundation spring); one stem sharing its top node with the deck, or twin columns at
    // y = -/+ spacing / 2 whose tops are tied to the deck node by a rigid link.
    let pier_elements = arch.pier_elements.max(1) as usize;
    for (p, x) in arch.pier_positions_m.iter().enumerate() {
        let deck = deck_node(*x);
        let height = arch
            .pier_heights_m
            .as_ref()
            .map_or(arch.pier_height_m, |h| h[p]);
        let base_z = deck_z - height;
        let stems = match arch.pier_column_spacing_m {
            None => vec![(format!("pier{p}"), 0.0)],
            Some(s) => vec![
                (format!("pier{p}s1"), -s / 2.0),
                (format!("pier{p}s2"), s / 2.0),
            ],
        };
        let twin = stems.len() == 2;
        for (stem, y) in stems {
            let mut previous = format!("{stem}_0");
            node(&mut nodes, previous.clone(), *x, y, base_z);
            match &arch.pier_foundation {
                None => supports.push(RawSupport {
                    node: previous.clone(),
                    fixed: vec!["all".to_string()],
                }),
                Some(spec) => springs.push(RawSpring {
                    node: previous.clone(),
                    to_node: None,
                    translational_npm: spec.translational_npm,
                    rotational_nmprad: spec.rotational_nmprad,
                    bearing: spec.bearing.clone(),
                    count: spec.count,
                }),
            }
            for j in 1..=pier_elements {
                let id = if j == pier_elements && !twin {
                    deck.clone()
                } else {
                    let id = format!("{stem}_{j}");
                    let z = base_z + height * j as f64 / pier_elements as f64;
                    node(&mut nodes, id.clone(), *x, y, z);
                    id
                };
                members.push(member(
                    format!("{stem}_{}", j - 1),
                    previous.clone(),
                    id.clone(),
                    &arch.pier_section,
                    &arch.pier_material,
                    "pier",
                ));
                previous = id;
            }
            if twin {
                links.push((deck.clone(), previous));
            }
        }
    }
    // Arch ribs and columns.
    let per_bar = arch.arch_elements_per_bar.max(1) as usize;
    for (side, y) in [
        (1, -arch.rib_spacing_m / 2.0),
        (2, arch.rib_spacing_m / 2.0),
    ] {
        let vertex = |i: usize| format!("rib{side}_v{i}");
        for (i, x) in vertex_x.iter().enumerate() {
            node(&mut nodes, vertex(i), *x, y, arch_z(*x));
        }
        for end in [0, segments] {
            supports.push(RawSupport {
                node: vertex(end),
                fixed: vec!["all".to_string()],
            });
        }
        for bar in 0..segments {
            let (xa, xb) = (vertex_x[bar], vertex_x[bar + 1]);
            let (za, zb) = (arch_z(xa), arch_z(xb));
            let mut previous = vertex(bar);
            for e in 1..=per_bar {
                let id = if e == per_bar {
                    vertex(bar + 1)
                } else {
                    let t = e as f64 / per_bar as f64;
                    let id = format!("rib{side}_b{bar}_{e}");
                    node(
                        &mut nodes,
                        id.clone(),
                        xa + t * (xb - xa),
                        y,
                        za + t * (zb - za),
                    );
                    id
                };
                members.push(member(
                    format!("rib{side}_b{bar}_{}", e - 1),
                    previous.clone(),
                    id.clone(),
                    &arch.arch_section,
                    &arch.arch_material,
                    "arch",
                ));
                previous = id;
            }
        }
        for (knee, &x) in vertex_x.iter().enumerate().take(segments).skip(1) {
            let height = deck_z - arch_z(x);
            let deck = deck_node(x);
            if height < MIN_COLUMN_HEIGHT_M {
                links.push((deck, vertex(knee)));
                continue;
            }
            let column_elements = arch.column_elements.max(1) as usize;
            let mut previous = vertex(knee);
            for j in 1..=column_elements {
                let id = format!("col{side}_{knee}_{j}");
                let z = arch_z(x) + height * j as f64 / column_elements as f64;
                node(&mut nodes, id.clone(), x, y, z);
                members.push(member(
                    format!("col{side}_{knee}_{}", j - 1),
                    previous.clone(),
                    id.clone(),
                    &arch.column_section,
                    &arch.column_material,
                    "column",
                ));
                previous = id;
            }
            links.push((deck, previous));
        }
    }
    // One rigid link per deck node, with all the column tops (or knees) tied to it.
    let mut grouped: Vec<RawRigidLink> = Vec::new();
    for (master, slave) in links {
        match grouped.iter_mut().find(|l| l.master == master) {
            Some(link) => link.slaves.push(slave),
            None => grouped.push(RawRigidLink {
                master,
                slaves: vec![slave],
            }),
        }
    }

    // Generated items first, then the file's explicit ones.
    nodes.append(&mut raw.nodes);
    members.append(&mut raw.members);
    supports.append(&mut raw.supports);
    springs.append(&mut raw.springs);
    grouped.append(&mut raw.rigid_links);
    raw.nodes = nodes;
    raw.members = members;
    raw.supports = supports;
    raw.springs = springs;
    raw.rigid_links = grouped;
    Ok(())
}

fn check(arch: &RawArchBridge) -> Result<(), ExpandError> {
    let positive = [
        ("deck_length_m", arch.deck_length_m),
        ("arch_span_m", arch.arch_span_m),
        ("arch_rise_m", arch.arch_rise_m),
        ("rib_spacing_m", arch.rib_spacing_m),
        (
            "deck_height_above_springing_m",
            arch.deck_height_above_springing_m,
        ),
        ("pier_height_m", arch.pier_height_m),
        ("deck_element_length_m", arch.deck_element_length_m),
    ];
    for (field, value) in positive {
        if !(value > 0.0 && value.is_finite()) {
            return Err((
                format!("arch_bridge.{field}"),
                format!("value {value} must be a positive number"),
            ));
        }
    }
    if arch.arch_span_m > arch.deck_length_m {
        return Err((
            "arch_bridge.arch_span_m".into(),
            format!(
                "value {} exceeds deck_length_m = {}: the arch must lie under the deck",
                arch.arch_span_m, arch.deck_length_m
            ),
        ));
    }
    if arch.arch_segments < 2 {
        return Err((
            "arch_bridge.arch_segments".into(),
            format!(
                "value {} must be at least 2 (the knee nodes carry the columns)",
                arch.arch_segments
            ),
        ));
    }
    if arch.arch_rise_m > arch.deck_height_above_springing_m + 1e-9 {
        return Err((
            "arch_bridge.arch_rise_m".into(),
            format!(
                "value {} exceeds deck_height_above_springing_m = {}: the crown would be above the deck",
                arch.arch_rise_m, arch.deck_height_above_springing_m
            ),
        ));
    }
    if let Some(h) = &arch.pier_heights_m {
        if h.len() != arch.pier_positions_m.len() {
            return Err((
                "arch_bridge.pier_heights_m".into(),
                format!(
                    "has {} values but pier_positions_m has {}: give one height per pier",
                    h.len(),
                    arch.pier_positions_m.len()
                ),
            ));
        }
        for (i, v) in h.iter().enumerate() {
            if !(*v > 0.0 && v.is_finite()) {
                return Err((
                    format!("arch_bridge.pier_heights_m[{i}]"),
                    format!("value {v} must be a positive number"),
                ));
            }
        }
    }
    if let Some(s) = arch.pier_column_spacing_m
        && !(s > 0.0 && s.is_finite())
    {
        return Err((
            "arch_bridge.pier_column_spacing_m".into(),
            format!(
                "value {s} must be a positive number (the distance between a pier's two columns)"
            ),
        ));
    }
    for (i, x) in arch.pier_positions_m.iter().enumerate() {
        if !(*x > 0.0 && *x < arch.deck_length_m) {
            return Err((
                format!("arch_bridge.pier_positions_m[{i}]"),
                format!(
                    "value {x} must lie strictly between 0 and deck_length_m = {}",
                    arch.deck_length_m
                ),
            ));
        }
    }
    Ok(())
}
