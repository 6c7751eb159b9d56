//! Shards: a sweep's jobs split across the tasks of a cluster job array, each task running its
//! share into its own results file (`fibersweep run --shard I/N`), merged afterwards
//! (`fibersweep merge`). The assignment is a function of the sweep alone, so every task computes
//! the same one: longest processing time first by [`super::cost::job_seconds`], each job to the
//! shard with the least estimated work so far (ties: the lower id, the lower shard).

use super::cost;
use anyhow::{anyhow, bail, Result};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Shard `index` (0-based) of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: usize,
    /// Shards in all.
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

/// The shard of every job (by position, of jobs estimated to take `cost` CPU seconds each) and
/// each shard's estimated CPU seconds: a job `given` a shard (one a grown sweep kept) stays in it,
/// the others go longest first, each to the lightest shard so far.
/// O(J log J + J log N): a sweep of 10⁵ jobs in 10³ shards is assigned in milliseconds.
pub fn assign(cost: &[f64], count: usize, given: &[Option<usize>]) -> (Vec<usize>, Vec<f64>) {
    let mut load = vec![0.0; count];
    let mut shard_of = vec![0; cost.len()];
    for (i, shard) in given.iter().enumerate().filter_map(|(i, s)| s.filter(|&s| s < count).map(|s| (i, s))) {
        shard_of[i] = shard;
        load[shard] += cost[i];
    }
    let order = cost::longest_first(cost).into_iter().filter(|&i| given.get(i).copied().flatten().is_none_or(|s| s >= count));
    // The lightest shard on top (a min-heap by load, then index).
    let mut lightest: BinaryHeap<Reverse<Load>> = load.iter().enumerate().map(|(shard, &seconds)| Reverse(Load { seconds, shard })).collect();
    for i in order {
        let Some(Reverse(mut top)) = lightest.pop() else { break };
        shard_of[i] = top.shard;
        top.seconds += cost[i];
        lightest.push(Reverse(top));
    }
    for Reverse(l) in lightest {
        load[l.shard] = l.seconds;
    }
    (shard_of, load)
}

/// A shard's estimated work, ordered by seconds, then shard index.
#[derive(PartialEq)]
struct Load {
    seconds: f64,
    shard: usize,
}

impl Eq for Load {}

impl PartialOrd for Load {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Load {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.seconds.total_cmp(&other.seconds).then(self.shard.cmp(&other.shard))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::Sweep;

    fn env(vars: &'static [(&'static str, &'static str)]) -> impl Fn(&str) -> Option<String> {
        move |name| vars.iter().find(|(k, _)| *k == name).map(|(_, v)| v.to_string())
    }

    #[test]
    fn shards_parse_from_text_or_the_slurm_array() {
        assert_eq!(Shard::parse("2/4", env(&[])).unwrap(), Shard { index: 2, count: 4 });
        let array = env(&[("SLURM_ARRAY_TASK_ID", "12"), ("SLURM_ARRAY_TASK_MIN", "10"), ("SLURM_ARRAY_TASK_COUNT", "5")]);
        assert_eq!(Shard::parse("slurm", array).unwrap(), Shard { index: 2, count: 5 });
        let missing = Shard::parse("slurm", env(&[("SLURM_ARRAY_TASK_ID", "1")])).unwrap_err().to_string();
        assert!(missing.contains("SLURM_ARRAY_TASK_MIN is not set"), "{missing}");
        for bad in ["4/4", "-1/4", "1/0", "a/b", "2"] {
            assert!(Shard::parse(bad, env(&[])).unwrap_err().to_string().contains("expected I/N"), "{bad}");
        }
    }

    /// Every job in exactly one shard, the same assignment each time, and the longest-first greedy
    /// within its bound: the largest shard under the mean plus the largest job.
    #[test]
    fn the_assignment_is_a_balanced_deterministic_partition() {
        let text = "[fixed]\nn_beads = 15\nperiods = 3\n[grid]\nk_bend = [10, 20, 50, 100, 300]\nc0 = [inf, 0.5, 0.1]\nintegrator = [\"euler\", \"rk4\"]\n";
        let sweep = Sweep::parse(text, "test").unwrap();
        for count in [1, 3, 4, 7] {
            let costs = crate::sweep::costs(&sweep.jobs);
            let (shard_of, load) = assign(&costs, count, &[]);
            assert_eq!(assign(&costs, count, &[]), (shard_of.clone(), load.clone()));
            assert!(shard_of.iter().all(|&s| s < count));
            for (s, l) in load.iter().enumerate() {
                let sum: f64 = costs.iter().zip(&shard_of).filter(|(_, &o)| o == s).map(|(c, _)| c).sum();
                assert!((sum - l).abs() <= 1e-9 * l.max(1.0), "shard {s}: load {l} against its jobs' {sum}");
            }
            let mean = costs.iter().sum::<f64>() / count as f64;
            let largest_job = costs.iter().cloned().fold(0.0, f64::max);
            assert!(load.iter().all(|&l| l <= mean + largest_job), "{load:?}");
        }
    }
}
