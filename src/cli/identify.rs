//! `wvbi identify`: operational modal analysis of logs' deck accelerometers (SSI-COV with a
//! stabilization diagram, automatic mode selection, FDD cross-check) into the tables
//! `identified_modes` and `stabilization`.

use anyhow::Context;
use clap::Args as ClapArgs;

use wvbi::analysis::ChannelMap;
use wvbi::analysis::identify::{self, IdentifiedLog, IdentifyOptions};
use wvbi::analysis::map::Axis;
use wvbi::analysis::model_match::{self, ModelComparison, Sensor};
use wvbi::config::SourceFile;
use wvbi::model::Bridge;
use wvbi::oma::OmaParams;
use wvbi::table;

/// Arguments of `wvbi identify`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// MCAP logs (wvbi's own, or any through --map); each is identified on its own.
    #[arg(required = true)]
    pub logs: Vec<std::path::PathBuf>,
    /// The LOGs are the setups of one survey (roving sensors moved between setups, reference
    /// sensors in all of them, at the same place under the same name): each is identified on
    /// its own, its modes paired with the first LOG's (frequency within 5 %, MAC at the
    /// references >= 0.9), their shapes scaled to the first's at the references (PoSER) and
    /// merged into one record over every sensor: identified_modes holds the merged modes (with
    /// --bridge compared with the model at every sensor), setup_modes each setup's part.
    #[arg(long)]
    pub setups: bool,
    /// Output folder: the tables go to DIR/tables/{identified_modes,stabilization}.parquet, the
    /// figures (SVG) to DIR/report/: RECORD_stabilization.svg, with --bridge RECORD_mode_K.svg;
    /// DIR/report/identify.html shows the modes and the figures; with --setups also
    /// DIR/tables/setup_modes.parquet.
    #[arg(long)]
    pub out: std::path::PathBuf,
    /// Channel map (TOML) for logs wvbi did not write; its `kind = "deck"` signals are used.
    #[arg(long)]
    pub map: Option<std::path::PathBuf>,
    /// The lowest frequency of interest, Hz: the record must hold 500 of its periods.
    #[arg(long)]
    pub min_frequency_hz: f64,
    /// The highest frequency of interest, Hz (default: the Nyquist frequency); logs sampled
    /// faster than 2.5 times it are decimated.
    #[arg(long)]
    pub max_frequency_hz: Option<f64>,
    /// The highest SSI model order (even).
    #[arg(long, default_value_t = 60)]
    pub max_order: usize,
    /// SSI block rows (default: lags spanning 2.5 periods of the lowest frequency).
    #[arg(long)]
    pub block_rows: Option<usize>,
    /// A bridge file: each identified mode is paired with the model mode of the highest MAC at
    /// the sensors (columns model_* of identified_modes).
    #[arg(long)]
    pub bridge: Option<std::path::PathBuf>,
    /// How many of the model's lowest modes the identified ones are compared with.
    #[arg(long, default_value_t = 20)]
    pub model_modes: usize,
    /// The deck axes used.
    #[arg(long, value_delimiter = ',', default_value = "vertical,lateral")]
    pub axes: Vec<String>,
}

fn axis(name: &str) -> anyhow::Result<Axis> {
    match name {
        "vertical" => Ok(Axis::Vertical),
        "lateral" => Ok(Axis::Lateral),
        "longitudinal" => Ok(Axis::Longitudinal),
        other => {
            anyhow::bail!("--axes: `{other}` is not an axis (vertical, lateral, longitudinal)")
        }
    }
}

/// What every log's report needs: the bridge and its solved modes, the map, the figures' folder,
/// and the batch every file is written through (synced together at the end).
pub(super) struct Shared<'a> {
    pub bridge: Option<&'a (Bridge, String)>,
    pub solved: Option<&'a model_match::BridgeModes<'a>>,
    pub map: Option<&'a ChannelMap>,
    pub report: std::path::PathBuf,
    pub batch: &'a wvbi::config::SyncBatch,
}

fn options(args: &Args) -> anyhow::Result<IdentifyOptions> {
    let mut oma = OmaParams::new(args.min_frequency_hz);
    oma.max_frequency_hz = args.max_frequency_hz;
    oma.ssi.max_order = args.max_order;
    oma.ssi.block_rows = args.block_rows;
    let mut options = IdentifyOptions::new(oma);
    options.axes = args
        .axes
        .iter()
        .map(|a| axis(a))
        .collect::<Result<_, _>>()?;
    Ok(options)
}

/// Runs `wvbi identify`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let map = match &args.map {
        Some(p) => Some(ChannelMap::read(p)?),
        None => None,
    };
    let options = options(&args)?;
    if args.setups && args.logs.len() < 2 {
        let e = wvbi::oma::MultiSetupError::TooFewSetups {
            setups: args.logs.iter().map(|p| p.display().to_string()).collect(),
        };
        return Err(e).context("--setups");
    }
    // The model (its file read and parsed, its modes solved) does not depend on the logs: done
    // beside the identifications.
    let parsed = std::sync::OnceLock::<anyhow::Result<(Bridge, String)>>::new();
    let (solved, identified) = rayon::join(
        || {
            let p = args.bridge.as_ref()?;
            let read = || -> anyhow::Result<_> {
                Ok((
                    Bridge::from_source(&SourceFile::read(p)?)?,
                    p.display().to_string(),
                ))
            };
            let (b, name) = parsed.get_or_init(read).as_ref().ok()?;
            Some(model_match::BridgeModes::solve(b, name, args.model_modes))
        },
        || {
            (args.logs.iter())
                .map(|path| identify::identify_log(path, map.as_ref(), &options))
                .collect::<Vec<_>>()
        },
    );
    // A bridge file that cannot be read is reported first, as before the identifications.
    if let Some(Err(_)) = parsed.get() {
        drop(solved);
        let error = parsed.into_inner().and_then(Result::err);
        return Err(error.unwrap_or_else(|| anyhow::anyhow!("cannot read the bridge")));
    }
    let bridge = parsed.get().and_then(|r| r.as_ref().ok());
    let solved = solved.transpose();
    let mut identified = identified.into_iter();
    let first = identified.next().expect("clap requires a log");
    let first = first.with_context(|| "cannot identify the modes".to_string())?;
    let solved = solved.with_context(|| {
        let name = bridge.as_ref().map_or("", |(_, n)| n.as_str());
        format!("cannot compare {} with {name}", first.log_path)
    })?;
    let logs = (std::iter::once(Ok(first)).chain(identified))
        .collect::<Result<Vec<_>, _>>()
        .with_context(|| "cannot identify the modes".to_string())?;
    // Every file is written unsynced first and all are synced together at the end: their waits
    // on the disk overlap (a few ms each on a shared disk) instead of adding up.
    let batch = wvbi::config::SyncBatch::default();
    let ctx = Shared {
        bridge,
        solved: solved.as_ref(),
        map: map.as_ref(),
        report: args.out.join("report"),
        batch: &batch,
    };
    let mut files = Vec::new();
    let mut sections = Vec::new();
    let mut modes = Vec::new();
    let mut poles = Vec::new();
    for log in &logs {
        let model = report_log(&ctx, log, &mut sections, &mut files)?;
        if !args.setups {
            modes.extend(identify::mode_rows(log, model.as_ref()));
        }
        poles.extend(identify::stabilization_rows(log));
    }
    let mut setup_rows = Vec::new();
    if args.setups {
        let merged = super::identify_setups::merge(logs, &ctx)?;
        modes = merged.modes;
        setup_rows = merged.setups;
        sections.push(merged.section);
    }
    files.push(wvbi::report::identify::write_page(
        &batch,
        &ctx.report,
        &sections,
    )?);
    let mut tables = vec![
        table::write_table_into(&batch, &args.out, &modes),
        table::write_table_into(&batch, &args.out, &poles),
    ];
    if args.setups {
        tables.push(table::write_table_into(&batch, &args.out, &setup_rows));
    }
    for path in tables {
        files.push(path.with_context(|| format!("cannot write under {}", args.out.display()))?);
    }
    (batch.persist())
        .map_err(|(path, e)| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
    for path in files {
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// One log's figures (their paths into `files`), page section (into `sections`) and printout; its comparison with the
/// model when a bridge was given.
fn report_log(
    ctx: &Shared,
    log: &IdentifiedLog,
    sections: &mut Vec<String>,
    files: &mut Vec<std::path::PathBuf>,
) -> anyhow::Result<Option<ModelComparison>> {
    let model = match (ctx.bridge, ctx.solved) {
        (Some((b, name)), Some(solved)) => Some(
            compare(log, b, name, solved, ctx.map)
                .with_context(|| format!("cannot compare {} with {name}", log.log_path))?,
        ),
        _ => None,
    };
    let figures = model.as_ref().map(|(c, s)| (c, &s[..]));
    let written = wvbi::report::identify::write_figures(ctx.batch, &ctx.report, log, figures)?;
    files.extend(written.iter().cloned());
    let model = model.map(|(c, _)| c);
    sections.push(wvbi::report::identify::page_section(
        log,
        model.as_ref(),
        &written,
    ));
    outln!(
        "{} ({}): {} channels, {:.0} s at {} Hz (decimated by {}), {} block rows, {} modes",
        log.record,
        log.log_path,
        log.channels.len(),
        log.duration_s,
        log.sample_rate_hz,
        log.decimation,
        log.identification.block_rows,
        log.identification.modes.len()
    );
    outln!("  mode  frequency_hz (sd)      damping_ratio (sd)   poles  fdd_hz   fdd_mac");
    for (k, m) in log.identification.modes.iter().enumerate() {
        let (fdd_hz, fdd_mac) = m
            .fdd
            .as_ref()
            .map_or((f64::NAN, f64::NAN), |p| (p.frequency_hz, p.mac));
        outln!(
            "  {:>4}  {:>8.4} ({:.4})     {:.4} ({:.4})      {:>5}  {:>7.4}  {:.3}",
            k + 1,
            m.ssi.frequency_hz,
            m.ssi.frequency_sd_hz,
            m.ssi.damping_ratio,
            m.ssi.damping_ratio_sd,
            m.ssi.poles,
            fdd_hz,
            fdd_mac
        );
    }
    if let Some(c) = &model {
        let modes = log.identification.modes.iter();
        print_comparison(modes.map(|m| (m.ssi.frequency_hz, m.ssi.damping_ratio)), c)?;
    }
    Ok(model)
}

/// The model's modes at the log's sensors and each identified mode's partner.
fn compare(
    log: &IdentifiedLog,
    bridge: &Bridge,
    name: &str,
    solved: &model_match::BridgeModes,
    map: Option<&ChannelMap>,
) -> anyhow::Result<(ModelComparison, Vec<Sensor>)> {
    let record = (log.log_path.as_str(), &log.channels[..], &log.origins[..]);
    let sensors = model_match::sensors(record, bridge, name, map)?;
    let modes = solved.at(&sensors)?;
    let partners = (log.identification.modes.iter())
        .map(|m| model_match::best_partner(&m.ssi.shape, &modes))
        .collect();
    Ok((ModelComparison { modes, partners }, sensors))
}

/// Each identified mode's (frequency, damping) beside its model partner's.
pub(super) fn print_comparison(
    modes: impl Iterator<Item = (f64, f64)>,
    c: &ModelComparison,
) -> anyhow::Result<()> {
    outln!("  mode  model  kind        model_hz  error_%  damping  model_damping  error_%  mac");
    for (k, ((f, z), p)) in modes.zip(&c.partners).enumerate() {
        let Some(p) = p else { continue };
        let mm = &c.modes[p.index];
        outln!(
            "  {:>4}  {:>5}  {:<10}  {:>8.4}  {:>7.3}  {:.4}   {:.4}        {:>7.1}  {:.3}",
            k + 1,
            mm.mode,
            mm.kind.as_str(),
            mm.frequency_hz,
            100.0 * (f - mm.frequency_hz) / mm.frequency_hz,
            z,
            mm.damping_ratio,
            100.0 * (z - mm.damping_ratio) / mm.damping_ratio,
            p.mac
        );
    }
    Ok(())
}
