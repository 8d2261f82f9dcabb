//! Signals to table rows. Every number comes from `crate::signal`; this file only decides which
//! metric applies to which signal and fills the rows.
//!
//! | signal | comfort | third_octave | peak_envelope | spectra |
//! |---|---|---|---|---|
//! | seat (kind `seat`) | Wk vertical, Wd lateral/longitudinal (filter at >= 512 Hz, else in the frequency domain) | FDP 1 min, reduced comfort | - | yes |
//! | control point (kind `deck`) | - | ISO 2631-2 base x each Irwin multiplier (vertical, lateral) | yes | yes |
//! | sidewalk point (array) | - | - | yes | - |
//!
//! Bands: FFT-bin summation over the whole record (`signal::band_rms_fft`), from the band of
//! [`AnalysisOptions::band_range_hz`]'s first to its second frequency, bands above the Nyquist
//! frequency left out. Limits: `data/limits/*.csv` ([`super::limits`]); peak limits
//! 0.5 sqrt(f0) vertical (with `vertical_f0_hz`) and 0.8 m/s2 lateral.
//!
//! Safety rows come from the tyre forces of a wvbi log: [`super::safety`] (raw LTR per axle and
//! for the vehicle, paper eq. 15; lift-offs; the stated criterion of [`AnalysisOptions::safety`]).

use super::AnalysisError;
use super::Tables;
use super::extract::{Extracted, Signal};
use super::limits::Limits;
use super::map::{Axis, Kind};
use crate::signal::{self, ComfortMetrics, ComfortOptions, Weighting, WeightingFilter, Window};
use crate::table::{ComfortRow, PeakEnvelopeRow, SpectrumRow, ThirdOctaveRow};

/// What the analysis computes beyond the defaults.
#[derive(Clone, Debug)]
pub struct AnalysisOptions {
    /// Fundamental vertical frequency of the deck, Hz, for the vertical peak limit
    /// 0.5 sqrt(f0) (none: no vertical limit).
    pub vertical_f0_hz: Option<f64>,
    /// Multiples of the ISO 2631-2 base curve compared with control-point bands (Irwin-style).
    pub irwin_multipliers: Vec<f64>,
    /// Whether to write spectra.
    pub spectra: bool,
    /// Highest frequency written to `spectra`, Hz.
    pub spectrum_max_hz: f64,
    /// Welch segment length, s (rounded down to a power of two of samples).
    pub welch_segment_s: f64,
    /// One-third-octave bands analysed: from the band containing the first to the one containing
    /// the second frequency, Hz (limited by the Nyquist frequency).
    pub band_range_hz: (f64, f64),
    /// A folder whose `<curve>.csv` files replace the embedded limit curves of that name.
    pub limits_dir: Option<std::path::PathBuf>,
    /// Acceleration signals sampled faster than this are decimated first, by the largest integer
    /// factor that keeps the rate at or above it, with `signal::Decimator`'s anti-alias filter
    /// (none: analyse at the logged rate).
    pub max_rate_hz: Option<f64>,
    /// The stated overturning criterion of the `safety` rows (default: the data file's, over
    /// the whole path).
    pub safety: super::SafetyCriterion,
    /// The `modes` table of a sweep's runs.
    pub modes: ModesOptions,
}

/// The `modes` table of a sweep's runs: computed by the pipeline from each run's bridge file
/// (`crate::pipeline`), not from its log; here because the parts depend on it as on the rest.
#[derive(Clone, Debug, PartialEq)]
pub struct ModesOptions {
    /// How many of the lowest modes.
    pub count: usize,
    /// A CSV of target modes (`model::calibrate::parse_targets`: frequency_hz, kind).
    pub targets: Option<std::path::PathBuf>,
    /// The least MAC at which a run's mode is the reference mode of that shape.
    pub min_mac: f64,
}

/// The least MAC of a pairing by default: two shapes of one structure with a MAC of 0.8 or more
/// are taken as the same mode in the usual practice of model updating (Allemang, "The modal
/// assurance criterion: twenty years of use and abuse", 2003; recalled).
pub const DEFAULT_MIN_PAIRING_MAC: f64 = 0.8;

/// The modes a `modes` table lists by default.
pub const DEFAULT_MODE_COUNT: usize = 10;

impl Default for ModesOptions {
    fn default() -> Self {
        ModesOptions {
            count: DEFAULT_MODE_COUNT,
            targets: None,
            min_mac: DEFAULT_MIN_PAIRING_MAC,
        }
    }
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions {
            vertical_f0_hz: None,
            irwin_multipliers: vec![1.0],
            spectra: true,
            spectrum_max_hz: 100.0,
            welch_segment_s: 4.0,
            band_range_hz: (0.5, 80.0),
            limits_dir: None,
            max_rate_hz: None,
            safety: super::SafetyCriterion::default(),
            modes: ModesOptions::default(),
        }
    }
}

fn sig_err(s: &Signal, what: &str) -> impl FnOnce(signal::SignalError) -> AnalysisError {
    let what = format!("{} ({what})", s.source);
    move |source| AnalysisError::Signal { what, source }
}

/// The ISO 2631-1 weighting of a seated person's axis.
pub fn seat_weighting(axis: Axis) -> Weighting {
    match axis {
        Axis::Vertical => Weighting::Wk,
        Axis::Lateral | Axis::Longitudinal => Weighting::Wd,
    }
}

/// Below this rate the weighting filters lose accuracy above about 0.1 fs (signal's note), so
/// the weighting is applied in the frequency domain instead (exact for the record taken as
/// periodic).
pub const FILTER_MIN_RATE_HZ: f64 = 512.0;

fn comfort_row(run_id: &str, s: &Signal) -> Result<ComfortRow, AnalysisError> {
    let w = seat_weighting(s.axis);
    let (weighted, method) = if s.sample_rate_hz >= FILTER_MIN_RATE_HZ {
        let filter =
            WeightingFilter::standard(w, s.sample_rate_hz).map_err(sig_err(s, "weighting"))?;
        (filter.filter(&s.samples_mps2), "filter")
    } else {
        let x = signal::weight_in_frequency_domain(&w.params(), &s.samples_mps2, s.sample_rate_hz)
            .map_err(sig_err(s, "weighting"))?;
        (x, "frequency_domain")
    };
    let m = ComfortMetrics::compute(&weighted, s.sample_rate_hz, &ComfortOptions::default())
        .map_err(sig_err(s, "comfort metrics"))?;
    Ok(ComfortRow {
        run_id: run_id.to_string(),
        location: s.location.clone(),
        axis: s.axis.name().into(),
        weighting: w.name().into(),
        weighting_method: method.into(),
        weighted_rms_mps2: m.weighted_rms_mps2,
        mtvv_mps2: m.mtvv_mps2,
        vdv_mps175: m.vdv_mps175,
        crest_factor: m.crest_factor,
        peak_mps2: m.peak_mps2,
        unweighted_peak_mps2: signal::abs_max(&s.samples_mps2, s.sample_rate_hz, s.start_s)
            .map_err(sig_err(s, "peak"))?
            .abs_value,
        comfort_class: m.comfort_class.label().into(),
        comfort_class_rank: i64::from(m.comfort_class.rank()),
        additional_methods_advised: m.additional_methods_advised,
        duration_s: m.duration_s,
        sample_rate_hz: s.sample_rate_hz,
    })
}

fn spectrum_rows(
    run_id: &str,
    s: &Signal,
    o: &AnalysisOptions,
    out: &mut Vec<SpectrumRow>,
) -> Result<(), AnalysisError> {
    let fs = s.sample_rate_hz;
    let amp = signal::amplitude_spectrum(&s.samples_mps2, fs, Window::Hann)
        .map_err(sig_err(s, "amplitude spectrum"))?;
    let row = |spectrum: &str, f: f64, amplitude: Option<f64>, psd: Option<f64>| SpectrumRow {
        run_id: run_id.to_string(),
        location: s.location.clone(),
        axis: s.axis.name().into(),
        spectrum: spectrum.into(),
        frequency_hz: f,
        amplitude_mps2: amplitude,
        psd_mps2_sq_per_hz: psd,
    };
    for (f, a) in amp.freq_hz.iter().zip(&amp.values) {
        if *f <= o.spectrum_max_hz {
            out.push(row("amplitude", *f, Some(*a), None));
        }
    }
    let target = (o.welch_segment_s * fs).max(2.0) as usize;
    let mut seg = 1usize << (usize::BITS - 1 - target.leading_zeros());
    seg = seg.min(s.samples_mps2.len());
    if seg >= 2 {
        let psd = signal::welch_psd(&s.samples_mps2, fs, seg).map_err(sig_err(s, "Welch PSD"))?;
        for (f, p) in psd.freq_hz.iter().zip(&psd.values) {
            if *f <= o.spectrum_max_hz {
                out.push(row("psd", *f, None, Some(*p)));
            }
        }
    }
    Ok(())
}

fn envelope_row(
    run_id: &str,
    s: &Signal,
    o: &AnalysisOptions,
    limits: &Limits,
) -> Result<Option<PeakEnvelopeRow>, AnalysisError> {
    let Some(point) = s.point.as_ref() else {
        return Ok(None);
    };
    let p = signal::abs_max(&s.samples_mps2, s.sample_rate_hz, s.start_s)
        .map_err(sig_err(s, "peak"))?;
    let peak = p.abs_value;
    let limit = limits.peak_limit(s.axis, o.vertical_f0_hz);
    Ok(Some(PeakEnvelopeRow {
        run_id: run_id.to_string(),
        location: s.location.clone(),
        point_index: point.index as i64,
        point_label: point.label.clone(),
        x_m: point.x_m,
        axis: s.axis.name().into(),
        peak_mps2: peak,
        time_of_peak_s: p.time_s,
        limit_mps2: limit,
        ratio_to_limit: limit.map(|l| peak / l),
    }))
}

fn third_octave_rows(
    run_id: &str,
    s: &Signal,
    o: &AnalysisOptions,
    limits: &Limits,
    out: &mut Vec<ThirdOctaveRow>,
) -> Result<(), AnalysisError> {
    let nyquist = s.sample_rate_hz / 2.0;
    let bands: Vec<signal::Band> = signal::third_octave_bands(o.band_range_hz.0, o.band_range_hz.1)
        .map_err(sig_err(s, "bands"))?
        .into_iter()
        .filter(|b| b.upper_hz < nyquist)
        .collect();
    if bands.is_empty() {
        return Ok(());
    }
    let rms = signal::band_rms_fft(&s.samples_mps2, s.sample_rate_hz, &bands)
        .map_err(sig_err(s, "band rms"))?;
    let row =
        |b: &signal::Band, r: f64, curve: Option<&str>, cmp: Option<signal::LimitComparison>| {
            ThirdOctaveRow {
                run_id: run_id.to_string(),
                location: s.location.clone(),
                axis: s.axis.name().into(),
                band_nominal_hz: b.nominal_hz,
                band_center_hz: b.center_hz,
                rms_mps2: r,
                limit_curve: curve.map(str::to_string),
                limit_mps2: cmp.and_then(|c| c.limit_mps2),
                ratio_to_limit: cmp.and_then(|c| c.ratio),
            }
        };
    let curves = limits.curves(s.kind == Kind::Seat, s.axis);
    if curves.is_empty() {
        out.extend(bands.iter().zip(&rms).map(|(b, r)| row(b, *r, None, None)));
    }
    for curve in curves {
        let cmp = signal::compare_with_limit(&rms, &bands, curve);
        out.extend(
            bands
                .iter()
                .zip(&rms)
                .zip(cmp)
                .map(|((b, r), c)| row(b, *r, Some(&curve.name), Some(c))),
        );
    }
    Ok(())
}

/// The rows of one run, and the notes the run row should carry.
pub fn rows(
    run_id: &str,
    extracted: Extracted,
    o: &AnalysisOptions,
) -> Result<(Tables, Vec<String>), AnalysisError> {
    let mut notes = extracted.notes;
    let mut t = Tables::default();
    let limits = Limits::load(o.limits_dir.as_deref(), &o.irwin_multipliers)?;
    if extracted.signals.is_empty() && extracted.tyres.is_none() {
        notes.push(
            "the log has none of the channels the analysis reads (seat, sidewalk, control points, tyre forces); no metrics".into(),
        );
    }
    let mut decimators: Vec<signal::Decimator> = Vec::new();
    let mut decimated_notes: std::collections::BTreeMap<(u64, u64), usize> = Default::default();
    let mut signals = extracted.signals;
    for s in &mut signals {
        let Some(max) = o.max_rate_hz else { break };
        let factor = (s.sample_rate_hz / max).floor() as usize;
        if factor < 2 || signal::check_finite(&s.samples_mps2).is_err() {
            continue;
        }
        let fs = s.sample_rate_hz;
        let d = match decimators
            .iter()
            .position(|d| d.factor == factor && d.sample_rate_hz == fs)
        {
            Some(i) => &decimators[i],
            None => {
                let d = signal::Decimator::new(factor, fs, &signal::DecimatorOptions::default())
                    .map_err(sig_err(s, "decimation"))?;
                decimators.push(d);
                decimators.last().expect("just pushed")
            }
        };
        s.samples_mps2 = d.decimate(&s.samples_mps2);
        s.sample_rate_hz = d.output_rate_hz();
        *decimated_notes
            .entry((fs.to_bits(), s.sample_rate_hz.to_bits()))
            .or_insert(0) += 1;
    }
    for ((from, to), count) in decimated_notes {
        notes.push(format!(
            "{count} signals decimated from {} Hz to {} Hz (anti-alias FIR) before the metrics",
            f64::from_bits(from),
            f64::from_bits(to)
        ));
    }
    for s in &signals {
        if let Err(e) = signal::check_finite(&s.samples_mps2) {
            let time = match e {
                signal::SignalError::NonFinite { index, .. } => {
                    format!(
                        " (first at {:.6} s)",
                        s.start_s + index as f64 / s.sample_rate_hz
                    )
                }
                _ => String::new(),
            };
            let count = s.samples_mps2.iter().filter(|v| !v.is_finite()).count();
            notes.push(format!(
                "{}: {count} non-finite samples{time}; this signal is not analysed",
                s.source
            ));
            continue;
        }
        match s.kind {
            Kind::Seat => {
                t.comfort.push(comfort_row(run_id, s)?);
                third_octave_rows(run_id, s, o, &limits, &mut t.third_octave)?;
                if o.spectra {
                    spectrum_rows(run_id, s, o, &mut t.spectra)?;
                }
            }
            Kind::Deck => {
                if let Some(r) = envelope_row(run_id, s, o, &limits)? {
                    t.peak_envelope.push(r);
                }
                if !s.envelope_only {
                    third_octave_rows(run_id, s, o, &limits, &mut t.third_octave)?;
                    if o.spectra {
                        spectrum_rows(run_id, s, o, &mut t.spectra)?;
                    }
                }
            }
        }
    }
    if let Some(tyres) = &extracted.tyres {
        t.safety = super::safety::safety_rows(
            run_id,
            tyres,
            extracted.path.as_ref(),
            &o.safety,
            &mut notes,
        )?;
    }
    Ok((t, notes))
}
