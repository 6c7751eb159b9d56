//! The `/jobs` row: `job_id`, one column per parameter of [`PARAMS`] (in its order), then the
//! outcome fields of [`JobOutcome`]. The parameter columns are made from the declaration, so a new
//! parameter is a new column without a line here: a count is uint32, a number float64, a choice an
//! HDF5 enum of uint8 whose members are the choice's names as sweep files spell them (`rk4`,
//! `free-draining`), coded by position. The layout is C's (each field at a multiple of its size), the one HDF5 gives a
//! `#[repr(C)]` struct.

use super::outcome::JobOutcome;
use crate::job::Status;
use fiber_core::params::{Kind, Value, PARAMS};
use hdf5::types::{CompoundField, CompoundType, FloatSize, IntSize, TypeDescriptor, VarLenUnicode};
use hdf5::H5Type;
use std::mem::{align_of, size_of, MaybeUninit};

const fn column_size(kind: Kind) -> usize {
    match kind {
        Kind::Count => 4,
        Kind::Number | Kind::PerJoint => 8,
        Kind::Choice(_) => 1,
    }
}

const fn align_up(offset: usize, align: usize) -> usize {
    offset.div_ceil(align) * align
}

/// Byte offset of the parameter column `i` (`i = PARAMS.len()`: the end of the last one).
const fn param_offset(i: usize) -> usize {
    let mut offset = size_of::<u64>(); // job_id
    let mut k = 0;
    while k < PARAMS.len() {
        offset = align_up(offset, column_size(PARAMS[k].kind));
        if k == i {
            return offset;
        }
        offset += column_size(PARAMS[k].kind);
        k += 1;
    }
    offset
}

const OUTCOME_OFFSET: usize = align_up(param_offset(PARAMS.len()), align_of::<JobOutcome>());
const ROW_SIZE: usize = align_up(OUTCOME_OFFSET + size_of::<JobOutcome>(), align_of::<u64>());

/// One `/jobs` row as HDF5 stores it. Bytes not under a field (padding) are never read.
#[derive(Clone, Copy)]
#[repr(C, align(8))]
pub struct RowBytes([MaybeUninit<u8>; ROW_SIZE]);

fn column_type(kind: Kind) -> TypeDescriptor {
    match kind {
        Kind::Count => TypeDescriptor::Unsigned(IntSize::U4),
        Kind::Number | Kind::PerJoint => TypeDescriptor::Float(FloatSize::U8),
        Kind::Choice(names) => super::outcome::enum_of_byte(false, names.iter().enumerate().map(|(i, n)| (*n, i as i64))),
    }
}

fn compound() -> CompoundType {
    let mut fields = vec![CompoundField::typed::<u64>("job_id", 0, 0)];
    for (i, p) in PARAMS.iter().enumerate() {
        fields.push(CompoundField::new(p.key, column_type(p.kind), param_offset(i), fields.len()));
    }
    let TypeDescriptor::Compound(outcome) = JobOutcome::type_descriptor() else { unreachable!("JobOutcome derives a compound") };
    for f in outcome.fields {
        fields.push(CompoundField::new(&f.name, f.ty, OUTCOME_OFFSET + f.offset, fields.len()));
    }
    CompoundType { fields, size: ROW_SIZE }
}

// SAFETY: the descriptor's fields lie at the offsets `encode` writes and `decode` reads, within
// ROW_SIZE bytes (the test below checks that they neither overlap nor overrun).
unsafe impl H5Type for RowBytes {
    fn type_descriptor() -> TypeDescriptor {
        TypeDescriptor::Compound(layout().clone())
    }
}

fn layout() -> &'static CompoundType {
    static COMPOUND: std::sync::OnceLock<CompoundType> = std::sync::OnceLock::new();
    COMPOUND.get_or_init(compound)
}

/// The rows of a `/jobs` dataset, if its columns are this version's: HDF5 would read another
/// layout into ours by name and leave the columns it lacks unset.
pub fn read_rows(jobs: &hdf5::Dataset) -> hdf5::Result<Vec<JobRow>> {
    let names = |c: CompoundType| c.fields.into_iter().map(|f| f.name).collect::<Vec<_>>();
    let ours = names(compound());
    let theirs = match jobs.dtype()?.to_descriptor()? {
        TypeDescriptor::Compound(c) => names(c),
        other => return Err(format!("/jobs is {other:?}, expected a compound").into()),
    };
    if theirs != ours {
        let missing: Vec<&String> = ours.iter().filter(|n| !theirs.contains(n)).collect();
        let extra: Vec<&String> = theirs.iter().filter(|n| !ours.contains(n)).collect();
        return Err(format!("/jobs has the columns of another version (missing {missing:?}, extra {extra:?}, or another order)").into());
    }
    jobs.read_raw::<RowBytes>()?.iter().map(JobRow::decode).collect::<Result<_, _>>().map_err(hdf5::Error::from)
}

/// A `/jobs` row read back.
#[derive(Clone, Debug, PartialEq)]
pub struct JobRow {
    /// The job's id in the sweep.
    pub job_id: u64,
    /// One value per parameter, in [`PARAMS`] order.
    pub params: Vec<Value>,
    /// What the job found.
    pub outcome: JobOutcome,
}

impl JobRow {
    /// The value of parameter `key`.
    pub fn param(&self, key: &str) -> &Value {
        let i = PARAMS.iter().position(|p| p.key == key).unwrap_or_else(|| panic!("`{key}` is not a parameter"));
        &self.params[i]
    }

    /// The value of a numeric parameter (a count as a number).
    pub fn number(&self, key: &str) -> f64 {
        match self.param(key) {
            Value::Number(x) => *x,
            Value::Count(n) => *n as f64,
            Value::Choice(c) => panic!("`{key}` is the choice {c}, not a number"),
        }
    }

    /// The row in the layout of `/jobs`.
    pub fn encode(&self) -> RowBytes {
        let mut row = RowBytes([MaybeUninit::new(0); ROW_SIZE]);
        let mut put = |offset: usize, bytes: &[u8]| {
            for (slot, b) in row.0[offset..offset + bytes.len()].iter_mut().zip(bytes) {
                *slot = MaybeUninit::new(*b);
            }
        };
        put(0, &self.job_id.to_ne_bytes());
        for (i, (p, v)) in PARAMS.iter().zip(&self.params).enumerate() {
            match (p.kind, v) {
                (Kind::Count, Value::Count(n)) => put(param_offset(i), &(*n as u32).to_ne_bytes()),
                (Kind::Number | Kind::PerJoint, Value::Number(x)) => put(param_offset(i), &x.to_ne_bytes()),
                (Kind::Choice(names), Value::Choice(c)) => put(param_offset(i), &[names.iter().position(|n| n == c).expect("a declared name") as u8]),
                _ => unreachable!("`{}` = {v:?} is not of kind {:?}", p.key, p.kind),
            }
        }
        // SAFETY: OUTCOME_OFFSET is a multiple of JobOutcome's alignment within an 8-aligned
        // buffer that has size_of::<JobOutcome>() bytes after it.
        unsafe { row.0.as_mut_ptr().add(OUTCOME_OFFSET).cast::<JobOutcome>().write(self.outcome) };
        row
    }

    /// The row's fields in order, without padding (native byte order): an exact copy for the journal.
    pub fn pack(&self) -> Vec<u8> {
        let row = self.encode();
        let mut out = Vec::with_capacity(ROW_SIZE);
        for f in &layout().fields {
            // SAFETY: every byte under a field was written by `encode`.
            out.extend(row.0[f.offset..f.offset + f.ty.size()].iter().map(|b| unsafe { b.assume_init() }));
        }
        out
    }

    /// The inverse of [`Self::pack`].
    pub fn unpack(bytes: &[u8]) -> Result<JobRow, String> {
        let mut row = RowBytes([MaybeUninit::new(0); ROW_SIZE]);
        let mut at = 0;
        for f in &layout().fields {
            let n = f.ty.size();
            let src = bytes.get(at..at + n).ok_or_else(|| format!("a packed row of {} bytes ends inside `{}`", bytes.len(), f.name))?;
            for (slot, b) in row.0[f.offset..f.offset + n].iter_mut().zip(src) {
                *slot = MaybeUninit::new(*b);
            }
            at += n;
        }
        if at != bytes.len() {
            return Err(format!("a packed row of {} bytes, expected {at}", bytes.len()));
        }
        JobRow::decode(&row)
    }

    /// A row of zeros (code 0 in every enum), for tests to fill in.
    #[cfg(test)]
    pub fn zeroed() -> JobRow {
        JobRow::decode(&RowBytes([MaybeUninit::new(0); ROW_SIZE])).expect("zeros are a row")
    }

    /// A row as HDF5 read it, or why it is not one of ours.
    pub fn decode(row: &RowBytes) -> Result<JobRow, String> {
        // SAFETY: every byte under a field was written (by `encode` or by HDF5's read of the field).
        let bytes = |offset: usize, n: usize| -> Vec<u8> { row.0[offset..offset + n].iter().map(|b| unsafe { b.assume_init() }).collect() };
        let job_id = u64::from_ne_bytes(bytes(0, 8).try_into().expect("8 bytes"));
        let mut params = Vec::with_capacity(PARAMS.len());
        for (i, p) in PARAMS.iter().enumerate() {
            let at = param_offset(i);
            params.push(match p.kind {
                Kind::Count => Value::Count(u32::from_ne_bytes(bytes(at, 4).try_into().expect("4 bytes")) as usize),
                Kind::Number | Kind::PerJoint => Value::Number(f64::from_ne_bytes(bytes(at, 8).try_into().expect("8 bytes"))),
                Kind::Choice(names) => {
                    let code = bytes(at, 1)[0] as usize;
                    Value::Choice(names.get(code).ok_or_else(|| format!("job {job_id}: `{}` has code {code}, not one of {}", p.key, names.join(", ")))?)
                }
            });
        }
        // SAFETY: as in `encode`; HDF5 converted the enum fields by name, so their codes are ours.
        let outcome = unsafe { row.0.as_ptr().add(OUTCOME_OFFSET).cast::<JobOutcome>().read() };
        Ok(JobRow { job_id, params, outcome })
    }
}

/// A string as the file's variable-length text (attributes, messages, labels).
pub fn text(s: &str) -> VarLenUnicode {
    // Only NUL is rejected; our messages and sweep files never contain one, but never panic.
    s.replace('\0', " ").parse().unwrap_or_default()
}

/// The row as JSON, an entry per column under its `/jobs` name: numbers as numbers (NaN, "not
/// measured", as null; ±inf as "inf" and "-inf", as JSON has no infinity), enums by their labels.
/// What `fibersweep one --json` reports, so that a quantity has one name in the file and in JSON.
pub fn json_of(row: &JobRow) -> serde_json::Map<String, serde_json::Value> {
    use serde_json::json;
    let packed = row.pack();
    let mut at = 0;
    let mut out = serde_json::Map::new();
    for f in &layout().fields {
        let bytes = &packed[at..at + f.ty.size()];
        at += f.ty.size();
        let value = match &f.ty {
            TypeDescriptor::Float(FloatSize::U8) => number(f64::from_ne_bytes(bytes.try_into().expect("8 bytes"))),
            TypeDescriptor::Unsigned(IntSize::U8) => json!(u64::from_ne_bytes(bytes.try_into().expect("8 bytes"))),
            TypeDescriptor::Unsigned(IntSize::U4) => json!(u32::from_ne_bytes(bytes.try_into().expect("4 bytes"))),
            TypeDescriptor::Integer(IntSize::U1) => json!(bytes[0] as i8),
            TypeDescriptor::Enum(e) => {
                let code = if e.signed { bytes[0] as i8 as i64 } else { bytes[0] as i64 };
                json!(e.members.iter().find(|m| m.value as i64 == code).map_or("?", |m| m.name.as_str()))
            }
            other => unreachable!("column `{}` has a type of no row: {other:?}", f.name),
        };
        out.insert(f.name.clone(), value);
    }
    out
}

/// A number as JSON writes it (NaN null, ±inf "inf" and "-inf").
pub fn number(x: f64) -> serde_json::Value {
    match x {
        x if x.is_nan() => serde_json::Value::Null,
        f64::INFINITY => "inf".into(),
        f64::NEG_INFINITY => "-inf".into(),
        x => x.into(),
    }
}

/// The columns in which two rows differ, bit for bit (a NaN equals the same NaN).
pub fn differing_columns(a: &JobRow, b: &JobRow) -> Vec<&'static str> {
    let (a, b) = (a.pack(), b.pack());
    let mut at = 0;
    let mut out = Vec::new();
    for f in &layout().fields {
        let n = f.ty.size();
        if a[at..at + n] != b[at..at + n] {
            out.push(f.name.as_str());
        }
        at += n;
    }
    out
}

/// The job id and status of a packed row ([`JobRow::pack`]), without decoding the rest: what
/// `fibersweep status` counts over a journal of 10⁶ jobs.
pub fn packed_status(bytes: &[u8]) -> Option<(u64, Status)> {
    static AT: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    let at = *AT.get_or_init(|| layout().fields.iter().take_while(|f| f.name != "status").map(|f| f.ty.size()).sum());
    let id = u64::from_ne_bytes(bytes.get(..8)?.try_into().ok()?);
    let status = match *bytes.get(at)? {
        0 => Status::Ok,
        1 => Status::Failed,
        2 => Status::Unconverged,
        _ => return None,
    };
    Some((id, status))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_neither_overlap_nor_overrun_the_row() {
        let compound = compound();
        let mut spans: Vec<(usize, usize, String)> = compound.fields.iter().map(|f| (f.offset, f.offset + f.ty.size(), f.name.clone())).collect();
        spans.sort();
        for w in spans.windows(2) {
            assert!(w[0].1 <= w[1].0, "{} overlaps {}", w[0].2, w[1].2);
        }
        assert!(spans.last().unwrap().1 <= ROW_SIZE);
        let TypeDescriptor::Compound(outcome) = JobOutcome::type_descriptor() else { unreachable!() };
        assert_eq!(compound.fields.len(), 1 + PARAMS.len() + outcome.fields.len(), "job_id, the parameters, the outcome");
    }

    #[test]
    fn a_jobs_table_of_another_layout_is_refused() {
        #[derive(H5Type, Clone, Copy)]
        #[repr(C)]
        struct Older {
            job_id: u64,
            n_beads: u32,
        }
        let path = std::env::temp_dir().join(format!("fibersweep-row-{}.h5", std::process::id()));
        let file = hdf5::File::create(&path).unwrap();
        let jobs = file.new_dataset_builder().with_data(&[Older { job_id: 0, n_beads: 5 }]).create("jobs").unwrap();
        let err = read_rows(&jobs).unwrap_err().to_string();
        assert!(err.contains("another version") && err.contains("\"k1\""), "{err}");
        drop(file);
        let _ = std::fs::remove_file(path);
    }

    #[test]
    fn enum_members_are_spelled_as_sweep_files_spell_them() {
        let members = |name: &str| match &layout().fields.iter().find(|f| f.name == name).expect("a column").ty {
            TypeDescriptor::Enum(e) => e.members.iter().map(|m| (m.name.clone(), m.value)).collect::<Vec<_>>(),
            other => panic!("{name} is {other:?}"),
        };
        let named = |pairs: &[(&str, u64)]| pairs.iter().map(|(n, v)| (n.to_string(), *v)).collect::<Vec<_>>();
        assert_eq!(members("flow"), named(&[("simple", 0), ("parabolic", 1), ("quiescent", 2), ("extensional", 3)]));
        assert_eq!(members("hydrodynamics"), named(&[("free-draining", 0), ("rpy", 1), ("rpy-wall", 2)]));
        assert_eq!(members("status"), named(&[("ok", 0), ("failed", 1), ("unconverged", 2)]));
        // int8 codes −1, 0, +1 as HDF5 keeps them (u64 of the sign-extended value).
        assert_eq!(members("drift"), named(&[("down", u64::MAX), ("no-drift", 0), ("up", 1)]));
    }
}
