//! The truck as matrices: M, C, K (suspensions and tyres on a rigid road), the tyre contact map,
//! gravity, the static equilibrium, natural frequencies, seat kinematics.
//!
//! Kinematics (small motions; x forward, y left = leeward, z up; rotations by the right-hand
//! rule): a body point at r = (x, y, z) from the centre of gravity moves vertically by
//! z_c + theta_x y - theta_y x and laterally by y_c + theta_z x - theta_x z.
//!
//! Each axle set is a rigid beam carrying the two wheel bodies (mass m each) at y = -b1 (right)
//! and +b1 (left), at the axle height r_a above the road: its DOFs are the two wheel-body
//! verticals z_R, z_L (heave and roll, phi = (z_L - z_R) / (2 b1)) and one lateral y_a, so
//! 5 + 2 x 3 = 11 DOFs. Springs (each a stiffness k, a dashpot c and a deflection row b, with
//! K = sum k b b^T):
//! - vertical suspension at y = +-b2: body point (x_a, +-b2) minus the axle beam at +-b2,
//!   (z_R + z_L)/2 +- (b2/b1)(z_L - z_R)/2;
//! - lateral suspension at the axle level (h2 below the centre of gravity): body point minus y_a;
//! - vertical tyre at +-b1: z_R or z_L minus the contact point's vertical displacement;
//! - lateral tyre at the road: the tyre's bottom point y_a + r_a phi minus the contact point's
//!   lateral displacement (the lever r_a carries the overturning moment of the lateral tyre
//!   forces into the vertical tyre loads; r_a = 0 gives point-mass axles).
//!
//! Contact: with s = S x the vehicle side of the eight tyre springs (4 vertical, then 4 lateral,
//! wheel order [`super::WHEELS`]) and w, w' the contact points' displacements and velocities
//! (deck plus roughness), the force of the road on each tyre is
//! f_c = K_t (w - S x) + C_t (w' - S x'), and the vehicle's equation of motion is
//! M x'' + C x' + K x = f_gravity + f_wind + S^T K_t w + S^T C_t w', with K = K_s + S^T K_t S
//! and C = C_s + S^T C_t S. A coupled system adds the bridge DOFs q with w = N q + r:
//! [K, -S^T K_t N; -N^T K_t S, K_b + N^T K_t N] (symmetric), the same for C.
//!
//! Gravity moment of the rolled truck (a geometric stiffness, part of K): the vertical springs
//! carry the weights with a preload P, and a spring attached at a height z_a below the centre
//! of the rotation it follows rises by z_a phi^2 / 2 when that part rolls by phi; the preload
//! then adds -P z_a phi^2 / 2 to the potential energy (gravity itself adds nothing: the DOFs are
//! the centres of gravity, which a rotation about them does not lift). Hence, linearised about
//! the gravity state:
//! - body roll theta_x: -m_c g h2 (the body's weight, carried by the vertical suspensions, which
//!   act at the axle level, h2 below the CG: the body's roll axis, where the lateral suspensions
//!   act too), i.e. the moment m_c g h2 theta_x of the rolled body;
//! - each axle beam's roll phi_a = (z_L - z_R) / (2 b1): -W_a r_a, with W_a the axle's static
//!   tyre load (its share of the body weight by the lever rule plus its two wheel bodies),
//!   carried by the vertical tyres at the road, r_a below the beam.
//!
//! A rigid roll of the whole truck about the road line then has the geometric stiffness
//! -sum_i m_i g h_i (every mass at its height above the road), as a rigid block has. Not
//! modelled: the shift of the vertical tyre loads over the contact patches when the tyres
//! deflect laterally (a lateral tyre deflection d moves the weight W d off the wheels' line: the
//! order of 3-5 % of W b1 at the deck wind of a critical crossing).

use faer::Mat;
use nalgebra::{DMatrix, SymmetricEigen};

use super::dofs::{CONTACT_COUNT, DOF_COUNT, WHEELS, dof};
use super::truck::Truck;

/// One linear spring-dashpot and the row of its deflection in the vehicle DOFs.
#[derive(Clone, Debug)]
struct Spring {
    stiffness_npm: f64,
    damping_nspm: f64,
    row: [f64; DOF_COUNT],
}

/// The tyre contact map.
#[derive(Clone, Debug)]
pub struct ContactMap {
    /// S (8 x 11): the vehicle side of each tyre spring (rows: vertical rr, rl, fr, fl, then
    /// lateral rr, rl, fr, fl).
    pub selection: Mat<f64>,
    /// The tyre stiffnesses, diagonal of K_t, N/m.
    pub stiffness_npm: [f64; CONTACT_COUNT],
    /// The tyre damping coefficients, diagonal of C_t, N s/m.
    pub damping_nspm: [f64; CONTACT_COUNT],
    /// The contact points relative to the centre of gravity, m (x, y, z; z on the road).
    pub points_m: [[f64; 3]; 4],
}

impl ContactMap {
    /// The force of the road on each tyre (vertical rr, rl, fr, fl, then lateral), N:
    /// f = K_t (w - S x) + C_t (w' - S x'). Vertical forces are compressive when positive.
    pub fn forces(
        &self,
        x: &[f64],
        v: &[f64],
        w: &[f64; CONTACT_COUNT],
        w_dot: &[f64; CONTACT_COUNT],
    ) -> [f64; CONTACT_COUNT] {
        std::array::from_fn(|i| {
            let (sx, sv): (f64, f64) = (0..DOF_COUNT).fold((0.0, 0.0), |(a, b), j| {
                (
                    a + self.selection[(i, j)] * x[j],
                    b + self.selection[(i, j)] * v[j],
                )
            });
            self.stiffness_npm[i] * (w[i] - sx) + self.damping_nspm[i] * (w_dot[i] - sv)
        })
    }

    /// The coupling matrix S^T diag(d) (11 x 8) for tyre coefficients `d` (stiffness or
    /// damping): the vehicle's generalised force per unit contact displacement (velocity).
    fn coupling(&self, d: &[f64; CONTACT_COUNT]) -> Mat<f64> {
        Mat::from_fn(DOF_COUNT, CONTACT_COUNT, |j, i| {
            self.selection[(i, j)] * d[i]
        })
    }

    /// S^T K_t (11 x 8): generalised force on the vehicle per unit contact displacement. In a
    /// coupled system w = N q + r, the vehicle-bridge stiffness block is -S^T K_t N.
    pub fn coupling_stiffness(&self) -> Mat<f64> {
        self.coupling(&self.stiffness_npm)
    }

    /// S^T C_t (11 x 8): the same per unit contact velocity.
    pub fn coupling_damping(&self) -> Mat<f64> {
        self.coupling(&self.damping_nspm)
    }

    /// The generalised force on the vehicle of contact displacements and velocities:
    /// S^T K_t w + S^T C_t w'.
    pub fn generalized_forces(
        &self,
        w: &[f64; CONTACT_COUNT],
        w_dot: &[f64; CONTACT_COUNT],
    ) -> [f64; DOF_COUNT] {
        std::array::from_fn(|j| {
            (0..CONTACT_COUNT)
                .map(|i| {
                    self.selection[(i, j)]
                        * (self.stiffness_npm[i] * w[i] + self.damping_nspm[i] * w_dot[i])
                })
                .sum()
        })
    }
}

/// The truck's linear model.
#[derive(Clone, Debug)]
pub struct TruckModel {
    pub mass: Mat<f64>,
    /// Suspensions and tyres (on a rigid road).
    pub damping: Mat<f64>,
    /// K: the elastic springs (suspensions and tyres on a rigid road) plus the gravity
    /// geometric stiffness (module doc); the matrix of the equation of motion.
    pub stiffness: Mat<f64>,
    /// The elastic part of K alone (suspensions and tyres).
    pub elastic_stiffness: Mat<f64>,
    pub contact: ContactMap,
    /// Weight of every DOF (body and wheel-body weights; zero on rotations and laterals), N.
    pub gravity: [f64; DOF_COUNT],
    /// Rows mapping DOFs to the driver's seat's vertical and lateral motion.
    pub seat: [[f64; DOF_COUNT]; 2],
}

/// A truck that cannot stand in a steady load with its tyres carrying no tension: with the
/// wheels whose tyres would pull lifted, what remains does not hold it (it overturns).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "the vehicle has no static equilibrium with its tyres carrying no tension: with wheels \
     {open_wheels:?} (rr, rl, fr, fl = 0..3) lifted the rest cannot hold it; it overturns in \
     this steady load"
)]
pub struct NoStaticEquilibrium {
    /// The wheels lifted when the remaining stiffness stopped being positive definite.
    pub open_wheels: Vec<usize>,
}

/// A truck that rolls over under its own weight: the suspensions' and tyres' roll stiffness is
/// below the gravity moment of the rolled body and axles (module doc).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "the truck is not stable under gravity {gravity_mps2} m/s2: its stiffness with the gravity \
     moment of the rolled body (m_c g h2) and axles (W_a r_a) is not positive definite; expected \
     suspensions and tyres stiff enough in roll for the centre of gravity's height"
)]
pub struct UnstableTruck {
    pub gravity_mps2: f64,
}

/// The static equilibrium on a rigid, flat road.
#[derive(Clone, Debug)]
pub struct StaticEquilibrium {
    /// Displacement from the unloaded springs, m or rad.
    pub displacement: [f64; DOF_COUNT],
    /// Road forces on the tyres (vertical rr, rl, fr, fl, then lateral), N.
    pub tyre_forces_n: [f64; CONTACT_COUNT],
}

/// The gravity geometric stiffness (module doc): -m_c g h2 on the body roll and -W_a r_a on
/// each axle beam's roll (z_L - z_R) / (2 b1), W_a the axle's static tyre load.
fn gravity_geometric_stiffness(truck: &Truck, gravity_mps2: f64) -> [[f64; DOF_COUNT]; DOF_COUNT] {
    let g = &truck.geometry;
    let mut k = [[0.0; DOF_COUNT]; DOF_COUNT];
    k[dof::ROLL][dof::ROLL] = -truck.body.mass_kg * gravity_mps2 * g.cg_height_above_axles_m;
    let wheelbase_m = truck.rear_axle.distance_from_cg_m + truck.front_axle.distance_from_cg_m;
    for (a, axle) in truck.axles().iter().enumerate() {
        // The lever rule: the rear axle carries l1 / (l1 + l2) of the body weight.
        let other = truck.axles()[1 - a].distance_from_cg_m;
        let load_n = gravity_mps2
            * (truck.body.mass_kg * other / wheelbase_m + 2.0 * axle.wheel_body_mass_kg);
        let mut row = [0.0; DOF_COUNT];
        for (j, wheel) in WHEELS.iter().enumerate().filter(|(_, w)| w.axle == a) {
            row[dof::wheel_z(j)] = wheel.side_sign() / (2.0 * g.half_track_m);
        }
        for r in 0..DOF_COUNT {
            for c in 0..DOF_COUNT {
                k[r][c] -= load_n * g.axle_height_m * row[r] * row[c];
            }
        }
    }
    k
}

impl TruckModel {
    /// Builds the matrices of a truck under gravity `gravity_mps2` (the standard value is
    /// [`crate::units::STANDARD_GRAVITY_MPS2`]). A truck whose springs cannot carry the gravity
    /// moment of its rolled body and axles (K not positive definite) is an error.
    pub fn new(truck: &Truck, gravity_mps2: f64) -> Result<TruckModel, UnstableTruck> {
        TruckModel::with_gravity_moment(truck, gravity_mps2, true)
    }

    /// [`TruckModel::new`], with the gravity moment of the rolled truck (the geometric
    /// stiffness of the module doc) or without it (`gravity_moment = false`: a linear model
    /// about the upright truck, as a model without the P-delta term has it).
    pub fn with_gravity_moment(
        truck: &Truck,
        gravity_mps2: f64,
        gravity_moment: bool,
    ) -> Result<TruckModel, UnstableTruck> {
        let g = &truck.geometry;
        let (b1, b2, h2, ra) = (
            g.half_track_m,
            g.half_suspension_spacing_m,
            g.cg_height_above_axles_m,
            g.axle_height_m,
        );
        let ratio = b2 / b1;
        let mut springs = Vec::with_capacity(16);
        let mut contact_rows = [[0.0; DOF_COUNT]; CONTACT_COUNT];
        let mut contact_k = [0.0; CONTACT_COUNT];
        let mut contact_c = [0.0; CONTACT_COUNT];
        let mut points_m = [[0.0; 3]; 4];
        for (j, wheel) in WHEELS.iter().enumerate() {
            let axle = truck.axles()[wheel.axle];
            let x = truck.axle_x_m(wheel.axle);
            let side = wheel.side_sign();
            let (z_here, z_other) = (dof::wheel_z(j), dof::wheel_z(j ^ 1));
            let y_axle = dof::axle_y(wheel.axle);
            // Vertical suspension at y = side * b2.
            let mut row = [0.0; DOF_COUNT];
            row[dof::BODY_Z] = 1.0;
            row[dof::ROLL] = side * b2;
            row[dof::PITCH] = -x;
            row[z_here] -= 0.5 * (1.0 + ratio);
            row[z_other] -= 0.5 * (1.0 - ratio);
            springs.push(Spring {
                stiffness_npm: axle.suspension.vertical_stiffness_npm,
                damping_nspm: axle.suspension.vertical_damping_nspm,
                row,
            });
            // Lateral suspension at the axle level (z = -h2 from the centre of gravity).
            let mut row = [0.0; DOF_COUNT];
            row[dof::BODY_Y] = 1.0;
            row[dof::YAW] = x;
            row[dof::ROLL] = h2;
            row[y_axle] = -1.0;
            springs.push(Spring {
                stiffness_npm: axle.suspension.lateral_stiffness_npm,
                damping_nspm: axle.suspension.lateral_damping_nspm,
                row,
            });
            // Tyres: vertical at the wheel body, lateral at the bottom point.
            contact_rows[j][z_here] = 1.0;
            contact_k[j] = axle.tyre.vertical_stiffness_npm;
            contact_c[j] = axle.tyre.vertical_damping_nspm;
            let lateral = &mut contact_rows[4 + j];
            lateral[y_axle] = 1.0;
            // phi = (z_L - z_R) / (2 b1): +1/(2 b1) on the left body, -1/(2 b1) on the right.
            lateral[z_here] += side * ra / (2.0 * b1);
            lateral[z_other] -= side * ra / (2.0 * b1);
            contact_k[4 + j] = axle.tyre.lateral_stiffness_npm;
            contact_c[4 + j] = axle.tyre.lateral_damping_nspm;
            points_m[j] = [x, side * b1, -g.cg_height_above_road_m()];
        }
        for (i, row) in contact_rows.iter().enumerate() {
            springs.push(Spring {
                stiffness_npm: contact_k[i],
                damping_nspm: contact_c[i],
                row: *row,
            });
        }
        let assemble = |value: fn(&Spring) -> f64| {
            Mat::from_fn(DOF_COUNT, DOF_COUNT, |r, c| {
                springs.iter().map(|s| value(s) * s.row[r] * s.row[c]).sum()
            })
        };
        let elastic_stiffness = assemble(|s| s.stiffness_npm);
        let damping = assemble(|s| s.damping_nspm);
        let geometric = if gravity_moment {
            gravity_geometric_stiffness(truck, gravity_mps2)
        } else {
            [[0.0; DOF_COUNT]; DOF_COUNT]
        };
        let stiffness = Mat::from_fn(DOF_COUNT, DOF_COUNT, |r, c| {
            elastic_stiffness[(r, c)] + geometric[r][c]
        });

        let (mr, mf) = (
            truck.rear_axle.wheel_body_mass_kg,
            truck.front_axle.wheel_body_mass_kg,
        );
        let b = &truck.body;
        let mut diagonal = [0.0; DOF_COUNT];
        diagonal[dof::BODY_Z] = b.mass_kg;
        diagonal[dof::BODY_Y] = b.mass_kg;
        diagonal[dof::ROLL] = b.roll_inertia_kgm2;
        diagonal[dof::PITCH] = b.pitch_inertia_kgm2;
        diagonal[dof::YAW] = b.yaw_inertia_kgm2;
        let mut gravity = [0.0; DOF_COUNT];
        gravity[dof::BODY_Z] = -b.mass_kg * gravity_mps2;
        for (j, wheel) in WHEELS.iter().enumerate() {
            let m = if wheel.axle == 0 { mr } else { mf };
            diagonal[dof::wheel_z(j)] = m;
            diagonal[dof::axle_y(wheel.axle)] += m;
            gravity[dof::wheel_z(j)] = -m * gravity_mps2;
        }
        let mass = Mat::from_fn(
            DOF_COUNT,
            DOF_COUNT,
            |r, c| if r == c { diagonal[r] } else { 0.0 },
        );

        let [sx, sy, sz] = truck.driver_seat_m;
        let mut seat = [[0.0; DOF_COUNT]; 2];
        seat[0][dof::BODY_Z] = 1.0;
        seat[0][dof::ROLL] = sy;
        seat[0][dof::PITCH] = -sx;
        seat[1][dof::BODY_Y] = 1.0;
        seat[1][dof::YAW] = sx;
        seat[1][dof::ROLL] = -sz;

        if DMatrix::from_fn(DOF_COUNT, DOF_COUNT, |r, c| stiffness[(r, c)])
            .cholesky()
            .is_none()
        {
            return Err(UnstableTruck { gravity_mps2 });
        }
        let selection = Mat::from_fn(CONTACT_COUNT, DOF_COUNT, |i, j| contact_rows[i][j]);
        Ok(TruckModel {
            mass,
            damping,
            stiffness,
            elastic_stiffness,
            contact: ContactMap {
                selection,
                stiffness_npm: contact_k,
                damping_nspm: contact_c,
                points_m,
            },
            gravity,
            seat,
        })
    }

    /// Solves K x = f on the rigid road (contact displacements zero) for a constant load, e.g.
    /// gravity, or gravity plus a steady wind.
    pub fn static_response(&self, load: &[f64; DOF_COUNT]) -> StaticEquilibrium {
        let k = DMatrix::from_fn(DOF_COUNT, DOF_COUNT, |r, c| self.stiffness[(r, c)]);
        let chol = k
            .cholesky()
            .expect("K is positive definite: checked by TruckModel::new");
        let x = chol.solve(&nalgebra::DVector::from_column_slice(load));
        let displacement: [f64; DOF_COUNT] = std::array::from_fn(|i| x[i]);
        let zero = [0.0; CONTACT_COUNT];
        let tyre_forces_n = self
            .contact
            .forces(&displacement, &[0.0; DOF_COUNT], &zero, &zero);
        StaticEquilibrium {
            displacement,
            tyre_forces_n,
        }
    }

    /// The static equilibrium under the external `load` (gravity, a steady wind) on a road
    /// displaced by `road_m` at the contacts, when a tyre carries no tension: the wheels whose
    /// vertical tyre would pull are opened (with their lateral tyre) and the equilibrium is
    /// solved again without them, until the set of open wheels settles. Returns the
    /// equilibrium and which contacts are closed; an error when the truck cannot stand on the
    /// wheels that still push (it overturns).
    pub fn unilateral_static_response(
        &self,
        load: &[f64; DOF_COUNT],
        road_m: &[f64; CONTACT_COUNT],
    ) -> Result<(StaticEquilibrium, [bool; CONTACT_COUNT]), NoStaticEquilibrium> {
        let c = &self.contact;
        let wheels = WHEELS.len();
        let mut closed = [true; CONTACT_COUNT];
        // A set of closed wheels is consistent when every closed tyre pushes and no open one
        // would penetrate the road; there are 2^4 sets, so 16 passes visit them all.
        for _ in 0..1 << wheels {
            let open_wheels: Vec<usize> = (0..wheels).filter(|w| !closed[*w]).collect();
            let k = DMatrix::from_fn(DOF_COUNT, DOF_COUNT, |r, col| {
                self.stiffness[(r, col)]
                    - (0..CONTACT_COUNT)
                        .filter(|i| !closed[*i])
                        .map(|i| c.stiffness_npm[i] * c.selection[(i, r)] * c.selection[(i, col)])
                        .sum::<f64>()
            });
            let chol = k.cholesky().ok_or(NoStaticEquilibrium {
                open_wheels: open_wheels.clone(),
            })?;
            let road: [f64; CONTACT_COUNT] =
                std::array::from_fn(|i| if closed[i] { road_m[i] } else { 0.0 });
            let through_tyres = c.generalized_forces(&road, &[0.0; CONTACT_COUNT]);
            let f = nalgebra::DVector::from_fn(DOF_COUNT, |j, _| load[j] + through_tyres[j]);
            let x = chol.solve(&f);
            let displacement: [f64; DOF_COUNT] = std::array::from_fn(|i| x[i]);
            // Every tyre's spring force against the real road (an open one's: would it push?).
            let spring = c.forces(
                &displacement,
                &[0.0; DOF_COUNT],
                road_m,
                &[0.0; CONTACT_COUNT],
            );
            let next: [bool; CONTACT_COUNT] = std::array::from_fn(|i| spring[i % wheels] >= 0.0);
            if next == closed {
                let tyre_forces_n =
                    std::array::from_fn(|i| if closed[i] { spring[i] } else { 0.0 });
                let equilibrium = StaticEquilibrium {
                    displacement,
                    tyre_forces_n,
                };
                return Ok((equilibrium, closed));
            }
            closed = next;
        }
        Err(NoStaticEquilibrium {
            open_wheels: (0..wheels).filter(|w| !closed[*w]).collect(),
        })
    }

    /// The static equilibrium under gravity on a rigid, flat road: the initial state.
    pub fn static_equilibrium(&self) -> StaticEquilibrium {
        self.static_response(&self.gravity)
    }

    /// Undamped natural frequencies on a rigid road, ascending, Hz, with the mode shapes
    /// (columns, mass-normalised).
    pub fn natural_modes(&self) -> (Vec<f64>, DMatrix<f64>) {
        // M is diagonal: M^-1/2 K M^-1/2 is symmetric with the same eigenvalues.
        let inv_sqrt: Vec<f64> = (0..DOF_COUNT)
            .map(|i| 1.0 / self.mass[(i, i)].sqrt())
            .collect();
        let a = DMatrix::from_fn(DOF_COUNT, DOF_COUNT, |r, c| {
            inv_sqrt[r] * self.stiffness[(r, c)] * inv_sqrt[c]
        });
        let eig = SymmetricEigen::new(a);
        let mut order: Vec<usize> = (0..DOF_COUNT).collect();
        order.sort_by(|a, b| eig.eigenvalues[*a].total_cmp(&eig.eigenvalues[*b]));
        let freqs = order
            .iter()
            .map(|i| eig.eigenvalues[*i].max(0.0).sqrt() / std::f64::consts::TAU)
            .collect();
        let shapes = DMatrix::from_fn(DOF_COUNT, DOF_COUNT, |r, c| {
            inv_sqrt[r] * eig.eigenvectors[(r, order[c])]
        });
        (freqs, shapes)
    }

    /// The driver's seat vertical and lateral value of a DOF vector (displacement, velocity or
    /// acceleration).
    pub fn seat_motion(&self, x: &[f64]) -> [f64; 2] {
        self.seat
            .map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum())
    }
}
