//! The one writer of a results file: it creates the layout and appends finished jobs as they
//! come (every job already in the journal), then flushes, so a reader sees every finished job.

use super::ensemble::summarise;
use super::outcome::{ClassCode, Per, ShapeCode};
use super::provenance::RunRecord;
use super::row::{read_rows, text, JobRow, RowBytes};
use super::series::{Element, Record, SERIES};
use crate::sweep::rules::THRESHOLDS;
use crate::sweep::Sweep;
use crate::SCHEMA_VERSION;
use anyhow::{Context, Result};
use fiber_core::DriftRule;
use hdf5::types::VarLenUnicode;
use hdf5::{Dataset, Extent, File, H5Type};
use std::path::{Path, PathBuf};

/// The open results file of a sweep.
pub struct Writer {
    file: File,
    /// Where the file is (it moves once, from beside the output into its place).
    path: PathBuf,
    jobs: Dataset,
    messages: Dataset,
    runs: Dataset,
    series: Vec<Dataset>,
    rows: usize,
    /// Entries written so far in each [`Per`] group.
    written: [usize; 4],
}

fn attr_text(file: &File, name: &str, value: &str) -> hdf5::Result<()> {
    file.new_attr::<VarLenUnicode>().create(name)?.write_scalar(&text(value))
}

fn extendable<T: H5Type>(file: &File, name: &str, chunk: usize) -> hdf5::Result<Dataset> {
    file.new_dataset::<T>().chunk(chunk).shape(Extent::resizable(0)).create(name)
}

fn append<T: H5Type>(ds: &Dataset, at: usize, values: &[T]) -> hdf5::Result<()> {
    if values.is_empty() {
        return Ok(());
    }
    ds.resize(at + values.len())?;
    ds.write_slice(values, at..at + values.len())
}

impl Writer {
    /// Keep the population averages of the results file at `old` (a resume's rebuild replaces it).
    pub fn carry_averages(&self, old: &Path) -> hdf5::Result<usize> {
        super::averages::carry(old, &self.file)
    }

    /// Create (or overwrite) the results file of `sweep`, written by `runs`.
    pub fn create(path: &Path, sweep: &Sweep, sweep_file: &str, runs: &[RunRecord]) -> Result<Writer> {
        let open = || -> hdf5::Result<Writer> {
            // Without the writer's lock, h5py and `fibersweep table` can open the file while the
            // sweep runs (HDF5 ≥ 1.10 otherwise refuses: "unable to lock file"). One writer only.
            let file = File::with_options().with_fapl(|fapl| fapl.file_locking(false)).create(path)?;
            attr_text(&file, "schema_version", SCHEMA_VERSION)?;
            attr_text(&file, "fibersweep_version", env!("CARGO_PKG_VERSION"))?;
            attr_text(&file, "sweep_file", sweep_file)?;
            attr_text(&file, "sweep_toml", &sweep.text)?;
            attr_text(&file, "sweep_id", &sweep.identity())?;
            attr_text(&file, "sweep_history", &serde_json::to_string(&sweep.history).expect("strings serialise"))?;
            attr_text(&file, "created", &humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string())?;
            attr_text(&file, "axes", &sweep.axes.iter().map(|a| a.key).collect::<Vec<_>>().join(","))?;
            file.new_attr::<u64>().create("job_count")?.write_scalar(&(sweep.jobs.len() as u64))?;
            if let Some(shard) = sweep.shard {
                attr_text(&file, "shard", &shard.to_string())?;
                file.new_attr::<u64>().create("sweep_job_count")?.write_scalar(&(sweep.total_jobs as u64))?;
            }
            file.new_attr::<u8>().create("converge")?.write_scalar(&(sweep.converge as u8))?;
            for t in &THRESHOLDS {
                file.new_attr::<f64>().create(t.attribute)?.write_scalar(&sweep.rules.get(t))?;
            }
            file.create_group("series")?;
            let jobs = extendable::<RowBytes>(&file, "jobs", 64)?;
            let messages = extendable::<VarLenUnicode>(&file, "messages", 64)?;
            let records = extendable::<VarLenUnicode>(&file, "runs", 16)?;
            append(&records, 0, &runs.iter().map(|r| text(&r.to_json())).collect::<Vec<_>>())?;
            let series = SERIES
                .iter()
                .map(|d| match d.element {
                    Element::F64 => extendable::<f64>(&file, d.name, 4096),
                    Element::Class => extendable::<ClassCode>(&file, d.name, 4096),
                    Element::Shape => extendable::<ShapeCode>(&file, d.name, 4096),
                })
                .collect::<hdf5::Result<Vec<_>>>()?;
            file.flush()?;
            Ok(Writer { file, path: path.to_owned(), jobs, messages, runs: records, series, rows: 0, written: [0; 4] })
        };
        open().with_context(|| format!("{}: cannot create the results file", path.display()))
    }

    /// Rename the file (atomically, over any file at `path`); it stays open for appending.
    pub fn move_to(&mut self, path: &Path) -> Result<()> {
        std::fs::rename(&self.path, path).with_context(|| format!("{}: cannot replace the results file", path.display()))?;
        self.path = path.to_owned();
        Ok(())
    }

    /// Replace the record of run `index` (when it ends) and flush.
    pub fn set_run(&mut self, index: usize, run: &RunRecord) -> Result<()> {
        let write = || -> hdf5::Result<()> {
            self.runs.write_slice(&[text(&run.to_json())], index..index + 1)?;
            self.file.flush()
        };
        write().with_context(|| format!("{}: cannot record the end of the run", self.path.display()))
    }

    /// Replace `/ensembles` by the answers of the cells of every row written (a sweep with
    /// members), and flush.
    pub fn set_ensembles(&mut self, rule: &DriftRule) -> Result<()> {
        let write = || -> hdf5::Result<()> {
            let cells = summarise(&read_rows(&self.jobs)?, rule);
            if self.file.link_exists("ensembles") {
                self.file.unlink("ensembles")?;
            }
            self.file.new_dataset_builder().with_data(&cells).create("ensembles")?;
            self.file.flush()
        };
        write().with_context(|| format!("{}: cannot write the ensembles' answers", self.path.display()))
    }

    /// Append finished jobs in one write per dataset, then flush.
    pub fn append_all(&mut self, records: &[Record]) -> Result<()> {
        let mut written = self.written;
        let mut rows = Vec::with_capacity(records.len());
        for record in records {
            let mut row = record.row.clone();
            place(&mut row, &mut written);
            rows.push(row.encode());
        }
        let messages: Vec<VarLenUnicode> = records.iter().map(|r| text(&r.message)).collect();
        let write = || -> hdf5::Result<()> {
            for (k, (decl, ds)) in SERIES.iter().zip(&self.series).enumerate() {
                let at = self.written[decl.per as usize];
                let values = records.iter().flat_map(|r| r.series[k].iter().copied());
                match decl.element {
                    Element::F64 => append(ds, at, &values.collect::<Vec<f64>>())?,
                    Element::Class => append(ds, at, &values.map(|x| ClassCode::from_code(x as u8)).collect::<Vec<_>>())?,
                    Element::Shape => append(ds, at, &values.map(|x| ShapeCode::from_code(x as u8)).collect::<Vec<_>>())?,
                }
            }
            append(&self.messages, self.rows, &messages)?;
            append(&self.jobs, self.rows, &rows)?;
            self.file.flush()
        };
        let what = match records {
            [one] => format!("job {}", one.row.job_id),
            many => format!("{} jobs", many.len()),
        };
        write().with_context(|| format!("{}: cannot append {what}", self.path.display()))?;
        self.rows += records.len();
        self.written = written;
        Ok(())
    }
}

/// Point a row's series at the end of what each [`Per`] group holds (`written` entries), and count
/// its own entries in: where the writer puts a job's series, and where `verify` expects them.
pub fn place(row: &mut JobRow, written: &mut [usize; 4]) {
    for (g, per) in Per::ALL.into_iter().enumerate() {
        *row.outcome.group_mut(per).0 = written[g] as u64;
        written[g] += row.outcome.span(per).1 as usize;
    }
}
