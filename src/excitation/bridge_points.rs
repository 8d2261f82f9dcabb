//! Wind field points from a bridge model: the deck path resampled at a bounded spacing (the
//! vehicle's wind is interpolated between these, reference/wind.md section 6), plus the nodes of
//! the arch, pier and column members that carry wind load. Heights are taken above a flat ground
//! at `ground_z_m` (in the bridge's z).

use std::collections::BTreeSet;

use super::{ExcitationError, require_positive};
use crate::model::Bridge;
use crate::model::bridge::MemberGroup;

/// The points, heights above ground: deck path first (west to east, at most `deck_spacing_m`
/// apart), then the structure nodes above ground in node order; exact duplicates dropped.
/// Field paths in errors are those of `points.bridge`.
pub fn bridge_points(
    bridge: &Bridge,
    ground_z_m: f64,
    deck_spacing_m: f64,
) -> Result<Vec<[f64; 3]>, ExcitationError> {
    require_positive("points.bridge.deck_spacing_m", deck_spacing_m)?;
    if !ground_z_m.is_finite() {
        return Err(ExcitationError::invalid(
            "points.bridge.ground_z_m",
            format!("{ground_z_m}: expected a finite elevation"),
        ));
    }
    let deck = bridge.deck.as_ref().ok_or_else(|| {
        ExcitationError::invalid(
            "points.bridge.file",
            format!(
                "bridge \"{}\" has no [deck]: expected a deck path",
                bridge.name
            ),
        )
    })?;
    let pos = |i: usize| {
        let n = &bridge.nodes[i];
        [n.x_m, n.y_m, n.z_m - ground_z_m]
    };
    let mut points: Vec<[f64; 3]> = Vec::new();
    for w in deck.path.windows(2) {
        let (a, b) = (pos(w[0]), pos(w[1]));
        let length = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        let parts = (length / deck_spacing_m - 1e-9).ceil().max(1.0) as usize;
        for i in 0..parts {
            let t = i as f64 / parts as f64;
            points.push([
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]);
        }
    }
    if let Some(&last) = deck.path.last() {
        points.push(pos(last));
    }
    let on_deck: BTreeSet<usize> = deck.path.iter().copied().collect();
    let structure: BTreeSet<usize> = bridge
        .members
        .iter()
        .filter(|m| {
            matches!(
                m.group,
                MemberGroup::Arch | MemberGroup::Pier | MemberGroup::Column
            )
        })
        .flat_map(|m| m.nodes)
        .filter(|i| !on_deck.contains(i))
        .collect();
    for i in structure {
        let p = pos(i);
        // Foundations and springings at or below the ground carry no wind.
        if p[2] > 0.0 && !points.contains(&p) {
            points.push(p);
        }
    }
    Ok(points)
}
