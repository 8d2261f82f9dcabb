//! Loads on members: a point force anywhere on a member, as the consistent nodal forces of the
//! element's own shape functions (linear axial, cubic Hermite transverse), in reduced DOFs.
//!
//! For an Euler-Bernoulli member these nodal forces give the exact nodal displacements of the
//! static point load; they are what a moving wheel puts on the deck.

use nalgebra::{SVector, Vector3};

use super::assembly::FeModel;
use super::bridge::Bridge;

/// The consistent nodal forces of a force `force_n` (global components, N) applied on the axis of
/// member `member` at the fraction `s` (0 at node i, 1 at node j) of its length, as
/// (reduced DOF, force) pairs. Forces on fixed DOFs are dropped (reactions).
pub fn point_force_on_member(
    bridge: &Bridge,
    model: &FeModel,
    member: usize,
    s: f64,
    force_n: [f64; 3],
) -> Vec<(usize, f64)> {
    let m = &bridge.members[member];
    let axes = &m.axes;
    let l = axes.length_m;
    let f = Vector3::new(force_n[0], force_n[1], force_n[2]);
    let local = [
        axes.axes[0].dot(&f),
        axes.axes[1].dot(&f),
        axes.axes[2].dot(&f),
    ];
    let s = s.clamp(0.0, 1.0);
    // Hermite shape functions for a transverse displacement and the end slopes.
    let h1 = 1.0 - 3.0 * s * s + 2.0 * s * s * s;
    let h2 = l * (s - 2.0 * s * s + s * s * s);
    let h3 = 3.0 * s * s - 2.0 * s * s * s;
    let h4 = l * (-s * s + s * s * s);
    let mut fl = SVector::<f64, 12>::zeros();
    // Axial.
    fl[0] = (1.0 - s) * local[0];
    fl[6] = s * local[0];
    // Local y (v, theta_z = +dv/dx).
    fl[1] = h1 * local[1];
    fl[5] = h2 * local[1];
    fl[7] = h3 * local[1];
    fl[11] = h4 * local[1];
    // Local z (w, theta_y = -dw/dx).
    fl[2] = h1 * local[2];
    fl[4] = -h2 * local[2];
    fl[8] = h3 * local[2];
    fl[10] = -h4 * local[2];
    let fg = axes.transformation().transpose() * fl;
    let mut out: Vec<(usize, f64)> = Vec::new();
    for (k, value) in fg.iter().enumerate() {
        if *value == 0.0 {
            continue;
        }
        let full = 6 * m.nodes[k / 6] + k % 6;
        for (r, c) in &model.dof_map[full] {
            match out.iter_mut().find(|(i, _)| i == r) {
                Some(entry) => entry.1 += c * value,
                None => out.push((*r, c * value)),
            }
        }
    }
    out
}
