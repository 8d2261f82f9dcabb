//! Quasi-static wind on the truck (paper eqs. 7-8, after Baker and Snaebjornsson et al.).
//!
//! Frames and signs (the deck frame, the truck travelling towards +x):
//! - x along the deck (travel), y horizontal across, positive leeward (the mean wind blows
//!   towards +y), z up; the truck's left side (seen by the driver) is +y, its right side -y.
//! - The air velocity at the truck in the deck frame is (w_x, w_y, w_z). With the paper's names
//!   (U mean wind across the deck, u along the mean wind, v horizontal along the deck, positive
//!   against the travel, as eq. 7 writes v + V): w_y = U + u, w_x = -v.
//! - Relative wind (eq. 7): U_R = sqrt(w_y^2 + (V - w_x)^2); yaw angle (eq. 8):
//!   psi = atan2(w_y, V - w_x), the angle between the relative wind and the heading; positive
//!   when the wind comes from the -y side. The vertical component does not enter (as in eq. 7).
//! - Loads with q = rho U_R^2 / 2 (A reference area, h reference height):
//!   drag F_D = q A C_D (along -x), side F_S = q A C_S (along +y), lift F_L = q A C_L (up),
//!   roll M_R = q A h C_R (positive overturning towards +y), pitch M_P = q A h C_P (positive nose
//!   up), yaw M_Y = q A h C_Y (positive turning the nose towards +y). C_S, C_R, C_Y are odd in
//!   psi, C_D, C_L, C_P even; the table gives psi >= 0 and is interpolated linearly.
//! - The moments are about the moment reference point: on the road, on the centre line, at
//!   `moment_reference_x_m` forward of the centre of gravity; the forces act there. The drag is
//!   balanced by the traction at the road (constant speed), so it only enters through M_P.
//!
//! - The air velocity is the moving average of the wind along the truck
//!   (`aerodynamics.wind_averaging_length_m`, L, centred on the moment reference point; default
//!   the wheelbase): a gust shorter than the truck loads only part of it. The form is the
//!   simplest spatial admittance: a sinusoidal gust of wavenumber k keeps the gain
//!   |sinc(k L / 2)| (first zero at a wavelength L). Baker (1991, J. Fluids Struct., "Ground
//!   vehicles in high cross winds") weights the gusts by a first-order filter in the reduced
//!   frequency f L / U_R, recalled and not verified here; the moving average is the defensible
//!   form that needs no fitted constant. The components are averaged first, then eqs. 7-8
//!   give U_R and psi.
//!
//! On the body DOFs (centre of gravity at height H above the road, reference point at x_r):
//! Q_z = F_L, Q_y = F_S, Q_roll = H F_S - M_R, Q_pitch = -M_P - x_r F_L, Q_yaw = M_Y + x_r F_S
//! (rotations positive about +x, +y, +z by the right-hand rule).

use serde::Serialize;

use super::dofs::{DOF_COUNT, dof};
use super::truck::Truck;

/// The relative wind at the truck (eqs. 7-8).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RelativeWind {
    pub speed_mps: f64,
    pub yaw_rad: f64,
}

impl RelativeWind {
    /// From the truck's speed along +x and the air velocity in the deck frame (w_x, w_y, w_z).
    pub fn new(vehicle_speed_mps: f64, air_velocity_mps: [f64; 3]) -> RelativeWind {
        let along = vehicle_speed_mps - air_velocity_mps[0];
        let across = air_velocity_mps[1];
        RelativeWind {
            speed_mps: across.hypot(along),
            yaw_rad: across.atan2(along),
        }
    }
}

/// The six wind loads on the truck.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WindLoads {
    pub drag_n: f64,
    pub side_n: f64,
    pub lift_n: f64,
    pub roll_nm: f64,
    pub pitch_nm: f64,
    pub yaw_nm: f64,
}

impl WindLoads {
    /// The loads of a relative wind (air density in kg/m3).
    pub fn new(truck: &Truck, wind: RelativeWind, air_density_kgpm3: f64) -> WindLoads {
        let a = &truck.aerodynamics;
        let q_area =
            0.5 * air_density_kgpm3 * wind.speed_mps * wind.speed_mps * a.reference_area_m2;
        let qah = q_area * a.reference_height_m;
        let c = a.coefficients.at(wind.yaw_rad);
        WindLoads {
            drag_n: q_area * c.drag,
            side_n: q_area * c.side,
            lift_n: q_area * c.lift,
            roll_nm: qah * c.roll,
            pitch_nm: qah * c.pitch,
            yaw_nm: qah * c.yaw,
        }
    }

    /// The generalised forces on the truck's DOFs (see the module doc).
    pub fn generalized_forces(&self, truck: &Truck) -> [f64; DOF_COUNT] {
        let h = truck.geometry.cg_height_above_road_m();
        let xr = truck.aerodynamics.moment_reference_x_m;
        let mut q = [0.0; DOF_COUNT];
        q[dof::BODY_Z] = self.lift_n;
        q[dof::BODY_Y] = self.side_n;
        q[dof::ROLL] = h * self.side_n - self.roll_nm;
        q[dof::PITCH] = -self.pitch_nm - xr * self.lift_n;
        q[dof::YAW] = self.yaw_nm + xr * self.side_n;
        q
    }
}
