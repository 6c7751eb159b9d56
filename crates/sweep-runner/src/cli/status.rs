//! `fibersweep status OUT.h5`: how far a sweep has got, from its journal (readable while the sweep
//! runs), and whether its results file is complete.

use crate::job::Status;
use crate::results::journal;
use crate::results::lock;
use crate::results::reader::Reader;
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::process::ExitCode;

/// `fibersweep status`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// A results file written by `fibersweep run` (its journal, OUT.h5.journal, beside it).
    results: PathBuf,
}

/// Print how far the sweep has got.
pub fn run(mut args: Args) -> Result<ExitCode> {
    // A link to a results file: its journal and lock are beside the file it names, as `run` writes them.
    args.results = crate::results::output::resolve(&args.results)?;
    if !args.results.exists() && !journal::path_for(&args.results).exists() {
        anyhow::bail!("{}: no such results file (nor its journal): expected the -o of a `fibersweep run`", args.results.display());
    }
    let journal::Summary { header, runs, counts, tail } = journal::summary(&journal::path_for(&args.results))?;
    let [ok, failed, unconverged] = [Status::Ok, Status::Failed, Status::Unconverged].map(|s| counts[s as usize]);
    let done = ok + failed + unconverged;
    let job_count = header.description.iter().find_map(|l| l.strip_prefix("jobs = ")).and_then(|n| n.parse::<usize>().ok());
    println!("{}: sweep {}", args.results.display(), header.identity);
    let total = job_count.map_or("?".to_string(), |n| n.to_string());
    println!(
        "jobs: {total}; done {} (ok {ok}, failed {failed}, unconverged {unconverged}); missing {}",
        done,
        job_count.map_or("?".into(), |n| n.saturating_sub(done).to_string())
    );
    if header.history.len() > 1 {
        println!("grown: version {} of the sweep (the results file's sweep_history keeps the earlier ones)", header.history.len());
    }
    if let Some(note) = tail.describe() {
        println!("{note}");
    }
    for (i, run) in runs.iter().enumerate() {
        println!("run {i}: {}", run.describe());
    }
    match lock::read(&args.results) {
        Some(h) if h.alive() => {
            let jobs = h.in_flight.iter().map(u64::to_string).collect::<Vec<_>>().join(", ");
            println!("running: {}; in flight: {}", h.describe(), if jobs.is_empty() { "none".into() } else { format!("jobs {jobs}") });
        }
        Some(h) => println!("not running: the lock of {} was left behind (the next run takes it over)", h.describe()),
        None => println!("not running"),
    }
    // The results file is rebuilt from the journal on resume; say whether it holds every job now.
    let rows = Reader::open(&args.results)
        .and_then(|r| r.row_count())
        .with_context(|| format!("{}: cannot read as a fibersweep results file", args.results.display()));
    match (rows, job_count) {
        (Ok(rows), Some(n)) if rows == n => println!("complete: {} holds all {n} jobs", args.results.display()),
        (Ok(rows), _) => println!("incomplete: {} holds {rows} jobs; running the sweep again resumes it", args.results.display()),
        (Err(e), _) => println!("the results file cannot be read ({e:#}); running the sweep again rebuilds it from the journal"),
    }
    Ok(ExitCode::SUCCESS)
}
