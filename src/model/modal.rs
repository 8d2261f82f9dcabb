//! Modal analysis: the lowest eigenpairs of K phi = omega^2 M phi by shift-invert subspace
//! iteration (Bathe) with a sparse Cholesky factorisation of K - sigma M and a Rayleigh-Ritz step
//! per iteration; static solves with the same factorisation.
//!
//! Subspace iteration rather than Lanczos: it finds repeated eigenvalues (symmetric structures)
//! without special care, and its cost per iteration is one multi-column solve and two small dense
//! products, which is what faer does fastest. The shift sigma sits below the lowest mode
//! (sigma <= 0), so the factorised matrix is positive definite.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::{Accum, Mat, Par, Side};
use rand::RngExt;

use super::assembly::{FeModel, SparseMatrix};

/// Which modes to compute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModeRequest {
    /// The lowest N.
    Count(usize),
    /// All below a frequency.
    BelowHz(f64),
}

/// Solver settings (faer style: a parameter struct with defaults).
#[derive(Clone, Copy, Debug)]
pub struct ModalParams {
    /// Relative change of every wanted eigenvalue between iterations at convergence.
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Subspace size for p wanted modes: max(p + extra, 2 p) capped at the DOF count.
    pub extra_vectors: usize,
}

impl Default for ModalParams {
    fn default() -> Self {
        ModalParams {
            tolerance: 1e-10,
            max_iterations: 200,
            extra_vectors: 8,
        }
    }
}

/// Eigenpairs, mass-normalised (phi^T M phi = 1), in reduced coordinates.
#[derive(Clone, Debug)]
pub struct Modes {
    /// omega^2, ascending, rad2/s2.
    pub eigenvalues: Vec<f64>,
    /// One column per mode, reduced DOFs.
    pub shapes: Mat<f64>,
    /// Iterations used.
    pub iterations: usize,
}

impl Modes {
    /// Natural frequencies, Hz.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.eigenvalues
            .iter()
            .map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect()
    }
}

/// Why the eigen solution failed.
#[derive(Debug, thiserror::Error)]
pub enum ModalError {
    #[error("the model has no free DOFs (everything is fixed)")]
    Empty,
    #[error("the structure is a mechanism: {0}")]
    Mechanism(String),
    #[error(
        "DOFs with neither stiffness nor mass: {0}; the eigen solver needs mass or stiffness on every DOF"
    )]
    Singular(String),
    #[error(
        "the eigen solver did not converge in {iterations} iterations (largest relative change {change:.2e}, \
         wanted {tolerance:.0e}); ask for fewer modes or raise the limit"
    )]
    NotConverged {
        iterations: usize,
        change: f64,
        tolerance: f64,
    },
    #[error("the factorisation of K - sigma M failed: {0}")]
    Factorisation(String),
    #[error("asked for {asked} modes but the model has only {available} DOFs")]
    TooMany { asked: usize, available: usize },
}

/// A factorised K - sigma M with the model it came from.
pub struct ShiftedFactor {
    llt: Llt<usize, f64>,
    /// The shift sigma of K - sigma M.
    pub sigma: f64,
}

impl ShiftedFactor {
    /// Factorises K - sigma M.
    pub fn new(model: &FeModel, sigma: f64) -> Result<ShiftedFactor, ModalError> {
        let a = shifted(&model.stiffness, &model.mass, sigma);
        let symbolic = SymbolicLlt::try_new(a.symbolic(), Side::Lower)
            .map_err(|e| ModalError::Factorisation(format!("{e:?}")))?;
        let llt = Llt::try_new_with_symbolic(symbolic, a.as_ref(), Side::Lower)
            .map_err(|e| ModalError::Factorisation(format!("{e:?}")))?;
        Ok(ShiftedFactor { llt, sigma })
    }

    /// Solves in place for several right-hand sides.
    pub fn solve_in_place(&self, rhs: &mut Mat<f64>) {
        self.llt.solve_in_place(rhs.as_mut());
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

fn diagonal(m: &SparseMatrix) -> Vec<f64> {
    let mut d = vec![0.0; m.nrows()];
    for (col, value) in d.iter_mut().enumerate() {
        let rows = m.row_idx_of_col_raw(col);
        if let Some(pos) = rows.iter().position(|r| *r == col) {
            *value = m.val_of_col(col)[pos];
        }
    }
    d
}

/// dst = A X.
fn sparse_mul(a: &SparseMatrix, x: &Mat<f64>) -> Mat<f64> {
    let mut out = Mat::zeros(a.nrows(), x.ncols());
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        out.as_mut(),
        Accum::Replace,
        a.as_ref(),
        x.as_ref(),
        1.0,
        Par::Seq,
    );
    out
}

/// Checks every DOF has stiffness or mass and names the free DOFs (no stiffness at all).
pub fn check_dofs(model: &FeModel, name: impl Fn(usize) -> String) -> Result<(), ModalError> {
    let kd = diagonal(&model.stiffness);
    let md = diagonal(&model.mass);
    let kmax = kd.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let neither: Vec<String> = (0..kd.len())
        .filter(|i| kd[*i] <= 1e-14 * kmax && md[*i] <= 0.0)
        .map(&name)
        .collect();
    if !neither.is_empty() {
        return Err(ModalError::Singular(list(&neither)));
    }
    let free: Vec<String> = (0..kd.len())
        .filter(|i| kd[*i] <= 1e-14 * kmax)
        .map(&name)
        .collect();
    if !free.is_empty() {
        return Err(ModalError::Mechanism(format!(
            "no stiffness at all on {}; add a support, a spring or a member there",
            list(&free)
        )));
    }
    Ok(())
}

fn list(names: &[String]) -> String {
    const SHOWN: usize = 12;
    let mut text = names
        .iter()
        .take(SHOWN)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    if names.len() > SHOWN {
        text.push_str(&format!(" and {} more", names.len() - SHOWN));
    }
    text
}

/// The lowest modes of the model.
pub fn solve(
    model: &FeModel,
    request: ModeRequest,
    params: ModalParams,
    name: impl Fn(usize) -> String,
) -> Result<Modes, ModalError> {
    let n = model.dof_count();
    if n == 0 {
        return Err(ModalError::Empty);
    }
    check_dofs(model, &name)?;
    let kd = diagonal(&model.stiffness);
    let md = diagonal(&model.mass);
    let trace_k: f64 = kd.iter().sum();
    let trace_m: f64 = md.iter().sum();
    // Eigenvalues below this are rigid-body modes (roundoff of zero), not vibration modes.
    let zero_threshold = 1e-10 * trace_k / trace_m.max(f64::MIN_POSITIVE);
    // A tiny negative shift keeps K - sigma M definite when K is singular (a mechanism is then
    // found as near-zero eigenvalues and diagnosed) without slowing convergence.
    let sigma = -1e-3 * zero_threshold;
    let factor = ShiftedFactor::new(model, sigma).map_err(|e| match e {
        ModalError::Factorisation(_) => ModalError::Mechanism(
            "K - sigma M is not positive definite: some motion has neither stiffness nor mass"
                .to_string(),
        ),
        other => other,
    })?;

    let mut wanted = match request {
        ModeRequest::Count(p) => {
            if p > n {
                return Err(ModalError::TooMany {
                    asked: p,
                    available: n,
                });
            }
            p.max(1)
        }
        ModeRequest::BelowHz(_) => 12.min(n),
    };
    loop {
        let modes = subspace(model, &factor, wanted, params, &md, &kd, &name)?;
        if let Some(bad) = modes.eigenvalues.iter().position(|l| *l < zero_threshold) {
            return Err(ModalError::Mechanism(describe_mechanism(
                &modes, bad, &name,
            )));
        }
        match request {
            ModeRequest::Count(_) => return Ok(modes),
            ModeRequest::BelowHz(f) => {
                let freqs = modes.frequencies_hz();
                let below = freqs.iter().filter(|x| **x < f).count();
                if below < wanted || wanted == n {
                    let mut modes = modes;
                    modes.eigenvalues.truncate(below);
                    modes.shapes = modes.shapes.subcols(0, below).to_owned();
                    return Ok(modes);
                }
                wanted = (2 * wanted).min(n);
            }
        }
    }
}

fn describe_mechanism(modes: &Modes, index: usize, name: &impl Fn(usize) -> String) -> String {
    format!(
        "a zero-frequency mode (omega^2 = {:.3e}) moves {}; restrain those DOFs with a support, spring or member",
        modes.eigenvalues[index],
        moving_dofs(modes.shapes.col(index), name)
    )
}

/// The DOFs of a motion whose amplitude exceeds half its largest, named.
fn moving_dofs(motion: faer::ColRef<'_, f64>, name: &impl Fn(usize) -> String) -> String {
    let max = (0..motion.nrows())
        .map(|i| motion[i].abs())
        .fold(0.0, f64::max);
    let moving: Vec<String> = (0..motion.nrows())
        .filter(|i| motion[*i].abs() > 0.5 * max)
        .map(name)
        .collect();
    list(&moving)
}

/// Names the DOFs that move most in the largest trial vector (a mechanism's motion).
fn dominant_motion(x: &Mat<f64>, name: &impl Fn(usize) -> String) -> String {
    let norms: Vec<f64> = (0..x.ncols()).map(|c| x.col(c).norm_l2()).collect();
    let best = (0..norms.len())
        .max_by(|a, b| norms[*a].total_cmp(&norms[*b]))
        .unwrap_or(0);
    format!(
        "K is singular: a motion without stiffness moves {}; restrain those DOFs with a support, spring or member",
        moving_dofs(x.col(best), name)
    )
}

fn subspace(
    model: &FeModel,
    factor: &ShiftedFactor,
    p: usize,
    params: ModalParams,
    md: &[f64],
    kd: &[f64],
    name: &impl Fn(usize) -> String,
) -> Result<Modes, ModalError> {
    let n = model.dof_count();
    let q = (p + params.extra_vectors).max(2 * p).min(n);
    // Starting vectors (Bathe): the mass diagonal, unit vectors at the DOFs with the largest
    // m_ii / k_ii, and a seeded random vector.
    let mut x = Mat::<f64>::zeros(n, q);
    for i in 0..n {
        x[(i, 0)] = if md[i] > 0.0 { md[i] } else { 1.0 };
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|a, b| {
        (md[*b] / kd[*b])
            .total_cmp(&(md[*a] / kd[*a]))
            .then(a.cmp(b))
    });
    let mut rng = crate::rng::stream(0, "modal.start");
    for c in 1..q {
        if c + 1 == q && q > 2 {
            for i in 0..n {
                x[(i, c)] = rng.random::<f64>() - 0.5;
            }
        } else {
            x[(order[(c - 1) % n], c)] = 1.0;
            for i in 0..n {
                x[(i, c)] += 1e-3 * (rng.random::<f64>() - 0.5);
            }
        }
    }
    let mut y = sparse_mul(&model.mass, &x);
    let mut previous = vec![f64::INFINITY; p];
    let mut change = f64::INFINITY;
    for iteration in 1..=params.max_iterations {
        // X_bar = (K - sigma M)^-1 M X.
        let mut xb = y.clone();
        factor.solve_in_place(&mut xb);
        // Rayleigh-Ritz: M_r = X_bar^T M X_bar and, since (K - sigma M) X_bar = Y (Bathe),
        // K_r = X_bar^T K X_bar = X_bar^T Y + sigma M_r: no product with K needed.
        let mx = sparse_mul(&model.mass, &xb);
        let mr = xb.transpose() * &mx;
        let kr = xb.transpose() * &y + &mr * faer::Scale(factor.sigma);
        let (values, vectors) = generalized_dense(&kr, &mr).map_err(|e| match e {
            // The trial vectors collapsed onto one direction: K is singular along it.
            ModalError::Mechanism(_) => ModalError::Mechanism(dominant_motion(&xb, name)),
            other => other,
        })?;
        x = &xb * &vectors;
        y = &mx * &vectors;
        change = (0..p)
            .map(|i| ((values[i] - previous[i]) / values[i].abs().max(f64::MIN_POSITIVE)).abs())
            .fold(0.0, f64::max);
        previous.copy_from_slice(&values[..p]);
        if change < params.tolerance || q == n {
            return Ok(Modes {
                eigenvalues: values[..p].to_vec(),
                shapes: x.subcols(0, p).to_owned(),
                iterations: iteration,
            });
        }
    }
    Err(ModalError::NotConverged {
        iterations: params.max_iterations,
        change,
        tolerance: params.tolerance,
    })
}

/// Dense symmetric-definite K v = lambda M v: M = L L^T, C = L^-1 K L^-T, C = Q Lambda Q^T,
/// v = L^-T Q (M-orthonormal). Symmetrises the inputs first.
fn generalized_dense(k: &Mat<f64>, m: &Mat<f64>) -> Result<(Vec<f64>, Mat<f64>), ModalError> {
    let q = k.nrows();
    let ks = Mat::from_fn(q, q, |i, j| 0.5 * (k[(i, j)] + k[(j, i)]));
    let ms = Mat::from_fn(q, q, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]));
    let llt = ms.llt(Side::Lower).map_err(|_| {
        ModalError::Mechanism(
            "the trial vectors have no mass: some DOFs carry no mass at all".into(),
        )
    })?;
    let l = llt.L();
    // C = L^-1 K L^-T.
    let mut c = ks.clone();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, c.as_mut(), Par::Seq);
    let mut ct = c.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, ct.as_mut(), Par::Seq);
    let c = Mat::from_fn(q, q, |i, j| 0.5 * (ct[(i, j)] + ct[(j, i)]));
    let evd = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| ModalError::Factorisation(format!("dense eigen solver: {e:?}")))?;
    let values: Vec<f64> = (0..q).map(|i| evd.S()[i]).collect();
    let mut v = evd.U().to_owned();
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        l.transpose(),
        v.as_mut(),
        Par::Seq,
    );
    Ok((values, v))
}

/// Static displacement (reduced DOFs) under a load vector in reduced DOFs: K u = f.
pub fn static_solve(model: &FeModel, load: &[f64]) -> Result<Vec<f64>, ModalError> {
    let factor = ShiftedFactor::new(model, 0.0).map_err(|_| {
        ModalError::Mechanism(
            "K is not positive definite: the structure is not restrained against every motion"
                .into(),
        )
    })?;
    let mut rhs = Mat::from_fn(load.len(), 1, |i, _| load[i]);
    factor.solve_in_place(&mut rhs);
    Ok((0..load.len()).map(|i| rhs[(i, 0)]).collect())
}
