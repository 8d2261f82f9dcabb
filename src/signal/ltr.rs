//! Load transfer ratio (paper eq. 15) and wheel lift-off.
//!
//! Sign convention: tyre forces are the vertical reactions of the road on the tyres, N, positive
//! in compression (a wheel at rest carries a positive force). y is positive leeward (the wind
//! blows towards +y), so the leeward wheels are on the +y side. LTR = (F_L - F_R) / (F_L + F_R),
//! F_L the summed leeward reactions and F_R the summed windward ones: 0 for equal loads,
//! positive when load moves to the leeward side (the overturning direction under crosswind),
//! +1 when the windward wheels carry nothing. Forces are taken as given: a linear tyre model
//! that goes into tension (F < 0, a wheel that would have lifted: the guided contact) gives
//! |LTR| > 1, and the lift-off events report it; with the unilateral contact the forces are >= 0
//! and |LTR| <= 1, and an axle whose wheels all leave the road (airborne) counts as lifted off,
//! |LTR| = 1 ([`ltr_series`]).
//!
//! The stated safety criterion ([`held_abs_max`]) judges the level of |LTR| held for a minimum
//! number of consecutive samples within a zone of the path.

use super::error::{SignalError, check_sample_rate};

/// Which side of the vehicle a wheel is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// +y, downwind.
    Leeward,
    /// -y, upwind.
    Windward,
}

/// One wheel's vertical tyre force record.
#[derive(Debug, Clone, Copy)]
pub struct Wheel<'a> {
    /// The wheel's name (as in the log, e.g. "rear_left").
    pub name: &'a str,
    /// The axle it belongs to ("front", "rear").
    pub axle: &'a str,
    /// Its side.
    pub side: Side,
    /// Vertical tyre reaction, N, positive in compression.
    pub vertical_n: &'a [f64],
}

/// An extreme value of a series: value, index, time and (if positions are given) position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extreme {
    /// The value.
    pub value: f64,
    /// Index of its first occurrence.
    pub index: usize,
    /// Its time, s.
    pub time_s: f64,
    /// The vehicle position along the deck at that time, m (if given).
    pub x_m: Option<f64>,
}

/// A wheel's loss of contact: a run of samples with force <= the lift-off threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftOff {
    /// The wheel's name.
    pub wheel: String,
    /// First sample of the run.
    pub start_index: usize,
    /// One past its last sample.
    pub end_index: usize,
    /// Start time, s.
    pub start_time_s: f64,
    /// Duration, s (number of samples / fs).
    pub duration_s: f64,
    /// The vehicle's position at the start, m (when positions are given).
    pub start_x_m: Option<f64>,
}

/// The LTR of one axle, or of the whole vehicle (`axle` = "vehicle").
#[derive(Debug, Clone, PartialEq)]
pub struct AxleLtr {
    /// The axle's name, or "vehicle".
    pub axle: String,
    /// LTR at each sample.
    pub ltr: Vec<f64>,
    /// Its maximum.
    pub max: Extreme,
    /// Its minimum.
    pub min: Extreme,
    /// Lift-off events of this axle's wheels (every wheel's for "vehicle").
    pub lift_offs: Vec<LiftOff>,
}

/// Options of [`load_transfer`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LtrOptions {
    /// A wheel has lifted off while its force is <= this, N (0: no compression left).
    pub lift_off_threshold_n: f64,
}

impl Default for LtrOptions {
    fn default() -> Self {
        LtrOptions {
            lift_off_threshold_n: 0.0,
        }
    }
}

/// LTR = (F_L - F_R) / (F_L + F_R) sample by sample. A sample whose wheels all carry exactly
/// nothing (both totals 0 with no force negative: the axle airborne, which unilateral contact
/// gives when the leeward wheels also leave the road) has no ratio; it is taken as a lift-off,
/// |LTR| = 1, with the sign of the nearest earlier sample that has one (else of the first later
/// one). Errors: a negative or non-finite total, or no sample with a ratio at all.
pub fn ltr_series(leeward_n: &[f64], windward_n: &[f64]) -> Result<Vec<f64>, SignalError> {
    if leeward_n.len() != windward_n.len() {
        return Err(SignalError::LengthMismatch {
            what: "LTR leeward vs windward forces",
            left: leeward_n.len(),
            right: windward_n.len(),
        });
    }
    let invalid = |index: usize, value: f64| SignalError::InvalidSample {
        name: "total vertical tyre force (N) of the wheels",
        index,
        value,
        expected: "a positive total (the wheels carry load), or 0 with no negative force (an airborne axle)",
    };
    let mut out: Vec<f64> = Vec::with_capacity(leeward_n.len());
    let mut airborne = Vec::new();
    for (i, (l, w)) in leeward_n.iter().zip(windward_n).enumerate() {
        let total = l + w;
        if total > 0.0 && total.is_finite() {
            out.push((l - w) / total);
        } else if total == 0.0 && *l >= 0.0 && *w >= 0.0 {
            airborne.push(i);
            out.push(f64::NAN);
        } else {
            return Err(invalid(i, total));
        }
    }
    if airborne.is_empty() {
        return Ok(out);
    }
    let Some(first) = out.iter().position(|v| !v.is_nan()) else {
        return Err(invalid(0, 0.0));
    };
    let mut sign = out[first].signum();
    for v in out.iter_mut() {
        if v.is_nan() {
            *v = sign;
        } else if *v != 0.0 {
            sign = v.signum();
        }
    }
    Ok(out)
}

fn extremes(series: &[f64], fs: f64, start_time_s: f64, x_m: Option<&[f64]>) -> (Extreme, Extreme) {
    let mut imax = 0;
    let mut imin = 0;
    for (i, v) in series.iter().enumerate() {
        if *v > series[imax] {
            imax = i;
        }
        if *v < series[imin] {
            imin = i;
        }
    }
    let make = |i: usize| Extreme {
        value: series[i],
        index: i,
        time_s: start_time_s + i as f64 / fs,
        x_m: x_m.map(|x| x[i]),
    };
    (make(imax), make(imin))
}

/// Runs of force <= threshold in one wheel's record (`position_m`: the vehicle's x per sample,
/// optional, same length).
pub fn lift_offs(
    wheel: &str,
    vertical_n: &[f64],
    threshold_n: f64,
    sample_rate_hz: f64,
    start_time_s: f64,
    position_m: Option<&[f64]>,
) -> Vec<LiftOff> {
    let mut out = Vec::new();
    let mut start = None;
    for i in 0..=vertical_n.len() {
        let off = vertical_n.get(i).is_some_and(|f| *f <= threshold_n);
        match (off, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push(LiftOff {
                    wheel: wheel.to_string(),
                    start_index: s,
                    end_index: i,
                    start_time_s: start_time_s + s as f64 / sample_rate_hz,
                    duration_s: (i - s) as f64 / sample_rate_hz,
                    start_x_m: position_m.and_then(|x| x.get(s).copied()),
                });
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// LTR per axle (in order of first appearance) and for the whole vehicle (last entry,
/// "vehicle"), with extremes, where (`position_m`: the vehicle's x along the deck per sample,
/// optional) and when, and lift-off events.
pub fn load_transfer(
    wheels: &[Wheel],
    sample_rate_hz: f64,
    start_time_s: f64,
    position_m: Option<&[f64]>,
    options: &LtrOptions,
) -> Result<Vec<AxleLtr>, SignalError> {
    let fs = check_sample_rate(sample_rate_hz)?;
    let n = wheels.first().map_or(0, |w| w.vertical_n.len());
    if n == 0 {
        return Err(SignalError::TooShort {
            what: "a load transfer ratio (wheels with force records)",
            needed: 1,
            got: 0,
        });
    }
    for w in wheels {
        if w.vertical_n.len() != n {
            return Err(SignalError::LengthMismatch {
                what: "LTR: tyre force records of different lengths",
                left: n,
                right: w.vertical_n.len(),
            });
        }
        super::error::check_finite(w.vertical_n)?;
    }
    if let Some(x) = position_m
        && x.len() != n
    {
        return Err(SignalError::LengthMismatch {
            what: "LTR: vehicle position vs tyre forces",
            left: x.len(),
            right: n,
        });
    }
    let mut axles: Vec<&str> = Vec::new();
    for w in wheels {
        if !axles.contains(&w.axle) {
            axles.push(w.axle);
        }
    }
    let group = |select: &dyn Fn(&Wheel) -> bool, name: &str| -> Result<AxleLtr, SignalError> {
        let mut lee = vec![0.0; n];
        let mut wind = vec![0.0; n];
        let mut events = Vec::new();
        for w in wheels.iter().filter(|w| select(w)) {
            let acc = match w.side {
                Side::Leeward => &mut lee,
                Side::Windward => &mut wind,
            };
            acc.iter_mut().zip(w.vertical_n).for_each(|(a, f)| *a += f);
            events.extend(lift_offs(
                w.name,
                w.vertical_n,
                options.lift_off_threshold_n,
                fs,
                start_time_s,
                position_m,
            ));
        }
        let ltr = ltr_series(&lee, &wind)?;
        let (max, min) = extremes(&ltr, fs, start_time_s, position_m);
        Ok(AxleLtr {
            axle: name.to_string(),
            ltr,
            max,
            min,
            lift_offs: events,
        })
    };
    let mut out = Vec::with_capacity(axles.len() + 1);
    for a in &axles {
        out.push(group(&|w: &Wheel| w.axle == *a, a)?);
    }
    out.push(group(&|_: &Wheel| true, "vehicle")?);
    Ok(out)
}

/// The number of consecutive samples that make a hold of `min_duration_s` at `sample_rate_hz`
/// (a run of m samples lasts m / fs, as a lift-off's duration): ceil(D fs), at least 1.
pub fn hold_samples(min_duration_s: f64, sample_rate_hz: f64) -> usize {
    ((min_duration_s * sample_rate_hz - 1e-9).ceil().max(1.0)) as usize
}

/// The largest level that |x| holds for `min_samples` consecutive samples, all with
/// `include[i]` true: max over such windows of min |x| in the window (`min_samples` = 1: the
/// largest |x| among the included samples). Returns (level, index of the window's first sample)
/// of the first window reaching it, or `None` when no window fits (fewer consecutive included
/// samples than `min_samples`). A sliding-window minimum over each included run: O(n).
pub fn held_abs_max(x: &[f64], include: &[bool], min_samples: usize) -> Option<(f64, usize)> {
    let m = min_samples.max(1);
    let mut best: Option<(f64, usize)> = None;
    let mut deque: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
    let mut run_start = 0;
    for i in 0..x.len() {
        if !include.get(i).copied().unwrap_or(false) {
            deque.clear();
            run_start = i + 1;
            continue;
        }
        let v = x[i].abs();
        while deque.back().is_some_and(|&j| x[j].abs() >= v) {
            deque.pop_back();
        }
        deque.push_back(i);
        if i + 1 < run_start + m {
            continue;
        }
        let start = i + 1 - m;
        while deque.front().is_some_and(|&j| j < start) {
            deque.pop_front();
        }
        let level = x[*deque.front().expect("the window holds i")].abs();
        if best.is_none_or(|(b, _)| level > b) {
            best = Some((level, start));
        }
    }
    best
}

/// The length of path over which `path_location` averages |LTR|, m: about one truck length
/// (the 8 m wheelbase plus its overhangs), long enough that a saturated LTR (unilateral contact:
/// |LTR| = 1 from the first lift-off on) still has one window of highest mean.
pub const LOCATION_WINDOW_M: f64 = 20.0;

/// The fraction of max |LTR| that bounds the high stretch of [`path_location`].
pub const HIGH_FRACTION: f64 = 0.9;

/// Where along the path an LTR series is largest, in two ways that survive saturation (a
/// unilateral contact keeps |LTR| at 1 from the first lift-off, so the x of the maximum is only
/// where it first touches 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathLocation {
    /// The centre (mean x of its samples) of the `window_m` of path with the highest mean |LTR|, m.
    pub window_centre_m: f64,
    /// That highest mean |LTR|.
    pub window_mean: f64,
    /// The longest stretch of consecutive samples with |LTR| >= `HIGH_FRACTION` max |LTR|:
    /// its first and last x, m (in the order the vehicle meets them).
    pub high_from_m: f64,
    pub high_to_m: f64,
}

/// [`PathLocation`] of `ltr` sampled at path positions `x_m` (monotone: a vehicle moving one way;
/// `None` when it is not, when the lengths differ or when the series is empty). The window holds
/// the samples within `window_m` of its first (two pointers, O(n)); a window cut short by the
/// path's end counts only when it is the first (a path shorter than the window is one window).
pub fn path_location(ltr: &[f64], x_m: &[f64], window_m: f64) -> Option<PathLocation> {
    let n = ltr.len();
    if n == 0 || x_m.len() != n || window_m.is_nan() || window_m <= 0.0 {
        return None;
    }
    let rising = x_m.windows(2).all(|w| w[1] >= w[0]);
    let falling = x_m.windows(2).all(|w| w[1] <= w[0]);
    if !(rising || falling) {
        return None;
    }
    let abs: Vec<f64> = ltr.iter().map(|v| v.abs()).collect();
    // Windows [i, j): j the first sample at least window_m from sample i; those running past the
    // path's end are kept only when no full window exists.
    let (mut best, mut sum, mut j) = (None::<(f64, usize, usize)>, 0.0, 0);
    for i in 0..n {
        while j < n && (x_m[j] - x_m[i]).abs() < window_m {
            sum += abs[j];
            j += 1;
        }
        let full = j < n || i == 0;
        if full {
            let mean = sum / (j - i) as f64;
            // Later windows must beat the best by more than the running sum's rounding, so that
            // equal windows (a saturated stretch) keep the first.
            if best.is_none_or(|(b, _, _)| mean > b + 1e-12 * b.abs().max(1.0)) {
                best = Some((mean, i, j));
            }
        }
        sum -= abs[i];
    }
    let (window_mean, i, j) = best.expect("the first window always counts");
    let window_centre_m = x_m[i..j].iter().sum::<f64>() / (j - i) as f64;
    let peak = abs.iter().copied().fold(0.0, f64::max);
    let (mut run, mut longest) = (None::<usize>, (0, 0));
    for k in 0..=n {
        let high = abs.get(k).is_some_and(|a| *a >= HIGH_FRACTION * peak);
        match (high, run) {
            (true, None) => run = Some(k),
            (false, Some(s)) => {
                if k - s > longest.1 - longest.0 {
                    longest = (s, k);
                }
                run = None;
            }
            _ => {}
        }
    }
    Some(PathLocation {
        window_centre_m,
        window_mean,
        high_from_m: x_m[longest.0],
        high_to_m: x_m[longest.1 - 1],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn held_level_by_hand() {
        // |x| = 1 3 3 2 5 1 4 4 4
        let x = [1.0, -3.0, 3.0, 2.0, 5.0, 1.0, 4.0, -4.0, 4.0];
        let all = [true; 9];
        assert_eq!(held_abs_max(&x, &all, 1), Some((5.0, 4)));
        assert_eq!(held_abs_max(&x, &all, 2), Some((4.0, 6)));
        assert_eq!(held_abs_max(&x, &all, 3), Some((4.0, 6)));
        assert_eq!(held_abs_max(&x, &all, 4), Some((2.0, 1)));
        assert_eq!(held_abs_max(&x, &all, 10), None);
        // Samples 6.. excluded: the 4s do not count.
        let mut zone = all;
        zone[6..].fill(false);
        assert_eq!(held_abs_max(&x, &zone, 2), Some((3.0, 1)));
        // A window may not bridge an excluded sample.
        zone = all;
        zone[2] = false;
        zone[7] = false;
        assert_eq!(held_abs_max(&x, &zone, 3), Some((1.0, 3)));
        assert_eq!(hold_samples(0.0, 250.0), 1);
        assert_eq!(hold_samples(0.1, 250.0), 25);
        assert_eq!(hold_samples(0.101, 250.0), 26);
    }

    #[test]
    fn path_location_by_hand() {
        // x = 0, 1, ..., 99 m; |LTR| a bump 0.5 at 20-29 m, then saturated at 1 from 60 m on,
        // with a dip to 0.95 at 70 m, and a lone 1.0 spike at 10 m.
        let x: Vec<f64> = (0..100).map(f64::from).collect();
        let mut ltr = vec![0.1; 100];
        ltr[20..30].fill(0.5);
        ltr[60..].fill(-1.0);
        ltr[70] = -0.95;
        ltr[10] = 1.0;
        let l = path_location(&ltr, &x, 10.0).unwrap();
        // The first 10 m window all at 1: samples 60-69 (a later one ties, the first is kept).
        assert!((l.window_mean - 1.0).abs() < 1e-12);
        assert!((l.window_centre_m - 64.5).abs() < 1e-12);
        // The longest stretch at >= 0.9: 60-99 (the dip 0.95 stays above 0.9); not the spike.
        assert_eq!((l.high_from_m, l.high_to_m), (60.0, 99.0));
        // The x of the maximum (the spike at 10 m) says nothing of this.
        // Reversed travel (a westbound vehicle): the same stretch, met from its far end.
        let xr: Vec<f64> = x.iter().rev().copied().collect();
        let lr: Vec<f64> = ltr.iter().rev().copied().collect();
        let r = path_location(&lr, &xr, 10.0).unwrap();
        assert_eq!((r.high_from_m, r.high_to_m), (99.0, 60.0));
        assert!((r.window_mean - 1.0).abs() < 1e-12);
        // A path shorter than the window is one window; a path that turns back is refused.
        let short = path_location(&ltr[..5], &x[..5], 10.0).unwrap();
        assert!((short.window_centre_m - 2.0).abs() < 1e-12);
        assert!(path_location(&[0.1, 0.2, 0.3], &[0.0, 1.0, 0.5], 10.0).is_none());
        assert!(path_location(&[], &[], 10.0).is_none());
    }
}
