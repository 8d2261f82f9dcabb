//! The `modes` table of a run: its bridge's lowest modes (`analysis.modes.count`), each paired
//! by MAC with a mode of the pipeline's bridge file as written (the reference: a swept pier
//! height or stiffness can reorder the modes, the shapes say which is which), and through the
//! reference with the target modes (`analysis.modes.targets`, paired with the reference modes by
//! kind and order as `wvbi calibrate` pairs them).
//!
//! The modes are computed from the run's bridge text, not from its log: the same numbers for
//! every run of one bridge, computed once per sweep for each bridge text.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use crate::analysis::ModesOptions;
use crate::config::SourceFile;
use crate::log::run::sha256_hex;
use crate::model::calibrate::{self, TargetMode};
use crate::model::pairing::NodeTranslations;
use crate::model::{self, Bridge, ModalParams, ModeRequest, ModeSummary};
use crate::pipeline::error::PipelineError;
use crate::table::ModeRow;

/// The modes of a sweep's bridges, against the reference and the targets.
pub struct ModeTable {
    count: usize,
    min_mac: f64,
    reference: NodeTranslations,
    /// Per reference mode (0-based), its target: (number from 1, target).
    target_of: Vec<Option<(usize, TargetMode)>>,
    /// Rows by the sha256 of the bridge text (run id empty; none for a bridge without modes).
    computed: Mutex<HashMap<String, Arc<Vec<ModeRow>>>>,
}

impl ModeTable {
    /// The table for `options`, its reference the modes of `bridge_text` (the pipeline's
    /// bridge file, `bridge_file` in messages).
    pub fn new(
        bridge_file: &str,
        bridge_text: &str,
        options: &ModesOptions,
    ) -> Result<ModeTable, PipelineError> {
        let (reference, summary) = modes_of(bridge_file, bridge_text, options.count)
            .map_err(|m| PipelineError::Plan(format!("the modes of {bridge_file}: {m}")))?;
        let mut target_of = vec![None; reference.len()];
        if let Some(path) = &options.targets {
            let text = std::fs::read_to_string(path).map_err(|source| PipelineError::Io {
                path: path.clone(),
                source,
            })?;
            let targets = calibrate::parse_targets(&path.display().to_string(), &text)
                .map_err(|e| PipelineError::Plan(e.to_string()))?;
            let (pairs, _) = calibrate::pair(&targets, &summary);
            for (k, p) in pairs.into_iter().enumerate() {
                if let Some(c) = p.computed {
                    target_of[c.index - 1] = Some((k + 1, p.target));
                }
            }
        }
        Ok(ModeTable {
            count: options.count,
            min_mac: options.min_mac,
            reference,
            target_of,
            computed: Mutex::new(HashMap::new()),
        })
    }

    /// The rows of run `run_id` with the bridge `bridge_text`; none when its modes cannot be
    /// computed (the run itself fails then, and says why).
    pub fn rows(&self, run_id: &str, bridge_text: &str) -> Vec<ModeRow> {
        let key = sha256_hex(bridge_text.as_bytes());
        let cached = self
            .computed
            .lock()
            .expect("not poisoned")
            .get(&key)
            .cloned();
        let rows = cached.unwrap_or_else(|| {
            let rows = Arc::new(self.compute(bridge_text));
            let mut computed = self.computed.lock().expect("not poisoned");
            computed.entry(key).or_insert(rows).clone()
        });
        rows.iter()
            .map(|r| ModeRow {
                run_id: run_id.to_string(),
                ..r.clone()
            })
            .collect()
    }

    fn compute(&self, bridge_text: &str) -> Vec<ModeRow> {
        let Ok((shapes, summary)) = modes_of("bridge", bridge_text, self.count) else {
            return Vec::new();
        };
        let pairs = shapes.pair_with(&self.reference, self.min_mac);
        summary
            .iter()
            .zip(pairs)
            .map(|(m, pair)| {
                let target = pair.and_then(|(j, _)| self.target_of[j].as_ref());
                let f = &m.effective_mass_fraction;
                ModeRow {
                    run_id: String::new(),
                    mode: m.index as i64,
                    frequency_hz: m.frequency_hz,
                    kind: m.kind.as_str().to_string(),
                    mass_fraction_x: f.x,
                    mass_fraction_y: f.y,
                    mass_fraction_z: f.z,
                    mass_fraction_rx: f.rx,
                    reference_mode: pair.map(|(j, _)| j as i64 + 1),
                    mac: pair.map(|(_, mac)| mac),
                    target_mode: target.map(|(k, _)| *k as i64),
                    target_frequency_hz: target.map(|(_, t)| t.frequency_hz),
                    target_relative_error: target
                        .map(|(_, t)| (m.frequency_hz - t.frequency_hz) / t.frequency_hz),
                }
            })
            .collect()
    }
}

/// The lowest `count` modes of a bridge text: their translations and summaries.
fn modes_of(
    file: &str,
    text: &str,
    count: usize,
) -> Result<(NodeTranslations, Vec<ModeSummary>), String> {
    let bridge =
        Bridge::from_source(&SourceFile::from_text(file, text)).map_err(|e| e.to_string())?;
    let (fe, modes, summary) =
        model::analyse_modes(&bridge, ModeRequest::Count(count), ModalParams::default())
            .map_err(|e| e.to_string())?;
    Ok((NodeTranslations::new(&bridge, &fe, &modes), summary))
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;
    use std::fmt::Write;

    use super::*;

    const E: f64 = 210e9;
    const RHO: f64 = 7850.0;
    const A: f64 = 0.02;
    const L: f64 = 10.0;

    /// A simply supported steel beam along x in 10 elements, bending about y (vertical, `iy`)
    /// and z (lateral, `iz`); torsion held at one end.
    fn beam(iy: f64, iz: f64) -> String {
        let mut s = format!(
            "[materials.steel]\nelastic_modulus_pa = {E:e}\nshear_modulus_pa = 81e9\ndensity_kgpm3 = {RHO}\n\n[sections.s]\narea_m2 = {A}\nsecond_moment_y_m4 = {iy:e}\nsecond_moment_z_m4 = {iz:e}\ntorsion_constant_m4 = 2e-5\n\n"
        );
        for i in 0..=10 {
            writeln!(
                s,
                "[[nodes]]\nid = \"n{i}\"\nx_m = {}\ny_m = 0.0\nz_m = 0.0\n",
                i as f64
            )
            .unwrap();
        }
        for i in 0..10 {
            writeln!(s, "[[members]]\nid = \"e{i}\"\nnodes = [\"n{i}\", \"n{}\"]\nsection = \"s\"\nmaterial = \"steel\"\n", i + 1).unwrap();
        }
        s + "[[supports]]\nnode = \"n0\"\nfixed = [\"ux\", \"uy\", \"uz\", \"rx\"]\n[[supports]]\nnode = \"n10\"\nfixed = [\"uy\", \"uz\"]\n"
    }

    /// f_1 = pi / (2 L^2) sqrt(E I / m) of a simply supported Euler-Bernoulli beam.
    fn first_hz(i: f64) -> f64 {
        PI / (2.0 * L * L) * (E * i / (RHO * A)).sqrt()
    }

    #[test]
    fn a_run_whose_stiffer_plane_swapped_pairs_its_modes_by_shape() {
        let dir = tempfile::tempdir().unwrap();
        let targets = dir.path().join("targets.csv");
        std::fs::write(
            &targets,
            "mode,frequency_hz,kind\n1,3.0,lateral\n2,6.0,vertical\n",
        )
        .unwrap();
        let options = ModesOptions {
            count: 2,
            targets: Some(targets),
            min_mac: 0.8,
        };
        // The reference bends laterally first (iz < iy); the run vertically first.
        let (soft, stiff) = (1e-5, 4e-5);
        let table = ModeTable::new("beam.toml", &beam(stiff, soft), &options).unwrap();
        let rows = table.rows("run", &beam(soft, stiff));
        assert_eq!(rows.len(), 2);
        let (first, second) = (&rows[0], &rows[1]);
        assert_eq!(
            (first.kind.as_str(), second.kind.as_str()),
            ("vertical", "lateral")
        );
        // Ten elements give the first bending frequency within 0.5 % (tests/fe_oracles.rs).
        assert!(
            (first.frequency_hz / first_hz(soft) - 1.0).abs() < 5e-3,
            "{first:?}"
        );
        assert!(
            (second.frequency_hz / first_hz(stiff) - 1.0).abs() < 5e-3,
            "{second:?}"
        );
        // By shape: the run's first (vertical) mode is the reference's second, and so on.
        assert_eq!(
            (first.reference_mode, second.reference_mode),
            (Some(2), Some(1))
        );
        assert!(rows.iter().all(|r| r.mac.unwrap() > 0.999), "{rows:?}");
        // The targets go with the shapes: the lateral target (1) to the run's lateral mode.
        assert_eq!((first.target_mode, second.target_mode), (Some(2), Some(1)));
        assert_eq!(second.target_frequency_hz, Some(3.0));
        let e = second.target_relative_error.unwrap();
        assert!((e - (second.frequency_hz - 3.0) / 3.0).abs() < 1e-15);
        assert!(rows.iter().all(|r| r.run_id == "run"));
    }

    #[test]
    fn a_bridge_without_modes_gives_no_rows_and_a_bad_reference_an_error() {
        let options = ModesOptions::default();
        let table = ModeTable::new(
            "beam.toml",
            &beam(4e-5, 1e-5),
            &ModesOptions {
                count: 2,
                ..options.clone()
            },
        )
        .unwrap();
        assert!(table.rows("run", "not a bridge").is_empty());
        let e = ModeTable::new("bad.toml", "nodes = 3", &options)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("bad.toml"), "{e}");
    }
}
