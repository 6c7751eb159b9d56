//! Shards: a sweep's jobs split across the tasks of a cluster job array, each task running its
//! share into its own results file (`fibersweep run --shard I/N`), merged afterwards
//! (`fibersweep merge`). The assignment is a function of the sweep alone, so every task computes
//! the same one: longest processing time first by [`crate::cost::job_seconds`], each job to the
//! shard with the least estimated work so far (ties: the lower id, the lower shard).

use crate::cost;
use crate::sweep::Job;
use anyhow::{anyhow, bail, Result};

/// Shard `index` (0-based) of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// `I/N` (0 ≤ I < N), or `slurm`: I and N of this Slurm array task, from `env`
    /// (SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN, SLURM_ARRAY_TASK_COUNT).
    pub fn parse(text: &str, env: impl Fn(&str) -> Option<String>) -> Result<Shard> {
        if text == "slurm" {
            let var = |name: &str| -> Result<usize> {
                let value = env(name).ok_or_else(|| {
                    anyhow!("--shard slurm: {name} is not set: not inside a Slurm job array (submit with `sbatch --array`), or give --shard I/N")
                })?;
                value.trim().parse().map_err(|_| anyhow!("--shard slurm: {name} = {value:?}: expected a non-negative integer"))
            };
            let (id, min, count) = (var("SLURM_ARRAY_TASK_ID")?, var("SLURM_ARRAY_TASK_MIN")?, var("SLURM_ARRAY_TASK_COUNT")?);
            if id < min || id - min >= count {
                bail!("--shard slurm: SLURM_ARRAY_TASK_ID = {id} is not within SLURM_ARRAY_TASK_MIN = {min} and SLURM_ARRAY_TASK_COUNT = {count}");
            }
            return Ok(Shard { index: id - min, count });
        }
        let expected = || anyhow!("--shard {text:?}: expected I/N with 0 ≤ I < N (for example 0/4), or slurm");
        let (i, n) = text.split_once('/').ok_or_else(expected)?;
        let (index, count) = (i.trim().parse::<usize>().map_err(|_| expected())?, n.trim().parse::<usize>().map_err(|_| expected())?);
        if index >= count {
            return Err(expected());
        }
        Ok(Shard { index, count })
    }
}

/// The shard of every job (by position in `jobs`) and each shard's estimated CPU seconds.
pub fn assign(jobs: &[Job], count: usize, converge: bool) -> (Vec<usize>, Vec<f64>) {
    let cost: Vec<f64> = jobs.iter().map(|j| cost::job_seconds(&j.run, converge)).collect();
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| cost[b].total_cmp(&cost[a]).then(jobs[a].id.cmp(&jobs[b].id)));
    let mut load = vec![0.0f64; count];
    let mut shard_of = vec![0; jobs.len()];
    for i in order {
        let lightest = (0..count).min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b))).unwrap_or(0);
        shard_of[i] = lightest;
        load[lightest] += cost[i];
    }
    (shard_of, load)
}
