//! Sweep files: fixed parameters plus grid axes, expanded into jobs. Everything a sweep will run is
//! read and checked here, before any job starts; every error names the file, the key and what was
//! expected.
//!
//! ```toml
//! [sweep]                      # optional
//! converge = true              # also run each job one refinement finer (default false)
//! lambda_tol = 0.1             # converged: final λxz agrees within this, degrees (default 0.1)
//! [drift]                      # optional: thresholds of the drift rule
//! min_rate = 0.05              # degrees per rotation (default 0.05)
//! z = 3.0                      # standard errors (default 3)
//! [fixed]                      # one value per key
//! n_beads = 15
//! [grid]                       # one list per key: the Cartesian product is the jobs
//! k_bend = [10, 100]
//! c0 = [inf, 0.5]
//! ```

use anyhow::{anyhow, bail, Result};
use fiber_core::{ConvergenceRule, DriftRule, ExcludedVolume, FiberSpec, Flow, Integrator, PerJoint, Run, RunSpec};
use std::path::Path;

/// What a key's values are.
#[derive(Clone, Copy)]
enum Kind {
    Count,
    Number,
    Choice(&'static [&'static str]),
}

/// The parameters a sweep may set: the names `fibersweep one` and `RunSpec` use.
const KEYS: &[(&str, Kind)] = &[
    ("n_beads", Kind::Count),
    ("k1", Kind::Number),
    ("k2", Kind::Number),
    ("k_bend", Kind::Number),
    ("k_twist", Kind::Number),
    ("theta_eq", Kind::Number),
    ("phi_eq", Kind::Number),
    ("f0", Kind::Number),
    ("excluded_volume", Kind::Choice(&["gap", "centre"])),
    ("c0", Kind::Number),
    ("flow", Kind::Choice(&["simple", "parabolic", "quiescent"])),
    ("height", Kind::Number),
    ("periods", Kind::Number),
    ("dt", Kind::Number),
    ("integrator", Kind::Choice(&["euler", "heun", "rk4", "bs32", "ros2"])),
    ("tol", Kind::Number),
    ("t_max", Kind::Number),
];

/// Keys every job must have: the rest have defaults (see `fibersweep one --help`).
const REQUIRED: &[&str] = &["n_beads", "k1", "k2", "k_bend", "c0"];

/// One checked parameter value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Count(usize),
    Number(f64),
    Choice(&'static str),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Count(n) => write!(f, "{n}"),
            // Tolerances and small steps read better as 1e-7 than as 0.0000001.
            Value::Number(x) if *x != 0.0 && x.is_finite() && x.abs() < 1e-3 => write!(f, "{x:e}"),
            Value::Number(x) => write!(f, "{x}"),
            Value::Choice(s) => f.write_str(s),
        }
    }
}

/// A grid axis: a key and its values in the file's order (axes themselves come sorted by key).
#[derive(Clone, Debug)]
pub struct Axis {
    pub key: &'static str,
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
    pub run: Run,
}

/// A parsed, checked sweep.
#[derive(Debug)]
pub struct Sweep {
    pub text: String,
    pub axes: Vec<Axis>,
    pub jobs: Vec<Job>,
    pub converge: bool,
    pub convergence: ConvergenceRule,
    pub drift: DriftRule,
}

impl Sweep {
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
                ("sweep" | "drift" | "fixed" | "grid", toml::Value::Table(_)) => {}
                ("sweep" | "drift" | "fixed" | "grid", other) => return Err(bad(name, format!("expected a table [{name}], found {}", other.type_str()))),
                _ => return Err(bad(name, "unknown section: expected [sweep], [drift], [fixed] or [grid]".into())),
            }
        }
        let section = |name: &str| doc.get(name).and_then(|v| v.as_table()).cloned().unwrap_or_default();

        let (mut converge, mut convergence) = (false, ConvergenceRule::default());
        for (key, v) in &section("sweep") {
            match key.as_str() {
                "converge" => converge = v.as_bool().ok_or_else(|| bad("sweep.converge", format!("expected true or false, found {}", v.type_str())))?,
                "lambda_tol" => {
                    convergence.lambda_tol = positive(v).ok_or_else(|| bad("sweep.lambda_tol", format!("expected a number > 0 (degrees), found {v}")))?
                }
                _ => return Err(bad(&format!("sweep.{key}"), "unknown key: expected converge or lambda_tol".into())),
            }
        }
        let mut drift = DriftRule::default();
        for (key, v) in &section("drift") {
            let slot = match key.as_str() {
                "min_rate" => &mut drift.min_rate,
                "z" => &mut drift.z,
                _ => return Err(bad(&format!("drift.{key}"), "unknown key: expected min_rate or z".into())),
            };
            *slot = positive(v).ok_or_else(|| bad(&format!("drift.{key}"), format!("expected a number > 0, found {v}")))?;
        }

        let mut fixed = Vec::new();
        for (key, v) in &section("fixed") {
            let (name, kind) = lookup(key).ok_or_else(|| bad(&format!("fixed.{key}"), unknown_key()))?;
            fixed.push((name, check(kind, v).map_err(|e| bad(&format!("fixed.{key}"), e))?));
        }
        let mut axes = Vec::new();
        for (key, v) in &section("grid") {
            let (name, kind) = lookup(key).ok_or_else(|| bad(&format!("grid.{key}"), unknown_key()))?;
            if fixed.iter().any(|(k, _)| *k == name) {
                return Err(bad(&format!("grid.{key}"), "set in both [fixed] and [grid]: expected one of them".into()));
            }
            let list = v.as_array().ok_or_else(|| bad(&format!("grid.{key}"), format!("expected a list of values, found {}", v.type_str())))?;
            if list.is_empty() {
                return Err(bad(&format!("grid.{key}"), "empty axis: expected at least one value".into()));
            }
            let values = list.iter().map(|v| check(kind, v)).collect::<std::result::Result<Vec<_>, _>>().map_err(|e| bad(&format!("grid.{key}"), e))?;
            axes.push(Axis { key: name, values });
        }
        for key in REQUIRED {
            if !fixed.iter().any(|(k, _)| k == key) && !axes.iter().any(|a| a.key == *key) {
                bail!("{file}: `{key}`: missing: expected it in [fixed] or [grid]");
            }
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
            let run = spec_of(&point).validate().map_err(|e| match label.is_empty() {
                true => anyhow!("{file}: {e}"),
                false => anyhow!("{file}: job {id} ({label}): {e}"),
            })?;
            jobs.push(Job { id: id as u64, label, run });
        }
        Ok(Sweep { text: text.to_string(), axes, jobs, converge, convergence, drift })
    }
}

fn unknown_key() -> String {
    format!("unknown key: expected one of {}", KEYS.iter().map(|(k, _)| *k).collect::<Vec<_>>().join(", "))
}

fn lookup(key: &str) -> Option<(&'static str, Kind)> {
    KEYS.iter().find(|(k, _)| *k == key).copied()
}

fn positive(v: &toml::Value) -> Option<f64> {
    number(v).filter(|x| x.is_finite() && *x > 0.0)
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// A value of the right kind (ranges are fiber-core's to check, with its own messages).
fn check(kind: Kind, v: &toml::Value) -> std::result::Result<Value, String> {
    match kind {
        Kind::Count => match v {
            toml::Value::Integer(i) if *i >= 0 => Ok(Value::Count(*i as usize)),
            toml::Value::Integer(i) => Err(format!("expected an integer ≥ 2, found {i}")),
            other => Err(format!("expected an integer, found {} {other}", other.type_str())),
        },
        Kind::Number => number(v).map(Value::Number).ok_or_else(|| format!("expected a number, found {} {v}", v.type_str())),
        Kind::Choice(names) => match v.as_str() {
            Some(s) => names.iter().find(|n| **n == s).map(|n| Value::Choice(n)).ok_or_else(|| format!("expected one of {}, found \"{s}\"", names.join(", "))),
            None => Err(format!("expected one of the strings {}, found {} {v}", names.join(", "), v.type_str())),
        },
    }
}

/// The run a grid point describes. Keys were checked against [`KEYS`] and [`REQUIRED`].
fn spec_of(point: &[(&'static str, Value)]) -> RunSpec {
    let get = |key: &str| point.iter().find(|(k, _)| *k == key).map(|(_, v)| v);
    let num = |key: &str| match get(key) {
        Some(Value::Number(x)) => Some(*x),
        _ => None,
    };
    let n_beads = match get("n_beads") {
        Some(Value::Count(n)) => *n,
        _ => unreachable!("n_beads is required and an integer"),
    };
    let required = |key: &str| num(key).expect("required number");
    let mut fiber = FiberSpec::uniform(n_beads, required("k1"), required("k2"), required("k_bend"));
    fiber.k_twist = num("k_twist").map(PerJoint::Uniform);
    fiber.theta_eq = num("theta_eq").map(PerJoint::Uniform);
    fiber.phi_eq = num("phi_eq").map(PerJoint::Uniform);
    if let Some(f0) = num("f0") {
        fiber.f0 = f0;
    }
    if let Some(Value::Choice(name)) = get("excluded_volume") {
        fiber.excluded_volume = if *name == "centre" { ExcludedVolume::Centre } else { ExcludedVolume::Gap };
    }
    let flow = match get("flow") {
        Some(Value::Choice("parabolic")) => Flow::Parabolic,
        Some(Value::Choice("quiescent")) => Flow::Quiescent,
        _ => Flow::Simple,
    };
    let mut spec = RunSpec::new(fiber, flow, required("c0"));
    if let Some(h) = num("height") {
        spec.height = h;
    }
    if let Some(p) = num("periods") {
        spec.periods = p;
    }
    spec.dt = num("dt");
    spec.tol = num("tol");
    spec.t_max = num("t_max");
    if let Some(Value::Choice(name)) = get("integrator") {
        spec.integrator = Integrator::ALL.into_iter().find(|i| i.name() == *name).expect("checked against KEYS");
    }
    spec
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn the_integrator_choices_are_fiber_core_s() {
        let Some((_, Kind::Choice(names))) = lookup("integrator") else { panic!("integrator is a choice") };
        assert_eq!(names.to_vec(), Integrator::ALL.map(|i| i.name()).to_vec());
    }

    #[test]
    fn defaults_fill_what_the_file_leaves_out() {
        let s = Sweep::parse(&format!("{FIXED}k_bend = 50\nc0 = 0.5\n"), "d.toml").unwrap();
        assert_eq!(s.jobs.len(), 1);
        assert!(!s.converge);
        assert_eq!(s.drift, DriftRule::default());
        let run = &s.jobs[0].run;
        assert_eq!((run.flow, run.height, run.periods, run.integrator), (Flow::Simple, 25.0, 10.0, Integrator::Euler));
        assert_eq!(run.fiber.k_twist, vec![50.0 * 2.0 / 3.0; 3]);
    }
}
