//! `wvbi mesh`: the expanded finite-element model as JSON, complete enough to rebuild it elsewhere,
//! or (`--opensees OUT.py`) as an OpenSeesPy script that builds the same model.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args as ClapArgs;
use wvbi::config::{SourceFile, write_atomic};
use wvbi::model::Bridge;
use wvbi::model::bridge::DOF_NAMES;
use wvbi::model::export::opensees_script;

/// Arguments of `wvbi mesh`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The bridge description (TOML).
    pub bridge: PathBuf,
    /// Print JSON (the only format so far; accepted for symmetry with the other commands).
    #[arg(long)]
    pub json: bool,
    /// Write an OpenSeesPy script building the same model (it prints its frequencies; see its
    /// header) to this file instead of printing JSON.
    #[arg(long, value_name = "OUT.py", conflicts_with = "json")]
    pub opensees: Option<PathBuf>,
}

/// Runs `wvbi mesh`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let source = SourceFile::read(&args.bridge)?;
    let bridge = Bridge::from_source(&source)?;
    if let Some(path) = &args.opensees {
        let script = opensees_script(&bridge)
            .with_context(|| format!("OpenSees export of {}", args.bridge.display()))?;
        write_atomic(path, script.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        eprintln!(
            "wrote {} ({} nodes, {} members): python3 {} [N_MODES] [--json OUT.json]",
            path.display(),
            bridge.nodes.len(),
            bridge.members.len(),
            path.display()
        );
        return Ok(());
    }
    let id = |i: usize| bridge.nodes[i].id.clone();
    let members: Vec<_> = bridge
        .members
        .iter()
        .map(|m| {
            let [x, y, z] = m.axes.axes;
            serde_json::json!({
                "id": m.id, "nodes": [id(m.nodes[0]), id(m.nodes[1])], "group": m.group,
                "section": m.section, "material": m.material, "properties": m.properties,
                "length_m": m.axes.length_m,
                "local_x": [x.x, x.y, x.z], "local_y": [y.x, y.y, y.z], "local_z": [z.x, z.y, z.z],
            })
        })
        .collect();
    let supports: Vec<_> = bridge
        .fixed
        .iter()
        .enumerate()
        .filter(|(_, f)| f.iter().any(|x| *x))
        .map(|(n, f)| {
            let fixed: Vec<&str> = (0..6).filter(|d| f[*d]).map(|d| DOF_NAMES[d]).collect();
            serde_json::json!({ "node": id(n), "fixed": fixed })
        })
        .collect();
    let springs: Vec<_> = bridge
        .springs
        .iter()
        .map(|s| serde_json::json!({ "node": id(s.node), "to_node": s.to_node.map(id), "stiffness": {
            "kx_npm": s.stiffness[0], "ky_npm": s.stiffness[1], "kz_npm": s.stiffness[2],
            "krx_nmprad": s.stiffness[3], "kry_nmprad": s.stiffness[4], "krz_nmprad": s.stiffness[5] } }))
        .collect();
    let links: Vec<_> = bridge
        .rigid_links
        .iter()
        .map(|l| serde_json::json!({ "master": id(l.master), "slaves": l.slaves.iter().map(|s| id(*s)).collect::<Vec<_>>() }))
        .collect();
    let masses: Vec<_> = bridge
        .masses
        .iter()
        .map(|m| serde_json::json!({ "node": id(m.node), "mass_kg": m.mass_kg, "rotary_inertia_kgm2": m.rotary_inertia_kgm2 }))
        .collect();
    let out = serde_json::json!({
        "name": bridge.name,
        "units": "SI (m, kg, s, N, Pa)",
        "element": "two-node 3D frame, Euler-Bernoulli (Timoshenko where shear areas are given), consistent mass",
        "nodes": bridge.nodes,
        "members": members,
        "supports": supports,
        "springs": springs,
        "rigid_links": links,
        "lumped_masses": masses,
        "damping": bridge.damping,
        "deck": bridge.deck.as_ref().map(|d| serde_json::json!({
            "path": d.path.iter().map(|n| id(*n)).collect::<Vec<_>>(), "lanes": d.lanes,
            "sidewalk_offset_m": d.sidewalk_offset_m, "half_width_m": d.half_width_m,
            "control_points": d.control_points, "approach_west_length_m": d.approach_west_length_m,
            "approach_east_length_m": d.approach_east_length_m })),
    });
    outln!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
