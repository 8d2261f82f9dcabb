//! Why an eigen solution (or a static solve) failed.

/// Why the eigen solution failed.
#[derive(Debug, thiserror::Error)]
pub enum ModalError {
    #[error("the model has no free DOFs (everything is fixed)")]
    Empty,
    #[error("the structure is a mechanism: {0}")]
    Mechanism(String),
    #[error(
        "DOFs with neither stiffness nor mass: {0}; the eigen solver needs mass or stiffness on every DOF"
    )]
    Singular(String),
    #[error(
        "the eigen solver did not converge in {iterations} restarts (largest relative residual {change:.2e}, \
         wanted {tolerance:.0e}); ask for fewer modes or raise the limit"
    )]
    NotConverged {
        iterations: usize,
        change: f64,
        tolerance: f64,
    },
    #[error("the factorisation of K - sigma M failed: {0}")]
    Factorisation(String),
    #[error("asked for {asked} modes but the model has only {available} DOFs")]
    TooMany { asked: usize, available: usize },
    #[error(
        "asked for {asked} modes but only {available} motions of the model carry mass (the others have infinite frequency)"
    )]
    Massless { asked: usize, available: usize },
}
