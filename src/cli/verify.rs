//! `wvbi verify`: a log against a re-simulation of its embedded configuration, or a whole run
//! folder (manifest, logs, sweep tables, and with `--resimulate` every log re-simulated).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;
use wvbi::pipeline::verify::folder::{FolderOptions, verify_folder};
use wvbi::pipeline::verify::log::{Verdict, verify_log};

/// Arguments of `wvbi verify`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// A log, or a run folder (`wvbi run --out DIR`).
    pub path: PathBuf,
    /// For a folder: also re-simulate every log and compare the bytes.
    #[arg(long)]
    pub resimulate: bool,
    /// Worker threads for --resimulate (default: the number of CPUs).
    #[arg(long)]
    pub jobs: Option<std::num::NonZeroUsize>,
    /// For a folder: print the checks as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Exit code when some check failed.
const EXIT_DIFFERS: u8 = 1;

/// Runs `wvbi verify`: exit 0 when everything matches, 1 (with what differs) when not.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.path.is_dir() {
        return folder(&args);
    }
    if args.resimulate {
        anyhow::bail!("--resimulate is for a run folder; a log is always re-simulated");
    }
    match verify_log(&args.path)? {
        Verdict::Identical { bytes } => {
            eprintln!(
                "{}: identical to its re-simulation ({bytes} bytes)",
                args.path.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Verdict::Differs(d) => {
            anyhow::bail!(
                "{}: differs from its re-simulation: {d}",
                args.path.display()
            )
        }
        Verdict::OlderVersion {
            log_version,
            writer,
        } => {
            anyhow::bail!(
                "{}: {}",
                args.path.display(),
                Verdict::older_version_text(log_version, &writer)
            )
        }
    }
}

fn folder(args: &Args) -> anyhow::Result<ExitCode> {
    let jobs = args
        .jobs
        .map_or_else(super::run::default_jobs, std::num::NonZeroUsize::get);
    let checks = verify_folder(
        &args.path,
        &FolderOptions {
            resimulate: args.resimulate,
            jobs,
        },
    )?;
    let failed = checks.iter().filter(|c| !c.ok).count();
    if args.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&checks).expect("checks serialise")
        );
    } else {
        for c in &checks {
            eprintln!(
                "{:<4} {:<10} {}: {}",
                if c.ok { "ok" } else { "FAIL" },
                c.check,
                c.path,
                c.detail
            );
        }
        eprintln!(
            "wvbi verify {}: {} checks, {} passed, {} failed",
            args.path.display(),
            checks.len(),
            checks.len() - failed,
            failed
        );
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_DIFFERS)
    })
}
