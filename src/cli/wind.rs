//! `wvbi wind`: generate a turbulent wind field (Veers) into an MCAP log.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Instant;

use anyhow::Context;
use clap::Args as ClapArgs;
use wvbi::config::SourceFile;
use wvbi::excitation::veers::{self, Fallback};
use wvbi::excitation::wind_config::WindConfig;
use wvbi::excitation::{Component, ExcitationError};
use wvbi::log::{ChannelSpec, Reserved, RunLogWriter, RunMetadata, WriterOptions};
use wvbi::model::Bridge;

/// Arguments of `wvbi wind`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Wind configuration (TOML; see data/wind/example.toml).
    pub input: PathBuf,
    /// The MCAP log to write: `/wind/field/{u,v,w}`, one message per time step.
    #[arg(long)]
    pub out: PathBuf,
    /// Print on stderr the seconds spent generating the field (the three components, summed),
    /// writing the log (not counting the waits for a component) and in the whole command.
    #[arg(long)]
    pub timings: bool,
    /// Compress the log's chunks with zstd at this level. Default: uncompressed, because the
    /// field's full-mantissa floats shrink by under a tenth while zstd would take about a quarter
    /// of the command's time (measured on data/wind/line53.toml).
    #[arg(long, value_name = "LEVEL", value_parser = clap::value_parser!(u32).range(1..=22))]
    pub zstd_level: Option<u32>,
}

/// A generated component with its series, fallbacks and generation time (s).
type Generated = Result<(Component, Vec<f64>, Vec<Fallback>, f64), ExcitationError>;

/// Runs `wvbi wind`: the components are generated (in parallel over frequencies) on one thread
/// while the previous one is written on this one.
pub fn run(args: Args) -> anyhow::Result<()> {
    let start = Instant::now();
    let src = SourceFile::read(&args.input)?;
    // A bridge file named by `points.bridge.file` is relative to the wind configuration.
    let folder = args
        .input
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let cfg = WindConfig::from_source_with(&src, |file| {
        Bridge::from_source(&SourceFile::read(folder.join(file))?)
    })?;
    let spec = &cfg.spec;
    let written = std::thread::scope(|scope| -> anyhow::Result<Written> {
        let (tx, rx) = mpsc::sync_channel::<Generated>(1);
        scope.spawn(move || {
            for c in Component::ALL {
                let t = Instant::now();
                let item = veers::generate_component(spec, cfg.seed, c)
                    .map(|(s, f)| (c, s, f, t.elapsed().as_secs_f64()));
                let failed = item.is_err();
                if tx.send(item).is_err() || failed {
                    return;
                }
            }
        });
        write_log(&args.out, &cfg, args.zstd_level, rx)
    })
    .with_context(|| {
        format!(
            "generating the wind field of {} into {}",
            args.input.display(),
            args.out.display()
        )
    })?;
    if args.timings {
        eprintln!(
            "timings: generation {:.4} s, writing {:.4} s, total {:.4} s",
            written.generation_s,
            written.writing_s,
            start.elapsed().as_secs_f64()
        );
    }
    for f in &written.fallbacks {
        eprintln!(
            "warning: the {} coherence matrix at {:.4} Hz was not positive definite; factored with \
             a diagonal jitter of {:e}",
            f.component, f.freq_hz, f.jitter
        );
    }
    let grid = spec.grid;
    outln!(
        "{}: {} points x 3 components x {} steps of {} s ({} frequencies up to {:.4} Hz), seed {}",
        args.out.display(),
        spec.point_count(),
        grid.steps,
        grid.dt_s,
        grid.freq_count,
        grid.top_freq_hz(),
        cfg.seed
    );
    Ok(())
}

/// What [`write_log`] reports: the fallbacks used, the generation time of the components (summed)
/// and the time spent writing, s.
struct Written {
    fallbacks: Vec<Fallback>,
    generation_s: f64,
    writing_s: f64,
}

/// Writes the components as they arrive: u as mean plus turbulence, v and w as turbulence; point
/// positions and mean speeds in the channel metadata.
fn write_log(
    path: &Path,
    cfg: &WindConfig,
    zstd_level: Option<u32>,
    components: mpsc::Receiver<Generated>,
) -> anyhow::Result<Written> {
    let mut writing = Instant::now();
    let mut writing_s = 0.0;
    let spec = &cfg.spec;
    let grid = spec.grid;
    let n = spec.point_count();
    let mut parameters = BTreeMap::new();
    parameters.insert(
        "basic_wind_speed_mps".to_string(),
        cfg.mean_wind.basic_speed_mps.to_string(),
    );
    parameters.insert("terrain".to_string(), cfg.mean_wind.terrain.to_string());
    let run = RunMetadata {
        run_id: wvbi::log::run::sha256_hex(cfg.resolved_toml.as_bytes()),
        seed: cfg.seed,
        solver: "veers".into(),
        parameters,
        // The run logs' default epoch: viewers place the field in time the same way.
        log_epoch_ns: wvbi::log::LogEpoch::default().unix_ns(),
    };
    // Blocks of a minute of field (chunks of a few hundred kB) rather than the default second.
    let options = WriterOptions {
        block_duration_ns: 60_000_000_000,
        zstd_level,
        ..WriterOptions::default()
    };
    let mut log = RunLogWriter::create_with_options(path, &run, &cfg.resolved_toml, options)?;
    let labels: Vec<String> = (0..n).map(|j| format!("p{j}")).collect();
    let coord = |i: usize| spec.points_m.iter().map(|p| p[i]).collect::<Vec<f64>>();
    let speeds = serde_json::to_string(&spec.mean_speed_mps)?;
    let mut ids = Vec::new();
    for reserved in [
        Reserved::WindFieldU,
        Reserved::WindFieldV,
        Reserved::WindFieldW,
    ] {
        let mut channel = ChannelSpec::reserved(reserved, 1.0 / grid.dt_s, labels.clone())
            .with_positions_m(coord(0), coord(1), coord(2));
        channel
            .extra
            .insert("mean_speed_mps".to_string(), speeds.clone());
        ids.push(log.add_channel(channel)?);
    }
    let mut fallbacks = Vec::new();
    let mut values = vec![0.0; n];
    let dt_ns = grid.dt_s * 1e9;
    let mut generation_s = 0.0;
    writing_s += writing.elapsed().as_secs_f64();
    for item in &components {
        writing = Instant::now();
        let (c, series, used, seconds) = item?;
        fallbacks.extend(used);
        generation_s += seconds;
        let mean = c == Component::U;
        for step in 0..grid.steps {
            for (j, v) in values.iter_mut().enumerate() {
                *v =
                    series[j * grid.steps + step] + if mean { spec.mean_speed_mps[j] } else { 0.0 };
            }
            log.write(
                ids[c.index()],
                (step as f64 * dt_ns).round() as u64,
                &values,
            )?;
        }
        writing_s += writing.elapsed().as_secs_f64();
    }
    writing = Instant::now();
    log.finish()?;
    Ok(Written {
        fallbacks,
        generation_s,
        writing_s: writing_s + writing.elapsed().as_secs_f64(),
    })
}
