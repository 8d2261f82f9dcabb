//! Wind field points from a bridge model ([`Bridge::wind_points_above`]: the deck path resampled
//! at a bounded spacing, where the vehicle's wind is interpolated, reference/wind.md section 6,
//! plus the nodes of the arch, pier and column members that carry wind load), as heights above a
//! flat ground at `ground_z_m` (in the bridge's z; by default the bridge file's `[site]`).

use super::{ExcitationError, require_positive};
use crate::model::Bridge;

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
    if bridge.deck.is_none() {
        return Err(ExcitationError::invalid(
            "points.bridge.file",
            format!(
                "bridge \"{}\" has no [deck]: expected a deck path",
                bridge.name
            ),
        ));
    }
    Ok(bridge
        .wind_points_above(ground_z_m, deck_spacing_m)
        .into_iter()
        .map(|p| [p.x_m, p.y_m, p.height_m])
        .collect())
}
