//! Stochastic excitation: the turbulent wind field and the road surface. Pure numerics, no IO.
//!
//! Wind (paper eqs. 3-4, reference/wind.md):
//! - [`mean_wind`]: EN 1991-1-4 mean speed profile and turbulence intensity per terrain category;
//! - [`spectrum`]: Kaimal-type one-point spectra (Stroemmen form) and the [`Component`]s u, v, w;
//! - [`coherence`]: Davenport exponential coherence with 3D separations;
//! - [`veers`]: the Veers (1988) spectral-representation generator, parallel over frequencies and
//!   bit-identical for any thread count;
//! - [`interpolate`]: the wind at a moving point (the vehicle) from the field points around it.
//!
//! Road (paper eqs. 1-2, reference/truck-and-road.md section 4):
//! - [`road`]: ISO 8608 spectra, two coherent wheel tracks, tyre-patch smoothing.
//!
//! - [`anemometer`]: the bridge's anemometer: a point on the site, the 10-minute mean or a gust
//!   of a stated duration there, and the conversion from and to the basic wind speed.
//!
//! Configuration files (raw serde form, then validated form): [`wind_config`], [`road_config`].
//!
//! Frames: the bridge frame has x along the deck, y across it (positive leeward), z up. The mean
//! wind blows along +y (a crosswind, as in the paper), so the along-wind separation of two points
//! is their `dy`, the across-wind separation their `dx`, and u is the along-wind (across-deck)
//! component, v the across-wind (along-deck) component, w the vertical one.
//!
//! # Design
//!
//! Moved from ARCHITECTURE.md, which is now a map.
//!
//! `src/excitation/` is pure numerics (no IO; it reads configuration *text* through
//! `config::SourceFile`, never files). It may depend on `rng`, `units`, `config`, `model` (for `bridge_points`).
//!
//! | file | what |
//! |---|---|
//! | `mean_wind.rs` | EN 1991-1-4: `TerrainCategory` 0-IV (z0, z_min, k_r = 0.19 (z0/0.05)^0.07), `MeanWind` (U(z) with the z_min floor, I_u = 1/(c_o ln(z/z0)), `from_reference` height/speed); heights <= 0 or > 200 m are errors |
//! | `spectrum.rs` | `Component` u/v/w; Kaimal-type PSD (Stroemmen form, A = 6.8/9.4/9.4) and its closed-form band fraction; `Turbulence` (L_u, ratios, I ratios, A; paper defaults; also the `[turbulence]` TOML table) |
//! | `coherence.rs` | `Davenport` (Hz-form decay constants per component, `[along-wind, across-wind, vertical]`, N400 defaults), U_m = mean of the two speeds |
//! | `cholesky.rs` | packed-lower f64 Cholesky (fixed op order; rows factored eight at a time in lockstep, a block's dots of one column together where they share its range, each entry by the row-by-row operations, tested to the bit), envelope/skyline variant, jitter fallback `(A + d I)/(1 + d)`, d = 1e-12 .. 1e-4, then the matrix with its negative eigenvalues clipped (unit diagonal restored) and the jitters again (points at different heights: exp(-f D / U_m) with a U_m per pair need not be positive definite); every use is a `Fallback` of the field |
//! | `time_grid.rs` | `TimeGrid` (dt + steps / duration / N_f up to f_cut; f_cut <= Nyquist; re-exported by `veers`) |
//! | `veers.rs` | `WindSpec` (points, per-point U and sigmas, L, A, coherence, grid), `generate(spec, seed) -> WindField`, `transfer_matrix`, `band_variance`, and `reference::generate` (the naive sequential baseline) |
//! | `interpolate.rs` | `LineInterpolator`: wind at a moving station (linear in space between bracketing points, linear in time, periodic) |
//! | `bridge_points.rs` | wind points from a `model::Bridge` (`model::wind_points`) in the generator's form: positions above the ground's datum (its lowest point), heights above the ground beneath each point (flat or a profile) |
//! | `anemometer.rs` | the bridge's anemometer (issue 13 part 4): `Site` (plan rectangle of a bridge's nodes, approaches and deck width; ground z), `[anemometer]` (`x_m`, `y_m`, `z_m` or `height_above_ground_m`, `statistic = "mean_10min" \| "peak_en1991" \| { gust_s = tau }`) validated into `Anemometer`; what it reads for a `MeanWind` (U_b) and `Turbulence`: the 10-minute mean U(z), EN 1991-1-4's peak U sqrt(1 + 7 I_v), or the tau-second gust U (1 + g I_u sigma_tau / sigma_u) (Greenway 1979 Gaussian gust; Davenport peak factor g = sqrt(2 ln nu T) + 0.5772 / sqrt(2 ln nu T), T = 600 s; sigma_tau and nu from the model's Kaimal u spectrum times sinc^2(pi f tau)); and the inverse, report -> U_b (fixed point) |
//! | `bessel.rs` | K1 (A&S 9.8 polynomials) for the isotropic road coherence |
//! | `road.rs` | ISO 8608 `RoadClass` A-H, `RoadSpectrum` (G_d(n0), w, band; closed-form cell variances), `TrackCoherence` (isotropic 2 pi n B K1(2 pi n B) for w = 2, or a table), `RoadSpec`, `generate(spec, seed) -> RoadProfile` (two tracks, one period each; `elevation_m(track, x)`) |
//! | `wind_config.rs`, `road_config.rs` | the TOML formats: raw serde (deny_unknown_fields) -> validated `WindConfig` / `RoadConfig` with `resolved_toml`; every error located (file:line:col, field path, value, expected) |
//!
//! Frames: bridge x along the deck, y across (leeward +), z up; the mean wind blows along +y, so the
//! along-wind separation is `dy`, the across-wind one `dx`; u is across the deck, v along it.
//!
//! Wind algorithm (Veers, as TurbSim/PyConTurb): per component and f_m = m/T, m = 1..M (DC and Nyquist
//! zero): Coh = L L^T, H = diag(sqrt(S df/2)) L, X_j = sum_k H_jk e^(i theta_km), inverse real FFT
//! (numpy scaling). Variance per point = sum_m S(f_m) df (band-limited; no rescale). Coherence entries
//! <= 1e-20 that lead a row are treated as zero (envelope Cholesky): exact to f64 rounding, much less
//! work at high frequencies. Within fixed blocks of 32 frequencies exp(-f r) is advanced by the exact
//! recurrence (one `exp` per block).
//!
//! Random streams and draw order: `rng::stream(seed, "wind")`: for component u, v, w; for m = 1..M;
//! for column k = 0..N-1: one `next_u64` -> theta = 2 pi (x >> 11) / 2^53. The parallel generator seeks
//! the ChaCha stream (`set_word_pos`) per frequency block, so the output is bit-identical for any thread
//! count and equal (to rounding) to the sequential `reference::generate`. Road: `rng::stream(seed,
//! "road")`: per harmonic with a non-zero cell, ascending: theta_i, then phi_i.
//!
//! Road algorithm: periodic grid of N_x (2^a 3^b 5^c) points >= the length, harmonics n_i = i/P, each
//! carrying the exact integral of G_d over its cell (so track 1's variance is the band integral exactly);
//! track 2 = rho x (track 1's harmonic) + sqrt(1 - rho^2) x (independent harmonic); tyre patch = exact
//! moving average (each harmonic times sinc(pi n l)).
//!
//! Commands: `wvbi wind CONFIG --out FIELD.mcap` (through `log::RunLogWriter`; channels
//! `/wind/field/{u,v,w}`, one message per step, u = U + u'; positions x_m/y_m/z_m, labels p0.., and
//! `mean_speed_mps` (JSON) in the channel metadata; run metadata with run_id = sha256 of the resolved
//! TOML, solver `veers`; uncompressed chunks unless `--zstd-level N` (zstd level 1 shrank line53
//! only from 23.8 to 21.1 MB and took about a quarter of the command's time), 60 s blocks; `--timings` prints the generation, writing and
//! total seconds on stderr). `wvbi road CONFIG --out ROAD.csv` (x_m, track_1_m,
//! track_2_m; atomic). Formats documented in `data/wind/example.toml`, `data/road/example.toml`; the
//! benchmark case `data/wind/line53.toml`.
//!
//! Points from a bridge (`points.bridge = { file, ground_z_m, deck_spacing_m = 5, structure_spacing_m = 5 }`,
//! `bridge_points.rs`): the deck path resampled at <= 5 m, then arch/pier/column nodes at <= 5 m along
//! their member chains (`model::wind_points`), heights above the bridge file's `[site]` ground (flat
//! `ground_z_m` or a `ground_profile`), or above a flat ground at `ground_z_m` when given; the file is
//! read by the caller (`WindConfig::from_source_with(src, loader)`; the CLI resolves it relative to the
//! wind configuration), and the resolved configuration lists the points and their `heights_m`.
//! Heights: every point's mean speed, turbulence intensity and spectra are the EN 1991-1-4 profile's at
//! its own height above the ground beneath it (`WindSpec::from_profile(points, heights, ...)`; z_min
//! floor); the positions (for the coherence) stay geometric, above the ground's lowest point.
//! Not yet: road MCAP/Parquet export.
//!
//! Public API for other modules (all in `wvbi::excitation`):
//! - `wind_config::WindConfig::from_source(&SourceFile) -> Result<WindConfig, ConfigError>` (`.seed`,
//!   `.spec: WindSpec`, `.mean_wind`, `.resolved_toml`); or build `WindSpec::from_profile(points,
//!   &MeanWind, &Turbulence, Davenport, TimeGrid)` directly.
//! - `veers::generate(&WindSpec, seed) -> Result<WindField, ExcitationError>`;
//!   `veers::generate_component(&WindSpec, seed, Component)`; `WindField::series(component, point)`
//!   (fluctuations; add `mean_speed_mps[point]` to u), `WindField::fallbacks`.
//! - `LineInterpolator::along_x(&field, y_m, z_m, tol)` / `::new(stations)`, then
//!   `at_time(&field, component, station_m, time_s)`, `at_step`, `mean_speed_mps`.
//! - `road_config::RoadConfig::from_source`, `road::generate(&RoadSpec, seed) -> RoadProfile`,
//!   `RoadProfile::elevation_m(track, x_m)` (periodic, linear), `covered(track)`.
//! - Stream names `WIND_STREAM = "wind"`, `ROAD_STREAM = "road"`; a sweep gives each run its own seed.
//! - The anemometer (`excitation::anemometer`; a pipeline's `[analysis.wind_management] anemometer`, src/pipeline/wind_management.rs):
//!   `Site::of_bridge(&Bridge)` or `Site::new(x_range_m, y_range_m, ground_z_m)`;
//!   `Anemometer::from_raw(&RawAnemometer, &site, "anemometer")` (errors: outside the site, below
//!   ground or above 200 m, both or neither height, unknown statistic, gust not in (0, 600) s; field
//!   and value named) or `Anemometer::from_source(&SourceFile, &site)` for a document holding only
//!   `[anemometer]`; `anemometer.reading(&MeanWind, &Turbulence) -> Reading { mean_speed_mps,
//!   intensity_u, gust: Option<GustStatistics { sigma_ratio, upcrossing_rate_hz, peak_factor }>,
//!   gust_factor, reported_speed_mps }`; `anemometer.basic_speed_mps(reported_mps, terrain,
//!   orography, &Turbulence) -> U_b`; `gust_statistics(L_u / U, A_u, tau)`. Tests
//!   (`tests/anemometer.rs`): mean and EN peak = hand values (terrain II and III, below z_min);
//!   sigma ratio and nu = an independent trapezoid quadrature (1e-4), the peak factor = the formula;
//!   the 3 s gust at 10 m (1.463) 4 % below EN's peak (1.524) and within 1 % of Durst's 1.53 / 1.05;
//!   longer gusts smaller; U_b -> report -> U_b to 1e-10 for every statistic; bad input with
//!   file:line, field and value; a mast on the Wild Bridge's highest node is on its site.
//!
//! Benchmarks (`cargo bench --bench wind --bench road`, shared 2-core machine under load 3-5 from other
//! builds): line53 generator 234-263 ms on 2026-12-17 (median of 10; one thread 242-262 ms; earlier
//! figures: naive sequential reference 1.58-1.68 s);
//! paper53 (N_f = 1024, N_t = 42875) 113-136 ms (naive 341 ms, earlier); road (420 m at 0.02 m, 2 tracks) 1.2 ms vs
//! 129 ms for the direct cosine sum of eq. 1 over only 2000 of its 21001 points.
//!
//! Against PyConTurb 2.7.4 (2026-12-17, `pip install pyconturb==2.7.4`, then `python3
//! benches/pyconturb_compare.py [--rounds 3] [--wvbi target/release/wvbi]`): both generate line53 as
//! whole processes, back to back and alternating, wall and CPU time of each process and the
//! generation alone (`wvbi wind --timings`; around `gen_turb`); the ratios are medians of per-round
//! ratios. PyConTurb runs with `nf_chunk = 64` and twice per round: with OpenBLAS's default threads
//! and with `OPENBLAS_NUM_THREADS=1`, many times faster on 2 cores (the script's docstring lists what
//! differs between the two cases: PyConTurb factors one 159 x 159 matrix per frequency where wvbi
//! factors three 53 x 53 envelopes). Measured on the shared 2-core machine, whose load from other
//! builds (2-6) moves PyConTurb's default-threaded time most, this commit's binary, 3 rounds each:
//! - load 2-3: wvbi 0.33-0.52 s wall (0.41-0.55 s CPU, generation 0.19-0.26 s); PyConTurb default
//!   threads 18.4-22.2 s (CPU 33-39 s), one BLAS thread 7.4-8.8 s. Ratios (median of rounds):
//!   default threads 48x wall (rounds 67, 37, 48), 68x CPU, 73x generation; one thread 19x wall,
//!   16x CPU, 27x generation (and 21x, 14x, 25x in 5 one-thread rounds at load 2).
//! - load 4-6: PyConTurb default threads 149-286 s (its threads spin for each other): 397x wall;
//!   one thread 12x wall.
//!
//! So against PyConTurb as installed the 50x goal holds on CPU and generation time; on wall time it
//! is just short at load 2-3 (48x) and far exceeded at higher load. Against PyConTurb's best setting
//! (one thread) it does not hold: wvbi would need 0.12-0.15 s for the whole process, less than
//! writing the 21 MB log (zstd, about 0.1 s CPU) and generating the field (0.25 s on one thread)
//! cost today.
//! 2026-12-18, with the field log uncompressed by default (`wvbi wind`'s writer thread no longer
//! spends ~0.07 s CPU in zstd, and the command's serial tail, the last component's writing, shrank
//! with it): wvbi 0.19-0.23 s wall (0.27-0.34 s CPU) against 0.25-0.29 s with `--zstd-level 1`
//! (the previous default's bytes). PyConTurb default threads 13.2-14.3 s, one BLAS thread
//! 3.9-4.1 s. Ratios, two runs of the script with 3 rounds each (load 1.3-2.1): default threads
//! 65.9x wall (rounds 58.2, 69.4, 65.9) and 67.5x (45.4, 67.5, 70.6), CPU 88.9x / 93.7x,
//! generation 91.3x / 95.4x; one BLAS thread 20.0x / 19.7x wall, 14.1x / 13.7x CPU.
//!
//! The generator itself (`cargo bench --bench wind`, main's and this commit's bench binaries run
//! alternately, 2 rounds, load 3.9): line53 295-303 ms -> 234-242 ms fastest of 10 (1.25x; one
//! thread 302-308 -> 242-243 ms, 1.26x), paper53 115-129 ms either way (its FFTs dominate); the
//! field is the same bits (the Cholesky factors rows in lockstep and the transfer dots skip the
//! envelope's zero chunks without changing any operation).

pub mod anemometer;
pub mod bessel;
pub mod bridge_points;
pub mod cholesky;
pub mod coherence;
pub mod interpolate;
pub mod mean_wind;
pub mod road;
pub mod road_config;
pub mod spectrum;
mod time_grid;
pub mod veers;
pub mod wind_config;

pub use coherence::Davenport;
pub use interpolate::LineInterpolator;
pub use mean_wind::{MeanWind, TerrainCategory};
pub use road::{RoadProfile, RoadSpec, RoadSpectrum, TrackCoherence};
pub use spectrum::{Component, Turbulence};
pub use time_grid::TimeGrid;
pub use veers::{WindField, WindSpec};

/// The name of the random stream of the wind field (see [`crate::rng::stream`]).
pub const WIND_STREAM: &str = "wind";
/// The name of the random stream of the road profile.
pub const ROAD_STREAM: &str = "road";

/// Why excitation parameters were refused.
///
/// `field` is the parameter's path in the configuration file formats ([`wind_config`],
/// [`road_config`]), so that the configuration layer can locate it in the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExcitationError {
    /// A parameter is out of its domain: the message says the value found and what was expected.
    #[error("field `{field}`: {message}")]
    Invalid {
        /// The parameter's path, e.g. `points[3]` or `time.cutoff_hz`.
        field: String,
        /// The value found and what was expected.
        message: String,
    },
    /// A coherence matrix stayed indefinite even after the largest diagonal jitter.
    #[error(
        "the {component} coherence matrix at {freq_hz} Hz is not positive definite even with a \
         diagonal jitter of {jitter:e}: are some points almost coincident?"
    )]
    NotPositiveDefinite {
        /// The wind component.
        component: Component,
        /// The frequency.
        freq_hz: f64,
        /// The largest jitter tried.
        jitter: f64,
    },
}

impl ExcitationError {
    /// An [`ExcitationError::Invalid`] for `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> ExcitationError {
        ExcitationError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }

    /// The field path the error names (empty when it names none).
    pub fn field(&self) -> &str {
        match self {
            ExcitationError::Invalid { field, .. } => field,
            ExcitationError::NotPositiveDefinite { .. } => "",
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn require_positive(field: &str, value: f64) -> Result<f64, ExcitationError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ExcitationError::invalid(
            field,
            format!("{value} is not allowed: expected a finite number > 0"),
        ))
    }
}

/// Checks that `value` is finite and `>= 0`.
pub(crate) fn require_non_negative(field: &str, value: f64) -> Result<f64, ExcitationError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ExcitationError::invalid(
            field,
            format!("{value} is not allowed: expected a finite number >= 0"),
        ))
    }
}

/// A uniform phase in [0, 2 pi) from one 64-bit draw: the top 53 bits as a fraction of 2^53.
/// Every phase in this module is drawn this way (one `next_u64` per phase).
pub(crate) fn phase_from_u64(bits: u64) -> f64 {
    const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
    (bits >> 11) as f64 * SCALE * std::f64::consts::TAU
}
