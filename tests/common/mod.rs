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
