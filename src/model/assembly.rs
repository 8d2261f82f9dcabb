//! Sparse assembly of the stiffness and mass matrices in reduced coordinates.
//!
//! Supports remove DOFs; rigid links are eliminated exactly (master-slave): a slave node's
//! displacement is u_s = u_m + theta_m x (x_s - x_m), theta_s = theta_m, so the slave's DOFs are
//! linear combinations of its master's. Each full DOF (node * 6 + dof) maps to a short list of
//! (reduced index, coefficient); element matrices are scattered through that map, which is
//! K_red = T^T K T without ever forming T.

use faer::sparse::{SparseColMat, Triplet};
use nalgebra::Vector3;

use super::bridge::{Bridge, DOF_NAMES};
use super::element::{Mat12, global_matrices};

/// A sparse symmetric matrix (both triangles stored).
pub type SparseMatrix = SparseColMat<usize, f64>;

/// The finite-element model in reduced coordinates.
#[derive(Clone, Debug)]
pub struct FeModel {
    /// Number of nodes.
    pub node_count: usize,
    /// For every full DOF (node * 6 + dof), its expression in reduced DOFs.
    pub dof_map: Vec<Vec<(usize, f64)>>,
    /// For every reduced DOF, the (node, dof) it is.
    pub reduced_dofs: Vec<(usize, usize)>,
    pub stiffness: SparseMatrix,
    pub mass: SparseMatrix,
    /// Node positions (for rigid-body influence vectors).
    pub positions: Vec<Vector3<f64>>,
}

impl FeModel {
    /// Number of reduced DOFs.
    pub fn dof_count(&self) -> usize {
        self.reduced_dofs.len()
    }

    /// Expands a reduced vector to all node DOFs (fixed DOFs are zero).
    pub fn expand(&self, reduced: &[f64]) -> Vec<f64> {
        self.dof_map
            .iter()
            .map(|combo| combo.iter().map(|(r, c)| c * reduced[*r]).sum())
            .collect()
    }

    /// A human name of a reduced DOF, e.g. `deck_12.uy`.
    pub fn dof_name(&self, bridge: &Bridge, reduced: usize) -> String {
        let (node, dof) = self.reduced_dofs[reduced];
        format!("{}.{}", bridge.nodes[node].id, DOF_NAMES[dof])
    }
}

/// Assembles the model of a validated bridge.
pub fn assemble(bridge: &Bridge) -> FeModel {
    let n = bridge.nodes.len();
    let positions: Vec<Vector3<f64>> = bridge.nodes.iter().map(|n| n.position()).collect();
    let mut master_of = vec![None; n];
    for link in &bridge.rigid_links {
        for s in &link.slaves {
            master_of[*s] = Some(link.master);
        }
    }
    // Reduced numbering: free DOFs of nodes that are not slaves, node by node.
    let mut reduced_dofs = Vec::new();
    let mut own = vec![None; 6 * n];
    for node in 0..n {
        if master_of[node].is_some() {
            continue;
        }
        for dof in 0..6 {
            if !bridge.fixed[node][dof] {
                own[6 * node + dof] = Some(reduced_dofs.len());
                reduced_dofs.push((node, dof));
            }
        }
    }
    let mut dof_map = vec![Vec::new(); 6 * n];
    for node in 0..n {
        match master_of[node] {
            None => {
                for dof in 0..6 {
                    if let Some(r) = own[6 * node + dof] {
                        dof_map[6 * node + dof].push((r, 1.0));
                    }
                }
            }
            Some(m) => {
                let d = positions[node] - positions[m];
                let master = |dof: usize| own[6 * m + dof];
                // u_s = u_m + theta_m x d.
                let rows: [[(usize, f64); 3]; 3] = [
                    [(0, 1.0), (4, d.z), (5, -d.y)],
                    [(1, 1.0), (5, d.x), (3, -d.z)],
                    [(2, 1.0), (3, d.y), (4, -d.x)],
                ];
                for (k, row) in rows.iter().enumerate() {
                    for (dof, c) in row {
                        if let (Some(r), true) = (master(*dof), *c != 0.0) {
                            dof_map[6 * node + k].push((r, *c));
                        }
                    }
                }
                for k in 3..6 {
                    if let Some(r) = master(k) {
                        dof_map[6 * node + k].push((r, 1.0));
                    }
                }
            }
        }
    }

    let mut k_triplets = Vec::new();
    let mut m_triplets = Vec::new();
    for member in &bridge.members {
        let (ke, me) = global_matrices(&member.properties, &member.axes);
        let full: [usize; 12] = std::array::from_fn(|i| 6 * member.nodes[i / 6] + i % 6);
        scatter(&mut k_triplets, &dof_map, &full, &ke);
        scatter(&mut m_triplets, &dof_map, &full, &me);
    }
    for spring in &bridge.springs {
        for dof in 0..6 {
            let k = spring.stiffness[dof];
            if k == 0.0 {
                continue;
            }
            let a = 6 * spring.node + dof;
            match spring.to_node {
                None => scatter_pair(&mut k_triplets, &dof_map, a, a, k),
                Some(other) => {
                    let b = 6 * other + dof;
                    scatter_pair(&mut k_triplets, &dof_map, a, a, k);
                    scatter_pair(&mut k_triplets, &dof_map, b, b, k);
                    scatter_pair(&mut k_triplets, &dof_map, a, b, -k);
                    scatter_pair(&mut k_triplets, &dof_map, b, a, -k);
                }
            }
        }
    }
    for mass in &bridge.masses {
        for dof in 0..3 {
            let a = 6 * mass.node + dof;
            scatter_pair(&mut m_triplets, &dof_map, a, a, mass.mass_kg);
            let inertia = mass.rotary_inertia_kgm2[dof];
            if inertia > 0.0 {
                let a = 6 * mass.node + 3 + dof;
                scatter_pair(&mut m_triplets, &dof_map, a, a, inertia);
            }
        }
    }
    let size = reduced_dofs.len();
    let stiffness = SparseMatrix::try_new_from_triplets(size, size, &k_triplets)
        .expect("triplet indices are in range by construction");
    let mass = SparseMatrix::try_new_from_triplets(size, size, &m_triplets)
        .expect("triplet indices are in range by construction");
    FeModel {
        node_count: n,
        dof_map,
        reduced_dofs,
        stiffness,
        mass,
        positions,
    }
}

fn scatter(
    out: &mut Vec<Triplet<usize, usize, f64>>,
    map: &[Vec<(usize, f64)>],
    full: &[usize; 12],
    matrix: &Mat12,
) {
    for (i, a) in full.iter().enumerate() {
        for (j, b) in full.iter().enumerate() {
            let v = matrix[(i, j)];
            if v != 0.0 {
                scatter_pair(out, map, *a, *b, v);
            }
        }
    }
}

fn scatter_pair(
    out: &mut Vec<Triplet<usize, usize, f64>>,
    map: &[Vec<(usize, f64)>],
    a: usize,
    b: usize,
    value: f64,
) {
    for (ra, ca) in &map[a] {
        for (rb, cb) in &map[b] {
            out.push(Triplet::new(*ra, *rb, ca * cb * value));
        }
    }
}
