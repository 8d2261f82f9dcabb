//! Dense Cholesky factorisation of small symmetric matrices in packed lower storage, f64, with a
//! reported diagonal-jitter fallback for matrices that are not numerically positive definite.
//!
//! Storage: row-major lower triangle, element (i, k) with k <= i at `i (i + 1) / 2 + k`, so that
//! every row is contiguous and the factorisation is a sequence of contiguous dot products
//! (Cholesky-Banachiewicz), which the compiler vectorises. The operation order is fixed, so the
//! result does not depend on anything but the input.

/// The number of stored elements of an `n x n` packed lower triangle.
pub fn packed_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// The offset of row `i` in packed lower storage.
pub fn row_start(i: usize) -> usize {
    i * (i + 1) / 2
}

/// The diagonal jitters tried, in order, when a matrix is not positive definite: the matrix
/// becomes (A + delta I) / (1 + delta), which keeps a unit diagonal unit.
pub const JITTERS: [f64; 5] = [1e-12, 1e-10, 1e-8, 1e-6, 1e-4];

/// The fixed-order dot product of the factorisation and its users (see [`crate::kernels`]).
pub use crate::kernels::dot;

/// Factors the packed lower matrix `a` (`n x n`) in place into L with L L^T = A. On failure
/// returns the row whose pivot was not positive; `a` is then partly overwritten.
pub fn factor_in_place(a: &mut [f64], n: usize) -> Result<(), usize> {
    factor_skyline(a, n, 0.0)
}

/// The first column of each row whose entry exceeds `cutoff` in magnitude (the row's envelope:
/// the leading entries below it are treated as zero), written into `first`.
pub fn envelope(a: &[f64], n: usize, cutoff: f64, first: &mut Vec<usize>) {
    first.clear();
    first.extend((0..n).map(|i| {
        let row = &a[row_start(i)..row_start(i) + i];
        // Whole chunks are tested without a branch per entry (vectorised); the first chunk that
        // holds a larger entry is then searched.
        let mut start = 0;
        for chunk in row.chunks(ENVELOPE_CHUNK) {
            if chunk.iter().fold(false, |any, v| any | (v.abs() > cutoff)) {
                return start + chunk.iter().position(|v| v.abs() > cutoff).unwrap_or(0);
            }
            start += chunk.len();
        }
        i
    }));
}

/// The entries [`envelope`] tests at once.
const ENVELOPE_CHUNK: usize = 8;

/// Envelope (skyline) Cholesky: the leading entries of each row of magnitude `<= cutoff` are set
/// to zero, then the matrix is factored exactly. L keeps the envelope of A (no fill-in before a
/// row's first entry), so each dot product runs over the overlap of two envelopes only. With
/// `cutoff = 0` this is the dense factorisation of `a` itself.
pub fn factor_skyline(a: &mut [f64], n: usize, cutoff: f64) -> Result<(), usize> {
    factor_skyline_with(a, n, cutoff, &mut Vec::with_capacity(n))
}

/// [`factor_skyline`] with the caller's scratch: on return `first` holds the envelope used (row
/// i of L is zero before column `first[i]`).
///
/// Rows are factored [`ROW_BLOCK`] at a time, their entries in lockstep: entry (i, k) is
/// (a_ik - dot(L_i[from..k], L_k[from..k])) / L_kk, a chain of dependent divisions along the row,
/// and the rows of a block depend on each other only from the block's first column on, so
/// interleaving them gives the processor independent chains; where the block's dots for column k
/// share their range they are computed together ([`crate::kernels::dots`]). Every entry is
/// computed by exactly the operations, in the order, of the row-by-row Cholesky-Banachiewicz
/// (tested to the bit).
pub fn factor_skyline_with(
    a: &mut [f64],
    n: usize,
    cutoff: f64,
    first: &mut Vec<usize>,
) -> Result<(), usize> {
    debug_assert_eq!(a.len(), packed_len(n));
    envelope(a, n, cutoff, first);
    for i in (0..n).step_by(ROW_BLOCK) {
        factor_row_block(a, i, ROW_BLOCK.min(n - i), first)?;
    }
    Ok(())
}

/// The rows factored together by [`factor_skyline_with`].
const ROW_BLOCK: usize = 8;

/// L_ik = (a_ik - dot(L_i[from..k], L_k[from..k])) / L_kk.
#[inline]
fn update_entry(row_i: &mut [f64], row_k: &[f64], k: usize, from: usize) {
    let s = row_i[k] - dot(&row_i[from..k], &row_k[from..k]);
    row_i[k] = s / row_k[k];
}

/// The pivot of row i: L_ii = sqrt(a_ii - dot(L_i[fi..i], L_i[fi..i])), or `Err(i)`.
#[inline]
fn finish_row(row_i: &mut [f64], i: usize, fi: usize) -> Result<(), usize> {
    let pivot = row_i[i] - dot(&row_i[fi..i], &row_i[fi..i]);
    if pivot.is_nan() || pivot <= 0.0 {
        return Err(i);
    }
    row_i[i] = pivot.sqrt();
    Ok(())
}

/// Rows i..i + count (count <= [`ROW_BLOCK`]) of the factorisation, rows 0..i being done: first
/// their columns before i, in lockstep, then the block's own triangle row by row.
fn factor_row_block(a: &mut [f64], i: usize, count: usize, first: &[usize]) -> Result<(), usize> {
    let ri = row_start(i);
    let (done, block) = a.split_at_mut(ri);
    // Row i + t (t < count) of the block: its first i + t + 1 elements after row i + t - 1.
    let mut rows: [&mut [f64]; ROW_BLOCK] = Default::default();
    let mut rest = block;
    for (t, row) in rows.iter_mut().enumerate().take(count) {
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(i + t + 1);
        head[..first[i + t]].fill(0.0);
        *row = head;
        rest = tail;
    }
    let from_k = first[i..i + count].iter().copied().min().unwrap_or(i);
    let last_first = first[i..i + count].iter().copied().max().unwrap_or(i);
    for k in from_k..i {
        let rk = row_start(k);
        let row_k = &done[rk..rk + k + 1];
        let fk = first[k];
        if count == ROW_BLOCK && last_first <= fk {
            // Every row's dot runs over fk..k: the block's dots share row k and are computed
            // together (the same bits as one at a time).
            let sums: [f64; ROW_BLOCK] =
                crate::kernels::dots(&row_k[fk..k], std::array::from_fn(|t| &rows[t][fk..k]));
            for (row, sum) in rows.iter_mut().zip(sums) {
                let s = row[k] - sum;
                row[k] = s / row_k[k];
            }
            continue;
        }
        for (t, row) in rows.iter_mut().enumerate().take(count) {
            let f = first[i + t];
            if k >= f {
                update_entry(row, row_k, k, f.max(first[k]));
            }
        }
    }
    for t in 0..count {
        let (before, after) = rows.split_at_mut(t);
        let row = &mut *after[0];
        let f = first[i + t];
        for (s, row_k) in before.iter().enumerate() {
            let k = i + s;
            if k >= f {
                update_entry(row, row_k, k, f.max(first[k]));
            }
        }
        finish_row(row, i + t, f)?;
    }
    Ok(())
}

/// Factors `original` into `work` (same length); if it is not positive definite, retries with
/// each of [`JITTERS`]. Returns the jitter used (0 when none was needed), or the largest jitter
/// tried when every attempt failed. On success `first` holds the envelope of `work` (see
/// [`factor_skyline_with`]).
pub fn factor_with_jitter(
    original: &[f64],
    work: &mut [f64],
    n: usize,
    cutoff: f64,
    first: &mut Vec<usize>,
) -> Result<f64, f64> {
    work.copy_from_slice(original);
    if factor_skyline_with(work, n, cutoff, first).is_ok() {
        return Ok(0.0);
    }
    for jitter in JITTERS {
        work.copy_from_slice(original);
        let scale = 1.0 / (1.0 + jitter);
        for i in 0..n {
            work[row_start(i) + i] += jitter;
        }
        work.iter_mut().for_each(|x| *x *= scale);
        if factor_skyline_with(work, n, cutoff, first).is_ok() {
            return Ok(jitter);
        }
    }
    // Last resort (reference/wind.md section 3): the coherence matrix with its negative
    // eigenvalues clipped to zero and its unit diagonal restored (points at different heights:
    // exp(-f D / U_m) with a U_m per pair need not be positive definite), then the jitters again.
    // Reported as the larger of the jitter and the largest clipped eigenvalue's magnitude.
    let (clipped, magnitude) = clip_negative_eigenvalues(original, n);
    for jitter in JITTERS {
        work.copy_from_slice(&clipped);
        let scale = 1.0 / (1.0 + jitter);
        for i in 0..n {
            work[row_start(i) + i] += jitter;
        }
        work.iter_mut().for_each(|x| *x *= scale);
        if factor_skyline_with(work, n, cutoff, first).is_ok() {
            return Ok(jitter.max(magnitude));
        }
    }
    Err(JITTERS[JITTERS.len() - 1].max(magnitude))
}

/// A packed-lower symmetric matrix with unit diagonal, its negative eigenvalues set to zero and
/// rescaled to unit diagonal again (sequential, deterministic); and the largest clipped
/// eigenvalue's magnitude.
fn clip_negative_eigenvalues(packed: &[f64], n: usize) -> (Vec<f64>, f64) {
    use faer::diag::Diag;
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::{self, ComputeEigenvectors};
    use faer::{Mat, Par};
    let a = Mat::<f64>::from_fn(n, n, |i, j| {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        packed[row_start(r) + c]
    });
    let mut values = Diag::<f64>::zeros(n);
    let mut vectors = Mat::<f64>::zeros(n, n);
    let mut buffer = MemBuffer::new(evd::self_adjoint_evd_scratch::<f64>(
        n,
        ComputeEigenvectors::Yes,
        Par::Seq,
        Default::default(),
    ));
    let solved = evd::self_adjoint_evd(
        a.as_ref(),
        values.as_mut(),
        Some(vectors.as_mut()),
        Par::Seq,
        MemStack::new(&mut buffer),
        Default::default(),
    );
    if solved.is_err() {
        return (packed.to_vec(), 0.0);
    }
    let lambda: Vec<f64> = (0..n).map(|k| values.column_vector()[k]).collect();
    let magnitude = lambda.iter().fold(0.0_f64, |m, l| m.max(-l));
    let mut out = vec![0.0; packed.len()];
    for r in 0..n {
        for c in 0..=r {
            out[row_start(r) + c] = (0..n)
                .map(|k| vectors[(r, k)] * lambda[k].max(0.0) * vectors[(c, k)])
                .sum();
        }
    }
    let diagonal: Vec<f64> = (0..n)
        .map(|i| out[row_start(i) + i].max(1e-300).sqrt())
        .collect();
    for r in 0..n {
        for c in 0..=r {
            out[row_start(r) + c] /= diagonal[r] * diagonal[c];
        }
    }
    (out, magnitude)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// L L^T reproduces a random SPD matrix (B B^T + n I) to rounding.
    #[test]
    fn factor_reproduces_the_matrix() {
        let n = 13;
        let b: Vec<f64> = (0..n * n)
            .map(|i| ((i * 37 % 101) as f64) / 50.0 - 1.0)
            .collect();
        let full = |i: usize, k: usize| -> f64 {
            (0..n).map(|j| b[i * n + j] * b[k * n + j]).sum::<f64>()
                + if i == k { n as f64 } else { 0.0 }
        };
        let mut a = vec![0.0; packed_len(n)];
        for i in 0..n {
            for k in 0..=i {
                a[row_start(i) + k] = full(i, k);
            }
        }
        factor_in_place(&mut a, n).unwrap();
        for i in 0..n {
            for k in 0..=i {
                let llt = dot(
                    &a[row_start(i)..row_start(i) + k + 1],
                    &a[row_start(k)..row_start(k) + k + 1],
                );
                assert!((llt - full(i, k)).abs() < 1e-12 * full(i, i), "({i}, {k})");
            }
        }
    }

    /// The skyline factorisation of a matrix with a zero leading block per row equals the dense
    /// one, and small leading entries are dropped only up to the cutoff.
    #[test]
    fn skyline_equals_dense_on_a_banded_matrix() {
        let n = 20;
        let mut a = vec![0.0; packed_len(n)];
        for i in 0..n {
            for k in 0..=i {
                let d = (i - k) as f64;
                // A KMS matrix rho^|i-k| with rho = 0.1: entries fall below 1e-12 after 12.
                a[row_start(i) + k] = 0.1f64.powf(d);
            }
        }
        let mut dense = a.clone();
        factor_in_place(&mut dense, n).unwrap();
        let mut sky = a.clone();
        factor_skyline(&mut sky, n, 1e-30).unwrap();
        for (x, y) in dense.iter().zip(&sky) {
            assert!((x - y).abs() < 1e-15, "{x} vs {y}");
        }
        // The analytic factor of the KMS matrix: L_i0 = rho^i, L_ik = rho^(i-k) sqrt(1 - rho^2).
        let c = 0.99f64.sqrt();
        for i in 0..n {
            for k in 0..=i {
                let want = 0.1f64.powi((i - k) as i32) * if k == 0 { 1.0 } else { c };
                assert!((dense[row_start(i) + k] - want).abs() < 1e-15, "({i}, {k})");
            }
        }
        // A cutoff of 1e-12 drops the entries rho^12 and beyond: L changes by less than 1e-11.
        let mut sky = a.clone();
        factor_skyline(&mut sky, n, 1e-12).unwrap();
        for (x, y) in dense.iter().zip(&sky) {
            assert!((x - y).abs() < 1e-11, "{x} vs {y}");
        }
    }

    /// The blocked factor (rows in lockstep, a block's dots together where they share their
    /// range) is the row-by-row Cholesky-Banachiewicz to the bit, on a skyline whose envelope
    /// varies from row to row and a size that is not a whole number of blocks.
    #[test]
    fn blocked_factor_is_the_row_by_row_factor_to_the_bit() {
        let n = 61;
        // A coherence-like matrix exp(-|x_i - x_k| / 6) over uneven points, cut at 1e-3.
        let x: Vec<f64> = (0..n)
            .map(|i| i as f64 + 0.37 * ((i * 7 % 5) as f64))
            .collect();
        let mut a = vec![0.0; packed_len(n)];
        for i in 0..n {
            for k in 0..=i {
                a[row_start(i) + k] = (-(x[i] - x[k]).abs() / 6.0).exp();
            }
        }
        let cutoff = 1e-3;
        let mut first = Vec::new();
        let mut blocked = a.clone();
        factor_skyline_with(&mut blocked, n, cutoff, &mut first).unwrap();
        assert!(first.windows(2).any(|w| w[0] != w[1]) && first[n - 1] > 0);
        let mut plain = a.clone();
        for i in 0..n {
            let ri = row_start(i);
            plain[ri..ri + first[i]].fill(0.0);
            for k in first[i]..i {
                let rk = row_start(k);
                let from = first[i].max(first[k]);
                let d = dot(&plain[ri + from..ri + k], &plain[rk + from..rk + k]);
                plain[ri + k] = (plain[ri + k] - d) / plain[rk + k];
            }
            let d = dot(&plain[ri + first[i]..ri + i], &plain[ri + first[i]..ri + i]);
            plain[ri + i] = (plain[ri + i] - d).sqrt();
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&blocked), bits(&plain));
    }

    /// A rank-one all-ones matrix (coherence at f = 0) fails, the fallback jitter rescues it.
    #[test]
    fn singular_matrix_needs_and_reports_jitter() {
        let n = 5;
        let a = vec![1.0; packed_len(n)];
        assert!(factor_in_place(&mut a.clone(), n).is_err());
        let mut work = a.clone();
        let jitter = factor_with_jitter(&a, &mut work, n, 0.0, &mut Vec::new()).unwrap();
        assert!(jitter > 0.0);
        // An indefinite matrix (eigenvalues 3 and -1) fails with every jitter; the last resort
        // clips the -1 eigenvalue and reports its magnitude.
        let mut a = vec![0.0; packed_len(2)];
        a[0] = 1.0;
        a[1] = 2.0;
        a[2] = 1.0;
        let mut work = a.clone();
        let reported = factor_with_jitter(&a, &mut work, 2, 0.0, &mut Vec::new()).unwrap();
        assert!((reported - 1.0).abs() < 1e-9, "{reported}");
    }
}
