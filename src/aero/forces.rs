//! [`BridgeAero`]: the lumped wind forces and aeroelastic matrices of one run (one mean wind).
//! Conventions: the module doc of [`crate::aero`].

use std::collections::{BTreeMap, HashMap};

use faer::sparse::Triplet;
use nalgebra::Vector3;

use super::AeroError;
use crate::model::assembly::{FeModel, SparseMatrix};
use crate::model::bridge::{Bridge, MemberGroup, SectionAero};
use crate::model::wind_points::WindPoint;
use crate::model::wind_points::member_chains;

/// A node that carries wind load of one class (a node loaded by two classes appears twice).
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedNode {
    /// The node (index into `Bridge::nodes`).
    pub node: usize,
    /// The aero class (a key of `Bridge::aerodynamics`).
    pub class: String,
    /// l_wi: half the projected length (normal to the wind) of each member of this class at the
    /// node, summed, m.
    pub lumped_length_m: f64,
    /// The mean wind speed U at the node, m/s (0 for a node without a wind point: only a node
    /// whose six DOFs are all fixed may lack one; its loads are reactions).
    pub mean_speed_mps: f64,
    /// The node's wind point (index into the points given to [`BridgeAero::new`]).
    pub point: Option<usize>,
    /// Where the node's wind comes from: its point (weight 1), or for a deck path node without
    /// one the two deck points around it, linearly in x, or for another node without one the two
    /// points around it along its member chain, linearly in the distance along it (weights
    /// summing to 1; one point beyond the last point of a line).
    pub sources: Vec<(usize, f64)>,
}

/// The wind frame of a member (unit vectors in global components): drag along the mean wind,
/// lift, and the nose-up rotation axis a = lift x drag.
#[derive(Clone, Copy, Debug)]
struct WindFrame {
    drag: Vector3<f64>,
    lift: Vector3<f64>,
    nose_up: Vector3<f64>,
}

impl WindFrame {
    /// The frame of a member with unit axis `e`, and sqrt(1 - e_y^2) (the share of its length
    /// normal to the wind); `None` for a member along the wind.
    fn of_axis(e: Vector3<f64>) -> Option<(WindFrame, f64)> {
        let drag = Vector3::y();
        let normal = e.cross(&drag); // (-e_z, 0, e_x): normal to the member and to the wind
        let projection = normal.norm();
        if projection <= 1e-12 {
            return None;
        }
        let mut lift = normal / projection;
        let flip = if lift.z.abs() > 1e-9 {
            lift.z < 0.0
        } else {
            lift.x < 0.0
        };
        if flip {
            lift = -lift;
        }
        let nose_up = lift.cross(&drag);
        Some((
            WindFrame {
                drag,
                lift,
                nose_up,
            },
            projection,
        ))
    }

    /// P (3 x 6): r = (p, h, alpha) = P x for the node DOFs x = (u, theta).
    fn projection(&self) -> [[f64; 6]; 3] {
        let (d, l, a) = (self.drag, self.lift, self.nose_up);
        [
            [d.x, d.y, d.z, 0.0, 0.0, 0.0],
            [l.x, l.y, l.z, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, a.x, a.y, a.z],
        ]
    }
}

/// One entry of the buffeting map: out[dof] += u coef_u + w coef_w.
#[derive(Clone, Copy, Debug)]
struct BuffetingEntry {
    dof: usize,
    coef_u: f64,
    coef_w: f64,
}

/// The bridge's wind-force model for one run (one mean wind): the static force, the buffeting map
/// and the aeroelastic matrices, all in the FE model's reduced DOFs.
#[derive(Clone, Debug)]
pub struct BridgeAero {
    static_force: Vec<f64>,
    damping: SparseMatrix,
    stiffness: SparseMatrix,
    /// Per loaded wind point: (point, range in `entries`).
    buffeting_points: Vec<(usize, usize, usize)>,
    entries: Vec<BuffetingEntry>,
    loaded: Vec<LoadedNode>,
    point_count: usize,
    air_density_kgpm3: f64,
}

/// One member end: the node, its loaded-node record, lumped length and frame.
struct Piece<'a> {
    node: usize,
    sources: Vec<(usize, f64)>,
    length_m: f64,
    speed_mps: f64,
    frame: WindFrame,
    data: &'a SectionAero,
}

impl BridgeAero {
    /// The wind-force model of `bridge` (assembled as `model`) in the mean wind `mean_speed_mps`
    /// (one value per point of `points`, m/s), air density `air_density_kgpm3`.
    ///
    /// `points`: the wind field's points (`Bridge::wind_points_with` output): a loaded node takes
    /// the wind of its point (`node == Some(n)`, the first one), or without one that of the points
    /// around it (the mean speed, and the buffeting force shared between their turbulence): a deck
    /// path node's deck points around it, linearly in x; another node's points around it along
    /// its member chain, linearly in the distance along it. Only a node whose six DOFs are all
    /// fixed may have none.
    pub fn new(
        bridge: &Bridge,
        model: &FeModel,
        points: &[WindPoint],
        mean_speed_mps: &[f64],
        air_density_kgpm3: f64,
    ) -> Result<BridgeAero, AeroError> {
        if !(air_density_kgpm3 > 0.0 && air_density_kgpm3.is_finite()) {
            return Err(AeroError::AirDensity(air_density_kgpm3));
        }
        if mean_speed_mps.len() != points.len() {
            return Err(AeroError::Length {
                what: "mean_speed_mps",
                found: mean_speed_mps.len(),
                expected: points.len(),
                reason: "one mean speed per wind point",
            });
        }
        if model.node_count != bridge.nodes.len() || model.dof_map.len() != 6 * bridge.nodes.len() {
            return Err(AeroError::Length {
                what: "model nodes",
                found: model.node_count,
                expected: bridge.nodes.len(),
                reason: "the model must be assembled from this bridge",
            });
        }
        for (point, value) in mean_speed_mps.iter().enumerate() {
            if !(value.is_finite() && *value >= 0.0) {
                return Err(AeroError::MeanSpeed {
                    point,
                    value: *value,
                });
            }
        }
        let mut point_of = vec![None; bridge.nodes.len()];
        for (i, p) in points.iter().enumerate() {
            if let Some(n) = p.node {
                let slot = point_of.get_mut(n).ok_or(AeroError::PointNode {
                    point: i,
                    node: n,
                    nodes: bridge.nodes.len(),
                })?;
                slot.get_or_insert(i);
            }
        }
        let fully_fixed = |n: usize| (0..6).all(|d| model.dof_map[6 * n + d].is_empty());
        let sources = node_sources(bridge, points, &point_of, &fully_fixed);

        // Member ends and the loaded-node records.
        let mut pieces = Vec::new();
        let mut loaded: Vec<LoadedNode> = Vec::new();
        let mut loaded_index: HashMap<(usize, &str), usize> = HashMap::new();
        for member in &bridge.members {
            let Some(class) = &member.aero_class else {
                continue;
            };
            let data = bridge
                .aerodynamics
                .get(class)
                .ok_or_else(|| AeroError::UnknownClass {
                    member: member.id.clone(),
                    class: class.clone(),
                })?;
            let Some((frame, projection)) = WindFrame::of_axis(member.axes.axes[0]) else {
                continue;
            };
            let half_length_m = 0.5 * member.axes.length_m * projection;
            for node in member.nodes {
                let point = point_of[node];
                let sources = sources[node].clone();
                if sources.is_empty() && !fully_fixed(node) {
                    return Err(AeroError::MissingWindPoint {
                        node: bridge.nodes[node].id.clone(),
                        index: node,
                        member: member.id.clone(),
                        class: class.clone(),
                    });
                }
                let speed_mps: f64 = sources.iter().map(|(p, w)| w * mean_speed_mps[*p]).sum();
                let k = *loaded_index
                    .entry((node, class.as_str()))
                    .or_insert_with(|| {
                        loaded.push(LoadedNode {
                            node,
                            class: class.clone(),
                            lumped_length_m: 0.0,
                            mean_speed_mps: speed_mps,
                            point,
                            sources: sources.clone(),
                        });
                        loaded.len() - 1
                    });
                loaded[k].lumped_length_m += half_length_m;
                pieces.push(Piece {
                    node,
                    sources,
                    length_m: half_length_m,
                    speed_mps,
                    frame,
                    data,
                });
            }
        }
        loaded.sort_by(|a, b| a.node.cmp(&b.node).then_with(|| a.class.cmp(&b.class)));

        let n = model.dof_count();
        let rho = air_density_kgpm3;
        let mut static_force = vec![0.0; n];
        let mut by_point: BTreeMap<usize, BTreeMap<usize, (f64, f64)>> = BTreeMap::new();
        let mut c_triplets = Vec::new();
        let mut k_triplets = Vec::new();
        for piece in &pieces {
            let s = piece.data;
            let (d, b) = (s.reference_depth_m, s.reference_width_m);
            let l_w = piece.length_m;
            let u = piece.speed_mps;
            let q = 0.5 * rho * u * u * l_w;
            let qv = 0.5 * rho * u * l_w;
            let p = piece.frame.projection();
            let dofs: [usize; 6] = std::array::from_fn(|i| 6 * piece.node + i);

            // Eq. 12a.
            let f_s = [q * d * s.drag, q * b * s.lift, q * b * b * s.moment];
            // Eq. 12b: columns u and w (the turbulence along the lift direction).
            let buffeting = [
                [
                    qv * 2.0 * d * s.drag,
                    qv * (d * s.drag_slope_per_rad - b * s.lift),
                ],
                [
                    qv * 2.0 * b * s.lift,
                    qv * (b * s.lift_slope_per_rad + d * s.drag),
                ],
                [
                    qv * 2.0 * b * b * s.moment,
                    qv * b * b * s.moment_slope_per_rad,
                ],
            ];
            // Eq. 12c (C_ae = -[B | 0]) and 12d.
            let c_ae: [[f64; 3]; 3] =
                std::array::from_fn(|r| [-buffeting[r][0], -buffeting[r][1], 0.0]);
            let k_ae = [
                [0.0, 0.0, q * d * s.drag_slope_per_rad],
                [0.0, 0.0, q * b * s.lift_slope_per_rad],
                [0.0, 0.0, q * b * b * s.moment_slope_per_rad],
            ];

            let to_node = |f: [f64; 3]| -> [f64; 6] {
                std::array::from_fn(|i| (0..3).map(|r| p[r][i] * f[r]).sum())
            };
            let g_s = to_node(f_s);
            let g_u = to_node([buffeting[0][0], buffeting[1][0], buffeting[2][0]]);
            let lift_z = piece.frame.lift.z;
            let g_w = to_node([
                lift_z * buffeting[0][1],
                lift_z * buffeting[1][1],
                lift_z * buffeting[2][1],
            ]);
            for i in 0..6 {
                for (r, c) in &model.dof_map[dofs[i]] {
                    static_force[*r] += c * g_s[i];
                    if g_u[i] != 0.0 || g_w[i] != 0.0 {
                        for (point, weight) in &piece.sources {
                            let e = by_point
                                .entry(*point)
                                .or_default()
                                .entry(*r)
                                .or_insert((0.0, 0.0));
                            e.0 += weight * c * g_u[i];
                            e.1 += weight * c * g_w[i];
                        }
                    }
                }
            }
            for (matrix, out) in [(&c_ae, &mut c_triplets), (&k_ae, &mut k_triplets)] {
                // P^T W P (6 x 6), then through the DOF map.
                for i in 0..6 {
                    for j in 0..6 {
                        let mut v = 0.0;
                        for (a, row) in matrix.iter().enumerate() {
                            for (bb, w) in row.iter().enumerate() {
                                v += p[a][i] * w * p[bb][j];
                            }
                        }
                        if v == 0.0 {
                            continue;
                        }
                        for (ra, ca) in &model.dof_map[dofs[i]] {
                            for (rb, cb) in &model.dof_map[dofs[j]] {
                                out.push(Triplet::new(*ra, *rb, ca * cb * v));
                            }
                        }
                    }
                }
            }
        }
        let damping = SparseMatrix::try_new_from_triplets(n, n, &c_triplets)
            .map_err(|e| AeroError::Assembly(format!("{e:?}")))?;
        let stiffness = SparseMatrix::try_new_from_triplets(n, n, &k_triplets)
            .map_err(|e| AeroError::Assembly(format!("{e:?}")))?;

        let mut entries = Vec::new();
        let mut buffeting_points = Vec::new();
        for (point, dofs) in by_point {
            let start = entries.len();
            entries.extend(
                dofs.into_iter()
                    .filter(|(_, (cu, cw))| *cu != 0.0 || *cw != 0.0)
                    .map(|(dof, (coef_u, coef_w))| BuffetingEntry {
                        dof,
                        coef_u,
                        coef_w,
                    }),
            );
            if entries.len() > start {
                buffeting_points.push((point, start, entries.len()));
            }
        }
        Ok(BridgeAero {
            static_force,
            damping,
            stiffness,
            buffeting_points,
            entries,
            loaded,
            point_count: points.len(),
            air_density_kgpm3,
        })
    }

    /// F_s in reduced DOFs: eq. 12a at every loaded node with its lumped length (drag along +y,
    /// lift along each member's lift direction, nose-up moment about its nose-up axis), N and N m.
    pub fn static_force(&self) -> &[f64] {
        &self.static_force
    }

    /// C_ae (eqs. 12c, 14b) in reduced DOFs, N s/m (and the rotational units): the aeroelastic
    /// force is C_ae r' + K_ae r, so the equation of motion carries C - C_ae. Not symmetric in
    /// general.
    pub fn damping(&self) -> &SparseMatrix {
        &self.damping
    }

    /// K_ae (eqs. 12d, 14a) in reduced DOFs, N/m (and the rotational units): the equation of motion
    /// carries K - K_ae. Not symmetric in general (only the angle-of-attack columns are filled).
    pub fn stiffness(&self) -> &SparseMatrix {
        &self.stiffness
    }

    /// out += B v (eq. 12b) in reduced DOFs, N: `u_mps[i]`, `w_mps[i]` the turbulence at wind point
    /// i (u along the mean wind, +y; w vertical, +z). No allocation; O(loaded DOFs).
    ///
    /// Panics when the lengths are not the point count and the model's DOF count (a caller's bug).
    pub fn add_buffeting_force(&self, u_mps: &[f64], w_mps: &[f64], out: &mut [f64]) {
        assert!(
            u_mps.len() == self.point_count
                && w_mps.len() == self.point_count
                && out.len() == self.static_force.len(),
            "add_buffeting_force: u, w have {} and {} values for {} wind points, out {} for {} DOFs",
            u_mps.len(),
            w_mps.len(),
            self.point_count,
            out.len(),
            self.static_force.len()
        );
        for &(point, start, end) in &self.buffeting_points {
            let (u, w) = (u_mps[point], w_mps[point]);
            for e in &self.entries[start..end] {
                out[e.dof] += e.coef_u * u + e.coef_w * w;
            }
        }
    }

    /// The loaded nodes, by node then class.
    pub fn loaded_nodes(&self) -> &[LoadedNode] {
        &self.loaded
    }

    /// The number of wind points the buffeting force takes values at.
    pub fn point_count(&self) -> usize {
        self.point_count
    }

    /// The number of reduced DOFs.
    pub fn dof_count(&self) -> usize {
        self.static_force.len()
    }

    /// The air density the model was built with, kg/m3.
    pub fn air_density_kgpm3(&self) -> f64 {
        self.air_density_kgpm3
    }
}

/// Where each node's wind comes from (empty: nowhere): its own point (weight 1); a deck path
/// node without one, the deck points around it, linearly in x (the nearest end point beyond the
/// ends); another node without one whose six DOFs are not all fixed, the points around it along
/// its member chain (`model::wind_points::member_chains`), linearly in the distance along the
/// chain (the nearest point beyond the chain's last point). Linear interpolation reproduces a
/// wind field linear along the chain exactly, and with the lumping (half of each member to each
/// end) the total force on a chain is the integral of the interpolated wind.
fn node_sources(
    bridge: &Bridge,
    points: &[WindPoint],
    point_of: &[Option<usize>],
    fully_fixed: &impl Fn(usize) -> bool,
) -> Vec<Vec<(usize, f64)>> {
    let mut sources: Vec<Vec<(usize, f64)>> = point_of
        .iter()
        .map(|p| p.map(|p| vec![(p, 1.0)]).unwrap_or_default())
        .collect();
    // (station, point) pairs sorted by station; the weights at `s`.
    let between = |line: &[(f64, usize)], s: f64| -> Vec<(usize, f64)> {
        let i = line.partition_point(|(t, _)| *t <= s);
        if i == 0 || i == line.len() {
            let (_, p) = line[if i == 0 { 0 } else { i - 1 }];
            return vec![(p, 1.0)];
        }
        let ((sa, a), (sb, b)) = (line[i - 1], line[i]);
        let t = (s - sa) / (sb - sa);
        vec![(a, 1.0 - t), (b, t)]
    };
    if let Some(deck) = &bridge.deck {
        let mut line: Vec<(f64, usize)> = points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.group == MemberGroup::Deck)
            .map(|(i, p)| (p.x_m, i))
            .collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        if !line.is_empty() {
            for &n in &deck.path {
                if sources[n].is_empty() {
                    sources[n] = between(&line, bridge.nodes[n].x_m);
                }
            }
        }
    }
    for chain in member_chains(bridge) {
        let line: Vec<(f64, usize)> = chain
            .nodes
            .iter()
            .zip(&chain.stations_m)
            .filter_map(|(n, s)| point_of[*n].map(|p| (*s, p)))
            .collect();
        if line.is_empty() {
            continue;
        }
        for (n, s) in chain.nodes.iter().zip(&chain.stations_m) {
            if sources[*n].is_empty() && !fully_fixed(*n) {
                sources[*n] = between(&line, *s);
            }
        }
    }
    sources
}
