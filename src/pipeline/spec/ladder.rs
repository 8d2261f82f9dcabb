//! `[ladder]`: the replication ladder (issue 25 part 3), every modelling difference between the
//! paper's model and wvbi's as one rung, switched one at a time from the pipeline's base model
//! (rung 0, `[model]`: the paper's) towards wvbi's.
//!
//! ```toml
//! [[ladder.rung]]
//! name = "wind averaged over the truck"
//! key = "vehicle.aerodynamics.wind_averaging_length_m"   # any sweep key
//! paper = 0.0                                             # its value in the paper's model
//! wvbi = 8.0                                              # and in wvbi's
//! source = "paper l. 267-269: the wind at the vehicle is interpolated from the deck nodes"
//!
//! [[ladder.rung]]
//! name = "the stated criterion"
//! criterion = "stated"     # from this rung on the claims are judged on it, not the model's
//! source = "paper eq. 15 (raw LTR) against data/safety/criterion.toml"
//! ```
//!
//! A rung with a `key` is a run configuration: the sweep gets the axis `ladder_rung` (outermost)
//! whose value k sets every rung's key up to the k-th keyed one to its `wvbi` value and the
//! rest to their `paper` values. A `criterion` rung changes how the claims are judged, not the
//! runs: it measures the previous rung's runs. The report evaluates every claim on every rung
//! (table `replication_ladder`, page `report/ladder.html`).

use serde::{Deserialize, Serialize};

use crate::pipeline::spec::keys::{Axis, Linked};
use crate::report::{LADDER_KEY, LadderRung, ModelSpec};

/// `[ladder]` as written.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawLadder {
    pub rung: Vec<RawRung>,
}

/// One `[[ladder.rung]]`: a `key` with its `paper` and `wvbi` values, or a `criterion`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawRung {
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub key: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<toml::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wvbi: Option<toml::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub criterion: Option<String>,
    #[serde(default)]
    pub source: String,
}

/// A ladder that cannot be built: the field (under `ladder`) and what is wrong.
pub type LadderFault = (String, String);

/// Checks a rung's key with its `[paper, wvbi]` values as a sweep axis; the values canonical.
pub type KeyCheck<'a> = dyn Fn(&str, [&toml::Value; 2]) -> Result<[toml::Value; 2], String> + 'a;

/// The rungs (rung 0 the base model) and the `ladder_rung` axis. `check_key(key, [paper, wvbi])`
/// validates a key's two values as a sweep axis would and returns them canonical; `swept` are
/// the `[sweep]` keys, which a rung may not also switch.
pub fn resolve(
    raw: &RawLadder,
    model: &ModelSpec,
    swept: &[&str],
    check_key: &KeyCheck<'_>,
) -> Result<(Vec<LadderRung>, Axis), LadderFault> {
    if raw.rung.is_empty() {
        return Err(("ladder.rung".into(), "expected at least one rung".into()));
    }
    let mut rungs = vec![LadderRung {
        name: model.name.clone(),
        setting: String::new(),
        paper_value: String::new(),
        wvbi_value: String::new(),
        criterion: model.criterion.clone(),
        axis_value: 0,
        source: if model.description.is_empty() {
            "the pipeline's base model".into()
        } else {
            model.description.clone()
        },
    }];
    // Each keyed rung's key and its two values, in order.
    let mut keyed: Vec<(String, [toml::Value; 2])> = Vec::new();
    let mut criterion = model.criterion.clone();
    for (i, r) in raw.rung.iter().enumerate() {
        let at = |f: &str| format!("ladder.rung[{i}].{f}");
        if r.name.trim().is_empty() {
            return Err((at("name"), "expected a non-empty name".into()));
        }
        if raw.rung[..i].iter().any(|o| o.name == r.name) || r.name == model.name {
            return Err((
                at("name"),
                format!("`{}` is used twice: expected unique rung names", r.name),
            ));
        }
        let rung = match (&r.key, &r.criterion) {
            (Some(key), None) => {
                let (Some(paper), Some(wvbi)) = (&r.paper, &r.wvbi) else {
                    return Err((
                        at("key"),
                        format!("`{key}`: a keyed rung needs its `paper` and `wvbi` values"),
                    ));
                };
                if swept.contains(&key.as_str()) {
                    return Err((
                        at("key"),
                        format!("`{key}` is also a [sweep] axis: a rung cannot switch it"),
                    ));
                }
                if keyed.iter().any(|(k, _)| k == key) {
                    return Err((at("key"), format!("`{key}` is switched by two rungs")));
                }
                let values = check_key(key, [paper, wvbi])
                    .map_err(|m| (at("key"), format!("`{key}`: {m}")))?;
                if values[0] == values[1] {
                    return Err((
                        at("wvbi"),
                        format!(
                            "{}: the same as `paper`: a rung switches a value",
                            values[1]
                        ),
                    ));
                }
                let rung = LadderRung {
                    name: r.name.clone(),
                    setting: key.clone(),
                    paper_value: crate::simulate::run_config::parameter_text(&values[0]),
                    wvbi_value: crate::simulate::run_config::parameter_text(&values[1]),
                    criterion: criterion.clone(),
                    axis_value: keyed.len() as i64 + 1,
                    source: r.source.clone(),
                };
                keyed.push((key.clone(), values));
                rung
            }
            (None, Some(c)) => {
                if !["raw", "stated"].contains(&c.as_str()) {
                    return Err((
                        at("criterion"),
                        format!("`{c}`: expected `raw` or `stated`"),
                    ));
                }
                if *c == criterion {
                    return Err((
                        at("criterion"),
                        format!("`{c}` is already the criterion here: a rung switches a value"),
                    ));
                }
                let rung = LadderRung {
                    name: r.name.clone(),
                    setting: "criterion".into(),
                    paper_value: criterion.clone(),
                    wvbi_value: c.clone(),
                    criterion: c.clone(),
                    axis_value: keyed.len() as i64,
                    source: r.source.clone(),
                };
                criterion = c.clone();
                rung
            }
            _ => {
                return Err((
                    at("key"),
                    "expected exactly one of `key` (with `paper` and `wvbi`) and `criterion`"
                        .into(),
                ));
            }
        };
        rungs.push(rung);
    }
    let n = keyed.len() + 1;
    let axis = Axis {
        key: LADDER_KEY.into(),
        values: (0..n as i64).map(toml::Value::Integer).collect(),
        linked: keyed
            .iter()
            .enumerate()
            .map(|(j, (key, [paper, wvbi]))| Linked {
                key: key.clone(),
                values: (0..n)
                    .map(|v| if v > j { wvbi.clone() } else { paper.clone() })
                    .collect(),
            })
            .collect(),
    };
    Ok((rungs, axis))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rung(name: &str, key: Option<&str>, criterion: Option<&str>) -> RawRung {
        RawRung {
            name: name.into(),
            key: key.map(Into::into),
            paper: key.map(|_| toml::Value::Float(0.0)),
            wvbi: key.map(|_| toml::Value::Float(8.0)),
            criterion: criterion.map(Into::into),
            source: String::new(),
        }
    }

    fn same(_: &str, v: [&toml::Value; 2]) -> Result<[toml::Value; 2], String> {
        Ok([v[0].clone(), v[1].clone()])
    }

    #[test]
    fn rungs_switch_one_difference_each_and_a_criterion_reuses_the_runs() {
        let model = ModelSpec {
            name: "paper".into(),
            criterion: "raw".into(),
            description: String::new(),
        };
        let raw = RawLadder {
            rung: vec![
                rung("a", Some("simulation.a"), None),
                rung("crit", None, Some("stated")),
                rung("b", Some("vehicle.b"), None),
            ],
        };
        let (rungs, axis) = resolve(&raw, &model, &[], &same).unwrap();
        let axes: Vec<i64> = rungs.iter().map(|r| r.axis_value).collect();
        assert_eq!(axes, [0, 1, 1, 2]);
        let crit: Vec<&str> = rungs.iter().map(|r| r.criterion.as_str()).collect();
        assert_eq!(crit, ["raw", "raw", "stated", "stated"]);
        // Key a is wvbi's from axis value 1 on, key b from 2 on.
        assert_eq!(axis.values.len(), 3);
        let f =
            |l: &Linked| -> Vec<f64> { l.values.iter().map(|v| v.as_float().unwrap()).collect() };
        assert_eq!(f(&axis.linked[0]), [0.0, 8.0, 8.0]);
        assert_eq!(f(&axis.linked[1]), [0.0, 0.0, 8.0]);
    }

    #[test]
    fn bad_rungs_name_their_field() {
        let model = ModelSpec {
            name: "paper".into(),
            criterion: "raw".into(),
            description: String::new(),
        };
        let err = |rungs: Vec<RawRung>, swept: &[&str]| {
            resolve(&RawLadder { rung: rungs }, &model, swept, &|k: &str, v| {
                if k.starts_with("nope") {
                    Err("unknown sweep key".into())
                } else {
                    same(k, v)
                }
            })
            .unwrap_err()
        };
        let e = err(vec![rung("x", Some("nope.x"), None)], &[]);
        assert_eq!(e.0, "ladder.rung[0].key");
        assert!(e.1.contains("`nope.x`: unknown sweep key"), "{}", e.1);
        let e = err(
            vec![rung("x", Some("simulation.a"), None)],
            &["simulation.a"],
        );
        assert!(e.1.contains("also a [sweep] axis"), "{}", e.1);
        let e = err(vec![rung("x", None, Some("raw"))], &[]);
        assert_eq!(e.0, "ladder.rung[0].criterion");
        let e = err(vec![rung("x", None, Some("filtered"))], &[]);
        assert!(
            e.1.contains("`filtered`: expected `raw` or `stated`"),
            "{}",
            e.1
        );
        let e = err(vec![rung("x", None, None)], &[]);
        assert!(e.1.contains("exactly one of"), "{}", e.1);
        let e = err(vec![rung("paper", Some("simulation.a"), None)], &[]);
        assert_eq!(e.0, "ladder.rung[0].name");
    }
}
