//! The Veers (1988) spectral-representation generator of a turbulent wind field at an arbitrary
//! set of points (reference/wind.md section 4, verified; the method TurbSim and PyConTurb use).
//!
//! For each component n in (u, v, w) and each frequency f_m = m df, m = 1..=M, df = 1/T:
//! 1. S_jk(f) = sqrt(S_jj S_kk) Coh_jk(f); Coh = L L^T (Cholesky, f64);
//!    H = diag(sqrt(S_jj df / 2)) L, so that H H^T = S df / 2 exactly.
//! 2. X_j(f_m) = sum_{k <= j} H_jk e^(i theta_km), theta independent uniform phases.
//! 3. X(0) = 0 (the mean is added by the user of the field), the Nyquist bin (even step counts)
//!    and every bin above the cut-off are zero; x_j = inverse real FFT of X_j times the step count
//!    (numpy's convention), i.e. x_j(t_n) = 2 Re sum_m X_j(f_m) e^(2 pi i m n / N_t).
//!    The series is periodic with period T. Its variance is sum_m S_jj(f_m) df: the band-limited
//!    target.
//!
//! **Draw order** (stream [`super::WIND_STREAM`] of [`crate::rng::stream`]): for component in
//! u, v, w; for m in 1..=M; for column k in 0..N: one `next_u64`, turned into a phase by the top
//! 53 bits (`theta = 2 pi (x >> 11) / 2^53`). The parallel generator seeks the ChaCha stream to each
//! block's word offset (`set_word_pos`), which yields exactly these bytes: the output is
//! bit-identical for any thread count and equal to the sequential [`reference::generate`].
//!
//! **Parallelism**: the frequencies of each component are cut into fixed blocks of
//! [`FREQ_BLOCK`] (independent of the thread count), processed by rayon; then one inverse FFT per
//! (component, point), also in parallel. Within a block the coherence exp(-f_m r_jk) is computed by
//! `exp` at the block's first frequency and by the exact recurrence exp(-f_(m+1) r) =
//! exp(-f_m r) exp(-df r) after it (relative error below 1e-14), which replaces N^2/2 `exp` calls
//! per frequency by multiplications.
//!
//! **Fallback**: a coherence matrix that is not numerically positive definite is factored with
//! a diagonal jitter (see [`super::cholesky::JITTERS`]); every use is reported in
//! [`WindField::fallbacks`].

use rayon::prelude::*;
use realfft::RealFftPlanner;
use realfft::num_complex::Complex64;

use super::cholesky::{self, packed_len, row_start};
pub use super::time_grid::TimeGrid;
use super::{
    Component, Davenport, ExcitationError, MeanWind, Turbulence, WIND_STREAM, phase_from_u64,
    require_positive,
};
use crate::kernels;

/// The number of frequencies per parallel work block (fixed: determinism does not depend on it,
/// only performance; the recurrence of the coherence restarts at each block).
pub const FREQ_BLOCK: usize = 32;

/// Coherences at or below this value that lead a row of the coherence matrix (all the columns
/// before the first larger one) are taken as zero, and the factorisation skips them (envelope
/// Cholesky, [`cholesky::factor_skyline`]). The matrix factored differs from the exact one by at
/// most 1e-20 per entry, four orders of magnitude below the rounding of its unit diagonal (1.1e-16):
/// the field is the exact one to rounding, while at high frequencies (where distant points are
/// uncorrelated) the work falls from N^3/6 to about N b^2/2 for an envelope of width b.
pub const COHERENCE_CUTOFF: f64 = 1e-20;

/// A validated description of a wind field: points, their mean speeds and turbulence, coherence
/// and the time grid. Per-point mean speeds and sigmas let the points have different heights.
#[derive(Clone, Debug, PartialEq)]
pub struct WindSpec {
    /// Point positions in the bridge frame (x along the deck, y across, z up), m.
    pub points_m: Vec<[f64; 3]>,
    /// Mean wind speed at each point, m/s.
    pub mean_speed_mps: Vec<f64>,
    /// (sigma_u, sigma_v, sigma_w) at each point, m/s.
    pub sigma_mps: Vec<[f64; 3]>,
    /// Integral length scales L_u, L_v, L_w, m (the same at every point).
    pub length_scales_m: [f64; 3],
    /// A_u, A_v, A_w of the Kaimal-type spectrum.
    pub spectrum_a: [f64; 3],
    /// The coherence model.
    pub coherence: Davenport,
    /// The time grid.
    pub grid: TimeGrid,
}

/// One use of the Cholesky fallback.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fallback {
    /// The component.
    pub component: Component,
    /// The frequency, Hz.
    pub freq_hz: f64,
    /// The diagonal jitter added (relative to the unit diagonal).
    pub jitter: f64,
}

impl WindSpec {
    /// A validated specification. Field paths in errors: `points[i]`, `mean_speed_mps[i]`, ...
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        points_m: Vec<[f64; 3]>,
        mean_speed_mps: Vec<f64>,
        sigma_mps: Vec<[f64; 3]>,
        length_scales_m: [f64; 3],
        spectrum_a: [f64; 3],
        coherence: Davenport,
        grid: TimeGrid,
    ) -> Result<WindSpec, ExcitationError> {
        validate_points(&points_m, "points")?;
        if mean_speed_mps.len() != points_m.len() || sigma_mps.len() != points_m.len() {
            return Err(ExcitationError::invalid(
                "mean_speed_mps",
                format!(
                    "{} mean speeds and {} sigmas for {} points: expected one per point",
                    mean_speed_mps.len(),
                    sigma_mps.len(),
                    points_m.len()
                ),
            ));
        }
        for (i, u) in mean_speed_mps.iter().enumerate() {
            require_positive(&format!("mean_speed_mps[{i}]"), *u)?;
        }
        for (i, s) in sigma_mps.iter().enumerate() {
            for (c, v) in s.iter().enumerate() {
                require_positive(&format!("sigma_mps[{i}][{c}]"), *v)?;
            }
        }
        for (c, l) in length_scales_m.iter().enumerate() {
            require_positive(&format!("length_scales_m[{c}]"), *l)?;
        }
        for (c, a) in spectrum_a.iter().enumerate() {
            require_positive(&format!("spectrum_a[{c}]"), *a)?;
        }
        coherence.validate("coherence")?;
        Ok(WindSpec {
            points_m,
            mean_speed_mps,
            sigma_mps,
            length_scales_m,
            spectrum_a,
            coherence,
            grid,
        })
    }

    /// Mean speeds and sigmas from the EN 1991-1-4 profile at each point's height above the
    /// ground beneath it: `heights_m[i]` (errors name `heights_m[i]`), or with `None` the
    /// point's z (a flat ground at z = 0; errors name `points[i]`). The positions stay the
    /// coherence's geometry either way.
    pub fn from_profile(
        points_m: Vec<[f64; 3]>,
        heights_m: Option<Vec<f64>>,
        mean_wind: &MeanWind,
        turbulence: &Turbulence,
        coherence: Davenport,
        grid: TimeGrid,
    ) -> Result<WindSpec, ExcitationError> {
        validate_points(&points_m, "points")?;
        turbulence.validate("turbulence")?;
        let (heights, name) = match heights_m {
            Some(h) if h.len() != points_m.len() => {
                return Err(ExcitationError::invalid(
                    "heights_m",
                    format!(
                        "{} heights for {} points: expected one per point",
                        h.len(),
                        points_m.len()
                    ),
                ));
            }
            Some(h) => (h, "heights_m"),
            None => (points_m.iter().map(|p| p[2]).collect(), "points"),
        };
        let mut speeds = Vec::with_capacity(points_m.len());
        let mut sigmas = Vec::with_capacity(points_m.len());
        for (i, h) in heights.iter().enumerate() {
            let field = format!("{name}[{i}]");
            let u = mean_wind.speed_mps(*h, &field)?;
            let iu = mean_wind.turbulence_intensity_u(*h, &field)?;
            speeds.push(u);
            sigmas.push(turbulence.sigmas_mps(u, iu));
        }
        WindSpec::new(
            points_m,
            speeds,
            sigmas,
            turbulence.length_scales_m(),
            turbulence.spectrum_a,
            coherence,
            grid,
        )
    }

    /// The number of points.
    pub fn point_count(&self) -> usize {
        self.points_m.len()
    }

    /// The one-sided target PSD of `component` at point `j`, m^2/s^2/Hz.
    pub fn psd(&self, component: Component, j: usize, freq_hz: f64) -> f64 {
        let c = component.index();
        super::spectrum::kaimal_psd(
            freq_hz,
            self.sigma_mps[j][c],
            self.length_scales_m[c],
            self.mean_speed_mps[j],
            self.spectrum_a[c],
        )
    }

    /// The band-limited target variance sum_m S_jj(f_m) df of `component` at point `j`.
    pub fn band_variance(&self, component: Component, j: usize) -> f64 {
        let df = self.grid.freq_step_hz();
        (1..=self.grid.freq_count)
            .map(|m| self.psd(component, j, self.grid.freq_hz(m)) * df)
            .sum()
    }

    /// The frequency-independent decay rates r_jk = D_jk / U_m (s), packed lower, so that
    /// Coh_jk(f) = exp(-f r_jk).
    fn decay_rates_s(&self, component: Component) -> Vec<f64> {
        let n = self.point_count();
        let mut r = Vec::with_capacity(packed_len(n));
        for j in 0..n {
            for k in 0..=j {
                let d = self.coherence.weighted_distance_m(
                    component,
                    self.points_m[j],
                    self.points_m[k],
                );
                r.push(d / (0.5 * (self.mean_speed_mps[j] + self.mean_speed_mps[k])));
            }
        }
        r
    }

    /// The transfer matrix H = diag(sqrt(S_jj df / 2)) L at bin `m` (packed lower), with the
    /// jitter its factorisation needed (0 for none). Uses `exp` directly (no recurrence).
    pub fn transfer_matrix(
        &self,
        component: Component,
        m: usize,
    ) -> Result<(Vec<f64>, f64), ExcitationError> {
        let n = self.point_count();
        let f = self.grid.freq_hz(m);
        let coh: Vec<f64> = self
            .decay_rates_s(component)
            .iter()
            .map(|r| (-f * r).exp())
            .collect();
        let mut a = vec![0.0; coh.len()];
        let jitter =
            cholesky::factor_with_jitter(&coh, &mut a, n, COHERENCE_CUTOFF, &mut Vec::new())
                .map_err(|jitter| ExcitationError::NotPositiveDefinite {
                    component,
                    freq_hz: f,
                    jitter,
                })?;
        let df = self.grid.freq_step_hz();
        for j in 0..n {
            let s = (self.psd(component, j, f) * df / 2.0).sqrt();
            a[row_start(j)..row_start(j) + j + 1]
                .iter_mut()
                .for_each(|x| *x *= s);
        }
        Ok((a, jitter))
    }
}

/// Checks a point set: non-empty, finite, above ground, no two points coincident.
pub fn validate_points(points_m: &[[f64; 3]], field: &str) -> Result<(), ExcitationError> {
    if points_m.is_empty() {
        return Err(ExcitationError::invalid(
            field,
            "the point set is empty: expected at least one point",
        ));
    }
    for (i, p) in points_m.iter().enumerate() {
        if p.iter().any(|v| !v.is_finite()) {
            return Err(ExcitationError::invalid(
                format!("{field}[{i}]"),
                format!("{p:?} is not a finite position"),
            ));
        }
        if p[2] <= 0.0 {
            return Err(ExcitationError::invalid(
                format!("{field}[{i}]"),
                format!("height z = {} m is not above ground: expected z > 0", p[2]),
            ));
        }
    }
    // Coincident points make every coherence matrix singular. Sort by x so that the check is
    // O(N log N) for lines and small otherwise.
    let mut order: Vec<usize> = (0..points_m.len()).collect();
    order.sort_by(|&a, &b| points_m[a][0].total_cmp(&points_m[b][0]));
    for (w, &i) in order.iter().enumerate() {
        for &k in &order[w + 1..] {
            if points_m[k][0] != points_m[i][0] {
                break;
            }
            if points_m[k] == points_m[i] {
                let (a, b) = (i.min(k), i.max(k));
                return Err(ExcitationError::invalid(
                    format!("{field}[{b}]"),
                    format!(
                        "{:?} coincides with {field}[{a}]: expected distinct points",
                        points_m[b]
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// A generated wind field: the fluctuations u, v, w at every point and time step (the mean speed
/// is to be added to u by the user).
#[derive(Clone, Debug, PartialEq)]
pub struct WindField {
    /// The time grid.
    pub grid: TimeGrid,
    /// Point positions, m.
    pub points_m: Vec<[f64; 3]>,
    /// Mean speed at each point, m/s.
    pub mean_speed_mps: Vec<f64>,
    /// Per component (u, v, w): point-major series, `steps` values per point, m/s.
    pub fluctuation_mps: [Vec<f64>; 3],
    /// Every frequency at which the Cholesky fallback was used.
    pub fallbacks: Vec<Fallback>,
}

impl WindField {
    /// The series of `component` at point `j`.
    pub fn series(&self, component: Component, j: usize) -> &[f64] {
        let n = self.grid.steps;
        &self.fluctuation_mps[component.index()][j * n..(j + 1) * n]
    }

    /// The number of points.
    pub fn point_count(&self) -> usize {
        self.points_m.len()
    }
}

/// The spectra of one component, frequency-major: `freq_count * N` values, bin m at
/// `(m - 1) * N + j`.
fn component_spectrum(
    spec: &WindSpec,
    component: Component,
    base_rng: &rand_chacha::ChaCha20Rng,
) -> Result<(Vec<Complex64>, Vec<Fallback>), ExcitationError> {
    use rand_chacha::rand_core::Rng;

    let n = spec.point_count();
    let grid = spec.grid;
    let df = grid.freq_step_hz();
    let rates = spec.decay_rates_s(component);
    let steps_q: Vec<f64> = rates.iter().map(|r| (-df * r).exp()).collect();
    let c = component.index();
    let same_spectrum: Vec<bool> = (0..n)
        .map(|j| {
            j > 0
                && spec.sigma_mps[j][c] == spec.sigma_mps[j - 1][c]
                && spec.mean_speed_mps[j] == spec.mean_speed_mps[j - 1]
        })
        .collect();
    let mut spectrum = vec![Complex64::new(0.0, 0.0); grid.freq_count * n];
    let first_draw = (component.index() * grid.freq_count * n) as u128;

    let fallbacks: Vec<Vec<Fallback>> = spectrum
        .par_chunks_mut(FREQ_BLOCK * n)
        .enumerate()
        .map(|(block, out)| {
            let m0 = block * FREQ_BLOCK + 1;
            let mut rng = base_rng.clone();
            // Two 32-bit words per u64 draw.
            rng.set_word_pos(2 * (first_draw + ((m0 - 1) * n) as u128));
            let f0 = grid.freq_hz(m0);
            let mut coh: Vec<f64> = rates.iter().map(|r| (-f0 * r).exp()).collect();
            let mut l = vec![0.0; coh.len()];
            let mut first = Vec::with_capacity(n);
            let mut cos = vec![0.0; n];
            let mut sin = vec![0.0; n];
            let mut used = Vec::new();
            for (i, x) in out.chunks_exact_mut(n).enumerate() {
                let m = m0 + i;
                let f = grid.freq_hz(m);
                if i > 0 {
                    coh.iter_mut().zip(&steps_q).for_each(|(c, q)| *c *= q);
                }
                let jitter =
                    cholesky::factor_with_jitter(&coh, &mut l, n, COHERENCE_CUTOFF, &mut first)
                        .map_err(|jitter| ExcitationError::NotPositiveDefinite {
                            component,
                            freq_hz: f,
                            jitter,
                        })?;
                if jitter > 0.0 {
                    used.push(Fallback {
                        component,
                        freq_hz: f,
                        jitter,
                    });
                }
                for k in 0..n {
                    let (s, c) = phase_from_u64(rng.next_u64()).sin_cos();
                    cos[k] = c;
                    sin[k] = s;
                }
                let mut amp = 0.0;
                for (j, xj) in x.iter_mut().enumerate() {
                    // Row j of L is zero before column first[j]: the dots skip the whole
                    // four-element chunks of zeros (counted from the row's start, so that every
                    // product lands in the same accumulator and the sums are the same bits).
                    let skip = first[j] / 4 * 4;
                    let row = &l[row_start(j) + skip..row_start(j) + j + 1];
                    // Points with the same spectrum as the previous one (a line at one height)
                    // share its amplitude: the same bytes, one cube root fewer.
                    if j == 0 || !same_spectrum[j] {
                        amp = (spec.psd(component, j, f) * df / 2.0).sqrt();
                    }
                    let [re, im] = kernels::dots(row, [&cos[skip..=j], &sin[skip..=j]]);
                    *xj = Complex64::new(amp * re, amp * im);
                }
            }
            Ok(used)
        })
        .collect::<Result<_, ExcitationError>>()?;
    Ok((spectrum, fallbacks.into_iter().flatten().collect()))
}

/// Inverse real FFTs of frequency-major spectra (`freq_count * N`) into point-major series.
fn synthesise(spectrum: &[Complex64], n: usize, grid: TimeGrid) -> Vec<f64> {
    let steps = grid.steps;
    let fft = RealFftPlanner::<f64>::new().plan_fft_inverse(steps);
    let mut series = vec![0.0; n * steps];
    series.par_chunks_mut(steps).enumerate().for_each_init(
        || (fft.make_input_vec(), fft.make_scratch_vec()),
        |(input, scratch), (j, out)| {
            input.fill(Complex64::new(0.0, 0.0));
            for (m, x) in input[1..=grid.freq_count].iter_mut().enumerate() {
                *x = spectrum[m * n + j];
            }
            fft.process_with_scratch(input, out, scratch)
                .expect("buffer lengths come from the same plan; DC and Nyquist are zero");
        },
    );
    series
}

/// One component of the field: its point-major series (`steps` per point) and the fallbacks its
/// factorisations needed. The components draw from disjoint parts of the stream (see the draw
/// order), so they can be generated in any order, e.g. one while the previous is being written.
pub fn generate_component(
    spec: &WindSpec,
    seed: u64,
    component: Component,
) -> Result<(Vec<f64>, Vec<Fallback>), ExcitationError> {
    let rng = crate::rng::stream(seed, WIND_STREAM);
    let (spectrum, used) = component_spectrum(spec, component, &rng)?;
    Ok((synthesise(&spectrum, spec.point_count(), spec.grid), used))
}

/// Generates the field for `spec` from the random stream `(seed, "wind")`.
pub fn generate(spec: &WindSpec, seed: u64) -> Result<WindField, ExcitationError> {
    let mut fallbacks = Vec::new();
    let mut fluctuation: [Vec<f64>; 3] = Default::default();
    for component in Component::ALL {
        let (series, used) = generate_component(spec, seed, component)?;
        fallbacks.extend(used);
        fluctuation[component.index()] = series;
    }
    Ok(WindField {
        grid: spec.grid,
        points_m: spec.points_m.clone(),
        mean_speed_mps: spec.mean_speed_mps.clone(),
        fluctuation_mps: fluctuation,
        fallbacks,
    })
}

/// A straightforward sequential implementation, one frequency at a time: full N x N coherence
/// with one `exp` per element, nalgebra's Cholesky, phases drawn in the documented order from one
/// sequential stream, one complex inverse FFT per point. The baseline of the benchmarks and the
/// cross-check of the fast generator (same draws, different arithmetic order).
pub mod reference {
    use nalgebra::DMatrix;
    use rand_chacha::rand_core::Rng;
    use rustfft::FftPlanner;

    use super::*;

    /// Generates the field like [`super::generate`], sequentially; no fallback (an error
    /// instead).
    pub fn generate(spec: &WindSpec, seed: u64) -> Result<WindField, ExcitationError> {
        let mut rng = crate::rng::stream(seed, WIND_STREAM);
        let n = spec.point_count();
        let grid = spec.grid;
        let steps = grid.steps;
        let df = grid.freq_step_hz();
        let fft = FftPlanner::<f64>::new().plan_fft_inverse(steps);
        let mut fluctuation: [Vec<f64>; 3] = Default::default();
        for component in Component::ALL {
            // Two-sided spectra per point, Hermitian.
            let mut full = vec![vec![Complex64::new(0.0, 0.0); steps]; n];
            for m in 1..=grid.freq_count {
                let f = grid.freq_hz(m);
                let coh = DMatrix::from_fn(n, n, |j, k| {
                    spec.coherence.coherence(
                        component,
                        f,
                        spec.points_m[j],
                        spec.points_m[k],
                        spec.mean_speed_mps[j],
                        spec.mean_speed_mps[k],
                    )
                });
                let l = coh
                    .cholesky()
                    .ok_or(ExcitationError::NotPositiveDefinite {
                        component,
                        freq_hz: f,
                        jitter: 0.0,
                    })?
                    .l();
                let phases: Vec<Complex64> = (0..n)
                    .map(|_| Complex64::from_polar(1.0, phase_from_u64(rng.next_u64())))
                    .collect();
                for (j, spectrum) in full.iter_mut().enumerate() {
                    let amp = (spec.psd(component, j, f) * df / 2.0).sqrt();
                    let x: Complex64 =
                        (0..=j).map(|k| phases[k] * l[(j, k)]).sum::<Complex64>() * amp;
                    spectrum[m] = x;
                    spectrum[steps - m] = x.conj();
                }
            }
            let mut out = Vec::with_capacity(n * steps);
            for mut spectrum in full {
                fft.process(&mut spectrum);
                out.extend(spectrum.iter().map(|c| c.re));
            }
            fluctuation[component.index()] = out;
        }
        Ok(WindField {
            grid,
            points_m: spec.points_m.clone(),
            mean_speed_mps: spec.mean_speed_mps.clone(),
            fluctuation_mps: fluctuation,
            fallbacks: Vec::new(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excitation::TerrainCategory;

    /// Points at different heights and positions (so spectra and U_m differ between pairs).
    fn mixed_spec(steps: usize, dt_s: f64) -> WindSpec {
        let points = vec![
            [0.0, 0.0, 12.0],
            [7.0, 0.0, 30.0],
            [15.0, 3.0, 55.0],
            [15.0, 3.0, 80.0],
            [40.0, -2.0, 45.0],
            [41.0, -2.0, 46.0],
        ];
        let mean = MeanWind::new(TerrainCategory::II, 1.0, 20.0, "mean_wind").unwrap();
        let grid = TimeGrid::from_steps(dt_s, steps, None, "time").unwrap();
        WindSpec::from_profile(
            points,
            None,
            &mean,
            &Turbulence::default(),
            Davenport::default(),
            grid,
        )
        .unwrap()
    }

    /// Exact: H H^T = S(f) df / 2 with S_jk = sqrt(S_jj S_kk) Coh_jk, to 1e-12 relative.
    #[test]
    fn transfer_matrix_reproduces_the_cross_spectral_matrix() {
        let spec = mixed_spec(4096, 0.05);
        let n = spec.point_count();
        let df = spec.grid.freq_step_hz();
        for m in [1, 2, 17, 300, 2047] {
            let f = spec.grid.freq_hz(m);
            for c in Component::ALL {
                let (h, jitter) = spec.transfer_matrix(c, m).unwrap();
                assert_eq!(jitter, 0.0);
                for j in 0..n {
                    for k in 0..=j {
                        let hh = cholesky::dot(
                            &h[row_start(j)..row_start(j) + k + 1],
                            &h[row_start(k)..row_start(k) + k + 1],
                        );
                        let sjj = spec.psd(c, j, f);
                        let skk = spec.psd(c, k, f);
                        let coh = spec.coherence.coherence(
                            c,
                            f,
                            spec.points_m[j],
                            spec.points_m[k],
                            spec.mean_speed_mps[j],
                            spec.mean_speed_mps[k],
                        );
                        let target = (sjj * skk).sqrt() * coh * df / 2.0;
                        let scale = (sjj * skk).sqrt() * df / 2.0;
                        assert!(
                            (hh - target).abs() <= 1e-12 * scale,
                            "{c} m={m} ({j},{k}): {hh} vs {target}"
                        );
                    }
                }
            }
        }
    }

    /// Exact: sum over frequencies of 2 E|X_j|^2 = 2 sum_k H_jk^2 = the band-limited variance;
    /// and for the first point (a single column of H) the realised series has that variance for
    /// any phases. The mean is exactly zero (DC = 0). Parseval ties the series to the spectrum.
    #[test]
    fn variance_of_the_spectrum_is_the_band_limited_variance() {
        let spec = mixed_spec(2048, 0.05);
        let n = spec.point_count();
        for c in Component::ALL {
            let mut expected = vec![0.0; n];
            for m in 1..=spec.grid.freq_count {
                let (h, _) = spec.transfer_matrix(c, m).unwrap();
                for (j, e) in expected.iter_mut().enumerate() {
                    let row = &h[row_start(j)..row_start(j) + j + 1];
                    *e += 2.0 * cholesky::dot(row, row);
                }
            }
            for (j, e) in expected.iter().enumerate() {
                let target = spec.band_variance(c, j);
                assert!(
                    (e - target).abs() < 1e-12 * target,
                    "{c} {j}: {e} vs {target}"
                );
            }
        }
        let field = generate(&spec, 7).unwrap();
        for c in Component::ALL {
            let x = field.series(c, 0);
            let mean = x.iter().sum::<f64>() / x.len() as f64;
            let var = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
            let target = spec.band_variance(c, 0);
            assert!(mean.abs() < 1e-12 * target.sqrt(), "{c}: mean {mean}");
            assert!(
                (var - target).abs() < 1e-10 * target,
                "{c}: {var} vs {target}"
            );
        }
    }

    /// The parallel generator draws exactly the documented sequence: it equals the sequential
    /// reference implementation (same phases, different arithmetic order) to rounding.
    #[test]
    fn fast_generator_equals_the_sequential_reference() {
        let spec = mixed_spec(1000, 0.05);
        let fast = generate(&spec, 3).unwrap();
        let slow = reference::generate(&spec, 3).unwrap();
        for c in Component::ALL {
            for j in 0..spec.point_count() {
                let scale = spec.band_variance(c, j).sqrt();
                for (a, b) in fast.series(c, j).iter().zip(slow.series(c, j)) {
                    assert!((a - b).abs() < 1e-10 * scale, "{c} {j}: {a} vs {b}");
                }
            }
        }
        assert!(fast.fallbacks.is_empty());
    }

    /// Same seed, same bytes, whatever the thread count; odd step counts work too.
    #[test]
    fn output_is_bit_identical_for_one_and_two_threads() {
        let spec = mixed_spec(1501, 0.05);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| generate(&spec, 11).unwrap())
        };
        let one = run(1);
        let two = run(2);
        for c in 0..3 {
            let a: Vec<u64> = one.fluctuation_mps[c].iter().map(|v| v.to_bits()).collect();
            let b: Vec<u64> = two.fluctuation_mps[c].iter().map(|v| v.to_bits()).collect();
            assert_eq!(a, b);
        }
        assert_ne!(
            generate(&spec, 12).unwrap().fluctuation_mps,
            one.fluctuation_mps
        );
    }

    /// Points 1e-15 m apart have coherence exactly 1 in f64: the matrix is singular, the jitter
    /// fallback factors it and is reported.
    #[test]
    fn almost_coincident_points_use_the_reported_fallback() {
        let mut spec = mixed_spec(256, 0.05);
        spec.points_m[1] = [spec.points_m[0][0] + 1e-15, 0.0, spec.points_m[0][2]];
        spec.mean_speed_mps[1] = spec.mean_speed_mps[0];
        spec.sigma_mps[1] = spec.sigma_mps[0];
        let field = generate(&spec, 1).unwrap();
        assert!(!field.fallbacks.is_empty());
        assert!(field.fallbacks.iter().all(|f| f.jitter > 0.0));
        assert!(
            field
                .fluctuation_mps
                .iter()
                .flatten()
                .all(|v| v.is_finite())
        );
    }

    #[test]
    fn bad_grids_and_points_name_the_field() {
        let err = TimeGrid::from_steps(0.1, 1024, Some(6.0), "time").unwrap_err();
        assert_eq!(err.field(), "time.cutoff_hz");
        assert!(err.to_string().contains("Nyquist"), "{err}");
        let err = TimeGrid::from_steps(0.0, 1024, None, "time").unwrap_err();
        assert_eq!(err.field(), "time.dt_s");
        let err = TimeGrid::from_frequencies(0.002, 1024, 300.0, "time").unwrap_err();
        assert_eq!(err.field(), "time.cutoff_hz");
        let err = validate_points(&[], "points").unwrap_err();
        assert!(err.to_string().contains("empty"), "{err}");
        let err = validate_points(&[[0.0, 0.0, 10.0], [0.0, 0.0, -1.0]], "points").unwrap_err();
        assert_eq!(err.field(), "points[1]");
        let err = validate_points(
            &[[0.0, 0.0, 10.0], [5.0, 0.0, 10.0], [0.0, 0.0, 10.0]],
            "points",
        )
        .unwrap_err();
        assert_eq!(err.field(), "points[2]");
        assert!(err.to_string().contains("points[0]"), "{err}");
        let spec = mixed_spec(256, 0.05);
        let mut speeds = spec.mean_speed_mps.clone();
        speeds[3] = 0.0;
        let err = WindSpec::new(
            spec.points_m.clone(),
            speeds,
            spec.sigma_mps.clone(),
            spec.length_scales_m,
            spec.spectrum_a,
            spec.coherence,
            spec.grid,
        )
        .unwrap_err();
        assert_eq!(err.field(), "mean_speed_mps[3]");
        let err = WindSpec::new(
            spec.points_m.clone(),
            spec.mean_speed_mps.clone(),
            spec.sigma_mps.clone(),
            [100.0, -1.0, 10.0],
            spec.spectrum_a,
            spec.coherence,
            spec.grid,
        )
        .unwrap_err();
        assert_eq!(err.field(), "length_scales_m[1]");
    }

    /// The paper's grid: N_f = 1024 frequencies up to 12 Hz at dt = 0.002 s.
    #[test]
    fn paper_grid() {
        let g = TimeGrid::default();
        assert_eq!(g.freq_count, 1024);
        assert!(g.top_freq_hz() <= 12.0);
        // df = 1 / (N_t dt) within 1 % below 12 / 1024 (N_t the next smooth length after 42667).
        assert!(g.freq_step_hz() <= 12.0 / 1024.0);
        assert!(g.freq_step_hz() > 0.99 * 12.0 / 1024.0);
        assert_eq!(g.steps, 42_875);
    }
}
