//! Synthetic complete runs, for the scale tests and benchmarks (`benches/scale.rs`): a folder set
//! up as `wvbi run` sets it up (inputs, `pipeline.toml`, `plan.json`), and chosen runs of the
//! plan made complete with the parts and the marker the analyze stage leaves, their rows those
//! of one analysed synthetic log (`log::example`) under each run's id and parameters, without a
//! log per run. The numbers in them are not results: they exercise aggregate, resume and verify
//! at size without simulating.

use std::path::Path;

use crate::analysis::{self, Tables};
use crate::log::RunMetadata;
use crate::log::example::ExampleLog;
use crate::pipeline::error::PipelineError;
use crate::pipeline::files::{write_if_changed, write_unsynced};
use crate::pipeline::folder::plan_file::{Marker, analysis_options, analysis_sha256, provenance};
use crate::pipeline::folder::plan_json::PlanJson;
use crate::pipeline::layout::INPUT_LIMITS_DIR;
use crate::pipeline::layout::Layout;
use crate::pipeline::plan::SweepPlan;
use crate::pipeline::runs::parallel::run_parameter_block;
use crate::pipeline::runs::run_one::{parameter_rows, write_parts};
use crate::table::FileContext;

/// Sets `dir` up for `plan` and makes runs `indices` complete (in parallel on the current rayon
/// pool).
pub fn complete_runs(plan: &SweepPlan, dir: &Path, indices: &[usize]) -> Result<(), PipelineError> {
    use rayon::prelude::*;
    let p = plan.pipeline();
    let layout = Layout::new(dir);
    crate::pipeline::folder::write_inputs(&layout, &p.inputs)?;
    write_if_changed(&layout.pipeline(), p.effective_toml.as_bytes())?;
    let json = PlanJson::new(plan, INPUT_LIMITS_DIR);
    let scan = json.scan(&layout.plan())?;
    if !scan.unchanged {
        json.write(&layout.plan())?;
    }
    let options = analysis_options(
        &p.analysis,
        &layout.dir,
        Some(&layout.dir.join(INPUT_LIMITS_DIR)),
    );
    let analysis_sha = analysis_sha256(&options);
    let template = template_tables(plan, &layout, &options)?;
    let files = FileContext {
        parameters: run_parameter_block(plan, indices)?,
        provenance: provenance(&p.name, &scan.sha256),
    };
    indices.par_iter().try_for_each(|&index| {
        let run_id = plan.run_id(index);
        let config_sha256 = plan.config_sha256(index);
        let tables = retagged(&template, plan, index, &config_sha256);
        let own = FileContext {
            parameters: files.parameters.only(&run_id),
            provenance: files.provenance.clone(),
        };
        write_parts(&layout, &run_id, &tables, &own)?;
        let marker = Marker {
            run_id: run_id.clone(),
            config_sha256,
            analysis_sha256: analysis_sha.clone(),
            status: "ok".into(),
            log_bytes: None,
            log_kept: false,
            error: None,
        };
        write_unsynced(
            &layout.marker(&run_id),
            serde_json::to_string_pretty(&marker)
                .expect("a marker serialises")
                .as_bytes(),
        )
    })
}

/// The tables of one synthetic log (run 0's configuration), analysed with the folder's options.
fn template_tables(
    plan: &SweepPlan,
    layout: &Layout,
    options: &crate::analysis::AnalysisOptions,
) -> Result<Tables, PipelineError> {
    let run = plan.run(0);
    let meta = RunMetadata {
        run_id: run.run_id.clone(),
        seed: run.config.seed,
        solver: "synthetic".into(),
        parameters: run.parameter_texts(),
        log_epoch_ns: run.config.simulation.log_epoch_utc.unix_ns(),
    };
    let log = layout.dir.join(".synthetic-template.mcap");
    ExampleLog::default()
        .write_run(&log, &meta, &run.config.to_toml())
        .map_err(PipelineError::Log)?;
    let mut tables = analysis::analyze_log(&log, None, options);
    let _ = std::fs::remove_file(&log);
    let p = plan.pipeline();
    tables.modes = crate::pipeline::runs::modes::ModeTable::new(
        &p.bridge.file,
        &p.bridge.text,
        &options.modes,
    )?
    .rows(&run.run_id, &run.config.bridge.text);
    Ok(tables)
}

/// The template's rows under run `index`'s id, seed, configuration hash and parameters.
fn retagged(template: &Tables, plan: &SweepPlan, index: usize, config_sha256: &str) -> Tables {
    let run_id = plan.run_id(index);
    let params = plan.parameter_texts(index);
    let mut t = template.clone();
    for r in &mut t.runs {
        r.run_id = run_id.clone();
        r.log_path = Layout::log_record(&run_id);
        r.run_seed = Some(plan.seed(index));
        r.config_sha256 = Some(config_sha256.to_string());
        r.parameters_json = serde_json::to_string(&params).expect("strings serialise");
    }
    t.run_parameters = parameter_rows(&run_id, &params);
    macro_rules! retag {
        ($($table:ident),*) => {$(
            for r in &mut t.$table {
                r.run_id = run_id.clone();
            }
        )*};
    }
    retag!(comfort, third_octave, peak_envelope, spectra, safety, modes);
    t
}
