//! The runs a `wvbi run` works on: its shard's, narrowed by `--only KEY=VALUE` (all of them).
//!
//! A value matches an axis value of the same text or the same number; since the plan is the
//! cartesian product of its axes, a run matches when each named axis' value does, so the
//! selection is per axis value, not per run, and a shard enumerates only its own runs.

use crate::pipeline::error::PipelineError;
use crate::pipeline::plan::{SweepPlan, parameter_text};
use crate::pipeline::shard::Shard;

/// Whether an axis value's text matches an `--only` value.
fn matches(text: &str, wanted: &str) -> bool {
    text == wanted
        || matches!((text.parse::<f64>(), wanted.parse::<f64>()), (Ok(a), Ok(b)) if a == b)
}

/// Per named axis (its position), which of its values every `--only` on it accepts.
fn accepted(plan: &SweepPlan, only: &[(String, String)]) -> Vec<(usize, Vec<bool>)> {
    let axes = &plan.pipeline().axes;
    let mut out: Vec<(usize, Vec<bool>)> = Vec::new();
    for (key, wanted) in only {
        let Some(a) = axes.iter().position(|a| &a.key == key) else {
            continue;
        };
        let ok: Vec<bool> = axes[a]
            .values
            .iter()
            .map(|v| matches(&parameter_text(v), wanted))
            .collect();
        match out.iter_mut().find(|(b, _)| *b == a) {
            Some((_, prev)) => prev.iter_mut().zip(&ok).for_each(|(p, o)| *p &= *o),
            None => out.push((a, ok)),
        }
    }
    out
}

/// `--only` must name sweep keys and match at least one planned run (in any shard); else the
/// error lists the keys, or each named key's values in the plan.
pub fn check_only(plan: &SweepPlan, only: &[(String, String)]) -> Result<(), PipelineError> {
    let axes = &plan.pipeline().axes;
    let keys = || {
        axes.iter()
            .map(|a| a.key.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    for key in only.iter().map(|(k, _)| k) {
        if !axes.iter().any(|a| &a.key == key) {
            return Err(PipelineError::Plan(format!(
                "--only {key}: not a sweep key (the sweep has {})",
                keys()
            )));
        }
    }
    if accepted(plan, only)
        .iter()
        .all(|(_, ok)| ok.iter().any(|&x| x))
    {
        return Ok(());
    }
    let asked: Vec<String> = only.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let values: Vec<String> = only
        .iter()
        .map(|(k, _)| {
            let axis = axes.iter().find(|a| &a.key == k).expect("checked above");
            let texts: Vec<String> = axis.values.iter().map(parameter_text).collect();
            format!("{k} = {}", texts.join(", "))
        })
        .collect();
    Err(PipelineError::Plan(format!(
        "--only {}: no planned run matches; the sweep has {}",
        asked.join(" "),
        values.join("; ")
    )))
}

/// Whether `only` selects a run (by plan index), its `--only` on the axis `except` left out
/// (the critical search varies the basic wind speed: an `--only` on it narrows the grid, not
/// the search).
pub fn selects_except<'a>(
    plan: &'a SweepPlan,
    only: &[(String, String)],
    except: &str,
) -> impl Fn(usize) -> bool + 'a {
    let kept: Vec<(String, String)> = only.iter().filter(|(k, _)| k != except).cloned().collect();
    let accepted = accepted(plan, &kept);
    move |index| {
        let choice = plan.choice(index);
        accepted.iter().all(|(a, ok)| ok[choice[*a]])
    }
}

/// The plan indices of the runs of `shard` that `only` selects, in plan order.
pub fn selected(plan: &SweepPlan, shard: Shard, only: &[(String, String)]) -> Vec<usize> {
    let accepted = accepted(plan, only);
    (shard.index..plan.len())
        .step_by(shard.count)
        .filter(|&i| {
            accepted.is_empty() || {
                let choice = plan.choice(i);
                accepted.iter().all(|(a, ok)| ok[choice[*a]])
            }
        })
        .collect()
}
