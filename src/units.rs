//! Unit conversions at the edges. Inside the program everything is SI and names carry the unit
//! (`speed_mps`, `freq_hz`); the few non-SI units the paper speaks are converted here, once.

/// Metres per second in one kilometre per hour.
pub const MPS_PER_KMH: f64 = 1000.0 / 3600.0;

/// Standard gravity, m/s2 (ISO 80000-3, exact by definition).
pub const STANDARD_GRAVITY_MPS2: f64 = 9.806_65;

/// Air density of the ISO standard atmosphere at sea level (15 degC, 101.325 kPa), kg/m3.
pub const STANDARD_AIR_DENSITY_KGPM3: f64 = 1.225;

/// Converts a speed in km/h to m/s.
pub fn kmh_to_mps(speed_kmh: f64) -> f64 {
    speed_kmh * MPS_PER_KMH
}

/// Converts a speed in m/s to km/h.
pub fn mps_to_kmh(speed_mps: f64) -> f64 {
    speed_mps / MPS_PER_KMH
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kmh_round_trip() {
        assert!((kmh_to_mps(36.0) - 10.0).abs() < 1e-12);
        assert!((mps_to_kmh(kmh_to_mps(97.3)) - 97.3).abs() < 1e-12);
    }
}
