//! Modal analysis: the lowest eigenpairs of K phi = omega^2 M phi by shift-invert block
//! Krylov-Schur (thick-restart block Lanczos, [`krylov`]) with a sparse Cholesky factorisation of
//! K - sigma M; static solves with the same factorisation.
//!
//! The shift sigma sits just below zero (below the lowest mode), so K - sigma M is positive
//! definite and the wanted modes are the largest eigenvalues theta = 1 / (omega^2 - sigma) of
//! A = (K - sigma M)^-1 M. A block method (b vectors per step) finds repeated eigenvalues
//! (symmetric structures) up to multiplicity b directly, and its step is one b-column solve, which
//! costs little more than a one-column solve. Convergence is a residual test on every wanted pair:
//! ||A x - theta x||_M <= tolerance * theta, which bounds the relative error of omega^2 by the
//! tolerance (in practice its square). Models too small for a Krylov basis are solved densely.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::{Mat, Par};

use super::assembly::{FeModel, SparseMatrix};

mod block_solve;
mod error;
mod factor;
mod krylov;

pub use error::ModalError;
pub use factor::ShiftedFactor;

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
    /// Relative residual of every wanted mode at convergence: ||A x - theta x||_M <= tolerance *
    /// theta with A = (K - sigma M)^-1 M; bounds the relative error of omega^2.
    pub tolerance: f64,
    /// Restart limit of the Krylov-Schur iteration.
    pub max_iterations: usize,
    /// Krylov basis size for p wanted modes: max(p + extra, 2 p), in whole blocks, and at least
    /// p + 1 in whole blocks plus one block (a restart keeps Ritz vectors past the wanted ones).
    pub extra_vectors: usize,
    /// Vectors per block (>= the largest multiplicity of an eigenvalue to find it directly).
    pub block_size: usize,
    /// Parallelism of the factorisation, the solves and the large products. The result is the
    /// same bytes on every run for a given parallelism; `Par::Seq` (the default) does not depend
    /// on the thread count at all.
    pub parallelism: Par,
}

impl Default for ModalParams {
    fn default() -> Self {
        ModalParams {
            tolerance: 1e-10,
            max_iterations: 200,
            extra_vectors: 8,
            block_size: 8,
            parallelism: Par::Seq,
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
    /// Block solves used (one multi-column solve with the factorisation each; 0 when solved
    /// densely).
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
    let par = params.parallelism;
    let factor = ShiftedFactor::with_parallelism(model, sigma, par).map_err(|e| match e {
        ModalError::Factorisation(_) => ModalError::Mechanism(
            "K - sigma M is not positive definite: some motion has neither stiffness nor mass"
                .to_string(),
        ),
        other => other,
    })?;
    let first = match request {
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
    // M is positive semi-definite: a DOF without mass on the diagonal has none at all, so the
    // motions with mass are at most the DOFs with mass.
    let massive = md.iter().filter(|d| **d > 0.0).count();
    let block = params.block_size.clamp(1, 64);
    let settings = krylov::Settings {
        block,
        tolerance: params.tolerance,
        max_restarts: params.max_iterations,
        extra: params.extra_vectors,
        // A Krylov basis beyond half the space is slower than the dense solution.
        limit: massive / 2,
        par,
    };
    let below = |theta: &[f64], cutoff: f64| {
        theta
            .iter()
            .filter(|t| hz(sigma + 1.0 / **t) < cutoff)
            .count()
    };
    let mut rng = crate::rng::stream(0, "modal.start");
    let mut op = krylov::Operator::new(&factor, &model.mass, block);
    let krylov = krylov::largest(&mut op, n, first, &settings, &mut rng, |theta| {
        match request {
            ModeRequest::Count(_) => None,
            // Grow until a converged mode lies above the cutoff.
            ModeRequest::BelowHz(f) => {
                (below(theta, f) == theta.len()).then(|| (2 * theta.len()).min(massive))
            }
        }
    });
    let (eigenvalues, shapes, iterations) = match krylov {
        Ok(ritz) => {
            let values = ritz.theta.iter().map(|t| sigma + 1.0 / t).collect();
            (values, ritz.vectors, ritz.solves)
        }
        Err(krylov::Failure::NotConverged { restarts, residual }) => {
            return Err(ModalError::NotConverged {
                iterations: restarts,
                change: residual,
                tolerance: params.tolerance,
            });
        }
        Err(krylov::Failure::Dense) => {
            return Err(ModalError::Factorisation(
                "the dense eigen solver of the projected problem did not converge".into(),
            ));
        }
        Err(krylov::Failure::Exhausted) => {
            let (values, shapes) = dense_modes(model, sigma)?;
            (values, shapes, 0)
        }
    };
    let wanted = match request {
        ModeRequest::Count(_) => first,
        ModeRequest::BelowHz(f) => eigenvalues.iter().filter(|l| hz(**l) < f).count(),
    };
    if wanted > eigenvalues.len() {
        return Err(ModalError::Massless {
            asked: wanted,
            available: eigenvalues.len(),
        });
    }
    let modes = Modes {
        eigenvalues: eigenvalues[..wanted].to_vec(),
        shapes: shapes.subcols(0, wanted).to_owned(),
        iterations,
    };
    if let Some(bad) = modes.eigenvalues.iter().position(|l| *l < zero_threshold) {
        return Err(ModalError::Mechanism(describe_mechanism(
            &modes, bad, &name,
        )));
    }
    Ok(modes)
}

fn hz(eigenvalue: f64) -> f64 {
    eigenvalue.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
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

/// Every mode with mass of a small model, densely: K - sigma M = L L^T, C = L^-1 M L^-T =
/// U Theta U^T (C is semi-definite: M may be singular), omega^2 = sigma + 1 / theta for the
/// theta above roundoff, phi = L^-T u / sqrt(theta) (so phi^T M phi = 1). Ascending.
fn dense_modes(model: &FeModel, sigma: f64) -> Result<(Vec<f64>, Mat<f64>), ModalError> {
    let n = model.dof_count();
    let dense = |a: &SparseMatrix| {
        let mut d = Mat::<f64>::zeros(n, n);
        for col in 0..n {
            for (r, v) in a.row_idx_of_col_raw(col).iter().zip(a.val_of_col(col)) {
                d[(*r, col)] += v;
            }
        }
        d
    };
    let m = dense(&model.mass);
    let mut a = dense(&model.stiffness) - faer::Scale(sigma) * &m;
    let par = Par::Seq;
    let mut buffer = MemBuffer::new(
        faer::linalg::cholesky::llt::factor::cholesky_in_place_scratch::<f64>(
            n,
            par,
            Default::default(),
        ),
    );
    faer::linalg::cholesky::llt::factor::cholesky_in_place(
        a.as_mut(),
        Default::default(),
        par,
        MemStack::new(&mut buffer),
        Default::default(),
    )
    .map_err(|_| {
        ModalError::Mechanism(
            "K - sigma M is not positive definite: some motion has neither stiffness nor mass"
                .to_string(),
        )
    })?;
    let l = a.as_ref();
    let mut c = m.clone();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, c.as_mut(), par);
    let mut ct = c.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, ct.as_mut(), par);
    let c = Mat::from_fn(n, n, |i, j| 0.5 * (ct[(i, j)] + ct[(j, i)]));
    let (theta, mut u) = krylov::symmetric_eigen(c.as_ref()).ok_or_else(|| {
        ModalError::Factorisation("the dense eigen solver did not converge".into())
    })?;
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(l.transpose(), u.as_mut(), par);
    let top = (0..n).map(|i| theta[i]).fold(0.0, f64::max);
    let finite: Vec<usize> = (0..n)
        .rev()
        .filter(|i| theta[*i] > 1e3 * f64::EPSILON * n as f64 * top)
        .collect();
    let values = finite.iter().map(|i| sigma + 1.0 / theta[*i]).collect();
    let shapes = Mat::from_fn(n, finite.len(), |r, j| {
        u[(r, finite[j])] / theta[finite[j]].sqrt()
    });
    Ok((values, shapes))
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
