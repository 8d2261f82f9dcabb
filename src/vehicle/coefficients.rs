//! The truck's aerodynamic coefficient table (the vehicle file's `[aerodynamics.coefficients]`):
//! six curves against the yaw angle psi >= 0, linearly interpolated, odd in psi for side,
//! roll and yaw (the signs: [`super::aero`]). Plain data below the truck that holds it.

use serde::Serialize;

use super::input::RawCoefficients;

/// The six coefficient curves, psi >= 0, linearly interpolated.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoefficientTable {
    pub psi_rad: Vec<f64>,
    /// Per row: C_D, C_S, C_L, C_R, C_P, C_Y.
    pub rows: Vec<[f64; 6]>,
}

/// The six coefficients at one yaw angle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Coefficients {
    pub drag: f64,
    pub side: f64,
    pub lift: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
}

/// Which coefficients are odd in psi (side, roll, yaw).
const ODD: [bool; 6] = [false, true, false, true, false, true];
const NAMES: [&str; 6] = ["drag", "side", "lift", "roll", "pitch", "yaw"];

impl CoefficientTable {
    /// Checks the table; an error is (field, message).
    pub fn from_raw(raw: &RawCoefficients) -> Result<CoefficientTable, (String, String)> {
        let psi = &raw.psi_deg;
        let columns = [
            &raw.drag, &raw.side, &raw.lift, &raw.roll, &raw.pitch, &raw.yaw,
        ];
        if psi.len() < 2 {
            return Err((
                "psi_deg".into(),
                format!(
                    "{} yaw angles given: expected at least 2, from 0 to at least 90 degrees",
                    psi.len()
                ),
            ));
        }
        for (i, p) in psi.iter().enumerate() {
            if !p.is_finite() {
                return Err((
                    format!("psi_deg[{i}]"),
                    format!("value {p} is not a finite angle"),
                ));
            }
        }
        if psi[0] != 0.0 {
            return Err((
                "psi_deg[0]".into(),
                format!(
                    "the table starts at psi = {} deg: expected psi = 0 first (negative yaw follows by symmetry)",
                    psi[0]
                ),
            ));
        }
        for i in 1..psi.len() {
            if psi[i] <= psi[i - 1] {
                return Err((
                    format!("psi_deg[{i}]"),
                    format!(
                        "psi = {} deg after {} deg: expected strictly increasing yaw angles",
                        psi[i],
                        psi[i - 1]
                    ),
                ));
            }
        }
        let last = psi[psi.len() - 1];
        if !(90.0..=180.0).contains(&last) {
            return Err((
                format!("psi_deg[{}]", psi.len() - 1),
                format!(
                    "the table ends at psi = {last} deg: expected it to reach 90 deg (pure crosswind) and stay within 180 deg"
                ),
            ));
        }
        for (c, column) in columns.iter().enumerate() {
            if column.len() != psi.len() {
                return Err((
                    NAMES[c].into(),
                    format!(
                        "{} values for {} yaw angles: expected one coefficient per psi_deg entry",
                        column.len(),
                        psi.len()
                    ),
                ));
            }
            if let Some((i, v)) = column.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err((
                    format!("{}[{i}]", NAMES[c]),
                    format!("value {v} is not a finite coefficient"),
                ));
            }
            if ODD[c] && column[0] != 0.0 {
                return Err((
                    format!("{}[0]", NAMES[c]),
                    format!(
                        "C = {} at psi = 0: the {} coefficient is odd in psi, so it must be 0 there",
                        column[0], NAMES[c]
                    ),
                ));
            }
        }
        Ok(CoefficientTable {
            psi_rad: psi.iter().map(|p| p.to_radians()).collect(),
            rows: (0..psi.len())
                .map(|i| std::array::from_fn(|c| columns[c][i]))
                .collect(),
        })
    }

    /// The coefficients at a yaw angle (any sign): linear interpolation in |psi|, the odd ones
    /// change sign with psi; beyond the last angle the last row holds.
    pub fn at(&self, psi_rad: f64) -> Coefficients {
        let a = psi_rad.abs();
        let sign = if psi_rad < 0.0 { -1.0 } else { 1.0 };
        let n = self.psi_rad.len();
        let k = self.psi_rad.partition_point(|p| *p <= a).clamp(1, n - 1);
        let (p0, p1) = (self.psi_rad[k - 1], self.psi_rad[k]);
        let t = ((a - p0) / (p1 - p0)).clamp(0.0, 1.0);
        let c: [f64; 6] = std::array::from_fn(|j| {
            let v = self.rows[k - 1][j] + t * (self.rows[k][j] - self.rows[k - 1][j]);
            if ODD[j] { sign * v } else { v }
        });
        Coefficients {
            drag: c[0],
            side: c[1],
            lift: c[2],
            roll: c[3],
            pitch: c[4],
            yaw: c[5],
        }
    }
}
