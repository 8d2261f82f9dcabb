//! The row types of the tables. Column documentation lives in `schemas/tables/<name>.md`.
//! `parameters: true`: the table's files carry the parameter block after these columns.

use super::table;

table! {
    /// `runs`: one row per analysed log, ok or failed.
    RunRow, "runs", parameters: true, {
        /// The run id (`wvbi.run` run_id, else the log's file stem).
        run_id: String,
        /// The log's path as given.
        log_path: String,
        /// sha256 of the log file (hex); null when it could not be read.
        log_sha256: Option<String>,
        /// Size of the log, bytes.
        log_bytes: Option<i64>,
        /// `ok` (analysed over the whole run), `partial` (analysed, but the log is truncated or an analysed channel ends early: the rows cover only the time `notes` gives per channel; sweep aggregates such as the critical wind curve use `ok` runs only) or `failed` (not analysed; `error` says why).
        status: String,
        /// The error, for a failed run.
        error: Option<String>,
        /// What the analysis did that a reader should know (truncation, resampling, NaN).
        notes: Option<String>,
        /// Whether the log was truncated (read up to its last complete record).
        truncated: bool,
        /// The run's own seed (derived from the sweep seed and the run's `seed_from` parameters;
        /// the wind and road streams derive from it). The sweep's `seed` value is the
        /// parameter column `seed`.
        run_seed: Option<u64>,
        /// The solver.
        solver: Option<String>,
        /// The program version that wrote the log.
        log_program_version: Option<String>,
        /// sha256 of the resolved configuration.
        config_sha256: Option<String>,
        /// Every run parameter, as a JSON object of strings.
        parameters_json: String,
        /// The program version of the analysis.
        analysis_program_version: String,
    }
}

table! {
    /// `run_parameters`: every run parameter in long format.
    RunParameterRow, "run_parameters", parameters: false, {
        /// The run id.
        run_id: String,
        /// The parameter name (with its unit, e.g. `basic_wind_speed_mps`).
        parameter: String,
        /// Its value as written.
        value: String,
        /// Its value as a number, when it is one.
        value_number: Option<f64>,
    }
}

table! {
    /// `comfort`: ISO 2631-1 metrics per location and axis.
    ComfortRow, "comfort", parameters: true, {
        /// The run id.
        run_id: String,
        /// The location (`seat`, a control point name, ...).
        location: String,
        /// `vertical`, `lateral` or `longitudinal`.
        axis: String,
        /// The frequency weighting (`Wk`, `Wd`, ...).
        weighting: String,
        /// How it was applied: `filter` (cascaded biquads, at >= 512 Hz) or `frequency_domain`.
        weighting_method: String,
        /// Weighted rms over the record, m/s2.
        weighted_rms_mps2: f64,
        /// MTVV (exponential running rms, tau 1 s), m/s2.
        mtvv_mps2: f64,
        /// VDV, m/s^1.75.
        vdv_mps175: f64,
        /// max abs(a_w) / a_w.
        crest_factor: f64,
        /// max abs(a_w), m/s2.
        peak_mps2: f64,
        /// max abs(a) of the unweighted record, m/s2.
        unweighted_peak_mps2: f64,
        /// ISO 2631-1 Annex C class (lower-bound thresholds 0.315/0.5/0.8/1.25/2.0 m/s2).
        comfort_class: String,
        /// The class's rank, 0 (not uncomfortable) to 5 (extremely uncomfortable).
        comfort_class_rank: i64,
        /// True when ISO 2631-1 6.3 advises the additional methods (MTVV, VDV).
        additional_methods_advised: bool,
        /// Record duration, s.
        duration_s: f64,
        /// Sample rate analysed, Hz.
        sample_rate_hz: f64,
    }
}

table! {
    /// `third_octave`: one-third-octave band rms against limit curves, long format.
    ThirdOctaveRow, "third_octave", parameters: true, {
        /// The run id.
        run_id: String,
        /// The location.
        location: String,
        /// The axis.
        axis: String,
        /// The band's nominal mid-frequency (R10 label), Hz.
        band_nominal_hz: f64,
        /// The band's exact base-10 mid-frequency, Hz.
        band_center_hz: f64,
        /// Band rms of the unweighted signal, m/s2.
        rms_mps2: f64,
        /// The limit curve (file stem in data/limits); null when none applies.
        limit_curve: Option<String>,
        /// The curve's value in this band, m/s2.
        limit_mps2: Option<f64>,
        /// rms_mps2 / limit_mps2.
        ratio_to_limit: Option<f64>,
    }
}

table! {
    /// `peak_envelope`: peak acceleration along an array of points.
    PeakEnvelopeRow, "peak_envelope", parameters: true, {
        /// The run id.
        run_id: String,
        /// The location (`sidewalk`, `control`).
        location: String,
        /// The point's index in its channel.
        point_index: i64,
        /// The point's label.
        point_label: String,
        /// x along the deck, m (null when the log gives none).
        x_m: Option<f64>,
        /// The axis.
        axis: String,
        /// max abs(a), m/s2.
        peak_mps2: f64,
        /// Time of the peak, s.
        time_of_peak_s: f64,
        /// The peak limit, m/s2 (null when none is set).
        limit_mps2: Option<f64>,
        /// peak_mps2 / limit_mps2.
        ratio_to_limit: Option<f64>,
    }
}

table! {
    /// `spectra`: amplitude spectra and Welch PSDs, long format.
    SpectrumRow, "spectra", parameters: true, {
        /// The run id.
        run_id: String,
        /// The location.
        location: String,
        /// The axis.
        axis: String,
        /// `amplitude` or `psd`.
        spectrum: String,
        /// Frequency, Hz.
        frequency_hz: f64,
        /// One-sided amplitude (a sine of amplitude A reads A), m/s2; null on psd rows.
        amplitude_mps2: Option<f64>,
        /// Welch power spectral density, (m/s2)^2/Hz; null on amplitude rows.
        psd_mps2_sq_per_hz: Option<f64>,
    }
}

table! {
    /// `safety`: load transfer ratios per axle and for the vehicle.
    SafetyRow, "safety", parameters: true, {
        /// The run id.
        run_id: String,
        /// The axle (`front`, `rear`, ...) or `vehicle`.
        axle: String,
        /// Maximum LTR.
        ltr_max: f64,
        /// Minimum LTR.
        ltr_min: f64,
        /// Time of the largest abs(LTR), s.
        time_of_max_s: f64,
        /// Vehicle position at that time, m (null without `/vehicle/position`). Once LTR saturates (unilateral contact: abs(LTR) = 1 from a lift-off on) this is where it first touches 1; the next four columns locate the largest LTR in ways that survive saturation.
        x_of_max_m: Option<f64>,
        /// The centre of the 20 m of path (`signal::LOCATION_WINDOW_M`) with the highest mean abs(LTR), m (null without `/vehicle/position`).
        ltr_window_x_m: Option<f64>,
        /// That highest mean abs(LTR) over 20 m of path.
        ltr_window_mean: Option<f64>,
        /// The longest stretch of path where abs(LTR) stays at or above 0.9 of its maximum: its first x, m, in the order the vehicle meets it.
        ltr_high_from_m: Option<f64>,
        /// That stretch's last x, m.
        ltr_high_to_m: Option<f64>,
        /// Whether a wheel lifted off (a vertical force <= 0).
        lift_off: bool,
        /// Number of lift-off events.
        lift_off_events: i64,
        /// Time of the first lift-off, s.
        first_lift_off_s: Option<f64>,
        /// Duration of the longest lift-off of this axle's wheels, s (null: none).
        longest_lift_off_s: Option<f64>,
        /// Vehicle position at the start of the longest lift-off, m.
        x_of_longest_lift_off_m: Option<f64>,
        /// Whether the stated criterion judges this axle (`analysis.safety.axles`).
        judged: bool,
        /// The stated criterion's value: the largest abs(LTR) of the low-pass filtered tyre loads held for `criterion_min_duration_s` with the vehicle in `criterion_zone`.
        criterion_ltr: f64,
        /// Start of the window where `criterion_ltr` is held, s.
        criterion_time_s: f64,
        /// Vehicle position at `criterion_time_s`, m.
        criterion_x_m: Option<f64>,
        /// The criterion's low-pass cut-off on the tyre loads, Hz (null: unfiltered).
        criterion_lowpass_hz: Option<f64>,
        /// The criterion's hold time, s.
        criterion_min_duration_s: f64,
        /// The criterion's zone: `path`, `bridge`, a bridge-file zone name, or `x_<from>-<to>`.
        criterion_zone: String,
        /// Start of the zone, m (null: unbounded).
        criterion_zone_from_m: Option<f64>,
        /// End of the zone, m (null: unbounded).
        criterion_zone_to_m: Option<f64>,
    }
}

table! {
    /// `modes`: the run's bridge's lowest modes, each paired by MAC with a mode of the
    /// pipeline's bridge file as written, and through it with a target mode (paper Table 2).
    ModeRow, "modes", parameters: true, {
        /// The run id.
        run_id: String,
        /// The mode's number, from 1 by ascending frequency.
        mode: i64,
        /// Natural frequency, Hz.
        frequency_hz: f64,
        /// `lateral`, `vertical`, `torsional`, `longitudinal` or `mixed` (the deck's motion).
        kind: String,
        /// Effective modal mass fraction in x (along the bridge).
        mass_fraction_x: f64,
        /// Effective modal mass fraction in y (across).
        mass_fraction_y: f64,
        /// Effective modal mass fraction in z (vertical).
        mass_fraction_z: f64,
        /// Effective modal mass fraction about x.
        mass_fraction_rx: f64,
        /// The mode of the pipeline's bridge file (unswept) with this shape: the one-to-one pairing by descending MAC, null below the least MAC.
        reference_mode: Option<i64>,
        /// The MAC with `reference_mode`.
        mac: Option<f64>,
        /// The target mode (`analysis.modes.targets`) paired with `reference_mode` by kind and order; null when none.
        target_mode: Option<i64>,
        /// The target's frequency, Hz.
        target_frequency_hz: Option<f64>,
        /// (frequency_hz - target_frequency_hz) / target_frequency_hz.
        target_relative_error: Option<f64>,
    }
}

table! {
    /// `critical_wind`: the critical wind curve: for each vehicle speed, the lowest basic wind
    /// speed at which max abs(LTR) reaches the threshold, per seed and as statistics over seeds.
    CriticalWindRow, "critical_wind", parameters: true, {
        /// The other sweep parameters the curve is drawn for, a JSON object of strings (`{}`
        /// when the sweep has only wind speed, vehicle speed and seed).
        group_json: String,
        /// Vehicle speed, km/h.
        vehicle_speed_kmh: f64,
        /// The LTR threshold (paper: 1.0).
        threshold: f64,
        /// The axles judged: `any` (every axle and the vehicle) or axle names joined by `+`.
        axle: String,
        /// `stated` (the `[analysis.safety]` criterion) or `raw` (unfiltered LTR, whole path, any axle, one sample).
        criterion: String,
        /// The criterion's low-pass cut-off on the tyre loads, Hz (null: unfiltered).
        lowpass_hz: Option<f64>,
        /// The criterion's hold time, s.
        min_duration_s: f64,
        /// The criterion's zone (`path`, `bridge`, a bridge-file zone, `x_<from>-<to>`).
        zone: String,
        /// The seed (the sweep's `seed` value) of a per-seed row; null on statistic rows.
        seed: Option<u64>,
        /// `seed` (one seed's curve), a statistic over seeds: `mean`, `min`, `max`, `std`, `qNN` (the NN % quantile), or `fragility_pNN`: the fitted fragility curve's wind speed at NN % probability (table `fragility`).
        statistic: String,
        /// The critical basic wind speed, m/s, interpolated linearly between the bracketing speeds; null when the threshold is not reached (or, for a statistic, when it depends on a seed that does not reach it).
        critical_basic_wind_speed_mps: Option<f64>,
        /// The highest swept speed below the crossing (the top speed when there is no crossing), m/s.
        lower_basic_wind_speed_mps: Option<f64>,
        /// The lowest swept speed at or above the crossing, m/s (null when there is none).
        upper_basic_wind_speed_mps: Option<f64>,
        /// max abs(LTR) at the lower speed.
        ltr_at_lower: Option<f64>,
        /// max abs(LTR) at the upper speed.
        ltr_at_upper: Option<f64>,
        /// Runs (ok) that entered the value.
        n_runs: i64,
        /// Seeds that entered the value (1 on seed rows).
        n_seeds: i64,
        /// Of those, seeds whose LTR never reaches the threshold.
        n_no_crossing: i64,
        /// What a reader should know (no crossing, reached at the lowest speed, failed runs skipped).
        note: Option<String>,
    }
}

table! {
    /// `overturning_probability`: over the seeds of a sweep, per (group, criterion, threshold,
    /// vehicle speed, basic wind speed), the fraction of runs that meet the criterion (reach the
    /// threshold) with its 95 % Wilson interval, and the fitted fragility curve's value.
    OverturningProbabilityRow, "overturning_probability", parameters: true, {
        /// The other sweep parameters, a JSON object of strings (as in `critical_wind`).
        group_json: String,
        /// `stated` or `raw` (as in `critical_wind`).
        criterion: String,
        /// The LTR threshold.
        threshold: f64,
        /// Vehicle speed, km/h.
        vehicle_speed_kmh: f64,
        /// Basic wind speed, m/s.
        basic_wind_speed_mps: f64,
        /// Runs (ok, one per seed) at this point.
        n_runs: i64,
        /// Of those, runs whose criterion value reaches the threshold.
        n_overturning: i64,
        /// n_overturning / n_runs.
        fraction: f64,
        /// Lower end of the 95 % Wilson score interval of the fraction.
        wilson_lower: f64,
        /// Upper end of the 95 % Wilson score interval.
        wilson_upper: f64,
        /// The fitted fragility curve at this wind speed (null when the fit has no maximum, see `fragility.status`).
        fitted_probability: Option<f64>,
    }
}

table! {
    /// `fragility`: per (group, criterion, threshold, vehicle speed) the lognormal fragility
    /// curve P(U_b) = Phi(ln(U_b / theta) / beta) fitted by maximum likelihood to the runs'
    /// outcomes over seeds and wind speeds.
    FragilityRow, "fragility", parameters: true, {
        /// The other sweep parameters, a JSON object of strings.
        group_json: String,
        /// `stated` or `raw`.
        criterion: String,
        /// The LTR threshold.
        threshold: f64,
        /// Vehicle speed, km/h.
        vehicle_speed_kmh: f64,
        /// `ok`, `all_pass`, `all_fail`, `separated` (a wind speed separates passes from failures: no finite maximum), `not_increasing`, `fails_without_wind` or `no_runs`.
        status: String,
        /// Runs with wind (U_b > 0) that entered the fit.
        n_runs: i64,
        /// Of those, runs that reach the threshold.
        n_overturning: i64,
        /// theta, the median: the U_b of 50 % probability, m/s.
        median_basic_wind_speed_mps: Option<f64>,
        /// beta, the standard deviation of ln U_b.
        log_std: Option<f64>,
        /// Standard error of ln theta (observed information).
        se_log_median: Option<f64>,
        /// Standard error of beta (observed information).
        se_log_std: Option<f64>,
        /// U_b at 1 % probability, m/s.
        basic_wind_speed_p01_mps: Option<f64>,
        /// U_b at 5 % probability, m/s.
        basic_wind_speed_p05_mps: Option<f64>,
        /// U_b at 50 % probability, m/s.
        basic_wind_speed_p50_mps: Option<f64>,
        /// The maximised log-likelihood.
        log_likelihood: Option<f64>,
        /// What a reader should know (why there is no fit; the separating bracket).
        note: Option<String>,
    }
}

table! {
    /// `wind_management`: per (group, threshold, vehicle speed) of a wind management plan, the
    /// anemometer wind at which the probability of overturning reaches the plan's level (from
    /// the fragility fit, delta-method interval), and the winds at which the driver's comfort
    /// and the deck's pedestrian comfort reach the plan's limits.
    WindManagementRow, "wind_management", parameters: true, {
        /// The other sweep parameters, a JSON object of strings (as in `fragility`).
        group_json: String,
        /// The vehicle's class label.
        vehicle_class: String,
        /// The lane (`simulation.lane`).
        lane: String,
        /// The direction of travel (`simulation.direction`).
        direction: String,
        /// The speed limit: the swept vehicle speed, km/h.
        vehicle_speed_kmh: f64,
        /// The LTR threshold (`analysis.ltr_threshold`; the first one when swept).
        threshold: f64,
        /// The probability level (`analysis.wind_management.probability`).
        probability: f64,
        /// `within_range` (the fit reaches the level between the lowest and the highest simulated wind), `above_range` (not reached up to the highest), `below_range` (reached at or below the lowest), `bracketed` (no finite fit: from the observed outcomes).
        status: String,
        /// The fragility fit's status (table `fragility`).
        fit_status: String,
        /// Runs with wind that entered the fit.
        n_runs: i64,
        /// Of those, runs that reach the threshold.
        n_overturning: i64,
        /// U_b at the level, m/s (`within_range`: the fit; `bracketed`: the highest swept U_b below the first with an overturning run).
        basic_wind_speed_mps: Option<f64>,
        /// Lower end of the 95 % interval of that U_b (delta method on ln U_b; `bracketed`: null).
        basic_wind_speed_lower_mps: Option<f64>,
        /// Upper end of the 95 % interval (`bracketed`: the first swept U_b with an overturning run).
        basic_wind_speed_upper_mps: Option<f64>,
        /// The anemometer's reading at that U_b, m/s: the wind the plan is stated in.
        anemometer_wind_mps: Option<f64>,
        /// The anemometer's reading at the interval's lower end, m/s.
        anemometer_wind_lower_mps: Option<f64>,
        /// The anemometer's reading at the interval's upper end, m/s.
        anemometer_wind_upper_mps: Option<f64>,
        /// What the anemometer reports (`mean_10min`, `peak_en1991`, `gust_<tau>s`).
        anemometer_statistic: String,
        /// The anemometer's height above the ground, m.
        anemometer_height_m: f64,
        /// The anemometer's reading at the lowest simulated U_b > 0, m/s.
        lowest_simulated_wind_mps: f64,
        /// The anemometer's reading at the highest simulated U_b, m/s.
        highest_simulated_wind_mps: f64,
        /// The ISO 2631-1 class whose lower bound is the driver's comfort limit (`driver_comfort_rank`).
        driver_comfort_limit_class: String,
        /// The anemometer wind at which the driver's mean total seat value reaches that class, m/s (linear between simulated winds; null unless `within_range`).
        driver_comfort_wind_mps: Option<f64>,
        /// `within_range`, `above_range`, `without_wind` (reached without wind: the road, not the wind), `below_range` (at or below the lowest simulated wind, no baseline) or `no_values`.
        driver_comfort_status: String,
        /// The anemometer wind at which the deck's mean worst ratio to Irwin's curve reaches 1, m/s (linear between simulated winds; null unless `within_range`).
        pedestrian_comfort_wind_mps: Option<f64>,
        /// As `driver_comfort_status`, for the deck's pedestrian comfort.
        pedestrian_comfort_status: String,
        /// What a reader should know.
        note: Option<String>,
    }
}

table! {
    /// `wind_management_points`: per (group, threshold, vehicle speed, basic wind speed) of a
    /// wind management plan, the anemometer wind, the observed and fitted probability of
    /// overturning, the driver's comfort and the deck's pedestrian comfort.
    WindManagementPointRow, "wind_management_points", parameters: true, {
        /// The other sweep parameters, a JSON object of strings.
        group_json: String,
        /// The vehicle's class label.
        vehicle_class: String,
        /// The lane.
        lane: String,
        /// The direction of travel.
        direction: String,
        /// Vehicle speed (the speed limit), km/h.
        vehicle_speed_kmh: f64,
        /// The LTR threshold.
        threshold: f64,
        /// Basic wind speed, m/s.
        basic_wind_speed_mps: f64,
        /// The anemometer's reading at this U_b, m/s (0 without wind).
        anemometer_wind_mps: f64,
        /// Runs with a criterion value (one per seed; overturned at the start counts as overturning).
        n_runs: i64,
        /// Of those, runs that reach the threshold.
        n_overturning: i64,
        /// n_overturning / n_runs (null without runs).
        fraction: Option<f64>,
        /// Lower end of the 95 % Wilson interval of the fraction.
        wilson_lower: Option<f64>,
        /// Upper end of the 95 % Wilson interval.
        wilson_upper: Option<f64>,
        /// The fitted fragility curve at this U_b (null without a fit).
        fitted_probability: Option<f64>,
        /// Runs with a driver's comfort value (ok, seat rows, not reaching the threshold).
        n_comfort_runs: i64,
        /// Mean over those runs of the seat's total value sqrt(a_wy^2 + a_wz^2) (ISO 2631-1 8.2.3, k = 1), m/s2.
        driver_total_rms_mps2: Option<f64>,
        /// Its ISO 2631-1 Annex C class.
        driver_comfort_class: Option<String>,
        /// The class's rank, 0 to 5.
        driver_comfort_class_rank: Option<i64>,
        /// Runs with a deck comfort value (ok, Irwin rows).
        n_deck_runs: i64,
        /// Mean over those runs of the largest ratio of a control point's band rms to Irwin's curve (any band, both axes).
        pedestrian_ratio_to_irwin: Option<f64>,
        /// The Irwin multiplier of that curve.
        irwin_multiplier: f64,
    }
}

table! {
    /// `wind_restrictions`: the restriction table of a wind management plan, line by line, in
    /// the anemometer's wind, from the rule of `[analysis.wind_management]`.
    WindRestrictionRow, "wind_restrictions", parameters: false, {
        /// The group of classes (a `groups` name, or a class label).
        group: String,
        /// The classes of the group, comma-separated.
        classes: String,
        /// The line's position within the group (0 first).
        line: i64,
        /// `above` (from the wind given), `at_or_below_lowest` (at every simulated wind), `none` (no restriction up to the highest simulated wind).
        bound: String,
        /// The wind from which the line applies, rounded down, m/s (null for `none`).
        from_wind_mps: Option<f64>,
        /// The speed limit from that wind, km/h (null: closed, or no restriction).
        max_speed_kmh: Option<f64>,
        /// `safety`, `driver_comfort`, `pedestrian_comfort` or `none`.
        governed_by: String,
        /// The row that sets the wind (class, lane, direction, other parameters, speed), or empty.
        governing: String,
        /// The line as an operator reads it.
        text: String,
    }
}

table! {
    /// `identified_modes`: the modes `wvbi identify` found in a record (SSI-COV, automatic
    /// selection, FDD cross-check), one row per mode and channel.
    IdentifiedModeRow, "identified_modes", parameters: false, {
        /// The record: the log's run id (a wvbi log) or file stem.
        record: String,
        /// The log's path as given.
        log_path: String,
        /// The record's duration, s.
        duration_s: f64,
        /// The sample rate identified at (after decimation), Hz.
        sample_rate_hz: f64,
        /// The mode's number, 1 for the lowest frequency.
        mode: i64,
        /// Natural frequency: the mean over the mode's cluster of stable poles, Hz.
        frequency_hz: f64,
        /// Its standard deviation over the cluster, Hz.
        frequency_sd_hz: f64,
        /// Damping ratio (fraction of critical): the mean over the cluster.
        damping_ratio: f64,
        /// Its standard deviation over the cluster.
        damping_ratio_sd: f64,
        /// Poles in the cluster (one per model order at most).
        poles: i64,
        /// The lowest model order in the cluster.
        lowest_order: i64,
        /// Modal phase collinearity of the shape (1: a real mode).
        mpc: f64,
        /// The FDD cross-check: the mode's peak near it (the highest first or second singular value whose vector matches the SSI shape, MAC >= 0.8; else the highest first), Hz (null when outside the spectrum).
        fdd_frequency_hz: Option<f64>,
        /// MAC of the FDD shape (the singular vector at the peak: the first, or the second beside a stronger close mode) with the SSI shape.
        fdd_mac: Option<f64>,
        /// The bridge model's mode of the highest MAC with this one (`--bridge`), 1 for its lowest; null without a bridge.
        model_mode: Option<i64>,
        /// Its kind (lateral, vertical, torsional, longitudinal, mixed).
        model_kind: Option<String>,
        /// Its natural frequency, Hz.
        model_frequency_hz: Option<f64>,
        /// The bridge's Rayleigh damping ratio at its frequency.
        model_damping_ratio: Option<f64>,
        /// MAC of the identified shape with the model's at the sensors.
        model_mac: Option<f64>,
        /// The channel (sensor).
        channel: String,
        /// The shape at the channel: real part, scaled so that the largest entry is 1.
        shape: f64,
        /// The shape's imaginary part (near 0 for a classically damped structure).
        shape_imag: f64,
        /// The model mode's shape at the channel, scaled to the identified shape's real part (least squares).
        model_shape: Option<f64>,
    }
}

table! {
    /// `stabilization`: every pole of every model order of `wvbi identify`'s SSI-COV, with its
    /// marks in the stabilization diagram.
    StabilizationRow, "stabilization", parameters: false, {
        /// The record (as in `identified_modes`).
        record: String,
        /// The model order.
        model_order: i64,
        /// Natural frequency, Hz.
        frequency_hz: f64,
        /// Damping ratio.
        damping_ratio: f64,
        /// Modal phase collinearity.
        mpc: f64,
        /// Passes the hard criteria (0 < damping ratio <= maximum, MPC >= minimum).
        physical: bool,
        /// abs(f - f_prev) / f against its partner in the previous order (the nearest in frequency within all three tolerances, else the nearest in frequency); null at the first order.
        frequency_change: Option<f64>,
        /// abs(zeta - zeta_prev) / zeta against that pole.
        damping_change: Option<f64>,
        /// MAC with that pole.
        mac_previous: Option<f64>,
        /// Stable in frequency, damping and shape, and physical.
        stable: bool,
    }
}

table! {
    /// `setup_modes`: the setups of a multi-setup record (`wvbi identify --setups`), one row per
    /// merged mode, setup and channel of the setup: the setup's own estimate of the mode and its
    /// shape brought onto the merged one (PoSER).
    SetupModeRow, "setup_modes", parameters: false, {
        /// The merged record (as in `identified_modes`).
        record: String,
        /// The merged mode's number (as in `identified_modes`).
        mode: i64,
        /// The setup's number, 1 for the first (the one the others are scaled to).
        setup: i64,
        /// The setup's record: its log's run id (a wvbi log) or file stem (as in `stabilization`).
        setup_record: String,
        /// The setup's log path as given.
        setup_log_path: String,
        /// The setup's record duration, s.
        setup_duration_s: f64,
        /// The mode's number among the setup's own modes.
        setup_mode: i64,
        /// The setup's natural frequency of the mode (the mean over its cluster), Hz.
        frequency_hz: f64,
        /// Its standard deviation over the setup's cluster, Hz.
        frequency_sd_hz: f64,
        /// The setup's damping ratio of the mode.
        damping_ratio: f64,
        /// Its standard deviation over the setup's cluster.
        damping_ratio_sd: f64,
        /// MAC of the setup's shape with the first setup's at the reference channels (1 for the first setup).
        reference_mac: f64,
        /// The PoSER factor (real part) that scales the setup's shape to the first setup's at the reference channels (least squares).
        scale: f64,
        /// Its imaginary part.
        scale_imag: f64,
        /// The channel (sensor) of the setup.
        channel: String,
        /// Whether the channel is a reference (in every setup at the same position and direction).
        reference: bool,
        /// The setup's shape at the channel, scaled by the PoSER factor and the merged shape's normalisation (real part): on the merged shape's scale.
        shape: f64,
        /// Its imaginary part.
        shape_imag: f64,
    }
}

table! {
    /// `inputs`: what the results stand on: every input the bridge file, the vehicle files or
    /// the pipeline declare (`[uncertainty]`), every calibrated parameter and every swept key,
    /// with its nominal value, status, range and source. One row per input and file.
    InputRow, "inputs", parameters: false, {
        /// The sweep key (`bridge.aerodynamics.deck.drag`, `vehicle.body.mass_kg`, `wind.orography`).
        input: String,
        /// The file whose value it is (its copy in the run folder), or `pipeline` for a setting.
        file: String,
        /// Where it is declared: `file`, `pipeline`, `calibration` (a calibrated parameter, no declaration) or `sweep` (swept, declared nowhere).
        declared_in: String,
        /// The value the file or the pipeline gives (1 for a `:scale` factor); null when not a number.
        nominal: Option<f64>,
        /// `measured`, `paper`, `calibrated`, `assumed`, `representative`; null when undeclared.
        status: Option<String>,
        /// The distribution with its parameters (`uniform(low 1, high 1.6)`, `normal(mean 1, sd 0.1) truncated to [0.5, 1.5]`); null when none is declared.
        distribution: Option<String>,
        /// The range's low end: the distribution's lower bound when it has both bounds finite, else its 2.5 % quantile.
        range_low: Option<f64>,
        /// The range's high end: its upper bound when both are finite, else its 97.5 % quantile.
        range_high: Option<f64>,
        /// Whether the sweep (or design) varies it.
        swept: bool,
        /// Where the value, the range and the status come from.
        source: Option<String>,
    }
}

table! {
    /// `sensitivity`: which input moves each measure of a sampling design (`[design]`): per
    /// measure and input, the Morris screening measures (Morris design) or the first-order and
    /// total Sobol indices (Sobol design), with 95 % bootstrap intervals. Effects are per unit
    /// of the input's probability: `mu_star` is the mean absolute change of the measure when
    /// the input moves across its whole declared range, in the measure's units.
    SensitivityRow, "sensitivity", parameters: false, {
        /// The measure's name (`[[design.measure]] name`).
        measure: String,
        /// The input (a sweep key).
        input: String,
        /// `morris`, `sobol` or `latin_hypercube`.
        method: String,
        /// Morris: the mean elementary effect (signed).
        mu: Option<f64>,
        /// Morris: the mean absolute elementary effect.
        mu_star: Option<f64>,
        /// Morris: the 2.5 % bootstrap quantile of `mu_star`.
        mu_star_low: Option<f64>,
        /// Morris: the 97.5 % bootstrap quantile of `mu_star`.
        mu_star_high: Option<f64>,
        /// Morris: the standard deviation of the elementary effects (interactions, non-linearity).
        sigma: Option<f64>,
        /// Sobol: the first-order index.
        s1: Option<f64>,
        /// Sobol: the 2.5 % bootstrap quantile of `s1`.
        s1_low: Option<f64>,
        /// Sobol: the 97.5 % bootstrap quantile of `s1`.
        s1_high: Option<f64>,
        /// Sobol: the total index.
        st: Option<f64>,
        /// Sobol: the 2.5 % bootstrap quantile of `st`.
        st_low: Option<f64>,
        /// Sobol: the 97.5 % bootstrap quantile of `st`.
        st_high: Option<f64>,
        /// Morris: the trajectories with a finite measure at every point; Sobol: the rows n.
        used: i64,
        /// Why the indices are null (a measure that no point gives, too few finite trajectories, ...), else empty.
        note: String,
    }
}

table! {
    /// `design_outputs`: each measure of a sampling design at each design point, with the
    /// point's input values: the data behind `sensitivity`, and where to look for a
    /// combination of inputs that gives a wanted value.
    DesignOutputRow, "design_outputs", parameters: false, {
        /// The measure's name.
        measure: String,
        /// The design point (`design_point`).
        design_point: i64,
        /// The measure at the point; null when its runs give no value (failed, or no row matches).
        value: Option<f64>,
        /// The point's input values: a JSON object {input: value}.
        inputs_json: String,
        /// The claim of `data/paper/claims.toml` the measure is (`[[design.measure]] claim`), else null.
        claim_id: Option<String>,
        /// Whether the claim is reproduced at this point, by its pre-registered rule (null: no claim, or no value).
        reproduced: Option<bool>,
        /// How the value was measured, or why it is null.
        note: String,
    }
}

table! {
    /// `critical_search`: the critical wind of every configuration (a combination of the sweep
    /// axes but the basic wind speed) by a root search on the basic wind speed
    /// (`[critical_search]`), with its bracket and every run it took.
    CriticalSearchRow, "critical_search", parameters: false, {
        /// The configuration's other parameters (as `critical_wind`'s: a JSON object of texts, the speeds and the seed left out).
        group_json: String,
        /// Vehicle speed, km/h.
        vehicle_speed_kmh: f64,
        /// The sweep's `seed` value.
        seed: u64,
        /// `stated` or `raw`.
        criterion: String,
        /// The LTR level searched.
        threshold: f64,
        /// `converged`, `exhausted` (max_runs reached), `at_or_below_low`, `no_crossing` or `failed`.
        status: String,
        /// The critical basic wind speed, m/s: linear between the bracket's ends; `low_mps` (an upper bound) when at or below it; null without a crossing or when a run failed.
        critical_basic_wind_speed_mps: Option<f64>,
        /// The bracket's lower end, m/s (the criterion below the threshold there).
        lower_basic_wind_speed_mps: Option<f64>,
        /// The bracket's upper end, m/s (the criterion at or above it).
        upper_basic_wind_speed_mps: Option<f64>,
        /// The criterion at the lower end.
        criterion_at_lower: Option<f64>,
        /// The criterion at the upper end.
        criterion_at_upper: Option<f64>,
        /// The bracket's width at which the search stops, m/s.
        tolerance_mps: f64,
        /// The runs the search took.
        n_runs: i64,
        /// Every run in order: a JSON array of [basic wind speed, criterion].
        points_json: String,
        /// What the status means here (a failed run's message, the bracket without a crossing).
        note: String,
    }
}
