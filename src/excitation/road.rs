//! Road roughness, ISO 8608 (reference/truck-and-road.md section 4, verified): two parallel
//! wheel tracks with a coherence model, harmonic synthesis (paper eqs. 1-2) on a spatial grid,
//! optional tyre-patch smoothing.
//!
//! G_d(n) = G_d(n0) (n/n0)^(-w), n0 = 0.1 cycle/m. Class means of G_d(n0): A 16e-6 m^3 and a
//! factor 4 per class (B 64e-6, C 256e-6, D 1024e-6, E 4096e-6, ..., H); the paper's "good" road
//! is class B over 0.01-10 cycle/m (its text prints 64e-3 m^3, a unit slip).
//!
//! **Synthesis.** The profile is periodic with period P = N_x dx >= the requested length, so the
//! harmonics are n_i = i / P and the sum is an inverse real FFT, exact at the grid points. Each
//! harmonic stands for the cell [n_i - dn/2, n_i + dn/2] of the band and carries the cell's exact
//! variance V_i = integral of G_d over (cell intersected with [n_min, n_max]) (closed form of the
//! power law), amplitude a_i = sqrt(2 V_i): the variance of track 1 is then exactly the band
//! integral of G_d, whatever the grid (paper eq. 1 with G(n_i) dn replaced by the cell integral).
//!
//! **Two tracks.** Track 1: r_1(x) = sum a_i cos(2 pi n_i x + theta_i). Track 2, B = the track
//! spacing further in +y: r_2(x) = sum a_i [rho_i cos(2 pi n_i x + theta_i) + sqrt(1 - rho_i^2)
//! cos(2 pi n_i x + phi_i)] (paper eq. 2 form, after Sayers 1988, written so that it reproduces
//! the coherency rho exactly: E|R_2|^2 = a^2, E[R_1 R_2*] = rho a^2). Coherence: isotropic
//! surface with w = 2, rho(n) = 2 pi n B K1(2 pi n B), or a user table.
//!
//! **Draw order** (stream [`super::ROAD_STREAM`]): for each harmonic with a non-zero cell, in
//! increasing wavenumber: theta_i, then phi_i, one `next_u64` each (top 53 bits as the phase).
//!
//! **Tyre patch.** The moving average over a contact length l of the continuous profile is the
//! profile with each harmonic multiplied by sinc(pi n l) = sin(pi n l) / (pi n l): applied exactly.

use std::fmt;
use std::str::FromStr;

use realfft::RealFftPlanner;
use realfft::num_complex::Complex64;

use super::{ExcitationError, ROAD_STREAM, bessel, phase_from_u64, require_positive};

/// The reference wavenumber n0 of ISO 8608, cycle/m.
pub const REFERENCE_WAVENUMBER_CPM: f64 = 0.1;

/// ISO 8608 road classes A-H (class means).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoadClass {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl RoadClass {
    /// All classes, in order.
    pub const ALL: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    /// The class mean of G_d(n0), m^3: 16e-6 for A, times 4 per class.
    pub fn g_d_n0_m3(self) -> f64 {
        16e-6 * 4f64.powi(self as i32)
    }

    /// The letter.
    pub fn name(self) -> &'static str {
        ["A", "B", "C", "D", "E", "F", "G", "H"][self as usize]
    }
}

impl fmt::Display for RoadClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for RoadClass {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        RoadClass::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown road class \"{s}\": expected one of A, B, C, D, E, F, G, H (ISO 8608)"
                )
            })
    }
}

/// An ISO 8608 displacement PSD over a band.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadSpectrum {
    /// G_d(n0), m^3.
    pub g_d_n0_m3: f64,
    /// Waviness w (2 in ISO 8608).
    pub waviness: f64,
    /// The band [n_min, n_max], cycle/m.
    pub band_cpm: [f64; 2],
}

impl Default for RoadSpectrum {
    /// The paper's road: class B, w = 2, 0.01-10 cycle/m.
    fn default() -> Self {
        RoadSpectrum {
            g_d_n0_m3: RoadClass::B.g_d_n0_m3(),
            waviness: 2.0,
            band_cpm: [0.01, 10.0],
        }
    }
}

impl RoadSpectrum {
    /// Checks the parameters; `field` prefixes the paths (`spectrum`).
    pub fn validate(&self, field: &str) -> Result<(), ExcitationError> {
        require_positive(&format!("{field}.g_d_n0_m3"), self.g_d_n0_m3)?;
        require_positive(&format!("{field}.waviness"), self.waviness)?;
        let [lo, hi] = self.band_cpm;
        require_positive(&format!("{field}.band_cpm[0]"), lo)?;
        if !(hi.is_finite() && hi > lo) {
            return Err(ExcitationError::invalid(
                format!("{field}.band_cpm[1]"),
                format!("{hi} is not above n_min = {lo}: expected n_min < n_max"),
            ));
        }
        Ok(())
    }

    /// G_d(n), m^3 (inside or outside the band).
    pub fn psd_m3(&self, n_cpm: f64) -> f64 {
        self.g_d_n0_m3 * (n_cpm / REFERENCE_WAVENUMBER_CPM).powf(-self.waviness)
    }

    /// The integral of G_d over [a, b] intersected with the band, m^2 (closed form).
    pub fn variance_between_m2(&self, a_cpm: f64, b_cpm: f64) -> f64 {
        let a = a_cpm.max(self.band_cpm[0]);
        let b = b_cpm.min(self.band_cpm[1]);
        if b <= a {
            return 0.0;
        }
        let w = self.waviness;
        let k = self.g_d_n0_m3 * REFERENCE_WAVENUMBER_CPM.powf(w);
        if (w - 1.0).abs() < 1e-12 {
            k * (b / a).ln()
        } else {
            k * (b.powf(1.0 - w) - a.powf(1.0 - w)) / (1.0 - w)
        }
    }

    /// The band variance, m^2 (its root is the rms roughness).
    pub fn band_variance_m2(&self) -> f64 {
        self.variance_between_m2(self.band_cpm[0], self.band_cpm[1])
    }
}

/// The coherence between the two wheel tracks.
#[derive(Clone, Debug, PartialEq)]
pub enum TrackCoherence {
    /// An isotropic surface with w = 2: rho(n) = 2 pi n B K1(2 pi n B).
    Isotropic,
    /// A user table (wavenumber cycle/m increasing, coherency in [0, 1]), linearly interpolated,
    /// constant beyond its ends.
    Table {
        /// Wavenumbers, cycle/m, strictly increasing.
        wavenumber_cpm: Vec<f64>,
        /// Coherency rho at each wavenumber.
        coherency: Vec<f64>,
    },
}

impl TrackCoherence {
    /// Checks the model against the spectrum; `field` names the coherence (`tracks.coherence`).
    pub fn validate(&self, spectrum: &RoadSpectrum, field: &str) -> Result<(), ExcitationError> {
        match self {
            TrackCoherence::Isotropic => {
                if (spectrum.waviness - 2.0).abs() > 1e-12 {
                    return Err(ExcitationError::invalid(
                        field,
                        format!(
                            "the isotropic coherence 2 pi n B K1(2 pi n B) holds for waviness 2, \
                             not {}: expected a coherence table",
                            spectrum.waviness
                        ),
                    ));
                }
            }
            TrackCoherence::Table {
                wavenumber_cpm,
                coherency,
            } => {
                if wavenumber_cpm.is_empty() || wavenumber_cpm.len() != coherency.len() {
                    return Err(ExcitationError::invalid(
                        field,
                        format!(
                            "{} wavenumbers and {} coherencies: expected equal, non-empty columns",
                            wavenumber_cpm.len(),
                            coherency.len()
                        ),
                    ));
                }
                for (i, (n, r)) in wavenumber_cpm.iter().zip(coherency).enumerate() {
                    require_positive(&format!("{field}[{i}][0]"), *n)?;
                    if i > 0 && *n <= wavenumber_cpm[i - 1] {
                        return Err(ExcitationError::invalid(
                            format!("{field}[{i}][0]"),
                            format!(
                                "{n} cycle/m does not increase: expected increasing wavenumbers"
                            ),
                        ));
                    }
                    if !(0.0..=1.0).contains(r) {
                        return Err(ExcitationError::invalid(
                            format!("{field}[{i}][1]"),
                            format!("coherency {r}: expected a value in [0, 1]"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The coherency rho at `n_cpm` for tracks `spacing_m` apart.
    pub fn coherency(&self, n_cpm: f64, spacing_m: f64) -> f64 {
        match self {
            TrackCoherence::Isotropic => {
                bessel::x_k1(std::f64::consts::TAU * n_cpm * spacing_m).clamp(0.0, 1.0)
            }
            TrackCoherence::Table {
                wavenumber_cpm: n,
                coherency: r,
            } => {
                let i = n.partition_point(|&v| v <= n_cpm);
                if i == 0 {
                    r[0]
                } else if i == n.len() {
                    r[n.len() - 1]
                } else {
                    let t = (n_cpm - n[i - 1]) / (n[i] - n[i - 1]);
                    r[i - 1] + t * (r[i] - r[i - 1])
                }
            }
        }
    }
}

/// A validated road description.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadSpec {
    /// The displacement PSD.
    pub spectrum: RoadSpectrum,
    /// The coherence between the tracks.
    pub coherence: TrackCoherence,
    /// The distance B between the wheel tracks, m (2 b1 of the truck: 2.2 m).
    pub track_spacing_m: f64,
    /// Where the profile starts (the west end of the approach platform), m.
    pub start_m: f64,
    /// The length to cover (approaches and bridge), m.
    pub length_m: f64,
    /// The grid step, m: below 1 / (2 n_max).
    pub step_m: f64,
    /// The tyre contact length for the moving-average smoothing, m (None: no smoothing).
    pub contact_length_m: Option<f64>,
}

impl RoadSpec {
    /// Checks every parameter. Field paths as in the road configuration format.
    pub fn validate(&self) -> Result<(), ExcitationError> {
        self.spectrum.validate("spectrum")?;
        self.coherence
            .validate(&self.spectrum, "tracks.coherence")?;
        require_positive("tracks.spacing_m", self.track_spacing_m)?;
        if !self.start_m.is_finite() {
            return Err(ExcitationError::invalid(
                "grid.start_m",
                format!("{}: expected a finite position", self.start_m),
            ));
        }
        require_positive("grid.length_m", self.length_m)?;
        require_positive("grid.step_m", self.step_m)?;
        let nyquist = 0.5 / self.step_m;
        if self.spectrum.band_cpm[1] >= nyquist {
            return Err(ExcitationError::invalid(
                "grid.step_m",
                format!(
                    "{} m resolves wavenumbers up to {nyquist} cycle/m only: expected a step below \
                     1 / (2 n_max) = {} m",
                    self.step_m,
                    0.5 / self.spectrum.band_cpm[1]
                ),
            ));
        }
        if let Some(l) = self.contact_length_m {
            require_positive("tyre.contact_length_m", l)?;
        }
        Ok(())
    }

    /// The grid size: the smallest 2^a 3^b 5^c (fast FFT sizes) covering the length, with the
    /// top band cell below Nyquist.
    fn grid_points(&self) -> usize {
        let needed = (self.length_m / self.step_m - 1e-9).ceil() as usize + 1;
        let mut n = needed.max(8);
        loop {
            let mut m = n;
            for p in [2, 3, 5] {
                while m.is_multiple_of(p) {
                    m /= p;
                }
            }
            let dn = 1.0 / (n as f64 * self.step_m);
            let top = ((n - 1) / 2) as f64 * dn;
            if m == 1 && top + 0.5 * dn >= self.spectrum.band_cpm[1] {
                return n;
            }
            n += 1;
        }
    }
}

/// Two road profiles on a regular grid, one period each.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadProfile {
    /// x of the first sample, m.
    pub start_m: f64,
    /// Grid step, m.
    pub step_m: f64,
    /// The number of samples covering the requested length.
    pub covered: usize,
    /// Track 1 and track 2 elevations, m: one full period each (`period_m / step_m` samples,
    /// at least `covered`).
    pub tracks: [Vec<f64>; 2],
}

impl RoadProfile {
    /// The period of the profiles, m.
    pub fn period_m(&self) -> f64 {
        self.tracks[0].len() as f64 * self.step_m
    }

    /// The samples of `track` (0 or 1) over the requested length.
    pub fn covered(&self, track: usize) -> &[f64] {
        &self.tracks[track][..self.covered]
    }

    /// The elevation of `track` at `x_m`, linearly interpolated (the profile is periodic).
    pub fn elevation_m(&self, track: usize, x_m: f64) -> f64 {
        let t = &self.tracks[track];
        let s = ((x_m - self.start_m) / self.step_m).rem_euclid(t.len() as f64);
        let i = (s.floor() as usize).min(t.len() - 1);
        let w = s - i as f64;
        t[i] * (1.0 - w) + t[(i + 1) % t.len()] * w
    }
}

/// sin(x) / x.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 { 1.0 } else { x.sin() / x }
}

/// Generates the two tracks for `spec` from the random stream `(seed, "road")`.
pub fn generate(spec: &RoadSpec, seed: u64) -> Result<RoadProfile, ExcitationError> {
    use rand_chacha::rand_core::Rng;

    spec.validate()?;
    let nx = spec.grid_points();
    let dn = 1.0 / (nx as f64 * spec.step_m);
    let mut rng = crate::rng::stream(seed, ROAD_STREAM);
    let fft = RealFftPlanner::<f64>::new().plan_fft_inverse(nx);
    let mut spectra = [fft.make_input_vec(), fft.make_input_vec()];
    let (track_one, track_two) = spectra.split_at_mut(1);
    let bins = track_one[0][1..=(nx - 1) / 2]
        .iter_mut()
        .zip(&mut track_two[0][1..=(nx - 1) / 2]);
    for (i, (x1, x2)) in (1..).zip(bins) {
        let n = i as f64 * dn;
        let var = spec
            .spectrum
            .variance_between_m2(n - 0.5 * dn, n + 0.5 * dn);
        if var <= 0.0 {
            continue;
        }
        let theta = phase_from_u64(rng.next_u64());
        let phi = phase_from_u64(rng.next_u64());
        let smooth = spec
            .contact_length_m
            .map_or(1.0, |l| sinc(std::f64::consts::PI * n * l));
        // The inverse real FFT gives 2 Re(X e^(2 pi i k i / N)): X = a e^(i theta) / 2.
        let half_amp = 0.5 * (2.0 * var).sqrt() * smooth;
        let rho = spec.coherence.coherency(n, spec.track_spacing_m);
        let shared = Complex64::from_polar(half_amp, theta);
        let own = Complex64::from_polar(half_amp, phi);
        *x1 = shared;
        *x2 = shared * rho + own * (1.0 - rho * rho).sqrt();
    }
    let mut tracks = [vec![0.0; nx], vec![0.0; nx]];
    for (spectrum, track) in spectra.iter_mut().zip(tracks.iter_mut()) {
        fft.process(spectrum, track)
            .expect("lengths from the same plan; DC and Nyquist are zero");
    }
    let covered = ((spec.length_m / spec.step_m + 1e-9).floor() as usize + 1).min(nx);
    Ok(RoadProfile {
        start_m: spec.start_m,
        step_m: spec.step_m,
        covered,
        tracks,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_spec() -> RoadSpec {
        RoadSpec {
            spectrum: RoadSpectrum::default(),
            coherence: TrackCoherence::Isotropic,
            track_spacing_m: 2.0,
            start_m: -100.0,
            length_m: 700.0,
            step_m: 0.04,
            contact_length_m: None,
        }
    }

    /// ISO 8608 class means A-E from the data sheet (verified): 16, 64, 256, 1024, 4096 e-6 m^3.
    #[test]
    fn class_means_match_the_sheet() {
        let sheet = [16.0, 64.0, 256.0, 1024.0, 4096.0];
        for (class, want) in RoadClass::ALL.iter().zip(sheet) {
            assert!((class.g_d_n0_m3() / 1e-6 - want).abs() < 1e-9, "{class}");
        }
        assert!("Z".parse::<RoadClass>().unwrap_err().contains("\"Z\""));
    }

    /// Class B over 0.01-10 cycle/m: G0 n0^2 (1/n_min - 1/n_max) = 64e-6 * 0.01 * 99.9
    /// = 6.3936e-5 m^2, rms 7.996 mm (the sheet's "about 8 mm").
    #[test]
    fn class_b_band_rms_is_eight_millimetres() {
        let rms = RoadSpectrum::default().band_variance_m2().sqrt();
        assert!((rms - 6.3936e-5f64.sqrt()).abs() < 1e-12, "{rms}");
        assert!((rms - 0.008).abs() < 1e-4);
    }

    /// The isotropic coherency at B = 2 m against the sheet: 0.98, 0.77, 0.50, 0.18, 0.006 at
    /// n = 0.01, 0.05, 0.1, 0.2, 0.5 cycle/m (two significant digits printed: +-0.005, and
    /// 0.0005 for the last).
    #[test]
    fn isotropic_coherency_matches_the_sheet() {
        let c = TrackCoherence::Isotropic;
        for (n, want, tol) in [
            (0.01, 0.98, 0.005),
            (0.05, 0.77, 0.005),
            (0.1, 0.50, 0.005),
            (0.2, 0.18, 0.005),
            (0.5, 0.006, 0.0005),
        ] {
            let got = c.coherency(n, 2.0);
            assert!((got - want).abs() <= tol, "rho({n}) = {got}, sheet {want}");
        }
        let table = TrackCoherence::Table {
            wavenumber_cpm: vec![0.1, 0.3],
            coherency: vec![0.8, 0.2],
        };
        assert!((table.coherency(0.2, 2.0) - 0.5).abs() < 1e-15);
        assert_eq!(table.coherency(0.01, 2.0), 0.8);
        assert_eq!(table.coherency(5.0, 2.0), 0.2);
    }

    /// Exact: track 1's variance is the band integral of G_d to rounding (deterministic
    /// amplitudes), for any seed; track 1's periodogram at each harmonic is the cell variance.
    #[test]
    fn track_one_carries_exactly_the_band_variance() {
        let spec = paper_spec();
        let road = generate(&spec, 5).unwrap();
        let t = &road.tracks[0];
        let var = t.iter().map(|v| v * v).sum::<f64>() / t.len() as f64;
        let target = spec.spectrum.band_variance_m2();
        assert!((var - target).abs() < 1e-10 * target, "{var} vs {target}");
        assert!(road.period_m() >= spec.length_m);
        assert_eq!(road.covered, (700.0f64 / 0.04).round() as usize + 1);
    }

    /// The tyre-patch smoothing equals a direct moving average over the contact length (the
    /// average of the linearly interpolated profile over [x - l/2, x + l/2], by the trapezoid rule
    /// on a 200-times finer grid). Tolerance: the interpolation and quadrature errors of the
    /// direct average, of order (dx n_max)^2 times the rms: 1 % of the rms.
    #[test]
    fn tyre_patch_smoothing_is_a_moving_average() {
        let mut spec = paper_spec();
        spec.length_m = 60.0;
        spec.step_m = 0.01;
        spec.spectrum.band_cpm = [0.05, 5.0];
        let rough = generate(&spec, 9).unwrap();
        spec.contact_length_m = Some(0.3);
        let smooth = generate(&spec, 9).unwrap();
        let rms = spec.spectrum.band_variance_m2().sqrt();
        for k in (100..5000).step_by(97) {
            let x = spec.start_m + k as f64 * spec.step_m;
            let n = 200;
            let h = 0.3 / n as f64;
            let mut s = 0.0;
            for i in 0..=n {
                let w = if i == 0 || i == n { 0.5 } else { 1.0 };
                s += w * rough.elevation_m(0, x - 0.15 + i as f64 * h);
            }
            let direct = s * h / 0.3;
            let got = smooth.tracks[0][k];
            assert!(
                (got - direct).abs() < 0.01 * rms,
                "x = {x}: {got} vs {direct}"
            );
        }
    }

    #[test]
    fn bad_road_input_names_the_field() {
        let mut spec = paper_spec();
        spec.step_m = 0.05;
        assert_eq!(spec.validate().unwrap_err().field(), "grid.step_m");
        let mut spec = paper_spec();
        spec.spectrum.waviness = 2.5;
        assert_eq!(spec.validate().unwrap_err().field(), "tracks.coherence");
        let mut spec = paper_spec();
        spec.spectrum.band_cpm = [0.5, 0.1];
        assert_eq!(spec.validate().unwrap_err().field(), "spectrum.band_cpm[1]");
        let mut spec = paper_spec();
        spec.track_spacing_m = 0.0;
        assert_eq!(spec.validate().unwrap_err().field(), "tracks.spacing_m");
        let mut spec = paper_spec();
        spec.coherence = TrackCoherence::Table {
            wavenumber_cpm: vec![0.1, 0.05],
            coherency: vec![0.5, 0.4],
        };
        assert_eq!(
            spec.validate().unwrap_err().field(),
            "tracks.coherence[1][0]"
        );
    }
}
