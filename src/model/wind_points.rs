//! The points the wind field is generated at, their heights above the ground (`super::site`).
//!
//! - [`member_chains`]: the non-deck members (arch, pier, column, other) as chains of members of
//!   one group, end to end; a chain ends at a node where the group's members do not continue one
//!   by one (an end, a branch), where a member of another group, the deck path or a rigid link
//!   meets it (on the Wild Bridge every chain is then straight: a bar between two rib vertices,
//!   a pier, a column).
//! - [`Bridge::wind_points_with`]: the deck path at a spacing (where the vehicle reads the wind),
//!   then the nodes of the arch, pier and column chains at a spacing (every node, or the ends and
//!   enough nodes that consecutive points along a chain are at most the spacing apart). The
//!   nodes between points are loaded from the points around them (`aero::BridgeAero`): the
//!   number of points, and with it the Veers Cholesky's ~N^3 cost, follows the spacing, not the
//!   mesh.

use serde::Serialize;

use super::bridge::Bridge;
use super::parts::{MemberGroup, Node};
pub use super::site::Ground;

/// The default largest spacing of the wind points along the deck path, m: the vehicle reads the
/// wind there, interpolated between points (reference/wind.md section 6: keep <= 5 m).
pub const DEFAULT_DECK_SPACING_M: f64 = 5.0;

/// The default largest spacing of the wind points along the arch, pier and column chains, m.
///
/// The same resolution as the deck. Chosen by the coherence decay (reference/wind.md section 3):
/// with the wind interpolated linearly between points Delta apart and lumped to the nodes, the
/// variance of a long member's total u-force at frequency f is (a Delta / 2) coth(a Delta / 2)
/// times that of the continuous field, a = C f / U (C = 10 for u across the wind and vertically):
/// at U = 25 m/s and Delta = 5 m, +3 % at 0.3 Hz and +24 % at the first lateral mode (0.87 Hz),
/// against +41 % there at the 6.6 m node spacing of the shipped arch ribs (whose nodes all stay
/// points: their elements are longer than 5 m) and +6 % at 2.5 m; 2.5 m would double the
/// structure points and cost ~3x in the Veers Cholesky. See the `aero` module doc (Design).
pub const DEFAULT_STRUCTURE_SPACING_M: f64 = 5.0;

/// A point where the wind field is wanted: on the deck path, or a node of a member that carries
/// wind load (arch, pier, column).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WindPoint {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    /// Height above the ground beneath the point, m.
    pub height_m: f64,
    pub group: MemberGroup,
    /// The node, when the point is one (deck points between nodes have none).
    pub node: Option<usize>,
}

/// How densely the wind field samples the bridge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindResolution {
    /// The largest spacing of the points along the deck path, m.
    pub deck_spacing_m: f64,
    /// The largest spacing of the points along each arch, pier and column chain, m; `None`:
    /// every node of those members is a point.
    pub structure_spacing_m: Option<f64>,
}

/// A chain of members of one group, end to end (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct MemberChain {
    pub group: MemberGroup,
    /// The nodes in order along the chain.
    pub nodes: Vec<usize>,
    /// The distance of each node along the chain from the first, m (member lengths summed).
    pub stations_m: Vec<f64>,
}

/// The chains of every non-deck group, in a deterministic order (by group, then by the lowest
/// chain end in node order).
pub fn member_chains(bridge: &Bridge) -> Vec<MemberChain> {
    let count = bridge.nodes.len();
    // Junctions of any kind end a chain: the deck path, and the nodes of rigid links.
    let mut junction = vec![false; count];
    if let Some(deck) = &bridge.deck {
        for n in &deck.path {
            junction[*n] = true;
        }
    }
    for link in &bridge.rigid_links {
        for n in std::iter::once(&link.master).chain(&link.slaves) {
            junction[*n] = true;
        }
    }
    let mut chains = Vec::new();
    for group in [
        MemberGroup::Arch,
        MemberGroup::Pier,
        MemberGroup::Column,
        MemberGroup::Other,
    ] {
        let mut incident: Vec<Vec<usize>> = vec![Vec::new(); count];
        let mut other_group = vec![false; count];
        for (k, m) in bridge.members.iter().enumerate() {
            for n in m.nodes {
                if m.group == group {
                    incident[n].push(k);
                } else {
                    other_group[n] = true;
                }
            }
        }
        let is_end = |n: usize| incident[n].len() != 2 || other_group[n] || junction[n];
        let mut visited = vec![false; bridge.members.len()];
        // Chains from their ends, then closed loops from their lowest node.
        let starts = (0..count)
            .filter(|&n| is_end(n))
            .chain(0..count)
            .collect::<Vec<_>>();
        for start in starts {
            for &first in &incident[start] {
                if visited[first] {
                    continue;
                }
                let mut nodes = vec![start];
                let mut stations = vec![0.0];
                let (mut at, mut member) = (start, first);
                loop {
                    visited[member] = true;
                    let m = &bridge.members[member];
                    let next = if m.nodes[0] == at {
                        m.nodes[1]
                    } else {
                        m.nodes[0]
                    };
                    nodes.push(next);
                    stations.push(stations[stations.len() - 1] + m.axes.length_m);
                    match incident[next].iter().find(|&&k| !visited[k]) {
                        Some(&k) if !is_end(next) => (at, member) = (next, k),
                        _ => break,
                    }
                }
                chains.push(MemberChain {
                    group,
                    nodes,
                    stations_m: stations,
                });
            }
        }
    }
    chains
}

/// Which stations of a line to keep so that consecutive kept ones are at most `spacing_m` apart:
/// the ends, and a station whenever skipping it would leave a longer gap (every station where
/// they are that far apart already).
pub fn thin(stations_m: &[f64], spacing_m: f64) -> Vec<bool> {
    let n = stations_m.len();
    let mut keep = vec![false; n];
    let mut last = f64::NEG_INFINITY;
    for k in 0..n {
        let skip_too_long = k + 1 < n && stations_m[k + 1] - last > spacing_m * (1.0 + 1e-9);
        if k == 0 || k + 1 == n || skip_too_long {
            keep[k] = true;
            last = stations_m[k];
        }
    }
    keep
}

/// Which stations of a chain to make points, whatever the mesh: the ends and, for a chain of
/// length L, the station nearest to each of L j / m (j = 1 .. m - 1, m = ceil(L / spacing)):
/// at most m + 1 points however fine the mesh, about L / m <= spacing apart on a fine one, and
/// fewer where the mesh has no node near a target (a coarse mesh keeps its nodes).
fn spread(stations_m: &[f64], spacing_m: f64) -> Vec<bool> {
    let n = stations_m.len();
    let mut keep = vec![false; n];
    if n == 0 {
        return keep;
    }
    keep[0] = true;
    keep[n - 1] = true;
    let (start, length) = (stations_m[0], stations_m[n - 1] - stations_m[0]);
    let pieces = (length / spacing_m - 1e-9).ceil().max(1.0) as usize;
    for j in 1..pieces {
        let target = start + length * j as f64 / pieces as f64;
        let k = stations_m.partition_point(|s| *s < target);
        let nearest = if k == 0 {
            0
        } else if k == n || target - stations_m[k - 1] <= stations_m[k] - target {
            k - 1
        } else {
            k
        };
        keep[nearest] = true;
    }
    keep
}

fn distance_m(a: &Node, b: &Node) -> f64 {
    (b.position() - a.position()).norm()
}

impl Bridge {
    /// The wind field's points over the bridge's own ground, every arch, pier and column node a
    /// point ([`Bridge::wind_points_with`] at full structure resolution).
    pub fn wind_points(&self, max_deck_spacing_m: f64) -> Vec<WindPoint> {
        self.wind_points_with(
            &self.ground,
            WindResolution {
                deck_spacing_m: max_deck_spacing_m,
                structure_spacing_m: None,
            },
        )
    }

    /// The wind field's points: the deck path (its end nodes and enough nodes, plus points
    /// between them where nodes are far apart, that consecutive points are at most
    /// `deck_spacing_m` apart, in path order), then the nodes of arch, pier and column members
    /// not already deck points, in node order: every one, or with `structure_spacing_m` the ends
    /// of each chain's part above the ground ([`member_chains`]) and the nodes nearest to its
    /// division into ceil(L / spacing) equal pieces (so the count does not follow the mesh). Heights are above `ground` beneath each point; points at or
    /// below it cannot carry a mean wind profile and are left out, as are points that coincide
    /// exactly with an earlier one (the wind generator needs distinct points).
    pub fn wind_points_with(&self, ground: &Ground, resolution: WindResolution) -> Vec<WindPoint> {
        let mut points: Vec<WindPoint> = Vec::new();
        let mut is_point = vec![false; self.nodes.len()];
        let point = |x: f64, y: f64, z: f64, group, node| WindPoint {
            x_m: x,
            y_m: y,
            z_m: z,
            height_m: ground.height_m(x, z),
            group,
            node,
        };
        if let Some(deck) = &self.deck {
            let spacing = resolution.deck_spacing_m;
            let mut stations = vec![0.0];
            for w in deck.path.windows(2) {
                let s = stations[stations.len() - 1];
                stations.push(s + distance_m(&self.nodes[w[0]], &self.nodes[w[1]]));
            }
            let kept: Vec<usize> = deck
                .path
                .iter()
                .zip(thin(&stations, spacing))
                .filter_map(|(n, keep)| keep.then_some(*n))
                .collect();
            for (k, n) in kept.iter().enumerate() {
                let a = &self.nodes[*n];
                if k > 0 {
                    // Points between nodes farther apart than the spacing.
                    let b = &self.nodes[kept[k - 1]];
                    let pieces = (distance_m(a, b) / spacing - 1e-9).ceil().max(1.0) as usize;
                    for j in 1..pieces {
                        let t = j as f64 / pieces as f64;
                        points.push(point(
                            b.x_m + t * (a.x_m - b.x_m),
                            b.y_m + t * (a.y_m - b.y_m),
                            b.z_m + t * (a.z_m - b.z_m),
                            MemberGroup::Deck,
                            None,
                        ));
                    }
                }
                is_point[*n] = true;
                points.push(point(a.x_m, a.y_m, a.z_m, MemberGroup::Deck, Some(*n)));
            }
        }
        let mut group_of = vec![None; self.nodes.len()];
        for m in &self.members {
            if matches!(
                m.group,
                MemberGroup::Arch | MemberGroup::Pier | MemberGroup::Column
            ) {
                for n in m.nodes {
                    group_of[n].get_or_insert(m.group);
                }
            }
        }
        let mut wanted = vec![resolution.structure_spacing_m.is_none(); self.nodes.len()];
        if let Some(spacing) = resolution.structure_spacing_m {
            for chain in member_chains(self) {
                // The chain's nodes above the ground (a base at grade has no point: the first
                // node above it is the end).
                let (nodes, stations): (Vec<usize>, Vec<f64>) = chain
                    .nodes
                    .iter()
                    .zip(&chain.stations_m)
                    .filter(|(n, _)| {
                        let node = &self.nodes[**n];
                        ground.height_m(node.x_m, node.z_m) > 0.0
                    })
                    .map(|(n, s)| (*n, *s))
                    .unzip();
                for (n, keep) in nodes.iter().zip(spread(&stations, spacing)) {
                    wanted[*n] |= keep;
                }
            }
        }
        for (n, group) in group_of.iter().enumerate() {
            if let (Some(g), false, true) = (group, is_point[n], wanted[n]) {
                let node = &self.nodes[n];
                let p = point(node.x_m, node.y_m, node.z_m, *g, Some(n));
                if !points
                    .iter()
                    .any(|q| (q.x_m, q.y_m, q.z_m) == (p.x_m, p.y_m, p.z_m))
                {
                    points.push(p);
                }
            }
        }
        points.retain(|p| p.height_m > 0.0);
        points
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_ends_and_bounds_the_gaps() {
        let s: Vec<f64> = (0..=10).map(|k| k as f64).collect();
        let keep = thin(&s, 3.0);
        let kept: Vec<f64> = s
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(s, _)| *s)
            .collect();
        assert_eq!(kept, vec![0.0, 3.0, 6.0, 9.0, 10.0]);
        // Stations farther apart than the spacing are all kept.
        assert!(thin(&[0.0, 6.6, 13.2], 5.0).iter().all(|k| *k));
    }

    #[test]
    fn spreading_ignores_the_mesh() {
        // A 12.5 m bar at 5 m: three pieces, targets 4.17 and 8.33 m.
        let coarse = spread(&[0.0, 6.25, 12.5], 5.0);
        assert_eq!(coarse, vec![true, true, true]);
        let fine: Vec<f64> = (0..=20).map(|k| 0.625 * k as f64).collect();
        let kept: Vec<f64> = fine
            .iter()
            .zip(spread(&fine, 5.0))
            .filter(|(_, k)| *k)
            .map(|(s, _)| *s)
            .collect();
        assert_eq!(kept, vec![0.0, 4.375, 8.125, 12.5]);
    }

    #[test]
    fn profile_is_linear_between_points_and_constant_beyond() {
        let g = Ground::Profile {
            points_m: vec![[0.0, 20.0], [20.0, 0.0], [40.0, 25.0]],
        };
        assert_eq!(g.z_at_m(-5.0), 20.0);
        assert_eq!(g.z_at_m(10.0), 10.0);
        assert_eq!(g.z_at_m(30.0), 12.5);
        assert_eq!(g.z_at_m(50.0), 25.0);
        assert_eq!(g.datum_z_m(), 0.0);
        assert_eq!(g.height_m(10.0, 30.0), 20.0);
        assert_eq!(Ground::Flat { z_m: -15.0 }.height_m(3.0, 25.0), 40.0);
    }
}
