//! The results file (HDF5, layout in `results-schema/README.md`). One [`Writer`] owns the file and
//! appends each job the moment it finishes, then flushes, so a reader sees every finished job.
//! Text stays out of the compound rows (h5py returns strings inside compounds as bytes): codes are
//! HDF5 enums, failure messages live in their own string dataset, aligned row for row.

use crate::job::{JobResult, Status};
use crate::point::values_of;
use crate::row::{read_rows, JobRow, RowBytes};
use crate::sweep::Sweep;
use anyhow::{Context, Result};
use fiber_core::{Arrow, Class};
use hdf5::types::VarLenUnicode;
use hdf5::types::{EnumMember, EnumType, IntSize, TypeDescriptor};
use hdf5::{Dataset, Extent, File, H5Type};
use std::path::Path;

/// Version of the layout; bump on any change a reader could notice.
pub const SCHEMA_VERSION: &str = "1.3";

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

/// A half rotation's class (`fiber_core::Class`) as the results file stores it: an HDF5 enum of
/// uint8 whose members are the paper's labels (`rigid`, `1`, `2`, `3A`, `3B`, `3C1`, `3C2`), and
/// `none` (0) where no half rotation ends (the start crossing; a job without one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(transparent)]
pub struct ClassCode(pub u8);

impl ClassCode {
    pub const NONE: ClassCode = ClassCode(0);

    pub fn of(class: Option<Class>) -> ClassCode {
        ClassCode(class.map_or(0, Class::code))
    }
    pub fn class(self) -> Option<Class> {
        Class::of_code(self.0)
    }
    /// The label (`none` for no class).
    pub fn label(self) -> &'static str {
        self.class().map_or("none", Class::label)
    }
}

// SAFETY: a transparent u8, described as an enum of size 1 whose members cover its codes.
unsafe impl H5Type for ClassCode {
    fn type_descriptor() -> TypeDescriptor {
        let members = std::iter::once(ClassCode::NONE).chain(Class::ALL.map(|c| ClassCode(c.code())));
        TypeDescriptor::Enum(EnumType {
            size: IntSize::U1,
            signed: false,
            members: members.map(|c| EnumMember { name: c.label().to_string(), value: c.0 as u64 }).collect(),
        })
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
    /// The class of the last half rotation, and how many half rotations in a row end the run in it.
    pub class_last: ClassCode,
    pub class_last_streak: u32,
    /// The finer run's `class_last` (none when not checked).
    pub check_class_last: ClassCode,
    /// Half rotations of each class over the whole run.
    pub count_rigid: u32,
    pub count_1: u32,
    pub count_2: u32,
    pub count_3a: u32,
    pub count_3b: u32,
    pub count_3c1: u32,
    pub count_3c2: u32,
    pub snapshot_offset: u64,
    pub snapshot_count: u64,
    pub xyz_offset: u64,
    pub xyz_count: u64,
}

impl JobOutcome {
    /// The half rotations counted in `class`.
    pub fn count_of(&self, class: Class) -> u32 {
        let mut o = *self;
        *o.count_mut(class)
    }

    fn count_mut(&mut self, class: Class) -> &mut u32 {
        match class {
            Class::Rigid => &mut self.count_rigid,
            Class::FlexibleSpin => &mut self.count_1,
            Class::SpinRotation => &mut self.count_2,
            Class::Springy => &mut self.count_3a,
            Class::UTurn => &mut self.count_3b,
            Class::SLoopTurn => &mut self.count_3c1,
            Class::PureSTurn => &mut self.count_3c2,
        }
    }

    /// Where the series of group `per` start and how many entries they have.
    pub fn span(&self, per: Per) -> (u64, u64) {
        let mut o = *self;
        let (offset, count) = o.group_mut(per);
        (*offset, *count)
    }

    /// The offset and count of group `per`.
    fn group_mut(&mut self, per: Per) -> (&mut u64, &mut u64) {
        match per {
            Per::Crossing => (&mut self.crossing_offset, &mut self.crossing_count),
            Per::Rotation => (&mut self.rotation_offset, &mut self.rotation_count),
            Per::Snapshot => (&mut self.snapshot_offset, &mut self.snapshot_count),
            Per::Coordinate => (&mut self.xyz_offset, &mut self.xyz_count),
        }
    }

    /// The outcome without what depends on when and where it was written (wall times, offsets):
    /// what two runs of the same job must agree on.
    pub fn placed_nowhere(self) -> JobOutcome {
        let mut o = JobOutcome { wall_time: 0.0, check_wall_time: 0.0, ..self };
        Per::ALL.into_iter().for_each(|per| *o.group_mut(per).0 = 0);
        o
    }
}

/// What a series has one entry per: a row's `<group>_offset` and `<group>_count` select its part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Per {
    /// XZ-plane crossing (the start included); the half-rotation series give, at crossing k, the
    /// half rotation that ends there (none at the first).
    Crossing,
    /// Complete rotation.
    Rotation,
    /// Snapshot of the bead centres (`[sweep] record = "last_rotation"`).
    Snapshot,
    /// Coordinate of a bead centre in a snapshot: x, y, z of bead 0, bead 1, … of each snapshot.
    Coordinate,
}

impl Per {
    pub const ALL: [Per; 4] = [Per::Crossing, Per::Rotation, Per::Snapshot, Per::Coordinate];
}

/// How a series is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Element {
    F64,
    /// A [`ClassCode`] (kept as its code in a [`Record`]).
    Class,
}

pub struct SeriesDecl {
    pub name: &'static str,
    pub per: Per,
    pub element: Element,
}

const fn series(name: &'static str, per: Per, element: Element) -> SeriesDecl {
    SeriesDecl { name, per, element }
}

/// The per-job series, concatenated over jobs, in a [`Record`]'s order.
pub const SERIES: [SeriesDecl; 12] = [
    series("series/t_cross", Per::Crossing, Element::F64),
    series("series/lambda_xz", Per::Crossing, Element::F64),
    series("series/d_cm", Per::Crossing, Element::F64),
    series("series/class", Per::Crossing, Element::Class),
    series("series/hook", Per::Crossing, Element::F64),
    series("series/parity", Per::Crossing, Element::F64),
    series("series/half_spin", Per::Crossing, Element::F64),
    series("series/xz_loop", Per::Crossing, Element::F64),
    series("series/period", Per::Rotation, Element::F64),
    series("series/spins", Per::Rotation, Element::F64),
    series("series/snapshot_t", Per::Snapshot, Element::F64),
    series("series/snapshot_xyz", Per::Coordinate, Element::F64),
];

/// The index in [`SERIES`] of a series.
pub fn series_index(name: &str) -> usize {
    SERIES.iter().position(|s| s.name == name).unwrap_or_else(|| panic!("{name} is not a series"))
}

pub struct Writer {
    file: File,
    jobs: Dataset,
    messages: Dataset,
    series: Vec<Dataset>,
    rows: usize,
    /// Entries written so far in each [`Per`] group.
    written: [usize; 4],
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
            for key in fiber_core::ClassRule::KEYS {
                file.new_attr::<f64>().create(format!("classify_{key}").as_str())?.write_scalar(&sweep.classify.get(key).expect("a declared key"))?;
            }
            file.create_group("series")?;
            let jobs = extendable::<RowBytes>(&file, "jobs", 64)?;
            let messages = extendable::<VarLenUnicode>(&file, "messages", 64)?;
            let series = SERIES
                .iter()
                .map(|d| match d.element {
                    Element::F64 => extendable::<f64>(&file, d.name, 4096),
                    Element::Class => extendable::<ClassCode>(&file, d.name, 4096),
                })
                .collect::<hdf5::Result<Vec<_>>>()?;
            file.flush()?;
            Ok(Writer { file, jobs, messages, series, rows: 0, written: [0; 4] })
        };
        open().with_context(|| format!("{}: cannot create the results file", path.display()))
    }

    /// Append one finished job and flush; its row's offsets are set to where its series land.
    pub fn append(&mut self, record: &Record) -> Result<()> {
        self.append_all(std::slice::from_ref(record))
    }

    /// Append finished jobs in one write per dataset, then flush.
    pub fn append_all(&mut self, records: &[Record]) -> Result<()> {
        let mut written = self.written;
        let mut rows = Vec::with_capacity(records.len());
        for record in records {
            let mut row = record.row.clone();
            for (g, per) in Per::ALL.into_iter().enumerate() {
                *row.outcome.group_mut(per).0 = written[g] as u64;
                written[g] += row.outcome.span(per).1 as usize;
            }
            rows.push(row.encode());
        }
        let messages: Vec<VarLenUnicode> = records.iter().map(|r| text(&r.message)).collect();
        let write = || -> hdf5::Result<()> {
            for (k, (decl, ds)) in SERIES.iter().zip(&self.series).enumerate() {
                let at = self.written[decl.per as usize];
                let values = records.iter().flat_map(|r| r.series[k].iter().copied());
                match decl.element {
                    Element::F64 => append(ds, at, &values.collect::<Vec<f64>>())?,
                    Element::Class => append(ds, at, &values.map(|x| ClassCode(x as u8)).collect::<Vec<_>>())?,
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
        write().with_context(|| format!("{}: cannot append {what}", self.file.filename()))?;
        self.rows += records.len();
        self.written = written;
        Ok(())
    }
}

/// What the results file keeps of one finished job: its row, its message and its series (in
/// [`SERIES`] order; classes as their codes). The journal keeps the same.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub row: JobRow,
    pub message: String,
    pub series: Vec<Vec<f64>>,
}

impl Record {
    pub fn of(result: &JobResult) -> Record {
        let series = match &result.outcome {
            Some(o) => {
                // The half-rotation series at crossing k describe the half rotation ending there.
                let half =
                    |f: fn(&fiber_core::HalfRotation) -> f64| std::iter::once(f64::NAN).chain(o.half_rotations.iter().map(f)).take(o.crossings.len()).collect();
                let classes = std::iter::once(0.0).chain(result.classes.iter().map(|c| c.code() as f64)).take(o.crossings.len()).collect();
                vec![
                    o.crossings.iter().map(|c| c.t).collect(),
                    o.crossings.iter().map(|c| c.lambda_xz).collect(),
                    o.d_cm.clone(),
                    classes,
                    half(|h| h.hook),
                    half(|h| h.parity),
                    half(|h| h.spin),
                    half(|h| h.xz_loop),
                    o.periods.clone(),
                    o.spins.clone(),
                    o.snapshots.iter().map(|s| s.t).collect(),
                    o.snapshots.iter().flat_map(|s| s.beads.iter().flatten().copied()).collect(),
                ]
            }
            None => vec![Vec::new(); SERIES.len()],
        };
        let count = |per: Per| series[SERIES.iter().position(|d| d.per == per).expect("every group has a series")].len();
        Record { row: row_of(result, Per::ALL.map(count)), message: result.message.clone(), series }
    }
}

/// The row of a result whose series have `counts` entries per [`Per`] group (offsets left 0).
fn row_of(result: &JobResult, counts: [usize; 4]) -> JobRow {
    let [crossing_count, rotation_count, snapshot_count, xyz_count] = counts;
    let run = &result.job.run;
    let o = result.outcome.as_ref();
    let of = |f: fn(&fiber_core::Outcome) -> f64| o.map_or(f64::NAN, f);
    let stats = o.map(|o| o.stats).unwrap_or_default();
    let drift = result.drift;
    let check = result.check.as_ref();
    let mut outcome = JobOutcome {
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
        crossing_offset: 0,
        crossing_count: crossing_count as u64,
        rotation_offset: 0,
        rotation_count: rotation_count as u64,
        d_cm_final: of(|o| o.d_cm_final()),
        pole_vault: o.and_then(|o| o.pole_vault(run)).map_or(-1, |v| v as i8),
        period_ratio: result.period_ratio,
        class_last: ClassCode::of(result.classes.last().copied()),
        class_last_streak: result.classes.iter().rev().take_while(|c| Some(*c) == result.classes.last()).count() as u32,
        check_class_last: ClassCode::of(result.check_class_last),
        count_rigid: 0,
        count_1: 0,
        count_2: 0,
        count_3a: 0,
        count_3b: 0,
        count_3c1: 0,
        count_3c2: 0,
        snapshot_offset: 0,
        snapshot_count: snapshot_count as u64,
        xyz_offset: 0,
        xyz_count: xyz_count as u64,
    };
    result.classes.iter().for_each(|c| *outcome.count_mut(*c) += 1);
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
            let all = SERIES.iter().map(|d| read_series(&file, d)).collect::<hdf5::Result<Vec<_>>>()?;
            let mut records = Vec::with_capacity(rows.len());
            for (row, message) in rows.into_iter().zip(messages) {
                let series = SERIES
                    .iter()
                    .zip(&all)
                    .map(|(d, values)| {
                        let (offset, count) = row.outcome.span(d.per);
                        values.get(offset as usize..(offset + count) as usize).map(<[f64]>::to_vec)
                    })
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| hdf5::Error::from("a row's series run past their datasets"))?;
                records.push(Record { row, message: message.as_str().to_string(), series });
            }
            Ok(Contents { sweep_id: attr("sweep_id")?, sweep_toml: attr("sweep_toml")?, sweep_file: attr("sweep_file")?, records })
        };
        read().with_context(|| format!("{}: cannot read as a fibersweep results file", path.display()))
    }
}

/// A whole series dataset, as a record keeps it (codes as numbers).
fn read_series(file: &File, decl: &SeriesDecl) -> hdf5::Result<Vec<f64>> {
    let ds = file.dataset(decl.name)?;
    Ok(match decl.element {
        Element::F64 => ds.read_raw::<f64>()?,
        Element::Class => ds.read_raw::<ClassCode>()?.into_iter().map(|c| c.0 as f64).collect(),
    })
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
            let lambda_xz = file.dataset("series/lambda_xz")?.read_raw::<f64>()?;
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
