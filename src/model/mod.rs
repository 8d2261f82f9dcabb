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
//!
//! # Design
//!
//! Moved from ARCHITECTURE.md, which is now a map.
//!
//! - `input`: the raw TOML (`data/bridges/FORMAT.md` documents every field); `arch`: expansion of the
//!   parametric `[arch_bridge]` (deck spine, approach piers each a straight stem from its own base
//!   to the deck, or with `pier_column_spacing_m` two columns across the bridge whose tops are rigid
//!   slaves of the deck node, two polygonal ribs, columns tied to the deck by rigid links, abutment
//!   springs; `tests/twin_columns.rs` checks the twin pier against the portal's hand stiffness);
//!   `bridge`: validation and cross-checks into `Bridge` (`Bridge::from_raw`; the names `[arch_bridge]`
//!   uses, materials, sections, each member, the rigid links and the deck in `bridge_check`; every error located by
//!   `config::SourceFile::error_at`; errors in generated items are reported at the `arch_bridge`
//!   parameter that made them); `geometry`: members on one line sharing a stretch of it (a chain
//!   folding back on itself, or an overlap) are an error naming both (a sweep over x-sorted members).
//! - `element`: two-node 3D frame element, 12 DOFs (ux uy uz rx ry rz per node), Euler-Bernoulli or
//!   Timoshenko stiffness, consistent mass with torsional inertia and non-structural mass, local axes
//!   from a reference vector and roll angle (local z in the x-ref plane, y = z x x).
//! - `assembly`: reduced coordinates: supports remove DOFs, rigid links are eliminated exactly
//!   (each full DOF maps to a short list of (reduced DOF, coefficient): K_red = T^T K T without
//!   forming T); faer sparse K and M from triplets.
//! - `modal`: lowest modes by shift-invert block Krylov-Schur (thick-restart block Lanczos,
//!   `modal/krylov.rs`): A = (K - sigma M)^-1 M with sigma just below zero (sparse supernodal
//!   Cholesky, faer), blocks of 8 vectors (repeated eigenvalues of symmetric structures found
//!   directly), basis max(2p, p + 8) in whole blocks (at least p + 1 in blocks plus a block), full
//!   reorthogonalisation in the M inner product (a local pass, then full classical Gram-Schmidt
//!   passes), thick restart keeping the p wanted Ritz pairs and half of the rest, always at least one
//!   past the p-th (ARPACK/SLEPc practice: a pair split by the count would otherwise stall); converged when every wanted pair has ||A x - theta x||_M <=
//!   1e-10 theta (bounds the relative error of omega^2 by 1e-10, in practice its square), checked
//!   after every block once near convergence. The 8-column solves use a row-wise substitution with
//!   faer's supernodal factor (`modal/block_solve.rs`, vectorised through pulp, fused multiply-adds:
//!   the same bytes on every processor); M products by rows. `BelowHz` grows the basis in place until
//!   a converged mode lies above the cutoff; models too small for a Krylov basis (or asking for
//!   more than half the motions with mass) are solved densely. Sequential by default
//!   (`ModalParams::parallelism`). Benchmark (`cargo bench --bench modal`, one core, idle
//!   machine): the 6,000-DOF frame's 50 modes 250 ms median (goal 0.3 s) against 63.7 ms for the
//!   in-process factor + 100-column solve baseline (ratio 3.9; subspace iteration was 1.13 s, ratio
//!   14); the Wild Bridge 8.9 ms against 1.7 ms (was 48 ms).
//!   Mechanisms diagnosed (DOFs with no stiffness, zero-frequency modes: the moving DOFs are named);
//!   static solves.
//! - `classify`: mode kind from the deck's motion (shares of ux, uy, uz and half-width x rx; >= 0.6
//!   names the kind, else mixed) and effective modal mass fractions (rigid-body vectors of the free
//!   DOFs; rotations about the node centroid).
//! - `calibrate`: modal updating of the file's declared `[calibration]` parameters, each with a
//!   nominal value from the stated geometry and material and bounds as ratios of it (default
//!   0.5-2x): pairing by kind and order, squared relative errors plus penalties for unpaired targets
//!   and for intruding modes, log-scaled bounded Nelder-Mead with restarts; edits the file text with
//!   toml_edit (comments kept), so any numeric field can be a parameter. The outcome gives per
//!   parameter nominal, calibrated, ratio and whether it ended at a bound (`wvbi calibrate` then
//!   refuses `--write` without `--accept-bounds`); a target without a mode of its kind in the
//!   starting model is an error at its line.
//! - `export`: the model for other codes. `opensees_script(&Bridge)` writes an OpenSeesPy script of
//!   the same model (`wvbi mesh --opensees OUT.py`; `python3 OUT.py [N] [--json F]` prints the
//!   frequencies, writes eigenvectors): `elasticBeamColumn -cMass` with `geomTransf Linear` vecxz =
//!   wvbi's local z; the torsional mass matched by J' = A I_r / m, G' = G J / J' (OpenSees' m J / A);
//!   Timoshenko members as `ElasticTimoshenkoBeam` (stiffness) plus a zero-stiffness
//!   `elasticBeamColumn` twin carrying wvbi's Euler-Bernoulli consistent mass; springs `zeroLength`;
//!   rigid links `rigidLink beam` (Transformation handler); `fix`; lumped masses summed per node.
//!   `node_shapes` expands mass-normalised modes to every node (`wvbi modes --json --shapes`).
//!   `tests/opensees_export.rs` runs the script when openseespy imports: the first 20 frequencies
//!   within 0.1 % and MAC > 0.99 per cluster of repeated frequencies, on a hand-written frame with
//!   every item kind and on the Wild Bridge.
//! - `wild_bridge.toml`: assumed geometry (every assumption commented, with its source), calibrated
//!   against `wild_bridge_modes.csv` (paper Table 2) within 0.5-2x of each parameter's nominal
//!   value: the three vertical modes within 5 %, the lateral ones not yet (L1 +21 %, L2 +11 %, a
//!   torsional mode where L3 should be; the file's header lists the assumptions the frequencies
//!   contradict). Twin-column piers (tried, not shipped: L1 +12 %, L2 +13 %, L3 +19 % with six
//!   parameters at bounds instead of four) do not remove the contradiction: in every variant the
//!   deck's lateral I ends at 0.5x the slab's and the piers' lateral I at 0.5x; the short outer
//!   piers (assumed 7 m) are the stronger lever (single stems 12/16 m tall: L1 +7.6 %, L2 +4.7 %). Mesh convergence: all `[arch_bridge]` element counts x10 move the first 10
//!   frequencies by < 0.2 % (`tests/wild_bridge.rs`); OpenSeesPy on `wvbi mesh --json` gives the
//!   same first 10 frequencies to 4 digits.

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
pub mod identifiability;
pub mod input;
pub mod loads;
pub mod modal;
pub mod pairing;
pub mod parts;
pub mod site;
pub mod site_facts;
pub mod wind_points;

pub use assembly::{FeModel, assemble};
pub use bridge::Bridge;
pub use classify::{ModeKind, ModeSummary};
pub use modal::{ModalError, ModalParams, ModeRequest, Modes};
pub use parts::{DeckSensor, SensorDirection};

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
