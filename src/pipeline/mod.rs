//! The sweep pipeline: a pipeline file to logs, tables and figures, resumable, reproducible, the
//! same on one machine or a Slurm array.
//!
//! Layers, bottom up; a layer imports only from the layers below it (`tests/module_layers.rs`
//! fails on an import circle or an upward import):
//!
//! 0. [`error`], [`files`], [`layout`], [`shard`]: `PipelineError`; atomic and write-if-changed
//!    files; the run folder's paths (names only); `--shard K/N`.
//! 1. [`spec`]: the pipeline file: keys and axes, `--set`, the settings sections, the fleet, the
//!    inputs, the planning-time checks, `Pipeline` on top.
//! 2. [`plan`]: the sweep's runs (content-hashed ids, derived seeds) in constant memory per run;
//!    the runs of a shard and `--only`.
//! 3. [`folder`]: the run folder: `plan.json` written and read back, the markers, the lock, the
//!    copies of the inputs, the manifest; [`folder::RunFolder`] opens a finished folder once.
//! 4. [`runs`]: simulate and analyze each run, in parallel, resumable; synthetic runs for the
//!    scale tests.
//! 5. [`tables`]: the per-run parts into the sweep tables, the critical wind curve, the
//!    probability of overturning, the wind management plan and its restrictions.
//! 6. [`sweep`]: the four stages in order (`wvbi run`, `wvbi simulate`).
//! 7. [`verify`]: a log against its re-simulation; a whole run folder.
//!
//! Stage progress goes to a [`Progress`] (the CLI draws bars; the library draws nothing).
//!
//! # Design notes by file (as named today)
//!
//! Moved from ARCHITECTURE.md, which is now a map.
//!
//! `wvbi run [PIPELINE] [--out DIR] [--jobs N] [--shard K/N] [--stages ...] [--set K=V]... [--json]`.
//!
//! | file | what |
//! |---|---|
//! | `spec/format.rs` | the pipeline file (`pipelines/README.md` documents every field): raw serde (`deny_unknown_fields`), `[wind]`/`[road]`/`[simulation]` are the simulator's own types (same field paths as `run.toml`); sweep axes: the two speeds, `seed`, `analysis.ltr_threshold` (multiplies the curve, not the runs) and any dotted path into the three settings tables (each value validated as that field); `--set`: parsed as a TOML key path and value, applied to the document before validation, errors in an overridden field name the `--set`; `quick.toml` and the two data files it names are embedded (`wvbi run` works anywhere) |
//! | `spec/sweep_axes.rs` | `[sweep]` into the axes (`parse`: lists or `{ from, to, step }` ranges, the speeds and seed checked, the thresholds, each swept settings value validated against its table, no value twice); errors located through `spec::fields::Fields` (the file, or the `--set` that wrote the field) |
//! | `spec/settings.rs` | the pipeline's own sections `[baseline]`, `[analysis]`, `[output]` with their defaults |
//! | `plan/mod.rs` | cartesian product, outermost first (other keys by name, seed, vehicle speed, wind speed: the sweep tables' row order); run id = `RunConfig::run_id()` (content hash of the canonical `run.toml`); run seed = sha256(sweep seed, the `seed_from` parameters as text) (default `seed_from = ["seed"]`: common random numbers across speeds, the right default for a critical wind curve and baseline comparisons). `SweepPlan`: constant memory per run (issue 14): the shared inputs held once by the pipeline, per run only its config sha256 and seed (40 bytes), its axis values by mixed radix from the index; each combination of the settings axes validated and serialised once; the id hashed from the pieces of `run.toml` (head, bridge, vehicle, settings tables; TOML joins tables with one blank line), so the ids are unchanged (`tests/plan_scale.rs` checks every run of five pipelines against the resolved config, `tests/fleet_sweep.rs` pins the shipped ones); `config(i)` resolves a run when it starts (the stage checks its hash against the plan's); `witnesses()`: runs holding every axis value (the parameter block's column types); `plan()` = every run resolved (tests, small tools) |
//! | `shard.rs` | `Shard`: round-robin over the plan order (balanced in count and in vehicle-speed mix), from `--shard K/N` or `SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN` of `SLURM_ARRAY_TASK_COUNT` |
//! | `plan/select.rs` | the runs of a shard (enumerated directly: K, K+N, ...) narrowed by `--only` (matched per axis value, not per run); `check_only` |
//! | `folder/plan_json.rs` | `plan.json` written from a `SweepPlan` without holding it: header once, runs in parallel chunks (each run pretty-printed alone and indented: the bytes of the whole file pretty-printed at once), streamed through sha256 and compared with the folder's file; written (atomically, per-process temporary) only when it differs, so a shard whose plan is there reads no plan and writes nothing |
//! | `runs/synthetic.rs` | complete runs without simulating (parts and marker from one analysed `log::example` log under each run's id): the scale test and `benches/scale.rs` |
//! | `layout.rs` | the output folder (below) |
//! | `folder/lock.rs` | `flock` on `DIR/.wvbi.lock` (or `.wvbi-shard-K-of-N.lock`) through `File::try_lock`: released by the kernel however the holder dies, so a stale lock never blocks; the file names the holder (pid, host, start) for the refusal message |
//! | `runs/run_one.rs`, `runs/parallel.rs`, `sweep.rs` | per run (`run_one.rs`), in a rayon pool of `--jobs` threads: skip when the marker matches (config sha256 and analysis hash), else simulate unless a log with the planned run id and config sha256 is there, analyze at once (a log just written is read back from its temporary file while another thread syncs it, `UnsyncedLog::persist_while`, and renamed once synced: the disk's wait overlaps the analysis; `analysis::analyze_log_bytes`), write the seven parts, then the marker (so a marker stands for a durable log at its final name); a simulator error is a `failed` run row (with the parameters) and the sweep goes on (a vehicle that overturns is an `overturned` row: an outcome, no log, exit code 0), except a file-system error writing the log (full disk, read-only folder: `LogError::is_io`), which stops the sweep with the error and no marker, so the run is redone once the disk allows; `[output] keep_logs` (`all`, `failed`, `none`; costs in pipelines/README.md) removes the log after the marker (which says `log_kept`); execution order groups the runs sharing a wind field (same run seed, U_b and swept `wind.*` settings: any vehicle, lane, direction, speed) in the plan order of the first of each, so the simulator's field cache generates each once, and a group is one work item (`with_max_len(1)`: an idle worker takes the next group; rayon's up-front halves left one worker idle for ~20 % of the paper sweep), results in plan order; each part carries only its own run's row of the parameter block (`ParameterBlock::only`: the same columns; copying a block of every run per part was quadratic in the runs); `SweepSummary` (`--json`; `seconds` has `plan`, `plan.json`, `select`, `manifest` besides the stages; `phases_s`: `progress::PhaseSeconds`, every run's thread seconds in bridge setup, road, wind field, modal setup, integration, log writing, analysis and parts, summed over the runs, also for runs that overturn or fail; `wvbi run` prints them) |
//! | `tables/aggregate.rs` | every planned run's parts in plan order streamed into `DIR/tables/<table>.parquet` (`table::concat_parts`: one record batch in memory at a time); refuses missing runs unless `--partial`; `AggregateSummary::seconds` per phase (`markers`, `concat`, `critical`) |
//! | `spec/safety.rs` | planning-time checks of `[analysis.safety]`: the zone resolved from the bridge file (`bridge` = the deck path's x range, `[deck] zones` names) and inside the road, the low-pass cut-off below every logged Nyquist frequency, the hold time shorter than the fastest stay in the zone; errors name the field and value |
//! | `tables/probability.rs` | per criterion (`stated`, `raw`): `overturning_probability` (fraction of seeds reaching the threshold per (vehicle speed, U_b), 95 % Wilson interval), `fragility` (lognormal CDF in U_b fitted by maximum likelihood, standard errors from the observed information, U_b at 1/5/50 %; degenerate outcomes named: all_pass, all_fail, separated), and the `critical_wind` rows `fragility_pNN`; the statistics are `signal::probability` |
//! | `tables/critical.rs` | the critical wind curve (`schemas/tables/critical_wind.md`): per (group of other parameters, threshold, vehicle speed, seed) for each criterion (`stated`: the judged axles' `criterion_ltr`; `raw`: max abs(LTR) of any axle) the first crossing of the value >= threshold over the ok runs ascending in U_b (the baseline included), linear between the bracketing speeds; no crossing = null (censored) with the top speed as lower bracket; a crossing at the lowest point = that speed (upper bound, noted); statistics over seeds mean/min/max/std/qNN with censoring |
//! | `verify/log.rs` | re-simulate a log from its `run.toml`, compare bytes; else the first difference: metadata key, configuration, channel list, or channel + message index + log time + field/entry + both values |
//! | `verify/folder.rs` | `wvbi verify DIR [--resimulate]`: per file, `manifest` (size and sha256 of every listed file; a file not listed fails), `log` (sha256 = its `runs` row), `table` (every sweep table = the bytes `tables::aggregate::aggregate_into` rebuilds in a scratch folder from the parts), `resimulate` (`verify_log`); exit 1 when one fails |
//! | `spec/fleet.rs` | the fleet, lanes and directions as axes (issue 13 part 2): `[sweep] vehicle = [FILE, ...]` (a top-level `vehicle` list is the same axis; a top-level string is one vehicle, which the sweep key replaces), every file read and validated with the pipeline, the axis' values the class labels (`class` of the file, else its stem); every lane named (setting or `"simulation.lane"` axis) checked against the bridge file's `[deck] lanes` at planning; every table's parameter block carries `vehicle_class`, `lane`, `direction` (`run_facts`) |
//! | `spec/wind_management.rs`, `tables/wind_management.rs` | the wind management plan (issue 13 parts 5, 6); `mod.rs`: `[analysis.wind_management]` checked at planning (level in (0, 1), speed limits among the swept speeds, groups of the fleet's classes, limit sources, comfort rank, Irwin multiplier, the anemometer on the bridge's site, one wind profile), the resolved anemometer and profile in `plan.json` (`wind_management`); `tables.rs`, at aggregate, from the stated points (overturned-at-start runs count) and the comfort / third-octave tables: `wind_management_points` (per group, speed, U_b: anemometer reading, observed and fitted probability, the driver's total seat value and class, the deck's worst Irwin ratio; comfort means leave out runs reaching the threshold, a run without comfort rows has no value) and `wind_management` (the U_b at the level from the fragility fit, delta-method interval via `Fragility::wind_interval_at`, converted to the anemometer; not extrapolated; the bracket without a finite fit; the comfort winds, linear between simulated winds) |
//! | `tables/restriction.rs` | the rule from `wind_management` rows to `wind_restrictions` lines (module doc): the worst row of a group governs, a limit holds while every slower one does, thresholds rounded down, comfort where it is lower, a pedestrians' line; tests `tests/wind_management.rs` on hand-made tables |
//! | `folder/plan_file.rs` | `plan.json` read back (`wvbi-plan/2`, unchanged by issue 14: runs with text and typed parameters, limits as `inputs/limits`; about 800 bytes a run, 87 MB for 109,200): the runs keep id, seed, config sha256 and text parameters, of the typed ones one witness run per (parameter, kind) and one entry per group (`run_parameter_block`: the columns and types the sweep tables' schema needs, the parts carry the values; `group_parameter_block`), its sha256, the parameter blocks, the markers, `analysis_sha256` (options + the limit curves by content, not path) |
//! | `folder/mod.rs`, `folder/manifest.rs` | one folder, one plan: `check_plan` (only when the new `plan.json` bytes differ from the folder's) compares the run ids and config sha256 in order and refuses another plan (`PipelineError::OtherPlan` names both and the way out) unless `--replace`, which removes the old plan's runs not in the new one (logs, parts, markers) and the tables, report and manifest; `write_inputs` (the copies under `inputs/`); `manifest.json` (`wvbi-manifest/1`: every file but locks and temporaries, sorted, size + sha256; written at the end of `wvbi run`, `aggregate`, `report`; `wvbi run` hashes `logs/` on a second thread while its aggregate and report run on one core (`Prehashed`: an entry is taken while the file's size and modification time are those it was hashed with, else the file is hashed again); streamed, files hashed 64 at a time on every core (rayon) and written in order, each read in 256 KiB blocks, so its memory is the file names': 10^5 runs make a 146 MB manifest; left in place when its bytes are unchanged) |
//! | `src/report` | 20 figures (module doc lists file, figure, source table; 12c/12d and 13c/13d at `report.seat_third_octave_speeds_kmh`, the paper's 60 and 120 km/h, never the same speed twice; LTR = 1 on 15a); `chart.rs`: line charts, log axes, dashed reference curves, headroom above the data, the legend in a panel right of the plot, PNG thick lines drawn per pixel segment (plotters' bitmap polygon fill left gaps); same bytes for the same tables; `tests/report_browser.rs` opens index.html in headless Chromium (playwright); `wind_management.rs`: `report/wind_management.html` (linked from index.html) when the folder has the plan's tables: the restriction lines, one figure per class `wm_<class>` (probability against the anemometer wind per speed limit for the governing lane / direction / skew: observed fractions, fitted curve, the level dashed), the plan's table, the comfort at the plan's winds; `claims.rs`: `data/paper/claims.toml` (the paper's claims, tolerances pre-registered) read and validated against the table schemas (unknown table / column / filter value / acceptance rule, `runs` on a table without `run_id`, named with file:line); `comparison.rs`: the evaluator (the embedded claims file measured on the folder's tables: ok runs narrowed by run parameters, `where` filters, max/min/mean, nulls left out or censored above the sweep, measure / reference; judged by the file's rule, or `not_evaluable` with the reason when a table, parameter, swept value or row is absent), table `paper_comparison` (`table::read_columns` reads columns by name) and the index.html section "The paper, claim by claim"; `tests/paper_claims.rs` checks every kind against hand values on synthetic tables |
//!
//!
//! Reliability: every file is written atomically (temporary name, sync, rename; temporaries never
//! have a finished file's name), a run counts as done only through its marker, which is written
//! after its parts, so SIGKILL at any moment loses at most the runs in flight; the sweep tables are a
//! function of the parts and the plan order only, so `--jobs 1`/`2` and any sharding give the same
//! bytes. Exit codes (every command): 0 ok, 1 error (bad pipeline, lock held, IO), 2 usage, 3
//! finished with failed inputs (`run`/`simulate` runs, `analyze` logs). `--only` must match a planned
//! run (else the error lists each named key's values). Errors: a library error displays its own level
//! and returns its cause from `source()` (never both), the CLI prints the chain once (`{:#}`), and
//! `wvbi::error_text` gives the same line where an error becomes text (failed-run rows). Shards write only their own runs' files and take their own lock; a shard's default stages are
//! simulate,analyze; `wvbi aggregate DIR` (main lock) then builds the tables. Slurm:
//! `pipelines/slurm/sweep.sbatch` (array task = shard), `.ci/slurm-test` (single-node Slurm from
//! Debian's packages, 4-task array vs one process, byte comparison).
//!
//! Tests: `tests/pipeline_format.rs` (shipped pipelines' sizes, errors with file:line, `--set`,
//! sweep axes over settings, seeds, shards), `tests/pipeline_stages.rs` (synthetic logs from
//! `log::example` standing in for the simulator's: tables, critical wind by hand, jobs 1 vs 2 and
//! 4 shards byte-identical, resume after lost parts, lock, failed rows), `tests/critical_wind.rs`
//! (hand-computed crossings, censoring, seed statistics), `tests/pipeline_end_to_end.rs` (the real
//! simulator on the quick pipeline: kill -9 twice and resume = uninterrupted bytes, jobs 1 vs 2,
//! 4 shards from the Slurm variables, lock refusal, failing runs, verify, DuckDB),
//! `tests/pipeline_archive.rs` (a finished folder moved: resume from its own pipeline.toml redoes
//! nothing, `verify --resimulate` passes, a fresh run from it = the same bytes file for file; verify
//! names each tampered file; another plan refused naming both, `--replace` keeps the shared runs;
//! every Python reader opens the sweep tables with their parameter columns),
//! `tests/pipeline_paper.rs` (ignored by default; CI runs it: the paper sweep timed, DuckDB).

pub mod error;
pub mod files;
pub mod layout;
pub mod shard;

pub mod spec;

pub mod plan;

pub mod folder;

pub mod runs;

pub mod tables;

pub mod sweep;

pub mod verify;

pub use error::PipelineError;
pub use folder::lock::DirLock;
pub use layout::Layout;
pub use plan::{Plan, PlannedRun, SweepPlan, derive_seed, parameter_text, plan};
pub use runs::run_one::Stages;
pub use shard::Shard;
pub use spec::fields::Override;
pub use spec::format::Pipeline;
pub use spec::settings::AnalysisSettings;
pub use sweep::{RunOptions, SweepSummary, run_sweep, simulate_only};

pub use crate::progress::{NoProgress, Progress, Stage};
