//! The matrices of a linear system M a + C v + K u = f: dense (small systems: the truck, modal
//! coordinates) or sparse (the full finite-element model), behind one trait so the integrator is
//! written once.
//!
//! What the integrator needs from a matrix: its size, a product accumulated into a vector, a
//! linear combination with matrices of the same kind (the effective matrix
//! M + c1 C + c2 K), a symmetry test and a factorisation. Factorisations:
//! - dense: the explicit inverse, computed once from a Cholesky (symmetric positive definite) or
//!   a partial-pivoting LU factorisation; a solve is then one n x n product, the cheapest for the
//!   n <= a few hundred of the dense use cases, and it is what a Woodbury update wants;
//! - sparse: faer's supernodal Cholesky when symmetric positive definite, else its sparse LU.

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::sparse::linalg::solvers::{Llt, Lu, SymbolicLlt, SymbolicLu};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, Mat, MatMut, Par, Side};

use super::DynamicsError;

/// A sparse matrix (both triangles stored when symmetric), the type of [`crate::model::FeModel`].
pub type SparseMatrix = SparseColMat<usize, f64>;

/// Relative tolerance of the symmetry test: |a_ij - a_ji| <= tol * max |a|.
pub const SYMMETRY_TOLERANCE: f64 = 1e-12;

/// How the effective matrix was factorised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FactorKind {
    /// Symmetric positive definite: Cholesky.
    Cholesky,
    /// General: LU with pivoting.
    Lu,
}

/// A factorised square matrix: solves A x = b.
pub enum Factor {
    /// Dense: the explicit inverse (column-major).
    DenseInverse { inverse: Mat<f64>, kind: FactorKind },
    /// Sparse Cholesky.
    SparseCholesky(Box<Llt<usize, f64>>),
    /// Sparse LU.
    SparseLu(Box<Lu<usize, f64>>),
}

impl std::fmt::Debug for Factor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Factor({:?})", self.kind())
    }
}

impl Factor {
    /// Which factorisation this is.
    pub fn kind(&self) -> FactorKind {
        match self {
            Factor::DenseInverse { kind, .. } => *kind,
            Factor::SparseCholesky(_) => FactorKind::Cholesky,
            Factor::SparseLu(_) => FactorKind::Lu,
        }
    }

    /// Overwrites `x` (holding b) with the solution of A x = b. `scratch` must have the same
    /// length (used by the dense path; the sparse solvers work in place).
    pub fn solve_in_place(&self, x: &mut [f64], scratch: &mut [f64]) {
        let n = x.len();
        match self {
            Factor::DenseInverse { inverse, .. } => {
                scratch.copy_from_slice(x);
                crate::kernels::combine_nonzero(x, scratch, |j| inverse.col_as_slice(j));
            }
            Factor::SparseCholesky(llt) => {
                llt.solve_in_place(MatMut::from_column_major_slice_mut(x, n, 1));
            }
            Factor::SparseLu(lu) => {
                lu.solve_in_place(MatMut::from_column_major_slice_mut(x, n, 1));
            }
        }
    }

    /// Solves for several right-hand sides at once (the columns of `rhs`), e.g. the influence
    /// columns A^-1 B of a few contact DOFs for a Schur complement or Woodbury update.
    pub fn solve_columns_in_place(&self, rhs: &mut Mat<f64>) {
        match self {
            Factor::DenseInverse { inverse, .. } => {
                let mut out = Mat::zeros(rhs.nrows(), rhs.ncols());
                faer::linalg::matmul::matmul(
                    out.as_mut(),
                    Accum::Replace,
                    inverse.as_ref(),
                    rhs.as_ref(),
                    1.0,
                    Par::Seq,
                );
                *rhs = out;
            }
            Factor::SparseCholesky(llt) => llt.solve_in_place(rhs.as_mut()),
            Factor::SparseLu(lu) => lu.solve_in_place(rhs.as_mut()),
        }
    }
}

/// A matrix the integrator can use.
pub trait SystemMatrix: Sized {
    /// Number of rows (= columns).
    fn dim(&self) -> usize;
    /// Number of columns (checked square on construction of a system).
    fn cols(&self) -> usize;
    /// out += scale * A x.
    fn mul_add(&self, x: &[f64], scale: f64, out: &mut [f64]);
    /// sum_i c_i A_i (all the same shape).
    fn linear_combination(terms: &[(f64, &Self)]) -> Self;
    /// Whether A = A^T within [`SYMMETRY_TOLERANCE`].
    fn is_symmetric(&self) -> bool;
    /// Factorises A: Cholesky when `symmetric` and positive definite, else LU.
    fn factor(&self, symmetric: bool) -> Result<Factor, DynamicsError>;
}

impl SystemMatrix for Mat<f64> {
    fn dim(&self) -> usize {
        self.nrows()
    }

    fn cols(&self) -> usize {
        self.ncols()
    }

    fn mul_add(&self, x: &[f64], scale: f64, out: &mut [f64]) {
        // faer's matrix-vector kernel (SIMD, sequential: the same bytes on every machine run).
        let n = out.len();
        faer::linalg::matmul::matmul(
            MatMut::from_column_major_slice_mut(out, n, 1),
            Accum::Add,
            self.as_ref(),
            faer::MatRef::from_column_major_slice(x, x.len(), 1),
            scale,
            Par::Seq,
        );
    }

    fn linear_combination(terms: &[(f64, &Self)]) -> Self {
        let (n, m) = (terms[0].1.nrows(), terms[0].1.ncols());
        Mat::from_fn(n, m, |i, j| terms.iter().map(|(c, a)| c * a[(i, j)]).sum())
    }

    fn is_symmetric(&self) -> bool {
        let n = self.nrows();
        let scale = max_abs(self.col_iter().flat_map(|c| c.iter().copied()));
        (0..n).all(|j| {
            (0..j).all(|i| (self[(i, j)] - self[(j, i)]).abs() <= SYMMETRY_TOLERANCE * scale)
        })
    }

    fn factor(&self, symmetric: bool) -> Result<Factor, DynamicsError> {
        let n = self.nrows();
        let mut inverse = Mat::<f64>::identity(n, n);
        let kind = match symmetric.then(|| self.llt(Side::Lower)) {
            Some(Ok(llt)) => {
                llt.solve_in_place(inverse.as_mut());
                FactorKind::Cholesky
            }
            _ => {
                let lu = self.partial_piv_lu();
                inverse = lu.inverse();
                FactorKind::Lu
            }
        };
        if inverse
            .col_iter()
            .flat_map(|c| c.iter().copied())
            .any(|v| !v.is_finite())
        {
            return Err(DynamicsError::Singular(format!(
                "the {n} x {n} effective matrix is singular (its inverse is not finite)"
            )));
        }
        Ok(Factor::DenseInverse { inverse, kind })
    }
}

impl SystemMatrix for SparseMatrix {
    fn dim(&self) -> usize {
        self.nrows()
    }

    fn cols(&self) -> usize {
        self.ncols()
    }

    fn mul_add(&self, x: &[f64], scale: f64, out: &mut [f64]) {
        for (j, xj) in x.iter().enumerate() {
            let s = scale * xj;
            if s != 0.0 {
                let rows = self.row_idx_of_col_raw(j);
                for (r, a) in rows.iter().zip(self.val_of_col(j)) {
                    out[*r] += a * s;
                }
            }
        }
    }

    fn linear_combination(terms: &[(f64, &Self)]) -> Self {
        let (n, m) = (terms[0].1.nrows(), terms[0].1.ncols());
        let nnz: usize = terms.iter().map(|(_, a)| a.compute_nnz()).sum();
        let mut triplets = Vec::with_capacity(nnz);
        for (c, a) in terms {
            for col in 0..a.ncols() {
                for (r, v) in a.row_idx_of_col_raw(col).iter().zip(a.val_of_col(col)) {
                    triplets.push(Triplet::new(*r, col, c * v));
                }
            }
        }
        SparseMatrix::try_new_from_triplets(n, m, &triplets).expect("terms of one shape")
    }

    fn is_symmetric(&self) -> bool {
        let scale = max_abs((0..self.ncols()).flat_map(|c| self.val_of_col(c).iter().copied()));
        let entry = |r: usize, c: usize| -> f64 {
            let rows = self.row_idx_of_col_raw(c);
            match rows.binary_search(&r) {
                Ok(pos) => self.val_of_col(c)[pos],
                // Unsorted storage: fall back to a scan.
                Err(_) => rows
                    .iter()
                    .position(|x| *x == r)
                    .map_or(0.0, |p| self.val_of_col(c)[p]),
            }
        };
        (0..self.ncols()).all(|c| {
            self.row_idx_of_col_raw(c)
                .iter()
                .zip(self.val_of_col(c))
                .all(|(r, v)| (v - entry(c, *r)).abs() <= SYMMETRY_TOLERANCE * scale)
        })
    }

    fn factor(&self, symmetric: bool) -> Result<Factor, DynamicsError> {
        if symmetric {
            let llt = SymbolicLlt::try_new(self.symbolic(), Side::Lower)
                .ok()
                .and_then(|s| Llt::try_new_with_symbolic(s, self.as_ref(), Side::Lower).ok());
            if let Some(llt) = llt {
                return Ok(Factor::SparseCholesky(Box::new(llt)));
            }
        }
        let symbolic = SymbolicLu::try_new(self.symbolic())
            .map_err(|e| DynamicsError::Singular(format!("sparse LU (symbolic): {e:?}")))?;
        let lu = Lu::try_new_with_symbolic(symbolic, self.as_ref())
            .map_err(|e| DynamicsError::Singular(format!("sparse LU: {e:?}")))?;
        Ok(Factor::SparseLu(Box::new(lu)))
    }
}

fn max_abs(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(0.0, |a, v| a.max(v.abs()))
}
