//! `fibersweep verify OUT.h5`: the results file checked against its journal, the record of what
//! was computed, row by row; every row that differs named. Exit 0 when they agree, 1 when not.

use crate::results::journal;
use crate::results::verify::verify;
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;

/// `fibersweep verify`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// A results file written by `fibersweep run` or `merge` (its journal, OUT.h5.journal, beside it).
    results: PathBuf,
}

/// Print whether the results file agrees with its journal, and what differs.
pub fn run(mut args: Args) -> Result<ExitCode> {
    // A link to a results file: its journal is beside the file it names, as `run` writes it.
    args.results = crate::results::output::resolve(&args.results)?;
    let journal = journal::path_for(&args.results);
    if !journal.exists() {
        anyhow::bail!(
            "{}: no journal ({}) to check it against: expected a results file written by `fibersweep run` or `merge`",
            args.results.display(),
            journal.display()
        );
    }
    let verdict = verify(&args.results)?;
    println!("{}: {}", args.results.display(), verdict.describe());
    if let Some(note) = verdict.tail.describe() {
        println!("{note}");
    }
    if verdict.agrees() {
        return Ok(ExitCode::SUCCESS);
    }
    let command = journal::index(&journal).ok().and_then(|i| i.runs.into_iter().rev().find(|r| r.command.contains(" run ")).map(|r| r.command));
    println!(
        "running the sweep again ({}) rebuilds the file from the journal, without running a finished job again",
        command.map_or("`fibersweep run SWEEP -o OUT.h5`".to_string(), |c| format!("`{c}`"))
    );
    Ok(ExitCode::from(1))
}
