//! Mean wind speed and turbulence intensity, EN 1991-1-4 (section 4.3 and 4.4; reference/wind.md
//! section 1, verified).
//!
//! U(z) = k_r ln(z/z0) c_o U_b for z_min <= z <= 200 m and U(z_min) below z_min, with
//! k_r = 0.19 (z0/0.05)^0.07; I_u(z) = 1/(c_o ln(z/z0)) with the same z_min floor. The paper takes
//! the orography factor c_o = 1 and terrain category II.

use std::fmt;
use std::str::FromStr;

use super::{ExcitationError, require_positive};

/// The upper height of validity of the EN 1991-1-4 profile, m.
pub const MAX_HEIGHT_M: f64 = 200.0;

/// The roughness length of terrain category II, the reference of the terrain factor, m.
const REFERENCE_ROUGHNESS_M: f64 = 0.05;

/// EN 1991-1-4 terrain categories (Table 4.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TerrainCategory {
    /// Sea or coastal area exposed to the open sea.
    Zero,
    /// Lakes or flat land with negligible vegetation.
    I,
    /// Low vegetation, isolated obstacles (the paper's case).
    II,
    /// Regular vegetation, villages, suburbs.
    III,
    /// At least 15 % of the surface covered with buildings of mean height over 15 m.
    IV,
}

impl TerrainCategory {
    /// All categories, in order.
    pub const ALL: [TerrainCategory; 5] = [
        TerrainCategory::Zero,
        TerrainCategory::I,
        TerrainCategory::II,
        TerrainCategory::III,
        TerrainCategory::IV,
    ];

    /// Roughness length z0, m.
    pub fn roughness_length_m(self) -> f64 {
        match self {
            TerrainCategory::Zero => 0.003,
            TerrainCategory::I => 0.01,
            TerrainCategory::II => 0.05,
            TerrainCategory::III => 0.3,
            TerrainCategory::IV => 1.0,
        }
    }

    /// Minimum height z_min, m: below it the profile is constant.
    pub fn min_height_m(self) -> f64 {
        match self {
            TerrainCategory::Zero | TerrainCategory::I => 1.0,
            TerrainCategory::II => 2.0,
            TerrainCategory::III => 5.0,
            TerrainCategory::IV => 10.0,
        }
    }

    /// Terrain factor k_r = 0.19 (z0 / z0,II)^0.07 (EN 1991-1-4 eq. 4.5).
    pub fn terrain_factor(self) -> f64 {
        0.19 * (self.roughness_length_m() / REFERENCE_ROUGHNESS_M).powf(0.07)
    }

    /// The name as written in configuration files: `0`, `I`, `II`, `III`, `IV`.
    pub fn name(self) -> &'static str {
        match self {
            TerrainCategory::Zero => "0",
            TerrainCategory::I => "I",
            TerrainCategory::II => "II",
            TerrainCategory::III => "III",
            TerrainCategory::IV => "IV",
        }
    }
}

impl fmt::Display for TerrainCategory {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for TerrainCategory {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        TerrainCategory::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown terrain category \"{s}\": expected one of \"0\", \"I\", \"II\", \
                     \"III\", \"IV\" (EN 1991-1-4 Table 4.1)"
                )
            })
    }
}

/// The EN 1991-1-4 mean wind profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeanWind {
    /// Terrain category.
    pub terrain: TerrainCategory,
    /// Orography factor c_o (taken constant with height; 1 in the paper).
    pub orography: f64,
    /// Basic wind speed U_b (10 m above terrain of category II), m/s.
    pub basic_speed_mps: f64,
}

impl MeanWind {
    /// A validated profile. `field` prefixes the error paths (e.g. `mean_wind`).
    pub fn new(
        terrain: TerrainCategory,
        orography: f64,
        basic_speed_mps: f64,
        field: &str,
    ) -> Result<MeanWind, ExcitationError> {
        require_positive(&format!("{field}.orography"), orography)?;
        require_positive(&format!("{field}.basic_speed_mps"), basic_speed_mps)?;
        Ok(MeanWind {
            terrain,
            orography,
            basic_speed_mps,
        })
    }

    /// The profile whose mean speed at `height_m` is `speed_mps`.
    pub fn from_reference(
        terrain: TerrainCategory,
        orography: f64,
        height_m: f64,
        speed_mps: f64,
        field: &str,
    ) -> Result<MeanWind, ExcitationError> {
        require_positive(&format!("{field}.orography"), orography)?;
        require_positive(&format!("{field}.reference.speed_mps"), speed_mps)?;
        let unit = MeanWind {
            terrain,
            orography,
            basic_speed_mps: 1.0,
        };
        let factor = unit.speed_mps(height_m, &format!("{field}.reference.height_m"))?;
        Ok(MeanWind {
            basic_speed_mps: speed_mps / factor,
            ..unit
        })
    }

    /// The height the profile formula is evaluated at: `z` floored at z_min; an error below
    /// ground or above 200 m.
    fn effective_height_m(&self, height_m: f64, field: &str) -> Result<f64, ExcitationError> {
        if !(height_m.is_finite() && height_m > 0.0) {
            return Err(ExcitationError::invalid(
                field,
                format!("height {height_m} m is not above ground: expected z > 0"),
            ));
        }
        if height_m > MAX_HEIGHT_M {
            return Err(ExcitationError::invalid(
                field,
                format!(
                    "height {height_m} m is above {MAX_HEIGHT_M} m, the limit of the EN 1991-1-4 \
                     profile"
                ),
            ));
        }
        Ok(height_m.max(self.terrain.min_height_m()))
    }

    /// Mean wind speed U(z), m/s. `field` names the height in errors.
    pub fn speed_mps(&self, height_m: f64, field: &str) -> Result<f64, ExcitationError> {
        let z = self.effective_height_m(height_m, field)?;
        Ok(self.terrain.terrain_factor()
            * (z / self.terrain.roughness_length_m()).ln()
            * self.orography
            * self.basic_speed_mps)
    }

    /// Along-wind turbulence intensity I_u(z) = 1/(c_o ln(z/z0)).
    pub fn turbulence_intensity_u(
        &self,
        height_m: f64,
        field: &str,
    ) -> Result<f64, ExcitationError> {
        let z = self.effective_height_m(height_m, field)?;
        Ok(1.0 / (self.orography * (z / self.terrain.roughness_length_m()).ln()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand values (computed on paper from EN 1991-1-4 eqs. 4.3-4.5, U_b = 25 m/s, c_o = 1):
    /// k_r = 0.19 (z0/0.05)^0.07; U(z) = k_r ln(z/z0) U_b; I_u = 1/ln(z/z0); z floored at z_min.
    #[test]
    fn profile_matches_hand_values_for_each_category() {
        // (category, k_r, U(50 m), U(1.5 m) (at or below z_min for II-IV), I_u(50 m))
        let cases = [
            // 0: k_r = 0.19 * 0.06^0.07 = 0.156036; ln(50/0.003) = 9.72117
            (
                TerrainCategory::Zero,
                0.156036,
                37.9212,
                25.0 * 0.156036 * 6.21461,
                0.102868,
            ),
            // I: k_r = 0.19 * 0.2^0.07 = 0.169756; ln(5000) = 8.51719
            (
                TerrainCategory::I,
                0.169756,
                36.1462,
                25.0 * 0.169756 * 5.01064,
                0.117410,
            ),
            // II: k_r = 0.19; ln(1000) = 6.90776; z_min = 2: ln(40) = 3.68888
            (
                TerrainCategory::II,
                0.19,
                32.8118,
                25.0 * 0.19 * 3.68888,
                0.144765,
            ),
            // III: k_r = 0.19 * 6^0.07 = 0.215389; ln(166.667) = 5.11600; z_min 5: ln(16.667)
            (
                TerrainCategory::III,
                0.215389,
                27.5483,
                25.0 * 0.215389 * 2.81341,
                0.195465,
            ),
            // IV: k_r = 0.19 * 20^0.07 = 0.234329; ln(50) = 3.91202; z_min 10: ln(10)
            (
                TerrainCategory::IV,
                0.234329,
                22.9175,
                25.0 * 0.234329 * std::f64::consts::LN_10,
                0.255622,
            ),
        ];
        for (cat, k_r, u50, u_low, i50) in cases {
            let wind = MeanWind::new(cat, 1.0, 25.0, "m").unwrap();
            assert!((cat.terrain_factor() - k_r).abs() < 1e-6, "{cat}: k_r");
            let u = wind.speed_mps(50.0, "z").unwrap();
            assert!((u - u50).abs() < 1e-3, "{cat}: U(50) = {u}, hand {u50}");
            let low = wind.speed_mps(1.5, "z").unwrap();
            assert!(
                (low - u_low).abs() < 1e-3,
                "{cat}: U(1.5) = {low}, hand {u_low}"
            );
            let i = wind.turbulence_intensity_u(50.0, "z").unwrap();
            assert!((i - i50).abs() < 1e-6, "{cat}: I_u(50) = {i}, hand {i50}");
        }
    }

    #[test]
    fn reference_speed_gives_that_speed_at_that_height() {
        let wind = MeanWind::from_reference(TerrainCategory::II, 1.0, 50.0, 30.0, "m").unwrap();
        assert!((wind.speed_mps(50.0, "z").unwrap() - 30.0).abs() < 1e-12);
        // 30 / (0.19 ln 1000) = 22.8571
        assert!((wind.basic_speed_mps - 22.857_60).abs() < 1e-4);
    }

    #[test]
    fn bad_input_names_the_field() {
        let wind = MeanWind::new(TerrainCategory::II, 1.0, 25.0, "mean_wind").unwrap();
        let err = wind.speed_mps(-1.0, "points[2]").unwrap_err();
        assert_eq!(err.field(), "points[2]");
        assert!(err.to_string().contains("-1"), "{err}");
        let err = wind.speed_mps(250.0, "points[0]").unwrap_err();
        assert!(err.to_string().contains("200"), "{err}");
        let err = MeanWind::new(TerrainCategory::II, 1.0, 0.0, "mean_wind").unwrap_err();
        assert_eq!(err.field(), "mean_wind.basic_speed_mps");
        let err = MeanWind::new(TerrainCategory::II, 1.0, -3.0, "mean_wind").unwrap_err();
        assert!(err.to_string().contains("-3"), "{err}");
        let err = "V".parse::<TerrainCategory>().unwrap_err();
        assert!(err.contains("\"V\"") && err.contains("II"), "{err}");
    }
}
