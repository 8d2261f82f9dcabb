//! A factorised K - sigma M: the shift-invert operator of the eigen solver and the static solve.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky, factorize_symbolic_cholesky};
use faer::{Conj, Mat, MatMut, Par, Side};

use super::block_solve;
use super::error::ModalError;
use crate::model::assembly::{FeModel, SparseMatrix};

/// A factorised K - sigma M (sparse supernodal Cholesky, fill-reducing ordering).
pub struct ShiftedFactor {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    par: Par,
    /// The shift sigma of K - sigma M.
    pub sigma: f64,
}

impl ShiftedFactor {
    /// Factorises K - sigma M, sequentially.
    pub fn new(model: &FeModel, sigma: f64) -> Result<ShiftedFactor, ModalError> {
        ShiftedFactor::with_parallelism(model, sigma, Par::Seq)
    }

    /// Factorises K - sigma M; the factorisation and later solves use `par`.
    pub fn with_parallelism(
        model: &FeModel,
        sigma: f64,
        par: Par,
    ) -> Result<ShiftedFactor, ModalError> {
        let failed = |e: &dyn std::fmt::Debug| ModalError::Factorisation(format!("{e:?}"));
        let a = shifted(&model.stiffness, &model.mass, sigma);
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            Default::default(),
            Default::default(),
        )
        .map_err(|e| failed(&e))?;
        let mut values = vec![0.0; symbolic.len_val()];
        let mut buffer = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|e| failed(&e))?;
        symbolic
            .factorize_numeric_llt(
                &mut values,
                a.as_ref(),
                Side::Lower,
                Default::default(),
                par,
                MemStack::new(&mut buffer),
                Default::default(),
            )
            .map_err(|e| failed(&e))?;
        Ok(ShiftedFactor {
            symbolic,
            values,
            par,
            sigma,
        })
    }

    /// Solves in place for several right-hand sides.
    pub fn solve_in_place(&self, rhs: &mut Mat<f64>) {
        let mut buffer = MemBuffer::new(self.solve_scratch(rhs.ncols()));
        self.solve_with(rhs.as_mut(), MemStack::new(&mut buffer));
    }

    /// The factor's values (supernodal layout of the symbolic factorisation).
    pub(super) fn values(&self) -> &[f64] {
        &self.values
    }

    /// Row-wise substitution for small blocks (None for a simplicial factor).
    pub(super) fn block_solver(&self) -> Option<block_solve::BlockSolver> {
        block_solve::BlockSolver::new(&self.symbolic)
    }

    /// Workspace of a solve with up to `ncols` right-hand sides.
    pub(super) fn solve_scratch(&self, ncols: usize) -> StackReq {
        self.symbolic.solve_in_place_scratch::<f64>(ncols, self.par)
    }

    /// Solves in place with a caller's workspace (no allocation).
    pub(super) fn solve_with(&self, rhs: MatMut<'_, f64>, stack: &mut MemStack) {
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs,
            self.par,
            stack,
        );
    }
}

/// K - sigma M on the union pattern.
fn shifted(k: &SparseMatrix, m: &SparseMatrix, sigma: f64) -> SparseMatrix {
    let mut triplets = Vec::with_capacity(k.compute_nnz() + m.compute_nnz());
    for (matrix, scale) in [(k, 1.0), (m, -sigma)] {
        if scale == 0.0 {
            continue;
        }
        for col in 0..matrix.ncols() {
            let rows = matrix.row_idx_of_col_raw(col);
            let vals = matrix.val_of_col(col);
            for (r, v) in rows.iter().zip(vals) {
                triplets.push(faer::sparse::Triplet::new(*r, col, scale * v));
            }
        }
    }
    SparseMatrix::try_new_from_triplets(k.nrows(), k.ncols(), &triplets).expect("same shape")
}
