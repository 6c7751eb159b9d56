//! Sweep files: fixed parameters plus grid axes, expanded into jobs. Everything a sweep will run is
//! read and checked here, before any job starts; every error names the file, the key and what was
//! expected.
//!
//! ```toml
//! [sweep]                      # optional
//! converge = true              # also run each job one refinement finer (default false)
//! lambda_tol = 0.1             # converged: final λxz agrees within this, degrees (default 0.1)
//! record = "last_rotation"    # also keep the bead centres through each job's last rotation
//! [drift]                      # optional: thresholds of the drift rule
//! min_rate = 0.05              # degrees per rotation (default 0.05)
//! z = 3.0                      # standard errors (default 3)
//! [classify]                   # optional: thresholds of the configurational classes
//! turn_hook = 150              # (every threshold: rules::THRESHOLDS)
//! [fixed]                      # one value per key
//! n_beads = 15
//! [grid]                       # one list per key: the Cartesian product is the jobs
//! k_bend = [10, 100]
//! c0 = [inf, 0.5]
//! ```

pub mod cost;
pub mod point;
pub mod rules;
pub mod shard;

use anyhow::{anyhow, bail, Result};
use fiber_core::params::{param_of, Value};
use fiber_core::{Run, Snapshots};
use point::Point;
use rules::Rules;
use shard::Shard;
use std::collections::HashMap;
use std::path::Path;

/// The keys of `[sweep]` that are not thresholds of [`rules::THRESHOLDS`].
const SWEEP_FLAGS: [&str; 2] = ["converge", "record"];

/// A grid axis: a key and its values in the file's order (axes themselves come sorted by key).
#[derive(Clone, Debug)]
pub struct Axis {
    /// Its parameter key.
    pub key: &'static str,
    /// Its values.
    pub values: Vec<Value>,
}

/// One job: a point of the grid.
#[derive(Clone, Debug)]
pub struct Job {
    /// Position in the grid, row-major over the axes sorted by name (last axis fastest): the same
    /// sweep file always gives the same ids.
    pub id: u64,
    /// `key=value` of each axis.
    pub label: String,
    /// The checked run.
    pub run: Run,
}

/// Each job's estimated CPU seconds (with its finer run when `converge`).
pub fn costs(jobs: &[Job], converge: bool) -> Vec<f64> {
    jobs.iter().map(|j| cost::job_seconds(&j.run, converge)).collect()
}

/// A parsed, checked sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file's text.
    pub text: String,
    /// The `[fixed]` values, in the file's order.
    pub fixed: Point,
    /// The grid axes, sorted by key.
    pub axes: Vec<Axis>,
    /// The jobs (all, or this shard's).
    pub jobs: Vec<Job>,
    /// Whether each job is also run one refinement finer.
    pub converge: bool,
    /// What its jobs are judged by (`[sweep] lambda_tol`, `[drift]`, `[classify]`).
    pub rules: Rules,
    /// Which bead centres each job keeps (`[sweep] record`): none, or its last rotation's.
    pub record: Snapshots,
    /// The identity of the whole sweep ([`Sweep::identity`]), shard or not.
    id: String,
    /// Set when `jobs` is one shard's share of the sweep's.
    pub shard: Option<Shard>,
    /// The sweep files of the versions an output held before this one, oldest first (empty for a
    /// sweep run afresh): they fix the ids (and shards) of the jobs this version keeps
    /// ([`Sweep::grown_from`]).
    pub history: Vec<String>,
    /// Jobs of the whole sweep.
    pub total_jobs: usize,
}

impl Sweep {
    /// Read and check a sweep file.
    pub fn load(path: &Path) -> Result<Sweep> {
        let text = std::fs::read_to_string(path).map_err(|e| anyhow!("{}: cannot read the sweep file: {e}", path.display()))?;
        Sweep::parse(&text, &path.display().to_string())
    }

    /// Parse sweep text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Sweep> {
        let doc: toml::Table = text.parse().map_err(|e| anyhow!("{file}: not valid TOML: {e}"))?;
        let bad = |key: &str, msg: String| anyhow!("{file}: `{key}`: {msg}");
        for (name, item) in &doc {
            match (name.as_str(), item) {
                ("sweep" | "drift" | "classify" | "fixed" | "grid", toml::Value::Table(_)) => {}
                ("sweep" | "drift" | "classify" | "fixed" | "grid", other) => {
                    return Err(bad(name, format!("expected a table [{name}], found {}", other.type_str())))
                }
                _ => return Err(bad(name, "unknown section: expected [sweep], [drift], [classify], [fixed] or [grid]".into())),
            }
        }
        let section = |name: &str| doc.get(name).and_then(|v| v.as_table()).cloned().unwrap_or_default();

        let (mut converge, mut record, mut rules) = (false, Snapshots::None, Rules::default());
        for name in rules::SECTIONS {
            for (key, v) in &section(name) {
                let at = format!("{name}.{key}");
                match (name, key.as_str()) {
                    ("sweep", "converge") => converge = v.as_bool().ok_or_else(|| bad(&at, format!("expected true or false, found {}", v.type_str())))?,
                    ("sweep", "record") => {
                        record = match v.as_str() {
                            Some("outcomes") => Snapshots::None,
                            Some("last_rotation") => Snapshots::LastRotation,
                            _ => return Err(bad(&at, format!("expected \"outcomes\" or \"last_rotation\", found {v}"))),
                        }
                    }
                    _ => {
                        let flags = if name == "sweep" { &SWEEP_FLAGS[..] } else { &[] };
                        let known = || flags.iter().copied().chain(rules::keys_of(name)).collect::<Vec<_>>().join(", ");
                        let t = rules::threshold_of(name, key).ok_or_else(|| bad(&at, format!("unknown key: expected one of {}", known())))?;
                        rules.set(t, v).map_err(|e| bad(&at, e))?;
                    }
                }
            }
        }

        let fixed = point::point_of_table(&section("fixed"), "fixed").map_err(|(key, e)| bad(&key, e))?;
        let mut axes = Vec::new();
        for (key, v) in &section("grid") {
            let p = param_of(key).ok_or_else(|| bad(&format!("grid.{key}"), point::unknown_key()))?;
            if point::get(&fixed, p.key).is_some() {
                return Err(bad(&format!("grid.{key}"), "set in both [fixed] and [grid]: expected one of them".into()));
            }
            let list = v.as_array().ok_or_else(|| bad(&format!("grid.{key}"), format!("expected a list of values, found {}", v.type_str())))?;
            if list.is_empty() {
                return Err(bad(&format!("grid.{key}"), "empty axis: expected at least one value".into()));
            }
            let values = list.iter().map(|v| point::value_of(p, v)).collect::<std::result::Result<Vec<_>, _>>().map_err(|e| bad(&format!("grid.{key}"), e))?;
            if let Some(repeated) = values.iter().enumerate().find_map(|(i, v)| values[..i].contains(v).then_some(v)) {
                return Err(bad(&format!("grid.{key}"), format!("{repeated} twice: expected each value once (a repeated value runs the same job twice)")));
            }
            axes.push(Axis { key: p.key, values });
        }
        let every_job: Point = fixed.iter().cloned().chain(axes.iter().map(|a| (a.key, a.values[0].clone()))).collect();
        if let Some(key) = point::missing(&every_job).next() {
            bail!("{file}: `{key}`: missing: expected it in [fixed] or [grid]");
        }

        let total: usize = axes.iter().map(|a| a.values.len()).product();
        let mut jobs = Vec::with_capacity(total);
        for id in 0..total {
            let mut point = fixed.clone();
            let mut rest = id;
            let mut label = Vec::new();
            for axis in axes.iter().rev() {
                let value = &axis.values[rest % axis.values.len()];
                rest /= axis.values.len();
                point.push((axis.key, value.clone()));
                label.push(format!("{}={}", axis.key, value));
            }
            label.reverse();
            let label = label.join(" ");
            let run = point::spec_of(&point).map_err(|e| anyhow!("{file}: {e}"))?.validate().map_err(|e| match label.is_empty() {
                true => anyhow!("{file}: {e}"),
                false => anyhow!("{file}: job {id} ({label}): {e}"),
            })?;
            jobs.push(Job { id: id as u64, label, run });
        }
        let mut sweep = Sweep {
            text: text.to_string(),
            fixed,
            axes,
            total_jobs: jobs.len(),
            jobs,
            converge,
            rules,
            record,
            id: String::new(),
            shard: None,
            history: Vec::new(),
        };
        sweep.id = sweep.hash();
        Ok(sweep)
    }

    /// Only the jobs of `shard` ([`shard::assign`]), and every shard's estimated CPU seconds. A
    /// grown sweep's shares grow with it: each version's jobs kept from the one before stay in
    /// their shard, and only its new jobs are spread over the shards.
    pub fn restrict_to(mut self, shard: Shard) -> Result<(Sweep, Vec<f64>)> {
        let mut shard_by_key: HashMap<String, usize> = HashMap::new();
        let mut assign = |jobs: &[Job], converge: bool| {
            let given: Vec<Option<usize>> = jobs.iter().map(|j| shard_by_key.get(&key_of(&j.run)).copied()).collect();
            let (shard_of, loads) = shard::assign(&costs(jobs, converge), shard.count, &given);
            shard_by_key = jobs.iter().zip(&shard_of).map(|(j, &s)| (key_of(&j.run), s)).collect();
            (shard_of, loads)
        };
        for version in self.earlier()? {
            assign(&version.jobs, version.converge);
        }
        let (shard_of, loads) = assign(&self.jobs, self.converge);
        // `retain` visits the jobs in order, as `shard_of` lists them.
        let mut mine = shard_of.iter().map(|&s| s == shard.index);
        self.jobs.retain(|_| mine.next().unwrap_or(false));
        self.shard = Some(shard);
        Ok((self, loads))
    }

    /// This sweep as the next version of an output that held the sweep files `earlier` (oldest
    /// first): a job it shares with the last of them (the same resolved parameters) keeps that
    /// one's id, a new job takes the next id no version has used, in grid order. So the ids of
    /// finished jobs never change, and every shard of an output computes the same ones. With no
    /// history, ids are the grid positions. Apply before [`Sweep::restrict_to`].
    pub fn grown_from(mut self, earlier: &[String]) -> Result<Sweep> {
        if earlier.is_empty() {
            return Ok(self);
        }
        self.history = earlier.to_vec();
        let (mut ids, mut next) = (HashMap::new(), 0);
        let mut number = |jobs: &mut [Job]| {
            let mut now = HashMap::with_capacity(jobs.len());
            for job in jobs {
                let key = key_of(&job.run);
                job.id = ids.get(&key).copied().unwrap_or_else(|| {
                    next += 1;
                    next - 1
                });
                now.insert(key, job.id);
            }
            ids = now;
        };
        for mut version in self.earlier()? {
            number(&mut version.jobs);
        }
        number(&mut self.jobs);
        self.jobs.sort_by_key(|j| j.id);
        self.id = self.hash();
        Ok(self)
    }

    /// The earlier versions of [`Sweep::history`], parsed, with their ids as grid positions.
    fn earlier(&self) -> Result<Vec<Sweep>> {
        let name = |k: usize| format!("version {} of {} of the sweep (as the output's history keeps it)", k + 1, self.history.len() + 1);
        self.history.iter().enumerate().map(|(k, text)| Sweep::parse(text, &name(k))).collect()
    }

    /// The description's lines that say how jobs are judged and kept (not which jobs there
    /// are): a grown sweep must agree with the one before on them.
    pub fn settings(&self) -> Vec<String> {
        let jobs = |l: &String| ["jobs = ", "shard = ", "fixed.", "grid."].iter().any(|p| l.starts_with(p));
        let mut lines: Vec<String> = self.description().into_iter().filter(|l| !jobs(l)).collect();
        lines.extend(self.shard.map(|s| format!("shard {s}")));
        lines
    }
}

/// A run's resolved parameters, exact to the bit: what identifies a job across versions of a sweep.
pub fn key_of(run: &Run) -> String {
    let mut key = String::new();
    for v in point::values_of(run) {
        match v {
            Value::Number(x) => key += &format!(" {:016x}", x.to_bits()),
            other => key += &format!(" {other}"),
        }
    }
    key
}

impl Sweep {
    /// The sweep as canonical lines (sorted keys, no comments): what a changed sweep is diffed by.
    pub fn description(&self) -> Vec<String> {
        let mut lines = vec![format!("jobs = {}", self.jobs.len())];
        if let Some(shard) = self.shard {
            lines.push(format!("shard = {shard} of {} jobs", self.total_jobs));
        }
        lines.push(format!("sweep.converge = {}", self.converge));
        let mut record = (self.record != Snapshots::None).then(|| "sweep.record = \"last_rotation\"".to_string());
        for t in &rules::THRESHOLDS {
            // `record` sits before the classes' thresholds, where it always has: the identity is a
            // hash of these lines, and files written before must keep resuming.
            if t.section == "classify" {
                lines.extend(record.take());
            }
            lines.push(format!("{} = {}", t.name(), self.rules.get(t)));
        }
        let mut fixed: Vec<String> = self.fixed.iter().map(|(k, v)| format!("fixed.{k} = {v}")).collect();
        fixed.sort();
        lines.extend(fixed);
        lines.extend(self.axes.iter().map(|a| format!("grid.{} = [{}]", a.key, a.values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "))));
        lines
    }

    /// The sweep's identity: a hash of the results layout's version, the description and every
    /// job's resolved parameters (exact bits), so a comment or the order of keys is not a new
    /// sweep, but a changed value or default is. The same for every shard of it.
    pub fn identity(&self) -> String {
        self.id.clone()
    }

    /// What an output's journal holds: the sweep's identity, and which shard of it.
    pub fn output_identity(&self) -> String {
        match self.shard {
            Some(shard) => format!("{} shard {shard}", self.id),
            None => self.id.clone(),
        }
    }

    fn hash(&self) -> String {
        // The layout the journal's records are packed in belongs to the identity too.
        let mut text = format!("schema {}\n{}", crate::SCHEMA_VERSION, self.description().join("\n"));
        for job in &self.jobs {
            text += &format!("\n{}{}", job.id, key_of(&job.run));
        }
        format!("{:016x}", crate::fnv1a64(text.as_bytes()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fiber_core::{Flow, Integrator};

    const FIXED: &str = "[fixed]\nn_beads = 4\nk1 = 0.1\nk2 = 0.1\n";

    #[test]
    fn job_ids_do_not_depend_on_the_order_keys_are_written_in() {
        let a = Sweep::parse(&format!("{FIXED}[grid]\nk_bend = [10, 20]\nc0 = [inf, 0.5, 0.1]\n"), "a.toml").unwrap();
        let b = Sweep::parse(&format!("[grid]\nc0 = [inf, 0.5, 0.1]\nk_bend = [10, 20]\n{FIXED}"), "b.toml").unwrap();
        let labels = |s: &Sweep| s.jobs.iter().map(|j| (j.id, j.label.clone())).collect::<Vec<_>>();
        assert_eq!(labels(&a), labels(&b));
        assert_eq!(a.jobs.len(), 6);
        // Axes sorted by key, the last fastest, values in the file's order.
        assert_eq!(a.jobs[1].label, "c0=inf k_bend=20");
        assert_eq!(a.jobs[2].label, "c0=0.5 k_bend=10");
        assert_eq!(a.jobs[5].run.c0, 0.1);
        assert_eq!(a.jobs[5].run.fiber.k_bend, vec![20.0; 3]);
    }

    #[test]
    fn defaults_fill_what_the_file_leaves_out() {
        let s = Sweep::parse(&format!("{FIXED}k_bend = 50\nc0 = 0.5\n"), "d.toml").unwrap();
        assert_eq!(s.jobs.len(), 1);
        assert!(!s.converge);
        assert_eq!(s.rules.drift, fiber_core::DriftRule::default());
        let run = &s.jobs[0].run;
        // `auto` resolves: bs32 for a flexible fiber.
        assert_eq!((run.flow, run.height, run.periods, run.integrator), (Flow::Simple, 25.0, 10.0, Integrator::Bs32));
        assert_eq!(run.fiber.k_twist, vec![50.0 * 2.0 / 3.0; 3]);
    }
}
