//! The results file checked against its journal, the record of what was computed: row by row,
//! every column, message and series entry bit for bit, and the journal's own records by their
//! checksums. `fibersweep verify` prints the verdict; a run that finds nothing to do keeps a file
//! that agrees and rebuilds one that does not.

use super::journal::{self, Tail};
use super::reader::Reader;
use super::row::{differing_columns, JobRow};
use super::series::{Record, SERIES};
use super::writer::place;
use anyhow::Result;
use std::collections::HashSet;
use std::path::Path;

/// What a check of a results file against its journal found.
pub struct Verdict {
    /// Jobs the journal records (the first record of each, as a resume keeps them).
    pub records: usize,
    /// `/jobs` rows in the file.
    pub rows: usize,
    /// The rows that differ from the journal's record at the same place: (row, the journal's job
    /// id, what differs), the first [`LISTED`] of them.
    pub differing: Vec<(usize, u64, String)>,
    /// How many rows differ in all.
    pub differing_count: usize,
    /// Where the journal's records ended.
    pub tail: Tail,
    /// Why the file could not be read, if it could not.
    pub unreadable: Option<String>,
}

/// Differing rows a verdict lists by name.
pub const LISTED: usize = 20;

impl Verdict {
    /// Whether the file holds exactly the journal's records.
    pub fn agrees(&self) -> bool {
        self.unreadable.is_none() && self.differing_count == 0 && self.rows == self.records
    }

    /// The verdict in one line.
    pub fn describe(&self) -> String {
        if let Some(why) = &self.unreadable {
            return format!("the results file cannot be read ({why})");
        }
        let mut parts = Vec::new();
        if self.differing_count > 0 {
            let named: Vec<String> = self.differing.iter().map(|(row, id, what)| format!("row {row} (job {id}): {what}")).collect();
            let more =
                if self.differing_count > self.differing.len() { format!("; and {} more", self.differing_count - self.differing.len()) } else { String::new() };
            let rows = if self.differing_count == 1 { "row differs" } else { "rows differ" };
            parts.push(format!("{} {rows} from the journal: {}{more}", self.differing_count, named.join("; ")));
        }
        if self.rows < self.records {
            parts.push(format!("{} of the journal's {} jobs are missing from the file", self.records - self.rows, self.records));
        }
        if self.rows > self.records {
            parts.push(format!("{} rows are not in the journal", self.rows - self.records));
        }
        if parts.is_empty() {
            parts.push(format!("the file's {} rows agree with the journal", self.rows));
        }
        parts.join("; ")
    }
}

/// Check the results file `output` against its journal, a batch of records at a time (memory
/// bounded whatever the job count).
pub fn verify(output: &Path) -> Result<Verdict> {
    let journal = journal::path_for(output);
    let mut verdict = Verdict { records: 0, rows: 0, differing: Vec::new(), differing_count: 0, tail: Tail::Clean, unreadable: None };
    let reader = match Reader::open(output).and_then(|r| r.row_count().map(|n| (r, n))) {
        Ok((reader, rows)) => {
            verdict.rows = rows;
            Some(reader)
        }
        Err(e) => {
            verdict.unreadable = Some(e.to_string());
            None
        }
    };
    let (mut seen, mut batch, mut written) = (HashSet::new(), Vec::with_capacity(BATCH), [0usize; 4]);
    let mut check = |batch: &mut Vec<Record>, verdict: &mut Verdict| {
        if let Some(reader) = &reader {
            let first = verdict.records - batch.len();
            let found = compare(reader, first, batch, &mut written);
            for (i, what) in found {
                verdict.differing_count += 1;
                if verdict.differing.len() < LISTED {
                    verdict.differing.push((first + i, batch[i].row.job_id, what));
                }
            }
        }
        batch.clear();
    };
    verdict.tail = journal::for_each_record(&journal, |record| {
        if seen.insert(record.row.job_id) {
            verdict.records += 1;
            batch.push(record);
            if batch.len() == BATCH {
                check(&mut batch, &mut verdict);
            }
        }
        Ok(())
    })?;
    check(&mut batch, &mut verdict);
    Ok(verdict)
}

/// Records compared at a time.
const BATCH: usize = 1024;

/// The records of `batch`, expected at rows `first…` with their series after the `written`
/// entries of each group (advanced past them), against the file: each differing record's index in
/// the batch and what differs. Rows past the file's end are not compared (the verdict counts them).
fn compare(reader: &Reader, first: usize, batch: &[Record], written: &mut [usize; 4]) -> Vec<(usize, String)> {
    let start = *written;
    let expected: Vec<JobRow> = batch
        .iter()
        .map(|r| {
            let mut row = r.row.clone();
            place(&mut row, written);
            row
        })
        .collect();
    let range = first..first + batch.len();
    let read = || -> hdf5::Result<_> {
        let series =
            (0..SERIES.len()).map(|k| reader.series_in(k, start[SERIES[k].per as usize]..written[SERIES[k].per as usize])).collect::<hdf5::Result<Vec<_>>>()?;
        Ok((reader.rows_in(range.clone())?, reader.messages_in(range.clone())?, series))
    };
    let (rows, messages, series) = match read() {
        Ok(read) => read,
        Err(e) => return (0..batch.len().min(reader.row_count().unwrap_or(0).saturating_sub(first))).map(|i| (i, format!("cannot be read ({e})"))).collect(),
    };
    let mut found = Vec::new();
    for (i, (record, want)) in batch.iter().zip(&expected).enumerate().take(rows.len()) {
        let mut what: Vec<String> = differing_columns(want, &rows[i]).into_iter().map(|c| format!("`{c}`")).collect();
        if messages.get(i) != Some(&record.message) {
            what.push("its message".into());
        }
        for (k, decl) in SERIES.iter().enumerate() {
            let (offset, count) = want.outcome.span(decl.per);
            let at = offset as usize - start[decl.per as usize];
            let theirs = series[k].get(at..at + count as usize);
            if theirs.is_none_or(|t| t.iter().zip(&record.series[k]).any(|(a, b)| a.to_bits() != b.to_bits())) {
                what.push(format!("`{}`", decl.name));
            }
        }
        if !what.is_empty() {
            found.push((i, what.join(", ")));
        }
    }
    found
}
