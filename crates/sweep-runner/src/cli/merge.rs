//! `fibersweep merge OUT.h5 SHARD.h5...`: the shards of one sweep (`fibersweep run --shard`) into
//! the results file a single machine would have written: every job once, in job-id order, each
//! row and series as its shard computed it. Shards of another sweep, duplicate jobs and (unless
//! `--partial`) missing ones are refused by name. The merged file keeps every shard's runs (each
//! naming its shard's file) and its own. It gets a journal like any sweep's,
//! so `fibersweep status` reads it and `fibersweep run` on it runs only what a partial merge lacks.

use crate::results::journal;
use crate::results::lock::WriterLock;
use crate::results::output;
use crate::results::provenance::RunRecord;
use crate::results::reader::Contents;
use crate::results::series::Record;
use crate::sweep::Sweep;
use anyhow::{bail, Result};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `fibersweep merge`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The merged results file to write.
    output: PathBuf,
    /// The shards' results files (`fibersweep run --shard`), or any results files of the same sweep.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// Merge the jobs that are there and list the missing ones, instead of refusing.
    #[arg(long)]
    partial: bool,
    /// Overwrite an existing output (and its journal).
    #[arg(long)]
    force: bool,
}

/// Merge the shards and say what was merged and what is missing.
pub fn run(args: Args) -> Result<ExitCode> {
    let merged = merge(&args.output, &args.shards, args.partial, args.force)?;
    println!("{}: {} of {} jobs from {} files", args.output.display(), merged.jobs, merged.total, args.shards.len());
    if !merged.missing.is_empty() {
        let m = &merged.missing;
        println!("missing {} jobs (ids {}); `fibersweep run {} -o {}` runs just those", m.len(), ranges(m), merged.sweep_file, args.output.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// What a merge wrote.
pub struct Merged {
    /// Jobs in the merged file.
    pub jobs: usize,
    /// Jobs of the whole sweep.
    pub total: usize,
    /// Ids of the jobs no shard had.
    pub missing: Vec<u64>,
    /// The sweep file the shards were run from.
    pub sweep_file: String,
}

/// Merge the results files `shards` into `output` (see the module notes).
pub fn merge(output: &Path, shards: &[PathBuf], partial: bool, force: bool) -> Result<Merged> {
    let output = &output::resolve(output)?;
    output::refuse_inputs(output, &shards.iter().map(PathBuf::as_path).collect::<Vec<_>>())?;
    let (_lock, takeover) = WriterLock::acquire(output, &crate::cli::run::command_line())?;
    if let Some(message) = takeover {
        eprintln!("{message}");
    }
    if !force && (output.exists() || journal::path_for(output).exists()) {
        bail!("{}: exists; choose another output, or pass --force to overwrite it", output.display());
    }
    let mut first: Option<(&Path, Contents)> = None;
    let mut by_id: BTreeMap<u64, (Record, &Path)> = BTreeMap::new();
    let mut duplicates = Vec::new();
    // Every shard's runs, each naming its shard; its jobs' run_index moved along with them.
    let mut runs: Vec<RunRecord> = Vec::new();
    for path in shards {
        let mut contents = Contents::read(path)?;
        let offset = runs.len() as u32;
        runs.extend(contents.runs.drain(..).map(|r| RunRecord { source: r.source.clone().or_else(|| Some(path.display().to_string())), ..r }));
        if let Some((first_path, first)) = &first {
            if contents.sweep_id != first.sweep_id {
                bail!(
                    "{}: holds sweep {}, not sweep {} of {}: only shards of one sweep merge",
                    path.display(),
                    contents.sweep_id,
                    first.sweep_id,
                    first_path.display()
                );
            }
        }
        for mut record in std::mem::take(&mut contents.records) {
            record.row.outcome.run_index += offset;
            let id = record.row.job_id;
            if let Some((_, other)) = by_id.insert(id, (record, path)) {
                duplicates.push(format!("job {id} is in {} and {}", other.display(), path.display()));
            }
        }
        first.get_or_insert((path, contents));
    }
    let Some((first_path, first)) = first else { bail!("no shards given") };
    if !duplicates.is_empty() {
        bail!("{} duplicate jobs: {}{}", duplicates.len(), duplicates[..duplicates.len().min(10)].join("; "), if duplicates.len() > 10 { "; ..." } else { "" });
    }
    // The sweep as the shards ran it: the merged file is written as a single run of it would be.
    let sweep = Sweep::parse(&first.sweep_toml, &first.sweep_file)?.grown_from(&first.history)?;
    if sweep.identity() != first.sweep_id {
        bail!(
            "{}: sweep {} resolves to sweep {} with this fibersweep (another version's defaults): merge with the fibersweep that ran the shards",
            first_path.display(),
            first.sweep_id,
            sweep.identity()
        );
    }
    let ids: BTreeSet<u64> = sweep.jobs.iter().map(|j| j.id).collect();
    if let Some((id, (_, path))) = by_id.iter().find(|(id, _)| !ids.contains(id)) {
        bail!("{}: job {id} is not a job of its sweep ({} jobs)", path.display(), sweep.total_jobs);
    }
    let missing: Vec<u64> = ids.iter().copied().filter(|id| !by_id.contains_key(id)).collect();
    if !missing.is_empty() && !partial {
        bail!(
            "{} of {} jobs are missing (ids {}): merge once their shards are done (resubmit a shard that died: it resumes), or pass --partial",
            missing.len(),
            sweep.total_jobs,
            ranges(&missing)
        );
    }
    let records: Vec<Record> = by_id.into_values().map(|(record, _)| record).collect();
    let total = sweep.total_jobs;
    runs.push(RunRecord::this(crate::cli::run::command_line(), 1));
    output::create(output, sweep, &first.sweep_file, &records, runs)?.finish()?;
    Ok(Merged { jobs: records.len(), total, missing, sweep_file: first.sweep_file })
}

/// Sorted ids as ranges: 0–3, 7, 9–12.
pub fn ranges(ids: &[u64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < ids.len() {
        let mut j = i;
        while j + 1 < ids.len() && ids[j + 1] == ids[j] + 1 {
            j += 1;
        }
        out.push(if i == j { ids[i].to_string() } else { format!("{}–{}", ids[i], ids[j]) });
        i = j + 1;
    }
    out.join(", ")
}

#[cfg(test)]
mod tests {
    #[test]
    fn ids_read_as_ranges() {
        assert_eq!(super::ranges(&[0, 1, 2, 3, 7, 9, 10]), "0–3, 7, 9–10");
        assert_eq!(super::ranges(&[5]), "5");
    }
}
