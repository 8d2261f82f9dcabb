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
//!
//! # Design
//!
//! Moved from ARCHITECTURE.md, which is now a map.
//!
//! Quasi-steady buffeting theory linearised about the mean wind (paper eqs. 9-14, Stroemmen 2006);
//! pure numerics, no IO. Data: `[aerodynamics.<class>]` in the bridge file (FORMAT.md), validated in
//! `model::bridge` into `SectionAero` (re-exported as `aero::SectionAero`); `Member::aero_class` names
//! a member's class (`None`: no wind load, also for `aero_class = "none"`). The Wild Bridge's values
//! are ASSUMED (EN 1991-1-4 8.3.1 and 7.6, typical slab-deck ranges), each with its source in the file.
//!
//! Conventions (also in `src/aero/mod.rs`):
//! - Mean wind along +y, u along it, w vertical up. Per member: drag direction d = +y; lift direction
//!   l normal to the member axis and to y with l_z >= 0 (deck along x: +z; vertical member: l_z = 0,
//!   then l_x > 0: +x); nose-up axis a = l x d (deck along x: a = -x, so alpha = -theta_x and a nose-up
//!   moment M acts as -M about +x); a is the member axis for members normal to the wind.
//! - r = (p, h, alpha) = (d . u, l . u, a . theta) at each node (eq. 12f); node forces P^T f with
//!   P = rows (d, 0), (l, 0), (0, a); matrices P^T W P; then `FeModel::dof_map` (slaves to masters,
//!   fixed DOFs dropped), as `model::loads`.
//! - Lumping: half of each loaded member's length projected normal to the wind, L sqrt(1 - e_y^2), to
//!   each end node, with the member's own class and frame (a node loaded by two classes, e.g. an arch
//!   knee under a column, carries both). U at a node = the mean speed of its wind point
//!   (`node == Some(n)`); a node without one takes the wind of the points around it (mean speed and
//!   buffeting shared between their turbulence: `LoadedNode::sources`): a deck path node the two
//!   deck points around it, linearly in x; an arch, pier or column node the two points around it
//!   along its member chain (`model::wind_points::member_chains`: members of one group end to end,
//!   ended at branches, other groups, the deck path and rigid links), linearly in the distance along
//!   it (the nearest point beyond a chain's last one, e.g. next to a base at grade); a node whose six
//!   DOFs are all fixed may lack a point. Linear interpolation reproduces a wind linear along the
//!   chain exactly, and with the lumping the total force on a chain is the integral of the
//!   interpolated wind (`tests/wind_terrain.rs`: the coarse points load the 10x mesh exactly as
//!   every-node points for a linear wind).
//! - Wind resolution (`model::wind_points`, `[wind] deck_spacing_m`, `structure_spacing_m`, both 5 m):
//!   the points are the deck path at <= 5 m (the vehicle reads the wind there) and, along each arch,
//!   pier and column chain's part above the ground (length L), its ends and the nodes nearest to its
//!   division into ceil(L / 5 m) equal pieces: at most that many points however fine the mesh (a
//!   coarse mesh keeps its nodes); not every node, since the Veers Cholesky costs ~N^3 per frequency. The spacing by the coherence decay exp(-C f Delta / U) (u: C = 10 across
//!   the wind and vertically): interpolating between points Delta apart, a long member's total
//!   u-force variance at f is (a Delta / 2) coth(a Delta / 2) times the continuous field's,
//!   a = C f / U; at U = 25 m/s:
//!
//!   | f (Hz) | neighbour coherence at 5 m | force variance, 5 m | 6.6 m (shipped arch nodes) | 2.5 m |
//!   |---|---|---|---|---|
//!   | 0.1 | 0.82 | +0.3 % | +0.6 % | +0.1 % |
//!   | 0.3 | 0.55 | +3 % | +5 % | +0.7 % |
//!   | 0.874 (L1) | 0.17 | +24 % | +41 % | +6 % |
//!   | 2.586 (V1) | 0.006 | +162 % | +242 % | +50 % |
//!
//!   5 m is finer than the shipped arch's 6.6 m nodes (which all stay points) and the same as the
//!   deck's; 2.5 m would double the structure points (~3x the Cholesky). The shipped mesh has 78
//!   points (was 100: the springings and pier bases at grade have none, and the pier and column
//!   nodes between the 5 m targets are interpolated); the 10x mesh 109 instead of 555 (every node;
//!   its arch holds the 5 m targets the shipped 6.25 m arch elements cannot). The Veers coherence
//!   with a U_m per pair is not positive definite at the lowest w bins over the valley (0.012 and
//!   0.023 Hz on the Wild Bridge): the eigenvalue-clipping fallback (`cholesky.rs`) repairs them,
//!   reported in `WindField::fallbacks` (clipped 0.022 and 0.0024).
//! - Turbulence in the section plane: u along d and w l_z along l (the across-wind v is not used).
//! - Eq. 10 is the identity: the mean wind is horizontal; alpha_s only says where the coefficients
//!   were read. The paper's sign: aeroelastic force = C_ae r' + K_ae r, so the equation of motion
//!   carries C - C_ae and K - K_ae (not symmetric in general).
//!
//! API: `BridgeAero::new(&bridge, &model, &points, &mean_speed_mps, rho)`, `static_force()` (F_s,
//! reduced DOFs), `damping()` (C_ae), `stiffness()` (K_ae) as `SparseMatrix`,
//! `add_buffeting_force(u, w, out)` (out += B v; one value per wind point; a compact per-point map of
//! (reduced DOF, coef_u, coef_w), no allocation), `loaded_nodes()` (node, class, lumped length, mean
//! speed, point), `point_count()`, `dof_count()`. Errors: `AeroError` (lengths, mean speed, air density,
//! a loaded node without a wind point).
//!
//! Tests (`tests/bridge_aero.rs`): on a straight deck beam, the static force totals (y, z, rx) and the
//! buffeting totals for uniform u, w equal eqs. 12a-b by hand (1e-12), with and without a static
//! angle; on a simply supported beam, the lumped lengths by hand, the first vertical mode's
//! Delta zeta = -phi^T C_ae phi / (2 omega) = rho U B (C_L' + (D/B) C_D) sum l h^2 / (4 omega) and a
//! torsional mode's Delta omega^2 = -phi^T K_ae phi = -(rho U^2 B^2 C_M' / 2) sum l alpha^2 (1e-10);
//! the single-mode free decay by HHT (alpha = 0) has the damping ratio zeta + Delta zeta within the
//! trapezoidal rule's (omega dt)^2 / 6, and the exact discrete value of the bilinear map within 1e-6;
//! on the Wild Bridge, lumped lengths per class = the member lengths (deck 157 m), B (u, 0) = 2 u/U F_s,
//! the static wind deflects the whole deck leeward, and the torsional mode's projected omega^2
//! falls with U (C_M' > 0); bad input (missing class table, negative depth, infinite width, NaN
//! coefficient, unknown or missing key, static angle out of range) is named with file:line:column and
//! field; bad wind inputs are `AeroError`s.
//!
//! Not yet: the across-wind turbulence v on vertical and inclined members (their lift-direction
//! turbulence), shielding of the leeward rib, a static angle from the static twist (alpha_s is data).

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
