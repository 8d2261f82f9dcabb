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
//!
//! # Design
//!
//! Moved from ARCHITECTURE.md, which is now a map.
//!
//! ## src/vehicle: the 11-DOF truck
//!
//! - `input.rs` raw TOML (deny_unknown_fields), `truck.rs` validated `Truck` (every field checked,
//!   errors located by `SourceFile::error_at`), format in `data/vehicles/FORMAT.md`, Table 3 in
//!   `data/vehicles/high_sided_truck.toml` with the geometry reading and the assumptions in the file
//!   (axle height 0.5 m, seat on the centre line at CG height, representative coefficient table).
//! - Frames: x forward (travel, along the deck), y left = leeward (the mean wind blows towards +y), z
//!   up, rotations right-handed. DOFs (`vehicle::dof`): body z, y, roll, pitch, yaw; wheel-body
//!   verticals rr, rl, fr, fl; rear and front axle laterals. Wheel order everywhere rr, rl, fr, fl.
//! - Model (`matrices.rs`, `TruckModel::new(&truck, g)`): each axle set is a rigid beam carrying its
//!   two wheel bodies at +-b1 (the paper's rigid connection): vertical suspensions at +-b2 between the
//!   body and the beam, lateral suspensions at the axle level (h2 below the CG), vertical tyres under
//!   the wheel bodies, lateral tyres at the road (lever = axle height, so the overturning moment of
//!   the lateral tyre forces reaches the vertical tyre loads and the steady LTR is the moment balance
//!   about the road). M diagonal; K = sum k b b^T plus the gravity geometric stiffness (the
//!   preloaded vertical springs: -m_c g h2 on the body roll, the body carried at the axle level, its
//!   roll axis; -W_a r_a on each axle beam's roll, the axle load carried at the road; a rigid roll
//!   about the road gets -sum m g h; not modelled: the vertical loads' shift over the contact
//!   patches under lateral tyre deflection); `elastic_stiffness` is K without it. C from the
//!   dashpots. `TruckModel::new` fails (`UnstableTruck`) when K is not positive definite.
//! - Contact (`ContactMap`): S (8 x 11: 4 vertical then 4 lateral tyre springs), K_t, C_t diagonal,
//!   contact points relative to the CG. Road force on the tyres f = K_t (w - S x) + C_t (w' - S x')
//!   (`forces`), generalised force S^T K_t w + S^T C_t w' (`generalized_forces`); the vehicle equation
//!   M x'' + C x' + K x = gravity + wind + S^T (K_t w + C_t w'). Coupled: w = N q + r (deck + roughness)
//!   gives the symmetric blocks [K, -S^T K_t N; -N^T K_t S, K_b + N^T K_t N] (same for C); the
//!   convective terms go into w'.
//! - `ContactMap::coupling_stiffness()` / `coupling_damping()`: S^T K_t, S^T C_t (11 x 8), the
//!   vehicle-contact blocks.
//! - `static_equilibrium()` (gravity on a rigid flat road, the initial state; displacements from the
//!   unloaded springs, so tyre forces are K_t (w - S x) with no offset and a tensile value means
//!   lift-off), `static_response(load)`, `natural_modes()`, `seat_motion(x)` (seat vertical and
//!   lateral from any DOF vector), `vehicle::load_transfer_ratio(vertical, axle)`.
//! - Wind (`aero.rs`): `RelativeWind::new(V, [w_x, w_y, w_z])` (eq. 7-8; paper's names: w_y = U + u,
//!   w_x = -v; w_z does not enter), `WindLoads::new(&truck, rel, rho)` (six loads from the table, linear
//!   interpolation, C_S, C_R, C_Y odd), `generalized_forces` on the body DOFs about the road-level
//!   reference point (drag balanced by traction: enters only through M_P). Air density:
//!   `units::STANDARD_AIR_DENSITY_KGPM3`. The air velocity on the truck is the moving average of
//!   the deck wind over `aerodynamics.wind_averaging_length_m` (default the wheelbase; 0 = the
//!   point value), centred on the moment reference point: `LineInterpolator::mean_weights` (exact
//!   mean of the piecewise-linear line, gain sinc(k L / 2) for a gust of wavenumber k); Baker's
//!   (1991) first-order admittance is recalled, not verified, so the simplest form is used.
//!
//! Tests (`tests/vehicle_truck.rs`, `tests/vehicle_errors.rs`, hand solutions in
//! `tests/truck_hand/mod.rs`): tyre forces = static axle loads by the lever rule (1e-10); zero
//! initial acceleration and no drift over 2 s; a static lateral load: body roll and per-axle LTR =
//! the free-body solution with the gravity moment (1e-10; whole-truck LTR 10.6 % above the rigid
//! block's F H / (b1 W)); steady crosswind: whole-truck LTR = (M_R + gravity moment) / (b1 (W - F_L))
//! and per-axle LTR, lateral and vertical sums by hand (1e-10; the gravity moment is 11 % of M_R at
//! a 25 m/s deck wind and 120 km/h), the same reached dynamically after 60 s (1e-6); all 11
//! frequencies = the hand-written symmetric (4 DOF) and antisymmetric (7 DOF, with the gravity
//! terms) models (1e-9); a truck too tall for its roll stiffness is an error;
//! `tests/truck_wind_averaging.rs`: the moving average of a sinusoidal gust = sinc(k L / 2) within
//! the interpolation bound k^2 ds^2 / 8, trapezoid hand values on coarse stations; bounce below and within 3 % of a two-trial-shape Ritz estimate
//! (1.83 Hz); the 3 lowest antisymmetric frequencies below those of the body with the axles held
//! (interlacing); table interpolation and symmetry; bad input (negative or NaN mass, missing
//! coefficient column, short column, psi not starting at 0, not increasing, not reaching 90 deg, odd
//! coefficient non-zero at 0, unknown field, wrong type) named with file:line:column; the
//! suspensions alone (K - S^T K_t S) do not resist any rigid motion of the whole truck (heave,
//! lateral, pitch, yaw, roll about the road line): the axle-beam kinematics are consistent.
//!
//! The fleet (`data/vehicles/`, issue 13 part 1): `high_sided_truck.toml` (the paper's, loaded),
//! `high_sided_truck_empty.toml` (the same chassis, springs, tyres and box without a 2000 kg payload),
//! `box_van.toml`, `coach.toml`, `passenger_car.toml`, all the same 11-DOF topology and the same
//! loader. Every value not from Table 3 is representative, with its reasoning in the file (no
//! published table of this model's parameters for the other classes was found); every aerodynamic
//! table is representative (Baker's curves are figures only). `tests/fleet.rs`, per file, from the
//! file's numbers read as plain TOML: lever-rule axle loads (1e-10), the whole-vehicle steady LTR by
//! the moment balance at three wind / speed pairs (1e-10), the empty truck more sensitive than the
//! loaded one and the car the least; and per class the hand sanity figures (static tyre deflection,
//! quarter-car bounce and wheel hop, body roll on the suspensions with gravity, static stability
//! factor) within bands whose sources are in the test's doc (applied to van, coach, car; the two
//! trucks keep Table 3's soft tyres and heavy wheel bodies, 61.5 mm front tyre deflection and 5 Hz
//! hop, and get only the loose bands). Steady whole-vehicle LTR = 1 at 120 km/h (hand): empty truck
//! 19.4 m/s, loaded truck 24.6, van 31.6, coach 46.0, car 54.7 m/s of deck wind.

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
