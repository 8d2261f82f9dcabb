//! The bridge side of the coupled system ([`super::coupled`]), in its own coordinates: the full
//! FE model in reduced DOFs ([`DirectBlock`]) or its first modes ([`ModalBlock`]), each with the
//! aeroelastic matrices on the left side (M r'' + (C - C_ae) r' + (K - K_ae) r = f), and the
//! rows, dots and solves a step takes of it ([`BridgeBlock`]).

use faer::Mat;

use crate::dynamics::{DynamicsError, Hht, HhtParams, LinearSystem, SystemMatrix};
use crate::kernels;
use crate::model::assembly::SparseMatrix;
use crate::model::field::SparseRow;

/// The bridge side of the coupled system, in its own coordinates (reduced DOFs or modal).
pub trait BridgeBlock {
    /// A contact or output row in the block's coordinates.
    type Row: Default + Clone;
    /// Number of coordinates.
    fn dim(&self) -> usize;
    /// The HHT stepper of the block (effective matrix factorised).
    fn hht(&self) -> &Hht<Self::Matrix>;
    /// The matrix type of the stepper.
    type Matrix: SystemMatrix;
    /// A row over reduced DOFs in block coordinates.
    fn make_row(&self, reduced: &[(usize, f64)], out: &mut Self::Row);
    /// row . x for x in block coordinates.
    fn row_dot(&self, row: &Self::Row, x: &[f64]) -> f64;
    /// [`BridgeBlock::row_dot`] of one row with several x: the same bits, possibly faster.
    fn row_dots<const L: usize>(&self, row: &Self::Row, xs: [&[f64]; L]) -> [f64; L] {
        std::array::from_fn(|l| self.row_dot(row, xs[l]))
    }
    /// [`BridgeBlock::row_dot`] of several rows with one x: the same bits, possibly faster.
    fn rows_dot<const L: usize>(&self, rows: [&Self::Row; L], x: &[f64]) -> [f64; L] {
        std::array::from_fn(|l| self.row_dot(rows[l], x))
    }
    /// y += scale row^T.
    fn row_axpy(&self, row: &Self::Row, scale: f64, y: &mut [f64]);
    /// out = A^-1 row^T (A the effective matrix), from the row over reduced DOFs.
    fn solve_row(&self, reduced: &[(usize, f64)], out: &mut [f64]);
    /// A force over reduced DOFs in block coordinates (out = T^T f).
    fn project_force(&self, reduced: &[f64], out: &mut [f64]);
}

/// A shared block (a sweep's runs at one wind speed share their modal block): the block's own
/// operations.
impl<T: BridgeBlock> BridgeBlock for std::sync::Arc<T> {
    type Row = T::Row;
    type Matrix = T::Matrix;

    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn hht(&self) -> &Hht<T::Matrix> {
        (**self).hht()
    }
    fn make_row(&self, reduced: &[(usize, f64)], out: &mut T::Row) {
        (**self).make_row(reduced, out)
    }
    fn row_dot(&self, row: &T::Row, x: &[f64]) -> f64 {
        (**self).row_dot(row, x)
    }
    fn row_dots<const L: usize>(&self, row: &T::Row, xs: [&[f64]; L]) -> [f64; L] {
        (**self).row_dots(row, xs)
    }
    fn rows_dot<const L: usize>(&self, rows: [&T::Row; L], x: &[f64]) -> [f64; L] {
        (**self).rows_dot(rows, x)
    }
    fn row_axpy(&self, row: &T::Row, scale: f64, y: &mut [f64]) {
        (**self).row_axpy(row, scale, y)
    }
    fn solve_row(&self, reduced: &[(usize, f64)], out: &mut [f64]) {
        (**self).solve_row(reduced, out)
    }
    fn project_force(&self, reduced: &[f64], out: &mut [f64]) {
        (**self).project_force(reduced, out)
    }
}

/// The full finite-element bridge: block coordinates are the reduced DOFs.
pub struct DirectBlock {
    hht: Hht<SparseMatrix>,
    /// For every reduced DOF, its column in `influence` (usize::MAX: none).
    column_of: Vec<usize>,
    /// A^-1 e_j for the DOFs contacts can touch (n x m, column-major).
    influence: Mat<f64>,
}

/// Combines sparse matrices of the same size.
fn combine(terms: &[(f64, &SparseMatrix)]) -> SparseMatrix {
    SparseMatrix::linear_combination(terms)
}

impl DirectBlock {
    /// M r'' + (C - C_ae) r' + (K - K_ae) r = f; `contact_dofs`: every reduced DOF a contact row
    /// may contain (their influence columns are computed once here).
    pub fn new(
        mass: &SparseMatrix,
        damping: &SparseMatrix,
        stiffness: &SparseMatrix,
        contact_dofs: &[usize],
        params: HhtParams,
    ) -> Result<DirectBlock, DynamicsError> {
        let n = mass.nrows();
        let system = LinearSystem::new(mass.clone(), damping.clone(), stiffness.clone())?;
        let hht = Hht::new(system, params)?;
        let mut column_of = vec![usize::MAX; n];
        let mut influence = Mat::zeros(n, contact_dofs.len());
        for (k, &j) in contact_dofs.iter().enumerate() {
            column_of[j] = k;
            influence[(j, k)] = 1.0;
        }
        hht.factor().solve_columns_in_place(&mut influence);
        Ok(DirectBlock {
            hht,
            column_of,
            influence,
        })
    }

    /// The matrices of the direct block from the model's M, K, a Rayleigh damping a M + b K and
    /// the aeroelastic C_ae, K_ae (when there is wind).
    pub fn matrices(
        mass: &SparseMatrix,
        stiffness: &SparseMatrix,
        rayleigh: (f64, f64),
        aeroelastic: Option<(&SparseMatrix, &SparseMatrix)>,
    ) -> (SparseMatrix, SparseMatrix) {
        let (a, b) = rayleigh;
        match aeroelastic {
            Some((c_ae, k_ae)) => (
                combine(&[(a, mass), (b, stiffness), (-1.0, c_ae)]),
                combine(&[(1.0, stiffness), (-1.0, k_ae)]),
            ),
            None => (combine(&[(a, mass), (b, stiffness)]), stiffness.clone()),
        }
    }
}

impl BridgeBlock for DirectBlock {
    type Row = SparseRow;
    type Matrix = SparseMatrix;

    fn dim(&self) -> usize {
        self.column_of.len()
    }

    fn hht(&self) -> &Hht<SparseMatrix> {
        &self.hht
    }

    fn make_row(&self, reduced: &[(usize, f64)], out: &mut SparseRow) {
        out.clear();
        out.extend_from_slice(reduced);
    }

    fn row_dot(&self, row: &SparseRow, x: &[f64]) -> f64 {
        row.iter().map(|(i, c)| c * x[*i]).sum()
    }

    fn row_axpy(&self, row: &SparseRow, scale: f64, y: &mut [f64]) {
        for (i, c) in row {
            y[*i] += scale * c;
        }
    }

    fn solve_row(&self, reduced: &[(usize, f64)], out: &mut [f64]) {
        out.fill(0.0);
        let mut missing: Vec<(usize, f64)> = Vec::new();
        for &(j, c) in reduced {
            match self.column_of[j] {
                usize::MAX => missing.push((j, c)),
                k => {
                    for (o, z) in out.iter_mut().zip(self.influence.col_as_slice(k)) {
                        *o += c * z;
                    }
                }
            }
        }
        if !missing.is_empty() {
            // A DOF outside the precomputed set: one solve (correct, slower).
            let n = out.len();
            let mut rhs = vec![0.0; n];
            for (j, c) in missing {
                rhs[j] += c;
            }
            let mut scratch = vec![0.0; n];
            self.hht.factor().solve_in_place(&mut rhs, &mut scratch);
            for (o, z) in out.iter_mut().zip(&rhs) {
                *o += z;
            }
        }
    }

    fn project_force(&self, reduced: &[f64], out: &mut [f64]) {
        out.copy_from_slice(reduced);
    }
}

/// The bridge in modal coordinates q = Phi eta (mass-normalised modes): I eta'' + C_m eta' +
/// K_m eta = Phi^T f with C_m = Phi^T (C - C_ae) Phi, K_m = Phi^T (K - K_ae) Phi (coupled by the
/// aeroelastic terms, not diagonal).
pub struct ModalBlock {
    hht: Hht<Mat<f64>>,
    /// Phi^T (modes x reduced DOFs): column j is the row of Phi for DOF j.
    phi_t: Mat<f64>,
    /// A^-1 Phi^T, same layout.
    inverse_phi_t: Mat<f64>,
}

impl ModalBlock {
    /// From the modes (columns of `shapes`, mass-normalised, eigenvalues omega^2), the Rayleigh
    /// coefficients and the aeroelastic matrices over reduced DOFs.
    pub fn new(
        shapes: &Mat<f64>,
        eigenvalues: &[f64],
        rayleigh: (f64, f64),
        aeroelastic: Option<(&SparseMatrix, &SparseMatrix)>,
        params: HhtParams,
    ) -> Result<ModalBlock, DynamicsError> {
        let (n, m) = (shapes.nrows(), shapes.ncols());
        let (a, b) = rayleigh;
        let mut damping = Mat::from_fn(
            m,
            m,
            |i, j| {
                if i == j { a + b * eigenvalues[i] } else { 0.0 }
            },
        );
        let mut stiffness = Mat::from_fn(m, m, |i, j| if i == j { eigenvalues[i] } else { 0.0 });
        if let Some((c_ae, k_ae)) = aeroelastic {
            for (target, matrix) in [(&mut damping, c_ae), (&mut stiffness, k_ae)] {
                // target -= Phi^T X Phi, column by column of X Phi.
                let mut column = vec![0.0; n];
                for j in 0..m {
                    column.fill(0.0);
                    matrix.mul_add(shapes.col_as_slice(j), 1.0, &mut column);
                    for i in 0..m {
                        let v: f64 = shapes
                            .col_as_slice(i)
                            .iter()
                            .zip(&column)
                            .map(|(p, c)| p * c)
                            .sum();
                        target[(i, j)] -= v;
                    }
                }
            }
        }
        let identity = Mat::from_fn(m, m, |i, j| if i == j { 1.0 } else { 0.0 });
        let hht = Hht::new(LinearSystem::new(identity, damping, stiffness)?, params)?;
        let phi_t = shapes.transpose().to_owned();
        let mut inverse_phi_t = phi_t.clone();
        hht.factor().solve_columns_in_place(&mut inverse_phi_t);
        Ok(ModalBlock {
            hht,
            phi_t,
            inverse_phi_t,
        })
    }

    /// The physical value q = Phi eta of a row over reduced DOFs: row . (Phi eta).
    pub fn modes(&self) -> usize {
        self.phi_t.nrows()
    }
}

impl BridgeBlock for ModalBlock {
    type Row = Vec<f64>;
    type Matrix = Mat<f64>;

    fn dim(&self) -> usize {
        self.phi_t.nrows()
    }

    fn hht(&self) -> &Hht<Mat<f64>> {
        &self.hht
    }

    /// The zero row (no reduced DOFs: a contact on an approach platform) is held empty. Every
    /// dot product of the kernels reads it as the dense zeros would give, +0.0, at no cost.
    fn make_row(&self, reduced: &[(usize, f64)], out: &mut Vec<f64>) {
        out.clear();
        if reduced.is_empty() {
            return;
        }
        out.resize(self.dim(), 0.0);
        kernels::combine(out, reduced.len(), |k| {
            let (j, c) = reduced[k];
            Some((c, self.phi_t.col_as_slice(j)))
        });
    }

    fn row_dot(&self, row: &Vec<f64>, x: &[f64]) -> f64 {
        // Four accumulators in a fixed order: vectorised, the same bytes everywhere.
        kernels::dot(row, x)
    }

    fn row_dots<const L: usize>(&self, row: &Vec<f64>, xs: [&[f64]; L]) -> [f64; L] {
        kernels::dots(row, xs)
    }

    fn rows_dot<const L: usize>(&self, rows: [&Vec<f64>; L], x: &[f64]) -> [f64; L] {
        kernels::dots(x, rows.map(|r| &r[..]))
    }

    fn row_axpy(&self, row: &Vec<f64>, scale: f64, y: &mut [f64]) {
        if row.is_empty() {
            // The zero row: the additions of its products, as the dense zeros would make them
            // (they turn a -0.0 into +0.0).
            y.iter_mut().for_each(|v| *v += scale * 0.0);
            return;
        }
        kernels::axpy(y, scale, row);
    }

    fn solve_row(&self, reduced: &[(usize, f64)], out: &mut [f64]) {
        kernels::combine(out, reduced.len(), |k| {
            let (j, c) = reduced[k];
            Some((c, self.inverse_phi_t.col_as_slice(j)))
        });
    }

    fn project_force(&self, reduced: &[f64], out: &mut [f64]) {
        kernels::combine_nonzero(out, reduced, |j| self.phi_t.col_as_slice(j));
    }
}
