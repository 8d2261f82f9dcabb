//! The wind configuration format (TOML; documented field by field in `data/wind/example.toml`):
//! a raw serde form with `deny_unknown_fields`, read through [`crate::config::SourceFile`], then
//! the validated [`WindConfig`]. Every error names the file, line, field, value and what was
//! expected.
//!
//! ```toml
//! seed = 1
//! [time]            # dt_s and one of: steps, duration_s, frequencies (default: the paper's)
//! dt_s = 0.1
//! steps = 16384
//! cutoff_hz = 5.0   # default: Nyquist (steps, duration_s) or 12 Hz (frequencies)
//! [mean_wind]
//! terrain = "II"
//! reference = { height_m = 50.0, speed_mps = 30.0 }   # or basic_speed_mps = 22.86
//! [turbulence]      # optional, defaults: the paper's
//! [coherence]       # optional, defaults: N400
//! [points]
//! line = { start_m = [0.0, 0.0, 50.0], step_m = [10.0, 0.0, 0.0], count = 53 }
//! # or list = [[x, y, z], ...] (z above ground, or with heights_m = [...] above a datum),
//! # or bridge = { file = "wild_bridge.toml", deck_spacing_m = 5.0, structure_spacing_m = 5.0 }
//! ```

use serde::{Deserialize, Serialize};

use super::{
    Davenport, ExcitationError, MeanWind, TerrainCategory, TimeGrid, Turbulence, WindSpec,
};
use crate::config::{ConfigError, SourceFile};
use crate::model::Bridge;
use crate::model::wind_points::{
    DEFAULT_DECK_SPACING_M, DEFAULT_STRUCTURE_SPACING_M, WindResolution,
};

/// The paper's time grid, used when `[time]` gives no length.
const PAPER_DT_S: f64 = 0.002;
const PAPER_FREQUENCIES: usize = 1024;
const PAPER_CUTOFF_HZ: f64 = 12.0;

/// `[time]`.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawTime {
    /// Time step, s (default 0.002, the paper's).
    pub dt_s: Option<f64>,
    /// Number of time steps (the field's period is steps * dt_s).
    pub steps: Option<usize>,
    /// Duration, s, rounded up to whole steps.
    pub duration_s: Option<f64>,
    /// Number of frequencies N_f up to `cutoff_hz` (the paper: 1024 up to 12 Hz).
    pub frequencies: Option<usize>,
    /// Upper cut-off frequency, Hz.
    pub cutoff_hz: Option<f64>,
}

/// `mean_wind.reference`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawReference {
    /// Height, m.
    pub height_m: f64,
    /// Mean speed at that height, m/s.
    pub speed_mps: f64,
}

/// `[mean_wind]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawMeanWind {
    /// EN 1991-1-4 terrain category: "0", "I", "II", "III", "IV".
    pub terrain: String,
    /// Orography factor c_o (default 1).
    #[serde(default = "one")]
    pub orography: f64,
    /// Basic wind speed U_b, m/s (10 m, category II).
    pub basic_speed_mps: Option<f64>,
    /// Or: the mean speed at a reference height.
    pub reference: Option<RawReference>,
}

fn one() -> f64 {
    1.0
}

/// `[coherence]`: Davenport decay constants `[along-wind, across-wind, vertical]` per component.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawCoherence {
    /// u.
    pub u: [f64; 3],
    /// v.
    pub v: [f64; 3],
    /// w.
    pub w: [f64; 3],
}

impl Default for RawCoherence {
    fn default() -> Self {
        let [u, v, w] = Davenport::default().decay;
        RawCoherence { u, v, w }
    }
}

/// `points.line`: `count` points from `start_m` in steps of `step_m`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawLine {
    /// The first point, m.
    pub start_m: [f64; 3],
    /// The step between points, m.
    pub step_m: [f64; 3],
    /// The number of points.
    pub count: usize,
}

/// `points.bridge`: wind points from a bridge file (see [`super::bridge_points`]).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawBridgePoints {
    /// The bridge file, relative to the wind configuration's folder.
    pub file: String,
    /// A flat ground at this elevation in the bridge's z, m: heights above ground are
    /// z - ground_z_m. Default: the bridge file's `[site]` (flat, or its ground profile).
    #[serde(default)]
    pub ground_z_m: Option<f64>,
    /// The largest spacing of the wind points along the deck path, m (default 5).
    #[serde(default = "default_deck_spacing_m")]
    pub deck_spacing_m: f64,
    /// The largest spacing of the wind points along the arch, pier and column chains, m
    /// (default 5; see `model::wind_points::DEFAULT_STRUCTURE_SPACING_M`).
    #[serde(default = "default_structure_spacing_m")]
    pub structure_spacing_m: f64,
}

fn default_deck_spacing_m() -> f64 {
    DEFAULT_DECK_SPACING_M
}

fn default_structure_spacing_m() -> f64 {
    DEFAULT_STRUCTURE_SPACING_M
}

/// `[points]`: exactly one source.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawPoints {
    /// Explicit points `[x, y, z]`, m.
    pub list: Option<Vec<[f64; 3]>>,
    /// With `list`: each point's height above the ground beneath it, m (the profile's height);
    /// then z is above a datum at or below the ground (only separations matter). Default: z.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heights_m: Option<Vec<f64>>,
    /// A line of points.
    pub line: Option<RawLine>,
    /// Points from a bridge file: the deck path and the arch, pier and column nodes.
    pub bridge: Option<RawBridgePoints>,
}

/// The raw wind configuration.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawWindConfig {
    /// The seed of the `wind` random stream.
    pub seed: u64,
    /// The time grid.
    #[serde(default)]
    pub time: RawTime,
    /// The mean wind.
    pub mean_wind: RawMeanWind,
    /// Turbulence parameters.
    #[serde(default)]
    pub turbulence: Turbulence,
    /// Coherence constants.
    #[serde(default)]
    pub coherence: RawCoherence,
    /// The points.
    pub points: RawPoints,
}

/// A validated wind configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct WindConfig {
    /// The seed.
    pub seed: u64,
    /// The field to generate.
    pub spec: WindSpec,
    /// The mean wind profile.
    pub mean_wind: MeanWind,
    /// The configuration with every default filled in, as TOML (reading it back gives the same
    /// field).
    pub resolved_toml: String,
}

impl WindConfig {
    /// Parses and validates a wind configuration whose points are a list or a line (a `bridge`
    /// source is refused: reading the bridge file is the caller's, see
    /// [`WindConfig::from_source_with`]).
    pub fn from_source(src: &SourceFile) -> Result<WindConfig, ConfigError> {
        WindConfig::from_source_with(src, |_| {
            Err(src.error_at(
                "points.bridge.file",
                "bridge files are read by the caller: use WindConfig::from_source_with",
            ))
        })
    }

    /// Parses and validates a wind configuration; `load_bridge` reads the bridge file named by
    /// `points.bridge.file` (as written in the file). The resolved configuration lists the points
    /// (heights above ground), so that it reproduces the field without the bridge file.
    pub fn from_source_with(
        src: &SourceFile,
        load_bridge: impl FnOnce(&str) -> Result<Bridge, ConfigError>,
    ) -> Result<WindConfig, ConfigError> {
        let mut raw: RawWindConfig = src.parse()?;
        let at = |e: ExcitationError| src.error_at(e.field().to_string(), e.to_string_message());
        let grid = resolve_time(&mut raw.time).map_err(at)?;
        let terrain: TerrainCategory = raw
            .mean_wind
            .terrain
            .parse()
            .map_err(|m: String| src.error_at("mean_wind.terrain", m))?;
        let mean_wind = match (&raw.mean_wind.basic_speed_mps, &raw.mean_wind.reference) {
            (Some(ub), None) => MeanWind::new(terrain, raw.mean_wind.orography, *ub, "mean_wind"),
            (None, Some(r)) => MeanWind::from_reference(
                terrain,
                raw.mean_wind.orography,
                r.height_m,
                r.speed_mps,
                "mean_wind",
            ),
            _ => {
                return Err(src.error_at(
                    "mean_wind",
                    "expected exactly one of `basic_speed_mps` and `reference = { height_m, \
                     speed_mps }`",
                ));
            }
        }
        .map_err(at)?;
        let turbulence = raw.turbulence;
        let c = &raw.coherence;
        let coherence = Davenport {
            decay: [c.u, c.v, c.w],
            mean_wind_axis: None,
        };
        let (points, heights, points_field) = resolve_points(src, &raw.points, load_bridge)?;
        if raw.points.bridge.is_some() {
            raw.points = RawPoints {
                list: Some(points.clone()),
                heights_m: heights.clone(),
                ..RawPoints::default()
            };
        }
        let spec =
            WindSpec::from_profile(points, heights, &mean_wind, &turbulence, coherence, grid)
                .map_err(|e| {
                    let field = e.field().to_string();
                    if field.starts_with("heights_m") && points_field == "points.list" {
                        return src.error_at(format!("points.{field}"), e.to_string_message());
                    }
                    match field
                        .strip_prefix("points")
                        .or(field.strip_prefix("heights_m"))
                    {
                        // points[i] -> points.list[i], or points.line for generated points.
                        Some(rest) if points_field == "points.list" => {
                            src.error_at(format!("points.list{rest}"), e.to_string_message())
                        }
                        Some(rest) => src.error_at(
                            points_field.clone(),
                            format!("point {rest}: {}", e.to_string_message()),
                        ),
                        None => at(e),
                    }
                })?;
        let resolved_toml = toml::to_string(&raw).map_err(|e| {
            src.error_at("", format!("cannot write the resolved configuration: {e}"))
        })?;
        Ok(WindConfig {
            seed: raw.seed,
            spec,
            mean_wind,
            resolved_toml,
        })
    }
}

impl ExcitationError {
    /// The message without the field prefix (the configuration error names the field itself).
    pub fn to_string_message(&self) -> String {
        match self {
            ExcitationError::Invalid { message, .. } => message.clone(),
            other => other.to_string(),
        }
    }
}

/// The time grid from `[time]`, filling the paper's defaults into `time`.
fn resolve_time(time: &mut RawTime) -> Result<TimeGrid, ExcitationError> {
    let dt_s = *time.dt_s.get_or_insert(PAPER_DT_S);
    match (time.steps, time.duration_s, time.frequencies) {
        (Some(steps), None, None) => TimeGrid::from_steps(dt_s, steps, time.cutoff_hz, "time"),
        (None, Some(d), None) => TimeGrid::from_duration(dt_s, d, time.cutoff_hz, "time"),
        (None, None, f) => {
            let f = *time
                .frequencies
                .get_or_insert(f.unwrap_or(PAPER_FREQUENCIES));
            let cutoff = *time.cutoff_hz.get_or_insert(PAPER_CUTOFF_HZ);
            TimeGrid::from_frequencies(dt_s, f, cutoff, "time")
        }
        _ => Err(ExcitationError::invalid(
            "time",
            "expected at most one of `steps`, `duration_s` and `frequencies`",
        )),
    }
}

/// The points, their heights above the ground (`None`: their z) and the field path they came
/// from.
type ResolvedPoints = (Vec<[f64; 3]>, Option<Vec<f64>>, String);

fn resolve_points(
    src: &SourceFile,
    points: &RawPoints,
    load_bridge: impl FnOnce(&str) -> Result<Bridge, ConfigError>,
) -> Result<ResolvedPoints, ConfigError> {
    if points.heights_m.is_some() && points.list.is_none() {
        return Err(src.error_at(
            "points.heights_m",
            "heights are given with an explicit `list` only (a line's points are above a flat \
             ground, a bridge's come with their own)",
        ));
    }
    match (&points.list, &points.line, &points.bridge) {
        (Some(list), None, None) => {
            Ok((list.clone(), points.heights_m.clone(), "points.list".into()))
        }
        (None, Some(line), None) => {
            if line.count == 0 {
                return Err(src.error_at(
                    "points.line.count",
                    "0 points: the point set is empty, expected count >= 1",
                ));
            }
            if line.count > 1 && line.step_m == [0.0; 3] {
                return Err(src.error_at(
                    "points.line.step_m",
                    "[0, 0, 0] makes every point coincide: expected a non-zero step",
                ));
            }
            let pts = (0..line.count)
                .map(|i| {
                    let k = i as f64;
                    [
                        line.start_m[0] + k * line.step_m[0],
                        line.start_m[1] + k * line.step_m[1],
                        line.start_m[2] + k * line.step_m[2],
                    ]
                })
                .collect();
            Ok((pts, None, "points.line".into()))
        }
        (None, None, Some(b)) => {
            let bridge = load_bridge(&b.file)?;
            let resolution = WindResolution {
                deck_spacing_m: b.deck_spacing_m,
                structure_spacing_m: Some(b.structure_spacing_m),
            };
            let (pts, heights) =
                super::bridge_points::bridge_points(&bridge, b.ground_z_m, resolution)
                    .map_err(|e| src.error_at(e.field().to_string(), e.to_string_message()))?;
            Ok((pts, Some(heights), "points.bridge".into()))
        }
        _ => Err(src.error_at(
            "points",
            "expected exactly one of `list`, `line` and `bridge`",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINE: &str = "seed = 1\n[time]\ndt_s = 0.1\nsteps = 1024\n[mean_wind]\nterrain = \"II\"\n\
                        reference = { height_m = 50.0, speed_mps = 30.0 }\n[points]\n\
                        line = { start_m = [0.0, 0.0, 50.0], step_m = [10.0, 0.0, 0.0], count = 4 }\n";

    fn parse(text: &str) -> Result<WindConfig, ConfigError> {
        WindConfig::from_source(&SourceFile::from_text("w.toml", text))
    }

    #[test]
    fn a_line_config_resolves_and_round_trips() {
        let cfg = parse(LINE).unwrap();
        assert_eq!(cfg.spec.point_count(), 4);
        assert_eq!(cfg.spec.grid.steps, 1024);
        assert_eq!(cfg.spec.grid.freq_count, 511);
        assert!((cfg.spec.mean_speed_mps[3] - 30.0).abs() < 1e-12);
        let again = parse(&cfg.resolved_toml).unwrap();
        assert_eq!(again.spec, cfg.spec);
    }

    #[test]
    fn paper_defaults_for_the_time_grid() {
        let text = LINE.replace("dt_s = 0.1\nsteps = 1024\n", "");
        let cfg = parse(&text).unwrap();
        assert_eq!(cfg.spec.grid, TimeGrid::default());
        assert!(cfg.resolved_toml.contains("frequencies = 1024"));
    }

    fn err(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    #[test]
    fn bad_input_names_the_field_and_value() {
        let e = err(&LINE.replace("\"II\"", "\"V\""));
        assert!(
            e.contains("mean_wind.terrain") && e.contains("\"V\""),
            "{e}"
        );
        let e = err(&LINE.replace("speed_mps = 30.0", "speed_mps = -5.0"));
        assert!(
            e.contains("mean_wind.reference.speed_mps") && e.contains("-5"),
            "{e}"
        );
        let e = err(&LINE.replace("speed_mps = 30.0", "speed_mps = 0.0"));
        assert!(e.contains("mean_wind.reference.speed_mps"), "{e}");
        let e = err(&LINE.replace("steps = 1024", "steps = 1024\ncutoff_hz = 8.0"));
        assert!(e.contains("time.cutoff_hz") && e.contains("Nyquist"), "{e}");
        let e = err(&LINE.replace("count = 4", "count = 0"));
        assert!(
            e.contains("points.line.count") && e.contains("empty"),
            "{e}"
        );
        let e = err(&LINE.replace("[0.0, 0.0, 50.0], step", "[0.0, 0.0, -2.0], step"));
        assert!(
            e.contains("points.line") && e.contains("above ground"),
            "{e}"
        );
        let e = err(&format!("{LINE}[turbulence]\nlength_scale_u_m = 0.0\n"));
        assert!(
            e.contains("turbulence.length_scale_u_m") && e.contains('0'),
            "{e}"
        );
        let e = err(&format!("{LINE}[turbulence]\nlength_ratio_v = -0.25\n"));
        assert!(
            e.contains("turbulence.length_ratio_v") && e.contains("-0.25"),
            "{e}"
        );
        let list = LINE.replace(
            "line = { start_m = [0.0, 0.0, 50.0], step_m = [10.0, 0.0, 0.0], count = 4 }",
            "list = [[0.0, 0.0, 50.0], [10.0, 0.0, 50.0], [0.0, 0.0, 50.0]]",
        );
        let e = err(&list);
        assert!(
            e.contains("points.list[2]") && e.contains("coincides"),
            "{e}"
        );
        assert!(e.starts_with("w.toml:"), "{e}");
        let e = err(&list.replace("[0.0, 0.0, 50.0]]", "[5.0, 0.0, 0.0]]"));
        assert!(
            e.contains("points.list[2]") && e.contains("above ground"),
            "{e}"
        );
        let e = err(&list.replace(
            "list = [[0.0, 0.0, 50.0], [10.0, 0.0, 50.0], [0.0, 0.0, 50.0]]",
            "list = []",
        ));
        assert!(e.contains("points") && e.contains("empty"), "{e}");
        let e = err(&list.replace(
            "list = [[0.0, 0.0, 50.0], [10.0, 0.0, 50.0], [0.0, 0.0, 50.0]]",
            "bridge = { file = \"wild.toml\", ground_z_m = 0.0 }",
        ));
        assert!(
            e.contains("points.bridge.file") && e.contains("caller"),
            "{e}"
        );
        let e = err(&LINE.replace("seed = 1", "seed = 1\nsead = 2"));
        assert!(e.contains("sead"), "{e}");
        let e = err(&LINE.replace("steps = 1024", "steps = 1024\nduration_s = 10.0"));
        assert!(e.contains("`time`"), "{e}");
    }
}
