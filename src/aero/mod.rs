//! Wind forces on the bridge: quasi-steady buffeting theory, linearised about the mean wind
//! (paper eqs. 9-14, Stroemmen 2006), lumped to the nodes and assembled in the FE model's reduced
//! DOFs. Pure numerics: no IO; the aerodynamic data come from the bridge file
//! (`[aerodynamics.<class>]`, validated in [`crate::model::bridge`]).
//!
//! # Frames and signs
//!
//! - Project axes: x along the deck, y across (+y leeward: the mean wind U blows along +y), z up;
//!   rotations right-handed. Turbulence: u along the mean wind (+y), w vertical (+z).
//! - Every member whose section has an aero class gets its own wind frame (unit vectors, global
//!   components):
//!   - drag direction `d` = +y (the mean wind);
//!   - lift direction `l`: normal to the member axis e and to y, with l_z >= 0 (deck along x:
//!     l = +z); when l_z = 0 (a vertical member) l_x > 0 (vertical member: l = +x);
//!   - nose-up axis `a` = l x d: the right-hand rotation about `a` raises the windward edge (at -y)
//!     towards +l. Deck along +x: a = -x, so alpha = -theta_x (a positive rotation about +x lowers
//!     the windward edge) and a nose-up moment M acts as -M about +x. `a` is the member axis
//!     (up to sign) for members normal to the wind (all of the Wild Bridge's); for a skew member
//!     it is the axis's projection on the plane normal to the wind.
//! - Mean-wind-relative motion of a node (eq. 12f): r = (p, h, alpha) = (d . u, l . u, a . theta),
//!   u and theta the node's translations and rotations. Forces per length (eq. 9, 12a): drag F_D
//!   along d, lift F_L along l, moment M about a; nodal force F_D d + F_L l, nodal moment M a.
//! - Turbulence in the section's plane: u along d, and the vertical turbulence's component along
//!   the lift direction, w l_z (the across-wind component v is not used; for a vertical member
//!   the lift-direction turbulence is then zero).
//! - Eq. 10: the paper's beta is the inflow angle of the instantaneous wind; linearised, its effect
//!   is the -C_L and (D/B) C_D terms of eqs. 12b-c. The mean wind is horizontal, so the mean-wind
//!   axes are the structural (d, l) axes and eq. 10 is the identity for any static angle alpha_s:
//!   alpha_s only says at which angle the coefficients were read off the section's curves.
//!
//! # Lumping (the paper's l_wi)
//!
//! Each loaded member gives half of its length projected normal to the wind, L sqrt(1 - e_y^2),
//! to each end node, with its own class and wind frame; a node's lumped length is the sum over its
//! members (a node shared by two classes, e.g. an arch knee under a column, is loaded by both).
//! The wind of a node (mean speed U and turbulence) is that of its wind point (the point with
//! `node == Some(n)`), or for a node without one, the points around it: a deck path node's two
//! deck points around it, linearly in x; an arch, pier or column node's two points around it
//! along its member chain (`model::wind_points::member_chains`), linearly in the distance along it
//! ([`LoadedNode::sources`]). The points follow a spacing, not the mesh (`model::wind_points`):
//! with the lumping, the total force on a chain is the integral of the interpolated wind.
//!
//! # Matrices (per member end, lumped length l_w, q = rho U^2 / 2; wind frame (p, h, alpha))
//!
//! - F_s = q l_w [D C_D, B C_L, B^2 C_M] (eq. 12a);
//! - B = rho U l_w / 2 [[2 D C_D, D C_D' - B C_L], [2 B C_L, B C_L' + D C_D], [2 B^2 C_M, B^2 C_M']]
//!   acting on (u, w l_z) (eq. 12b);
//! - C_ae = -[B | 0] acting on r' (eq. 12c), K_ae = q l_w [[0, 0, D C_D'], [0, 0, B C_L'],
//!   [0, 0, B^2 C_M']] acting on r (eq. 12d);
//! - to node DOFs with P (3 x 6, rows (d, 0), (l, 0), (0, a)): P^T F, P^T C P, P^T K P (eq. 14),
//!   then to reduced DOFs through `FeModel::dof_map` (rigid-link slaves forward to their masters,
//!   fixed DOFs are dropped), as `model::loads` does.
//!
//! Sign of the aeroelastic terms (the paper's): the aeroelastic force is C_ae r' + K_ae r, so the
//! equation of motion is M r'' + (C - C_ae) r' + (K - K_ae) r = F_s + B v + .... C_ae and K_ae are
//! not symmetric in general.
//!
//! Public API: [`SectionAero`] (re-exported from the model), [`BridgeAero`] (`new`, `static_force`,
//! `damping`, `stiffness`, `add_buffeting_force`, `loaded_nodes`), [`LoadedNode`], [`AeroError`].

mod forces;

pub use crate::model::bridge::SectionAero;
pub use forces::{BridgeAero, LoadedNode};

/// Why the wind-force model could not be built.
#[derive(Debug, thiserror::Error)]
pub enum AeroError {
    /// Two inputs that must have one length do not.
    #[error("{what}: {found} values, expected {expected} ({reason})")]
    Length {
        what: &'static str,
        found: usize,
        expected: usize,
        reason: &'static str,
    },
    /// A mean wind speed that is negative or not finite.
    #[error("mean wind speed at wind point {point} is {value} m/s: expected a finite value >= 0")]
    MeanSpeed { point: usize, value: f64 },
    /// An air density that is not positive and finite.
    #[error("air density {0} kg/m3: expected a positive finite value")]
    AirDensity(f64),
    /// A node carries wind load but no wind point is at it.
    #[error(
        "node `{node}` carries wind load (member `{member}`, class `{class}`) but no wind point \
         has node == Some({index}) and none lies around it on the deck path or its member chain: \
         generate the points with Bridge::wind_points_with"
    )]
    MissingWindPoint {
        node: String,
        index: usize,
        member: String,
        class: String,
    },
    /// A member's aero class has no data in the bridge (a Bridge edited after validation).
    #[error("member `{member}` has aero class `{class}`, which the bridge has no data for")]
    UnknownClass { member: String, class: String },
    /// A wind point names a node the bridge does not have.
    #[error("wind point {point} names node {node}, but the bridge has {nodes} nodes")]
    PointNode {
        point: usize,
        node: usize,
        nodes: usize,
    },
    /// The sparse matrices could not be built.
    #[error("cannot assemble the aeroelastic matrices: {0}")]
    Assembly(String),
}
