//! A sweep's estimated cost against what its results file measured: the calibration of
//! `sweep/cost.rs` and the table of docs/sweeps.md.
//!
//! `cargo run --release -p sweep-runner --example cost_table -- SWEEP.toml RESULTS.h5 [JOBS.csv]`
//!
//! Prints one line per kind of job (integrator, solver, hydrodynamics, N, the twin): the
//! estimated and measured steps and seconds (the job's and its check's wall times) and their
//! ratios, the measured seconds per solve, then the sweep's totals; with JOBS.csv, every job's.
//! The estimates are the reference machine's (no speed factor), as the shards see them.

use anyhow::{bail, Result};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use sweep_runner::results::reader::Reader;
use sweep_runner::sweep::Sweep;

#[derive(Default)]
struct Sums {
    jobs: usize,
    estimated_seconds: f64,
    seconds: f64,
    estimated_steps: f64,
    steps: f64,
    solves: f64,
    run_seconds: f64,
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        bail!("usage: cost_table SWEEP.toml RESULTS.h5 [JOBS.csv]");
    }
    let sweep = Sweep::load(&PathBuf::from(&args[0]))?;
    let rows = Reader::open(&PathBuf::from(&args[1]))?.rows()?;
    let mut csv = args.get(2).map(std::fs::File::create).transpose()?.map(std::io::BufWriter::new);
    if let Some(csv) = csv.as_mut() {
        writeln!(csv, "job_id,kind,k_bend,c0,estimated_steps,steps,estimated_seconds,seconds,solves")?;
    }
    let slots: std::collections::HashMap<u64, _> = sweep.jobs.iter().map(|s| (s.id, *s)).collect();
    let mut kinds: BTreeMap<String, Sums> = BTreeMap::new();
    for row in rows.iter().filter(|r| r.outcome.solves > 0) {
        let Some(slot) = slots.get(&row.job_id) else { continue };
        let run = sweep.job(slot).run;
        let o = &row.outcome;
        let seconds = o.seconds();
        let kind = format!(
            "{:?} {:?} {:?} N={}{}{}",
            run.integrator,
            run.solver,
            run.hydrodynamics,
            run.fiber.n_beads,
            if run.lyapunov > 0.0 { " +twin" } else { "" },
            if sweep.converge { " +check" } else { "" }
        );
        if let Some(csv) = csv.as_mut() {
            writeln!(
                csv,
                "{},{kind},{},{},{},{},{},{seconds},{}",
                row.job_id,
                row.number("k_bend"),
                row.number("c0"),
                slot.steps,
                o.steps,
                slot.seconds,
                o.solves
            )?;
        }
        let sums = kinds.entry(kind).or_default();
        sums.jobs += 1;
        sums.estimated_seconds += slot.seconds;
        sums.seconds += seconds;
        sums.estimated_steps += slot.steps;
        sums.steps += o.steps as f64;
        sums.solves += o.solves as f64;
        sums.run_seconds += o.wall_time;
    }
    println!("{:<44} {:>5} {:>10} {:>10} {:>6} {:>9} {:>9} {:>6} {:>9}", "kind", "jobs", "est steps", "steps", "ratio", "est s", "s", "ratio", "µs/solve");
    let mut total = Sums::default();
    for (kind, s) in &kinds {
        println!(
            "{kind:<44} {:>5} {:>10.0} {:>10.0} {:>6.2} {:>9.1} {:>9.1} {:>6.2} {:>9.2}",
            s.jobs,
            s.estimated_steps,
            s.steps,
            s.estimated_steps / s.steps,
            s.estimated_seconds,
            s.seconds,
            s.estimated_seconds / s.seconds,
            1e6 * s.run_seconds / s.solves
        );
        total.jobs += s.jobs;
        total.estimated_seconds += s.estimated_seconds;
        total.seconds += s.seconds;
    }
    println!(
        "total: {} jobs, estimated {:.1} s, measured {:.1} s (the jobs' and checks' wall times), estimate/measured {:.2}",
        total.jobs,
        total.estimated_seconds,
        total.seconds,
        total.estimated_seconds / total.seconds
    );
    Ok(())
}
