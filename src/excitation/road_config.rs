//! The road configuration format (TOML; documented field by field in `data/road/example.toml`):
//! a raw serde form with `deny_unknown_fields`, then the validated [`RoadConfig`].
//!
//! ```toml
//! seed = 1
//! [spectrum]
//! class = "B"                # or g_d_n0_m3 = 64e-6
//! waviness = 2.0
//! band_cpm = [0.01, 10.0]
//! [tracks]
//! spacing_m = 2.2
//! coherence = "isotropic"    # or "table" with coherence_table = [[n_cpm, rho], ...]
//! [grid]
//! start_m = -60.0
//! length_m = 420.0
//! step_m = 0.02
//! [tyre]                     # optional
//! contact_length_m = 0.2
//! ```

use serde::{Deserialize, Serialize};

use super::road::RoadClass;
use super::{RoadSpec, RoadSpectrum, TrackCoherence};
use crate::config::{ConfigError, SourceFile};

/// `[spectrum]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawSpectrum {
    /// ISO 8608 class A-H (class mean of G_d(n0)).
    pub class: Option<String>,
    /// Or G_d(n0) itself, m^3.
    pub g_d_n0_m3: Option<f64>,
    /// Waviness w (default 2).
    #[serde(default = "two")]
    pub waviness: f64,
    /// [n_min, n_max], cycle/m (default the paper's 0.01-10).
    #[serde(default = "paper_band")]
    pub band_cpm: [f64; 2],
}

fn two() -> f64 {
    2.0
}

fn paper_band() -> [f64; 2] {
    RoadSpectrum::default().band_cpm
}

/// `[tracks]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawTracks {
    /// Distance between the wheel tracks, m.
    pub spacing_m: f64,
    /// "isotropic" (default) or "table".
    #[serde(default = "isotropic")]
    pub coherence: String,
    /// With `coherence = "table"`: rows `[wavenumber_cpm, coherency]`.
    pub coherence_table: Option<Vec<[f64; 2]>>,
}

fn isotropic() -> String {
    "isotropic".into()
}

/// `[grid]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawGrid {
    /// First x, m.
    pub start_m: f64,
    /// Length covered, m.
    pub length_m: f64,
    /// Step, m.
    pub step_m: f64,
}

/// `[tyre]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawTyre {
    /// Contact length of the moving-average smoothing, m.
    pub contact_length_m: f64,
}

/// The raw road configuration.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawRoadConfig {
    /// The seed of the `road` random stream.
    pub seed: u64,
    /// The spectrum.
    pub spectrum: RawSpectrum,
    /// The tracks.
    pub tracks: RawTracks,
    /// The grid.
    pub grid: RawGrid,
    /// Tyre-patch smoothing (none when absent).
    pub tyre: Option<RawTyre>,
}

/// A validated road configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadConfig {
    /// The seed.
    pub seed: u64,
    /// The road.
    pub spec: RoadSpec,
    /// The configuration with defaults filled in, as TOML.
    pub resolved_toml: String,
}

impl RoadConfig {
    /// Parses and validates a road configuration file.
    pub fn from_source(src: &SourceFile) -> Result<RoadConfig, ConfigError> {
        let raw: RawRoadConfig = src.parse()?;
        let g_d_n0_m3 = match (&raw.spectrum.class, raw.spectrum.g_d_n0_m3) {
            (Some(class), None) => class
                .parse::<RoadClass>()
                .map_err(|m| src.error_at("spectrum.class", m))?
                .g_d_n0_m3(),
            (None, Some(g)) => g,
            _ => {
                return Err(src.error_at(
                    "spectrum",
                    "expected exactly one of `class` (A-H) and `g_d_n0_m3`",
                ));
            }
        };
        let coherence = match (raw.tracks.coherence.as_str(), &raw.tracks.coherence_table) {
            ("isotropic", None) => TrackCoherence::Isotropic,
            ("table", Some(rows)) => TrackCoherence::Table {
                wavenumber_cpm: rows.iter().map(|r| r[0]).collect(),
                coherency: rows.iter().map(|r| r[1]).collect(),
            },
            ("isotropic", Some(_)) => {
                return Err(src.error_at(
                    "tracks.coherence_table",
                    "a table is given but coherence = \"isotropic\": expected coherence = \"table\"",
                ));
            }
            ("table", None) => {
                return Err(src.error_at(
                    "tracks.coherence",
                    "\"table\" needs `coherence_table = [[n_cpm, rho], ...]`",
                ));
            }
            (other, _) => {
                return Err(src.error_at(
                    "tracks.coherence",
                    format!("unknown coherence \"{other}\": expected \"isotropic\" or \"table\""),
                ));
            }
        };
        let spec = RoadSpec {
            spectrum: RoadSpectrum {
                g_d_n0_m3,
                waviness: raw.spectrum.waviness,
                band_cpm: raw.spectrum.band_cpm,
            },
            coherence,
            track_spacing_m: raw.tracks.spacing_m,
            start_m: raw.grid.start_m,
            length_m: raw.grid.length_m,
            step_m: raw.grid.step_m,
            contact_length_m: raw.tyre.as_ref().map(|t| t.contact_length_m),
        };
        spec.validate().map_err(|e| {
            // Table rows are named tracks.coherence[i][j] by the library: the file calls them
            // tracks.coherence_table[i][j].
            let field = e
                .field()
                .replacen("tracks.coherence[", "tracks.coherence_table[", 1);
            src.error_at(field, e.to_string_message())
        })?;
        let resolved_toml = toml::to_string(&raw).map_err(|e| {
            src.error_at("", format!("cannot write the resolved configuration: {e}"))
        })?;
        Ok(RoadConfig {
            seed: raw.seed,
            spec,
            resolved_toml,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROAD: &str = "seed = 3\n[spectrum]\nclass = \"B\"\n[tracks]\nspacing_m = 2.2\n\
                        [grid]\nstart_m = -60.0\nlength_m = 420.0\nstep_m = 0.02\n";

    fn parse(text: &str) -> Result<RoadConfig, ConfigError> {
        RoadConfig::from_source(&SourceFile::from_text("r.toml", text))
    }

    #[test]
    fn paper_road_resolves_and_round_trips() {
        let cfg = parse(ROAD).unwrap();
        assert_eq!(cfg.spec.spectrum, RoadSpectrum::default());
        assert_eq!(cfg.spec.coherence, TrackCoherence::Isotropic);
        assert_eq!(parse(&cfg.resolved_toml).unwrap().spec, cfg.spec);
    }

    #[test]
    fn bad_road_input_names_the_field() {
        let e = parse(&ROAD.replace("\"B\"", "\"Q\""))
            .unwrap_err()
            .to_string();
        assert!(e.contains("spectrum.class") && e.contains("\"Q\""), "{e}");
        let e = parse(&ROAD.replace("step_m = 0.02", "step_m = 0.1"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("grid.step_m") && e.contains("0.1"), "{e}");
        let e = parse(&ROAD.replace("spacing_m = 2.2", "spacing_m = -1.0"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("tracks.spacing_m") && e.contains("-1"), "{e}");
        let e = parse(&ROAD.replace(
            "spacing_m = 2.2",
            "spacing_m = 2.2\ncoherence = \"table\"\ncoherence_table = [[0.1, 0.5], [0.2, 1.5]]",
        ))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("tracks.coherence_table[1][1]") && e.contains("1.5"),
            "{e}"
        );
        assert!(e.starts_with("r.toml:"), "{e}");
        let e = parse(&ROAD.replace("spacing_m = 2.2", "spacing_m = 2.2\ncoherence = \"iso\""))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("tracks.coherence") && e.contains("\"iso\""),
            "{e}"
        );
        let e = parse(&format!("{ROAD}[tyre]\ncontact_length_m = 0.0\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("tyre.contact_length_m"), "{e}");
    }
}
