//! Small dense kernels of the hot loops, several independent results at once, each with exactly
//! the operations, in the order, of computing it alone: the same bits, whatever the instruction
//! set the processor offers.
//!
//! A single four-accumulator dot product of ~70 terms is bound by the latency of its additions
//! (each accumulator waits for its previous sum); `L` dot products that share one operand give
//! the processor `L` times as many independent chains and load the shared operand once.
//! [`accumulate4`] returns the four partial sums of each, for the caller's own tail and
//! combination order. On x86_64 it runs with AVX2 when the processor has it (detected once, at
//! run time) and with SSE2 (the baseline) otherwise; other targets use the plain loop. The lanes
//! hold separate products and sums, rounded one operation at a time as the scalar loop rounds
//! them (Rust never fuses a multiply and an add), so every path gives the same bits: the tests
//! compare them with the scalar loop bit for bit.

/// A dot product with four independent accumulators in a fixed order, over the shorter length:
/// sum `k` takes the terms `4c + k`, the terms past the last whole chunk of four go into a tail
/// summed in order, and the result is `(sum0 + sum2) + (sum1 + sum3) + tail`.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let mut ca = a.chunks_exact(4);
    let mut cb = b.chunks_exact(4);
    for (x, y) in (&mut ca).zip(&mut cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    let mut tail = 0.0;
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        tail += x * y;
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

/// [`dot`] of `shared` with each of `others`, computed together: the same bits as one at a time.
#[inline]
pub fn dots<const L: usize>(shared: &[f64], others: [&[f64]; L]) -> [f64; L] {
    if others.iter().any(|o| o.len() != shared.len()) {
        return std::array::from_fn(|l| dot(shared, others[l]));
    }
    let sums = accumulate4(shared, others);
    let whole = shared.len() / 4 * 4;
    std::array::from_fn(|l| {
        let mut tail = 0.0;
        for (x, y) in shared[whole..].iter().zip(&others[l][whole..]) {
            tail += x * y;
        }
        let s = sums[l];
        (s[0] + s[2]) + (s[1] + s[3]) + tail
    })
}

/// The four partial sums of each of `L` dot products of `shared` with `others[l]`, over the
/// first `4 * (n / 4)` terms, `n` the shortest length: sum `k` of lane `l` is
/// `sum over c of shared[4c + k] * others[l][4c + k]`, added in increasing `c` from `0.0`.
#[inline]
pub fn accumulate4<const L: usize>(shared: &[f64], others: [&[f64]; L]) -> [[f64; 4]; L] {
    let n = others.iter().fold(shared.len(), |n, o| n.min(o.len()));
    let chunks = n / 4;
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked above); every pointer read is within the
            // first 4 * chunks elements of its slice.
            return unsafe { x86::accumulate4_avx2(shared, others, chunks) };
        }
        // SAFETY: SSE2 is part of the x86_64 baseline; reads as above.
        unsafe { x86::accumulate4_sse2(shared, others, chunks) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    accumulate4_scalar(shared, others, chunks)
}

/// The plain loop [`accumulate4`] is defined by (and the other targets' path).
pub fn accumulate4_scalar<const L: usize>(
    shared: &[f64],
    others: [&[f64]; L],
    chunks: usize,
) -> [[f64; 4]; L] {
    let mut acc = [[0.0f64; 4]; L];
    for c in 0..chunks {
        let x = &shared[4 * c..4 * c + 4];
        for (a, o) in acc.iter_mut().zip(&others) {
            let y = &o[4 * c..4 * c + 4];
            for k in 0..4 {
                a[k] += x[k] * y[k];
            }
        }
    }
    acc
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    /// [`super::accumulate4`] in one 256-bit register per lane (sums 0..4).
    ///
    /// # Safety
    /// The processor must have AVX2; every slice must hold at least `4 * chunks` elements.
    #[target_feature(enable = "avx2")]
    pub unsafe fn accumulate4_avx2<const L: usize>(
        shared: &[f64],
        others: [&[f64]; L],
        chunks: usize,
    ) -> [[f64; 4]; L] {
        let mut acc = [_mm256_setzero_pd(); L];
        let pointers: [*const f64; L] = std::array::from_fn(|l| others[l].as_ptr());
        for c in 0..chunks {
            // SAFETY: 4c + 3 < 4 chunks <= every length (the caller's promise).
            unsafe {
                let x = _mm256_loadu_pd(shared.as_ptr().add(4 * c));
                for l in 0..L {
                    let y = _mm256_loadu_pd(pointers[l].add(4 * c));
                    acc[l] = _mm256_add_pd(acc[l], _mm256_mul_pd(x, y));
                }
            }
        }
        let mut out = [[0.0; 4]; L];
        for l in 0..L {
            // SAFETY: `out[l]` holds four f64.
            unsafe { _mm256_storeu_pd(out[l].as_mut_ptr(), acc[l]) };
        }
        out
    }

    /// [`super::combine`]: blocks of eight registers (32 entries), then the rest in
    /// one pass of up to eight registers, the last one ending at the last entry (it may
    /// overlap the one before: an entry computed twice gets the same bits twice). Fewer than
    /// four entries take the plain loop.
    ///
    /// # Safety
    /// The processor must have AVX2; every column must be at least as long as `out`.
    #[target_feature(enable = "avx2")]
    pub unsafe fn combine_avx2<'a>(
        out: &mut [f64],
        terms: usize,
        term: impl Fn(usize) -> Option<(f64, &'a [f64])> + Copy,
    ) {
        let n = out.len();
        if n < 4 {
            return super::combine_plain(out, terms, term);
        }
        let mut i = 0;
        while i + 32 <= n {
            // SAFETY: every start + 3 < n (the caller's lengths).
            unsafe { combine_block::<8>(out, std::array::from_fn(|v| i + 4 * v), terms, term) };
            i += 32;
        }
        let rest = n - i;
        let starts = |v: usize| (i + 4 * v).min(n - 4);
        // SAFETY: as above: every start is at most n - 4.
        unsafe {
            match rest.div_ceil(4) {
                0 => {}
                1 => combine_block::<1>(out, std::array::from_fn(starts), terms, term),
                2 => combine_block::<2>(out, std::array::from_fn(starts), terms, term),
                3 => combine_block::<3>(out, std::array::from_fn(starts), terms, term),
                4 => combine_block::<4>(out, std::array::from_fn(starts), terms, term),
                5 => combine_block::<5>(out, std::array::from_fn(starts), terms, term),
                6 => combine_block::<6>(out, std::array::from_fn(starts), terms, term),
                7 => combine_block::<7>(out, std::array::from_fn(starts), terms, term),
                _ => combine_block::<8>(out, std::array::from_fn(starts), terms, term),
            }
        }
    }

    /// `V` registers of [`super::combine`], at entries `starts[v]..starts[v] + 4`.
    ///
    /// # Safety
    /// The processor must have AVX2; every start + 3 must be below `out.len()` and every
    /// column's length.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn combine_block<'a, const V: usize>(
        out: &mut [f64],
        starts: [usize; V],
        terms: usize,
        term: impl Fn(usize) -> Option<(f64, &'a [f64])> + Copy,
    ) {
        let mut acc = [_mm256_setzero_pd(); V];
        for (c, x) in (0..terms).filter_map(term) {
            let (scale, x) = (_mm256_set1_pd(c), x.as_ptr());
            for (a, start) in acc.iter_mut().zip(starts) {
                // SAFETY: start + 3 < the column's length (the caller's promise).
                let y = unsafe { _mm256_loadu_pd(x.add(start)) };
                *a = _mm256_add_pd(*a, _mm256_mul_pd(scale, y));
            }
        }
        for (a, start) in acc.iter().zip(starts) {
            // SAFETY: start + 3 < out.len().
            unsafe { _mm256_storeu_pd(out.as_mut_ptr().add(start), *a) };
        }
    }

    /// [`super::accumulate4`] in two 128-bit registers per lane (sums 0, 1 and 2, 3).
    ///
    /// # Safety
    /// Every slice must hold at least `4 * chunks` elements (SSE2 is x86_64's baseline).
    pub unsafe fn accumulate4_sse2<const L: usize>(
        shared: &[f64],
        others: [&[f64]; L],
        chunks: usize,
    ) -> [[f64; 4]; L] {
        // SAFETY: SSE2 is x86_64's baseline.
        let (mut low, mut high) = unsafe { ([_mm_setzero_pd(); L], [_mm_setzero_pd(); L]) };
        let pointers: [*const f64; L] = std::array::from_fn(|l| others[l].as_ptr());
        for c in 0..chunks {
            // SAFETY: as above.
            unsafe {
                let p = shared.as_ptr().add(4 * c);
                let (x0, x1) = (_mm_loadu_pd(p), _mm_loadu_pd(p.add(2)));
                for l in 0..L {
                    let q = pointers[l].add(4 * c);
                    low[l] = _mm_add_pd(low[l], _mm_mul_pd(x0, _mm_loadu_pd(q)));
                    high[l] = _mm_add_pd(high[l], _mm_mul_pd(x1, _mm_loadu_pd(q.add(2))));
                }
            }
        }
        let mut out = [[0.0; 4]; L];
        for l in 0..L {
            // SAFETY: `out[l]` holds four f64.
            unsafe {
                _mm_storeu_pd(out[l].as_mut_ptr(), low[l]);
                _mm_storeu_pd(out[l].as_mut_ptr().add(2), high[l]);
            }
        }
        out
    }
}

/// `y[i] += scale * x[i]` over the shorter length (one multiply and one add per element, as the
/// plain loop), with AVX2 when the processor has it.
#[inline]
pub fn axpy(y: &mut [f64], scale: f64, x: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2 (checked above).
        return unsafe { axpy_avx2(y, scale, x) };
    }
    axpy_plain(y, scale, x);
}

#[inline(always)]
fn axpy_plain(y: &mut [f64], scale: f64, x: &[f64]) {
    for (o, v) in y.iter_mut().zip(x) {
        *o += scale * v;
    }
}

/// [`axpy_plain`] compiled for AVX2 (the compiler vectorises it four wide).
///
/// # Safety
/// The processor must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn axpy_avx2(y: &mut [f64], scale: f64, x: &[f64]) {
    axpy_plain(y, scale, x);
}

/// `out = sum over l of c_l x_l` for the terms `term(l) = Some((c_l, x_l))`, l in 0..`terms`
/// (`None`: no term), with the bits of `out.fill(0.0)` followed by
/// [`axpy`]`(out, c_l, x_l)` for each term in order (every x at least as long as `out`), but
/// without writing `out` back after each term: up to 32 entries are summed in registers at a
/// time, as many independent chains of additions (AVX2 when the processor has it).
#[inline]
pub fn combine<'a>(
    out: &mut [f64],
    terms: usize,
    term: impl Fn(usize) -> Option<(f64, &'a [f64])> + Copy,
) {
    for l in 0..terms {
        if let Some((_, x)) = term(l) {
            assert!(
                x.len() >= out.len(),
                "combine: term {l} is shorter than the output"
            );
        }
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2 (checked above); the lengths are checked above.
        return unsafe { x86::combine_avx2(out, terms, term) };
    }
    combine_plain(out, terms, term);
}

/// [`combine`] of the columns `column(j)` with the nonzero coefficients: the dense inverse's
/// product with a vector (`A^-1 b`, the zeros of b skipped as the axpys skipped them).
#[inline]
pub fn combine_nonzero<'a>(
    out: &mut [f64],
    coefficients: &[f64],
    column: impl Fn(usize) -> &'a [f64] + Copy,
) {
    combine(out, coefficients.len(), |j| {
        let c = coefficients[j];
        (c != 0.0).then(|| (c, column(j)))
    });
}

/// [`combine`]'s plain loop.
#[inline(always)]
fn combine_plain<'a>(
    out: &mut [f64],
    terms: usize,
    term: impl Fn(usize) -> Option<(f64, &'a [f64])>,
) {
    for (i, o) in out.iter_mut().enumerate() {
        let mut acc = 0.0;
        for (c, x) in (0..terms).filter_map(&term) {
            acc += c * x[i];
        }
        *o = acc;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values spread over many binades with both signs, so that any change in the order or the
    /// rounding of the sums would show in the bits.
    fn values(len: usize, seed: u64) -> Vec<f64> {
        let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        (0..len)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let mantissa = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                mantissa * 2f64.powi((state % 41) as i32 - 20)
            })
            .collect()
    }

    fn bits<const L: usize>(sums: [[f64; 4]; L]) -> Vec<u64> {
        sums.iter().flatten().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn every_path_gives_the_scalar_loops_bits() {
        for n in [0, 3, 4, 5, 71, 72, 130] {
            let shared = values(n, 1);
            let others: Vec<Vec<f64>> = (0..8).map(|l| values(n + l % 3, 10 + l as u64)).collect();
            let eight: [&[f64]; 8] = std::array::from_fn(|l| &others[l][..]);
            let chunks = n / 4;
            let scalar = accumulate4_scalar(&shared, eight, chunks);
            assert_eq!(bits(accumulate4(&shared, eight)), bits(scalar), "n = {n}");
            // One lane is the single dot product's own loop.
            let one = accumulate4(&shared, [eight[3]]);
            assert_eq!(bits(one), bits([scalar[3]]), "n = {n}");
            #[cfg(target_arch = "x86_64")]
            {
                // SAFETY: SSE2 is x86_64's baseline; lengths >= 4 chunks.
                let sse2 = unsafe { x86::accumulate4_sse2(&shared, eight, chunks) };
                assert_eq!(bits(sse2), bits(scalar), "n = {n}");
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: as above, and the processor has AVX2.
                    let avx2 = unsafe { x86::accumulate4_avx2(&shared, eight, chunks) };
                    assert_eq!(bits(avx2), bits(scalar), "n = {n}");
                }
            }
        }
    }

    #[test]
    fn dots_are_the_single_dots() {
        for n in [0, 2, 4, 7, 71] {
            let shared = values(n, 5);
            let others: Vec<Vec<f64>> = (0..4).map(|l| values(n, 20 + l as u64)).collect();
            let four: [&[f64]; 4] = std::array::from_fn(|l| &others[l][..]);
            let together = dots(&shared, four);
            for l in 0..4 {
                assert_eq!(
                    together[l].to_bits(),
                    dot(&shared, four[l]).to_bits(),
                    "n = {n}"
                );
                // The product commutes: the shared operand may be either one.
                assert_eq!(
                    together[l].to_bits(),
                    dot(four[l], &shared).to_bits(),
                    "n = {n}"
                );
            }
        }
        // Unequal lengths: each its own shorter length, as `dot`.
        let (a, b, c) = (values(9, 1), values(6, 2), values(9, 3));
        let two = dots(&a, [&b[..], &c[..]]);
        assert_eq!(
            [two[0].to_bits(), two[1].to_bits()],
            [dot(&a, &b).to_bits(), dot(&a, &c).to_bits()]
        );
    }

    #[test]
    fn the_four_sums_are_the_strided_partial_sums() {
        // 1..=9 against ones: sums of 1+5, 2+6, 3+7, 4+8; the ninth term is the caller's tail.
        let shared: Vec<f64> = (1..=9).map(f64::from).collect();
        let ones = [1.0; 9];
        assert_eq!(accumulate4(&shared, [&ones[..]]), [[6.0, 8.0, 10.0, 12.0]]);
    }

    #[test]
    fn combine_is_zeros_then_one_axpy_per_term() {
        for n in [0, 3, 4, 5, 31, 32, 33, 63, 71, 100] {
            let xs: Vec<Vec<f64>> = (0..9).map(|l| values(n + l % 2, 40 + l as u64)).collect();
            let mut c: Vec<f64> = values(9, 7);
            c[4] = 0.0;
            c[6] = -0.0;
            let column = |j: usize| &xs[j][..];
            let b = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            // Every term (zero coefficients add their signed zeros), but term 2.
            let term = |l: usize| (l != 2).then(|| (c[l], column(l)));
            let mut expected = vec![0.0; n];
            for (c, x) in (0..9).filter_map(term) {
                axpy_plain(&mut expected, c, x);
            }
            let mut got = vec![f64::NAN; n];
            combine(&mut got, 9, term);
            assert_eq!(b(&got), b(&expected), "n = {n}");
            let mut plain = vec![f64::NAN; n];
            combine_plain(&mut plain, 9, term);
            assert_eq!(b(&plain), b(&expected), "n = {n}");
            // The nonzero coefficients only.
            let mut expected = vec![0.0; n];
            for (j, c) in c.iter().enumerate().filter(|(_, c)| **c != 0.0) {
                axpy_plain(&mut expected, *c, column(j));
            }
            let mut got = vec![f64::NAN; n];
            combine_nonzero(&mut got, &c, column);
            assert_eq!(b(&got), b(&expected), "n = {n}");
        }
    }

    #[test]
    fn axpy_is_the_plain_loop() {
        let x = values(71, 3);
        let mut y = values(71, 4);
        let mut expected = y.clone();
        for (o, v) in expected.iter_mut().zip(&x) {
            *o += -1.7 * v;
        }
        axpy(&mut y, -1.7, &x);
        let b = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(b(&y), b(&expected));
    }
}
