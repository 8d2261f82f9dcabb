//! HHT-alpha integration of the coupled vehicle-bridge system (paper eq. 6), with the moving
//! tyre contacts handled exactly, without refactoring, by a Schur complement over the tyre forces.
//!
//! The vehicle side is sized at compile time: `Coupled<B, NV, NC>` has NV vehicle DOFs and NC
//! contacts (the defaults are the 11-DOF truck's 11 and 8, the one a run uses; a sprung mass is
//! `Coupled<B, 1, 1>`), so the per-step work on the vehicle side stays on the stack.
//!
//! The bridge is a [`BridgeBlock`]: the full FE model in reduced DOFs ([`DirectBlock`]) or its
//! first modes ([`ModalBlock`]), each with the aeroelastic matrices on the left side
//! (M r'' + (C - C_ae) r' + (K - K_ae) r = f). The vehicle block is the truck with its
//! suspensions only; the tyres are the interaction. With w = N q + r the contact points' vertical
//! and lateral displacements (deck under the tyre, plus roughness and the static wind
//! deflection) and s = S x the tyres' vehicle side, the road force on tyre i is
//!
//! f_i = k_i (w_i - s_i) + c_i (w_i' - s_i'),  w_i' = N_i q' + V N_x,i q + r_i'  (convective terms),
//!
//! which acts as D f on the vehicle (S^T D f) and as -N^T D f on the bridge (D: which tyres are in
//! contact). HHT-alpha takes the interaction forces like external ones: (1 + alpha) g_{n+1} -
//! alpha g_n (Abaqus' UEL form, paper eq. 18a). Within a step, with predictors
//! u~ = u + dt v + (1/2 - beta) dt^2 a, v~ = v + (1 - gamma) dt a, everything is linear in the new
//! accelerations: f = f~ + P a_b - Q a_v with P_i = (k_i beta dt^2 + c_i gamma dt) N_i +
//! c_i V beta dt^2 N_x,i and Q_i = (k_i beta dt^2 + c_i gamma dt) S_i. With y_b, y_v the
//! accelerations the blocks would have without the new tyre forces, Z = A_b^-1 N^T and
//! W = A_v^-1 S^T, the tyre forces F = D f_{n+1} solve the NC x NC system
//!
//! [I + (1 + alpha) D (P Z + Q W)] F = D (f~ + P y_b - Q y_v),
//!
//! then a_b = y_b - (1 + alpha) Z F and a_v = y_v + (1 + alpha) W F. The bridge's effective matrix
//! is factorised once per run; Z costs a few influence columns (direct: precomputed A_b^-1
//! columns of the deck DOFs; modal: rows of A^-1 Phi^T). The unilateral contact iterates D within
//! the step (a tyre opens when its force would be tensile, closes when it would be compressive):
//! each contact follows a normal one ([`Tyres::normal_of`]; the truck's lateral tyre i + 4 follows
//! the vertical tyre i of its wheel), so a wheel's normal and lateral contacts open together.

use faer::Mat;
use nalgebra::{Const, DimMin, SMatrix, SVector};

use crate::dynamics::{
    DynamicsError, Hht, HhtCoefficients, HhtParams, LinearSystem, State, Workspace,
};
use crate::model::field::SparseRow;
use crate::vehicle::{CONTACT_COUNT, DOF_COUNT};

pub use super::blocks::{BridgeBlock, DirectBlock, ModalBlock};

/// The vehicle's contacts (tyres): S, K_t, C_t, and which contacts open together. NV vehicle
/// DOFs, NC contacts; the defaults are the truck's (8 x 11: vertical rr, rl, fr, fl, then
/// lateral).
#[derive(Clone, Debug)]
pub struct Tyres<const NV: usize = DOF_COUNT, const NC: usize = CONTACT_COUNT> {
    /// S rows (NC x NV).
    pub selection: [[f64; NV]; NC],
    pub stiffness_npm: [f64; NC],
    pub damping_nspm: [f64; NC],
    /// For the unilateral contact: the normal contact whose force opens and closes contact i
    /// (i itself for a normal contact). The truck: `i % 4` (lateral tyre i + 4 follows vertical
    /// tyre i); a sprung mass: `[0]`. Unused by the guided contact.
    pub normal_of: [usize; NC],
}

impl<const NV: usize, const NC: usize> Tyres<NV, NC> {
    /// The pairing is a map onto normal contacts (each one its own normal).
    fn check(&self) -> Result<(), DynamicsError> {
        for (i, &n) in self.normal_of.iter().enumerate() {
            if n >= NC || self.normal_of[n] != n {
                return Err(DynamicsError::Dimension(format!(
                    "contact {i} follows contact {n}, which is not a normal contact of the {NC} \
                     (normal_of = {:?})",
                    self.normal_of
                )));
            }
        }
        Ok(())
    }
}

/// Where the tyres meet the road at one instant (t_{n+1}): per contact (the truck: vertical rr,
/// rl, fr, fl, then lateral), the deck rows (empty on the rigid platforms), and the road's own
/// displacement and velocity (roughness, its convective rate V dr/dx, and the static deck
/// deflection).
#[derive(Clone, Debug)]
pub struct ContactGeometry<const NC: usize = CONTACT_COUNT> {
    /// N_i over reduced DOFs.
    pub rows: [SparseRow; NC],
    /// dN_i/dx over reduced DOFs (per m).
    pub slope_rows: [SparseRow; NC],
    /// r_i, m.
    pub offset_m: [f64; NC],
    /// r_i', m/s.
    pub offset_rate_mps: [f64; NC],
}

impl<const NC: usize> Default for ContactGeometry<NC> {
    fn default() -> Self {
        ContactGeometry {
            rows: std::array::from_fn(|_| SparseRow::new()),
            slope_rows: std::array::from_fn(|_| SparseRow::new()),
            offset_m: [0.0; NC],
            offset_rate_mps: [0.0; NC],
        }
    }
}

/// The coupled stepper: bridge block B, a vehicle of NV DOFs with NC contacts (default: the
/// truck).
pub struct Coupled<B: BridgeBlock, const NV: usize = DOF_COUNT, const NC: usize = CONTACT_COUNT> {
    pub bridge: B,
    vehicle: Hht<Mat<f64>>,
    tyres: Tyres<NV, NC>,
    /// A_v^-1 S^T columns (NV per contact).
    vehicle_influence: [[f64; NV]; NC],
    /// S A_v^-1 S^T: entry (i, k) is S_i . column k of `vehicle_influence`.
    contact_vehicle: [[f64; NC]; NC],
    coefficients: HhtCoefficients,
    speed_mps: f64,
    unilateral: bool,
    pub bridge_state: State,
    pub vehicle_state: State,
    /// Interaction forces at t_n, block coordinates and vehicle DOFs.
    bridge_interaction: Vec<f64>,
    vehicle_interaction: [f64; NV],
    /// Tyre forces at t_n (road on tyre; vertical positive in compression), N.
    pub tyre_forces_n: [f64; NC],
    /// Which tyres were in contact at t_n.
    pub in_contact: [bool; NC],
    scratch: Scratch<B::Row, NC>,
}

struct Scratch<R, const NC: usize> {
    work_b: Workspace,
    work_v: Workspace,
    rhs_b: Vec<f64>,
    rhs_v: Vec<f64>,
    force_b_now: Vec<f64>,
    force_b_next: Vec<f64>,
    u_pred: Vec<f64>,
    v_pred: Vec<f64>,
    rows: [R; NC],
    slope_rows: [R; NC],
    z: [Vec<f64>; NC],
}

impl<B: BridgeBlock, const NV: usize, const NC: usize> Coupled<B, NV, NC>
where
    // nalgebra's LU of the NC x NC contact system.
    Const<NC>: DimMin<Const<NC>, Output = Const<NC>>,
{
    /// The coupled system from a bridge block at rest (r = 0) and the vehicle's suspension-only
    /// matrices (the tyres come in through `tyres`), with the vehicle's initial displacement.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        bridge: B,
        vehicle_mass: Mat<f64>,
        vehicle_damping: Mat<f64>,
        vehicle_stiffness: Mat<f64>,
        tyres: Tyres<NV, NC>,
        speed_mps: f64,
        unilateral: bool,
        params: HhtParams,
    ) -> Result<Coupled<B, NV, NC>, DynamicsError> {
        tyres.check()?;
        let vehicle = Hht::new(
            LinearSystem::new(vehicle_mass, vehicle_damping, vehicle_stiffness)?,
            params,
        )?;
        let mut w = Mat::from_fn(NV, NC, |j, i| tyres.selection[i][j]);
        vehicle.factor().solve_columns_in_place(&mut w);
        let vehicle_influence: [[f64; NV]; NC] =
            std::array::from_fn(|i| std::array::from_fn(|j| w[(j, i)]));
        let contact_vehicle = std::array::from_fn(|i| {
            std::array::from_fn(|k| dot(&tyres.selection[i], &vehicle_influence[k]))
        });
        let coefficients = *bridge.hht().coefficients();
        let n = bridge.dim();
        Ok(Coupled {
            vehicle,
            tyres,
            vehicle_influence,
            contact_vehicle,
            coefficients,
            speed_mps,
            unilateral,
            bridge_state: State::zeros(n),
            vehicle_state: State::zeros(NV),
            bridge_interaction: vec![0.0; n],
            vehicle_interaction: [0.0; NV],
            tyre_forces_n: [0.0; NC],
            in_contact: [true; NC],
            scratch: Scratch {
                work_b: Workspace::new(n),
                work_v: Workspace::new(NV),
                rhs_b: vec![0.0; n],
                rhs_v: vec![0.0; NV],
                force_b_now: vec![0.0; n],
                force_b_next: vec![0.0; n],
                u_pred: vec![0.0; n],
                v_pred: vec![0.0; n],
                rows: std::array::from_fn(|_| B::Row::default()),
                slope_rows: std::array::from_fn(|_| B::Row::default()),
                z: std::array::from_fn(|_| vec![0.0; n]),
            },
            bridge,
        })
    }

    /// The tyre forces of a state with the contact geometry (no new accelerations): the road
    /// force on each tyre.
    fn tyre_forces_at(
        &self,
        geometry: &ContactGeometry<NC>,
        rows: &[B::Row; NC],
        slope_rows: &[B::Row; NC],
        (u_b, v_b): (&[f64], &[f64]),
        (u_v, v_v): (&[f64], &[f64]),
    ) -> [f64; NC] {
        std::array::from_fn(|i| {
            let [row_u, row_v] = self.bridge.row_dots(&rows[i], [u_b, v_b]);
            let w = row_u + geometry.offset_m[i];
            let w_dot = row_v
                + self.speed_mps * self.bridge.row_dot(&slope_rows[i], u_b)
                + geometry.offset_rate_mps[i];
            let s = &self.tyres.selection[i];
            let (sx, sv) = (dot(s, u_v), dot(s, v_v));
            self.tyres.stiffness_npm[i] * (w - sx) + self.tyres.damping_nspm[i] * (w_dot - sv)
        })
    }

    /// Sets the initial state: bridge at rest in its static wind equilibrium (r = 0), vehicle at
    /// `vehicle_displacement` with zero velocity; the accelerations from the equations of motion
    /// with the external forces at t = 0 (block coordinates for the bridge).
    pub fn initialise(
        &mut self,
        vehicle_displacement: [f64; NV],
        geometry: &ContactGeometry<NC>,
        bridge_force: &[f64],
        vehicle_force: &[f64; NV],
    ) -> Result<(), DynamicsError> {
        self.initialise_with_contacts(
            vehicle_displacement,
            geometry,
            bridge_force,
            vehicle_force,
            [true; NC],
        )
    }

    /// As [`Coupled::initialise`], with the contacts `in_contact` closed and the others open
    /// (no force): the start of a unilateral run whose static equilibrium lifts a wheel.
    pub fn initialise_with_contacts(
        &mut self,
        vehicle_displacement: [f64; NV],
        geometry: &ContactGeometry<NC>,
        bridge_force: &[f64],
        vehicle_force: &[f64; NV],
        in_contact: [bool; NC],
    ) -> Result<(), DynamicsError> {
        let n = self.bridge.dim();
        let zero = vec![0.0; n];
        self.start_vehicle(
            vehicle_displacement,
            geometry,
            (&zero, &zero),
            vehicle_force,
            in_contact,
        )?;
        let mut fb = bridge_force.to_vec();
        for (a, b) in fb.iter_mut().zip(&self.bridge_interaction) {
            *a += b;
        }
        self.bridge_state = self.bridge.hht().initial_state(zero.clone(), zero, &fb)?;
        Ok(())
    }

    /// Restarts the vehicle at `vehicle_displacement`, at rest, with the contacts `in_contact`
    /// closed, keeping the bridge's state: the end of a spin-up. The caller keeps the vehicle
    /// off the deck (`geometry` without bridge rows), so the bridge feels no change of force.
    pub fn restart_vehicle(
        &mut self,
        vehicle_displacement: [f64; NV],
        geometry: &ContactGeometry<NC>,
        vehicle_force: &[f64; NV],
        in_contact: [bool; NC],
    ) -> Result<(), DynamicsError> {
        let (u_b, v_b) = (
            self.bridge_state.displacement.clone(),
            self.bridge_state.velocity.clone(),
        );
        self.start_vehicle(
            vehicle_displacement,
            geometry,
            (&u_b, &v_b),
            vehicle_force,
            in_contact,
        )
    }

    /// The tyre forces, the interaction and the vehicle's state (at rest at
    /// `vehicle_displacement`, its acceleration from the equations of motion) on a bridge in
    /// the state `(u_b, v_b)`.
    fn start_vehicle(
        &mut self,
        vehicle_displacement: [f64; NV],
        geometry: &ContactGeometry<NC>,
        (u_b, v_b): (&[f64], &[f64]),
        vehicle_force: &[f64; NV],
        in_contact: [bool; NC],
    ) -> Result<(), DynamicsError> {
        let mut rows: [B::Row; NC] = std::array::from_fn(|_| B::Row::default());
        let mut slope_rows: [B::Row; NC] = std::array::from_fn(|_| B::Row::default());
        for i in 0..NC {
            self.bridge.make_row(&geometry.rows[i], &mut rows[i]);
            self.bridge
                .make_row(&geometry.slope_rows[i], &mut slope_rows[i]);
        }
        let f = self.tyre_forces_at(
            geometry,
            &rows,
            &slope_rows,
            (u_b, v_b),
            (&vehicle_displacement, &[0.0; NV]),
        );
        let f: [f64; NC] = std::array::from_fn(|i| if in_contact[i] { f[i] } else { 0.0 });
        self.tyre_forces_n = f;
        self.in_contact = in_contact;
        self.set_interaction(&rows, &f);
        let fv: [f64; NV] = std::array::from_fn(|j| vehicle_force[j] + self.vehicle_interaction[j]);
        self.vehicle_state =
            self.vehicle
                .initial_state(vehicle_displacement.to_vec(), vec![0.0; NV], &fv)?;
        Ok(())
    }

    fn set_interaction(&mut self, rows: &[B::Row; NC], f: &[f64; NC]) {
        self.bridge_interaction.fill(0.0);
        self.vehicle_interaction = [0.0; NV];
        for i in 0..NC {
            self.bridge
                .row_axpy(&rows[i], -f[i], &mut self.bridge_interaction);
            for (g, s) in self
                .vehicle_interaction
                .iter_mut()
                .zip(&self.tyres.selection[i])
            {
                *g += s * f[i];
            }
        }
    }

    /// One step to t_{n+1}: `geometry` is the contact at t_{n+1}, the forces the external ones
    /// (bridge in block coordinates) at t_n and t_{n+1}.
    pub fn step(
        &mut self,
        geometry: &ContactGeometry<NC>,
        bridge_force: (&[f64], &[f64]),
        vehicle_force: (&[f64; NV], &[f64; NV]),
    ) -> Result<(), DynamicsError> {
        let HhtCoefficients {
            alpha,
            gamma,
            beta,
            time_step_s: dt,
            ..
        } = self.coefficients;
        let ap = 1.0 + alpha;
        let empty = self.empty_scratch();
        let mut s = std::mem::replace(&mut self.scratch, empty);
        // Predictors.
        for (i, ((u, v), a)) in self
            .bridge_state
            .displacement
            .iter()
            .zip(&self.bridge_state.velocity)
            .zip(&self.bridge_state.acceleration)
            .enumerate()
        {
            s.u_pred[i] = u + dt * v + (0.5 - beta) * dt * dt * a;
            s.v_pred[i] = v + (1.0 - gamma) * dt * a;
        }
        let vs = &self.vehicle_state;
        let uv_pred: [f64; NV] = std::array::from_fn(|j| {
            vs.displacement[j] + dt * vs.velocity[j] + (0.5 - beta) * dt * dt * vs.acceleration[j]
        });
        let vv_pred: [f64; NV] =
            std::array::from_fn(|j| vs.velocity[j] + (1.0 - gamma) * dt * vs.acceleration[j]);
        for i in 0..NC {
            self.bridge.make_row(&geometry.rows[i], &mut s.rows[i]);
            self.bridge
                .make_row(&geometry.slope_rows[i], &mut s.slope_rows[i]);
            self.bridge.solve_row(&geometry.rows[i], &mut s.z[i]);
        }
        let f_pred = self.tyre_forces_at(
            geometry,
            &s.rows,
            &s.slope_rows,
            (&s.u_pred, &s.v_pred),
            (&uv_pred, &vv_pred),
        );
        // Accelerations without the new tyre forces.
        for (k, ((now, g), next)) in bridge_force
            .0
            .iter()
            .zip(&self.bridge_interaction)
            .zip(bridge_force.1)
            .enumerate()
        {
            s.force_b_now[k] = now + g;
            s.force_b_next[k] = *next;
        }
        let hb = self.bridge.hht();
        hb.effective_rhs(
            &self.bridge_state,
            &s.force_b_now,
            &s.force_b_next,
            &mut s.work_b,
            &mut s.rhs_b,
        );
        hb.solve_effective(&mut s.rhs_b, &mut s.work_b);
        let fv_now: [f64; NV] =
            std::array::from_fn(|j| vehicle_force.0[j] + self.vehicle_interaction[j]);
        self.vehicle.effective_rhs(
            &self.vehicle_state,
            &fv_now,
            vehicle_force.1,
            &mut s.work_v,
            &mut s.rhs_v,
        );
        self.vehicle.solve_effective(&mut s.rhs_v, &mut s.work_v);
        let (y_b, y_v) = (&s.rhs_b, &s.rhs_v);
        // P and Q per contact, the NC x NC operator P Z + Q W and the free response P y - Q y.
        let kd: [f64; NC] = std::array::from_fn(|i| {
            self.tyres.stiffness_npm[i] * beta * dt * dt + self.tyres.damping_nspm[i] * gamma * dt
        });
        let cd: [f64; NC] =
            std::array::from_fn(|i| self.tyres.damping_nspm[i] * self.speed_mps * beta * dt * dt);
        let p_dot = |i: usize, x: &[f64]| {
            let [along, slope] = self.bridge.rows_dot([&s.rows[i], &s.slope_rows[i]], x);
            kd[i] * along + cd[i] * slope
        };
        let z: [&[f64]; NC] = std::array::from_fn(|k| &s.z[k][..]);
        let mut operator = SMatrix::<f64, NC, NC>::zeros();
        let mut free = SVector::<f64, NC>::zeros();
        for i in 0..NC {
            let q = &self.tyres.selection[i];
            free[i] = f_pred[i] + p_dot(i, y_b) - kd[i] * dot(q, y_v);
            // p_dot(i, z_k) for every k at once.
            let along = self.bridge.row_dots(&s.rows[i], z);
            let slope = self.bridge.row_dots(&s.slope_rows[i], z);
            for k in 0..NC {
                let p = kd[i] * along[k] + cd[i] * slope[k];
                operator[(i, k)] = p + kd[i] * self.contact_vehicle[i][k];
            }
        }
        // Tyre forces, with the contact set iterated for the unilateral model.
        let mut d = if self.unilateral {
            self.in_contact
        } else {
            [true; NC]
        };
        let mut forces = [0.0; NC];
        for _ in 0..=2 * NC {
            let mut system = SMatrix::<f64, NC, NC>::identity();
            let mut rhs = SVector::<f64, NC>::zeros();
            for i in 0..NC {
                if d[i] {
                    rhs[i] = free[i];
                    for k in 0..NC {
                        system[(i, k)] += ap * operator[(i, k)];
                    }
                }
            }
            let solution = system.lu().solve(&rhs).ok_or(DynamicsError::Singular(
                "the tyre contact system of a step is singular".into(),
            ))?;
            forces = std::array::from_fn(|i| solution[i]);
            if !self.unilateral {
                break;
            }
            // Would-be forces of every tyre with these accelerations: free - (1+a) op F.
            let would: [f64; NC] = std::array::from_fn(|i| {
                free[i] - ap * (0..NC).map(|k| operator[(i, k)] * forces[k]).sum::<f64>()
            });
            // A contact is closed when its normal contact would be in compression.
            let next: [bool; NC] = std::array::from_fn(|i| would[self.tyres.normal_of[i]] > 0.0);
            if next == d {
                break;
            }
            d = next;
        }
        // New accelerations.
        let mut a_b = std::mem::take(&mut s.rhs_b);
        for (i, f) in forces.iter().enumerate() {
            if *f != 0.0 {
                for (a, z) in a_b.iter_mut().zip(&s.z[i]) {
                    *a -= ap * f * z;
                }
            }
        }
        let a_v: [f64; NV] = std::array::from_fn(|j| {
            s.rhs_v[j]
                + ap * (0..NC)
                    .map(|i| forces[i] * self.vehicle_influence[i][j])
                    .sum::<f64>()
        });
        self.bridge.hht().advance(&mut self.bridge_state, &a_b);
        self.vehicle.advance(&mut self.vehicle_state, &a_v);
        s.rhs_b = a_b;
        self.tyre_forces_n = forces;
        self.in_contact = d;
        let rows = std::mem::replace(&mut s.rows, std::array::from_fn(|_| B::Row::default()));
        self.set_interaction(&rows, &forces);
        s.rows = rows;
        self.scratch = s;
        if !(self.bridge_state.is_finite() && self.vehicle_state.is_finite()) {
            return Err(DynamicsError::NonFinite {
                time_s: self.bridge_state.time_s,
            });
        }
        Ok(())
    }

    fn empty_scratch(&self) -> Scratch<B::Row, NC> {
        Scratch {
            work_b: Workspace::new(0),
            work_v: Workspace::new(0),
            rhs_b: Vec::new(),
            rhs_v: Vec::new(),
            force_b_now: Vec::new(),
            force_b_next: Vec::new(),
            u_pred: Vec::new(),
            v_pred: Vec::new(),
            rows: std::array::from_fn(|_| B::Row::default()),
            slope_rows: std::array::from_fn(|_| B::Row::default()),
            z: std::array::from_fn(|_| Vec::new()),
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
