//! The truck's degrees of freedom and wheels, the order of every per-DOF and per-wheel array
//! (the module doc of [`super`]), and the load transfer ratio over the wheels.

/// Number of vehicle DOFs.
pub const DOF_COUNT: usize = 11;
/// Number of contact DOFs: 4 vertical, then 4 lateral.
pub const CONTACT_COUNT: usize = 8;

/// DOF indices.
pub mod dof {
    pub const BODY_Z: usize = 0;
    pub const BODY_Y: usize = 1;
    pub const ROLL: usize = 2;
    pub const PITCH: usize = 3;
    pub const YAW: usize = 4;
    /// Names of the 11 DOFs, in order.
    pub const NAMES: [&str; super::DOF_COUNT] = [
        "body_z",
        "body_y",
        "body_roll",
        "body_pitch",
        "body_yaw",
        "rear_right_z",
        "rear_left_z",
        "front_right_z",
        "front_left_z",
        "rear_axle_y",
        "front_axle_y",
    ];

    /// Vertical DOF of wheel body `wheel` (0..4, order of [`super::WHEELS`]).
    pub const fn wheel_z(wheel: usize) -> usize {
        5 + wheel
    }

    /// Lateral DOF of axle set `axle` (0 rear, 1 front).
    pub const fn axle_y(axle: usize) -> usize {
        9 + axle
    }
}

/// A wheel: its axle (0 rear, 1 front) and side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Wheel {
    pub name: &'static str,
    pub axle: usize,
    /// Left (+y, leeward) or right (-y, windward).
    pub left: bool,
}

impl Wheel {
    /// +1 on the left (+y), -1 on the right.
    pub fn side_sign(&self) -> f64 {
        if self.left { 1.0 } else { -1.0 }
    }
}

/// The four wheels, in the order of every per-wheel array.
pub const WHEELS: [Wheel; 4] = [
    Wheel {
        name: "rear_right",
        axle: 0,
        left: false,
    },
    Wheel {
        name: "rear_left",
        axle: 0,
        left: true,
    },
    Wheel {
        name: "front_right",
        axle: 1,
        left: false,
    },
    Wheel {
        name: "front_left",
        axle: 1,
        left: true,
    },
];

/// Load transfer ratio (paper eq. 15) of vertical tyre forces (rr, rl, fr, fl):
/// (F_left - F_right) / (F_left + F_right) over the wheels of `axle` (None: the whole vehicle).
/// Left is +y, the leeward side when the mean wind blows towards +y; +1 when the windward
/// wheels have lost all load.
pub fn load_transfer_ratio(vertical_n: &[f64], axle: Option<usize>) -> f64 {
    let (mut left, mut right) = (0.0, 0.0);
    for (wheel, f) in WHEELS.iter().zip(vertical_n) {
        if axle.is_none_or(|a| a == wheel.axle) {
            if wheel.left {
                left += f;
            } else {
                right += f;
            }
        }
    }
    (left - right) / (left + right)
}
