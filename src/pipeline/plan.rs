//! Run planning: the sweep's cartesian product, one [`RunConfig`] per run, content-hashed run
//! ids, seeds derived from the sweep seed and the run's parameters (never from a thread or a
//! shard), and the balanced, deterministic shards.
//!
//! Order: the axes outermost first (other keys by name, then `seed`, `vehicle_speed_kmh`,
//! `basic_wind_speed_mps`); the plan index is the row order of every sweep table.
//!
//! Seed: `u64` from the first 8 bytes (big-endian) of
//! `sha256("wvbi run seed v1\n" + sweep seed + "\n" + JSON {key: text} of the seed_from keys)`.
//! The default `seed_from = ["seed"]` gives every run of one replicate the same wind phases and
//! road (common random numbers): runs then differ only by their parameters, which is what a
//! critical wind curve or a baseline comparison needs. `seed_from = "all"` gives every run its own.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::PipelineError;
use super::fleet::{self, FLEET_KEY};
use super::format::{Pipeline, SEED_KEY, VEHICLE_KEY, WIND_KEY, set_dotted};
use crate::simulate::{RoadSettings, RunConfig, SimulationSettings, WindSettings};
use crate::table::ParameterValue;

/// One planned run.
#[derive(Clone, Debug)]
pub struct PlannedRun {
    /// Its position in the plan (the row order of the sweep tables).
    pub index: usize,
    /// `config.run_id()`.
    pub run_id: String,
    /// The resolved configuration.
    pub config: RunConfig,
    /// The vehicle's class label (`vehicle_class` in the tables).
    pub vehicle_class: String,
}

impl PlannedRun {
    /// The run's values of the tables' parameter block: the basic wind speed, the vehicle
    /// speed, the sweep's `seed`, the solver, and every other sweep key (`simulation.solver`
    /// is `solver`), typed from its TOML value.
    pub fn typed_parameters(&self) -> BTreeMap<String, ParameterValue> {
        let c = &self.config;
        let solver = match toml::Value::try_from(c.simulation.solver) {
            Ok(toml::Value::String(s)) => s,
            other => format!("{other:?}"),
        };
        let seed = c
            .parameters
            .get(SEED_KEY)
            .and_then(toml::Value::as_integer)
            .and_then(|i| u64::try_from(i).ok())
            .unwrap_or(0);
        let mut out: BTreeMap<String, ParameterValue> = [
            (WIND_KEY, ParameterValue::Float(c.basic_wind_speed_mps)),
            (VEHICLE_KEY, ParameterValue::Float(c.vehicle_speed_kmh)),
            (SEED_KEY, ParameterValue::UInt(seed)),
            ("solver", ParameterValue::Text(solver)),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        for (k, v) in &c.parameters {
            if ![WIND_KEY, VEHICLE_KEY, SEED_KEY, "simulation.solver"].contains(&k.as_str())
                && !fleet::FACT_KEYS.contains(&k.as_str())
            {
                out.insert(k.clone(), ParameterValue::from_toml(v));
            }
        }
        out.extend(fleet::run_facts(c, &self.vehicle_class));
        out
    }

    /// The run's parameters as text (`parameter_text`).
    pub fn parameter_texts(&self) -> BTreeMap<String, String> {
        self.config
            .parameters
            .iter()
            .map(|(k, v)| (k.clone(), parameter_text(v)))
            .collect()
    }
}

/// A sweep expanded into runs.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Every run, in plan order.
    pub runs: Vec<PlannedRun>,
}

pub use crate::simulate::run_config::parameter_text;

/// The run seed of a run (see the module documentation).
pub fn derive_seed(sweep_seed: u64, seed_parameters: &BTreeMap<String, String>) -> u64 {
    let json = serde_json::to_string(seed_parameters).expect("strings serialise");
    let text = format!("wvbi run seed v1\n{sweep_seed}\n{json}");
    let hex = crate::log::run::sha256_hex(text.as_bytes());
    u64::from_str_radix(&hex[..16], 16).expect("hex digits")
}

/// Expands a pipeline into its runs.
pub fn plan(p: &Pipeline) -> Result<Plan, PipelineError> {
    let n = p.run_count();
    let mut runs = Vec::with_capacity(n);
    let mut ids = std::collections::HashSet::with_capacity(n);
    for index in 0..n {
        // Mixed radix, the last axis fastest.
        let mut rest = index;
        let mut chosen = vec![0usize; p.axes.len()];
        for (slot, axis) in chosen.iter_mut().zip(&p.axes).rev() {
            *slot = rest % axis.values.len();
            rest /= axis.values.len();
        }
        let mut parameters = BTreeMap::new();
        let (mut wind, mut road, mut simulation) =
            (p.wind.clone(), p.road.clone(), p.simulation.clone());
        for (axis, &i) in p.axes.iter().zip(&chosen) {
            let value = axis.values[i].clone();
            if let Some((section, path)) = axis.key.split_once('.') {
                let table = match section {
                    "wind" => &mut wind,
                    "road" => &mut road,
                    _ => &mut simulation,
                };
                set_dotted(table, path, value.clone())
                    .map_err(|m| PipelineError::Plan(format!("sweep key `{}`: {m}", axis.key)))?;
            }
            parameters.insert(axis.key.clone(), value);
        }
        let texts: BTreeMap<String, String> = parameters
            .iter()
            .map(|(k, v)| (k.clone(), parameter_text(v)))
            .collect();
        let seed_parameters: BTreeMap<String, String> = texts
            .iter()
            .filter(|(k, _)| p.seed_from.contains(k))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        let number = |key: &str| {
            parameters
                .get(key)
                .and_then(|v| v.as_float())
                .expect("speed axes hold floats")
        };
        let combination = || {
            texts
                .iter()
                .map(|(k, v)| format!("{k} = {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let settings = |section: &str, e: serde_path_to_error::Error<toml::de::Error>| {
            PipelineError::Plan(format!(
                "run {} ({}): {section}.{}: {}",
                index,
                combination(),
                e.path(),
                e.inner().message().trim()
            ))
        };
        let wind: WindSettings = serde_path_to_error::deserialize(toml::Value::Table(wind))
            .map_err(|e| settings("wind", e))?;
        let road: RoadSettings = serde_path_to_error::deserialize(toml::Value::Table(road))
            .map_err(|e| settings("road", e))?;
        let simulation: SimulationSettings =
            serde_path_to_error::deserialize(toml::Value::Table(simulation))
                .map_err(|e| settings("simulation", e))?;
        let vehicle = match parameters.get(FLEET_KEY).and_then(toml::Value::as_str) {
            Some(class) => p
                .vehicles
                .iter()
                .find(|v| v.class == class)
                .expect("the fleet axis' values are its classes"),
            None => &p.vehicles[0],
        };
        let config = RunConfig {
            seed: derive_seed(p.seed, &seed_parameters),
            basic_wind_speed_mps: number(WIND_KEY),
            vehicle_speed_kmh: number(VEHICLE_KEY),
            parameters,
            bridge: p.bridge.clone(),
            vehicle: vehicle.file.clone(),
            wind,
            road,
            simulation,
        };
        let run_id = config.run_id();
        if !ids.insert(run_id.clone()) {
            return Err(PipelineError::Plan(format!(
                "run {index} ({}) has the configuration of an earlier run (id {run_id})",
                combination()
            )));
        }
        runs.push(PlannedRun {
            index,
            run_id,
            config,
            vehicle_class: vehicle.class.clone(),
        });
    }
    Ok(Plan { runs })
}

/// A shard: `index` of `count`, 0-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 0-based index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `K/N` (0 <= K < N).
    pub fn parse(text: &str) -> Result<Shard, PipelineError> {
        let bad = || PipelineError::Shard(format!("`{text}`: expected K/N with 0 <= K < N"));
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The shard of a Slurm array task, when the environment has one: K = SLURM_ARRAY_TASK_ID -
    /// SLURM_ARRAY_TASK_MIN (0 when absent), N = SLURM_ARRAY_TASK_COUNT.
    pub fn from_slurm_env(
        get: impl Fn(&str) -> Option<String>,
    ) -> Result<Option<Shard>, PipelineError> {
        let (Some(id), Some(count)) = (get("SLURM_ARRAY_TASK_ID"), get("SLURM_ARRAY_TASK_COUNT"))
        else {
            return Ok(None);
        };
        let parse = |name: &str, v: &str| {
            v.trim().parse::<usize>().map_err(|_| {
                PipelineError::Shard(format!("{name}=`{v}` is not a non-negative integer"))
            })
        };
        let id = parse("SLURM_ARRAY_TASK_ID", &id)?;
        let min = match get("SLURM_ARRAY_TASK_MIN") {
            Some(m) => parse("SLURM_ARRAY_TASK_MIN", &m)?,
            None => 0,
        };
        let count = parse("SLURM_ARRAY_TASK_COUNT", &count)?;
        if id < min || id - min >= count || count == 0 {
            return Err(PipelineError::Shard(format!(
                "SLURM_ARRAY_TASK_ID={id} with SLURM_ARRAY_TASK_MIN={min} and SLURM_ARRAY_TASK_COUNT={count}: expected a contiguous array (--array=0-{})",
                count.max(1) - 1
            )));
        }
        Ok(Some(Shard {
            index: id - min,
            count,
        }))
    }

    /// Whether the run at plan position `index` belongs to this shard: round-robin over the plan
    /// order, whose fastest axis is the wind speed, so every shard gets the same mix of vehicle
    /// speeds (the run cost grows with the crossing time) and at most one run more than another.
    pub fn owns(&self, index: usize) -> bool {
        index % self.count == self.index
    }

    /// A name for files and messages: `K-of-N`.
    pub fn label(&self) -> String {
        format!("{}-of-{}", self.index, self.count)
    }

    /// Whether this is the whole sweep.
    pub fn is_all(&self) -> bool {
        self.count == 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
