//! Shards: a sweep split over processes (`--shard K/N`, a Slurm array task), round-robin over the
//! plan order.

use serde::{Deserialize, Serialize};

use crate::pipeline::error::PipelineError;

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
