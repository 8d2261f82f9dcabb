//! The files a pipeline names: read beside the pipeline file or, for the embedded default, from
//! the data the binary carries; the limit curves the analysis compares with.

use std::path::{Path, PathBuf};

use crate::simulate::EmbeddedFile;

/// Data files the binary carries, by the path a pipeline in `pipelines/` names them: the embedded
/// default pipeline finds its bridge and vehicle without the repository.
pub(crate) const EMBEDDED_DATA: [(&str, &str); 3] = [
    (
        "../data/bridges/wild_bridge.toml",
        include_str!("../../../data/bridges/wild_bridge.toml"),
    ),
    (
        "../data/vehicles/high_sided_truck.toml",
        include_str!("../../../data/vehicles/high_sided_truck.toml"),
    ),
    (
        "../data/bridges/wild_bridge_modes.csv",
        include_str!("../../../data/bridges/wild_bridge_modes.csv"),
    ),
];

/// Where the bridge and vehicle files are looked for.
#[derive(Clone, Debug)]
pub(crate) enum Base {
    /// A pipeline file on disk: paths relative to its folder.
    Dir(PathBuf),
    /// The embedded default: the embedded data files.
    Embedded,
}

/// The path of a named input as errors show it.
pub(crate) fn shown_path(base: &Base, file: &str) -> String {
    match base {
        Base::Dir(dir) => dir.join(file).display().to_string(),
        Base::Embedded => file.to_string(),
    }
}

pub(crate) fn embed(base: &Base, file: &str) -> Result<EmbeddedFile, String> {
    let text = match base {
        Base::Dir(dir) => {
            let path = dir.join(file);
            std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?
        }
        Base::Embedded => EMBEDDED_DATA
            .iter()
            .find(|(name, _)| *name == file)
            .map(|(_, text)| text.to_string())
            .ok_or_else(|| {
                format!(
                    "`{file}`: the embedded pipeline can only name the embedded files ({}); write the pipeline to a file to use others",
                    EMBEDDED_DATA
                        .iter()
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })?,
    };
    Ok(EmbeddedFile {
        file: file.to_string(),
        text,
    })
}

/// The target modes of `analysis.modes.targets`, read and checked (`frequency_hz`, `kind`).
pub(crate) fn mode_targets(base: &Base, file: &str) -> Result<EmbeddedFile, String> {
    let embedded = embed(base, file)?;
    crate::model::calibrate::parse_targets(&shown_path(base, file), &embedded.text)
        .map_err(|e| e.to_string())?;
    Ok(embedded)
}

/// The text of every limit curve the analysis uses: a file of `dir` where it has one of that
/// name, else the embedded curve.
pub fn limit_curve_texts(dir: Option<&Path>) -> Result<Vec<(&'static str, String)>, String> {
    if let Some(d) = dir
        && !d.is_dir()
    {
        return Err(format!("{}: not a folder", d.display()));
    }
    crate::analysis::limits::EMBEDDED
        .iter()
        .map(|(name, embedded)| {
            let own = dir.map(|d| d.join(format!("{name}.csv")));
            match own.filter(|p| p.exists()) {
                Some(p) => std::fs::read_to_string(&p)
                    .map(|t| (*name, t))
                    .map_err(|e| format!("cannot read {}: {e}", p.display())),
                None => Ok((*name, embedded.to_string())),
            }
        })
        .collect()
}
