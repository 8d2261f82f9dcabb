//! `wvbi identify --setups`: the identified setups merged into one record by PoSER
//! (`analysis::multisetup`), compared with the bridge model at every setup's sensors, printed
//! and put on the page.

use anyhow::Context as _;

use wvbi::analysis::identify::IdentifiedLog;
use wvbi::analysis::model_match::{self, ModelComparison};
use wvbi::analysis::multisetup::{self, MergedLogs};
use wvbi::oma::PairingParams;
use wvbi::table::{IdentifiedModeRow, SetupModeRow};

use super::identify::{Shared, print_comparison};

/// The merged record's rows and page section.
pub(super) struct MergedOutput {
    pub modes: Vec<IdentifiedModeRow>,
    pub setups: Vec<SetupModeRow>,
    pub section: String,
}

/// Merges the identified setups, compares the merged modes with the model, prints them.
pub(super) fn merge(logs: Vec<IdentifiedLog>, ctx: &Shared) -> anyhow::Result<MergedOutput> {
    let merged = multisetup::merge_logs(logs, &PairingParams::default())
        .context("cannot merge the setups")?;
    let model = match (ctx.bridge, ctx.solved) {
        (Some((b, name)), Some(solved)) => Some(
            compare(&merged, b, name, solved, ctx)
                .with_context(|| format!("cannot compare {} with {name}", merged.record))?,
        ),
        _ => None,
    };
    print_merged(&merged)?;
    if let Some(c) = &model {
        let modes = merged.merged.modes.iter();
        print_comparison(modes.map(|m| (m.frequency_hz, m.damping_ratio)), c)?;
    }
    Ok(MergedOutput {
        modes: multisetup::mode_rows(&merged, model.as_ref()),
        setups: multisetup::setup_rows(&merged),
        section: wvbi::report::identify::setups_section(&merged, model.as_ref()),
    })
}

/// The model's modes at every merged sensor, each merged mode's partner.
fn compare(
    merged: &MergedLogs,
    bridge: &wvbi::model::Bridge,
    name: &str,
    solved: &model_match::BridgeModes,
    ctx: &Shared,
) -> anyhow::Result<ModelComparison> {
    let first = merged.setups[0].log_path.as_str();
    let record = (first, &merged.channels[..], &merged.origins[..]);
    let sensors = model_match::sensors(record, bridge, name, ctx.map)?;
    let modes = solved.at(&sensors)?;
    let partners = (merged.merged.modes.iter())
        .map(|m| model_match::best_partner(&m.shape, &modes))
        .collect();
    Ok(ModelComparison { modes, partners })
}

fn print_merged(m: &MergedLogs) -> anyhow::Result<()> {
    let n = m.setups.len();
    outln!(
        "{}: {n} setups merged (PoSER), {} channels, references {}; {} modes found in every setup",
        m.record,
        m.channels.len(),
        m.merged.references.join(", "),
        m.merged.modes.len()
    );
    for (k, s) in m.setups.iter().enumerate() {
        let own: Vec<&str> = (m.merged.channels.iter())
            .filter(|c| c.setups == [k])
            .map(|c| c.name.as_str())
            .collect();
        outln!(
            "  setup {} ({}): roving {}",
            k + 1,
            s.log_path,
            own.join(", ")
        );
    }
    let shared: Vec<&str> = (m.merged.channels.iter())
        .filter(|c| c.setups.len() > 1 && c.setups.len() < n)
        .map(|c| c.name.as_str())
        .collect();
    if !shared.is_empty() {
        outln!(
            "  in some setups only (averaged, not references): {}",
            shared.join(", ")
        );
    }
    outln!("  mode  frequency_hz (spread)  damping_ratio (spread)  per setup: hz (reference MAC)");
    for (j, mode) in m.merged.modes.iter().enumerate() {
        let per: Vec<String> = (0..n)
            .map(|k| {
                let f = m.setup_mode(j, k).ssi.frequency_hz;
                format!("{f:.4} ({:.3})", mode.parts[k].reference_mac)
            })
            .collect();
        outln!(
            "  {:>4}  {:>8.4} ({:.4})      {:.4} ({:.4})         {}",
            j + 1,
            mode.frequency_hz,
            mode.frequency_spread_hz,
            mode.damping_ratio,
            mode.damping_spread,
            per.join("  ")
        );
    }
    Ok(())
}
