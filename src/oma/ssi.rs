//! Covariance-driven stochastic subspace identification, reference-based (Peeters & De Roeck
//! 1999), with the poles of every model order from one SVD.
//!
//! Model: x_{k+1} = A x_k + w_k, y_k = C x_k + v_k, l outputs, r references (a subset of the
//! outputs; all by default).
//! 1. R_j = (1/(N-j)) sum_k y_{k+j} y_ref,k^T (l x r), j = 1 .. 2i-1; R_j = C A^(j-1) G. R_0
//!    (which holds the noise covariance) is not used.
//! 2. The block Toeplitz matrix of i block rows and columns, block (p, q) = R_{i+p-q}
//!    (p, q = 0 .. i-1): T = O_i Gamma_i, (l i) x (r i).
//! 3. T = U S V^T; for order n (even): O = U_n S_n^(1/2).
//! 4. C = the first l rows of O; A = O_up^+ O_down (O without its last / first block row; least
//!    squares through the SVD of O_up).
//! 5. A psi = mu psi; lambda = ln(mu) fs; f = |lambda| / (2 pi); zeta = -Re(lambda) / |lambda|;
//!    shape phi = C psi scaled to its largest entry. One pole per conjugate pair (Im mu > 0);
//!    real eigenvalues (no oscillation) are dropped.

use faer::{Mat, c64};
use rayon::prelude::*;

use crate::kernels;

use super::dense::{least_squares, real_eigen, thin_svd};
use super::mac::{mpc, normalise_to_largest};
use super::{OmaError, Record};

/// The settings of SSI-COV.
#[derive(Clone, Debug, PartialEq)]
pub struct SsiParams {
    /// Block rows i; None: the fewest whose longest lag (2i - 1)/fs spans
    /// [`SsiParams::lag_periods`] periods of the lowest mode of interest (oma.md section 1:
    /// shorter lags bias the lowest mode), and at least enough for the highest order.
    pub block_rows: Option<usize>,
    /// Periods of the lowest mode the longest lag spans when `block_rows` is None.
    pub lag_periods: f64,
    /// The highest model order (even).
    pub max_order: usize,
    /// The step between model orders (even; 2 gives every order).
    pub order_step: usize,
    /// The reference channels (indices into the record); None: every channel.
    pub references: Option<Vec<usize>>,
}

impl Default for SsiParams {
    fn default() -> Self {
        SsiParams {
            block_rows: None,
            lag_periods: 2.5,
            max_order: 60,
            order_step: 2,
            references: None,
        }
    }
}

/// One pole: a model order's estimate of a mode.
#[derive(Clone, Debug, PartialEq)]
pub struct Pole {
    /// The model order it comes from.
    pub order: usize,
    /// Natural frequency |lambda| / (2 pi), Hz.
    pub frequency_hz: f64,
    /// Damping ratio -Re(lambda) / |lambda|.
    pub damping_ratio: f64,
    /// The shape at the channels, scaled to its largest entry (1 + 0i).
    pub shape: Vec<c64>,
    /// Its modal phase collinearity (1: a real mode).
    pub mpc: f64,
}

/// The poles of every model order, lowest order first, each order's poles by frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct SsiPoles {
    /// The block rows used.
    pub block_rows: usize,
    /// The model orders, increasing.
    pub orders: Vec<usize>,
    /// `poles[k]`: the poles of `orders[k]`.
    pub poles: Vec<Vec<Pole>>,
    /// The singular values of the Toeplitz matrix (the largest `max_order`).
    pub singular_values: Vec<f64>,
}

/// The block rows for a lowest frequency of interest: (2i - 1)/fs >= lag_periods / f_min and
/// l i >= max_order + l (so O_up has at least max_order rows).
pub fn block_rows_for(
    params: &SsiParams,
    sample_rate_hz: f64,
    min_frequency_hz: f64,
    channels: usize,
) -> usize {
    if let Some(i) = params.block_rows {
        return i;
    }
    let by_lag = ((params.lag_periods * sample_rate_hz / min_frequency_hz + 1.0) / 2.0).ceil();
    let by_order = (params.max_order + channels).div_ceil(channels.max(1));
    (by_lag as usize).max(by_order).max(2)
}

/// The output correlations R_j (l x r, row-major `r[j][a * refs + b]`) for j = 0 .. max_lag:
/// entry (a, b) is `sum over k of y_a[k + j] y_b[k]` in increasing k, divided by N - j. The sums
/// run over the samples with every entry of R_j at once (an outer product per sample,
/// `kernels::add_outer`, on sample-major copies of the channels), each entry's additions in the
/// same order as its own dot product, so the same bits; the lags are independent and spread
/// over the rayon pool.
fn correlations(record: &Record, refs: &[usize], max_lag: usize) -> Vec<Vec<f64>> {
    let y = record.samples();
    let n = record.len();
    let l = y.len();
    let r = refs.len();
    let by_sample = |channels: &[usize]| -> Vec<f64> {
        (0..n)
            .flat_map(|k| channels.iter().map(move |&c| y[c][k]))
            .collect()
    };
    let outputs = by_sample(&(0..l).collect::<Vec<_>>());
    let references = by_sample(refs);
    (0..=max_lag)
        .into_par_iter()
        .map(|j| {
            // -0.0: the start of `Iterator::sum` for floats.
            let mut acc = vec![-0.0; l * r];
            for k in 0..n - j {
                let x = &outputs[(k + j) * l..(k + j + 1) * l];
                kernels::add_outer(&mut acc, x, &references[k * r..(k + 1) * r]);
            }
            acc.iter_mut().for_each(|v| *v /= (n - j) as f64);
            acc
        })
        .collect()
}

/// Runs SSI-COV for block rows `block_rows` over the orders of `params`.
pub fn ssi_cov(
    record: &Record,
    params: &SsiParams,
    block_rows: usize,
) -> Result<SsiPoles, OmaError> {
    let l = record.channels();
    let refs: Vec<usize> = match &params.references {
        Some(r) => r.clone(),
        None => (0..l).collect(),
    };
    check_params(record, params, &refs, block_rows)?;
    let i = block_rows;
    let r = refs.len();
    let lags = correlations(record, &refs, 2 * i - 1);
    let toeplitz = Mat::from_fn(l * i, r * i, |row, col| {
        let (p, a) = (row / l, row % l);
        let (q, b) = (col / r, col % r);
        lags[i + p - q][a * r + b]
    });
    let f = thin_svd(toeplitz.as_ref(), "the SVD of the Toeplitz matrix")?;
    let (u, s) = (&f.u, &f.s);
    let fs = record.sample_rate_hz();
    let orders: Vec<usize> = (1..=params.max_order / params.order_step)
        .map(|k| k * params.order_step)
        .collect();
    // Each order's fit is independent of the others': the same poles in any schedule.
    let poles = (orders.par_iter())
        .map(|&n| {
            let o = Mat::from_fn(l * i, n, |row, col| u[(row, col)] * s[col].sqrt());
            let up = o.get(..l * (i - 1), ..);
            let down = o.get(l.., ..);
            let a = least_squares(up, down, "the least-squares fit of A")?;
            poles_of(a.as_ref(), o.get(..l, ..), fs, n)
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    Ok(SsiPoles {
        block_rows: i,
        orders,
        poles,
        singular_values: s.iter().take(params.max_order).copied().collect(),
    })
}

fn check_params(
    record: &Record,
    params: &SsiParams,
    refs: &[usize],
    block_rows: usize,
) -> Result<(), OmaError> {
    let l = record.channels();
    let bad = |name: &'static str, value: usize, expected: String| {
        Err(OmaError::Parameter {
            name,
            value: value.to_string(),
            expected,
        })
    };
    if params.order_step == 0 || params.order_step % 2 == 1 {
        return bad("order_step", params.order_step, "an even number".into());
    }
    if params.max_order < params.order_step {
        return bad(
            "max_order",
            params.max_order,
            format!("at least order_step ({})", params.order_step),
        );
    }
    if let Some(&bad_ref) = refs.iter().find(|&&r| r >= l) {
        return bad("references", bad_ref, format!("a channel index below {l}"));
    }
    if refs.is_empty() {
        return bad("references", 0, "at least one channel".into());
    }
    if block_rows < 2 {
        return bad("block_rows", block_rows, "at least 2".into());
    }
    let rank = (refs.len() * block_rows).min(l * (block_rows - 1));
    if params.max_order > rank {
        return bad(
            "max_order",
            params.max_order,
            format!(
                "at most {rank} (references x block rows, outputs x (block rows - 1)) with {block_rows} block rows"
            ),
        );
    }
    let needed = 2 * block_rows * 10;
    if record.len() < needed {
        return Err(OmaError::TooFewSamples {
            samples: record.len(),
            needed,
        });
    }
    Ok(())
}

/// The poles of one order from its A and C.
fn poles_of(
    a: faer::MatRef<'_, f64>,
    c: faer::MatRef<'_, f64>,
    fs: f64,
    order: usize,
) -> Result<Vec<Pole>, OmaError> {
    let (mu, psi) = real_eigen(a, "the eigenvalues of A")?;
    let l = c.nrows();
    let mut out = Vec::new();
    for (k, m) in mu.iter().enumerate() {
        if m.im <= 0.0 || m.norm() == 0.0 {
            continue;
        }
        let lambda = m.ln() * fs;
        let shape: Vec<c64> = (0..l)
            .map(|row| {
                (0..a.nrows())
                    .map(|j| psi[(j, k)] * c[(row, j)])
                    .fold(c64::new(0.0, 0.0), |s, v| s + v)
            })
            .collect();
        let shape = normalise_to_largest(&shape);
        out.push(Pole {
            order,
            frequency_hz: lambda.norm() / std::f64::consts::TAU,
            damping_ratio: -lambda.re / lambda.norm(),
            mpc: mpc(&shape),
            shape,
        });
    }
    out.sort_by(|p, q| p.frequency_hz.total_cmp(&q.frequency_hz));
    Ok(out)
}
