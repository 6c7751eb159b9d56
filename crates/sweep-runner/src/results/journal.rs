//! The journal beside a results file (`OUT.h5.journal`): every finished job, appended and fsynced
//! before it is written to the HDF5 file and reported. After a crash at any moment (kill -9, power
//! loss, a full disk) the journal holds every job reported finished, whatever state the HDF5 file
//! was left in; resuming rebuilds the results file from it. Records are length-prefixed and
//! checksummed, so a record torn by the crash is recognised and dropped.
//!
//! Layout: the header `fibersweep journal 3\n`, the sweep's identity, its description (each a
//! u32 length and UTF-8) and its history (a u32 count of texts: the sweep file of every version
//! the output has held, the current one last), then records of `u32 length, u64 FNV-1a checksum,
//! payload`. A payload is a kind byte and then, for a job (0), the packed `/jobs` row, the message
//! and the series of `series::SERIES` (each a u64 count and f64s); for a run (1), its
//! [`RunRecord`] as JSON (a later record of the same run, when it ends, replaces the first).
//! Little-endian except the packed row (native order: a journal is read where it was written).

use super::provenance::{self, RunRecord};
use super::row::JobRow;
use super::series::{Record, SERIES};
use crate::fnv1a64;
use crate::job::Status;
use anyhow::{bail, Context, Result};
use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

const MAGIC: &[u8] = b"fibersweep journal 3\n";
const JOB: u8 = 0;
const RUN: u8 = 1;

/// The journal of a results file.
pub fn path_for(results: &Path) -> PathBuf {
    let mut name = results.as_os_str().to_owned();
    name.push(".journal");
    PathBuf::from(name)
}

/// What the journal says it holds.
pub struct Header {
    /// The identity of the sweep (and shard) the journal belongs to.
    pub identity: String,
    /// The sweep's description, for saying what changed.
    pub description: Vec<String>,
    /// The sweep file of every version the output has held, the current one last.
    pub history: Vec<String>,
}

/// An open journal, appended to as jobs finish.
pub struct Journal {
    file: File,
    path: PathBuf,
}

fn put_text(out: &mut Vec<u8>, text: &str) {
    out.extend((text.len() as u32).to_le_bytes());
    out.extend(text.as_bytes());
}

fn framed(payload: Vec<u8>) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + 12);
    out.extend((payload.len() as u32).to_le_bytes());
    out.extend(fnv1a64(&payload).to_le_bytes());
    out.extend(payload);
    out
}

fn encode_run(run: &RunRecord) -> Vec<u8> {
    let mut payload = vec![RUN];
    put_text(&mut payload, &run.to_json());
    framed(payload)
}

fn encode(record: &Record) -> Vec<u8> {
    let row = record.row.pack();
    let mut payload = Vec::with_capacity(row.len() + 64);
    payload.push(JOB);
    payload.extend((row.len() as u32).to_le_bytes());
    payload.extend(row);
    put_text(&mut payload, &record.message);
    for series in &record.series {
        payload.extend((series.len() as u64).to_le_bytes());
        series.iter().for_each(|x| payload.extend(x.to_le_bytes()));
    }
    framed(payload)
}

/// Reads values off a byte slice; `None` once it runs out.
struct Cursor<'a>(&'a [u8]);

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let (head, rest) = (self.0.get(..n)?, self.0.get(n..)?);
        self.0 = rest;
        Some(head)
    }
    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn text(&mut self) -> Option<String> {
        let n = self.u32()? as usize;
        String::from_utf8(self.take(n)?.to_vec()).ok()
    }
}

fn decode_job(payload: &[u8]) -> Option<Record> {
    let mut c = Cursor(payload);
    let n = c.u32()? as usize;
    let row = JobRow::unpack(c.take(n)?).ok()?;
    let message = c.text()?;
    let mut series = vec![Vec::new(); SERIES.len()];
    for s in &mut series {
        let count = c.u64()? as usize;
        let bytes = c.take(count.checked_mul(8)?)?;
        *s = bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))).collect();
    }
    c.0.is_empty().then_some(Record { row, message, series })
}

impl Journal {
    /// Start a journal (replacing any file at `path`).
    pub fn create(path: &Path, header: &Header) -> Result<Journal> {
        let mut bytes = MAGIC.to_vec();
        put_text(&mut bytes, &header.identity);
        put_text(&mut bytes, &header.description.join("\n"));
        bytes.extend((header.history.len() as u32).to_le_bytes());
        header.history.iter().for_each(|text| put_text(&mut bytes, text));
        let mut file = File::create(path).with_context(|| format!("{}: cannot create the journal", path.display()))?;
        file.write_all(&bytes).and_then(|_| file.sync_all()).with_context(|| format!("{}: cannot write the journal", path.display()))?;
        Ok(Journal { file, path: path.to_owned() })
    }

    /// Append job records, then wait once until they are on disk.
    pub fn extend(&mut self, records: &[Record]) -> Result<()> {
        self.write(records.iter().map(encode))
    }

    /// Append the records of runs (a run's later state replaces its earlier one on reading).
    pub fn note_runs(&mut self, runs: &[RunRecord]) -> Result<()> {
        self.write(runs.iter().map(encode_run))
    }

    fn write(&mut self, entries: impl Iterator<Item = Vec<u8>>) -> Result<()> {
        let bytes: Vec<u8> = entries.flatten().collect();
        if bytes.is_empty() {
            return Ok(());
        }
        self.file.write_all(&bytes).and_then(|_| self.file.sync_data()).with_context(|| format!("{}: cannot write the journal", self.path.display()))
    }

    /// Rename the journal (atomically, over any file at `path`); it stays open for appending.
    pub fn move_to(&mut self, path: &Path) -> Result<()> {
        std::fs::rename(&self.path, path).with_context(|| format!("{}: cannot replace the journal", path.display()))?;
        self.path = path.to_owned();
        Ok(())
    }
}

/// A journal's job records by id and status, in order, without decoding them: what a resume decides
/// by (16 bytes a job, where the records themselves take kilobytes), with the header and the runs.
pub struct Index {
    /// The header.
    pub header: Header,
    /// The runs, each in its last state.
    pub runs: Vec<RunRecord>,
    /// Each whole job record's id and status, in the journal's order.
    pub jobs: Vec<(u64, Status)>,
    /// Where the records ended.
    pub tail: Tail,
}

/// Index a journal's job records (streaming, as [`summary`]).
pub fn index(path: &Path) -> Result<Index> {
    let mut jobs = Vec::new();
    let (header, runs, tail) = scan_statuses(path, |entry| jobs.push(entry))?;
    Ok(Index { header, runs, jobs, tail })
}

/// Walk a journal's job records as (id, status), read off the packed rows without decoding them.
fn scan_statuses(path: &Path, mut each: impl FnMut((u64, Status))) -> Result<(Header, Vec<RunRecord>, Tail)> {
    scan(path, |payload| super::row::packed_status(payload.get(4..).unwrap_or_default()).map(&mut each).is_some())
}

/// Decode a journal's whole job records one at a time, in order, handing each to `each` (which
/// may stop the walk with an error): a resume's rebuild in bounded memory. Returns where the
/// records ended.
pub fn for_each_record(path: &Path, mut each: impl FnMut(Record) -> Result<()>) -> Result<Tail> {
    let mut failure = None;
    let (_, _, tail) = scan(path, |payload| match decode_job(payload).map(&mut each) {
        Some(Ok(())) => true,
        Some(Err(e)) => {
            failure = Some(e);
            false
        }
        None => false,
    })?;
    failure.map_or(Ok(tail), Err)
}

/// How many jobs a journal holds, by status, without decoding them (`fibersweep status`).
pub struct Summary {
    /// The header.
    pub header: Header,
    /// The runs, each in its last state.
    pub runs: Vec<RunRecord>,
    /// Job records: ok, failed, unconverged.
    pub counts: [usize; 3],
    /// Where the records ended.
    pub tail: Tail,
}

/// Count a journal's job records by status, streaming: a journal of 10⁶ jobs in about a second.
pub fn summary(path: &Path) -> Result<Summary> {
    let mut counts = [0; 3];
    let (header, runs, tail) = scan_statuses(path, |(_, status)| counts[status as usize] += 1)?;
    Ok(Summary { header, runs, counts, tail })
}

/// Reads a journal from the start, a buffer at a time, never asking for more than the file has
/// left: a damaged length field costs at most the file's size, not the 4 GB it claims.
struct Stream {
    reader: std::io::BufReader<File>,
    /// Bytes not yet read.
    left: u64,
}

impl Stream {
    fn fill(&mut self, buf: &mut Vec<u8>, n: usize) -> Option<()> {
        if n as u64 > self.left {
            return None;
        }
        buf.resize(n, 0);
        self.reader.read_exact(buf).ok()?;
        self.left -= n as u64;
        Some(())
    }
    fn u32(&mut self) -> Option<u32> {
        let mut b = Vec::new();
        self.fill(&mut b, 4)?;
        Some(u32::from_le_bytes(b.try_into().ok()?))
    }
    fn text(&mut self) -> Option<String> {
        let n = self.u32()? as usize;
        let mut b = Vec::new();
        self.fill(&mut b, n)?;
        String::from_utf8(b).ok()
    }
}

/// A journal whose header was cut short (a write that failed as it was created: a full disk, a
/// kill). It holds no record, since records follow the header; [`super::output::open`] starts
/// afresh when the results file holds nothing either.
#[derive(Debug)]
pub struct CutHeader(pub PathBuf);

impl std::fmt::Display for CutHeader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: the journal's header is cut short (its creation was interrupted: a full disk, a kill); it records no job", self.0.display())
    }
}

impl std::error::Error for CutHeader {}

/// Where a walk of the journal stopped, when not at its clean end.
#[derive(Clone, Debug, PartialEq)]
pub enum Tail {
    /// At the end of the file, after the last whole record.
    Clean,
    /// At a record cut short by the end of the file (the write a crash interrupted), of these bytes.
    Torn(u64),
    /// At a record whose checksum or content is wrong, `at` bytes into the file, with these
    /// bytes after it unread (damage, not a crash: a crash only cuts the end).
    Corrupt {
        /// Where the record starts.
        at: u64,
        /// Bytes from there to the end of the file.
        left: u64,
    },
}

impl Tail {
    /// What the journal's end says, if it is not a clean end.
    pub fn describe(&self) -> Option<String> {
        match self {
            Tail::Clean => None,
            Tail::Torn(bytes) => Some(format!("the journal ends in a record cut short ({bytes} bytes: a write a crash interrupted; the next run drops it)")),
            Tail::Corrupt { at, left } => Some(format!(
                "the journal is damaged at byte {at}: its last {left} bytes cannot be read (the jobs recorded there are lost, and run again on the next run)"
            )),
        }
    }
}

/// Walk a journal: its header, then each whole, checksummed entry in order, runs folded and a job
/// record's payload (after its kind byte) given to `job`, until the end, a torn or corrupt entry,
/// or `job` returning false. Returns the header, the runs and where the walk stopped.
fn scan(path: &Path, mut job: impl FnMut(&[u8]) -> bool) -> Result<(Header, Vec<RunRecord>, Tail)> {
    let file = File::open(path).with_context(|| format!("{}: cannot read the journal", path.display()))?;
    let size = file.metadata().with_context(|| format!("{}: cannot read the journal", path.display()))?.len();
    let mut s = Stream { reader: std::io::BufReader::with_capacity(1 << 20, file), left: size };
    let mut magic = Vec::new();
    if s.fill(&mut magic, MAGIC.len().min(size as usize)).is_none() {
        bail!("{}: cannot read the journal", path.display())
    }
    if magic != MAGIC {
        if MAGIC.starts_with(&magic) {
            return Err(CutHeader(path.to_owned()).into());
        }
        if magic.starts_with(&MAGIC[..MAGIC.len() - 2]) {
            bail!("{}: a journal of another fibersweep version (its records are laid out otherwise): start the sweep over with --force", path.display())
        }
        bail!("{}: not a fibersweep journal", path.display())
    }
    let history = |s: &mut Stream| (0..s.u32()?).map(|_| s.text()).collect::<Option<Vec<_>>>();
    let (Some(identity), Some(description), Some(history)) = (s.text(), s.text(), history(&mut s)) else {
        return Err(CutHeader(path.to_owned()).into());
    };
    let header = Header { identity, description: description.lines().map(str::to_string).collect(), history };
    let (mut runs, mut frame, mut payload) = (Vec::new(), Vec::new(), Vec::new());
    let tail = loop {
        let (at, left) = (size - s.left, s.left);
        if left == 0 {
            break Tail::Clean;
        }
        if s.fill(&mut frame, 12).is_none() {
            break Tail::Torn(left);
        }
        let n = u32::from_le_bytes(frame[..4].try_into().expect("4 bytes")) as usize;
        let sum = u64::from_le_bytes(frame[4..].try_into().expect("8 bytes"));
        if s.fill(&mut payload, n).is_none() {
            break Tail::Torn(left);
        }
        let accepted = fnv1a64(&payload) == sum
            && match payload.split_first() {
                Some((&JOB, rest)) => job(rest),
                Some((&RUN, rest)) => match Cursor(rest).text().and_then(|t| RunRecord::from_json(&t).ok()) {
                    Some(run) => {
                        runs.push(run);
                        true
                    }
                    None => false,
                },
                _ => false,
            };
        if !accepted {
            break Tail::Corrupt { at, left };
        }
    };
    Ok((header, provenance::fold(runs), tail))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_journal_of_another_version_is_named_as_such() {
        let dir = std::env::temp_dir().join(format!("fibersweep-journal-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (old, junk) = (dir.join("old.journal"), dir.join("junk.journal"));
        std::fs::write(&old, b"fibersweep journal 1\n\x04\0\0\0abcd").unwrap();
        std::fs::write(&junk, b"not a journal at all").unwrap();
        let old_err = index(&old).err().expect("refused").to_string();
        assert!(old_err.contains("another fibersweep version") && old_err.contains("--force"), "{old_err}");
        assert!(index(&junk).err().expect("refused").to_string().contains("not a fibersweep journal"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
