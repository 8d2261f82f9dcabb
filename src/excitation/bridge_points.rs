//! Wind field points from a bridge model ([`Bridge::wind_points_with`]: the deck path resampled
//! at a bounded spacing, where the vehicle's wind is interpolated, reference/wind.md section 6,
//! plus the arch, pier and column nodes at a bounded spacing along their member chains), as the
//! wind generator takes them: positions above the ground's datum (its lowest point, so that
//! vertical separations stay geometric) and each point's height above the ground beneath it
//! (the EN 1991-1-4 profile's height).

use super::{ExcitationError, require_positive};
use crate::model::Bridge;
use crate::model::wind_points::{Ground, WindPoint, WindResolution};

/// The generator's form of wind points over `ground`: positions `[x, y, z - datum]` and heights
/// above the ground beneath each point.
pub fn field_points(points: &[WindPoint], ground: &Ground) -> (Vec<[f64; 3]>, Vec<f64>) {
    let datum = ground.datum_z_m();
    (
        points
            .iter()
            .map(|p| [p.x_m, p.y_m, p.z_m - datum])
            .collect(),
        points.iter().map(|p| p.height_m).collect(),
    )
}

/// The points and heights: deck path first (west to east, at most `resolution.deck_spacing_m`
/// apart), then the structure nodes above ground in node order; exact duplicates dropped. Over
/// the bridge's own ground (`[site]`), or a flat ground at `flat_ground_z_m` (in the bridge's z).
/// Field paths in errors are those of `points.bridge`.
pub fn bridge_points(
    bridge: &Bridge,
    flat_ground_z_m: Option<f64>,
    resolution: WindResolution,
) -> Result<(Vec<[f64; 3]>, Vec<f64>), ExcitationError> {
    require_positive("points.bridge.deck_spacing_m", resolution.deck_spacing_m)?;
    if let Some(s) = resolution.structure_spacing_m {
        require_positive("points.bridge.structure_spacing_m", s)?;
    }
    let ground = match flat_ground_z_m {
        Some(z_m) if !z_m.is_finite() => {
            return Err(ExcitationError::invalid(
                "points.bridge.ground_z_m",
                format!("{z_m}: expected a finite elevation"),
            ));
        }
        Some(z_m) => Ground::Flat { z_m },
        None => bridge.ground.clone(),
    };
    if bridge.deck.is_none() {
        return Err(ExcitationError::invalid(
            "points.bridge.file",
            format!(
                "bridge \"{}\" has no [deck]: expected a deck path",
                bridge.name
            ),
        ));
    }
    let points = bridge.wind_points_with(&ground, resolution);
    Ok(field_points(&points, &ground))
}
