//! The bridge: description file -> validated bridge -> finite-element model -> modes.
//!
//! - [`input`]: the raw TOML form (serde, unknown fields are errors);
//! - [`arch`]: expansion of the parametric arch bridge;
//! - [`parts`]: the plain data of a validated bridge (nodes, members, deck, damping, ...);
//! - [`bridge`]: validation and cross-checks, resolved properties ([`Bridge`]);
//! - [`geometry`]: members that fold back on each other or overlap in space;
//! - [`element`]: the 12-DOF frame element;
//! - [`assembly`]: sparse K and M in reduced coordinates (supports removed, rigid links eliminated);
//! - [`modal`]: shift-invert block Krylov-Schur (thick-restart block Lanczos), static solves;
//! - [`classify`]: mode kinds and effective masses;
//! - [`calibrate`]: modal updating of declared parameters;
//! - [`field`]: the displacement field inside a member (shape functions), in reduced DOFs.
//! - [`loads`]: point forces on members as consistent nodal forces.
//! - [`export`]: the model as an OpenSeesPy script (an independent code's check).
//! - [`site`]: the ground under the bridge (`[site]`);
//! - [`wind_points`]: member chains, the wind field's points.
//!
//! No IO here: callers read files into [`crate::config::SourceFile`].

pub mod arch;
pub mod assembly;
pub mod bridge;
mod bridge_check;
pub mod calibrate;
pub mod classify;
pub mod element;
pub mod export;
pub mod field;
pub mod geometry;
pub mod input;
pub mod loads;
pub mod modal;
pub mod parts;
pub mod site;
pub mod wind_points;

pub use assembly::{FeModel, assemble};
pub use bridge::Bridge;
pub use classify::{ModeKind, ModeSummary};
pub use modal::{ModalError, ModalParams, ModeRequest, Modes};

/// Modes of a bridge with their kinds and effective masses.
pub fn analyse_modes(
    bridge: &Bridge,
    request: ModeRequest,
    params: ModalParams,
) -> Result<(FeModel, Modes, Vec<ModeSummary>), ModalError> {
    let model = assemble(bridge);
    let modes = modal::solve(&model, request, params, |i| model.dof_name(bridge, i))?;
    let summary = classify::summarize(bridge, &model, &modes);
    Ok((model, modes, summary))
}
