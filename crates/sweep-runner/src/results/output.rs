//! Opening a sweep's output: a fresh results file and journal, or (by default, when they exist)
//! the journal of an interrupted run of the same sweep, from which the results file is rebuilt so
//! that only the missing jobs are left to run. A different sweep is refused with what changed.

use super::journal::{self, Journal};
use super::series::Record;
use super::writer::Writer;
use crate::job::Status;
use crate::sweep::Sweep;
use anyhow::{bail, Result};
use std::collections::BTreeSet;
use std::path::Path;

/// The open output of a sweep and the jobs it already holds.
pub struct Output {
    /// The results file, open for appending.
    pub writer: Writer,
    /// Its journal, open for appending.
    pub journal: Journal,
    /// Ids of the jobs already in the file (not to be run again).
    pub done: BTreeSet<u64>,
}

/// Refuse an output (or its journal) that is one of the command's `inputs` (the sweep file, a
/// shard): writing it would destroy the input, so not even `--force` may.
pub fn refuse_inputs(output: &Path, inputs: &[&Path]) -> Result<()> {
    let journal = journal::path_for(output);
    for input in inputs {
        for written in [output, journal.as_path()] {
            if same_file(written, input) {
                bail!(
                    "{}: is {}, an input of this command: expected another output path (a run writes its results file and journal there; not even --force writes over an input)",
                    written.display(),
                    input.display()
                );
            }
        }
    }
    Ok(())
}

/// Whether two paths name one existing file (the same device and inode: links and `..` included).
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Start afresh (replacing any results file and journal), or resume unless `force`.
pub fn open(output: &Path, sweep: &Sweep, sweep_file: &str, force: bool, retry_failed: bool) -> Result<Output> {
    let journal_path = journal::path_for(output);
    if force || (!output.exists() && !journal_path.exists()) {
        return create(output, &journal_path, sweep, sweep_file, &[]);
    }
    if !journal_path.exists() {
        bail!(
            "{}: the results file exists but no journal ({}) says which sweep it holds (a file of another program, or of an older fibersweep): choose another -o, or pass --force to overwrite it",
            output.display(),
            journal_path.display()
        );
    }
    let (_, header, records) = Journal::open(&journal_path)?;
    if header.identity != sweep.output_identity() {
        bail!(
            "{}: holds another sweep ({}); this one is {}: {}; choose another -o, or pass --force to start over",
            output.display(),
            header.identity,
            sweep.output_identity(),
            changes(&header.description, &sweep.description(), super::reader::schema_version(output).as_deref())
        );
    }
    // Keep the first record of each job; a failed one only if it is not to be retried.
    let mut seen = BTreeSet::new();
    let kept: Vec<Record> = records.into_iter().filter(|r| !(retry_failed && r.row.outcome.status == Status::Failed) && seen.insert(r.row.job_id)).collect();
    // The journal is the record: rebuild the results file from it (the old one may be the one a
    // crash left half-written), and the journal itself without the records left out, into a new
    // file renamed over the old one, so that a crash now loses nothing either.
    let mut opened = create(output, &journal_path.with_extension("journal.resume"), sweep, sweep_file, &kept)?;
    opened.journal.move_to(&journal_path)?;
    Ok(opened)
}

/// A new results file and journal of `sweep` holding `records`: the journal at `journal_at` first
/// (fsynced), then the file, so that no record is ever only in the file.
pub fn create(output: &Path, journal_at: &Path, sweep: &Sweep, sweep_file: &str, records: &[Record]) -> Result<Output> {
    let mut journal = Journal::create(journal_at, &sweep.output_identity(), &sweep.description())?;
    journal.extend(records)?;
    let mut writer = Writer::create(output, sweep, sweep_file)?;
    writer.append_all(records)?;
    Ok(Output { writer, journal, done: records.iter().map(|r| r.row.job_id).collect() })
}

/// What differs between two sweep descriptions, for a person; `schema`, the results file's
/// layout version, says which fibersweep wrote it when the descriptions agree.
fn changes(before: &[String], now: &[String], schema: Option<&str>) -> String {
    let gone: Vec<&String> = before.iter().filter(|l| !now.contains(l)).collect();
    let new: Vec<&String> = now.iter().filter(|l| !before.contains(l)).collect();
    if gone.is_empty() && new.is_empty() {
        return match schema {
            Some(version) if version != crate::SCHEMA_VERSION => format!(
                "the same file, written by a fibersweep of results schema {version}; this one writes {} ({}), so every job resolves to other parameters",
                crate::SCHEMA_VERSION,
                crate::SCHEMA_CHANGE
            ),
            _ => "the same file, resolving to other parameters (another fibersweep version's defaults)".into(),
        };
    }
    let list = |ls: &[&String]| ls.iter().map(|s| s.as_str()).collect::<Vec<_>>().join("; ");
    match (gone.is_empty(), new.is_empty()) {
        (false, false) => format!("was {}, now {}", list(&gone), list(&new)),
        (false, true) => format!("no longer {}", list(&gone)),
        _ => format!("now also {}", list(&new)),
    }
}
