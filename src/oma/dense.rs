//! The dense factorisations SSI and FDD need, always sequential (`Par::Seq`): faer's
//! convenience methods (`Mat::svd`, `Mat::eigen`) run on the global rayon pool, whose split
//! depends on the thread count; these give the same bits on every machine and thread count.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::linalg::matmul::matmul;
use faer::linalg::svd::{self, ComputeSvdVectors};
use faer::{Accum, Mat, MatRef, Par, c64};

use super::OmaError;

/// A thin SVD A = U diag(s) V^T, singular values non-increasing.
pub(crate) struct ThinSvd {
    pub u: Mat<f64>,
    pub s: Vec<f64>,
    pub v: Mat<f64>,
}

/// The thin SVD of a real matrix.
pub(crate) fn thin_svd(a: MatRef<'_, f64>, what: &'static str) -> Result<ThinSvd, OmaError> {
    let (m, n) = a.shape();
    let size = m.min(n);
    let mut u = Mat::zeros(m, size);
    let mut v = Mat::zeros(n, size);
    let mut s = Diag::<f64>::zeros(size);
    let par = Par::Seq;
    let mut buffer = MemBuffer::new(svd::svd_scratch::<f64>(
        m,
        n,
        ComputeSvdVectors::Thin,
        ComputeSvdVectors::Thin,
        par,
        Default::default(),
    ));
    svd::svd(
        a,
        s.as_mut(),
        Some(u.as_mut()),
        Some(v.as_mut()),
        par,
        MemStack::new(&mut buffer),
        Default::default(),
    )
    .map_err(|_| OmaError::NoConvergence { what })?;
    Ok(ThinSvd {
        u,
        s: s.column_vector().iter().copied().collect(),
        v,
    })
}

/// The eigenvalues and right eigenvectors of a real square matrix, as complex numbers (a
/// conjugate pair as two entries).
pub(crate) fn real_eigen(
    a: MatRef<'_, f64>,
    what: &'static str,
) -> Result<(Vec<c64>, Mat<c64>), OmaError> {
    let n = a.nrows();
    let mut u_real = Mat::<f64>::zeros(n, n);
    let mut re = Diag::<f64>::zeros(n);
    let mut im = Diag::<f64>::zeros(n);
    let par = Par::Seq;
    let mut buffer = MemBuffer::new(evd::evd_scratch::<f64>(
        n,
        ComputeEigenvectors::No,
        ComputeEigenvectors::Yes,
        par,
        Default::default(),
    ));
    evd::evd_real(
        a,
        re.as_mut(),
        im.as_mut(),
        None,
        Some(u_real.as_mut()),
        par,
        MemStack::new(&mut buffer),
        Default::default(),
    )
    .map_err(|_| OmaError::NoConvergence { what })?;
    // LAPACK's layout: a complex pair (re +- i im, im > 0 first) keeps its eigenvector's real
    // and imaginary parts in columns j and j + 1.
    let (re, im) = (re.column_vector(), im.column_vector());
    let mut values = Vec::with_capacity(n);
    let mut vectors = Mat::<c64>::zeros(n, n);
    let mut j = 0;
    while j < n {
        if im[j] == 0.0 || j + 1 == n {
            values.push(c64::new(re[j], 0.0));
            for i in 0..n {
                vectors[(i, j)] = c64::new(u_real[(i, j)], 0.0);
            }
            j += 1;
        } else {
            values.push(c64::new(re[j], im[j]));
            values.push(c64::new(re[j], -im[j]));
            for i in 0..n {
                vectors[(i, j)] = c64::new(u_real[(i, j)], u_real[(i, j + 1)]);
                vectors[(i, j + 1)] = c64::new(u_real[(i, j)], -u_real[(i, j + 1)]);
            }
            j += 2;
        }
    }
    Ok((values, vectors))
}

/// The eigenvalues (non-increasing) and eigenvectors of a Hermitian matrix (its lower half
/// is read).
pub(crate) fn hermitian_eigen(
    a: MatRef<'_, c64>,
    what: &'static str,
) -> Result<(Vec<f64>, Mat<c64>), OmaError> {
    let n = a.nrows();
    let mut s = Diag::<c64>::zeros(n);
    let mut u = Mat::<c64>::zeros(n, n);
    let par = Par::Seq;
    let mut buffer = MemBuffer::new(evd::self_adjoint_evd_scratch::<c64>(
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
    .map_err(|_| OmaError::NoConvergence { what })?;
    // faer sorts them non-decreasing; the largest first here.
    let values: Vec<f64> = s.column_vector().iter().rev().map(|v| v.re).collect();
    let vectors = Mat::from_fn(n, n, |i, j| u[(i, n - 1 - j)]);
    Ok((values, vectors))
}

/// a b, sequential.
pub(crate) fn product(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = Mat::zeros(a.nrows(), b.ncols());
    matmul(out.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    out
}

/// The least-squares solution X of a X = b through the SVD of a (singular values below
/// `rcond` times the largest are dropped).
pub(crate) fn least_squares(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    what: &'static str,
) -> Result<Mat<f64>, OmaError> {
    let f = thin_svd(a, what)?;
    let rcond = 1e-12 * f.s.first().copied().unwrap_or(0.0);
    let mut ut_b = product(f.u.transpose(), b);
    for (i, &s) in f.s.iter().enumerate() {
        let inv = if s > rcond { 1.0 / s } else { 0.0 };
        for j in 0..ut_b.ncols() {
            ut_b[(i, j)] *= inv;
        }
    }
    Ok(product(f.v.as_ref(), ut_b.as_ref()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svd_reconstructs_and_least_squares_solves_an_overdetermined_system() {
        let a = Mat::from_fn(5, 3, |i, j| {
            ((i * 3 + j) as f64).sin() + (i == j) as u8 as f64
        });
        let f = thin_svd(a.as_ref(), "test").unwrap();
        let us = Mat::from_fn(5, 3, |i, j| f.u[(i, j)] * f.s[j]);
        let back = product(us.as_ref(), f.v.transpose());
        assert!((&back - &a).norm_max() < 1e-13);
        assert!(f.s.windows(2).all(|w| w[0] >= w[1]));
        let x = Mat::from_fn(3, 2, |i, j| (i + 2 * j) as f64 - 1.5);
        let b = product(a.as_ref(), x.as_ref());
        let solved = least_squares(a.as_ref(), b.as_ref(), "test").unwrap();
        assert!((&solved - &x).norm_max() < 1e-12);
    }

    #[test]
    fn eigen_of_a_rotation_is_its_conjugate_pair() {
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let a = Mat::from_fn(2, 2, |i, j| [[c, -s], [s, c]][i][j]);
        let (values, vectors) = real_eigen(a.as_ref(), "test").unwrap();
        for (k, l) in values.iter().enumerate() {
            assert!((l.norm() - 1.0).abs() < 1e-14);
            assert!((l.arg().abs() - 0.3).abs() < 1e-14);
            // A v = lambda v.
            for i in 0..2 {
                let av = a[(i, 0)] * vectors[(0, k)] + a[(i, 1)] * vectors[(1, k)];
                assert!((av - l * vectors[(i, k)]).norm() < 1e-14);
            }
        }
    }

    #[test]
    fn hermitian_eigenvalues_come_largest_first() {
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => c64::new(2.0, 0.0),
            (1, 1) => c64::new(2.0, 0.0),
            (1, 0) => c64::new(0.0, 1.0),
            _ => c64::new(0.0, -1.0),
        });
        let (values, vectors) = hermitian_eigen(a.as_ref(), "test").unwrap();
        assert!((values[0] - 3.0).abs() < 1e-14 && (values[1] - 1.0).abs() < 1e-14);
        for i in 0..2 {
            let av = a[(i, 0)] * vectors[(0, 0)] + a[(i, 1)] * vectors[(1, 0)];
            assert!((av - vectors[(i, 0)] * 3.0).norm() < 1e-14);
        }
    }
}
