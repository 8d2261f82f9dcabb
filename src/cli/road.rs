//! `wvbi road`: generate ISO 8608 road profiles for two wheel tracks, as CSV.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args as ClapArgs;
use wvbi::config::SourceFile;
use wvbi::excitation::road::{self, RoadProfile};
use wvbi::excitation::road_config::RoadConfig;

/// Arguments of `wvbi road`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Road configuration (TOML; see data/road/example.toml).
    pub input: PathBuf,
    /// The CSV file to write: columns x_m, track_1_m, track_2_m over the requested length.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `wvbi road`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let src = SourceFile::read(&args.input)?;
    let cfg = RoadConfig::from_source(&src)?;
    if args.out.extension().and_then(|e| e.to_str()) != Some("csv") {
        anyhow::bail!(
            "{}: `wvbi road` writes CSV only (expected a .csv path); MCAP and Parquet road \
             exports are not built yet",
            args.out.display()
        );
    }
    let profile = road::generate(&cfg.spec, cfg.seed)
        .with_context(|| format!("generating the road of {}", args.input.display()))?;
    write_csv(&args.out, &profile).with_context(|| format!("writing {}", args.out.display()))?;
    let rms = |t: usize| {
        let s = profile.covered(t);
        (s.iter().map(|v| v * v).sum::<f64>() / s.len() as f64).sqrt()
    };
    outln!(
        "{}: {} samples every {} m from {} m, rms {:.2} / {:.2} mm (band target {:.2} mm), seed {}",
        args.out.display(),
        profile.covered,
        profile.step_m,
        profile.start_m,
        1e3 * rms(0),
        1e3 * rms(1),
        1e3 * cfg.spec.spectrum.band_variance_m2().sqrt(),
        cfg.seed
    );
    Ok(())
}

/// Writes the covered samples atomically (config::write_atomic: temporary file, then rename).
fn write_csv(path: &Path, profile: &RoadProfile) -> anyhow::Result<()> {
    let mut out = String::from("x_m,track_1_m,track_2_m\n");
    for (k, (a, b)) in profile
        .covered(0)
        .iter()
        .zip(profile.covered(1))
        .enumerate()
    {
        let x = profile.start_m + k as f64 * profile.step_m;
        writeln!(out, "{x},{a:e},{b:e}")?;
    }
    wvbi::config::write_atomic(path, out.as_bytes())?;
    Ok(())
}
