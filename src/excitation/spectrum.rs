//! One-point turbulence spectra, Kaimal type in Stroemmen's (2006) form (reference/wind.md
//! section 2, verified), and the turbulence parameters of the paper.
//!
//! S_n(f) / sigma_n^2 = A_n (L_n/U) / (1 + 1.5 A_n f L_n/U)^(5/3), one-sided, f in Hz, which
//! integrates to exactly 1 over 0..inf; over 0..f_c it integrates to
//! 1 - (1 + 1.5 A_n f_c L_n/U)^(-2/3).

use std::fmt;

use super::{ExcitationError, require_positive};

/// A turbulence component: u along the mean wind, v across it (horizontal), w vertical.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Component {
    /// Along-wind.
    U,
    /// Across-wind, horizontal.
    V,
    /// Vertical.
    W,
}

impl Component {
    /// u, v, w in this order: the order of every per-component array in this module.
    pub const ALL: [Component; 3] = [Component::U, Component::V, Component::W];

    /// 0, 1, 2 for u, v, w.
    pub fn index(self) -> usize {
        self as usize
    }

    /// `u`, `v` or `w`.
    pub fn name(self) -> &'static str {
        ["u", "v", "w"][self.index()]
    }
}

impl fmt::Display for Component {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The one-sided Kaimal-type PSD S(f), m^2/s^2/Hz, for `sigma_mps`, length scale `length_m`,
/// mean speed `speed_mps` and the constant `a` (A_n).
pub fn kaimal_psd(freq_hz: f64, sigma_mps: f64, length_m: f64, speed_mps: f64, a: f64) -> f64 {
    let time_scale_s = length_m / speed_mps;
    let x = 1.0 + 1.5 * a * freq_hz * time_scale_s;
    // x^(-5/3) = 1 / (x cbrt(x)^2): cbrt is cheaper than powf.
    let c = x.cbrt();
    sigma_mps * sigma_mps * a * time_scale_s / (x * c * c)
}

/// The fraction of the variance of the Kaimal-type spectrum between 0 and `freq_hz` (closed form).
pub fn kaimal_fraction_below(freq_hz: f64, length_m: f64, speed_mps: f64, a: f64) -> f64 {
    1.0 - (1.0 + 1.5 * a * freq_hz * length_m / speed_mps).powf(-2.0 / 3.0)
}

/// Turbulence parameters: intensities and length scales relative to u, and the spectrum's
/// constants. Defaults are the paper's (after Stroemmen 2006). This is also the `[turbulence]`
/// table of the wind configuration (every field optional), checked by [`Turbulence::validate`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Turbulence {
    /// L_u, m (paper: 100 m).
    pub length_scale_u_m: f64,
    /// L_v / L_u (paper: 0.25).
    pub length_ratio_v: f64,
    /// L_w / L_u (paper: 0.10; the N400 handbook uses 1/12).
    pub length_ratio_w: f64,
    /// I_v / I_u (paper: 0.75).
    pub intensity_ratio_v: f64,
    /// I_w / I_u (paper: 0.50).
    pub intensity_ratio_w: f64,
    /// A_u, A_v, A_w of the spectrum (6.8, 9.4, 9.4).
    pub spectrum_a: [f64; 3],
}

impl Default for Turbulence {
    fn default() -> Self {
        Turbulence {
            length_scale_u_m: 100.0,
            length_ratio_v: 0.25,
            length_ratio_w: 0.10,
            intensity_ratio_v: 0.75,
            intensity_ratio_w: 0.50,
            spectrum_a: [6.8, 9.4, 9.4],
        }
    }
}

impl Turbulence {
    /// Checks every parameter is positive; `field` prefixes the error paths (`turbulence`).
    pub fn validate(&self, field: &str) -> Result<(), ExcitationError> {
        require_positive(&format!("{field}.length_scale_u_m"), self.length_scale_u_m)?;
        require_positive(&format!("{field}.length_ratio_v"), self.length_ratio_v)?;
        require_positive(&format!("{field}.length_ratio_w"), self.length_ratio_w)?;
        require_positive(
            &format!("{field}.intensity_ratio_v"),
            self.intensity_ratio_v,
        )?;
        require_positive(
            &format!("{field}.intensity_ratio_w"),
            self.intensity_ratio_w,
        )?;
        for (i, a) in self.spectrum_a.iter().enumerate() {
            require_positive(&format!("{field}.spectrum_a[{i}]"), *a)?;
        }
        Ok(())
    }

    /// The integral length scales L_u, L_v, L_w, m.
    pub fn length_scales_m(&self) -> [f64; 3] {
        let l = self.length_scale_u_m;
        [l, l * self.length_ratio_v, l * self.length_ratio_w]
    }

    /// The standard deviations (sigma_u, sigma_v, sigma_w) for mean speed `speed_mps` and
    /// along-wind intensity `intensity_u`.
    pub fn sigmas_mps(&self, speed_mps: f64, intensity_u: f64) -> [f64; 3] {
        let s = speed_mps * intensity_u;
        [s, s * self.intensity_ratio_v, s * self.intensity_ratio_w]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spectrum integrates to sigma^2: the closed form 1 - (1 + 1.5 A f_c L/U)^(-2/3) is
    /// checked against a quadrature of the PSD. Over 0..inf the substitution
    /// f = tau (g / (1 - g))^3, tau = U / (1.5 A L) the spectrum's corner, maps the range to 0..1
    /// with an integrand that vanishes smoothly at both ends (like (1 - g) at g = 1), so composite
    /// Simpson with 20000 panels is accurate far below the 1e-6 asserted.
    #[test]
    fn spectra_integrate_to_sigma_squared() {
        let turb = Turbulence::default();
        let sigma = 2.5;
        let speed = 30.0;
        for (c, (&l, &a)) in turb
            .length_scales_m()
            .iter()
            .zip(turb.spectrum_a.iter())
            .enumerate()
        {
            let tau = speed / (1.5 * a * l);
            let n = 20_000;
            let h = 1.0 / n as f64;
            let integrand = |g: f64| {
                if g >= 1.0 {
                    return 0.0;
                }
                let r = g / (1.0 - g);
                let f = tau * r * r * r;
                let df_dg = tau * 3.0 * r * r / ((1.0 - g) * (1.0 - g));
                kaimal_psd(f, sigma, l, speed, a) * df_dg
            };
            let mut sum = integrand(0.0) + integrand(1.0);
            for i in 1..n {
                sum += integrand(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            let total = sum * h / 3.0;
            assert!(
                (total / (sigma * sigma) - 1.0).abs() < 1e-6,
                "component {c}: {total}"
            );
            // 0..5 Hz against the closed form.
            let fc = 5.0;
            let n = 200_000;
            let h = fc / n as f64;
            let mut sum = kaimal_psd(0.0, sigma, l, speed, a) + kaimal_psd(fc, sigma, l, speed, a);
            for i in 1..n {
                sum += kaimal_psd(i as f64 * h, sigma, l, speed, a)
                    * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            let band = sum * h / 3.0 / (sigma * sigma);
            let closed = kaimal_fraction_below(fc, l, speed, a);
            assert!(
                (band - closed).abs() < 1e-9,
                "component {c}: {band} vs {closed}"
            );
        }
    }

    /// reference/wind.md section 5: the variance above the 5 Hz Nyquist frequency at U = 30 m/s
    /// is about 3 % (u), 7 % (v), 12 % (w) with the paper's length scales.
    #[test]
    fn variance_above_nyquist_matches_the_sheet() {
        let turb = Turbulence::default();
        let lost: Vec<f64> = (0..3)
            .map(|c| {
                1.0 - kaimal_fraction_below(
                    5.0,
                    turb.length_scales_m()[c],
                    30.0,
                    turb.spectrum_a[c],
                )
            })
            .collect();
        for (got, sheet) in lost.iter().zip([0.03, 0.07, 0.12]) {
            assert!((got - sheet).abs() < 0.006, "{lost:?}");
        }
    }

    #[test]
    fn bad_turbulence_names_the_field() {
        let turb = Turbulence {
            length_scale_u_m: 0.0,
            ..Turbulence::default()
        };
        let err = turb.validate("turbulence").unwrap_err();
        assert_eq!(err.field(), "turbulence.length_scale_u_m");
        let turb = Turbulence {
            length_ratio_w: -0.1,
            ..Turbulence::default()
        };
        assert_eq!(
            turb.validate("turbulence").unwrap_err().field(),
            "turbulence.length_ratio_w"
        );
    }
}
