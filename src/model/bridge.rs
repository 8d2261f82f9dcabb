//! The validated bridge: references resolved, properties computed, every cross-check done.

use std::collections::{BTreeMap, HashMap};

use serde::Serialize;

use super::arch;
use super::bridge_check::{
    check_arch_names, check_sections, deck, item_path, member, non_negative, positive, rigid_links,
    shear_moduli,
};
use super::geometry;
use super::input::{RawAerodynamics, RawBearing, RawBridge, RawCalibrationParameter, RawDamping};
pub use super::parts::{
    CalibrationParameter, ControlPoint, DOF_NAMES, Deck, DeckSensor, LumpedMass, Member,
    MemberGroup, NO_AERO_CLASS, Node, Offset, Rayleigh, RigidLink, SectionAero, SensorDirection,
    Spring, Zone,
};
use super::site::{Ground, site_ground};
use crate::config::{ConfigError, SourceFile};

/// A bridge, validated.
#[derive(Clone, Debug, Serialize)]
pub struct Bridge {
    pub name: String,
    pub nodes: Vec<Node>,
    pub members: Vec<Member>,
    /// Per node, which of its 6 DOFs are fixed.
    pub fixed: Vec<[bool; 6]>,
    pub springs: Vec<Spring>,
    pub rigid_links: Vec<RigidLink>,
    pub masses: Vec<LumpedMass>,
    pub deck: Option<Deck>,
    pub damping: Rayleigh,
    pub calibration: Vec<CalibrationParameter>,
    /// The ground under the bridge (`[site]`): the wind heights are measured from it.
    pub ground: Ground,
    /// Aerodynamic data by wind-loading class (`[aerodynamics.<class>]`).
    pub aerodynamics: BTreeMap<String, SectionAero>,
}

impl Bridge {
    /// Reads, expands and validates a bridge file.
    pub fn from_source(source: &SourceFile) -> Result<Bridge, ConfigError> {
        let raw: RawBridge = source.parse()?;
        Bridge::from_raw(raw, source)
    }

    /// Expands and validates a raw description; errors are located in `source`.
    pub fn from_raw(mut raw: RawBridge, source: &SourceFile) -> Result<Bridge, ConfigError> {
        let err = |field: &str, message: String| source.error_at(field, message);
        let original = (
            raw.nodes.len(),
            raw.members.len(),
            raw.supports.len(),
            raw.springs.len(),
            raw.rigid_links.len(),
        );
        check_arch_names(&raw, &err)?;
        arch::expand(&mut raw).map_err(|(field, message)| err(&field, message))?;
        let generated = (
            raw.nodes.len() - original.0,
            raw.members.len() - original.1,
            raw.supports.len() - original.2,
            raw.springs.len() - original.3,
            raw.rigid_links.len() - original.4,
        );

        // Materials and sections.
        let shear_moduli = shear_moduli(&raw, &err)?;
        check_sections(&raw, &err)?;

        // Aerodynamic classes: every class a section names has its table.
        let mut aerodynamics = BTreeMap::new();
        for (class, a) in &raw.aerodynamics {
            aerodynamics.insert(class.clone(), section_aero(&err, class, a)?);
        }
        for (name, s) in &raw.sections {
            if let Some(class) = &s.aero_class
                && class != NO_AERO_CLASS
                && !aerodynamics.contains_key(class)
            {
                return Err(err(
                    &format!("sections.{name}.aero_class"),
                    format!(
                        "section `{name}` has aero_class `{class}` but the file has no \
                         [aerodynamics.{class}] table: add one, or write aero_class = \"{NO_AERO_CLASS}\" \
                         for a section without wind load"
                    ),
                ));
            }
        }

        // Nodes.
        let mut index: HashMap<&str, usize> = HashMap::new();
        let mut nodes = Vec::with_capacity(raw.nodes.len());
        for (i, n) in raw.nodes.iter().enumerate() {
            let at = item_path("nodes", i, generated.0, "arch_bridge");
            for (f, v) in [("x_m", n.x_m), ("y_m", n.y_m), ("z_m", n.z_m)] {
                if !v.is_finite() {
                    return Err(err(
                        &format!("{at}.{f}"),
                        format!("value {v} must be finite"),
                    ));
                }
            }
            if index.insert(n.id.as_str(), i).is_some() {
                return Err(err(
                    &format!("{at}.id"),
                    format!("node id `{}` is defined twice", n.id),
                ));
            }
            nodes.push(Node {
                id: n.id.clone(),
                x_m: n.x_m,
                y_m: n.y_m,
                z_m: n.z_m,
            });
        }
        let lookup = |field: &str, id: &str| -> Result<usize, ConfigError> {
            index
                .get(id)
                .copied()
                .ok_or_else(|| err(field, format!("node `{id}` is not defined in [[nodes]]")))
        };

        // Members.
        let mut member_ids = HashMap::new();
        let mut members = Vec::with_capacity(raw.members.len());
        for (i, m) in raw.members.iter().enumerate() {
            let at = item_path("members", i, generated.1, "arch_bridge");
            if member_ids.insert(m.id.as_str(), i).is_some() {
                return Err(err(
                    &format!("{at}.id"),
                    format!("member id `{}` is defined twice", m.id),
                ));
            }
            members.push(member(m, &at, &raw, &shear_moduli, &nodes, &lookup, &err)?);
        }

        // Members sharing a stretch of space (a chain folding back on itself, or overlapping).
        if let Some(o) = geometry::first_overlap(&nodes, &members) {
            let (a, b) = (&members[o.first].id, &members[o.second].id);
            let at = if o.second < generated.1 {
                "arch_bridge".to_string()
            } else {
                format!("members[{}].nodes", o.second - generated.1)
            };
            let message = match o.shared_node {
                Some(n) => format!(
                    "members `{a}` and `{b}` fold back on each other at node `{}`: the chain turns \
                     back along itself over {:.4} m (each member of a chain must leave the shared \
                     node in a new direction)",
                    nodes[n].id, o.length_m
                ),
                None => format!(
                    "members `{a}` and `{b}` overlap in space: they lie on one line and share \
                     {:.4} m of it (split them at common nodes instead)",
                    o.length_m
                ),
            };
            return Err(err(&at, message));
        }

        // Supports.
        let mut fixed = vec![[false; 6]; nodes.len()];
        for (i, s) in raw.supports.iter().enumerate() {
            let at = item_path("supports", i, generated.2, "arch_bridge");
            let node = lookup(&format!("{at}.node"), &s.node)?;
            for (k, name) in s.fixed.iter().enumerate() {
                if name == "all" {
                    fixed[node] = [true; 6];
                } else if let Some(d) = DOF_NAMES.iter().position(|n| n == name) {
                    fixed[node][d] = true;
                } else {
                    return Err(err(
                        &format!("{at}.fixed[{k}]"),
                        format!(
                            "value `{name}` is not a DOF: expected ux, uy, uz, rx, ry, rz or all"
                        ),
                    ));
                }
            }
        }

        // Springs.
        let mut springs = Vec::with_capacity(raw.springs.len());
        for (i, s) in raw.springs.iter().enumerate() {
            let at = item_path("springs", i, generated.3, "arch_bridge.abutment_bearing");
            let node = lookup(&format!("{at}.node"), &s.node)?;
            let to_node = match &s.to_node {
                Some(id) => Some(lookup(&format!("{at}.to_node"), id)?),
                None => None,
            };
            if to_node == Some(node) {
                return Err(err(
                    &format!("{at}.to_node"),
                    format!("a spring from node `{}` to itself does nothing", s.node),
                ));
            }
            let stiffness = spring_stiffness(
                &err,
                &at,
                s.translational_npm,
                s.rotational_nmprad,
                s.bearing.as_ref(),
                s.count,
            )?;
            springs.push(Spring {
                node,
                to_node,
                stiffness,
            });
        }

        // Rigid links.
        let rigid_links = rigid_links(&raw, generated.4, &nodes, &fixed, &lookup, &err)?;

        // Lumped masses.
        let mut masses = Vec::new();
        for (i, m) in raw.masses.iter().enumerate() {
            let at = format!("masses[{i}]");
            let node = lookup(&format!("{at}.node"), &m.node)?;
            positive(&err, &format!("{at}.mass_kg"), m.mass_kg)?;
            for (k, v) in m.rotary_inertia_kgm2.iter().enumerate() {
                non_negative(&err, &format!("{at}.rotary_inertia_kgm2[{k}]"), *v)?;
            }
            masses.push(LumpedMass {
                node,
                mass_kg: m.mass_kg,
                rotary_inertia_kgm2: m.rotary_inertia_kgm2,
            });
        }

        // Deck.
        let deck = match &raw.deck {
            None => None,
            Some(d) => Some(deck(d, &nodes, &members, &lookup, &err)?),
        };

        let damping = match &raw.damping {
            None => Rayleigh::default(),
            Some(d) => rayleigh(&err, d)?,
        };
        let calibration = raw
            .calibration
            .as_ref()
            .map(|c| {
                c.parameters
                    .iter()
                    .enumerate()
                    .map(|(k, p)| calibration_parameter(&err, k, p))
                    .collect::<Result<Vec<_>, _>>()
            })
            .transpose()?
            .unwrap_or_default();

        let ground = site_ground(
            raw.site.as_ref(),
            raw.arch_bridge.as_ref(),
            &nodes,
            deck.as_ref(),
            &err,
        )?;
        if let Some(facts) = &raw.site_facts {
            let model = super::site_facts::Measured {
                nodes: &nodes,
                deck: deck.as_ref(),
                ground: &ground,
                arch: raw.arch_bridge.as_ref(),
            };
            super::site_facts::check(facts, &model, &err)?;
        }
        Ok(Bridge {
            ground,
            name: raw.name.clone(),
            nodes,
            members,
            fixed,
            springs,
            rigid_links,
            masses,
            deck,
            damping,
            calibration,
            aerodynamics,
        })
    }

    /// Index of a node by id.
    pub fn node_index(&self, id: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.id == id)
    }
}

/// Validates one `[calibration]` parameter: a positive nominal value, bounds that contain it.
fn calibration_parameter(
    err: &impl Fn(&str, String) -> ConfigError,
    k: usize,
    p: &RawCalibrationParameter,
) -> Result<CalibrationParameter, ConfigError> {
    let at = |f: &str| format!("calibration.parameters[{k}].{f}");
    positive(err, &at("nominal"), p.nominal)?;
    positive(err, &at("min_ratio"), p.min_ratio)?;
    positive(err, &at("max_ratio"), p.max_ratio)?;
    if p.min_ratio > 1.0 {
        return Err(err(
            &at("min_ratio"),
            format!(
                "value {} excludes the nominal value {} of `{}`: the bounds [{}, {}] must contain \
                 it (min_ratio <= 1)",
                p.min_ratio,
                p.nominal,
                p.path,
                p.nominal * p.min_ratio,
                p.nominal * p.max_ratio
            ),
        ));
    }
    if p.max_ratio < 1.0 {
        return Err(err(
            &at("max_ratio"),
            format!(
                "value {} excludes the nominal value {} of `{}`: the bounds [{}, {}] must contain \
                 it (max_ratio >= 1)",
                p.max_ratio,
                p.nominal,
                p.path,
                p.nominal * p.min_ratio,
                p.nominal * p.max_ratio
            ),
        ));
    }
    if p.max_ratio <= p.min_ratio {
        return Err(err(
            &at("max_ratio"),
            format!(
                "value {} must exceed min_ratio = {}: nothing to vary",
                p.max_ratio, p.min_ratio
            ),
        ));
    }
    Ok(CalibrationParameter {
        path: p.path.clone(),
        nominal: p.nominal,
        min_ratio: p.min_ratio,
        max_ratio: p.max_ratio,
        source: p.source.clone().unwrap_or_default(),
    })
}

/// Validates one `[aerodynamics.<class>]` table.
fn section_aero(
    err: &impl Fn(&str, String) -> ConfigError,
    class: &str,
    a: &RawAerodynamics,
) -> Result<SectionAero, ConfigError> {
    let at = |f: &str| format!("aerodynamics.{class}.{f}");
    if class == NO_AERO_CLASS {
        return Err(err(
            &format!("aerodynamics.{class}"),
            format!(
                "the class name `{NO_AERO_CLASS}` is reserved for sections without wind load; \
                 give this table another name"
            ),
        ));
    }
    positive(err, &at("reference_depth_m"), a.reference_depth_m)?;
    positive(err, &at("reference_width_m"), a.reference_width_m)?;
    for (f, v) in [
        ("drag", a.drag),
        ("lift", a.lift),
        ("moment", a.moment),
        ("drag_slope_per_rad", a.drag_slope_per_rad),
        ("lift_slope_per_rad", a.lift_slope_per_rad),
        ("moment_slope_per_rad", a.moment_slope_per_rad),
    ] {
        if !v.is_finite() {
            return Err(err(&at(f), format!("value {v} must be a finite number")));
        }
    }
    non_negative(err, &at("drag"), a.drag)?;
    if !(a.static_angle_deg.is_finite() && a.static_angle_deg.abs() < 90.0) {
        return Err(err(
            &at("static_angle_deg"),
            format!(
                "value {} must be a finite angle in (-90, 90) degrees",
                a.static_angle_deg
            ),
        ));
    }
    Ok(SectionAero {
        reference_depth_m: a.reference_depth_m,
        reference_width_m: a.reference_width_m,
        drag: a.drag,
        lift: a.lift,
        moment: a.moment,
        drag_slope_per_rad: a.drag_slope_per_rad,
        lift_slope_per_rad: a.lift_slope_per_rad,
        moment_slope_per_rad: a.moment_slope_per_rad,
        static_angle_rad: a.static_angle_deg.to_radians(),
        source: a.source.clone().unwrap_or_default(),
    })
}

fn spring_stiffness(
    err: &impl Fn(&str, String) -> ConfigError,
    at: &str,
    translational: Option<[f64; 3]>,
    rotational: Option<[f64; 3]>,
    bearing: Option<&RawBearing>,
    count: f64,
) -> Result<[f64; 6], ConfigError> {
    positive(err, &format!("{at}.count"), count)?;
    let mut k = [0.0; 6];
    match (translational.is_some() || rotational.is_some(), bearing) {
        (true, None) => {
            for (d, v) in translational.unwrap_or_default().iter().enumerate() {
                non_negative(err, &format!("{at}.translational_npm[{d}]"), *v)?;
                k[d] = *v;
            }
            for (d, v) in rotational.unwrap_or_default().iter().enumerate() {
                non_negative(err, &format!("{at}.rotational_nmprad[{d}]"), *v)?;
                k[3 + d] = *v;
            }
        }
        (false, Some(b)) => {
            let bat = format!("{at}.bearing");
            for (f, v) in [
                ("length_m", b.length_m),
                ("width_m", b.width_m),
                ("layer_thickness_m", b.layer_thickness_m),
                ("shear_modulus_pa", b.shear_modulus_pa),
                ("bulk_modulus_pa", b.bulk_modulus_pa),
            ] {
                positive(err, &format!("{bat}.{f}"), v)?;
            }
            if b.layer_count == 0 {
                return Err(err(
                    &format!("{bat}.layer_count"),
                    "value 0 must be at least 1".into(),
                ));
            }
            let [kh, kv] = bearing_stiffness(b);
            k[0] = kh;
            k[1] = kh;
            k[2] = kv;
        }
        _ => {
            return Err(err(
                at,
                "give the stiffness either as translational_npm / rotational_nmprad or as a bearing, not both or neither".into(),
            ));
        }
    }
    if k.iter().all(|v| *v == 0.0) {
        return Err(err(
            at,
            "all stiffness values are zero: the spring does nothing".into(),
        ));
    }
    Ok(k.map(|v| v * count))
}

/// Horizontal and vertical stiffness of a laminated elastomeric bearing, EN 1337-3:
/// k_h = G A / T_e with T_e = n t; shape factor S = A / (l_p t) with the force-free perimeter
/// l_p = 2 (a + b); vertical deflection v = sum F t / A (1 / (5 G S^2) + 1 / E_b), so
/// k_v = A / (n t (1 / (5 G S^2) + 1 / E_b)). (Plan area used for both, no reduced area.)
pub fn bearing_stiffness(b: &RawBearing) -> [f64; 2] {
    let area = b.length_m * b.width_m;
    let t = b.layer_thickness_m;
    let n = b.layer_count as f64;
    let shape = area / (2.0 * (b.length_m + b.width_m) * t);
    let kh = b.shear_modulus_pa * area / (n * t);
    let kv = area
        / (n * t * (1.0 / (5.0 * b.shear_modulus_pa * shape * shape) + 1.0 / b.bulk_modulus_pa));
    [kh, kv]
}

fn rayleigh(
    err: &impl Fn(&str, String) -> ConfigError,
    d: &RawDamping,
) -> Result<Rayleigh, ConfigError> {
    match (d.mass_coefficient_per_s, d.stiffness_coefficient_s, d.target_ratios) {
        (a, b, None) if a.is_some() || b.is_some() => {
            let (a, b) = (a.unwrap_or(0.0), b.unwrap_or(0.0));
            non_negative(err, "damping.mass_coefficient_per_s", a)?;
            non_negative(err, "damping.stiffness_coefficient_s", b)?;
            Ok(Rayleigh {
                mass_coefficient_per_s: a,
                stiffness_coefficient_s: b,
            })
        }
        (None, None, Some([[z1, f1], [z2, f2]])) => {
            for (k, (z, f)) in [(z1, f1), (z2, f2)].iter().enumerate() {
                if !(*z >= 0.0 && *z < 1.0) {
                    return Err(err(&format!("damping.target_ratios[{k}]"), format!("ratio {z} must lie in [0, 1)")));
                }
                positive(err, &format!("damping.target_ratios[{k}]"), *f)?;
            }
            if (f1 - f2).abs() < 1e-9 * f1.max(f2) {
                return Err(err("damping.target_ratios", format!("the two frequencies must differ (both {f1} Hz)")));
            }
            let r = Rayleigh::from_ratios(z1, f1, z2, f2);
            if r.mass_coefficient_per_s < 0.0 || r.stiffness_coefficient_s < 0.0 {
                return Err(err(
                    "damping.target_ratios",
                    format!(
                        "these ratios give negative Rayleigh coefficients (alpha = {:.4e}, beta = {:.4e}): \
                         negative damping at some frequencies",
                        r.mass_coefficient_per_s, r.stiffness_coefficient_s
                    ),
                ));
            }
            Ok(r)
        }
        _ => Err(err(
            "damping",
            "give either mass_coefficient_per_s / stiffness_coefficient_s or target_ratios, not both".into(),
        )),
    }
}
