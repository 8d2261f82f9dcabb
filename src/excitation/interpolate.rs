//! The wind at a moving point (the vehicle) from the field points around it (reference/wind.md
//! section 6): linear interpolation between the two field points that bracket the vehicle's
//! station along its path, and linear interpolation in time between field steps.
//!
//! Interpolation loses variance: mid-way between two points of correlation rho the variance is
//! sigma^2 (1 + rho) / 2 (about 0.86 sigma^2 for u at 10 m spacing and 30 m/s, a 7 % loss in
//! sigma; see the test `tests/wind_statistics.rs`), and a vehicle passing points every ds at
//! speed V sees a spurious line at V / ds Hz. Keep the field points along the path at <= 5 m
//! spacing, or simulate points along the vehicle path.

use super::{Component, ExcitationError, WindField};

/// Field points along a path, by station (distance along the path, e.g. the deck's x).
#[derive(Clone, Debug, PartialEq)]
pub struct LineInterpolator {
    stations_m: Vec<f64>,
    points: Vec<usize>,
}

impl LineInterpolator {
    /// From (station, field point index) pairs; stations must be finite and distinct. `field`
    /// names the input in errors.
    pub fn new(
        mut stations: Vec<(f64, usize)>,
        field: &str,
    ) -> Result<LineInterpolator, ExcitationError> {
        if stations.is_empty() {
            return Err(ExcitationError::invalid(
                field,
                "no field points along the path: expected at least one",
            ));
        }
        if let Some((s, p)) = stations.iter().find(|(s, _)| !s.is_finite()) {
            return Err(ExcitationError::invalid(
                field,
                format!("station {s} of point {p} is not finite"),
            ));
        }
        stations.sort_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(w) = stations.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(ExcitationError::invalid(
                field,
                format!(
                    "points {} and {} share station {} m: expected distinct stations",
                    w[0].1, w[1].1, w[0].0
                ),
            ));
        }
        Ok(LineInterpolator {
            stations_m: stations.iter().map(|s| s.0).collect(),
            points: stations.iter().map(|s| s.1).collect(),
        })
    }

    /// The field points whose y and z are within `tolerance_m` of the path's, by their x.
    pub fn along_x(
        field: &WindField,
        y_m: f64,
        z_m: f64,
        tolerance_m: f64,
    ) -> Result<LineInterpolator, ExcitationError> {
        let pairs = field
            .points_m
            .iter()
            .enumerate()
            .filter(|(_, p)| (p[1] - y_m).abs() <= tolerance_m && (p[2] - z_m).abs() <= tolerance_m)
            .map(|(i, p)| (p[0], i))
            .collect();
        LineInterpolator::new(pairs, "points")
    }

    /// The two bracketing field points and the weight of the second: the value is
    /// `(1 - w) x[a] + w x[b]`. Outside the stations the nearest end point is used (w = 0).
    pub fn weights(&self, station_m: f64) -> (usize, usize, f64) {
        let s = &self.stations_m;
        let i = s.partition_point(|&v| v <= station_m);
        if i == 0 {
            (self.points[0], self.points[0], 0.0)
        } else if i == s.len() {
            let last = self.points[s.len() - 1];
            (last, last, 0.0)
        } else {
            let w = (station_m - s[i - 1]) / (s[i] - s[i - 1]);
            (self.points[i - 1], self.points[i], w)
        }
    }

    /// The fluctuation of `component` at `station_m` and time step `step`.
    pub fn at_step(
        &self,
        field: &WindField,
        component: Component,
        station_m: f64,
        step: usize,
    ) -> f64 {
        let (a, b, w) = self.weights(station_m);
        let step = step % field.grid.steps;
        (1.0 - w) * field.series(component, a)[step] + w * field.series(component, b)[step]
    }

    /// The fluctuation of `component` at `station_m` and time `time_s`, linear in time between
    /// steps (the field is periodic with its duration).
    pub fn at_time(
        &self,
        field: &WindField,
        component: Component,
        station_m: f64,
        time_s: f64,
    ) -> f64 {
        let (i, next, t) = field.grid.periodic_bracket(time_s);
        (1.0 - t) * self.at_step(field, component, station_m, i)
            + t * self.at_step(field, component, station_m, next)
    }

    /// The mean speed at `station_m`, interpolated the same way.
    pub fn mean_speed_mps(&self, field: &WindField, station_m: f64) -> f64 {
        let (a, b, w) = self.weights(station_m);
        (1.0 - w) * field.mean_speed_mps[a] + w * field.mean_speed_mps[b]
    }

    /// The moving average over a length: weights `(field point, weight)` (summing to 1) such
    /// that sum w x[point] is the exact mean of the interpolated line (linear between stations,
    /// the end values beyond them) over `[from_m, to_m]`; `from_m == to_m` gives the point value's
    /// two weights. The line is linear between the breakpoints (the ends and the stations
    /// within), so each piece integrates exactly by the trapezoid rule. A sinusoid of wavenumber
    /// k (rad/m) averaged over a length L keeps the gain sinc(k L / 2) = sin(k L / 2) / (k L / 2)
    /// (to the interpolation's error, at most k^2 ds^2 / 8 of its amplitude for a spacing ds).
    /// `out` is cleared and reused (no allocation once it has grown).
    pub fn mean_weights(&self, from_m: f64, to_m: f64, out: &mut Vec<(usize, f64)>) {
        out.clear();
        fn add(point: usize, weight: f64, out: &mut Vec<(usize, f64)>) {
            if weight == 0.0 {
                return;
            }
            match out.iter_mut().find(|(p, _)| *p == point) {
                Some((_, w)) => *w += weight,
                None => out.push((point, weight)),
            }
        }
        let (lo, hi) = (from_m.min(to_m), from_m.max(to_m));
        let length = hi - lo;
        if length <= 0.0 {
            let (a, b, w) = self.weights(lo);
            add(a, 1.0 - w, out);
            add(b, w, out);
            return;
        }
        let s = &self.stations_m;
        let first = s.partition_point(|&v| v <= lo);
        let inner = s[first..].iter().take_while(|&&v| v < hi).copied();
        let mut left = lo;
        for right in inner.chain(std::iter::once(hi)) {
            let half = 0.5 * (right - left) / length;
            for x in [left, right] {
                let (a, b, w) = self.weights(x);
                add(a, half * (1.0 - w), out);
                add(b, half * w, out);
            }
            left = right;
        }
    }

    /// The fluctuation of `component` at time `time_s` of a weighted sum of field points (e.g.
    /// [`LineInterpolator::mean_weights`]), linear in time between steps as
    /// [`LineInterpolator::at_time`].
    pub fn weighted_at_time(
        field: &WindField,
        component: Component,
        weights: &[(usize, f64)],
        time_s: f64,
    ) -> f64 {
        let (i, next, t) = field.grid.periodic_bracket(time_s);
        weights
            .iter()
            .map(|&(p, w)| {
                let series = field.series(component, p);
                w * ((1.0 - t) * series[i] + t * series[next])
            })
            .sum()
    }

    /// The mean speed of a weighted sum of field points.
    pub fn weighted_mean_speed_mps(field: &WindField, weights: &[(usize, f64)]) -> f64 {
        weights
            .iter()
            .map(|&(p, w)| w * field.mean_speed_mps[p])
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_bracket_the_station() {
        let li = LineInterpolator::new(vec![(20.0, 2), (0.0, 0), (10.0, 1)], "p").unwrap();
        assert_eq!(li.weights(5.0), (0, 1, 0.5));
        assert_eq!(li.weights(12.5), (1, 2, 0.25));
        assert_eq!(li.weights(-3.0), (0, 0, 0.0));
        assert_eq!(li.weights(25.0), (2, 2, 0.0));
        assert_eq!(li.weights(10.0), (1, 2, 0.0));
        let err = LineInterpolator::new(vec![(1.0, 0), (1.0, 3)], "p").unwrap_err();
        assert!(err.to_string().contains("share station"), "{err}");
        assert!(LineInterpolator::new(vec![], "p").is_err());
    }

    /// Bilinear in station and time on a hand-made field: u = 10 j + step at point j.
    #[test]
    fn values_are_bilinear_in_space_and_time() {
        let grid = crate::excitation::TimeGrid::from_steps(0.5, 4, None, "time").unwrap();
        let u: Vec<f64> = (0..2)
            .flat_map(|j| (0..4).map(move |s| 10.0 * j as f64 + s as f64))
            .collect();
        let field = WindField {
            grid,
            points_m: vec![[0.0, 0.0, 10.0], [10.0, 0.0, 10.0]],
            mean_speed_mps: vec![20.0, 30.0],
            fluctuation_mps: [u, vec![0.0; 8], vec![0.0; 8]],
            fallbacks: Vec::new(),
        };
        let li = LineInterpolator::along_x(&field, 0.0, 10.0, 1e-9).unwrap();
        assert_eq!(
            li.at_step(&field, Component::U, 2.5, 1),
            0.75 * 1.0 + 0.25 * 11.0
        );
        // t = 0.75 s is step 1.5: halfway between steps 1 and 2.
        assert!((li.at_time(&field, Component::U, 5.0, 0.75) - (5.0 + 1.5)).abs() < 1e-12);
        // Periodic in time: t = T + 0.25 s is step 0.5.
        assert!((li.at_time(&field, Component::U, 0.0, 2.25) - 0.5).abs() < 1e-12);
        assert_eq!(li.mean_speed_mps(&field, 5.0), 25.0);
    }
}
