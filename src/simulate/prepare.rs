//! From a [`RunConfig`] to the models of one run: the bridge (FE model, deck line, aerodynamics,
//! static wind deflection), the truck, the wind field and the road. Every error names the field
//! of the run configuration (or of the embedded bridge or vehicle file) it comes from.

use std::sync::Arc;
use std::time::Instant;

use crate::aero::BridgeAero;
use crate::config::{ConfigError, SourceFile};
use crate::excitation::bridge_points::field_points;
use crate::excitation::road_config::{RawGrid, RawRoadConfig, RawTracks, RoadConfig};
use crate::excitation::wind_config::{RawMeanWind, RawPoints, RawWindConfig, WindConfig};
use crate::excitation::{LineInterpolator, RoadProfile, WindField, road, veers};
use crate::model::wind_points::WindPoint;
use crate::model::wind_points::WindResolution;
use crate::model::{self, Bridge, FeModel};
use crate::progress::{PhaseSeconds, lap_s};
use crate::units;
use crate::vehicle::{Truck, TruckModel};

use super::SimulateError;
use super::cache::ProcessCache;
use super::contact::DeckLine;
use super::run_config::{RoadSettings, RunConfig, WindSettings};

/// The wind of a run (absent for a no-wind run).
pub struct RunWind {
    pub field: Arc<WindField>,
    /// The field's points (the bridge's wind points).
    pub points: Vec<WindPoint>,
    /// The deck points along x, for the vehicle.
    pub deck_line: LineInterpolator,
    pub aero: BridgeAero,
    /// `WindSettings::mean_wind_axis`: the skewed mean wind's unit vector, `None` when normal.
    pub mean_wind_axis: Option<[f64; 2]>,
    /// The static wind deflection of the bridge under F_s, reduced DOFs.
    pub static_deflection: Vec<f64>,
    /// The resolved wind configuration (TOML).
    pub resolved_toml: String,
}

/// Everything a run is made of.
pub struct RunModel {
    pub bridge: Bridge,
    pub model: FeModel,
    pub deck: DeckLine,
    pub truck: Truck,
    pub truck_model: TruckModel,
    /// The lane's offset from the deck axis, m (+y).
    pub lane_offset_m: f64,
    pub wind: Option<RunWind>,
    /// The road under the two tracks (track 0 = left/leeward wheels, track 1 = right); `None`
    /// for a smooth road.
    pub road: Option<RoadProfile>,
    pub vehicle_speed_mps: f64,
    /// `simulation.direction`: +1 eastbound (the vehicle's x along the bridge's), -1 westbound.
    pub travel_sign: f64,
}

/// A run configuration error at `field` (a path in the run configuration).
pub fn config_error(field: impl Into<String>, message: impl Into<String>) -> SimulateError {
    SimulateError::Config(ConfigError::Field {
        path: "run configuration".into(),
        location: None,
        field: field.into(),
        message: message.into(),
    })
}

/// Re-labels an error of a generated sub-configuration (wind, road) with its path in the run
/// configuration.
fn within(prefix: &str, error: ConfigError) -> SimulateError {
    match error {
        ConfigError::Field { field, message, .. } => {
            let field = if field.is_empty() {
                prefix.to_string()
            } else {
                format!("{prefix}.{field}")
            };
            config_error(field, message)
        }
        other => SimulateError::Config(other),
    }
}

impl RunModel {
    /// Builds and validates everything; nothing is integrated yet.
    pub fn new(config: &RunConfig) -> Result<RunModel, SimulateError> {
        Self::timed(config, &mut PhaseSeconds::default())
    }

    /// [`RunModel::new`], adding the time of each phase to `phases` (bridge setup, road, wind
    /// field).
    pub fn timed(config: &RunConfig, phases: &mut PhaseSeconds) -> Result<RunModel, SimulateError> {
        let mut clock = Instant::now();
        let sim = &config.simulation;
        let parked = sim.duration_s.is_some();
        if !(config.vehicle_speed_kmh.is_finite()
            && (config.vehicle_speed_kmh > 0.0 || parked && config.vehicle_speed_kmh == 0.0))
        {
            return Err(config_error(
                "vehicle_speed_kmh",
                format!(
                    "{} km/h: expected a positive speed (or 0, a parked vehicle, with simulation.duration_s)",
                    config.vehicle_speed_kmh
                ),
            ));
        }
        if parked && config.vehicle_speed_kmh != 0.0 {
            return Err(config_error(
                "simulation.duration_s",
                format!(
                    "{} s with a vehicle at {} km/h: a duration is for a parked vehicle (vehicle_speed_kmh = 0); a crossing lasts until the vehicle leaves the road",
                    sim.duration_s.unwrap_or_default(),
                    config.vehicle_speed_kmh
                ),
            ));
        }
        if !(config.basic_wind_speed_mps.is_finite() && config.basic_wind_speed_mps >= 0.0) {
            return Err(config_error(
                "basic_wind_speed_mps",
                format!(
                    "{} m/s: expected 0 (no wind) or a positive speed",
                    config.basic_wind_speed_mps
                ),
            ));
        }
        sim.validate()
            .map_err(|p| config_error(format!("simulation.{}", p.field), p.message))?;
        let bridge = Bridge::from_source(&config.bridge.source())?;
        let model = model::assemble(&bridge);
        let deck = DeckLine::new(&bridge).map_err(|m| config_error("bridge.text", m))?;
        let lanes = &bridge
            .deck
            .as_ref()
            .expect("DeckLine checked the deck")
            .lanes;
        let lane_offset_m = lanes
            .iter()
            .find(|l| l.name == sim.lane)
            .map(|l| l.offset_m)
            .ok_or_else(|| {
                config_error(
                    "simulation.lane",
                    format!(
                        "`{}` is not a lane of the bridge: expected one of {}",
                        sim.lane,
                        lanes
                            .iter()
                            .map(|l| format!("`{}`", l.name))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?;
        let truck = Truck::from_source(&config.vehicle.source())?;
        let truck_model =
            TruckModel::with_gravity_moment(&truck, sim.gravity_mps2, sim.vehicle_gravity_moment)
                .map_err(|e| config_error("vehicle.text", e.to_string()))?;
        let vehicle_speed_mps = units::kmh_to_mps(config.vehicle_speed_kmh);
        phases.bridge_setup += lap_s(&mut clock);
        let road = road_profile(config, &bridge, &truck_model);
        phases.road += lap_s(&mut clock);
        let road = road?;
        let wind = if config.is_no_wind() {
            None
        } else {
            Some(run_wind(config, &bridge, &model, phases)?)
        };
        Ok(RunModel {
            bridge,
            model,
            deck,
            truck,
            truck_model,
            lane_offset_m,
            wind,
            road,
            vehicle_speed_mps,
            travel_sign: sim.direction.sign(),
        })
    }

    /// The approach platforms' outer ends: (west start, east end) of the road, m.
    pub fn road_range_m(&self) -> (f64, f64) {
        road_range_m(&self.bridge)
    }
}

fn road_range_m(bridge: &Bridge) -> (f64, f64) {
    let deck = bridge
        .deck
        .as_ref()
        .expect("validated: the bridge has a deck");
    let xs: Vec<f64> = deck.path.iter().map(|n| bridge.nodes[*n].x_m).collect();
    (
        xs[0] - deck.approach_west_length_m,
        xs[xs.len() - 1] + deck.approach_east_length_m,
    )
}

fn road_profile(
    config: &RunConfig,
    bridge: &Bridge,
    truck: &TruckModel,
) -> Result<Option<RoadProfile>, SimulateError> {
    let settings = &config.road;
    if !settings.rough {
        return Ok(None);
    }
    let (start, end) = road_range_m(bridge);
    let points = &truck.contact.points_m;
    let spacing = (points[1][1] - points[0][1]).abs();
    let margin = 1.0;
    let road_config = road_config(
        settings,
        config.seed,
        spacing,
        (start - margin, end - start + 2.0 * margin),
    )?;
    let profile = road::generate(&road_config.spec, config.seed)
        .map_err(|e| config_error(format!("road.{}", e.field()), e.to_string_message()))?;
    Ok(Some(profile))
}

/// The road generator's configuration of `[road]` for tracks `track_spacing_m` apart over
/// `(start_m, length_m)` of road (from the vehicle and the bridge).
fn road_config(
    settings: &RoadSettings,
    seed: u64,
    track_spacing_m: f64,
    (start_m, length_m): (f64, f64),
) -> Result<RoadConfig, SimulateError> {
    let raw = RawRoadConfig {
        seed,
        spectrum: settings.spectrum.clone(),
        tracks: RawTracks {
            spacing_m: track_spacing_m,
            coherence: settings.coherence.clone(),
            coherence_table: settings.coherence_table.clone(),
        },
        grid: RawGrid {
            start_m,
            length_m,
            step_m: settings.step_m,
        },
        tyre: settings.tyre.clone(),
    };
    let text = toml::to_string(&raw).expect("plain data serialises");
    RoadConfig::from_source(&SourceFile::from_text("road", text)).map_err(|e| within("road", e))
}

/// The wind generator's configuration of `[wind]` at `basic_speed_mps` on points at
/// `positions` with `heights_m` above the ground (from the bridge), as TOML text and parsed.
fn wind_config(
    w: &WindSettings,
    seed: u64,
    basic_speed_mps: f64,
    (positions, heights_m): (Vec<[f64; 3]>, Vec<f64>),
) -> Result<(String, WindConfig), SimulateError> {
    for (field, spacing) in [
        ("wind.deck_spacing_m", w.deck_spacing_m),
        ("wind.structure_spacing_m", w.structure_spacing_m),
    ] {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(config_error(
                field,
                format!("{spacing}: expected a positive spacing, m"),
            ));
        }
    }
    if !(w.air_density_kgpm3.is_finite() && w.air_density_kgpm3 > 0.0) {
        return Err(config_error(
            "wind.air_density_kgpm3",
            format!(
                "{}: expected a positive density, kg/m3",
                w.air_density_kgpm3
            ),
        ));
    }
    let raw = RawWindConfig {
        seed,
        time: w.time.clone(),
        mean_wind: RawMeanWind {
            terrain: w.terrain.clone(),
            orography: w.orography,
            basic_speed_mps: Some(basic_speed_mps),
            reference: None,
        },
        turbulence: w.turbulence,
        coherence: w.coherence.clone(),
        points: RawPoints {
            list: Some(positions),
            heights_m: Some(heights_m),
            ..RawPoints::default()
        },
    };
    let text = toml::to_string(&raw).expect("plain data serialises");
    let config = WindConfig::from_source(&SourceFile::from_text("wind", text.clone()))
        .map_err(|e| within("wind", e))?;
    Ok((text, config))
}

/// Every check of `[wind]` and `[road]` that needs neither the bridge nor the vehicle (the
/// generators' own checks, on stand-in points, tracks and a stand-in basic wind speed), so
/// that a sweep refuses a bad value when it plans instead of failing every run that has it.
pub fn validate_wind_and_road(
    wind: &WindSettings,
    road: &RoadSettings,
) -> Result<(), SimulateError> {
    wind_config(wind, 0, 20.0, (vec![[0.0, 0.0, 10.0]], vec![10.0]))?;
    if road.rough {
        road_config(road, 0, 2.0, (0.0, 100.0))?;
    }
    Ok(())
}

/// The wind field of a wind configuration text, generated once per process while it is in use:
/// the runs of a sweep that differ only in the vehicle (speed, lane) share their wind field (same
/// seed, basic wind speed and points), and the pipeline runs them one after another. The same
/// numbers as generating it again.
fn cached_field(
    wind_toml: &str,
    generate: impl FnOnce() -> Result<WindField, SimulateError>,
) -> Result<Arc<WindField>, SimulateError> {
    /// A field is ~20 MB (100 points x 3 x 8575 steps): keep a few.
    static CACHE: ProcessCache<String, WindField> = ProcessCache::new(4);
    CACHE.get_or_build(crate::log::run::sha256_hex(wind_toml.as_bytes()), generate)
}

/// The field of `wind.turbulent = false`: the mean speeds of the spec, every fluctuation zero.
fn mean_wind_only(spec: &veers::WindSpec) -> WindField {
    let values = spec.points_m.len() * spec.grid.steps;
    WindField {
        grid: spec.grid,
        points_m: spec.points_m.clone(),
        mean_speed_mps: spec.mean_speed_mps.clone(),
        fluctuation_mps: std::array::from_fn(|_| vec![0.0; values]),
        fallbacks: Vec::new(),
    }
}

fn run_wind(
    config: &RunConfig,
    bridge: &Bridge,
    model: &FeModel,
    phases: &mut PhaseSeconds,
) -> Result<RunWind, SimulateError> {
    let mut clock = Instant::now();
    let w = &config.wind;
    let ground = w.exposure.ground(&bridge.ground);
    let points = bridge.wind_points_with(
        &ground,
        WindResolution {
            deck_spacing_m: w.deck_spacing_m,
            structure_spacing_m: Some(w.structure_spacing_m),
        },
    );
    let (text, mut wind_config) = wind_config(
        w,
        config.seed,
        config.basic_wind_speed_mps,
        field_points(&points, &ground),
    )?;
    let axis = w.mean_wind_axis();
    wind_config.spec.coherence.mean_wind_axis = axis;
    // The cache key: the field's configuration, with a skewed direction.
    let key = match axis {
        None => text.clone(),
        Some(_) => format!("{text}\ndirection_deg = {}\n", w.direction_deg),
    };
    phases.bridge_setup += lap_s(&mut clock);
    let field = if w.turbulent {
        cached_field(&key, || {
            veers::generate(&wind_config.spec, config.seed)
                .map_err(|e| config_error(format!("wind.{}", e.field()), e.to_string_message()))
        })
    } else {
        Ok(Arc::new(mean_wind_only(&wind_config.spec)))
    };
    phases.wind_field += lap_s(&mut clock);
    let field = field?;
    let deck_stations: Vec<(f64, usize)> = points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.group == model::bridge::MemberGroup::Deck)
        .map(|(i, p)| (p.x_m, i))
        .collect();
    let deck_line = LineInterpolator::new(deck_stations, "wind points on the deck")
        .map_err(|e| config_error("bridge.text", e.to_string_message()))?;
    // The cosine rule: the bridge is loaded by the mean wind's component normal to the deck.
    let normal_speed_mps: Vec<f64> = match axis {
        None => field.mean_speed_mps.clone(),
        Some([_, across]) => field.mean_speed_mps.iter().map(|u| u * across).collect(),
    };
    let aero = BridgeAero::new(
        bridge,
        model,
        &points,
        &normal_speed_mps,
        w.air_density_kgpm3,
    )
    .map_err(|e| config_error("bridge.text", e.to_string()))?;
    let static_deflection = model::modal::static_solve(model, aero.static_force())
        .map_err(|e| config_error("bridge.text", e.to_string()))?;
    phases.bridge_setup += lap_s(&mut clock);
    Ok(RunWind {
        field,
        points,
        deck_line,
        aero,
        mean_wind_axis: axis,
        static_deflection,
        resolved_toml: wind_config.resolved_toml,
    })
}
