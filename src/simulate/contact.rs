//! The deck surface under a moving point: which deck member is under station x, and the rows
//! (over reduced DOFs) of the vertical and lateral displacement of a point of the deck surface at
//! a transverse offset, with their derivatives along x (for the convective terms V dw/dx).
//!
//! The deck is the bridge's `deck.path` (nodes in order of increasing x); a point rigidly
//! attached to the cross-section at offset e across (+y) moves vertically by u_z + theta_x e and
//! laterally by u_y (the surface is taken at the deck axis' height). Outside the path's x range
//! the road is the rigid approach platform: no rows.

use crate::model::assembly::FeModel;
use crate::model::bridge::Bridge;
use crate::model::field::{SparseRow, SurfaceField, reduce_row_into, surface_field};

/// One deck member between consecutive path nodes.
#[derive(Clone, Debug)]
struct Segment {
    member: usize,
    x_start_m: f64,
    x_end_m: f64,
    /// The member runs from the segment's east node to its west node.
    reversed: bool,
}

/// The deck line.
#[derive(Clone, Debug)]
pub struct DeckLine {
    segments: Vec<Segment>,
}

/// The deck at one station: its member and the field there, shared by the points across.
#[derive(Clone, Debug)]
pub struct DeckSection {
    member: usize,
    field: SurfaceField,
    /// d(arc)/dx: the arc runs from the member's node i to its node j.
    arc_per_x: f64,
}

/// Where [`DeckSection::point_into`] writes a point's rows (their memory reused).
pub struct DeckPointRows<'a> {
    pub vertical: &'a mut SparseRow,
    pub lateral: &'a mut SparseRow,
    pub vertical_slope: &'a mut SparseRow,
    pub lateral_slope: &'a mut SparseRow,
}

/// Rows of a deck-surface point: vertical and lateral displacement and their d/dx.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DeckPoint {
    pub vertical: SparseRow,
    pub lateral: SparseRow,
    pub vertical_slope: SparseRow,
    pub lateral_slope: SparseRow,
}

impl DeckLine {
    /// The deck line of a bridge; errors name what is missing.
    pub fn new(bridge: &Bridge) -> Result<DeckLine, String> {
        let deck = bridge
            .deck
            .as_ref()
            .ok_or("the bridge has no [deck]: a vehicle needs a deck path")?;
        let mut segments = Vec::with_capacity(deck.path.len().saturating_sub(1));
        for pair in deck.path.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let (xa, xb) = (bridge.nodes[a].x_m, bridge.nodes[b].x_m);
            if xb <= xa {
                return Err(format!(
                    "the deck path must run towards +x: node `{}` (x = {xb} m) follows `{}` (x = {xa} m)",
                    bridge.nodes[b].id, bridge.nodes[a].id
                ));
            }
            let member = bridge
                .members
                .iter()
                .position(|m| m.nodes == [a, b] || m.nodes == [b, a])
                .ok_or_else(|| {
                    format!(
                        "no member joins the consecutive deck path nodes `{}` and `{}`",
                        bridge.nodes[a].id, bridge.nodes[b].id
                    )
                })?;
            segments.push(Segment {
                member,
                x_start_m: xa,
                x_end_m: xb,
                reversed: bridge.members[member].nodes[0] == b,
            });
        }
        if segments.is_empty() {
            return Err("the deck path has fewer than two nodes".into());
        }
        Ok(DeckLine { segments })
    }

    /// The x range of the deck, m.
    pub fn x_range_m(&self) -> (f64, f64) {
        (
            self.segments[0].x_start_m,
            self.segments[self.segments.len() - 1].x_end_m,
        )
    }

    /// The deck at station `x_m`, or `None` on the platforms.
    pub fn section(&self, bridge: &Bridge, x_m: f64) -> Option<DeckSection> {
        let (x0, x1) = self.x_range_m();
        if !(x0..=x1).contains(&x_m) {
            return None;
        }
        let k = self
            .segments
            .partition_point(|s| s.x_end_m < x_m)
            .min(self.segments.len() - 1);
        let seg = &self.segments[k];
        let t = (x_m - seg.x_start_m) / (seg.x_end_m - seg.x_start_m);
        let member = &bridge.members[seg.member];
        let (s, sign) = if seg.reversed {
            (1.0 - t, -1.0)
        } else {
            (t, 1.0)
        };
        Some(DeckSection {
            member: seg.member,
            field: surface_field(&member.axes, s),
            // d/dx = (d/d arc) (d arc / dx).
            arc_per_x: sign * member.axes.length_m / (seg.x_end_m - seg.x_start_m),
        })
    }

    /// The rows of the deck-surface points at station `x_m` and transverse offsets `offsets_m`
    /// (one [`DeckPoint`] each), or `None` on the platforms.
    pub fn points(
        &self,
        bridge: &Bridge,
        model: &FeModel,
        x_m: f64,
        offsets_m: &[f64],
    ) -> Option<Vec<DeckPoint>> {
        let section = self.section(bridge, x_m)?;
        Some(
            offsets_m
                .iter()
                .map(|e| {
                    let mut p = DeckPoint::default();
                    section.point_into(
                        bridge,
                        model,
                        *e,
                        DeckPointRows {
                            vertical: &mut p.vertical,
                            lateral: &mut p.lateral,
                            vertical_slope: &mut p.vertical_slope,
                            lateral_slope: &mut p.lateral_slope,
                        },
                    );
                    p
                })
                .collect(),
        )
    }

    /// Every reduced DOF a deck point can involve (for precomputed influence columns).
    pub fn dofs(&self, bridge: &Bridge, model: &FeModel) -> Vec<usize> {
        let mut out: Vec<usize> = Vec::new();
        for seg in &self.segments {
            for n in bridge.members[seg.member].nodes {
                for d in 0..6 {
                    out.extend(model.dof_map[6 * n + d].iter().map(|(r, _)| *r));
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }
}

impl DeckSection {
    /// The rows of the deck-surface point at `offset_m` across into `out`.
    pub fn point_into(&self, bridge: &Bridge, model: &FeModel, offset_m: f64, out: DeckPointRows) {
        let [vertical, lateral, vertical_slope, lateral_slope] = self.field.point(offset_m);
        let reduce = |row: [f64; 12], out: &mut SparseRow| {
            reduce_row_into(bridge, model, self.member, row, out);
        };
        let per_x = |row: [f64; 12]| row.map(|c| c * self.arc_per_x);
        reduce(vertical, out.vertical);
        reduce(lateral, out.lateral);
        reduce(per_x(vertical_slope), out.vertical_slope);
        reduce(per_x(lateral_slope), out.lateral_slope);
    }
}
