//! Mode kinds (lateral, vertical, torsional, longitudinal, mixed) and effective modal masses.
//!
//! Kind: from the deck's motion in the mode (all nodes when the bridge has no deck): the shares
//! of sum(u_x^2), sum(u_y^2), sum(u_z^2) and sum((b r_x)^2) over the deck nodes, b the deck's half
//! width (the vertical motion of the deck edge due to torsion). The largest share names the kind
//! when it is at least [`KIND_SHARE`]; otherwise the mode is mixed.
//!
//! Effective modal mass in direction d: (phi^T M r_d)^2 for a mass-normalised phi, with r_d the
//! rigid-body motion of the free DOFs (unit translation, or unit rotation about a global axis
//! through the centroid of the nodes); the fraction divides by r_d^T M r_d (the mass that moves,
//! supports excluded).

use faer::{Accum, Mat, Par};
use nalgebra::Vector3;
use serde::Serialize;

use super::assembly::FeModel;
use super::bridge::Bridge;
use super::modal::Modes;

/// The share of one direction above which a mode is named after it.
pub const KIND_SHARE: f64 = 0.6;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeKind {
    Lateral,
    Vertical,
    Torsional,
    Longitudinal,
    Mixed,
}

impl ModeKind {
    pub fn as_str(&self) -> &'static str {
        match self {
            ModeKind::Lateral => "lateral",
            ModeKind::Vertical => "vertical",
            ModeKind::Torsional => "torsional",
            ModeKind::Longitudinal => "longitudinal",
            ModeKind::Mixed => "mixed",
        }
    }

    pub fn parse(text: &str) -> Option<ModeKind> {
        [
            ModeKind::Lateral,
            ModeKind::Vertical,
            ModeKind::Torsional,
            ModeKind::Longitudinal,
            ModeKind::Mixed,
        ]
        .into_iter()
        .find(|k| k.as_str() == text)
    }
}

/// Effective mass fractions per direction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MassFractions {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub rx: f64,
    pub ry: f64,
    pub rz: f64,
}

/// One mode, described.
#[derive(Clone, Debug, Serialize)]
pub struct ModeSummary {
    pub index: usize,
    pub frequency_hz: f64,
    pub kind: ModeKind,
    pub effective_mass_fraction: MassFractions,
}

/// Kinds and effective masses of computed modes.
pub fn summarize(bridge: &Bridge, model: &FeModel, modes: &Modes) -> Vec<ModeSummary> {
    let n = model.dof_count();
    let centroid = model.positions.iter().fold(Vector3::zeros(), |a, p| a + p)
        / model.positions.len().max(1) as f64;
    // Rigid-body influence vectors of the reduced DOFs.
    let mut r = Mat::<f64>::zeros(n, 6);
    for (i, (node, dof)) in model.reduced_dofs.iter().enumerate() {
        let d = model.positions[*node] - centroid;
        for dir in 0..3 {
            if *dof == dir {
                r[(i, dir)] = 1.0;
            }
        }
        // Rotation w about global axis a: u = w x d, theta = w.
        for axis in 0..3 {
            let mut w = Vector3::zeros();
            w[axis] = 1.0;
            let u = w.cross(&d);
            r[(i, 3 + axis)] = if *dof < 3 {
                u[*dof]
            } else if *dof - 3 == axis {
                1.0
            } else {
                0.0
            };
        }
    }
    let mut mr = Mat::<f64>::zeros(n, 6);
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        mr.as_mut(),
        Accum::Replace,
        model.mass.as_ref(),
        r.as_ref(),
        1.0,
        Par::Seq,
    );
    let total: Vec<f64> = (0..6)
        .map(|d| (0..n).map(|i| r[(i, d)] * mr[(i, d)]).sum())
        .collect();
    let gamma = modes.shapes.transpose() * &mr;

    let deck_nodes: Vec<usize> = match &bridge.deck {
        Some(deck) => deck.path.clone(),
        None => (0..bridge.nodes.len()).collect(),
    };
    let half_width = bridge.deck.as_ref().map_or(1.0, |d| d.half_width_m);
    let freqs = modes.frequencies_hz();
    (0..modes.eigenvalues.len())
        .map(|k| {
            let full = model.expand(&(0..n).map(|i| modes.shapes[(i, k)]).collect::<Vec<_>>());
            let mut share = [0.0f64; 4]; // x, y, z, torsion
            for node in &deck_nodes {
                let u = &full[6 * node..6 * node + 6];
                share[0] += u[0] * u[0];
                share[1] += u[1] * u[1];
                share[2] += u[2] * u[2];
                share[3] += (half_width * u[3]).powi(2);
            }
            let sum: f64 = share.iter().sum();
            let (best, value) =
                share.iter().enumerate().fold(
                    (0, 0.0),
                    |acc, (i, v)| if *v > acc.1 { (i, *v) } else { acc },
                );
            let kind = if sum > 0.0 && value / sum >= KIND_SHARE {
                [
                    ModeKind::Longitudinal,
                    ModeKind::Lateral,
                    ModeKind::Vertical,
                    ModeKind::Torsional,
                ][best]
            } else {
                ModeKind::Mixed
            };
            let fraction = |d: usize| {
                if total[d] > 0.0 {
                    gamma[(k, d)].powi(2) / total[d]
                } else {
                    0.0
                }
            };
            ModeSummary {
                index: k + 1,
                frequency_hz: freqs[k],
                kind,
                effective_mass_fraction: MassFractions {
                    x: fraction(0),
                    y: fraction(1),
                    z: fraction(2),
                    rx: fraction(3),
                    ry: fraction(4),
                    rz: fraction(5),
                },
            }
        })
        .collect()
}
