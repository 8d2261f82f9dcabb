//! The validated truck: every quantity checked (finite, positive where it must be), the
//! coefficient table checked (psi = 0 first, strictly increasing, odd coefficients zero at 0,
//! reaching 90 degrees); errors name the file, line, field, value and what was expected.

use serde::Serialize;

use super::coefficients::CoefficientTable;
use super::input::{RawAxle, RawSpringDamper, RawVehicle};
use crate::config::{ConfigError, SourceFile};

/// A linear spring-dashpot pair per wheel, vertical and lateral.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpringDamper {
    pub vertical_stiffness_npm: f64,
    pub lateral_stiffness_npm: f64,
    pub vertical_damping_nspm: f64,
    pub lateral_damping_nspm: f64,
}

/// One axle set.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Axle {
    /// Distance from the body's centre of gravity, m (positive).
    pub distance_from_cg_m: f64,
    /// Mass of each of the two wheel bodies, kg.
    pub wheel_body_mass_kg: f64,
    pub suspension: SpringDamper,
    pub tyre: SpringDamper,
}

/// The car body.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Body {
    pub mass_kg: f64,
    pub roll_inertia_kgm2: f64,
    pub pitch_inertia_kgm2: f64,
    pub yaw_inertia_kgm2: f64,
}

/// Lateral and vertical dimensions (see data/vehicles/FORMAT.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Geometry {
    pub half_track_m: f64,
    pub half_suspension_spacing_m: f64,
    pub cg_height_above_axles_m: f64,
    pub axle_height_m: f64,
}

impl Geometry {
    /// Height of the body's centre of gravity above the road, m.
    pub fn cg_height_above_road_m(&self) -> f64 {
        self.cg_height_above_axles_m + self.axle_height_m
    }
}

/// Aerodynamic data of the truck.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Aerodynamics {
    pub reference_area_m2: f64,
    pub reference_height_m: f64,
    pub moment_reference_x_m: f64,
    /// The length of the moving average of the wind along the truck, centred on the moment
    /// reference point, m (0: the point value); see [`super::aero`].
    pub wind_averaging_length_m: f64,
    pub representative: bool,
    pub note: Option<String>,
    pub coefficients: CoefficientTable,
}

/// A truck of the 11-DOF topology, validated.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Truck {
    pub name: String,
    /// The class label of the tables: the file's `class`, else its stem (`high_sided_truck`).
    pub class: String,
    pub source: Option<String>,
    pub body: Body,
    pub rear_axle: Axle,
    pub front_axle: Axle,
    pub geometry: Geometry,
    /// The driver's seat relative to the centre of gravity (x forward, y left, z up), m.
    pub driver_seat_m: [f64; 3],
    pub aerodynamics: Aerodynamics,
}

/// What a number must be.
#[derive(Clone, Copy)]
enum Expect {
    Positive,
    NonNegative,
    Finite,
}

impl Truck {
    /// Reads and validates a vehicle file.
    pub fn from_source(source: &SourceFile) -> Result<Truck, ConfigError> {
        let raw: RawVehicle = source.parse()?;
        Truck::from_raw(raw, source)
    }

    /// Validates a raw description; errors are located in `source`.
    pub fn from_raw(raw: RawVehicle, source: &SourceFile) -> Result<Truck, ConfigError> {
        let check = |field: &str, value: f64, expect: Expect| -> Result<f64, ConfigError> {
            let (ok, what) = match expect {
                Expect::Positive => (value.is_finite() && value > 0.0, "a finite number > 0"),
                Expect::NonNegative => (value.is_finite() && value >= 0.0, "a finite number >= 0"),
                Expect::Finite => (value.is_finite(), "a finite number"),
            };
            if ok {
                Ok(value)
            } else {
                Err(source.error_at(
                    field,
                    format!("value {value} is not allowed: expected {what}"),
                ))
            }
        };
        use Expect::*;
        let b = &raw.body;
        let body = Body {
            mass_kg: check("body.mass_kg", b.mass_kg, Positive)?,
            roll_inertia_kgm2: check("body.roll_inertia_kgm2", b.roll_inertia_kgm2, Positive)?,
            pitch_inertia_kgm2: check("body.pitch_inertia_kgm2", b.pitch_inertia_kgm2, Positive)?,
            yaw_inertia_kgm2: check("body.yaw_inertia_kgm2", b.yaw_inertia_kgm2, Positive)?,
        };
        let spring = |path: &str, s: &RawSpringDamper| -> Result<SpringDamper, ConfigError> {
            Ok(SpringDamper {
                vertical_stiffness_npm: check(
                    &format!("{path}.vertical_stiffness_npm"),
                    s.vertical_stiffness_npm,
                    Positive,
                )?,
                lateral_stiffness_npm: check(
                    &format!("{path}.lateral_stiffness_npm"),
                    s.lateral_stiffness_npm,
                    Positive,
                )?,
                vertical_damping_nspm: check(
                    &format!("{path}.vertical_damping_nspm"),
                    s.vertical_damping_nspm,
                    NonNegative,
                )?,
                lateral_damping_nspm: check(
                    &format!("{path}.lateral_damping_nspm"),
                    s.lateral_damping_nspm,
                    NonNegative,
                )?,
            })
        };
        let axle = |path: &str, a: &RawAxle| -> Result<Axle, ConfigError> {
            Ok(Axle {
                distance_from_cg_m: check(
                    &format!("{path}.distance_from_cg_m"),
                    a.distance_from_cg_m,
                    Positive,
                )?,
                wheel_body_mass_kg: check(
                    &format!("{path}.wheel_body_mass_kg"),
                    a.wheel_body_mass_kg,
                    Positive,
                )?,
                suspension: spring(&format!("{path}.suspension"), &a.suspension)?,
                tyre: spring(&format!("{path}.tyre"), &a.tyre)?,
            })
        };
        let rear_axle = axle("rear_axle", &raw.rear_axle)?;
        let front_axle = axle("front_axle", &raw.front_axle)?;
        let g = &raw.geometry;
        let geometry = Geometry {
            half_track_m: check("geometry.half_track_m", g.half_track_m, Positive)?,
            half_suspension_spacing_m: check(
                "geometry.half_suspension_spacing_m",
                g.half_suspension_spacing_m,
                Positive,
            )?,
            cg_height_above_axles_m: check(
                "geometry.cg_height_above_axles_m",
                g.cg_height_above_axles_m,
                NonNegative,
            )?,
            axle_height_m: check("geometry.axle_height_m", g.axle_height_m, NonNegative)?,
        };
        let s = &raw.driver_seat;
        let driver_seat_m = [
            check("driver_seat.x_m", s.x_m, Finite)?,
            check("driver_seat.y_m", s.y_m, Finite)?,
            check("driver_seat.z_m", s.z_m, Finite)?,
        ];
        let a = &raw.aerodynamics;
        let coefficients =
            CoefficientTable::from_raw(&a.coefficients).map_err(|(field, message)| {
                source.error_at(format!("aerodynamics.coefficients.{field}"), message)
            })?;
        let aerodynamics = Aerodynamics {
            reference_area_m2: check(
                "aerodynamics.reference_area_m2",
                a.reference_area_m2,
                Positive,
            )?,
            reference_height_m: check(
                "aerodynamics.reference_height_m",
                a.reference_height_m,
                Positive,
            )?,
            moment_reference_x_m: check(
                "aerodynamics.moment_reference_x_m",
                a.moment_reference_x_m,
                Finite,
            )?,
            wind_averaging_length_m: match a.wind_averaging_length_m {
                Some(length) => check("aerodynamics.wind_averaging_length_m", length, NonNegative)?,
                None => rear_axle.distance_from_cg_m + front_axle.distance_from_cg_m,
            },
            representative: a.representative,
            note: a.note.clone(),
            coefficients,
        };
        let class = match raw.class {
            Some(c) => {
                if c.is_empty()
                    || !c
                        .chars()
                        .all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-')
                {
                    return Err(source.error_at(
                        "class",
                        format!(
                            "`{c}`: expected a non-empty label of letters, digits, `_` and `-`"
                        ),
                    ));
                }
                c
            }
            None => std::path::Path::new(&source.path)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .filter(|s| !s.is_empty())
                .unwrap_or_else(|| "vehicle".into()),
        };
        Ok(Truck {
            name: raw.name,
            class,
            source: raw.source,
            body,
            rear_axle,
            front_axle,
            geometry,
            driver_seat_m,
            aerodynamics,
        })
    }

    /// Total mass (body and the four wheel bodies), kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.body.mass_kg
            + 2.0 * (self.rear_axle.wheel_body_mass_kg + self.front_axle.wheel_body_mass_kg)
    }

    /// The two axles, rear first (the wheel order of [`super::WHEELS`]).
    pub fn axles(&self) -> [&Axle; 2] {
        [&self.rear_axle, &self.front_axle]
    }

    /// Longitudinal position of an axle relative to the centre of gravity (rear negative), m.
    pub fn axle_x_m(&self, axle: usize) -> f64 {
        match axle {
            0 => -self.rear_axle.distance_from_cg_m,
            _ => self.front_axle.distance_from_cg_m,
        }
    }
}
