//! `wvbi modes`: modal analysis of a bridge file.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args as ClapArgs;
use wvbi::config::SourceFile;
use wvbi::model::bridge::DOF_NAMES;
use wvbi::model::{self, Bridge, ModalParams, ModeRequest};

/// Arguments of `wvbi modes`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The bridge description (TOML).
    pub bridge: PathBuf,
    /// How many of the lowest modes (default 10).
    #[arg(long, conflicts_with = "below_hz")]
    pub count: Option<usize>,
    /// All modes below this frequency, Hz.
    #[arg(long)]
    pub below_hz: Option<f64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// With --json: add each mode's mass-normalised shape (phi^T M phi = 1), per node the six
    /// components ux uy uz rx ry rz, every node included (rigid-link slaves expanded, fixed DOFs 0).
    #[arg(long, requires = "json")]
    pub shapes: bool,
}

/// Runs `wvbi modes`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let request = match (args.count, args.below_hz) {
        (Some(0), _) => anyhow::bail!("--count 0 asks for no modes: give a positive count"),
        (Some(n), _) => ModeRequest::Count(n),
        (None, Some(f)) if f > 0.0 && f.is_finite() => ModeRequest::BelowHz(f),
        (None, Some(f)) => anyhow::bail!("--below-hz {f} must be a positive frequency in Hz"),
        (None, None) => ModeRequest::Count(10),
    };
    let source = SourceFile::read(&args.bridge)?;
    let bridge = Bridge::from_source(&source)?;
    let (fe, modes, summary) = model::analyse_modes(&bridge, request, ModalParams::default())
        .with_context(|| format!("modal analysis of {}", args.bridge.display()))?;
    if args.json {
        let mut out = serde_json::json!({ "modes": summary });
        if args.shapes {
            let shapes = model::export::node_shapes(&fe, &modes);
            for (m, shape) in out["modes"]
                .as_array_mut()
                .into_iter()
                .flatten()
                .zip(shapes)
            {
                m["shape"] = serde_json::json!(shape);
            }
            out["nodes"] = bridge.nodes.iter().map(|n| n.id.clone()).collect();
            out["shape_components"] = serde_json::json!(DOF_NAMES);
        }
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    outln!(
        "{} ({} nodes, {} members)",
        if bridge.name.is_empty() {
            "bridge"
        } else {
            &bridge.name
        },
        bridge.nodes.len(),
        bridge.members.len()
    );
    outln!(
        "{:>4} {:>10}  {:<12} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6}",
        "mode",
        "freq_hz",
        "kind",
        "m_x",
        "m_y",
        "m_z",
        "m_rx",
        "m_ry",
        "m_rz"
    );
    for m in &summary {
        let f = &m.effective_mass_fraction;
        outln!(
            "{:>4} {:>10.4}  {:<12} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3}",
            m.index,
            m.frequency_hz,
            m.kind.as_str(),
            f.x,
            f.y,
            f.z,
            f.rx,
            f.ry,
            f.rz
        );
    }
    Ok(())
}
