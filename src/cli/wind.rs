//! `wvbi wind`: generate a turbulent wind field (Veers) into an MCAP log.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args as ClapArgs;
use wvbi::config::SourceFile;
use wvbi::excitation::veers;
use wvbi::excitation::wind_config::WindConfig;
use wvbi::excitation::{Component, WindField};
use wvbi::log::{ChannelSpec, Reserved, RunLogWriter, RunMetadata, WriterOptions};

/// Arguments of `wvbi wind`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Wind configuration (TOML; see data/wind/example.toml).
    pub input: PathBuf,
    /// The MCAP log to write: `/wind/field/{u,v,w}`, one message per time step.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `wvbi wind`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let src = SourceFile::read(&args.input)?;
    let cfg = WindConfig::from_source(&src)?;
    let field = veers::generate(&cfg.spec, cfg.seed)
        .with_context(|| format!("generating the wind field of {}", args.input.display()))?;
    for f in &field.fallbacks {
        eprintln!(
            "warning: the {} coherence matrix at {:.4} Hz was not positive definite; factored with \
             a diagonal jitter of {:e}",
            f.component, f.freq_hz, f.jitter
        );
    }
    write_log(&args.out, &cfg, &field)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let grid = cfg.spec.grid;
    println!(
        "{}: {} points x 3 components x {} steps of {} s ({} frequencies up to {:.4} Hz), seed {}",
        args.out.display(),
        field.point_count(),
        grid.steps,
        grid.dt_s,
        grid.freq_count,
        grid.top_freq_hz(),
        cfg.seed
    );
    Ok(())
}

/// Writes the field: u as mean plus turbulence, v and w as turbulence; point positions and mean
/// speeds in the channel metadata.
fn write_log(path: &std::path::Path, cfg: &WindConfig, field: &WindField) -> anyhow::Result<()> {
    let grid = cfg.spec.grid;
    let n = field.point_count();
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
    };
    // Full-mantissa floats barely compress: zstd level 1, and blocks of a minute of field
    // (chunks of a few hundred kB) rather than the default second.
    let options = WriterOptions {
        block_duration_ns: 60_000_000_000,
        zstd_level: 1,
        ..WriterOptions::default()
    };
    let mut log = RunLogWriter::create_with_options(path, &run, &cfg.resolved_toml, options)?;
    let labels: Vec<String> = (0..n).map(|j| format!("p{j}")).collect();
    let coord = |i: usize| field.points_m.iter().map(|p| p[i]).collect::<Vec<f64>>();
    let speeds = serde_json::to_string(&field.mean_speed_mps)?;
    let mut ids = Vec::new();
    for (c, reserved) in Component::ALL.into_iter().zip([
        Reserved::WindFieldU,
        Reserved::WindFieldV,
        Reserved::WindFieldW,
    ]) {
        let mut spec = ChannelSpec::reserved(reserved, 1.0 / grid.dt_s, labels.clone())
            .with_positions_m(coord(0), coord(1), coord(2));
        spec.extra
            .insert("mean_speed_mps".to_string(), speeds.clone());
        ids.push((c, log.add_channel(spec)?));
    }
    let mut values = vec![0.0; n];
    let dt_ns = grid.dt_s * 1e9;
    for (c, id) in ids {
        let mean = c == Component::U;
        for step in 0..grid.steps {
            for (j, v) in values.iter_mut().enumerate() {
                *v = field.series(c, j)[step] + if mean { field.mean_speed_mps[j] } else { 0.0 };
            }
            log.write(id, (step as f64 * dt_ns).round() as u64, &values)?;
        }
    }
    log.finish()?;
    Ok(())
}
