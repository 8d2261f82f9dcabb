//! The HHT-alpha method (Hilber, Hughes and Taylor 1977) for M a + C v + K u = f(t).
//!
//! Equilibrium is enforced at t_{n+1+alpha} with the Newmark updates:
//!
//! ```text
//! M a_{n+1} + (1 + alpha) (C v_{n+1} + K u_{n+1}) - alpha (C v_n + K u_n)
//!     = (1 + alpha) f_{n+1} - alpha f_n
//! u_{n+1} = u_n + dt v_n + dt^2 [(1/2 - beta) a_n + beta a_{n+1}]
//! v_{n+1} = v_n + dt [(1 - gamma) a_n + gamma a_{n+1}]
//! ```
//!
//! with alpha in [-1/3, 0], gamma = 1/2 - alpha, beta = (1 - alpha)^2 / 4: second-order accurate,
//! unconditionally stable, spectral radius (1 + alpha) / (1 - alpha) as omega dt -> infinity.
//! Substituting the updates gives one linear solve per step for a_{n+1} with the constant
//! effective matrix
//!
//! ```text
//! A = M + (1 + alpha) gamma dt C + (1 + alpha) beta dt^2 K
//! r = (1 + alpha) f_{n+1} - alpha f_n - C [v_n + (1 + alpha) (1 - gamma) dt a_n]
//!     - K [u_n + (1 + alpha) (dt v_n + (1/2 - beta) dt^2 a_n)]
//! ```
//!
//! A is factorised once ([`Hht::new`]); a step is two products (C, K) and one solve: O(nnz).
//! A coupled solver that adds a few contact DOFs calls the three parts itself:
//! [`Hht::effective_rhs`], its own solve (the factor [`Hht::factor`] plus a low-rank correction),
//! then [`Hht::advance`].

use super::DynamicsError;
use super::matrix::{Factor, FactorKind, SystemMatrix};

/// Integrator settings (faer style: a parameter struct with defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HhtParams {
    /// alpha in [-1/3, 0]; 0 is the trapezoidal rule (no numerical damping).
    pub alpha: f64,
    /// Constant time step, s.
    pub time_step_s: f64,
}

impl Default for HhtParams {
    /// alpha = -0.05 (the commonly used value), dt = 0.001 s (the paper's step).
    fn default() -> Self {
        HhtParams {
            alpha: -0.05,
            time_step_s: 1e-3,
        }
    }
}

/// The scheme's constants for one (alpha, dt).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HhtCoefficients {
    pub alpha: f64,
    /// 1/2 - alpha.
    pub gamma: f64,
    /// (1 - alpha)^2 / 4.
    pub beta: f64,
    pub time_step_s: f64,
    /// Factor of C in the effective matrix: (1 + alpha) gamma dt.
    pub damping_factor: f64,
    /// Factor of K in the effective matrix: (1 + alpha) beta dt^2.
    pub stiffness_factor: f64,
}

impl HhtCoefficients {
    /// Checks the parameters and derives the constants.
    pub fn new(params: HhtParams) -> Result<HhtCoefficients, DynamicsError> {
        let HhtParams {
            alpha,
            time_step_s: dt,
        } = params;
        if !(-1.0 / 3.0..=0.0).contains(&alpha) {
            return Err(DynamicsError::Parameter {
                name: "alpha",
                value: alpha,
                expected: "in [-1/3, 0] (HHT-alpha is unconditionally stable and second-order there)",
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DynamicsError::Parameter {
                name: "time_step_s",
                value: dt,
                expected: "a finite, positive time step",
            });
        }
        let gamma = 0.5 - alpha;
        let beta = (1.0 - alpha).powi(2) / 4.0;
        Ok(HhtCoefficients {
            alpha,
            gamma,
            beta,
            time_step_s: dt,
            damping_factor: (1.0 + alpha) * gamma * dt,
            stiffness_factor: (1.0 + alpha) * beta * dt * dt,
        })
    }
}

/// A linear system M a + C v + K u = f.
#[derive(Clone, Debug)]
pub struct LinearSystem<A> {
    pub mass: A,
    pub damping: A,
    pub stiffness: A,
}

impl<A: SystemMatrix> LinearSystem<A> {
    /// Checks that the three matrices are square and of one size.
    pub fn new(mass: A, damping: A, stiffness: A) -> Result<LinearSystem<A>, DynamicsError> {
        let n = mass.dim();
        for (name, m) in [
            ("mass", &mass),
            ("damping", &damping),
            ("stiffness", &stiffness),
        ] {
            if m.dim() != n || m.cols() != n {
                return Err(DynamicsError::Dimension(format!(
                    "the {name} matrix is {} x {}, expected {n} x {n} (the mass matrix's size)",
                    m.dim(),
                    m.cols()
                )));
            }
        }
        Ok(LinearSystem {
            mass,
            damping,
            stiffness,
        })
    }

    /// Number of DOFs.
    pub fn dof_count(&self) -> usize {
        self.mass.dim()
    }

    /// out = f - C v - K u (the unbalanced force).
    pub fn residual(&self, f: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        out.copy_from_slice(f);
        self.damping.mul_add(v, -1.0, out);
        self.stiffness.mul_add(u, -1.0, out);
    }
}

/// Displacement, velocity and acceleration at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub time_s: f64,
    pub displacement: Vec<f64>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
}

impl State {
    /// All zero.
    pub fn zeros(n: usize) -> State {
        State {
            time_s: 0.0,
            displacement: vec![0.0; n],
            velocity: vec![0.0; n],
            acceleration: vec![0.0; n],
        }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        [&self.displacement, &self.velocity, &self.acceleration]
            .iter()
            .all(|x| x.iter().all(|v| v.is_finite()))
    }
}

/// Scratch vectors of one step (a coupled solver keeps its own).
#[derive(Clone, Debug)]
pub struct Workspace {
    a: Vec<f64>,
    b: Vec<f64>,
}

impl Workspace {
    pub fn new(n: usize) -> Workspace {
        Workspace {
            a: vec![0.0; n],
            b: vec![0.0; n],
        }
    }

    /// After [`Hht::effective_rhs`] (and before [`Hht::solve_effective`], which reuses the
    /// buffer): the velocity the damping acts on, v_n + (1 + alpha)(1 - gamma) dt a_n. A
    /// coupled solver with extra damping C_x subtracts C_x times this from the rhs.
    pub fn velocity_predictor(&self) -> &[f64] {
        &self.a
    }

    /// After [`Hht::effective_rhs`]: the displacement the stiffness acts on,
    /// u_n + (1 + alpha)(dt v_n + (1/2 - beta) dt^2 a_n). A coupled solver with extra
    /// stiffness K_x subtracts K_x times this from the rhs (and adds damping_factor C_x +
    /// stiffness_factor K_x to the effective matrix, e.g. by a Woodbury update).
    pub fn displacement_predictor(&self) -> &[f64] {
        &self.b
    }
}

/// The HHT-alpha stepper of one linear system: the effective matrix factorised once.
pub struct Hht<A> {
    system: LinearSystem<A>,
    coefficients: HhtCoefficients,
    factor: Factor,
    symmetric: bool,
    work: Workspace,
    rhs: Vec<f64>,
}

impl<A: SystemMatrix> Hht<A> {
    /// Builds and factorises the effective matrix (Cholesky when M, C and K are symmetric and
    /// the effective matrix is positive definite, else LU).
    pub fn new(system: LinearSystem<A>, params: HhtParams) -> Result<Hht<A>, DynamicsError> {
        let coefficients = HhtCoefficients::new(params)?;
        let effective = A::linear_combination(&[
            (1.0, &system.mass),
            (coefficients.damping_factor, &system.damping),
            (coefficients.stiffness_factor, &system.stiffness),
        ]);
        let symmetric = effective.is_symmetric();
        let factor = effective.factor(symmetric)?;
        let n = system.dof_count();
        Ok(Hht {
            system,
            coefficients,
            factor,
            symmetric,
            work: Workspace::new(n),
            rhs: vec![0.0; n],
        })
    }

    pub fn system(&self) -> &LinearSystem<A> {
        &self.system
    }

    pub fn coefficients(&self) -> &HhtCoefficients {
        &self.coefficients
    }

    /// The factorised effective matrix M + (1 + alpha) gamma dt C + (1 + alpha) beta dt^2 K.
    pub fn factor(&self) -> &Factor {
        &self.factor
    }

    /// Whether the effective matrix is symmetric (then a Cholesky factor, if it was definite).
    pub fn is_symmetric(&self) -> bool {
        self.symmetric
    }

    /// Which factorisation was used.
    pub fn factor_kind(&self) -> FactorKind {
        self.factor.kind()
    }

    /// A state at t = 0 with the acceleration that satisfies the equation of motion:
    /// M a0 = f0 - C v0 - K u0 (M factorised once here).
    pub fn initial_state(
        &self,
        u0: Vec<f64>,
        v0: Vec<f64>,
        f0: &[f64],
    ) -> Result<State, DynamicsError> {
        let n = self.system.dof_count();
        for (name, len) in [("u0", u0.len()), ("v0", v0.len()), ("f0", f0.len())] {
            check_len(name, len, n)?;
        }
        let mut a0 = vec![0.0; n];
        self.system.residual(f0, &u0, &v0, &mut a0);
        let mass_factor = self.system.mass.factor(self.symmetric)?;
        let mut scratch = vec![0.0; n];
        mass_factor.solve_in_place(&mut a0, &mut scratch);
        Ok(State {
            time_s: 0.0,
            displacement: u0,
            velocity: v0,
            acceleration: a0,
        })
    }

    /// The effective right-hand side r of the step from `state` (see the module doc), with the
    /// force at t_n and at t_{n+1}.
    pub fn effective_rhs(
        &self,
        state: &State,
        force_now: &[f64],
        force_next: &[f64],
        work: &mut Workspace,
        rhs: &mut [f64],
    ) {
        let HhtCoefficients {
            alpha,
            gamma,
            beta,
            time_step_s: dt,
            ..
        } = self.coefficients;
        let (u, v, a) = (&state.displacement, &state.velocity, &state.acceleration);
        let ap = 1.0 + alpha;
        for i in 0..rhs.len() {
            rhs[i] = ap * force_next[i] - alpha * force_now[i];
            work.a[i] = v[i] + ap * (1.0 - gamma) * dt * a[i];
            work.b[i] = u[i] + ap * dt * (v[i] + (0.5 - beta) * dt * a[i]);
        }
        self.system.damping.mul_add(&work.a, -1.0, rhs);
        self.system.stiffness.mul_add(&work.b, -1.0, rhs);
    }

    /// Solves A a_{n+1} = r in place (r in, a_{n+1} out).
    pub fn solve_effective(&self, rhs: &mut [f64], work: &mut Workspace) {
        self.factor.solve_in_place(rhs, &mut work.a);
    }

    /// The Newmark update from `state` with the new acceleration; advances the time.
    pub fn advance(&self, state: &mut State, acceleration_next: &[f64]) {
        let HhtCoefficients {
            gamma,
            beta,
            time_step_s: dt,
            ..
        } = self.coefficients;
        for (i, a1) in acceleration_next.iter().enumerate() {
            let a0 = state.acceleration[i];
            state.displacement[i] +=
                dt * state.velocity[i] + dt * dt * ((0.5 - beta) * a0 + beta * a1);
            state.velocity[i] += dt * ((1.0 - gamma) * a0 + gamma * a1);
            state.acceleration[i] = *a1;
        }
        state.time_s += dt;
    }

    /// One step from t_n to t_{n+1} under the force at both ends.
    pub fn step(&mut self, state: &mut State, force_now: &[f64], force_next: &[f64]) {
        let mut rhs = std::mem::take(&mut self.rhs);
        let mut work = std::mem::replace(
            &mut self.work,
            Workspace {
                a: Vec::new(),
                b: Vec::new(),
            },
        );
        self.effective_rhs(state, force_now, force_next, &mut work, &mut rhs);
        self.solve_effective(&mut rhs, &mut work);
        self.advance(state, &rhs);
        self.rhs = rhs;
        self.work = work;
    }

    /// Integrates `steps` steps under a force given as a function of time, calling `observe`
    /// after every step; stops with an error at the first non-finite state.
    pub fn run(
        &mut self,
        state: &mut State,
        steps: usize,
        mut force: impl FnMut(f64, &mut [f64]),
        mut observe: impl FnMut(&State),
    ) -> Result<(), DynamicsError> {
        let n = self.system.dof_count();
        let (mut f_now, mut f_next) = (vec![0.0; n], vec![0.0; n]);
        force(state.time_s, &mut f_now);
        for _ in 0..steps {
            force(state.time_s + self.coefficients.time_step_s, &mut f_next);
            self.step(state, &f_now, &f_next);
            if !state.is_finite() {
                return Err(DynamicsError::NonFinite {
                    time_s: state.time_s,
                });
            }
            observe(state);
            std::mem::swap(&mut f_now, &mut f_next);
        }
        Ok(())
    }
}

fn check_len(name: &str, len: usize, n: usize) -> Result<(), DynamicsError> {
    if len == n {
        Ok(())
    } else {
        Err(DynamicsError::Dimension(format!(
            "{name} has {len} entries, expected {n} (the system's DOF count)"
        )))
    }
}
