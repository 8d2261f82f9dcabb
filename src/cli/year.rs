//! `wvbi year`: the operator's year from an existing run folder (no simulation), and
//! `wvbi climate-fit`: a sector Weibull climate fitted to a measured anemometer series.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args as ClapArgs;
use wvbi::climate::{ClimateFile, RawClimate, Series, fit_climate};
use wvbi::pipeline::folder::RunFolder;
use wvbi::pipeline::spec::format::Pipeline;
use wvbi::pipeline::tables::year::{YearSources, write_year};
use wvbi::table::{self, AnnualRiskRow};

/// Arguments of `wvbi year`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The run folder of a study with fragility rows (`wvbi run --out DIR`, aggregated).
    pub dir: PathBuf,
    /// A file holding a `[year]` table (climate and traffic paths relative to it); default: the
    /// folder's own `[year]`.
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// The folder the tables `annual_risk`, `annual_hours` and the page `year.html` go to.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `wvbi year`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let t = std::time::Instant::now();
    let folder = RunFolder::open(&args.dir)?;
    let plan = folder.plan();
    let year = match &args.settings {
        Some(file) => {
            let pipeline = Pipeline::read(&folder.layout().pipeline(), &[])?;
            pipeline.year_from_file(file)?
        }
        None => plan.year.clone().with_context(|| {
            format!(
                "{}: the folder's pipeline has no [year]: give one with --settings FILE",
                args.dir.display()
            )
        })?,
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let src = YearSources {
        plan,
        year: &year,
        tables_dir: &folder.layout().tables(),
    };
    let written = write_year(&src, &args.out, folder.plan_sha256())?;
    let page = wvbi::report::year::page(&args.out, &args.out, &["svg".to_string()])?;
    let rows: Vec<AnnualRiskRow> = table::read_rows(&written[0])?;
    let (free, held): (f64, f64) = rows
        .iter()
        .filter(|r| r.band == "year")
        .map(|r| {
            (
                r.overturnings_unrestricted_per_year,
                r.overturnings_restricted_per_year,
            )
        })
        .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    eprintln!(
        "wvbi year: {} rows into {} ({:.2} s); expected overturnings a year: {free:.3e} without restrictions, {held:.3e} with them",
        rows.len(),
        args.out.display(),
        t.elapsed().as_secs_f64()
    );
    let mut shown = std::collections::BTreeSet::new();
    for r in rows.iter().filter(|r| r.band == "line") {
        if shown.insert((r.group.clone(), r.line)) {
            eprintln!("  {}: {} h a year", r.text, format_hours(r.hours_per_year));
        }
    }
    if let Some(files) = page {
        eprintln!(
            "  page: {}",
            files
                .last()
                .map_or(String::new(), |p| p.display().to_string())
        );
    }
    Ok(())
}

fn format_hours(h: f64) -> String {
    if h >= 10.0 {
        format!("{h:.0}")
    } else {
        format!("{h:.3}")
    }
}

/// Arguments of `wvbi climate-fit`.
#[derive(Debug, ClapArgs)]
pub struct FitArgs {
    /// A CSV of the series with the columns `speed_mps` and `direction_deg` (the direction the
    /// wind comes from, clockwise from north), one record per averaging period, in time order.
    pub series: PathBuf,
    /// The anemometer's height above ground, m.
    #[arg(long)]
    pub height_m: f64,
    /// The EN 1991-1-4 terrain category around the mast.
    #[arg(long, default_value = "II")]
    pub terrain: String,
    /// The averaging time of the records, s.
    #[arg(long, default_value_t = 600.0)]
    pub averaging_time_s: f64,
    /// The 10-minute mean over the records' mean (required unless the averaging is 600 s).
    #[arg(long)]
    pub ten_minute_factor: Option<f64>,
    /// Where that factor comes from.
    #[arg(long)]
    pub ten_minute_factor_source: Option<String>,
    /// The number of equal direction sectors, the first centred on north.
    #[arg(long, default_value_t = 12)]
    pub sectors: usize,
    /// Speeds below this are calms, m/s.
    #[arg(long, default_value_t = wvbi::climate::sectors::DEFAULT_CALM_BELOW_MPS)]
    pub calm_below_mps: f64,
    /// Where the series comes from (the climate's `source`).
    #[arg(long, default_value = "")]
    pub source: String,
    /// The climate file to write.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `wvbi climate-fit`.
pub fn fit(args: FitArgs) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(&args.series)
        .with_context(|| format!("cannot read {}", args.series.display()))?;
    let series = read_series(&text).with_context(|| args.series.display().to_string())?;
    let reference = RawClimate {
        status: "fitted".into(),
        source: format!(
            "wvbi climate-fit of {} ({} records){}",
            args.series.display(),
            series.speed_mps.len(),
            if args.source.is_empty() {
                String::new()
            } else {
                format!(": {}", args.source)
            }
        ),
        height_m: Some(args.height_m),
        terrain: args.terrain.clone(),
        averaging_time_s: Some(args.averaging_time_s),
        ten_minute_factor: args.ten_minute_factor,
        ten_minute_factor_source: args.ten_minute_factor_source.clone(),
        calm_frequency: 0.0,
        sector_errors: wvbi::climate::sectors::SectorErrors::Independent,
        sectors: Vec::new(),
    };
    let climate = fit_climate(&series, args.sectors, args.calm_below_mps, reference)
        .map_err(|(f, m)| anyhow::anyhow!("{}: {f}: {m}", args.series.display()))?;
    climate
        .validate("climate")
        .map_err(|(f, m)| anyhow::anyhow!("the fitted climate: {f}: {m}"))?;
    let toml = toml::to_string(&ClimateFile { climate }).context("the climate serialises")?;
    wvbi::config::write_atomic(&args.out, toml.as_bytes())
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    eprintln!("wvbi climate-fit: {}", args.out.display());
    Ok(())
}

/// The two columns of a CSV series: a header naming `speed_mps` and `direction_deg`, then
/// numbers; a bad cell names its line and column.
fn read_series(text: &str) -> anyhow::Result<Series> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().context("empty: expected a header line")?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |name: &str| {
        names
            .iter()
            .position(|n| *n == name)
            .with_context(|| format!("line 1: no column `{name}` (columns: {names:?})"))
    };
    let (s, d) = (col("speed_mps")?, col("direction_deg")?);
    let mut series = Series {
        speed_mps: Vec::new(),
        direction_deg: Vec::new(),
    };
    for (i, l) in lines {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        let cell = |j: usize, name: &str| -> anyhow::Result<f64> {
            let c = cells.get(j).copied().unwrap_or("");
            c.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .with_context(|| {
                    format!(
                        "line {}: `{name}` = `{c}`: expected a number (leave gaps out)",
                        i + 1
                    )
                })
        };
        series.speed_mps.push(cell(s, "speed_mps")?);
        series.direction_deg.push(cell(d, "direction_deg")?);
    }
    Ok(series)
}
