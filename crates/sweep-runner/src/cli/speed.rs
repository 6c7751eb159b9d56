//! The machine's speed against the cost model's reference machine: one factor, the CPU time of a
//! few short calibration runs over what their solves cost there ([`cost::seconds_per_solve`]),
//! that turns a sweep's estimate into this machine's CPU seconds. The dry run measures it (0.3 s)
//! or reads it from a cache written in the last 15 minutes by the same build; the shards' balance
//! and the order of jobs never see it.

use crate::sweep::{cost, Sweep};
use anyhow::Result;
use fiber_core::{simulate, Recording, Snapshots};
use std::path::PathBuf;

/// The calibration: one short run of each kind the model prices separately — bdf on the chain,
/// ROS34PW2 on the dense LU, bs32 on the chain, interacting beads — about 0.15 s together here.
const CALIBRATION: [&str; 4] = [
    "[fixed]\nk_bend = 10\nc0 = 0.5\nperiods = 2\nsolver = \"chain\"\n",
    "[fixed]\nn_beads = 20\nk_bend = 30\nc0 = 0.2\nperiods = 1\nintegrator = \"ros34pw2\"\ntol = 1e-6\n",
    "[fixed]\nn_beads = 30\nk_bend = 30\nc0 = 0.5\nperiods = 1\nintegrator = \"bs32\"\nsolver = \"chain\"\n",
    "[fixed]\nk_bend = 30\nc0 = 0.5\nperiods = 1\nhydrodynamics = \"rpy\"\n",
];

/// How long a measured factor is kept: a shared machine's speed drifts, here by 1.4× within
/// minutes when busy and 2× within a night.
const CACHE_SECONDS: f64 = 900.0;

/// A measured speed and where it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Speed {
    /// This machine's CPU seconds per estimated second.
    pub factor: f64,
    /// When it was measured (Unix seconds).
    pub measured_at: f64,
    /// Whether it was measured now (else read from the cache).
    pub fresh: bool,
}

/// The cached factor if this build measured one in the last 15 minutes, else a new measurement
/// (cached).
pub fn speed(recalibrate: bool) -> Result<Speed> {
    let now = unix_seconds();
    if !recalibrate {
        if let Some(cached) = read_cache().filter(|s| (0.0..CACHE_SECONDS).contains(&(now - s.measured_at))) {
            return Ok(cached);
        }
    }
    let speed = Speed { factor: measure()?, measured_at: now, fresh: true };
    write_cache(&speed);
    Ok(speed)
}

/// The calibration runs' CPU time (this thread's) over what their solves cost on the reference
/// machine ([`cost::seconds_per_solve`]): the speed of a solve, apart from how many solves the
/// model expects. The faster of two passes (the first warms the caches and the allocator).
pub fn measure() -> Result<f64> {
    let runs =
        CALIBRATION.iter().map(|text| Sweep::parse(text, "the speed calibration").map(|sweep| sweep.job(&sweep.jobs[0]).run)).collect::<Result<Vec<_>>>()?;
    let pass = || {
        let (mut seconds, mut reference) = (0.0, 0.0);
        for run in &runs {
            let started = thread_cpu_seconds();
            let outcome = simulate(run, Recording { sample_every: 0, snapshots: Snapshots::None, cancel: None });
            seconds += thread_cpu_seconds() - started;
            reference += outcome.stats.solves as f64 * cost::seconds_per_solve(run);
        }
        seconds / reference
    };
    Ok(pass().min(pass()))
}

/// Where the factor is kept: `$XDG_CACHE_HOME/fibersweep/speed`, else `~/.cache/fibersweep/speed`.
pub fn cache_path() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME").map(PathBuf::from).or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    Some(base.join("fibersweep").join("speed"))
}

/// The build a cached factor belongs to: another build prices its runs differently.
fn build() -> String {
    format!("{} {}", env!("FIBERSWEEP_COMMIT"), env!("FIBERSWEEP_TREE"))
}

fn read_cache() -> Option<Speed> {
    let text = std::fs::read_to_string(cache_path()?).ok()?;
    let mut lines = text.lines();
    let (factor, measured_at, build_line) = (lines.next()?.parse().ok()?, lines.next()?.parse().ok()?, lines.next()?);
    (build_line == build()).then_some(Speed { factor, measured_at, fresh: false })
}

/// Best effort: without a writable cache the next dry run measures again.
fn write_cache(speed: &Speed) {
    if let Some(path) = cache_path() {
        let _ = path.parent().map(std::fs::create_dir_all);
        let _ = std::fs::write(path, format!("{}\n{}\n{}\n", speed.factor, speed.measured_at, build()));
    }
}

fn thread_cpu_seconds() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `t` is a valid timespec to write; CLOCK_THREAD_CPUTIME_ID exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// Now, in seconds since the Unix epoch (NaN if the clock is before it).
pub fn unix_seconds() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(f64::NAN, |d| d.as_secs_f64())
}
