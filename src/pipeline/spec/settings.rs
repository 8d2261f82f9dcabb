//! The settings sections of a pipeline file that are not a run's (`[baseline]`, `[analysis]`,
//! `[output]`), with their defaults; `pipelines/README.md` documents every field.

use serde::{Deserialize, Serialize};

use crate::analysis::SafetySettings;
use crate::pipeline::spec::wind_management::WindManagementSettings;

/// `[baseline]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BaselineSettings {
    /// Add the no-wind runs (basic wind speed 0) for every other combination of the sweep.
    #[serde(default = "yes")]
    pub no_wind: bool,
}

impl Default for BaselineSettings {
    fn default() -> Self {
        BaselineSettings { no_wind: true }
    }
}

fn yes() -> bool {
    true
}

/// `[analysis]`: what the analyze and aggregate stages compute (the same for every run).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSettings {
    /// Fundamental vertical frequency of the deck, Hz: the vertical peak limit 0.5 sqrt(f0).
    pub vertical_f0_hz: Option<f64>,
    /// Multiples of the ISO 2631-2 base curve compared with the control-point bands (Irwin).
    #[serde(default = "one_list")]
    pub irwin_multipliers: Vec<f64>,
    /// Write the `spectra` table.
    #[serde(default = "yes")]
    pub spectra: bool,
    /// Highest frequency in `spectra`, Hz.
    #[serde(default = "default_spectrum_max_hz")]
    pub spectrum_max_hz: f64,
    /// Welch segment length, s.
    #[serde(default = "default_welch_segment_s")]
    pub welch_segment_s: f64,
    /// Third-octave bands analysed, [from, to] Hz.
    #[serde(default = "default_band_range_hz")]
    pub band_range_hz: [f64; 2],
    /// A folder of limit curves (`<name>.csv`) replacing the embedded ones, relative to the
    /// pipeline file.
    pub limits_dir: Option<String>,
    /// Decimate signals logged faster than this, Hz, before the metrics.
    pub max_rate_hz: Option<f64>,
    /// The LTR threshold of the critical wind curve (paper: 1.0, the verge of overturning).
    #[serde(default = "one")]
    pub ltr_threshold: f64,
    /// The low quantile of the critical wind speed over seeds (0.05: the 5 % quantile).
    #[serde(default = "default_quantile")]
    pub critical_quantile: f64,
    /// `[analysis.safety]`: the stated overturning criterion (defaults and sources in
    /// `data/safety/criterion.toml`); after validation its zone is a range of x.
    #[serde(default)]
    pub safety: SafetySettings,
    /// `[analysis.wind_management]`: the wind management plan (`crate::pipeline::spec::wind_management`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind_management: Option<WindManagementSettings>,
    /// `[analysis.modes]`: the `modes` table of every run.
    #[serde(default)]
    pub modes: ModesSettings,
}

/// `[analysis.modes]`: the `modes` table of every run (its bridge's lowest modes, paired by MAC
/// with the modes of the pipeline's bridge file and through them with target modes).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ModesSettings {
    /// How many of the lowest modes (1 to [`MAX_MODE_COUNT`]).
    #[serde(default = "default_mode_count")]
    pub count: usize,
    /// A CSV of target modes (frequency_hz, kind; `wvbi calibrate --targets`), relative to the
    /// pipeline file; in a run folder, its copy.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub targets: Option<String>,
    /// The least MAC at which a run's mode is the bridge file's mode of that shape (0 to 1).
    #[serde(default = "default_min_mac")]
    pub min_mac: f64,
}

fn default_min_mac() -> f64 {
    crate::analysis::DEFAULT_MIN_PAIRING_MAC
}

/// The most modes a `modes` table lists.
pub const MAX_MODE_COUNT: usize = 100;

fn default_mode_count() -> usize {
    crate::analysis::DEFAULT_MODE_COUNT
}

impl Default for ModesSettings {
    fn default() -> Self {
        ModesSettings {
            count: default_mode_count(),
            targets: None,
            min_mac: default_min_mac(),
        }
    }
}

fn one() -> f64 {
    1.0
}
fn one_list() -> Vec<f64> {
    vec![1.0]
}
fn default_spectrum_max_hz() -> f64 {
    30.0
}
fn default_welch_segment_s() -> f64 {
    4.0
}
fn default_band_range_hz() -> [f64; 2] {
    [0.5, 80.0]
}
fn default_quantile() -> f64 {
    0.05
}

impl Default for AnalysisSettings {
    fn default() -> Self {
        AnalysisSettings {
            vertical_f0_hz: None,
            irwin_multipliers: one_list(),
            spectra: true,
            spectrum_max_hz: default_spectrum_max_hz(),
            welch_segment_s: default_welch_segment_s(),
            band_range_hz: default_band_range_hz(),
            limits_dir: None,
            max_rate_hz: None,
            ltr_threshold: one(),
            critical_quantile: default_quantile(),
            safety: SafetySettings::default(),
            wind_management: None,
            modes: ModesSettings::default(),
        }
    }
}

/// `[output]`.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSettings {
    /// The output folder when `--out` is not given, relative to the current directory
    /// (default `out/<name>`).
    pub dir: Option<String>,
    /// Which run logs stay in `DIR/logs/` once their run is analysed (default all).
    #[serde(default)]
    pub keep_logs: KeepLogs,
}

/// `[output] keep_logs`: the log retention of a sweep. A run is reproducible from its
/// configuration (`plan.json`, the log's `run.toml`), so a dropped log can be simulated again.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum KeepLogs {
    /// Keep every log.
    #[default]
    All,
    /// Keep the logs of runs that are not `ok` (failed or partial), for a post-mortem.
    Failed,
    /// Keep none: the tables are the result; a log is simulated again when it is needed.
    None,
}

impl KeepLogs {
    /// Whether the log of a run with this `runs` status is kept.
    pub fn keeps(self, status: &str) -> bool {
        match self {
            KeepLogs::All => true,
            KeepLogs::Failed => status != "ok",
            KeepLogs::None => false,
        }
    }
}
