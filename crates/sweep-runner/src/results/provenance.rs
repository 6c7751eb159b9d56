//! Where a results file came from: one [`RunRecord`] per command that wrote it (the first run,
//! every resume, a merge), stored as JSON in `/runs` and in the journal, and referenced by each
//! job's `run_index`. A merged file keeps every shard's records, each naming its shard's file.

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::time::SystemTime;

/// One command that wrote to a results file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The command line.
    pub command: String,
    /// The host it ran on.
    pub host: String,
    /// Its process id there.
    pub pid: u32,
    /// Worker threads.
    pub threads: usize,
    /// fibersweep's version.
    pub version: String,
    /// The commit it was built from ("unknown" outside a git checkout).
    pub commit: String,
    /// Whether the checkout's tracked files differed from that commit: "clean", "dirty", "unknown".
    pub tree: String,
    /// When it started (RFC 3339, UTC).
    pub started: String,
    /// When it ended, if it did (an interrupted run has none).
    pub finished: Option<String>,
    /// In a merged file: the shard's results file this record came from.
    pub source: Option<String>,
}

/// Now, as records write it.
pub fn now() -> String {
    humantime::format_rfc3339_seconds(SystemTime::now()).to_string()
}

impl RunRecord {
    /// The record of this process, starting now.
    pub fn this(command: String, threads: usize) -> RunRecord {
        RunRecord {
            command,
            host: super::lock::host_name(),
            pid: std::process::id(),
            threads,
            version: env!("CARGO_PKG_VERSION").into(),
            commit: env!("FIBERSWEEP_COMMIT").into(),
            tree: env!("FIBERSWEEP_TREE").into(),
            started: now(),
            finished: None,
            source: None,
        }
    }

    /// Whether `other` is a later state of the same run (the same process, from the same start).
    pub fn same_run(&self, other: &RunRecord) -> bool {
        (&self.host, self.pid, &self.started, &self.source) == (&other.host, other.pid, &other.started, &other.source)
    }

    /// As stored.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a record of strings and numbers serialises")
    }

    /// From what was stored.
    pub fn from_json(text: &str) -> Result<RunRecord> {
        serde_json::from_str(text).with_context(|| format!("not a run record: {text}"))
    }

    /// One line for `fibersweep status`.
    pub fn describe(&self) -> String {
        let commit = &self.commit[..self.commit.len().min(12)];
        let source = self.source.as_ref().map_or(String::new(), |s| format!(" (from {s})"));
        format!(
            "{} to {} on {} (pid {}, {} threads), fibersweep {} at {commit} ({}): {}{source}",
            self.started,
            self.finished.as_deref().unwrap_or("(did not finish)"),
            self.host,
            self.pid,
            self.threads,
            self.version,
            self.tree,
            self.command
        )
    }
}

/// Records as the journal replays them: a later state of a run replaces its earlier one.
pub fn fold(records: impl IntoIterator<Item = RunRecord>) -> Vec<RunRecord> {
    let mut runs: Vec<RunRecord> = Vec::new();
    for r in records {
        match runs.iter_mut().find(|old| old.same_run(&r)) {
            Some(old) => *old = r,
            None => runs.push(r),
        }
    }
    runs
}
