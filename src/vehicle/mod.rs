//! The 11-DOF truck (paper, "The vehicle"; ../shared/reference/truck-and-road.md): the vehicle
//! file, the validated truck, its matrices and tyre contact map, the static equilibrium and the
//! quasi-static wind loads.
//!
//! - [`input`]: the raw TOML form (serde, unknown fields are errors; data/vehicles/FORMAT.md);
//! - [`truck`]: validation ([`Truck`]);
//! - [`matrices`]: M, C, K, the contact map, gravity, static equilibrium, modes ([`TruckModel`]);
//! - [`aero`]: relative wind, coefficient table, wind loads ([`WindLoads`]).
//!
//! DOF order ([`dof`]): body vertical z_c, lateral y_c, roll, pitch, yaw; wheel-body verticals
//! rear right, rear left, front right, front left; rear and front axle laterals. Wheel order
//! everywhere: rear right, rear left, front right, front left ([`WHEELS`]). No IO here.

pub mod aero;
pub mod coefficients;
pub mod dofs;
pub mod input;
pub mod matrices;
pub mod truck;

pub use aero::{RelativeWind, WindLoads};
pub use coefficients::{CoefficientTable, Coefficients};
pub use dofs::{CONTACT_COUNT, DOF_COUNT, WHEELS, Wheel, dof, load_transfer_ratio};
pub use matrices::{ContactMap, NoStaticEquilibrium, StaticEquilibrium, TruckModel, UnstableTruck};
pub use truck::Truck;
