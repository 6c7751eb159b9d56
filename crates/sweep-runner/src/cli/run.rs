//! `fibersweep run`: jobs on a rayon pool, one writer (this thread) owning the HDF5 file.

use crate::cli::speed::{self, unix_seconds, Speed};
use crate::job::{execute, JobResult, Status};
use crate::results::lock::WriterLock;
use crate::results::output;
use crate::results::provenance::RunRecord;
use crate::results::series::Record;
use crate::sweep::cost;
use crate::sweep::shard::Shard;
use crate::sweep::{costs, Slot, Sweep};
use anyhow::{Context, Result};
use fiber_core::params::Value;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::cell::RefCell;
use std::collections::BTreeSet;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Mutex};
use std::time::Instant;

/// `fibersweep run`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The sweep file (TOML; see sweeps/README.md).
    sweep: PathBuf,
    /// Results file [default: results/<sweep name>.h5].
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Run only shard I of N (0 ≤ I < N) of the jobs, into its own results file, for `fibersweep merge`; `slurm`
    /// takes I and N from the Slurm job array (SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN, SLURM_ARRAY_TASK_COUNT).
    #[arg(long, value_name = "I/N|slurm")]
    shard: Option<String>,
    /// Print the grid, the number of jobs and an estimate of the cost; run nothing.
    #[arg(long)]
    dry_run: bool,
    /// With --dry-run: measure this machine's speed again (about half a second) instead of reading the
    /// factor a dry run of this build measured in the last 15 minutes.
    #[arg(long, requires = "dry_run")]
    calibrate: bool,
    /// No progress bar and no per-job lines.
    #[arg(long)]
    quiet: bool,
    /// Start over: overwrite the results file and its journal (OUT.h5.journal). Without it, an existing output of
    /// the same sweep is resumed (only the missing jobs run), and one of another sweep is refused.
    #[arg(long)]
    force: bool,
    /// When resuming, run the jobs that failed again (by default they stay as recorded).
    #[arg(long)]
    retry_failed: bool,
    /// When resuming a sweep that changed, drop the finished jobs it no longer has (by default such
    /// a change is refused, naming them) and keep the rest.
    #[arg(long)]
    prune: bool,
}

/// The threads a command computes on: `given` (`--threads`), else the Slurm allocation's CPUs,
/// else every core.
pub fn threads(given: Option<usize>) -> Result<usize> {
    match given {
        Some(0) => anyhow::bail!("--threads 0: expected at least 1"),
        Some(n) => Ok(n),
        None => Ok(slurm_cpus()?.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))),
    }
}

/// Run (or resume) the sweep on `threads` workers, or with `--dry-run` print its plan.
pub fn run(args: Args, threads: usize) -> Result<ExitCode> {
    let sweep = Sweep::load(&args.sweep)?;
    let shard = args.shard.as_deref().map(|text| Shard::parse(text, |name| std::env::var(name).ok())).transpose()?;
    let output = args.output.clone().unwrap_or_else(|| {
        let stem = args.sweep.file_stem().map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
        match shard {
            Some(shard) => Path::new("results").join(format!("{stem}-shard-{}.h5", shard.index)),
            None => Path::new("results").join(format!("{stem}.h5")),
        }
    });
    if args.dry_run {
        let (sweep, shard_loads) = match shard {
            Some(shard) => sweep.restrict_to(shard)?,
            None => (sweep, Vec::new()),
        };
        let speed = speed::speed(args.calibrate)?;
        print_plan(&sweep, &shard_loads, threads, &speed);
        if !args.force {
            print_learnt(&sweep, &output, threads, &speed);
        }
        return Ok(ExitCode::SUCCESS);
    }
    let request = Request {
        sweep,
        sweep_file: args.sweep.display().to_string(),
        inputs: vec![args.sweep.clone()],
        output,
        threads,
        shard,
        options: output::Options { force: args.force, retry_failed: args.retry_failed, prune: args.prune },
        command: command_line(),
    };
    watch_signals();
    let bar = RefCell::new(None::<ProgressBar>);
    let log_lines = !args.quiet && !std::io::stderr().is_terminal();
    let progress = |p: &Progress| {
        let mut bar = bar.borrow_mut();
        let bar = bar.get_or_insert_with(|| progress_bar(p.total as u64, args.quiet));
        let eta = p.eta.map_or("ETA unknown yet".to_string(), |s| format!("ETA {}", duration(s)));
        bar.set_message(format!("{} running, {} failed, {} unconverged, {eta}", p.running, p.failed, p.unconverged));
        bar.set_position(p.written as u64);
        if log_lines && p.written > 0 {
            eprintln!("progress: {}/{} jobs written, {eta}", p.written, p.total);
        }
    };
    let each = |result: &JobResult| {
        if log_lines {
            eprintln!("{}", job_line(result));
        }
    };
    let hooks = Hooks { stop: &interrupted, progress: &progress, each: &each, notes: !args.quiet };
    let ran = run_sweep(&request, &hooks);
    if let Some(bar) = bar.borrow().as_ref() {
        bar.finish_and_clear();
    }
    match ran? {
        Ran::Interrupted { done, jobs } => {
            eprintln!("interrupted: {done} of {jobs} jobs are done and in {}; running the same command again resumes", request.output.display());
            std::process::exit(130);
        }
        Ran::Completed { total, failed, unconverged, seconds } => {
            if !args.quiet {
                eprintln!(
                    "{total} jobs in {seconds:.1} s: {} ok, {unconverged} unconverged, {failed} failed; results in {}",
                    total - failed - unconverged,
                    request.output.display()
                );
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// A sweep to run into a results file: what `fibersweep run` and the Python extension's `run` give.
pub struct Request {
    /// The sweep, read.
    pub sweep: Sweep,
    /// Its file's name as the results file records it.
    pub sweep_file: String,
    /// Files the output must not be (the sweep file).
    pub inputs: Vec<PathBuf>,
    /// The results file.
    pub output: PathBuf,
    /// Worker threads.
    pub threads: usize,
    /// The shard to run, if one.
    pub shard: Option<Shard>,
    /// Start over, retry the failed, prune what the sweep no longer has.
    pub options: output::Options,
    /// Who asks, as the lock and the provenance record it.
    pub command: String,
}

/// How far a run has got, as [`Hooks::progress`] is told after each batch is written.
pub struct Progress {
    /// Jobs written by this run.
    pub written: usize,
    /// Jobs this run has to do.
    pub total: usize,
    /// Of those written, failed.
    pub failed: usize,
    /// Of those written, unconverged.
    pub unconverged: usize,
    /// Jobs in flight.
    pub running: usize,
    /// Seconds to the end, learnt from the jobs written so far: the time they took (their own
    /// and their checks' wall times) against their estimated cost, applied to the estimated cost
    /// of the jobs not yet written, over the threads (jobs/second would mislead: the longest run
    /// first). None before the first job is written.
    pub eta: Option<f64>,
}

/// What the caller of [`run_sweep`] is asked and told as it goes.
pub struct Hooks<'a> {
    /// Asked between results (every 100 ms at most): stop now. The jobs in flight are cancelled
    /// after their step in progress; every job written stays, and a rerun resumes.
    pub stop: &'a dyn Fn() -> bool,
    /// Told after each batch of results is written.
    pub progress: &'a dyn Fn(&Progress),
    /// Told each result as it is written.
    pub each: &'a dyn Fn(&JobResult),
    /// Print the output's notes (a resume's, a lock taken over) to stderr.
    pub notes: bool,
}

/// How a run ended.
pub enum Ran {
    /// Every pending job ran.
    Completed {
        /// How many.
        total: usize,
        /// Of them, failed.
        failed: usize,
        /// Of them, unconverged.
        unconverged: usize,
        /// In how long, seconds.
        seconds: f64,
    },
    /// [`Hooks::stop`] said stop.
    Interrupted {
        /// Jobs in the file.
        done: usize,
        /// Of the sweep's.
        jobs: usize,
    },
}

/// Run (or resume) a sweep into its results file: jobs on a rayon pool of `threads`, this thread
/// the one writer, every result in the journal before the next is taken.
pub fn run_sweep(request: &Request, hooks: &Hooks) -> Result<Ran> {
    let Request { sweep, sweep_file, inputs, output, threads, shard, options, command } = request;
    if let Some(job) = sweep.heaviest.map(|slot| sweep.job(&slot)) {
        let label = if job.label.is_empty() { String::new() } else { format!(" ({})", job.label) };
        crate::cli::resources::check_memory(&job.run, &format!("{sweep_file}: job {}{label}: ", job.id))?;
    }
    let output = &output::resolve(output)?;
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the directory", dir.display()))?;
    }
    output::refuse_inputs(output, &inputs.iter().map(PathBuf::as_path).collect::<Vec<_>>())?;
    let (mut lock, takeover) = WriterLock::acquire(output, command)?;
    if let Some(message) = takeover {
        eprintln!("{message}");
    }
    let mut beat = || lock.beat_when_due(Vec::new);
    let mut opened = match output::open(output, sweep.clone(), *shard, sweep_file, *options, RunRecord::this(command.clone(), *threads), &mut beat)? {
        output::Opened::Writing(opened) => *opened,
        output::Opened::Complete(note) => {
            if hooks.notes {
                eprintln!("{note}");
            }
            return Ok(Ran::Completed { total: 0, failed: 0, unconverged: 0, seconds: 0.0 });
        }
    };
    let (sweep, done, run_index) = (opened.sweep.clone(), opened.done.clone(), opened.run_index());
    let pending: Vec<Slot> = sweep.jobs.iter().filter(|j| !done.contains(&j.id)).copied().collect();
    if let Some(note) = opened.note.as_ref().filter(|_| hooks.notes) {
        eprintln!("{note}");
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(*threads).build()?;
    let total = pending.len();
    let running = Mutex::new(BTreeSet::new());
    let abort = AtomicBool::new(false);
    let (mut failed, mut unconverged, mut written, mut interrupted) = (0usize, 0usize, 0usize, false);
    // Each pending job's estimated cost, and how much of it is written: what the ETA learns from.
    let estimated: std::collections::HashMap<u64, f64> = pending.iter().map(|s| (s.id, s.seconds)).collect();
    let (total_cost, mut written_cost, mut written_seconds) = (estimated.values().sum::<f64>(), 0.0, 0.0);
    let started = Instant::now();
    // Bounded: when the writer lags (tiny jobs, a slow disk) the workers wait rather than queue
    // results without end (a 10⁶-job sweep of tiny jobs peaked at 1 GB with an unbounded queue).
    let (tx, rx) = mpsc::sync_channel::<JobResult>(2 * MAX_BATCH);
    let write_error = std::thread::scope(|scope| {
        let (abort, running, sweep, pending) = (&abort, &running, &sweep, &pending);
        scope.spawn(move || {
            // Longest jobs first, each worker taking the next one when it is free: the sweep does
            // not end with one thread still on a long job the others could have shared.
            let order = cost::longest_first(&costs(pending));
            let next = AtomicUsize::new(0);
            pool.broadcast(|_| {
                while let Some(&i) = order.get(next.fetch_add(1, Ordering::Relaxed)) {
                    if abort.load(Ordering::Relaxed) {
                        break;
                    }
                    in_flight(running).insert(pending[i].id);
                    let result = execute(sweep, sweep.job(&pending[i]), Some(abort));
                    in_flight(running).remove(&pending[i].id);
                    // The writer hangs up after a write error or a stop; then `abort` is set.
                    let _ = tx.send(result);
                }
            });
        });
        // The writer: every result is on disk before the next one is taken. It asks whether to
        // stop between results: then the pool stops taking jobs and cancels those in flight,
        // whose results are not written (the journal holds every one reported before).
        (hooks.progress)(&Progress { written, total, failed, unconverged, running: 0, eta: None });
        loop {
            if (hooks.stop)() {
                abort.store(true, Ordering::Relaxed);
                interrupted = true;
                return None;
            }
            lock.beat_when_due(|| in_flight(running).iter().copied().collect());
            let first = match rx.recv_timeout(std::time::Duration::from_millis(100)) {
                Ok(result) => result,
                Err(mpsc::RecvTimeoutError::Timeout) => continue,
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            };
            // Every result waiting now is written at once: one fsync for a batch of short jobs.
            let results: Vec<JobResult> = std::iter::once(first).chain(rx.try_iter().take(MAX_BATCH - 1)).collect();
            let finished_at = unix_seconds();
            let records: Vec<Record> = results.iter().map(|r| Record::of(r).written_by(run_index, finished_at)).collect();
            // On disk in the journal before anything else: then the jobs count as done.
            if let Err(e) = opened.journal.extend(&records).and_then(|_| opened.writer.append_all(&records)) {
                abort.store(true, Ordering::Relaxed);
                return Some(e);
            }
            written += results.len();
            written_cost += results.iter().map(|r| estimated.get(&r.job.id).copied().unwrap_or(0.0)).sum::<f64>();
            written_seconds += results.iter().map(|r| r.wall_time + r.check.as_ref().map_or(0.0, |c| c.2)).sum::<f64>();
            for result in &results {
                match result.status {
                    Status::Failed => failed += 1,
                    Status::Unconverged => unconverged += 1,
                    Status::Ok => {}
                }
                (hooks.each)(result);
            }
            let eta = (written_cost > 0.0).then(|| written_seconds / written_cost * (total_cost - written_cost).max(0.0) / *threads as f64);
            (hooks.progress)(&Progress { written, total, failed, unconverged, running: in_flight(running).len(), eta });
        }
        opened.finish().err()
    });
    if let Some(e) = write_error {
        return Err(e.context("the sweep stopped; every job finished before this error is in the journal, and running the same command again resumes"));
    }
    if interrupted {
        lock.release();
        return Ok(Ran::Interrupted { done: done.len() + written, jobs: sweep.jobs.len() });
    }
    Ok(Ran::Completed { total, failed, unconverged, seconds: started.elapsed().as_secs_f64() })
}

/// Most results written in one batch (one journal fsync, one HDF5 append).
const MAX_BATCH: usize = 256;

/// The jobs running now (a worker that panicked outside a job cannot poison the bookkeeping).
fn in_flight(running: &Mutex<BTreeSet<u64>>) -> std::sync::MutexGuard<'_, BTreeSet<u64>> {
    running.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The command line, as the lock and the results file record it.
pub fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

/// The CPUs Slurm gave this task, when it says.
fn slurm_cpus() -> Result<Option<usize>> {
    match std::env::var("SLURM_CPUS_PER_TASK") {
        Err(_) => Ok(None),
        Ok(v) => v.trim().parse().map(Some).map_err(|_| anyhow::anyhow!("SLURM_CPUS_PER_TASK = {v:?}: expected a number of CPUs (or pass --threads)")),
    }
}

/// Set by SIGINT, SIGTERM and SIGHUP (see [`watch_signals`]).
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
}

/// From now on, SIGINT, SIGTERM and SIGHUP ask the sweep to stop after the write in progress.
fn watch_signals() {
    extern "C" fn note(_: libc::c_int) {
        INTERRUPTED.store(true, Ordering::Relaxed);
    }
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, note as *const () as libc::sighandler_t);
        libc::signal(libc::SIGTERM, note as *const () as libc::sighandler_t);
        // A closed terminal (an ssh session that dropped) stops the sweep as cleanly.
        libc::signal(libc::SIGHUP, note as *const () as libc::sighandler_t);
    }
}

fn progress_bar(total: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    // The ETA is ours, in the message: from the jobs' estimated costs, not indicatif's jobs/second.
    let style = ProgressStyle::with_template("{bar:40} {pos}/{len} jobs, {msg}").unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

fn job_line(result: &JobResult) -> String {
    let status = match result.status {
        Status::Ok => "ok",
        Status::Failed => "FAILED",
        Status::Unconverged => "unconverged",
    };
    let drift = match (result.status, result.drift) {
        (Status::Failed, _) | (_, None) => String::new(),
        (_, Some(d)) => format!(" {} ({:+.3}°/rotation)", d.arrow.symbol(), d.rate),
    };
    let why = if result.message.is_empty() { String::new() } else { format!(": {}", result.message) };
    format!("job {} ({}): {status}{drift}, {:.2} s{why}", result.job.id, result.job.label, result.wall_time)
}

/// Steps beyond which a job's estimate is flagged: 10¹² steps are months of one core at N = 5.
const ABSURD_STEPS: f64 = 1e12;

/// The plan of a sweep; `shard_loads`: every shard's estimate, when `sweep` is one shard of it;
/// the estimate in this machine's CPU seconds (`speed`).
fn print_plan(sweep: &Sweep, shard_loads: &[f64], threads: usize, speed: &Speed) {
    println!("axes (job ids run over them in this order, the last fastest):");
    for axis in &sweep.axes {
        println!("  {} = [{}]", axis.key, axis.values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "));
    }
    println!("jobs: {}", sweep.jobs.len());
    if let Some(shard) = sweep.shard {
        let mean = shard_loads.iter().sum::<f64>() / shard_loads.len() as f64;
        let largest = shard_loads.iter().cloned().fold(0.0, f64::max);
        println!(
            "shard {shard}: {} of {} jobs; the {} shards' estimates: largest {} CPU-s, {:.3}× the mean",
            sweep.jobs.len(),
            sweep.total_jobs,
            shard.count,
            figure(largest * speed.factor, 0),
            largest / mean
        );
    }
    let cpu = speed.factor * sweep.jobs.iter().map(|j| j.seconds).sum::<f64>();
    // A step or a run length far off the scale of any study makes an estimate no sweep can meet.
    let absurd: Vec<&Slot> = sweep.jobs.iter().filter(|j| j.steps > ABSURD_STEPS).collect();
    for job in absurd.iter().take(5).map(|slot| sweep.job(slot)) {
        println!(
            "job {} ({}): about {:.1e} steps (dt = {}, periods = {}): absurd, check `dt` and `periods`",
            job.id,
            job.label,
            cost::estimated_steps(&job.run),
            Value::Number(job.run.dt),
            Value::Number(job.run.periods)
        );
    }
    if absurd.len() > 5 {
        println!("... and {} more jobs like these", absurd.len() - 5);
    }
    let how = match speed.fresh {
        true => "measured now".to_string(),
        false => format!("measured {} min ago", figure((unix_seconds() - speed.measured_at) / 60.0, 0)),
    };
    let cache = speed::cache_path().map_or("no cache".into(), |p| p.display().to_string());
    println!("machine speed: {:.2} CPU-s per second of the cost model ({how}; {cache}; --calibrate measures again)", speed.factor);
    println!(
        "estimated cost (from the parameters and the machine's speed{}): {} CPU-s, about {} on {threads} threads",
        if sweep.converge { ", converged outcomes: each job also runs one refinement finer" } else { "" },
        figure(cpu, if cpu < 100.0 { 1 } else { 0 }),
        duration(cpu / threads as f64)
    );
}

/// For an output that already holds some of the sweep's jobs (a resume, a sweep that grew): the
/// estimate of the jobs still to run, corrected by what the finished ones took against their own
/// estimates (their and their checks' wall times), as the ETA of a run learns it. The estimates
/// are on this machine's `speed`, as the plan printed them.
fn print_learnt(sweep: &Sweep, output: &Path, threads: usize, speed: &Speed) {
    // The rows alone (not the series): what each finished job took.
    let Ok(rows) = crate::results::reader::Reader::open(output).and_then(|r| r.rows()) else { return };
    let took: std::collections::HashMap<u64, f64> = rows.iter().map(|r| (r.job_id, r.outcome.seconds())).collect();
    let (mut spent, mut expected, mut left, mut left_jobs) = (0.0, 0.0, 0.0, 0);
    for slot in &sweep.jobs {
        match took.get(&slot.id) {
            Some(seconds) => (spent, expected) = (spent + seconds, expected + slot.seconds * speed.factor),
            None => (left, left_jobs) = (left + slot.seconds * speed.factor, left_jobs + 1),
        }
    }
    if expected <= 0.0 {
        return;
    }
    let factor = spent / expected;
    println!(
        "{}: {} finished jobs took {factor:.2}× their estimate: the {left_jobs} left, about {} CPU-s, {} on {threads} threads",
        output.display(),
        took.len(),
        figure(left * factor, 1),
        duration(left * factor / threads as f64)
    );
}

/// A span of `seconds` as a person reads it: `14.7 s`, `3 min 20 s`, `2 h 05 min`, `17 d 4 h`
/// (what a batch log's ETA and the dry run's estimate say).
fn duration(seconds: f64) -> String {
    if !seconds.is_finite() {
        return "an unknown time".into();
    }
    let whole = seconds.round() as u64;
    match seconds {
        s if s < 59.95 => format!("{:.1} s", s.max(0.0)),
        _ if whole < 3600 => format!("{} min {:02} s", whole / 60, whole % 60),
        _ if whole < 86_400 => format!("{} h {:02} min", whole / 3600, whole % 3600 / 60),
        _ => format!("{} d {} h", whole / 86_400, whole % 86_400 / 3600),
    }
}

/// A figure with `decimals`, in e-notation once it is too large to read in full.
fn figure(x: f64, decimals: usize) -> String {
    if x.abs() < 1e9 {
        format!("{x:.decimals$}")
    } else {
        format!("{x:.2e}")
    }
}

#[cfg(test)]
mod tests {
    use super::duration;

    #[test]
    fn a_duration_reads_as_a_person_says_it() {
        assert_eq!(duration(14.6551341912), "14.7 s");
        assert_eq!(duration(5.062941556015528e-15), "0.0 s");
        assert_eq!(duration(200.4), "3 min 20 s");
        assert_eq!(duration(7500.0), "2 h 05 min");
        assert_eq!(duration(413306.3 * 60.0), "287 d 0 h");
        assert_eq!(duration(f64::NAN), "an unknown time");
    }
}
