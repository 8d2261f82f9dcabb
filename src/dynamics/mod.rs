//! Time integration of linear structural systems M a + C v + K u = f(t).
//!
//! - [`hht`]: the HHT-alpha stepper (effective matrix factorised once, O(nnz) steps) with the
//!   pieces a coupled solver reuses (effective right-hand side, solve, Newmark update);
//! - [`matrix`]: dense (faer `Mat`) and sparse (faer `SparseColMat`) matrices behind one trait,
//!   and their factorisations.
//!
//! No IO here.
//!
//! # Design
//!
//! Moved from ARCHITECTURE.md, which is now a map.
//!
//! ## src/dynamics: HHT-alpha for M a + C v + K u = f(t)
//!
//! - `matrix.rs`: the `SystemMatrix` trait (size, `mul_add` out += s A x, `linear_combination`,
//!   `is_symmetric`, `factor`) implemented for dense `faer::Mat<f64>` and sparse
//!   `faer::sparse::SparseColMat<usize, f64>` (`SparseMatrix`, the type of `model::FeModel`).
//!   `Factor`: dense = explicit inverse from a Cholesky (or partial-pivot LU) computed once, so a solve
//!   is one n x n product (right for the small dense cases: truck, modal coordinates); sparse = faer
//!   supernodal Cholesky when symmetric positive definite, else sparse LU.
//!   `Factor::solve_columns_in_place` solves many right-hand sides at once (influence columns).
//! - `hht.rs`: `HhtParams { alpha (default -0.05, in [-1/3, 0]), time_step_s (default 0.001) }`,
//!   `HhtCoefficients` (gamma = 1/2 - alpha, beta = (1 - alpha)^2/4, `damping_factor` =
//!   (1+alpha) gamma dt, `stiffness_factor` = (1+alpha) beta dt^2), `LinearSystem { mass, damping,
//!   stiffness }`, `State { time_s, displacement, velocity, acceleration }`, `Hht<A>`:
//!   - `Hht::new(system, params)`: builds A = M + damping_factor C + stiffness_factor K once and
//!     factorises it (Cholesky when symmetric, LU otherwise);
//!   - `initial_state(u0, v0, f0)`: a0 from M a0 = f0 - C v0 - K u0;
//!   - `step(state, f_n, f_{n+1})` = `effective_rhs` (two products) + `solve_effective` + `advance`
//!     (Newmark update): O(nnz) per step; `run(state, steps, force, observe)` stops with
//!     `DynamicsError::NonFinite` at the first non-finite state.
//!   - Equilibrium at n+1+alpha with the load (1+alpha) f_{n+1} - alpha f_n (the form of paper eq. 18a).
//! - For the coupled solver (direct form): call `effective_rhs`, then solve with `factor()` plus a
//!   low-rank correction over the few contact DOFs (Woodbury / Schur with
//!   `factor().solve_columns_in_place` of the contact influence columns, computed once per contact
//!   position set or per element), then `advance`. The contact terms to add to the effective matrix are
//!   `damping_factor C_t + stiffness_factor K_t` (see the vehicle contact map); the extra forces on
//!   the rhs use `Workspace::velocity_predictor()` / `displacement_predictor()` (read them after
//!   `effective_rhs`, before `solve_effective`). The test
//!   `a_coupled_solver_can_add_springs_by_a_woodbury_update_without_refactoring` is a worked example
//!   (equal to an integrator built on the full matrices within 1e-13).
//!
//! Tests (`tests/dynamics_hht.rs`, oracles): the code's one-step map equals the closed-form
//! amplification matrix A(Omega, xi, alpha) (1e-12, 4 alphas x 2 xi x 5 Omega); measured frequency and
//! decay from free-vibration histories vs the series of the exact eigenvalues
//! (T_bar/T - 1 = (2 - 6a - 9a^2)/24 Omega^2, xi_bar = -a (1+a)^2 Omega^3 / 8, plus next terms; tolerance
//! the truncation order); alpha = 0 gives exactly Omega_bar = 2 atan(Omega/2) (1e-9); spectral radius
//! <= 1 for Omega in [1e-3, 1e4] and -> (1+a)/(1-a) (derived from the Omega -> infinity characteristic
//! polynomial; 1e-8, and 1e-4 at a = -1/3 where the root is triple); second-order convergence (rate 2
//! +- 0.03); a forced damped SDOF against its analytic response (1e-3 of the peak); a damped 3-DOF
//! chain loses energy at every step, sparse == dense (1e-12); bad alpha / dt / sizes are errors.

pub mod hht;
pub mod matrix;

pub use hht::{Hht, HhtCoefficients, HhtParams, LinearSystem, State, Workspace};
pub use matrix::{Factor, FactorKind, SparseMatrix, SystemMatrix};

/// Why an integration could not be set up or went wrong.
#[derive(Debug, thiserror::Error)]
pub enum DynamicsError {
    /// A parameter outside its range.
    #[error("integrator parameter `{name}` = {value}: expected {expected}")]
    Parameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// Matrices or vectors of inconsistent sizes.
    #[error("inconsistent sizes: {0}")]
    Dimension(String),
    /// The effective (or mass) matrix could not be factorised.
    #[error("cannot factorise: {0}")]
    Singular(String),
    /// The state stopped being finite.
    #[error("the state became non-finite at t = {time_s} s (unstable input or a bad parameter)")]
    NonFinite { time_s: f64 },
}
