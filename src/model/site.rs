//! The ground under the bridge (`[site]`): a flat ground at `ground_z_m`, or a profile of
//! ground height against x (`ground_profile = [[x_m, z_m], ...]`, x increasing, linear between
//! its points, constant beyond its ends). The ground is taken level across the bridge (along
//! y). A point's height above the ground is its z minus the ground's z at its x: the height the
//! EN 1991-1-4 profile is evaluated at (mean speed, turbulence intensity, spectra).

use serde::Serialize;

use super::input::{RawArchBridge, RawSite};
use super::parts::{Deck, Node};
use crate::config::ConfigError;

/// The ground under the bridge (`[site]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Ground {
    /// A flat ground at z = `z_m` (the bridge's z), m.
    Flat { z_m: f64 },
    /// Ground z against x: `[x_m, z_m]` points, x strictly increasing, linear between them and
    /// constant beyond the ends.
    Profile { points_m: Vec<[f64; 2]> },
}

impl Default for Ground {
    fn default() -> Self {
        Ground::Flat { z_m: 0.0 }
    }
}

impl Ground {
    /// The ground's z under station x, m.
    pub fn z_at_m(&self, x_m: f64) -> f64 {
        match self {
            Ground::Flat { z_m } => *z_m,
            Ground::Profile { points_m: p } => {
                let i = p.partition_point(|q| q[0] <= x_m);
                if i == 0 {
                    p[0][1]
                } else if i == p.len() {
                    p[p.len() - 1][1]
                } else {
                    let ([xa, za], [xb, zb]) = (p[i - 1], p[i]);
                    za + (zb - za) * (x_m - xa) / (xb - xa)
                }
            }
        }
    }

    /// The height of a point at (x, z) above the ground beneath it, m.
    pub fn height_m(&self, x_m: f64, z_m: f64) -> f64 {
        z_m - self.z_at_m(x_m)
    }

    /// The lowest ground z, m: the datum of the wind field's point positions (a point above the
    /// ground is then above the datum, and vertical separations stay geometric).
    pub fn datum_z_m(&self) -> f64 {
        match self {
            Ground::Flat { z_m } => *z_m,
            Ground::Profile { points_m } => {
                points_m.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min)
            }
        }
    }
}

/// Validates `[site]` against the nodes and the deck path (a small, separate step of
/// `Bridge::from_raw`): a profile has at least two finite points, x strictly increasing, covers
/// the deck path and lies below every deck point (nodes and the deck line between them). With
/// `pier_footings_m`, the profile gains a point under each of the arch bridge's piers.
pub(super) fn site_ground(
    site: Option<&RawSite>,
    arch: Option<&RawArchBridge>,
    nodes: &[Node],
    deck: Option<&Deck>,
    err: &impl Fn(&str, String) -> ConfigError,
) -> Result<Ground, ConfigError> {
    let Some(site) = site else {
        return Ok(Ground::default());
    };
    if site.pier_footings_m.is_some() && site.ground_profile.is_none() {
        return Err(err(
            "site.pier_footings_m",
            "a flat ground cannot pass through the pier bases: expected a ground_profile".into(),
        ));
    }
    let points = match (&site.ground_z_m, &site.ground_profile) {
        (Some(_), Some(_)) => {
            return Err(err(
                "site",
                "both ground_z_m and ground_profile are given: expected one (a flat ground, or \
                 a profile)"
                    .into(),
            ));
        }
        (None, None) => return Ok(Ground::default()),
        (Some(z), None) => {
            if !z.is_finite() {
                return Err(err("site.ground_z_m", format!("value {z} must be finite")));
            }
            return Ok(Ground::Flat { z_m: *z });
        }
        (None, Some(p)) => p,
    };
    let at = |i: usize| format!("site.ground_profile[{i}]");
    if points.len() < 2 {
        return Err(err(
            "site.ground_profile",
            format!(
                "{} point(s): expected at least two [x_m, z_m] points",
                points.len()
            ),
        ));
    }
    for (i, p) in points.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(err(&at(i), format!("{p:?} must be finite [x_m, z_m]")));
        }
        if i > 0 && p[0] <= points[i - 1][0] {
            return Err(err(
                &at(i),
                format!(
                    "x = {} m does not exceed the previous point's x = {} m: expected x \
                     strictly increasing",
                    p[0],
                    points[i - 1][0]
                ),
            ));
        }
    }
    let (points, names) = with_pier_points(points, site.pier_footings_m.as_deref(), arch, err)?;
    let at = |i: usize| names[i].clone();
    let ground = Ground::Profile {
        points_m: points.clone(),
    };
    let Some(deck) = deck else {
        return Ok(ground);
    };
    let path: Vec<&Node> = deck.path.iter().map(|n| &nodes[*n]).collect();
    let (west, east) = (path[0], path[path.len() - 1]);
    let last = points.len() - 1;
    if points[0][0] > west.x_m {
        return Err(err(
            &at(0),
            format!(
                "the profile starts at x = {} m, east of the deck's west end (node `{}`, x = {} \
                 m): expected it to cover the deck",
                points[0][0], west.id, west.x_m
            ),
        ));
    }
    if points[last][0] < east.x_m {
        return Err(err(
            &at(last),
            format!(
                "the profile ends at x = {} m, west of the deck's east end (node `{}`, x = {} \
                 m): expected it to cover the deck",
                points[last][0], east.id, east.x_m
            ),
        ));
    }
    // The profile point nearest x names a ground that is too high.
    let nearest = |x: f64| {
        (0..points.len())
            .min_by(|&a, &b| {
                (points[a][0] - x)
                    .abs()
                    .total_cmp(&(points[b][0] - x).abs())
            })
            .expect("at least two points")
    };
    let above = |x: f64, z: f64, what: String| {
        let g = ground.z_at_m(x);
        if g >= z {
            Err(err(
                &at(nearest(x)),
                format!(
                    "the ground at x = {x} m is z = {g} m, at or above {what} (z = {z} m): \
                     expected the ground below the deck"
                ),
            ))
        } else {
            Ok(())
        }
    };
    for n in &path {
        above(n.x_m, n.z_m, format!("deck node `{}`", n.id))?;
    }
    // Profile vertices between two deck nodes, against the deck line there.
    for p in &points {
        let k = path.partition_point(|n| n.x_m <= p[0]);
        if k == 0 || k == path.len() {
            continue;
        }
        let (a, b) = (path[k - 1], path[k]);
        let z = a.z_m + (b.z_m - a.z_m) * (p[0] - a.x_m) / (b.x_m - a.x_m);
        above(
            p[0],
            z,
            format!("the deck between nodes `{}` and `{}`", a.id, b.id),
        )?;
    }
    Ok(ground)
}

/// The profile's points with a point under each pier at its base less its footing (x order),
/// and each point's field path for errors.
fn with_pier_points(
    profile: &[[f64; 2]],
    footings: Option<&[f64]>,
    arch: Option<&RawArchBridge>,
    err: &impl Fn(&str, String) -> ConfigError,
) -> Result<(Vec<[f64; 2]>, Vec<String>), ConfigError> {
    let mut points: Vec<([f64; 2], String)> = profile
        .iter()
        .enumerate()
        .map(|(i, p)| (*p, format!("site.ground_profile[{i}]")))
        .collect();
    if let Some(footings) = footings {
        let field = "site.pier_footings_m";
        let Some(arch) = arch else {
            return Err(err(
                field,
                "the ground passes through the piers of [arch_bridge], which the file does not \
                 have: expected no pier_footings_m"
                    .into(),
            ));
        };
        let n = arch.pier_positions_m.len();
        if footings.len() != n {
            return Err(err(
                field,
                format!(
                    "has {} values but arch_bridge.pier_positions_m has {n}: give one footing \
                     per pier",
                    footings.len()
                ),
            ));
        }
        for (k, (&x, &f)) in arch.pier_positions_m.iter().zip(footings).enumerate() {
            let at = format!("{field}[{k}]");
            if !(f.is_finite() && f >= 0.0) {
                return Err(err(
                    &at,
                    format!(
                        "value {f}: expected a height >= 0 m of the pier's base above the ground"
                    ),
                ));
            }
            if let Some((_, name)) = points.iter().find(|(p, _)| p[0] == x) {
                return Err(err(
                    name,
                    format!(
                        "a point at x = {x} m, where pier {k} stands: with pier_footings_m the \
                         ground there is the pier's base less its footing; expected no profile \
                         point at a pier"
                    ),
                ));
            }
            let height = arch
                .pier_heights_m
                .as_ref()
                .map_or(arch.pier_height_m, |h| h[k]);
            points.push(([x, arch.pier_height_m - height - f], at));
        }
        points.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]));
    }
    Ok(points.into_iter().unzip())
}
