//! A sampling design over the declared inputs (`[design]`): Latin hypercube, Morris trajectories
//! or Saltelli's Sobol matrices (`crate::sensitivity`), drawn from the design's seed, each point
//! a value of every design input (its declared distribution's quantile at the point's
//! probability). The points are one axis of the sweep, `design_point` (0, 1, ...), whose value
//! sets every design input together ([`Axis::linked`]); crossed with the grid axes (the speeds,
//! the seed, ...) like any other axis, so a design run is planned, validated, sharded and
//! resumed as a grid run is, and each input is a typed parameter column of the tables.
//!
//! ```toml
//! [design]
//! method = "morris"          # "latin_hypercube", "morris" or "sobol"
//! inputs = ["bridge.aerodynamics.deck.drag", "vehicle.aerodynamics.coefficients.roll:scale"]
//! trajectories = 10          # morris: r
//! levels = 4                 # morris: p (even)
//! samples = 64               # latin_hypercube: the points; sobol: the rows n of A and B
//! seed = 7                   # default: the pipeline's seed
//! ```
//!
//! `inputs` are sweep keys with a declared distribution (`[uncertainty]` of a data file or of
//! the pipeline); left out, every declared input with a distribution that no axis sweeps, in
//! the `inputs` table's order. An input of the vehicle files takes one value for every vehicle
//! of the fleet, so its declarations must agree (a `:scale` factor does).

use serde::{Deserialize, Serialize};

use crate::pipeline::spec::keys::{Axis, Linked};
use crate::pipeline::spec::uncertainty::DeclaredInput;
use crate::sensitivity::{self, Distribution, MorrisDesign, SaltelliDesign};
use crate::table::measure::Measure;

/// The sweep key of the design's points.
pub const DESIGN_KEY: &str = "design_point";

/// Where a design's errors point.
const FIELD: &str = "design";

/// A sampling method.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// `samples` points, one per stratum of every input.
    LatinHypercube,
    /// `trajectories` one-at-a-time paths of `inputs + 1` points over `levels` levels.
    Morris,
    /// Saltelli's A, B and AB_i: `samples (inputs + 2)` points.
    Sobol,
}

impl Method {
    /// The name as written.
    pub fn name(self) -> &'static str {
        match self {
            Method::LatinHypercube => "latin_hypercube",
            Method::Morris => "morris",
            Method::Sobol => "sobol",
        }
    }
}

/// `[design]` as written.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawDesign {
    /// The sampling method.
    pub method: Method,
    /// The inputs (sweep keys); empty: every declared, unswept input with a distribution.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<String>,
    /// Morris: the trajectories r.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectories: Option<usize>,
    /// Morris: the grid levels p (default 4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub levels: Option<usize>,
    /// Latin hypercube: the points; Sobol: the rows of A and B.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<usize>,
    /// The design's seed (default: the pipeline's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// What the sensitivity table weighs (`[[design.measure]]`).
    #[serde(default, rename = "measure", skip_serializing_if = "Vec::is_empty")]
    pub measures: Vec<NamedMeasure>,
}

/// A measure of the sensitivity analysis: a name and a measure of the tables
/// (`crate::table::measure`, the claims file's syntax), taken once per design point.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NamedMeasure {
    /// The name in the `sensitivity` table.
    pub name: String,
    /// What is measured (given, or the claim's: filled in when the pipeline is read).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measure: Option<Measure>,
    /// When present, the value is measure / reference at each point (a claim's ratio).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Measure>,
    /// A claim of `data/paper/claims.toml` by id: its measure and reference, and each point's
    /// value judged with its rule (`design_outputs.reproduced`): what the declared inputs do to
    /// a claim, and whether any point inside their ranges reproduces it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub claim: Option<String>,
}

impl NamedMeasure {
    /// The measure (every measure has one once the pipeline is read).
    pub fn measure(&self) -> &Measure {
        self.measure
            .as_ref()
            .expect("a design measure is resolved when the pipeline is read")
    }
}

/// The default Morris grid.
pub const DEFAULT_MORRIS_LEVELS: usize = 4;

/// One input of a design.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignInput {
    /// The sweep key.
    pub key: String,
    /// Its declared distribution.
    pub distribution: Distribution,
}

/// The structure the estimators need.
#[derive(Clone, Debug, PartialEq)]
pub enum Structure {
    /// No estimator structure (Latin hypercube).
    Points,
    /// Morris trajectories and their steps.
    Morris(MorrisDesign),
    /// Saltelli's blocks.
    Sobol(SaltelliDesign),
}

/// A resolved design.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    /// `[design]` with every default written out (the inputs listed, the seed and levels
    /// given): what `plan.json` keeps, from which [`structure`] draws the design again.
    pub spec: RawDesign,
    /// The method.
    pub method: Method,
    /// The seed it was drawn from.
    pub seed: u64,
    /// The inputs, in the order of the points' coordinates.
    pub inputs: Vec<DesignInput>,
    /// Each point's probability per input (the argument of the input's quantile).
    pub probabilities: Vec<Vec<f64>>,
    /// What the estimators need.
    pub structure: Structure,
}

impl Design {
    /// The number of points.
    pub fn len(&self) -> usize {
        self.probabilities.len()
    }

    /// Whether the design has no point (a resolved design always has one).
    pub fn is_empty(&self) -> bool {
        self.probabilities.is_empty()
    }

    /// Input `i`'s value at point `j`.
    pub fn value(&self, j: usize, i: usize) -> f64 {
        self.inputs[i]
            .distribution
            .quantile(self.probabilities[j][i])
    }

    /// The sweep axis of the points: `design_point` = 0, 1, ..., every input linked.
    pub fn axis(&self) -> Axis {
        let n = self.len();
        Axis {
            key: DESIGN_KEY.into(),
            values: (0..n as i64).map(toml::Value::Integer).collect(),
            linked: (0..self.inputs.len())
                .map(|i| Linked {
                    key: self.inputs[i].key.clone(),
                    values: (0..n)
                        .map(|j| toml::Value::Float(self.value(j, i)))
                        .collect(),
                })
                .collect(),
        }
    }
}

/// A design that cannot be built: the field (under `design`) and what is wrong.
pub type DesignFault = (String, String);

/// Resolves `[design]` against the study's declared inputs and the grid's axes.
pub fn resolve(
    raw: &RawDesign,
    pipeline_seed: u64,
    declared: &[DeclaredInput],
    axes: &[Axis],
) -> Result<Design, DesignFault> {
    let at = |field: &str| format!("{FIELD}.{field}");
    if axes.iter().any(|a| a.key == DESIGN_KEY) {
        return Err((
            at("method"),
            format!("`{DESIGN_KEY}` is the design's axis: the sweep cannot have it too"),
        ));
    }
    let keys: Vec<(String, String)> = if raw.inputs.is_empty() {
        let mut keys: Vec<String> = Vec::new();
        for d in declared {
            if !d.swept && d.distribution().is_some() && !keys.contains(&d.key) {
                keys.push(d.key.clone());
            }
        }
        keys.into_iter().map(|k| (k, at("inputs"))).collect()
    } else {
        (raw.inputs.iter().enumerate())
            .map(|(i, k)| (k.clone(), at(&format!("inputs[{i}]"))))
            .collect()
    };
    let mut inputs = Vec::with_capacity(keys.len());
    for (key, field) in &keys {
        if inputs.iter().any(|i: &DesignInput| &i.key == key) {
            return Err((field.clone(), format!("`{key}` is listed twice")));
        }
        if axes.iter().any(|a| &a.key == key) {
            return Err((
                field.clone(),
                format!("`{key}` is a sweep axis too: a design input is set by the design only"),
            ));
        }
        inputs.push(DesignInput {
            key: key.clone(),
            distribution: distribution_of(key, declared).map_err(|m| (field.clone(), m))?,
        });
    }
    if inputs.is_empty() {
        return Err((
            at("inputs"),
            "no input: declare a distribution for an input (`[uncertainty] inputs`) or list the design's inputs".into(),
        ));
    }
    let seed = raw.seed.unwrap_or(pipeline_seed);
    let spec = RawDesign {
        method: raw.method,
        inputs: inputs.iter().map(|i| i.key.clone()).collect(),
        trajectories: raw.trajectories,
        levels: match raw.method {
            Method::Morris => Some(raw.levels.unwrap_or(DEFAULT_MORRIS_LEVELS)),
            _ => raw.levels,
        },
        samples: raw.samples,
        seed: Some(seed),
        measures: raw.measures.clone(),
    };
    let (probabilities, structure) = draw(&spec)?;
    let mut names: Vec<&str> = Vec::new();
    for (i, m) in spec.measures.iter().enumerate() {
        if names.contains(&m.name.as_str()) {
            return Err((
                at(&format!("measure[{i}].name")),
                format!("`{}` is used twice: expected unique measure names", m.name),
            ));
        }
        names.push(&m.name);
    }
    Ok(Design {
        method: raw.method,
        seed,
        spec,
        inputs,
        probabilities,
        structure,
    })
}

/// The points' probabilities and the estimators' structure of a resolved design's `spec` (its
/// inputs listed, its seed given): a pure function of it, so `plan.json`'s copy draws the same
/// design again.
pub fn draw(spec: &RawDesign) -> Result<(Vec<Vec<f64>>, Structure), DesignFault> {
    let at = |field: &str| format!("{FIELD}.{field}");
    let k = spec.inputs.len();
    let seed = spec.seed.unwrap_or_default();
    let allowed: &[&str] = match spec.method {
        Method::Morris => &["trajectories", "levels"],
        Method::LatinHypercube | Method::Sobol => &["samples"],
    };
    for (name, given) in [
        ("trajectories", spec.trajectories.is_some()),
        ("levels", spec.levels.is_some()),
        ("samples", spec.samples.is_some()),
    ] {
        if given && !allowed.contains(&name) {
            return Err((
                at(name),
                format!(
                    "a {} design takes `{}`, not `{name}`",
                    spec.method.name(),
                    allowed.join("` and `")
                ),
            ));
        }
    }
    let need = |v: Option<usize>, name: &str| {
        v.ok_or_else(|| {
            (
                at(name),
                format!("a {} design needs `{name}`", spec.method.name()),
            )
        })
    };
    let design_error = |field: &str, e: sensitivity::DesignError| (at(field), e.to_string());
    let (probabilities, structure) = match spec.method {
        Method::LatinHypercube => {
            let n = need(spec.samples, "samples")?;
            if n < 2 {
                return Err((
                    at("samples"),
                    format!("{n} points: a Latin hypercube needs at least 2"),
                ));
            }
            (sensitivity::latin_hypercube(n, k, seed), Structure::Points)
        }
        Method::Morris => {
            let r = need(spec.trajectories, "trajectories")?;
            let levels = spec.levels.unwrap_or(DEFAULT_MORRIS_LEVELS);
            let d = sensitivity::morris(r, levels, k, seed).map_err(|e| {
                let field = match e {
                    sensitivity::DesignError::Levels { .. } => "levels",
                    _ => "trajectories",
                };
                design_error(field, e)
            })?;
            (d.probabilities(), Structure::Morris(d))
        }
        Method::Sobol => {
            let n = need(spec.samples, "samples")?;
            let d = sensitivity::saltelli(n, k, seed).map_err(|e| design_error("samples", e))?;
            (d.points.clone(), Structure::Sobol(d))
        }
    };
    Ok((probabilities, structure))
}

/// The design of a resolved `spec` (as `plan.json` keeps it) over the study's declared inputs:
/// the same points, values and structure as when the pipeline was read.
pub fn redraw(spec: &RawDesign, declared: &[DeclaredInput]) -> Result<Design, DesignFault> {
    let (probabilities, structure) = draw(spec)?;
    let inputs = (spec.inputs.iter().enumerate())
        .map(|(i, key)| {
            distribution_of(key, declared)
                .map(|distribution| DesignInput {
                    key: key.clone(),
                    distribution,
                })
                .map_err(|m| (format!("{FIELD}.inputs[{i}]"), m))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Design {
        spec: spec.clone(),
        method: spec.method,
        seed: spec.seed.unwrap_or_default(),
        inputs,
        probabilities,
        structure,
    })
}

/// The one distribution declared for `key` (every file it reaches agreeing).
fn distribution_of(key: &str, declared: &[DeclaredInput]) -> Result<Distribution, String> {
    let rows: Vec<&DeclaredInput> = declared.iter().filter(|d| d.key == key).collect();
    if rows.is_empty() {
        return Err(format!(
            "`{key}` is not a declared input: declare it with a distribution in `[uncertainty] inputs` of its data file or of the pipeline"
        ));
    }
    let mut found: Option<(Distribution, &str)> = None;
    for r in &rows {
        let Some(d) = r.distribution() else {
            return Err(format!(
                "`{key}` ({}) declares no range or distribution: give it `low` and `high` or a `distribution`",
                r.file
            ));
        };
        match &found {
            Some((other, file)) if *other != d => {
                return Err(format!(
                    "`{key}` has one distribution in {file} and another in {}: a design gives every vehicle one value, so declare it once in the pipeline (a `:scale` factor suits a fleet)",
                    r.file
                ));
            }
            Some(_) => {}
            None => found = Some((d, &r.file)),
        }
    }
    Ok(found.expect("rows is not empty").0)
}
