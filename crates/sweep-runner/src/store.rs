//! The results file (HDF5, layout in `results-schema/README.md`). One [`Writer`] owns the file and
//! appends each job the moment it finishes, then flushes, so a reader sees every finished job.
//! Text stays out of the compound rows (h5py returns strings inside compounds as bytes): codes are
//! HDF5 enums, failure messages live in their own string dataset, aligned row for row.

use crate::job::{JobResult, Status};
use crate::point::values_of;
use crate::row::{read_rows, JobRow, RowBytes};
use crate::sweep::Sweep;
use anyhow::{Context, Result};
use fiber_core::Arrow;
use hdf5::types::VarLenUnicode;
use hdf5::{Dataset, Extent, File, H5Type};
use std::path::Path;

/// Version of the layout; bump on any change a reader could notice.
pub const SCHEMA_VERSION: &str = "1.2";

#[derive(H5Type, Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i8)]
pub enum StatusCode {
    Ok = 0,
    Failed = 1,
    Unconverged = 2,
}

#[derive(H5Type, Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i8)]
pub enum DriftCode {
    Down = -1,
    None = 0,
    Up = 1,
}

impl DriftCode {
    fn of(arrow: Arrow) -> Self {
        match arrow {
            Arrow::Up => DriftCode::Up,
            Arrow::None => DriftCode::None,
            Arrow::Down => DriftCode::Down,
        }
    }
    pub fn symbol(self) -> &'static str {
        match self {
            DriftCode::Up => "↑",
            DriftCode::None => "×",
            DriftCode::Down => "↓",
        }
    }
}

/// The outcome fields of a `/jobs` row, after `job_id` and the parameter columns ([`crate::row`]).
/// Field meanings and units: `results-schema/README.md`.
#[derive(H5Type, Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct JobOutcome {
    pub status: StatusCode,
    pub drift: DriftCode,
    pub drift_rate: f64,
    pub drift_rate_stderr: f64,
    pub lambda_first: f64,
    pub lambda_last: f64,
    pub period_mean_last: f64,
    pub rotations: u32,
    pub t_end: f64,
    pub steps: u64,
    pub rejected: u64,
    pub solves: u64,
    pub wall_time: f64,
    pub converged: i8,
    pub check_drift: DriftCode,
    pub check_lambda_last: f64,
    pub check_steps: u64,
    pub check_wall_time: f64,
    pub crossing_offset: u64,
    pub crossing_count: u64,
    pub rotation_offset: u64,
    pub rotation_count: u64,
    pub d_cm_final: f64,
    pub pole_vault: i8,
    pub period_ratio: f64,
}

/// The per-job series, concatenated; a row's offsets and counts select its part.
const CROSSING_SERIES: [&str; 3] = ["series/t_cross", "series/lambda_xz", "series/d_cm"];
const ROTATION_SERIES: [&str; 2] = ["series/period", "series/spins"];

pub struct Writer {
    file: File,
    jobs: Dataset,
    messages: Dataset,
    crossing: [Dataset; 3],
    rotation: [Dataset; 2],
    rows: usize,
    crossings: usize,
    rotations: usize,
}

fn text(s: &str) -> VarLenUnicode {
    // Only NUL is rejected; our messages and sweep files never contain one, but never panic.
    s.replace('\0', " ").parse().unwrap_or_default()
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
    /// Create (or overwrite) the results file of `sweep`.
    pub fn create(path: &Path, sweep: &Sweep, sweep_file: &str) -> Result<Writer> {
        let open = || -> hdf5::Result<Writer> {
            // Without the writer's lock, h5py and `fibersweep table` can open the file while the
            // sweep runs (HDF5 ≥ 1.10 otherwise refuses: "unable to lock file"). One writer only.
            let file = File::with_options().with_fapl(|fapl| fapl.file_locking(false)).create(path)?;
            attr_text(&file, "schema_version", SCHEMA_VERSION)?;
            attr_text(&file, "fibersweep_version", env!("CARGO_PKG_VERSION"))?;
            attr_text(&file, "sweep_file", sweep_file)?;
            attr_text(&file, "sweep_toml", &sweep.text)?;
            attr_text(&file, "sweep_id", &sweep.identity())?;
            attr_text(&file, "created", &humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string())?;
            attr_text(&file, "axes", &sweep.axes.iter().map(|a| a.key).collect::<Vec<_>>().join(","))?;
            file.new_attr::<u64>().create("job_count")?.write_scalar(&(sweep.jobs.len() as u64))?;
            if let Some(shard) = sweep.shard {
                attr_text(&file, "shard", &shard.to_string())?;
                file.new_attr::<u64>().create("sweep_job_count")?.write_scalar(&(sweep.total_jobs as u64))?;
            }
            file.new_attr::<u8>().create("converge")?.write_scalar(&(sweep.converge as u8))?;
            file.new_attr::<f64>().create("lambda_tol")?.write_scalar(&sweep.convergence.lambda_tol)?;
            file.new_attr::<f64>().create("drift_min_rate")?.write_scalar(&sweep.drift.min_rate)?;
            file.new_attr::<f64>().create("drift_z")?.write_scalar(&sweep.drift.z)?;
            file.create_group("series")?;
            let jobs = extendable::<RowBytes>(&file, "jobs", 64)?;
            let messages = extendable::<VarLenUnicode>(&file, "messages", 64)?;
            let crossing = CROSSING_SERIES.map(|name| extendable::<f64>(&file, name, 4096));
            let [t_cross, lambda, d_cm] = crossing;
            let crossing = [t_cross?, lambda?, d_cm?];
            let rotation = [extendable::<f64>(&file, ROTATION_SERIES[0], 4096)?, extendable::<f64>(&file, ROTATION_SERIES[1], 4096)?];
            file.flush()?;
            Ok(Writer { file, jobs, messages, crossing, rotation, rows: 0, crossings: 0, rotations: 0 })
        };
        open().with_context(|| format!("{}: cannot create the results file", path.display()))
    }

    /// Append one finished job and flush; its row's offsets are set to where its series land.
    pub fn append(&mut self, record: &Record) -> Result<()> {
        self.append_all(std::slice::from_ref(record))
    }

    /// Append finished jobs in one write per dataset, then flush.
    pub fn append_all(&mut self, records: &[Record]) -> Result<()> {
        let (mut crossings, mut rotations) = (self.crossings, self.rotations);
        let mut rows = Vec::with_capacity(records.len());
        for record in records {
            let mut row = record.row.clone();
            row.outcome.crossing_offset = crossings as u64;
            row.outcome.rotation_offset = rotations as u64;
            crossings += record.series[0].len();
            rotations += record.series[3].len();
            rows.push(row.encode());
        }
        let series = |k: usize| records.iter().flat_map(|r| r.series[k].iter().copied()).collect::<Vec<f64>>();
        let messages: Vec<VarLenUnicode> = records.iter().map(|r| text(&r.message)).collect();
        let write = || -> hdf5::Result<()> {
            for (k, ds) in self.crossing.iter().enumerate() {
                append(ds, self.crossings, &series(k))?;
            }
            for (k, ds) in self.rotation.iter().enumerate() {
                append(ds, self.rotations, &series(3 + k))?;
            }
            append(&self.messages, self.rows, &messages)?;
            append(&self.jobs, self.rows, &rows)?;
            self.file.flush()
        };
        let what = match records {
            [one] => format!("job {}", one.row.job_id),
            many => format!("{} jobs", many.len()),
        };
        write().with_context(|| format!("{}: cannot append {what}", self.file.filename()))?;
        self.rows += records.len();
        (self.crossings, self.rotations) = (crossings, rotations);
        Ok(())
    }
}

/// What the results file keeps of one finished job: its row, its message and its series
/// (t_cross, lambda_xz, d_cm per crossing; period, spins per rotation). The journal keeps the same.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub row: JobRow,
    pub message: String,
    pub series: [Vec<f64>; 5],
}

impl Record {
    pub fn of(result: &JobResult) -> Record {
        let series = match &result.outcome {
            Some(o) => [
                o.crossings.iter().map(|c| c.t).collect(),
                o.crossings.iter().map(|c| c.lambda_xz).collect(),
                o.d_cm.clone(),
                o.periods.clone(),
                o.spins.clone(),
            ],
            None => Default::default(),
        };
        Record { row: row_of(result, 0, series[0].len(), 0, series[3].len()), message: result.message.clone(), series }
    }
}

fn row_of(result: &JobResult, crossing_offset: usize, crossing_count: usize, rotation_offset: usize, rotation_count: usize) -> JobRow {
    let run = &result.job.run;
    let o = result.outcome.as_ref();
    let of = |f: fn(&fiber_core::Outcome) -> f64| o.map_or(f64::NAN, f);
    let stats = o.map(|o| o.stats).unwrap_or_default();
    let drift = result.drift;
    let check = result.check.as_ref();
    let outcome = JobOutcome {
        status: match result.status {
            Status::Ok => StatusCode::Ok,
            Status::Failed => StatusCode::Failed,
            Status::Unconverged => StatusCode::Unconverged,
        },
        drift: drift.map_or(DriftCode::None, |d| DriftCode::of(d.arrow)),
        drift_rate: drift.map_or(f64::NAN, |d| d.rate),
        drift_rate_stderr: drift.map_or(f64::NAN, |d| d.rate_stderr),
        lambda_first: of(|o| o.lambda_first()),
        lambda_last: of(|o| o.lambda_last()),
        period_mean_last: of(|o| o.period_mean_last()),
        rotations: rotation_count as u32,
        t_end: of(|o| o.t_end),
        steps: stats.steps,
        rejected: stats.rejected,
        solves: stats.solves,
        wall_time: result.wall_time,
        converged: match (check, result.status) {
            (Some((verdict, _, _)), _) => verdict.converged as i8,
            (None, Status::Unconverged) => 0,
            (None, _) => -1,
        },
        check_drift: check.map_or(DriftCode::None, |(v, _, _)| DriftCode::of(v.check_drift.arrow)),
        check_lambda_last: check.map_or(f64::NAN, |(v, _, _)| v.check_lambda_last),
        check_steps: check.map_or(0, |(_, fine, _)| fine.stats.steps),
        check_wall_time: check.map_or(f64::NAN, |(_, _, wall)| *wall),
        crossing_offset: crossing_offset as u64,
        crossing_count: crossing_count as u64,
        rotation_offset: rotation_offset as u64,
        rotation_count: rotation_count as u64,
        d_cm_final: of(|o| o.d_cm_final()),
        pole_vault: o.and_then(|o| o.pole_vault(run)).map_or(-1, |v| v as i8),
        period_ratio: result.period_ratio,
    };
    JobRow { job_id: result.job.id, params: values_of(run), outcome }
}

/// A results file read back: its rows (in the order written) and messages.
pub struct Results {
    pub rows: Vec<JobRow>,
    pub messages: Vec<String>,
    pub lambda_xz: Vec<f64>,
    pub axes: Vec<String>,
}

/// Everything `fibersweep merge` needs of a results file (a shard's or a whole sweep's).
pub struct Contents {
    pub sweep_id: String,
    pub sweep_toml: String,
    pub sweep_file: String,
    pub records: Vec<Record>,
}

impl Contents {
    pub fn read(path: &Path) -> Result<Contents> {
        let read = || -> hdf5::Result<Contents> {
            let file = File::open(path)?;
            check_version(&file)?;
            let attr = |name: &str| -> hdf5::Result<String> { Ok(file.attr(name)?.read_scalar::<VarLenUnicode>()?.as_str().to_string()) };
            let rows = read_rows(&file.dataset("jobs")?)?;
            let messages = file.dataset("messages")?.read_raw::<VarLenUnicode>()?;
            // The five series in a record's order: per crossing, then per rotation.
            let all = CROSSING_SERIES.iter().chain(&ROTATION_SERIES).map(|name| file.dataset(name)?.read_raw::<f64>()).collect::<hdf5::Result<Vec<_>>>()?;
            let mut records = Vec::with_capacity(rows.len());
            for (row, message) in rows.into_iter().zip(messages) {
                let o = &row.outcome;
                let crossings = o.crossing_offset as usize..(o.crossing_offset + o.crossing_count) as usize;
                let rotations = o.rotation_offset as usize..(o.rotation_offset + o.rotation_count) as usize;
                let mut series: [Vec<f64>; 5] = Default::default();
                for (k, part) in series.iter_mut().enumerate() {
                    let range = if k < CROSSING_SERIES.len() { crossings.clone() } else { rotations.clone() };
                    *part = all[k].get(range).ok_or_else(|| hdf5::Error::from("a row's series run past their datasets"))?.to_vec();
                }
                records.push(Record { row, message: message.as_str().to_string(), series });
            }
            Ok(Contents { sweep_id: attr("sweep_id")?, sweep_toml: attr("sweep_toml")?, sweep_file: attr("sweep_file")?, records })
        };
        read().with_context(|| format!("{}: cannot read as a fibersweep results file", path.display()))
    }
}

fn check_version(file: &File) -> hdf5::Result<()> {
    let version: VarLenUnicode = file.attr("schema_version")?.read_scalar()?;
    if version.as_str() != SCHEMA_VERSION {
        return Err(format!("written with results schema {version}, this fibersweep reads {SCHEMA_VERSION}").into());
    }
    Ok(())
}

impl Results {
    pub fn read(path: &Path) -> Result<Results> {
        let read = || -> hdf5::Result<Results> {
            let file = File::open(path)?;
            check_version(&file)?;
            let rows = read_rows(&file.dataset("jobs")?)?;
            let messages = file.dataset("messages")?.read_raw::<VarLenUnicode>()?.into_iter().map(|m| m.as_str().to_string()).collect();
            let lambda_xz = file.dataset(CROSSING_SERIES[1])?.read_raw::<f64>()?;
            let axes: VarLenUnicode = file.attr("axes")?.read_scalar()?;
            let axes = axes.as_str().split(',').filter(|s| !s.is_empty()).map(str::to_string).collect();
            Ok(Results { rows, messages, lambda_xz, axes })
        };
        read().with_context(|| format!("{}: cannot read as a fibersweep results file", path.display()))
    }

    /// λxz at the crossings of one row.
    pub fn lambda_xz_of(&self, row: &JobRow) -> &[f64] {
        let o = &row.outcome;
        &self.lambda_xz[o.crossing_offset as usize..(o.crossing_offset + o.crossing_count) as usize]
    }
}
