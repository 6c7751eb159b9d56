//! What the end-to-end tests of the binary share: running it, scratch directories, the fixtures,
//! and a results file's rows in a form two runs can be compared by.
#![allow(dead_code)] // each test binary uses its own share of these

use std::path::{Path, PathBuf};
use std::process::Command;
use sweep_runner::results::{JobRow, Results};

/// Run the built binary with `args`, its output captured.
pub fn fibersweep(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fibersweep")).args(args).output().expect("fibersweep runs")
}

/// The workspace's root.
pub fn workspace() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().parent().unwrap()
}

/// A sweep fixture of `tests/sweeps`, by its path there.
pub fn fixture(name: &str) -> String {
    workspace().join("tests/sweeps").join(name).display().to_string()
}

/// A fresh scratch directory for one test.
pub fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fibersweep-test-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `fibersweep run SWEEP -o OUT --quiet` with `extra`.
pub fn run_sweep(sweep: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let out = out.display().to_string();
    let mut args = vec!["run", sweep, "-o", &out, "--quiet"];
    args.extend_from_slice(extra);
    fibersweep(&args)
}

/// Rows and series of a results file, by job id, with what legitimately differs between runs
/// (wall times, where a job's series sit in the file) taken out.
pub fn comparable(path: &Path) -> Vec<(JobRow, Vec<u64>)> {
    let results = Results::read(path).unwrap();
    let mut rows: Vec<(JobRow, Vec<u64>)> = results
        .rows
        .iter()
        .map(|r| {
            let series = results.lambda_xz_of(r).iter().map(|x| x.to_bits()).collect();
            let outcome = r.outcome.placed_nowhere();
            (JobRow { outcome, ..r.clone() }, series)
        })
        .collect();
    rows.sort_by_key(|(r, _)| r.job_id);
    rows
}

/// A finished command's stderr, as text.
pub fn stderr_of(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A tmpfs of `size` (e.g. "16k") mounted at `dir/disk`, for a full disk; `None`, saying so, where
/// mounting is refused (it needs root). The caller unmounts it.
pub fn small_tmpfs(dir: &Path, size: &str) -> Option<PathBuf> {
    let mount = dir.join("disk");
    std::fs::create_dir_all(&mount).unwrap();
    let mounted = Command::new("mount").args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"]).arg(&mount).output();
    if !mounted.as_ref().is_ok_and(|m| m.status.success()) {
        eprintln!("NOT RUN: mounting a small tmpfs was refused here ({mounted:?})");
        return None;
    }
    Some(mount)
}

/// Peak resident memory (bytes) and exit code of `fibersweep args`, read from the kernel's
/// accounting of that one child (wait4). Linux carries the spawning process's own peak into the
/// child's across exec, so the figure is at least this test process's peak: a bound from above
/// here, a measurement only in a test binary whose process stays small (`tests/memory.rs`).
#[allow(clippy::zombie_processes)] // reaped by wait4, which gives the child's own rusage
pub fn peak_memory(args: &[&str]) -> (u64, Option<i32>, String) {
    let child =
        Command::new(env!("CARGO_BIN_EXE_fibersweep")).args(args).stdout(std::process::Stdio::null()).stderr(std::process::Stdio::piped()).spawn().unwrap();
    let pid = child.id() as libc::pid_t;
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.unwrap(), &mut stderr).unwrap();
    let (mut status, mut usage) = (0, unsafe { std::mem::zeroed::<libc::rusage>() });
    // SAFETY: waiting for our own child, into locals we own.
    assert_eq!(unsafe { libc::wait4(pid, &mut status, 0, &mut usage) }, pid);
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    (usage.ru_maxrss as u64 * 1024, code, stderr)
}
