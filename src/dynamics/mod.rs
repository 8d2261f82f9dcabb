//! Time integration of linear structural systems M a + C v + K u = f(t).
//!
//! - [`hht`]: the HHT-alpha stepper (effective matrix factorised once, O(nnz) steps) with the
//!   pieces a coupled solver reuses (effective right-hand side, solve, Newmark update);
//! - [`matrix`]: dense (faer `Mat`) and sparse (faer `SparseColMat`) matrices behind one trait,
//!   and their factorisations.
//!
//! No IO here.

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
