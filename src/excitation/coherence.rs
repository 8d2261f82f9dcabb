//! Davenport exponential coherence with 3D separations (reference/wind.md section 3, verified).
//!
//! Coh_nn(f, d) = exp(-f sqrt((C_nx dx)^2 + (C_ny dy)^2 + (C_nz dz)^2) / U_m), U_m = (U_i + U_j)/2,
//! f in Hz (the "Hz form": sources written with angular frequency use C/(2 pi)). Here x, y, z are
//! the *wind* frame: along the mean wind, across it, vertical. With the mean wind along the bridge
//! frame's +y (see the module doc of [`super`]), the along-wind separation is the bridge `dy` and
//! the across-wind separation the bridge `dx`. Cross-component coherence is neglected.

use super::{Component, ExcitationError, require_non_negative};

/// Decay constants per component, each `[along-wind, across-wind, vertical]`, Hz form. Defaults:
/// the N400 values of the data sheet (u: 3, 10, 10; v: 6, 6.5, 6.5; w: 3, 6.5, 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Davenport {
    /// Indexed by [`Component::index`], then [along-wind, across-wind, vertical].
    pub decay: [[f64; 3]; 3],
    /// The mean wind's horizontal unit vector in the bridge frame (x, y); `None`: along +y (the
    /// along-wind separation is `dy`, the across-wind one `dx`, exactly). With a skewed wind e
    /// the separation d is projected: along = d . e, across = d . (z x e).
    pub mean_wind_axis: Option<[f64; 2]>,
}

impl Default for Davenport {
    fn default() -> Self {
        Davenport {
            decay: [[3.0, 10.0, 10.0], [6.0, 6.5, 6.5], [3.0, 6.5, 3.0]],
            mean_wind_axis: None,
        }
    }
}

impl Davenport {
    /// Checks the constants are finite and non-negative; `field` prefixes the paths (`coherence`).
    pub fn validate(&self, field: &str) -> Result<(), ExcitationError> {
        for c in Component::ALL {
            for (i, v) in self.decay[c.index()].iter().enumerate() {
                require_non_negative(&format!("{field}.{c}[{i}]"), *v)?;
            }
        }
        Ok(())
    }

    /// The weighted separation sqrt((C_x d_along)^2 + (C_y d_across)^2 + (C_z dz)^2), m, of two
    /// points given in the bridge frame (x along the deck, y across, z up).
    pub fn weighted_distance_m(&self, component: Component, a_m: [f64; 3], b_m: [f64; 3]) -> f64 {
        let [c_along, c_across, c_vertical] = self.decay[component.index()];
        let (dx, dy) = (b_m[0] - a_m[0], b_m[1] - a_m[1]);
        let (along, across) = match self.mean_wind_axis {
            None => (c_along * dy, c_across * dx),
            Some([ex, ey]) => (
                c_along * (dx * ex + dy * ey),
                c_across * (dy * ex - dx * ey),
            ),
        };
        let vertical = c_vertical * (b_m[2] - a_m[2]);
        (along * along + across * across + vertical * vertical).sqrt()
    }

    /// The coherence of `component` at `freq_hz` between two points with mean speeds `speed_a_mps`
    /// and `speed_b_mps`.
    pub fn coherence(
        &self,
        component: Component,
        freq_hz: f64,
        a_m: [f64; 3],
        b_m: [f64; 3],
        speed_a_mps: f64,
        speed_b_mps: f64,
    ) -> f64 {
        let mean_speed = 0.5 * (speed_a_mps + speed_b_mps);
        (-freq_hz * self.weighted_distance_m(component, a_m, b_m) / mean_speed).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separations_use_the_wind_frame() {
        let d = Davenport::default();
        let o = [0.0, 0.0, 50.0];
        // 10 m along the deck is across the wind: C_uy = 10; f = 1 Hz, U = 30: exp(-100/30).
        let c = d.coherence(Component::U, 1.0, o, [10.0, 0.0, 50.0], 30.0, 30.0);
        assert!((c - (-100.0f64 / 30.0).exp()).abs() < 1e-15);
        // 10 m across the deck is along the wind: C_ux = 3.
        let c = d.coherence(Component::U, 1.0, o, [0.0, 10.0, 50.0], 30.0, 30.0);
        assert!((c - (-1.0f64).exp()).abs() < 1e-15);
        // 3-4-0 triangle with unit constants and the mean of the two speeds.
        let unit = Davenport {
            decay: [[1.0; 3]; 3],
            mean_wind_axis: None,
        };
        let c = unit.coherence(Component::W, 2.0, o, [3.0, 4.0, 50.0], 10.0, 30.0);
        assert!((c - (-2.0f64 * 5.0 / 20.0).exp()).abs() < 1e-15);
        // A wind 30 degrees from the deck axis: 10 m along the deck is 10 cos 30 along the
        // wind and 10 sin 30 across it: exp(-f sqrt((3 * 8.660)^2 + (10 * 5)^2) / U).
        let r = 30f64.to_radians();
        let skew = Davenport {
            mean_wind_axis: Some([r.cos(), r.sin()]),
            ..Davenport::default()
        };
        let c = skew.coherence(Component::U, 1.0, o, [10.0, 0.0, 50.0], 30.0, 30.0);
        let hand = (-(3.0f64 * 8.660_254_037_844_386).hypot(10.0 * 5.0) / 30.0).exp();
        assert!((c - hand).abs() < 1e-15, "{c} vs {hand}");
        // 10 m across the deck: 10 sin 30 along, 10 cos 30 across.
        let c = skew.coherence(Component::U, 1.0, o, [0.0, 10.0, 50.0], 30.0, 30.0);
        let hand = (-(3.0f64 * 5.0).hypot(10.0 * 8.660_254_037_844_386) / 30.0).exp();
        assert!((c - hand).abs() < 1e-15, "{c} vs {hand}");
        // f = 0: full coherence.
        assert_eq!(
            d.coherence(Component::V, 0.0, o, [50.0, 0.0, 0.0], 1.0, 1.0),
            1.0
        );
    }
}
