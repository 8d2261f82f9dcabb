//! The time grid of a wind field: its step, its length (a fast FFT length when derived from
//! the frequencies wanted) and the frequencies the Veers generator synthesises
//! (`veers::generate`).

use super::{ExcitationError, require_positive};

/// The time grid of a field and the number of frequencies synthesised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeGrid {
    /// Time step, s.
    pub dt_s: f64,
    /// Number of time steps N_t (the period is T = N_t dt).
    pub steps: usize,
    /// Number of frequencies M: f_m = m / T for m = 1..=M, all at or below the cut-off and below
    /// the Nyquist frequency.
    pub freq_count: usize,
}

impl Default for TimeGrid {
    /// The paper's settings: N_f = 1024 frequencies up to 12 Hz, dt = 0.002 s.
    fn default() -> Self {
        TimeGrid::from_frequencies(0.002, 1024, 12.0, "time")
            .expect("the paper's time grid is valid")
    }
}

impl TimeGrid {
    /// The steps around `time_s` on the periodic grid (period N_t dt): `(i, i + 1 mod N_t, t)`
    /// with the value at `time_s` = (1 - t) x[i] + t x[next], t in [0, 1).
    pub fn periodic_bracket(&self, time_s: f64) -> (usize, usize, f64) {
        let s = (time_s / self.dt_s).rem_euclid(self.steps as f64);
        let i = (s.floor() as usize).min(self.steps - 1);
        (i, (i + 1) % self.steps, s - i as f64)
    }

    /// The largest number of frequencies a grid of `steps` steps can carry: the bins strictly
    /// between DC and Nyquist.
    pub fn max_freq_count(steps: usize) -> usize {
        steps.saturating_sub(1) / 2
    }

    fn check_dt(dt_s: f64, field: &str) -> Result<f64, ExcitationError> {
        require_positive(&format!("{field}.dt_s"), dt_s)
    }

    fn check_cutoff(dt_s: f64, cutoff_hz: f64, field: &str) -> Result<f64, ExcitationError> {
        let name = format!("{field}.cutoff_hz");
        require_positive(&name, cutoff_hz)?;
        let nyquist_hz = 0.5 / dt_s;
        if cutoff_hz > nyquist_hz * (1.0 + 1e-12) {
            return Err(ExcitationError::invalid(
                name,
                format!(
                    "{cutoff_hz} Hz is above the Nyquist frequency {nyquist_hz} Hz of dt = {dt_s} s: \
                     expected cutoff_hz <= 1 / (2 dt)"
                ),
            ));
        }
        Ok(cutoff_hz)
    }

    /// `steps` steps of `dt_s`, synthesising every frequency up to `cutoff_hz` (None: up to
    /// Nyquist).
    pub fn from_steps(
        dt_s: f64,
        steps: usize,
        cutoff_hz: Option<f64>,
        field: &str,
    ) -> Result<TimeGrid, ExcitationError> {
        let dt_s = TimeGrid::check_dt(dt_s, field)?;
        let max = TimeGrid::max_freq_count(steps);
        if max == 0 {
            return Err(ExcitationError::invalid(
                format!("{field}.steps"),
                format!("{steps} steps carry no frequency: expected at least 3"),
            ));
        }
        let freq_count = match cutoff_hz {
            None => max,
            Some(c) => {
                let c = TimeGrid::check_cutoff(dt_s, c, field)?;
                // m df <= cutoff with df = 1 / (steps dt); the 1e-9 absorbs rounding of c.
                let m = (c * steps as f64 * dt_s + 1e-9).floor() as usize;
                m.min(max)
            }
        };
        if freq_count == 0 {
            return Err(ExcitationError::invalid(
                format!("{field}.cutoff_hz"),
                format!(
                    "{} Hz is below the frequency step {} Hz: expected a cut-off of at least 1/T",
                    cutoff_hz.unwrap_or(0.0),
                    1.0 / (steps as f64 * dt_s)
                ),
            ));
        }
        Ok(TimeGrid {
            dt_s,
            steps,
            freq_count,
        })
    }

    /// A duration of at least `duration_s` (rounded up to whole steps).
    pub fn from_duration(
        dt_s: f64,
        duration_s: f64,
        cutoff_hz: Option<f64>,
        field: &str,
    ) -> Result<TimeGrid, ExcitationError> {
        let dt_s = TimeGrid::check_dt(dt_s, field)?;
        let duration_s = require_positive(&format!("{field}.duration_s"), duration_s)?;
        let steps = (duration_s / dt_s - 1e-9).ceil() as usize;
        TimeGrid::from_steps(dt_s, steps, cutoff_hz, field)
    }

    /// `freq_count` frequencies up to `cutoff_hz` (the paper's "N_f frequencies up to f_up"):
    /// the smallest step count N_t >= N_f / (f_up dt) whose only prime factors are 2, 3, 5 and 7
    /// (a fast FFT length: the exact 42667 of the paper's case has a large prime factor and costs
    /// several times more), so df = 1 / (N_t dt) <= f_up / N_f and the last frequency is at or
    /// below the cut-off (the paper's case: N_t = 42875 = 35^3, df = 0.011662 Hz, top 11.942 Hz).
    pub fn from_frequencies(
        dt_s: f64,
        freq_count: usize,
        cutoff_hz: f64,
        field: &str,
    ) -> Result<TimeGrid, ExcitationError> {
        let dt_s = TimeGrid::check_dt(dt_s, field)?;
        let cutoff_hz = TimeGrid::check_cutoff(dt_s, cutoff_hz, field)?;
        if freq_count == 0 {
            return Err(ExcitationError::invalid(
                format!("{field}.frequencies"),
                "0 frequencies: expected at least 1",
            ));
        }
        let mut steps = (freq_count as f64 / (cutoff_hz * dt_s) - 1e-9).ceil() as usize;
        // The last frequency must stay below Nyquist, and the FFT length should be smooth.
        while TimeGrid::max_freq_count(steps) < freq_count || !is_smooth(steps) {
            steps += 1;
        }
        Ok(TimeGrid {
            dt_s,
            steps,
            freq_count,
        })
    }

    /// The frequency step df = 1/T, Hz.
    pub fn freq_step_hz(&self) -> f64 {
        1.0 / (self.steps as f64 * self.dt_s)
    }

    /// The frequency of bin m, Hz.
    pub fn freq_hz(&self, m: usize) -> f64 {
        m as f64 * self.freq_step_hz()
    }

    /// The period T = N_t dt, s.
    pub fn duration_s(&self) -> f64 {
        self.steps as f64 * self.dt_s
    }

    /// The highest frequency synthesised, Hz.
    pub fn top_freq_hz(&self) -> f64 {
        self.freq_hz(self.freq_count)
    }
}

/// Whether `n` has no prime factor above 7.
fn is_smooth(mut n: usize) -> bool {
    if n == 0 {
        return false;
    }
    for p in [2, 3, 5, 7] {
        while n.is_multiple_of(p) {
            n /= p;
        }
    }
    n == 1
}
