//! A suspension's averages over a sweep's cells (docs/population.md): the cells of one axis
//! weighted by a distribution, either the isotropic start's share of each orbit constant at the
//! cells' ar_e ("jeffery") or a histogram over the axis given in a file, each measure's standard
//! error propagated from the cells' own, √(Σ w² se²). Stored under `/averages/<name>` with the
//! weights used, and with the count of `/jobs` rows and their latest `finished_at` it was taken
//! from, so that a reader refuses it once the sweep has changed under it (a resume, a grown sweep).
//! Python's `fibersweep.average` is the same computation, written again (the tests hold them equal).

use super::row::{json_of, text, JobRow};
use crate::job::Status;
use anyhow::{bail, Context, Result};
use fiber_core::params::Value;
use fiber_core::physics::rigid::{isotropic_orbit_weights, RigidChain};
use fiber_core::{FiberSpec, Hydrodynamics};
use hdf5::types::VarLenUnicode;
use std::path::Path;

/// The `/jobs` columns a population average carries, each with its standard error's column.
pub const MEASURES: [(&str, &str); 8] = [
    ("eta_p_mean", "eta_p_stderr"),
    ("n1_mean", "n1_stderr"),
    ("n2_mean", "n2_stderr"),
    ("intrinsic_viscosity", "intrinsic_viscosity_stderr"),
    ("added_viscosity", "added_viscosity_stderr"),
    ("n1_per_volume_fraction", "n1_per_volume_fraction_stderr"),
    ("n2_per_volume_fraction", "n2_per_volume_fraction_stderr"),
    ("lambda_mean", "lambda_mean_stderr"),
];

/// How the cells of the axis are weighted.
#[derive(Clone, Debug, PartialEq)]
pub enum Weights {
    /// The isotropic start's share of each orbit constant (over `c0`, free-draining cells).
    Jeffery,
    /// A histogram over the axis: (value, weight), normalised over the cells; `source` names it.
    Histogram {
        /// The file it was read from.
        source: String,
        /// (value of the axis, weight).
        bins: Vec<(f64, f64)>,
    },
}

impl Weights {
    /// How the results file names the weights: `jeffery`, or `histogram <file>`.
    pub fn describe(&self) -> String {
        match self {
            Weights::Jeffery => "jeffery".into(),
            Weights::Histogram { source, .. } => format!("histogram {source}"),
        }
    }

    /// A histogram file: one `value weight` pair a line (separated by spaces, a tab or a comma),
    /// `#` comments and blank lines ignored, a first line of words taken as a header.
    pub fn histogram(path: &Path) -> Result<Weights> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read the histogram", path.display()))?;
        let mut bins = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("").trim();
            let fields: Vec<&str> = line.split(|c: char| c == ',' || c.is_whitespace()).filter(|f| !f.is_empty()).collect();
            if fields.is_empty() || (bins.is_empty() && i == 0 && fields.iter().all(|f| f.parse::<f64>().is_err())) {
                continue;
            }
            let pair = match fields[..] {
                [v, w] => v.parse::<f64>().ok().zip(w.parse::<f64>().ok()),
                _ => None,
            };
            match pair {
                Some((v, w)) if v.is_finite() && w.is_finite() && w >= 0.0 => bins.push((v, w)),
                _ => bail!("{}: line {}: expected a value and a weight ≥ 0 (`2.5e-3 0.4`), got `{line}`", path.display(), i + 1),
            }
        }
        if bins.is_empty() {
            bail!("{}: no bins: expected lines of `value weight`", path.display());
        }
        Ok(Weights::Histogram { source: path.display().to_string(), bins })
    }

    /// The weights of one group's cells, whose values of the axis are `values` (in the cells' order).
    fn of(&self, over: &str, cells: &[&JobRow], values: &[f64]) -> Result<Vec<f64>> {
        match self {
            Weights::Jeffery => {
                if over != "c0" {
                    bail!("the Jeffery weights are over the orbit constant: expected --over c0, got `{over}`");
                }
                let first = cells[0];
                if let Some(row) = cells.iter().find(|r| r.param("hydrodynamics") != &Value::Choice(Hydrodynamics::FreeDraining.name())) {
                    bail!("job {}: the Jeffery weights take the free-draining chain's ar_e; with interactions give the weights (--weights FILE)", row.job_id);
                }
                let fiber = FiberSpec::uniform(first.number("n_beads") as usize, first.number("k1"), first.number("k2"), 1.0).validate()?;
                let ar_e = RigidChain::of(&fiber).equivalent_aspect_ratio();
                isotropic_orbit_weights(values, ar_e).with_context(|| format!("expected distinct orbit constants ≥ 0 over `c0`, got {values:?}"))
            }
            Weights::Histogram { source, bins } => {
                let missing: Vec<f64> = values.iter().copied().filter(|v| !bins.iter().any(|(b, _)| b == v)).collect();
                let extra: Vec<f64> = bins.iter().map(|(b, _)| *b).filter(|b| !values.contains(b)).collect();
                if !missing.is_empty() || !extra.is_empty() {
                    bail!("{source}: the histogram's values are not the cells' {over} {values:?} (missing {missing:?}, extra {extra:?})");
                }
                let w: Vec<f64> = values.iter().map(|v| bins.iter().find(|(b, _)| b == v).map_or(0.0, |(_, w)| *w)).collect();
                let total: f64 = w.iter().sum();
                if total <= 0.0 {
                    bail!("{source}: the weights sum to {total}: expected a positive sum");
                }
                Ok(w.iter().map(|x| x / total).collect())
            }
        }
    }
}

/// One combination of the other axes, averaged.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// The values of the other axes.
    pub key: Vec<Value>,
    /// The axis' values of its cells and their weights.
    pub weights: Vec<(f64, f64)>,
    /// Each measure's weighted mean and propagated standard error, in [`MEASURES`] order.
    pub means: Vec<(f64, f64)>,
}

/// A sweep's cells averaged over one axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Average {
    /// The axis averaged over.
    pub over: String,
    /// The other axes, one group per combination.
    pub axes: Vec<String>,
    /// The weights used.
    pub weights: Weights,
    /// The groups, in grid order (by their first cells' job ids).
    pub groups: Vec<Group>,
    /// The `/jobs` rows it was taken from.
    pub jobs: usize,
    /// The latest of their `finished_at`.
    pub last_finished: f64,
}

/// A measure's value from a row's JSON (null, not measured, as NaN).
fn measure(row: &serde_json::Map<String, serde_json::Value>, column: &str) -> f64 {
    match &row[column] {
        serde_json::Value::Number(x) => x.as_f64().unwrap_or(f64::NAN),
        serde_json::Value::String(s) if s == "inf" => f64::INFINITY,
        serde_json::Value::String(s) if s == "-inf" => f64::NEG_INFINITY,
        _ => f64::NAN,
    }
}

/// Average the cells of `rows` (a sweep over `axes`) over axis `over` with `weights`; refused,
/// naming the job, where a cell did not finish ok.
pub fn average(rows: &[JobRow], axes: &[String], over: &str, weights: Weights) -> Result<Average> {
    if !axes.iter().any(|a| a == over) {
        bail!("average over `{over}`: expected one of the sweep's axes {axes:?}");
    }
    if let Some(bad) = rows.iter().find(|r| r.outcome.status != Status::Ok) {
        bail!("job {} is {}: a population average needs every cell", bad.job_id, bad.outcome.status.label());
    }
    let others: Vec<String> = axes.iter().filter(|a| *a != over).cloned().collect();
    // In grid order: the groups as the sweep file lists the other axes' values.
    let mut in_grid_order: Vec<&JobRow> = rows.iter().collect();
    in_grid_order.sort_by_key(|r| r.job_id);
    let mut keyed: Vec<(Vec<Value>, Vec<&JobRow>)> = Vec::new();
    for row in in_grid_order {
        let key: Vec<Value> = others.iter().map(|a| row.param(a).clone()).collect();
        match keyed.iter_mut().find(|(k, _)| *k == key) {
            Some((_, cells)) => cells.push(row),
            None => keyed.push((key, vec![row])),
        }
    }
    let mut groups = Vec::new();
    for (key, cells) in keyed {
        let values: Vec<f64> = cells.iter().map(|r| r.number(over)).collect();
        let w = weights.of(over, &cells, &values)?;
        let json: Vec<_> = cells.iter().map(|r| json_of(r)).collect();
        let means = MEASURES
            .iter()
            .map(|(m, se)| {
                let mean = json.iter().zip(&w).map(|(row, w)| w * measure(row, m)).sum();
                let var: f64 = json.iter().zip(&w).map(|(row, w)| (w * measure(row, se)).powi(2)).sum();
                (mean, var.sqrt())
            })
            .collect();
        groups.push(Group { key, weights: values.into_iter().zip(w).collect(), means });
    }
    let last_finished = rows.iter().map(|r| r.outcome.finished_at).fold(f64::NEG_INFINITY, f64::max);
    Ok(Average { over: over.into(), axes: others, weights, groups, jobs: rows.len(), last_finished })
}

/// Store `average` in the results file at `path` as `/averages/<name>` (replacing one of that name).
pub fn store(path: &Path, name: &str, average: &Average) -> Result<()> {
    if name.is_empty() || name.contains('/') {
        bail!("average name `{name}`: expected a name without `/`");
    }
    let write = || -> hdf5::Result<()> {
        let file = hdf5::File::open_rw(path)?;
        let parent = match file.group("averages") {
            Ok(g) => g,
            Err(_) => file.create_group("averages")?,
        };
        if parent.link_exists(name) {
            parent.unlink(name)?;
        }
        let group = parent.create_group(name)?;
        let attr = |key: &str, value: &str| group.new_attr::<VarLenUnicode>().create(key)?.write_scalar(&text(value));
        attr("over", &average.over)?;
        attr("weights_rule", &average.weights.describe())?;
        attr("axes", &average.axes.join(","))?;
        group.new_attr::<u64>().create("jobs")?.write_scalar(&(average.jobs as u64))?;
        group.new_attr::<f64>().create("last_finished_at")?.write_scalar(&average.last_finished)?;
        for (i, axis) in average.axes.iter().enumerate() {
            let column: Vec<&Value> = average.groups.iter().map(|g| &g.key[i]).collect();
            if let Some(Value::Choice(_)) = column.first() {
                let labels: Vec<VarLenUnicode> = column.iter().map(|v| text(&v.to_string())).collect();
                group.new_dataset_builder().with_data(&labels).create(axis.as_str())?;
            } else {
                let numbers: Vec<f64> = column
                    .iter()
                    .map(|v| {
                        if let Value::Count(n) = v {
                            *n as f64
                        } else if let Value::Number(x) = v {
                            *x
                        } else {
                            f64::NAN
                        }
                    })
                    .collect();
                group.new_dataset_builder().with_data(&numbers).create(axis.as_str())?;
            }
        }
        for (k, (m, se)) in MEASURES.iter().enumerate() {
            group.new_dataset_builder().with_data(&average.groups.iter().map(|g| g.means[k].0).collect::<Vec<_>>()).create(*m)?;
            group.new_dataset_builder().with_data(&average.groups.iter().map(|g| g.means[k].1).collect::<Vec<_>>()).create(*se)?;
        }
        // The weights: one row per group over every value of the axis any group has (NaN: not in it).
        let mut values: Vec<f64> = average.groups.iter().flat_map(|g| g.weights.iter().map(|(v, _)| *v)).collect();
        values.sort_by(f64::total_cmp);
        values.dedup();
        let table: Vec<f64> =
            average.groups.iter().flat_map(|g| values.iter().map(|v| g.weights.iter().find(|(x, _)| x == v).map_or(f64::NAN, |(_, w)| *w))).collect();
        group.new_dataset_builder().with_data(&values).create("over_values")?;
        group.new_dataset::<f64>().shape((average.groups.len(), values.len())).create("weights")?.write_raw(&table)?;
        Ok(())
    };
    write().with_context(|| format!("{}: cannot store the average `{name}`", path.display()))
}

/// Copy the `/averages` groups of the results file at `from` into `to` as they are: a resume
/// rebuilds the results file from its journal, and an average a user took is kept (the readers
/// then refuse it as stale if the rebuild changed the jobs it was taken from). A file that cannot
/// be read gives none. Returns how many were carried.
pub fn carry(from: &Path, to: &hdf5::File) -> hdf5::Result<usize> {
    let Ok(old) = hdf5::File::open(from) else { return Ok(0) };
    let Ok(parent) = old.group("averages") else { return Ok(0) };
    let target = to.create_group("averages")?;
    let names = parent.member_names()?;
    for name in &names {
        let (source, group) = (parent.group(name)?, target.create_group(name)?);
        for key in ["over", "weights_rule", "axes"] {
            let value: VarLenUnicode = source.attr(key)?.read_scalar()?;
            group.new_attr::<VarLenUnicode>().create(key)?.write_scalar(&value)?;
        }
        group.new_attr::<u64>().create("jobs")?.write_scalar(&source.attr("jobs")?.read_scalar::<u64>()?)?;
        group.new_attr::<f64>().create("last_finished_at")?.write_scalar(&source.attr("last_finished_at")?.read_scalar::<f64>()?)?;
        for member in source.member_names()? {
            let ds = source.dataset(&member)?;
            if matches!(ds.dtype()?.to_descriptor()?, hdf5::types::TypeDescriptor::VarLenUnicode) {
                group.new_dataset_builder().with_data(&ds.read_raw::<VarLenUnicode>()?).create(member.as_str())?;
            } else {
                group.new_dataset::<f64>().shape(ds.shape()).create(member.as_str())?.write_raw(&ds.read_raw::<f64>()?)?;
            }
        }
    }
    Ok(names.len())
}
