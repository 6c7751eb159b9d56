//! Records which fibersweep is built: the commit of the checkout and whether its tracked files
//! differ from it, as FIBERSWEEP_COMMIT and FIBERSWEEP_TREE ("clean", "dirty" or "unknown" outside
//! a git checkout), for the provenance every results file keeps.

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let tree = match git(&["status", "--porcelain", "--untracked-files=no"]) {
        Some(changes) if changes.is_empty() => "clean",
        Some(_) => "dirty",
        None => "unknown",
    };
    println!("cargo:rustc-env=FIBERSWEEP_COMMIT={commit}");
    println!("cargo:rustc-env=FIBERSWEEP_TREE={tree}");
    // Rebuilt when the commit moves or a tracked file changes (the workspace's folders, not target/).
    if let Some(git_dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        for name in ["HEAD", "index"] {
            println!("cargo:rerun-if-changed={git_dir}/{name}");
        }
    }
    // Each tracked file, not the folders: what a build or a test writes beside them (the Python
    // extension in python/fibersweep, __pycache__) changes no tracked file and rebuilds nothing.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    match git(&["-C", &root.display().to_string(), "ls-files"]) {
        Some(files) => files.lines().for_each(|f| println!("cargo:rerun-if-changed={}", root.join(f).display())),
        None => {
            for entry in ["crates", "scripts", "tests", "sweeps", "docs", "results-schema", "python", "README.md", "Cargo.toml", "Cargo.lock"] {
                if root.join(entry).exists() {
                    println!("cargo:rerun-if-changed={}", root.join(entry).display());
                }
            }
        }
    }
}
