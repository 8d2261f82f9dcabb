//! Block Krylov-Schur: thick-restart block Lanczos with full reorthogonalisation, for the largest
//! eigenvalues theta of the operator A = (K - sigma M)^-1 M, self-adjoint in the M inner product.
//!
//! The basis V (M-orthonormal, b columns per block) satisfies A V_k = V_k H_k + V_+ C with H_k
//! the k x k projection (symmetric) and C the coupling to the next block V_+. A block step solves
//! with b right-hand sides, orthogonalises against the whole basis (classical Gram-Schmidt twice,
//! a third pass on heavy cancellation) and orthonormalises inside the block (modified
//! Gram-Schmidt). When the basis is full, the Rayleigh-Ritz pairs of H give the residuals
//! ||A x - theta x||_M = ||C s|| for free; the basis is then cut to the best Ritz vectors
//! (thick restart: the relation keeps holding, H becomes diagonal plus the coupling row) and grown
//! again. A restart keeps the wanted Ritz vectors and always some past them, so a close pair that
//! the requested count splits stays in the basis together (see `Settings::kept_at_least`). Blocks (b >= 2) find repeated eigenvalues up to multiplicity b directly.
//!
//! Everything is sequential or uses the given parallelism, and the start block comes from a seeded
//! stream: the same bytes every run.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::linalg::matmul::matmul;
use faer::{Accum, Col, Mat, MatMut, MatRef, Par};
use rand::RngExt;
use rand_chacha::ChaCha20Rng;

use super::block_solve::BlockSolver;
use super::factor::ShiftedFactor;
use crate::model::assembly::SparseMatrix;

/// A direction whose M-norm after orthogonalisation falls below this fraction of its norm before
/// is taken as already in the basis (an invariant subspace): it is replaced by a fresh direction.
const DEFICIENT: f64 = 1e-13;

/// The operator: mass products and shifted solves, the workspace allocated once.
pub(super) struct Operator<'a> {
    factor: &'a ShiftedFactor,
    mass: RowMass,
    /// Row-wise substitution for supernodal factors (None: faer's solve).
    rows: Option<BlockSolver>,
    work: Vec<f64>,
    scratch: MemBuffer,
}

/// M by rows (compressed sparse rows), for block products with row-major blocks: each output
/// row is a short gather of whole input rows, one vector register per row for small blocks.
struct RowMass {
    start: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
    /// Row-major copies of the input and output blocks.
    x: Vec<f64>,
    y: Vec<f64>,
}

impl RowMass {
    fn new(m: &SparseMatrix) -> RowMass {
        // Rows of M are the columns of M^T.
        let t = m.transpose().to_col_major().expect("same size as M");
        let n = t.ncols();
        let mut start = Vec::with_capacity(n + 1);
        let mut col = Vec::with_capacity(t.compute_nnz());
        let mut val = Vec::with_capacity(t.compute_nnz());
        start.push(0);
        for row in 0..n {
            col.extend_from_slice(t.row_idx_of_col_raw(row));
            val.extend_from_slice(t.val_of_col(row));
            start.push(col.len());
        }
        RowMass {
            start,
            col,
            val,
            x: Vec::new(),
            y: Vec::new(),
        }
    }

    /// out = M x.
    fn apply(&mut self, x: MatRef<'_, f64>, mut out: MatMut<'_, f64>) {
        let (n, k) = (x.nrows(), x.ncols());
        self.x.resize(n * k, 0.0);
        self.y.resize(n * k, 0.0);
        for j in 0..k {
            let col = x.col(j);
            for (i, row) in self.x.chunks_exact_mut(k).enumerate() {
                row[j] = col[i];
            }
        }
        faer::traits::pulp::Arch::new().dispatch(RowProduct { mass: self, k });
        for j in 0..k {
            let mut col = out.as_mut().col_mut(j);
            for (i, row) in self.y.chunks_exact(k).enumerate() {
                col[i] = row[j];
            }
        }
    }

    #[inline(always)]
    fn rows<const K: usize>(&mut self) {
        let x: &[[f64; K]] = self.x.as_chunks::<K>().0;
        let y: &mut [[f64; K]] = self.y.as_chunks_mut::<K>().0;
        for (row, out) in y.iter_mut().enumerate() {
            let mut acc = [0.0; K];
            let range = self.start[row]..self.start[row + 1];
            for (c, v) in self.col[range.clone()].iter().zip(&self.val[range]) {
                let xr = &x[*c];
                for l in 0..K {
                    acc[l] += v * xr[l];
                }
            }
            *out = acc;
        }
    }

    #[inline(always)]
    fn rows_any(&mut self, k: usize) {
        for row in 0..self.start.len() - 1 {
            let acc = &mut self.y[row * k..(row + 1) * k];
            acc.fill(0.0);
            let range = self.start[row]..self.start[row + 1];
            for (c, v) in self.col[range.clone()].iter().zip(&self.val[range]) {
                for (a, xv) in acc.iter_mut().zip(&self.x[c * k..(c + 1) * k]) {
                    *a += v * xv;
                }
            }
        }
    }
}

/// The row products as a pulp kernel (inlined into a function with the vector features).
struct RowProduct<'a> {
    mass: &'a mut RowMass,
    k: usize,
}

impl faer::traits::pulp::WithSimd for RowProduct<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: faer::traits::pulp::Simd>(self, _simd: S) {
        match self.k {
            1 => self.mass.rows::<1>(),
            2 => self.mass.rows::<2>(),
            4 => self.mass.rows::<4>(),
            8 => self.mass.rows::<8>(),
            16 => self.mass.rows::<16>(),
            k => self.mass.rows_any(k),
        }
    }
}

impl<'a> Operator<'a> {
    /// For blocks of up to `block` columns.
    pub(super) fn new(
        factor: &'a ShiftedFactor,
        mass: &SparseMatrix,
        block: usize,
    ) -> Operator<'a> {
        Operator {
            factor,
            mass: RowMass::new(mass),
            rows: factor.block_solver(),
            work: Vec::new(),
            scratch: MemBuffer::new(factor.solve_scratch(block)),
        }
    }

    /// out = M x.
    fn mass(&mut self, x: MatRef<'_, f64>, out: MatMut<'_, f64>) {
        self.mass.apply(x, out);
    }

    /// x <- (K - sigma M)^-1 x.
    fn solve(&mut self, x: MatMut<'_, f64>) {
        let n = x.nrows();
        let values = self.factor.values();
        let work = &mut self.work;
        match (&self.rows, x.ncols()) {
            (Some(rows), 1) => rows.solve::<1>(values, x, chunks(work, n)),
            (Some(rows), 2) => rows.solve::<2>(values, x, chunks(work, n)),
            (Some(rows), 4) => rows.solve::<4>(values, x, chunks(work, n)),
            (Some(rows), 8) => rows.solve::<8>(values, x, chunks(work, n)),
            (Some(rows), 16) => rows.solve::<16>(values, x, chunks(work, n)),
            _ => self.factor.solve_with(x, MemStack::new(&mut self.scratch)),
        }
    }
}

/// `work` as n rows of K.
fn chunks<const K: usize>(work: &mut Vec<f64>, n: usize) -> &mut [[f64; K]] {
    work.resize(n * K, 0.0);
    work.as_chunks_mut::<K>().0
}

/// Solver settings.
pub(super) struct Settings {
    /// Block size b.
    pub block: usize,
    /// Converged when ||A x - theta x||_M <= tolerance * theta for every wanted pair.
    pub tolerance: f64,
    /// Restart limit.
    pub max_restarts: usize,
    /// Basis size for p wanted: max(2 p, p + extra), rounded up to whole blocks (and at least
    /// what a restart keeps plus a block: [`Settings::basis`]).
    pub extra: usize,
    /// Largest basis (with the residual block) the model allows (its mass rank bounds it).
    pub limit: usize,
    pub par: Par,
}

impl Settings {
    /// Basis size for p wanted: max(2 p, p + extra) in whole blocks, and never less than what a
    /// restart keeps ([`Settings::kept_at_least`]) plus one block to grow into.
    fn basis(&self, wanted: usize) -> usize {
        let b = self.block;
        let usual = (2 * wanted).max(wanted + self.extra).div_ceil(b) * b;
        usual.max(self.kept_at_least(wanted) + b)
    }

    /// The fewest Ritz vectors a restart keeps: the wanted ones and at least one more, in whole
    /// blocks. The first unwanted Ritz vector is the one closest to the wanted set's boundary;
    /// discarding it at every restart leaves the boundary's mode converging at the rate of the
    /// gap to it, which stagnates when that gap is small (a close or near-repeated pair split by
    /// the requested count). ARPACK (dsaup2: "to prevent possible stagnation", nev + min(nconv,
    /// np / 2)) and SLEPc's Krylov-Schur (keeps the converged pairs and half of the rest) keep
    /// Ritz vectors past the boundary for this reason.
    fn kept_at_least(&self, wanted: usize) -> usize {
        (wanted + 1).div_ceil(self.block) * self.block
    }

    /// Ritz vectors a restart of a basis of m keeps: the wanted ones and half of the rest (the
    /// SLEPc default restart parameter, 0.5), whole blocks, at least `kept_at_least`, and at
    /// least one block of room to grow.
    fn kept(&self, wanted: usize, m: usize) -> usize {
        let b = self.block;
        ((wanted + (m - wanted) / 2) / b * b)
            .max(self.kept_at_least(wanted))
            .clamp(b, m - b)
    }
}

/// The largest Ritz pairs, theta descending, vectors M-orthonormal.
pub(super) struct Ritz {
    pub theta: Vec<f64>,
    pub vectors: Mat<f64>,
    /// Block solves used.
    pub solves: usize,
}

#[derive(Debug)]
pub(super) enum Failure {
    NotConverged {
        restarts: usize,
        residual: f64,
    },
    /// The Krylov space cannot grow (fewer motions with mass than basis vectors).
    Exhausted,
    /// The small dense eigen solver failed.
    Dense,
}

/// The `wanted` largest eigenpairs of A. `more` sees the converged theta (descending) and may ask
/// for more pairs (BelowHz): the basis then grows and iteration continues from where it is.
pub(super) fn largest(
    op: &mut Operator<'_>,
    n: usize,
    mut wanted: usize,
    settings: &Settings,
    rng: &mut ChaCha20Rng,
    mut more: impl FnMut(&[f64]) -> Option<usize>,
) -> Result<Ritz, Failure> {
    let b = settings.block;
    let mut m = settings.basis(wanted);
    if m + b > settings.limit {
        return Err(Failure::Exhausted);
    }
    let mut ks = Basis::new(n, b, m + b, settings.par);
    ks.start(op, rng)?;
    let mut solves = 0;
    let mut restarts = 0;
    // Near convergence (after a restart within CLOSE of the tolerance) the residuals are
    // checked after every block step, not only when the basis is full.
    const CLOSE: f64 = 1e3;
    let mut close = false;
    loop {
        ks.step(op, rng)?;
        solves += 1;
        let full = ks.k >= m;
        let check = full || (close && ks.k >= wanted + b);
        if !check {
            continue;
        }
        let ritz = ks.ritz()?;
        let worst = (0..wanted)
            .map(|i| ritz.residual[i] / ritz.theta[i])
            .fold(0.0, f64::max);
        if worst <= settings.tolerance {
            match more(&ritz.theta[..wanted]) {
                None => return Ok(ks.vectors(&ritz, wanted, solves)),
                Some(w) => {
                    wanted = w;
                    m = settings.basis(w);
                    if m + b > settings.limit {
                        return Err(Failure::Exhausted);
                    }
                    ks.grow(m + b);
                    continue;
                }
            }
        }
        if !full {
            continue;
        }
        close = worst <= CLOSE * settings.tolerance;
        if restarts == settings.max_restarts {
            return Err(Failure::NotConverged {
                restarts,
                residual: worst,
            });
        }
        restarts += 1;
        ks.restart(&ritz, settings.kept(wanted, m));
    }
}

/// Rayleigh-Ritz of the current basis.
struct RitzSet {
    /// Descending.
    theta: Vec<f64>,
    /// k x k, columns in the order of theta.
    s: Mat<f64>,
    /// b x k: the coupling of each Ritz vector to the next block.
    coupling: Mat<f64>,
    /// ||A x_i - theta_i x_i||_M.
    residual: Vec<f64>,
}

struct Basis {
    n: usize,
    b: usize,
    par: Par,
    /// n x cap, M-orthonormal columns 0..k + b.
    v: Mat<f64>,
    /// n x cap, the target of a restart.
    spare: Mat<f64>,
    /// cap x cap; column j < k holds the coefficients of A v_j.
    h: Mat<f64>,
    /// M times the block at columns k..k + b (the next to be multiplied by A).
    y: Mat<f64>,
    /// Work blocks, n x b.
    z: Mat<f64>,
    w: Mat<f64>,
    /// Columns whose A image is in the relation.
    k: usize,
    /// Where the last (re)start left k: the next block step couples to all columns.
    origin: usize,
}

/// Column dst -= c column src.
fn sub_scaled(m: &mut Mat<f64>, dst: usize, src: usize, c: f64) {
    let (s, d) = m.two_cols_mut(src, dst);
    faer::zip!(d, s).for_each(|faer::unzip!(d, s)| *d -= c * *s);
}

fn mnorms(z: &Mat<f64>, w: &Mat<f64>) -> Vec<f64> {
    (0..z.ncols())
        .map(|j| (z.col(j).transpose() * w.col(j)).max(0.0).sqrt())
        .collect()
}

impl Basis {
    fn new(n: usize, b: usize, cap: usize, par: Par) -> Basis {
        Basis {
            n,
            b,
            par,
            v: Mat::zeros(n, cap),
            spare: Mat::zeros(n, cap),
            h: Mat::zeros(cap, cap),
            y: Mat::zeros(n, b),
            z: Mat::zeros(n, b),
            w: Mat::zeros(n, b),
            k: 0,
            origin: 0,
        }
    }

    /// Seeded random block pushed through A (so it lies in the range of A: no components
    /// without mass), orthonormalised.
    fn start(&mut self, op: &mut Operator<'_>, rng: &mut ChaCha20Rng) -> Result<(), Failure> {
        let mut x = Mat::<f64>::zeros(self.n, self.b);
        for j in 0..self.b {
            for i in 0..self.n {
                x[(i, j)] = rng.random::<f64>() - 0.5;
            }
        }
        op.mass(x.as_ref(), self.z.as_mut());
        op.solve(self.z.as_mut());
        self.k = 0;
        self.origin = 0;
        self.extend(op, rng, 0, 0, None)
    }

    /// One block step: A applied to the block at k, the result orthonormalised into the basis.
    fn step(&mut self, op: &mut Operator<'_>, rng: &mut ChaCha20Rng) -> Result<(), Failure> {
        self.z.copy_from(&self.y);
        op.solve(self.z.as_mut());
        let k = self.k;
        // A v_k couples to the previous block, and right after a (re)start to all of the basis.
        let local = if k == self.origin { 0 } else { k - self.b };
        self.extend(op, rng, k + self.b, local, Some(k))?;
        self.k += self.b;
        Ok(())
    }

    /// Orthonormalises z against columns 0..active and within itself, stores it as columns
    /// active..active + b (y = M times it); the coefficients go to column block `hcol` of H.
    fn extend(
        &mut self,
        op: &mut Operator<'_>,
        rng: &mut ChaCha20Rng,
        active: usize,
        local: usize,
        hcol: Option<usize>,
    ) -> Result<(), Failure> {
        let b = self.b;
        let par = self.par;
        op.mass(self.z.as_ref(), self.w.as_mut());
        let original = mnorms(&self.z, &self.w);
        if active > 0 {
            let mut c = Mat::<f64>::zeros(active, b);
            let mut before = original.clone();
            for pass in 0..3 {
                // The first pass against the columns from `local` only (the Lanczos recurrence:
                // in exact arithmetic A v is orthogonal to the rest); then full passes.
                let from = if pass == 0 { local } else { 0 };
                let basis = self.v.subcols(from, active - from);
                let mut c = c.subrows_mut(from, active - from);
                matmul(
                    c.as_mut(),
                    Accum::Replace,
                    basis.transpose(),
                    self.w.as_ref(),
                    1.0,
                    par,
                );
                matmul(self.z.as_mut(), Accum::Add, basis, c.as_ref(), -1.0, par);
                if let Some(col) = hcol {
                    let mut hc = self.h.submatrix_mut(from, col, active - from, b);
                    hc += &c;
                }
                op.mass(self.z.as_ref(), self.w.as_mut());
                let after = mnorms(&self.z, &self.w);
                // Twice is enough unless a pass cancelled most of a column.
                let settled = pass >= 1 && after.iter().zip(&before).all(|(a, p)| *a > 0.5 * p);
                before = after;
                if settled {
                    break;
                }
            }
        }
        for (i, &norm_before) in original.iter().enumerate() {
            for _ in 0..2 {
                for j in 0..i {
                    let c = self.z.col(j).transpose() * self.w.col(i);
                    sub_scaled(&mut self.z, i, j, c);
                    sub_scaled(&mut self.w, i, j, c);
                    if let Some(col) = hcol {
                        self.h[(active + j, col + i)] += c;
                    }
                }
            }
            let norm = (self.z.col(i).transpose() * self.w.col(i)).max(0.0).sqrt();
            if norm > DEFICIENT * norm_before && norm > 0.0 {
                let mut zi = self.z.col_mut(i);
                zi *= faer::Scale(1.0 / norm);
                let mut wi = self.w.col_mut(i);
                wi *= faer::Scale(1.0 / norm);
                if let Some(col) = hcol {
                    self.h[(active + i, col + i)] = norm;
                }
            } else {
                // Already in the basis: a fresh direction with no coupling takes its place.
                self.replace(op, rng, active, i)?;
            }
        }
        self.v.subcols_mut(active, b).copy_from(&self.z);
        self.y.copy_from(&self.w);
        Ok(())
    }

    /// Column i of z <- a new random direction of the range of A, M-orthonormal to the basis
    /// columns 0..active and to columns 0..i of z (w follows).
    fn replace(
        &mut self,
        op: &mut Operator<'_>,
        rng: &mut ChaCha20Rng,
        active: usize,
        i: usize,
    ) -> Result<(), Failure> {
        for _attempt in 0..3 {
            let mut r = Mat::<f64>::zeros(self.n, 1);
            for row in 0..self.n {
                r[(row, 0)] = rng.random::<f64>() - 0.5;
            }
            let mut x = Mat::<f64>::zeros(self.n, 1);
            op.mass(r.as_ref(), x.as_mut());
            op.solve(x.as_mut());
            let mut mx = Mat::<f64>::zeros(self.n, 1);
            op.mass(x.as_ref(), mx.as_mut());
            let original = (x.col(0).transpose() * mx.col(0)).max(0.0).sqrt();
            for _ in 0..2 {
                let basis = self.v.subcols(0, active);
                let c = basis.transpose() * &mx;
                x -= basis * &c;
                let own = self.z.subcols(0, i);
                let c = own.transpose() * &mx;
                x -= own * &c;
                op.mass(x.as_ref(), mx.as_mut());
            }
            let norm = (x.col(0).transpose() * mx.col(0)).max(0.0).sqrt();
            if norm > 1e-8 * original && norm > 0.0 {
                let s = 1.0 / norm;
                self.z.col_mut(i).copy_from(x.col(0) * faer::Scale(s));
                self.w.col_mut(i).copy_from(mx.col(0) * faer::Scale(s));
                return Ok(());
            }
        }
        Err(Failure::Exhausted)
    }

    /// Rayleigh-Ritz on columns 0..k.
    fn ritz(&self) -> Result<RitzSet, Failure> {
        let (k, b) = (self.k, self.b);
        let t = Mat::from_fn(k, k, |i, j| 0.5 * (self.h[(i, j)] + self.h[(j, i)]));
        let (values, vectors) = symmetric_eigen(t.as_ref()).ok_or(Failure::Dense)?;
        let theta: Vec<f64> = (0..k).rev().map(|i| values[i]).collect();
        let s = Mat::from_fn(k, k, |i, j| vectors[(i, k - 1 - j)]);
        let coupling = self.h.submatrix(k, 0, b, k) * &s;
        let residual = (0..k).map(|j| coupling.col(j).norm_l2()).collect();
        Ok(RitzSet {
            theta,
            s,
            coupling,
            residual,
        })
    }

    /// The first `wanted` Ritz vectors.
    fn vectors(&self, ritz: &RitzSet, wanted: usize, solves: usize) -> Ritz {
        let mut x = Mat::zeros(self.n, wanted);
        matmul(
            x.as_mut(),
            Accum::Replace,
            self.v.subcols(0, self.k),
            ritz.s.subcols(0, wanted),
            1.0,
            self.par,
        );
        Ritz {
            theta: ritz.theta[..wanted].to_vec(),
            vectors: x,
            solves,
        }
    }

    /// Thick restart: columns 0..keep <- the best Ritz vectors, then the next block.
    fn restart(&mut self, ritz: &RitzSet, keep: usize) {
        let (k, b) = (self.k, self.b);
        matmul(
            self.spare.subcols_mut(0, keep),
            Accum::Replace,
            self.v.subcols(0, k),
            ritz.s.subcols(0, keep),
            1.0,
            self.par,
        );
        self.spare
            .subcols_mut(keep, b)
            .copy_from(self.v.subcols(k, b));
        std::mem::swap(&mut self.v, &mut self.spare);
        self.h.fill(0.0);
        for i in 0..keep {
            self.h[(i, i)] = ritz.theta[i];
        }
        self.h
            .submatrix_mut(keep, 0, b, keep)
            .copy_from(ritz.coupling.subcols(0, keep));
        self.k = keep;
        self.origin = keep;
    }

    /// Room for `cap` basis columns, the current basis kept.
    fn grow(&mut self, cap: usize) {
        let old = self.v.ncols();
        if cap <= old {
            return;
        }
        let mut v = Mat::zeros(self.n, cap);
        v.subcols_mut(0, old).copy_from(&self.v);
        self.v = v;
        self.spare = Mat::zeros(self.n, cap);
        let mut h = Mat::zeros(cap, cap);
        h.submatrix_mut(0, 0, old, old).copy_from(&self.h);
        self.h = h;
    }
}

/// Eigenvalues (ascending) and orthonormal eigenvectors of a small symmetric matrix, sequential.
pub(super) fn symmetric_eigen(a: MatRef<'_, f64>) -> Option<(Col<f64>, Mat<f64>)> {
    let n = a.nrows();
    let mut s = Diag::<f64>::zeros(n);
    let mut u = Mat::<f64>::zeros(n, n);
    let par = Par::Seq;
    let mut buffer = MemBuffer::new(evd::self_adjoint_evd_scratch::<f64>(
        n,
        ComputeEigenvectors::Yes,
        par,
        Default::default(),
    ));
    evd::self_adjoint_evd(
        a,
        s.as_mut(),
        Some(u.as_mut()),
        par,
        MemStack::new(&mut buffer),
        Default::default(),
    )
    .ok()?;
    Some((s.column_vector().to_owned(), u))
}
