//! End-to-end tests of the `fibersweep` binary: what a person running one fiber sees.

mod common;
use common::*;
use std::process::Command;

#[test]
fn one_fiber_json_has_the_documented_fields() {
    let out =
        fibersweep(&["one", "--n-beads", "15", "--k1", "0.1", "--k2", "0.1", "--k-bend", "10", "--c0", "0.2", "--flow", "simple", "--periods", "1", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let lambda: Vec<f64> = v["lambda_xz"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let t_cross: Vec<f64> = v["t_cross"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert_eq!(lambda.len(), 3, "start plus two crossings for one rotation");
    assert_eq!(t_cross.len(), lambda.len());
    // The start: tan λxz = C0·ar_e with the rigid chain's ar_e, computed here by hand:
    // S₂ = 1.2²·15·224/12, B = 3S₂/(3S₂ + 15), ar_e = √((1+B)/(1−B)).
    let s2: f64 = 1.44 * 15.0 * 224.0 / 12.0;
    let b = 3.0 * s2 / (3.0 * s2 + 15.0);
    let ar_e = ((1.0 + b) / (1.0 - b)).sqrt();
    assert!((lambda[0] - (0.2 * ar_e).atan().to_degrees()).abs() < 1e-9, "{}", lambda[0]);
    assert_eq!(t_cross[0], 0.0);
    // The apparent orbit constant of the start is C0 itself.
    assert!((v["c_apparent"][0].as_f64().unwrap() - 0.2).abs() < 1e-12);
    let period = v["period_mean_last"].as_f64().unwrap();
    assert_eq!(v["period"][0], v["period_mean_last"], "one rotation: its period is the last half's mean");
    assert!((period - (t_cross[2] - t_cross[0])).abs() < 1e-9);
    assert!(v["t_end"].as_f64().unwrap() >= t_cross[2]);
    // The default (bdf): its work counters, a solve each evaluation and factorisation.
    let count = |key: &str| v[key].as_u64().unwrap_or_else(|| panic!("`{key}`"));
    assert!(count("steps") > 100);
    assert_eq!(count("solves"), count("evaluations") + count("factorizations"));
    assert!(count("newton_iterations") >= count("steps") && count("factorizations") > 0);
    assert_eq!(v["status"], "ok");
    // One half rotation between successive crossings, each with its class and what decided it.
    let halves = v["half_rotations"].as_array().unwrap();
    assert_eq!(halves.len(), lambda.len() - 1);
    let labels: Vec<&str> = Class::ALL.iter().map(|c| c.label()).collect();
    for (h, lam) in halves.iter().zip(&lambda[1..]) {
        assert!(labels.contains(&h["class"].as_str().unwrap()), "{h}");
        assert!(h["hook"].as_f64().unwrap() > 0.0 && h["parity"].as_f64().unwrap().abs() <= 1.0);
        assert_eq!(h["lambda_xz"].as_f64().unwrap(), *lam);
    }
}

#[test]
fn one_fiber_table_lists_crossings_and_summary() {
    let out = fibersweep(&["one", "--k-bend", "50", "--c0", "inf", "--periods", "1"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("λxz"), "{text}");
    assert!(text.contains("rotations: 1"), "{text}");
    // Three crossings: rows numbered 0, 1, 2; in the XY plane every λxz is 90°.
    let rows: Vec<&str> = text.lines().filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit())).collect();
    assert_eq!(rows.len(), 3, "{text}");
    for r in rows {
        assert!(r.contains("90.0000"), "{r}");
    }
}

#[test]
fn bad_parameters_are_named_before_any_step() {
    for (args, key) in [
        (vec!["one", "--n-beads", "1", "--k-bend", "10", "--c0", "0.2"], "n_beads"),
        (vec!["one", "--k-bend", "-3", "--c0", "0.2"], "k_bend"),
        (vec!["one", "--k-bend", "10", "--c0", "-0.5"], "c0"),
        (vec!["one", "--k-bend", "10", "--c0", "0.2", "--dt", "0"], "dt"),
        // The dense system would need 880 GB: refused before anything is allocated.
        (vec!["one", "--n-beads", "100000", "--k-bend", "10", "--c0", "0.2", "--solver", "lu"], "n_beads"),
    ] {
        let out = fibersweep(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("`{key}`")) && err.contains("expected"), "{args:?}: {err}");
    }
}

#[test]
fn a_failed_run_reports_its_step_and_time() {
    let out = fibersweep(&["one", "--k-bend", "100000", "--c0", "0.5", "--integrator", "euler", "--dt", "0.01", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "failed");
    let msg = v["message"].as_str().unwrap();
    assert!(msg.contains("step ") && msg.contains("t = ") && msg.contains("unstable"), "{msg}");
}

// ---- sweeps ----

use fiber_core::params::Value;
use fiber_core::Class;
use std::path::{Path, PathBuf};
use sweep_runner::job::Status as StatusCode;
use sweep_runner::results::ensemble::EnsembleRow;
use sweep_runner::results::JobRow;
use sweep_runner::results::{series_index, ClassCode, Contents, DriftCode, Record, Results};

/// Write sweep `text` as NAME.toml in `dir`, run it into NAME.h5 (it must succeed), return the file.
fn run_sweep_text(dir: &Path, name: &str, text: &str) -> PathBuf {
    let (sweep, out) = (dir.join(format!("{name}.toml")), dir.join(format!("{name}.h5")));
    std::fs::write(&sweep, text).unwrap();
    let done = run_sweep(&sweep.display().to_string(), &out, &[]);
    assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    out
}

fn sorted_rows(path: &Path) -> Vec<JobRow> {
    let mut rows = Results::read(path).unwrap().rows;
    rows.sort_by_key(|r| r.job_id);
    rows
}

#[test]
fn a_tiny_sweep_lands_in_hdf5_and_reads_back() {
    let dir = scratch("tiny");
    let out = dir.join("tiny.h5");
    let done = run_sweep(&fixture("good/tiny.toml"), &out, &["--threads", "2"]);
    assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    let results = Results::read(&out).unwrap();
    assert_eq!(results.rows.len(), 8);
    assert_eq!(results.axes, ["c0", "flow", "k_bend"]);
    let rows = sorted_rows(&out);
    // Job ids are row-major over the sorted axes, the last fastest: c0, flow, k_bend.
    let expected: Vec<(f64, Value, f64)> = [f64::INFINITY, 0.3]
        .iter()
        .flat_map(|&c| ["simple", "parabolic"].into_iter().flat_map(move |f| [10.0, 30.0].map(|k| (c, Value::Choice(f), k))))
        .collect();
    for (row, (c0, flow, k)) in rows.iter().zip(expected) {
        assert_eq!((row.number("c0"), row.param("flow").clone(), row.number("k_bend")), (c0, flow, k), "job {}", row.job_id);
        assert_eq!(row.outcome.status, StatusCode::Ok);
        assert_eq!(row.outcome.converged, 1, "the sweep asks for converged outcomes");
        assert_eq!(row.outcome.rotations, 2);
        assert_eq!(row.outcome.crossing_count, 5, "start + 2 crossings per rotation");
        // The start: tan λxz = C0·ar_e, so 90° for C0 = ∞.
        let lambda = results.lambda_xz_of(row);
        assert_eq!(lambda[0], row.outcome.lambda_first);
        assert_eq!(*lambda.last().unwrap(), row.outcome.lambda_last);
        if c0.is_infinite() {
            assert!((row.outcome.lambda_first - 90.0).abs() < 1e-9);
            assert_eq!(row.outcome.drift, DriftCode::NONE, "an orbit in the flow-gradient plane cannot rise");
        }
        assert!(row.outcome.steps > 0 && row.outcome.check_steps > row.outcome.steps, "the check halves dt");
        assert!(row.outcome.class_last.class().is_some() && row.outcome.check_class_last.class().is_some(), "both runs classify their half rotations");
        assert!((row.number("dt") - 0.02).abs() < 1e-15 && row.number("tol").is_nan());
    }
    // The same sweep read by h5py against the machine-checkable schema.
    let valid = Command::new("python3").arg(workspace().join("scripts/validate_results.py")).arg(&out).arg("--complete").output().expect("python3 runs");
    assert!(valid.status.success(), "{}{}", String::from_utf8_lossy(&valid.stdout), String::from_utf8_lossy(&valid.stderr));
    // The Python analysis reads it too: the same Table II counts, and a Fig. 11–12 plot.
    let script = |name: &str, args: &[&str]| {
        let done = Command::new("python3").arg(workspace().join("scripts").join(name)).args(args).output().expect("python3 runs");
        assert!(done.status.success(), "{name}: {}", String::from_utf8_lossy(&done.stderr));
        String::from_utf8(done.stdout).unwrap()
    };
    // N = 5 is not the paper's fiber: the table says so and compares nothing.
    let py_table = script("table2.py", &[&out.display().to_string()]);
    assert!(py_table.contains("not the paper's fiber") && !py_table.contains("agree with the paper"), "{py_table}");
    let png = dir.join("fig11_12.png");
    script("fig11_12.py", &[&out.display().to_string(), "--c0", "0.3", "-o", &png.display().to_string()]);
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    // And as Table II.
    let table = fibersweep(&["table", &out.display().to_string()]);
    assert!(table.status.success(), "{}", String::from_utf8_lossy(&table.stderr));
    let text = String::from_utf8(table.stdout).unwrap();
    assert!(text.contains("Not the paper's fiber and model (N = 15, k1 = 0.1, k2 = 0.1, free-draining)") && !text.contains("agrees with the paper"), "{text}");
}

#[test]
fn only_the_paper_s_fiber_is_compared_with_the_paper() {
    let dir = scratch("paper-fiber");
    let text = "[fixed]\nn_beads = 15\nk1 = 0.1\nk2 = 0.1\nk_bend = 10\nc0 = inf\nperiods = 2\nintegrator = \"rk4\"\nsolver = \"chain\"\n[grid]\nflow = [\"simple\", \"parabolic\"]\ntwist_reading = [\"gradient\", \"axial\"]\n";
    let out = run_sweep_text(&dir, "paper", text);
    let table = fibersweep(&["table", &out.display().to_string()]);
    let text = String::from_utf8(table.stdout).unwrap();
    assert!(text.contains("simple shear: agrees with the paper in 1 of the 1 cells compared"), "{text}");
    assert!(text.contains("parabolic: agrees with the paper in 1 of the 1 cells compared"), "{text}");
    // One table per reading, then the readings side by side with the paper's arrow.
    assert!(text.contains("twist_reading=axial") && text.contains("Side by side"), "{text}");
    assert!(text.contains("∞         ×× ×") && text.contains("arrows that differ between twist_reading=gradient and twist_reading=axial: none"), "{text}");
    assert!(text.contains("twist_reading=gradient: 1/1, 1/1") && text.contains("twist_reading=axial: 1/1, 1/1"), "{text}");
    let py = Command::new("python3").arg(workspace().join("scripts/table2.py")).arg(&out).output().expect("python3 runs");
    let py = String::from_utf8(py.stdout).unwrap();
    assert!(py.contains("twist_reading=") && py.contains("simple shear: 1 of 1 compared cells agree with the paper"), "{py}");
}

#[test]
fn one_and_two_threads_give_bitwise_identical_results() {
    let dir = scratch("threads");
    let (one, two) = (dir.join("one.h5"), dir.join("two.h5"));
    for (path, threads) in [(&one, "1"), (&two, "2")] {
        let done = run_sweep(&fixture("good/tiny.toml"), path, &["--threads", threads]);
        assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    }
    let (a, b) = (sorted_rows(&one), sorted_rows(&two));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        let strip = |r: &JobRow| JobRow { outcome: r.outcome.placed_nowhere(), ..r.clone() };
        let (x, y) = (strip(x), strip(y));
        // Compare bit patterns so NaN fields compare too.
        assert_eq!(format!("{x:?}"), format!("{y:?}"));
        for (p, q) in [
            (x.outcome.lambda_last, y.outcome.lambda_last),
            (x.outcome.drift_rate, y.outcome.drift_rate),
            (x.outcome.t_end, y.outcome.t_end),
            (x.outcome.period_mean_last, y.outcome.period_mean_last),
        ] {
            assert_eq!(p.to_bits(), q.to_bits(), "job {}", x.job_id);
        }
    }
    let (ra, rb) = (Results::read(&one).unwrap(), Results::read(&two).unwrap());
    for (x, y) in a.iter().zip(&b) {
        let (sx, sy) = (ra.lambda_xz_of(x), rb.lambda_xz_of(y));
        assert!(sx.iter().zip(sy).all(|(p, q)| p.to_bits() == q.to_bits()), "series of job {}", x.job_id);
    }
}

#[test]
fn a_failing_job_is_recorded_and_the_sweep_goes_on() {
    let dir = scratch("fails");
    let out = dir.join("fails.h5");
    let done = run_sweep(&fixture("good/one_job_fails.toml"), &out, &[]);
    assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    let results = Results::read(&out).unwrap();
    assert_eq!(results.rows.len(), 3);
    for (row, message) in results.rows.iter().zip(&results.messages) {
        if row.number("k_bend") == 1000.0 {
            assert_eq!(row.outcome.status, StatusCode::Failed);
            assert!(message.contains("unstable") && message.contains("dt = 0.02"), "{message}");
        } else {
            assert_eq!(row.outcome.status, StatusCode::Ok, "{message}");
            assert!(message.is_empty());
            assert_eq!(row.outcome.rotations, 1);
        }
    }
}

/// Each bad sweep file says in its first line what the error must contain.
#[test]
fn bad_sweep_files_are_rejected_before_any_job_runs() {
    let dir = scratch("bad");
    let mut seen = 0;
    for entry in std::fs::read_dir(workspace().join("tests/sweeps/bad")).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text.lines().next().and_then(|l| l.strip_prefix("# expect: ")).unwrap_or_else(|| panic!("{}: no `# expect:` line", path.display()));
        let out = dir.join("never.h5");
        let done = run_sweep(&path.display().to_string(), &out, &[]);
        let stderr = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(2), "{}: {stderr}", path.display());
        assert!(stderr.contains(&path.display().to_string()), "the message names the file: {stderr}");
        assert!(stderr.contains(expect), "{}: expected {expect:?} in {stderr}", path.display());
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!out.exists(), "{}: a results file was created", path.display());
        seen += 1;
    }
    assert!(seen >= 10, "the bad fixtures were not found");
}

#[test]
fn good_and_shipped_sweep_files_pass_a_dry_run() {
    let mut files: Vec<PathBuf> = Vec::new();
    for dir in ["tests/sweeps/good", "sweeps"] {
        for entry in std::fs::read_dir(workspace().join(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                files.push(path);
            }
        }
    }
    assert!(files.len() >= 6);
    for path in files {
        let done = fibersweep(&["run", &path.display().to_string(), "--dry-run"]);
        let stdout = String::from_utf8_lossy(&done.stdout);
        assert!(done.status.success(), "{}: {}", path.display(), String::from_utf8_lossy(&done.stderr));
        assert!(stdout.contains("jobs: ") && stdout.contains("estimated cost"), "{stdout}");
    }
    let table2 = fibersweep(&["run", &workspace().join("sweeps/table2.toml").display().to_string(), "--dry-run"]);
    assert!(String::from_utf8_lossy(&table2.stdout).contains("jobs: 84"), "6 k(B)* × 7 C0 × 2 flows");
}

/// The writer flushes after every job and holds no HDF5 file lock: the file can be read while the sweep
/// runs, and a sweep killed outright keeps every job it wrote.
#[test]
fn finished_jobs_are_readable_during_the_sweep_and_survive_a_kill() {
    let dir = scratch("kill");
    let sweep = dir.join("slow.toml");
    std::fs::write(&sweep, SLOW_SWEEP).unwrap();
    let out = dir.join("slow.h5");
    let mut child = Command::new(env!("CARGO_BIN_EXE_fibersweep"))
        .args(["run", &sweep.display().to_string(), "-o", &out.display().to_string(), "--threads", "1", "--quiet"])
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    let mut seen = 0;
    while seen < 2 && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(50));
        seen = Results::read(&out).map_or(0, |r| r.rows.len());
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(seen >= 2, "no finished job was readable while the sweep ran");
    let results = Results::read(&out).expect("the killed sweep's file opens");
    assert!(results.rows.len() >= seen);
    assert!(results.rows.iter().all(|r| r.outcome.status == StatusCode::Ok && r.outcome.rotations == 2));
    let valid = Command::new("python3").arg(workspace().join("scripts/validate_results.py")).arg(&out).output().unwrap();
    assert!(valid.status.success(), "{}", String::from_utf8_lossy(&valid.stderr));
}

/// The periods a sweep stores for stiff fibers are the analytic rigid chain's (Figs. 4–5).
#[test]
fn stored_periods_of_stiff_fibers_match_the_rigid_chain() {
    let dir = scratch("rigid");
    let text = "[fixed]\nk_bend = 2500\nc0 = inf\nk1 = 0.1\nperiods = 2\nintegrator = \"ros2\"\ndt = 0.01\n[grid]\nn_beads = [4, 6]\nk2 = [0.0, 0.1]\n";
    let out = run_sweep_text(&dir, "rigid", text);
    let rows = sorted_rows(&out);
    assert_eq!(rows.len(), 4);
    for row in rows {
        let fiber =
            fiber_core::FiberSpec::uniform(row.number("n_beads") as usize, row.number("k1"), row.number("k2"), row.number("k_bend")).validate().unwrap();
        let analytic = fiber_core::physics::rigid::RigidChain::of(&fiber).period();
        let rel = (row.outcome.period_mean_last - analytic) / analytic;
        assert!(
            rel.abs() < 1e-4,
            "N = {}, k2 = {}: T γ̇ = {} against {analytic} ({rel:e})",
            row.number("n_beads"),
            row.number("k2"),
            row.outcome.period_mean_last
        );
    }
}

#[test]
fn an_existing_results_file_is_not_overwritten_without_force() {
    let dir = scratch("force");
    let out = dir.join("kept.h5");
    std::fs::write(&out, b"finished jobs").unwrap();
    let refused = run_sweep(&fixture("good/defaults.toml"), &out, &[]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--force"));
    assert_eq!(std::fs::read(&out).unwrap(), b"finished jobs");
    let forced = run_sweep(&fixture("good/defaults.toml"), &out, &["--force"]);
    assert!(forced.status.success(), "{}", String::from_utf8_lossy(&forced.stderr));
    assert_eq!(Results::read(&out).unwrap().rows.len(), 1);
}

/// `fibersweep one --job SWEEP ID` reruns one job of a sweep exactly, and `--sweep-point` runs the
/// same point from a file: the series in the results file, bit for bit.
#[test]
fn one_job_of_a_sweep_reruns_exactly() {
    let dir = scratch("rerun");
    let out = dir.join("tiny.h5");
    let sweep = fixture("good/tiny.toml");
    assert!(run_sweep(&sweep, &out, &[]).status.success());
    let results = Results::read(&out).unwrap();
    let point = dir.join("point.toml");
    std::fs::write(&point, "n_beads = 5\nk1 = 0.1\nk2 = 0.1\nperiods = 2\nintegrator = \"rk4\"\ndt = 0.02\nk_bend = 30\nc0 = 0.3\n").unwrap();
    let point = point.display().to_string();
    for args in [vec!["one", "--job", &sweep, "7", "--json"], vec!["one", "--sweep-point", &point, "--flow", "parabolic", "--json"]] {
        let done = fibersweep(&args);
        assert!(done.status.success(), "{args:?}: {}", String::from_utf8_lossy(&done.stderr));
        let v: serde_json::Value = serde_json::from_slice(&done.stdout).unwrap();
        let row = results.rows.iter().find(|r| r.job_id == 7).unwrap();
        assert_eq!(
            (row.number("k_bend"), row.number("c0"), row.param("flow").clone()),
            (30.0, 0.3, Value::Choice("parabolic")),
            "job 7 of tiny.toml (axes c0, flow, k_bend, the last fastest)"
        );
        assert_eq!(v["k_bend"], 30.0);
        assert_eq!(v["flow"], "parabolic");
        let lambda: Vec<u64> = v["lambda_xz"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap().to_bits()).collect();
        let stored: Vec<u64> = results.lambda_xz_of(row).iter().map(|x| x.to_bits()).collect();
        assert_eq!(lambda, stored, "{args:?}");
        assert_eq!(v["steps"], row.outcome.steps);
        assert_eq!(v["drift"], row.outcome.drift.arrow().label());
    }
    // The rerun's JSON has every /jobs column under its name, and the stored row's values but for
    // when and how long it ran and the sweep's convergence check (a rerun does not repeat it:
    // converged −1, as for a sweep without one) and the offsets into /series (the JSON holds the
    // series): one name per quantity in the file and the JSON.
    let rerun: serde_json::Value = serde_json::from_slice(&fibersweep(&["one", "--job", &sweep, "7", "--json"]).stdout).unwrap();
    let stored = sweep_runner::results::row::json_of(results.rows.iter().find(|r| r.job_id == 7).unwrap());
    let hdf5::types::TypeDescriptor::Compound(jobs) = hdf5::File::open(&out).unwrap().dataset("jobs").unwrap().dtype().unwrap().to_descriptor().unwrap() else {
        panic!("/jobs is a compound")
    };
    for column in jobs
        .fields
        .iter()
        .map(|f| f.name.as_str())
        .filter(|c| !["wall_time", "finished_at", "converged"].contains(c) && !c.starts_with("check_") && !c.ends_with("_offset"))
    {
        assert_eq!(rerun.get(column), stored.get(column), "column `{column}`");
    }
    assert_eq!(rerun["converged"], -1);
}

#[test]
fn one_names_what_is_wrong_with_a_job_or_a_point() {
    let dir = scratch("rerun-bad");
    let sweep = fixture("good/tiny.toml");
    let point = dir.join("typo.toml");
    std::fs::write(&point, "k_bnd = 30\nc0 = 0.3\n").unwrap();
    let point = point.display().to_string();
    for (args, expect) in [
        (vec!["one", "--job", &sweep, "8"], "job 8: expected one of its 8 ids (0–7)"),
        (vec!["one", "--job", &sweep, "0", "--k-bend", "5"], "`k_bend`: --job reruns a job exactly"),
        (vec!["one", "--k-bend", "10"], "`c0`: missing: expected --c0"),
        (vec!["one", "--sweep-point", &point], "`k_bnd`: unknown key"),
    ] {
        let done = fibersweep(&args);
        let stderr = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expect), "{args:?}: expected {expect:?} in {stderr}");
    }
}

/// A sweep near a wall stores the centre of mass's path, the pole-vault flag and the period ratio,
/// and `fibersweep one` reports the same for the same job.
#[test]
fn a_wall_sweep_stores_the_pole_vault() {
    let dir = scratch("wall");
    let text = "[fixed]\nn_beads = 15\nk1 = 0.0\nk2 = 0.1\nk_bend = 2500\nc0 = inf\nheight = 50\nd_cm0 = 4\nperiods = 2\nt_max = 1500\nintegrator = \"ros2\"\ntol = 1e-5\n[grid]\nwall = [\"none\", \"repulsion\"]\n";
    let out = run_sweep_text(&dir, "wall", text);
    let rows = sorted_rows(&out);
    let (free, walled) = (&rows[0].outcome, &rows[1].outcome);
    assert_eq!((free.pole_vault, walled.pole_vault), (-1, 1), "no wall: −1; repulsion only: pole-vaults");
    assert!(free.period_ratio.is_nan() && (walled.period_ratio - 1.0).abs() < 1e-3, "{}", walled.period_ratio);
    assert!((free.d_cm_final - 4.0).abs() < 1e-9, "unbounded, the centre of mass keeps its height");
    assert!(walled.d_cm_final > 7.5, "{}", walled.d_cm_final);
    let file = hdf5::File::open(&out).unwrap();
    let d_cm = file.dataset("series/d_cm").unwrap().read_raw::<f64>().unwrap();
    assert_eq!(d_cm.len() as u64, free.crossing_count + walled.crossing_count);
    assert_eq!(d_cm[walled.crossing_offset as usize + walled.crossing_count as usize - 1], walled.d_cm_final);
    let valid = Command::new("python3").arg(workspace().join("scripts/validate_results.py")).arg(&out).arg("--complete").output().unwrap();
    assert!(valid.status.success(), "{}{}", String::from_utf8_lossy(&valid.stdout), String::from_utf8_lossy(&valid.stderr));
    let one = fibersweep(&["one", "--job", &dir.join("wall.toml").display().to_string(), "1", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&one.stdout).unwrap();
    assert_eq!(v["pole_vault"], 1, "vaulted: 1 as in /jobs");
    assert_eq!(v["d_cm_final"].as_f64().unwrap().to_bits(), walled.d_cm_final.to_bits());
    assert_eq!(v["d_cm"].as_array().unwrap().len() as u64, walled.crossing_count);
}

#[test]
fn a_dry_run_flags_absurd_estimates() {
    let dir = scratch("absurd");
    let sweep = dir.join("absurd.toml");
    std::fs::write(&sweep, "[fixed]\nk_bend = 10\nc0 = 0.5\nn_beads = 5\nintegrator = \"euler\"\n[grid]\ndt = [0.01, 1e-300]\nperiods = [1, 1e12]\n").unwrap();
    let done = fibersweep(&["run", &sweep.display().to_string(), "--dry-run"]);
    assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    let text = String::from_utf8(done.stdout).unwrap();
    let flagged: Vec<&str> = text.lines().filter(|l| l.contains("absurd")).collect();
    // Jobs 1–3 (dt = 1e-300, or periods = 1e12, or both); job 0 is an ordinary job.
    assert_eq!(flagged.len(), 3, "{text}");
    assert!(!text.lines().any(|l| l.starts_with("job 0 ")), "{text}");
}

// ---- crash safety and resume ----

// The dense solver and bs32: the jobs' cost the timings below are sized for.
const SLOW_SWEEP: &str = "[fixed]\nn_beads = 15\nk1 = 0.1\nk2 = 0.1\nc0 = 0.5\nperiods = 2\nintegrator = \"bs32\"\nsolver = \"lu\"\n[grid]\nk_bend = [10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21]\n";

/// A sweep killed outright (SIGKILL) at ten seeded random moments, resumed after each, ends with
/// the file an uninterrupted run writes: no job lost, none twice, the same values bit for bit.
#[test]
fn a_sweep_killed_ten_times_and_resumed_equals_an_uninterrupted_one() {
    kill_and_resume("kill-resume", 10, 0x5eed, 40);
}

/// The same, 200 times (about 2 minutes):
/// `cargo test --release -p sweep-runner --test cli -- --ignored kill`.
#[test]
#[ignore]
fn a_sweep_killed_two_hundred_times_and_resumed_equals_an_uninterrupted_one() {
    kill_and_resume("kill-resume-long", 200, 0xfeed, 600);
}

/// `cycles` kills of a sweep of `jobs` flexible-fiber jobs (about 0.15 s each), then a resume to
/// the end, compared with an uninterrupted run.
fn kill_and_resume(name: &str, cycles: usize, mut seed: u64, jobs: usize) {
    let dir = scratch(name);
    let sweep = dir.join("slow.toml");
    let c0s: Vec<String> = (0..jobs).map(|i| format!("{}", 0.1 + i as f64 / jobs as f64)).collect();
    // The dense solver: the jobs' 0.15 s the kills' delays are sized for.
    std::fs::write(
        &sweep,
        format!("[fixed]\nn_beads = 15\nk_bend = 10\nperiods = 2\nintegrator = \"bs32\"\nsolver = \"lu\"\n[grid]\nc0 = [{}]\n", c0s.join(", ")),
    )
    .unwrap();
    let (reference, out) = (dir.join("reference.h5"), dir.join("killed.h5"));
    assert!(run_sweep(&sweep.display().to_string(), &reference, &["--threads", "2"]).status.success());
    let mut killed_with_jobs_left = 0;
    for _ in 0..cycles {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let delay = 20 + (seed >> 33) % 400;
        let mut child = Command::new(env!("CARGO_BIN_EXE_fibersweep"))
            .args(["run", &sweep.display().to_string(), "-o", &out.display().to_string(), "--threads", "2", "--quiet"])
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay));
        if child.try_wait().unwrap().is_none() {
            killed_with_jobs_left += 1;
        }
        let _ = child.kill();
        child.wait().unwrap();
    }
    assert!(killed_with_jobs_left >= cycles * 3 / 4, "the kills came too late to interrupt the sweep: {killed_with_jobs_left} of {cycles}");
    eprintln!("{cycles} kills, {killed_with_jobs_left} of them while the sweep was running");
    let done = run_sweep(&sweep.display().to_string(), &out, &["--threads", "1"]);
    assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    let (a, b) = (comparable(&reference), comparable(&out));
    assert_eq!(b.len(), jobs, "every job once");
    assert_eq!(format!("{a:?}"), format!("{b:?}"), "the resumed file differs from the uninterrupted one");
    let valid = Command::new("python3").arg(workspace().join("scripts/validate_results.py")).arg(&out).arg("--complete").output().unwrap();
    assert!(valid.status.success(), "{}", String::from_utf8_lossy(&valid.stderr));
    let status = String::from_utf8(fibersweep(&["status", &out.display().to_string()]).stdout).unwrap();
    assert!(status.contains(&format!("jobs: {jobs}; done {jobs} (ok {jobs}, failed 0, unconverged 0); missing 0")) && status.contains("complete"), "{status}");
}

/// Spawn `fibersweep run SWEEP -o OUT --quiet` with `extra`, and wait until it holds the lock.
fn spawn_writer(sweep: &Path, out: &Path, extra: &[&str]) -> std::process::Child {
    let mut args = vec!["run".to_string(), sweep.display().to_string(), "-o".into(), out.display().to_string(), "--quiet".into()];
    args.extend(extra.iter().map(|s| s.to_string()));
    let child = Command::new(env!("CARGO_BIN_EXE_fibersweep")).args(&args).stderr(std::process::Stdio::piped()).spawn().unwrap();
    let (lock, started) = (PathBuf::from(format!("{}.lock", out.display())), std::time::Instant::now());
    while !std::fs::read_to_string(&lock).is_ok_and(|t| t.contains(&format!("pid = {}", child.id()))) {
        assert!(started.elapsed().as_secs() < 30, "the first run never took the lock");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child
}

/// Two runs on one output: the second is refused at once naming the first, which completes
/// with the file an uninterrupted run writes; `status` meanwhile shows the run and its jobs in
/// flight. A holder killed with -9: the next run takes its lock over and finishes, nothing lost or twice.
#[test]
fn a_second_writer_is_refused_and_a_dead_one_s_lock_is_taken_over() {
    let dir = scratch("lock");
    let sweep = dir.join("slow.toml");
    // Twelve jobs of about a second each (0.33 s at 8 rotations on a fast day, when the run
    // finished before the heartbeat this waits for): the first run, on one thread, outlives a
    // heartbeat (5 s) by twice.
    std::fs::write(&sweep, SLOW_SWEEP.replace("periods = 2", "periods = 24")).unwrap();
    let reference = dir.join("reference.h5");
    assert!(run_sweep(&sweep.display().to_string(), &reference, &[]).status.success());
    let out = dir.join("slow.h5");
    let first = spawn_writer(&sweep, &out, &["--threads", "1"]);
    let started = std::time::Instant::now();
    let second = run_sweep(&sweep.display().to_string(), &out, &[]);
    let refused_in = started.elapsed();
    let stderr = stderr_of(&second);
    assert_eq!(second.status.code(), Some(2), "{stderr}");
    assert!(refused_in.as_secs_f64() < 1.0, "refused after {refused_in:?}");
    assert!(
        stderr.contains("another fibersweep is writing it") && stderr.contains(&format!("pid {}", first.id())) && stderr.contains("fibersweep status"),
        "{stderr}"
    );
    let merged = fibersweep(&["merge", &out.display().to_string(), &reference.display().to_string(), "--force"]);
    assert!(stderr_of(&merged).contains("another fibersweep is writing it"), "merge onto a written output is refused too");
    std::thread::sleep(std::time::Duration::from_millis(5500)); // one heartbeat
    let status = String::from_utf8(fibersweep(&["status", &out.display().to_string()]).stdout).unwrap();
    assert!(status.contains(&format!("running: pid {}", first.id())) && status.contains("in flight: jobs "), "{status}");
    let done = first.wait_with_output().unwrap();
    assert!(done.status.success(), "{}", stderr_of(&done));
    assert_eq!(format!("{:?}", comparable(&reference)), format!("{:?}", comparable(&out)), "the first run's file is an uninterrupted run's");
    assert!(!dir.join("slow.h5.lock").exists(), "a finished run leaves no lock");

    let killed = dir.join("killed.h5");
    let mut child = spawn_writer(&sweep, &killed, &["--threads", "1"]);
    std::thread::sleep(std::time::Duration::from_millis(600));
    child.kill().unwrap();
    child.wait().unwrap();
    let resumed = run_sweep(&sweep.display().to_string(), &killed, &[]);
    let stderr = stderr_of(&resumed);
    assert!(resumed.status.success(), "{stderr}");
    assert!(stderr.contains(&format!("took over the lock of pid {}", child.id())) && stderr.contains("that process is gone"), "{stderr}");
    assert_eq!(format!("{:?}", comparable(&reference)), format!("{:?}", comparable(&killed)), "nothing lost or twice");
}

#[test]
fn resume_is_refused_for_a_changed_sweep_and_shrugs_at_a_comment() {
    let dir = scratch("changed");
    let sweep = dir.join("s.toml");
    let out = dir.join("s.h5");
    std::fs::write(&sweep, "[fixed]\nn_beads = 4\nk_bend = 10\nperiods = 1\n[grid]\nc0 = [inf, 0.5]\n").unwrap();
    assert!(run_sweep(&sweep.display().to_string(), &out, &[]).status.success());
    std::fs::write(&sweep, "# a comment, keys reordered\n[grid]\nc0 = [inf, 0.5]\n[fixed]\nperiods = 1\nk_bend = 10\nn_beads = 4\n").unwrap();
    let same = run_sweep(&sweep.display().to_string(), &out, &[]);
    assert!(same.status.success(), "{}", String::from_utf8_lossy(&same.stderr));
    std::fs::write(&sweep, "[fixed]\nn_beads = 4\nk_bend = 20\nperiods = 1\n[grid]\nc0 = [inf, 0.5]\n").unwrap();
    let changed = run_sweep(&sweep.display().to_string(), &out, &[]);
    let stderr = String::from_utf8_lossy(&changed.stderr);
    assert_eq!(changed.status.code(), Some(2));
    assert!(
        stderr.contains("no longer has 2 of its finished jobs: job 0 (c0=inf), job 1 (c0=0.5)")
            && stderr.contains("was fixed.k_bend = 10, now fixed.k_bend = 20")
            && stderr.contains("--prune")
            && stderr.contains("--force"),
        "{stderr}"
    );
    assert_eq!(Results::read(&out).unwrap().rows.len(), 2, "the refused run wrote nothing");
}

/// Each command that wrote a file leaves its record in `/runs` (the checkout's commit, this host,
/// the command line, threads, start and end), each job names the one that computed it, a merge
/// keeps every shard's records, and `status` prints them.
#[test]
fn a_results_file_says_where_it_came_from() {
    use sweep_runner::results::reader::Reader;
    let dir = scratch("provenance");
    let sweep = dir.join("s.toml");
    std::fs::write(&sweep, "[fixed]\nn_beads = 4\nk_bend = 10\nperiods = 1\n[grid]\nc0 = [inf, 0.5, 0.2]\n").unwrap();
    let s = sweep.display().to_string();
    let shards: Vec<PathBuf> = (0..2).map(|i| dir.join(format!("shard-{i}.h5"))).collect();
    for (i, shard) in shards.iter().enumerate() {
        assert!(run_sweep(&s, shard, &["--shard", &format!("{i}/2"), "--threads", "2"]).status.success());
    }
    let merged = dir.join("merged.h5");
    assert!(fibersweep(&["merge", &merged.display().to_string(), &shards[0].display().to_string(), &shards[1].display().to_string()]).status.success());
    let git = |args: &[&str]| String::from_utf8(Command::new("git").args(args).current_dir(workspace()).output().unwrap().stdout).unwrap().trim().to_string();
    let host = String::from_utf8(Command::new("hostname").output().unwrap().stdout).unwrap().trim().to_string();
    let commit = git(&["rev-parse", "HEAD"]);
    let runs = Reader::open(&merged).unwrap().runs().unwrap();
    assert_eq!(runs.len(), 3, "each shard's run and the merge: {runs:?}");
    for (run, source) in runs.iter().zip([Some(&shards[0]), Some(&shards[1]), None]) {
        assert_eq!(run.host, host);
        assert_eq!(run.commit, if commit.is_empty() { "unknown".to_string() } else { commit.clone() }, "the commit of the checkout");
        assert!(["clean", "dirty"].contains(&run.tree.as_str()) || commit.is_empty());
        assert_eq!(run.version, env!("CARGO_PKG_VERSION"));
        assert!(run.finished.as_deref().is_some_and(|f| f >= run.started.as_str()), "{run:?}");
        assert_eq!(run.source.as_deref(), source.map(|p| p.display().to_string()).as_deref());
    }
    assert!(runs[0].command.contains(" run ") && runs[0].command.contains("--shard 0/2") && runs[0].threads == 2, "{:?}", runs[0]);
    assert!(runs[2].command.contains(" merge "), "{:?}", runs[2]);
    let rows = Results::read(&merged).unwrap().rows;
    let shard_of = |id: u64| Results::read(&shards[0]).unwrap().rows.iter().any(|r| r.job_id == id);
    for row in &rows {
        assert_eq!(row.outcome.run_index, if shard_of(row.job_id) { 0 } else { 1 }, "job {} names its shard's run", row.job_id);
        let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_secs_f64();
        assert!(row.outcome.finished_at > now - 600.0 && row.outcome.finished_at <= now, "finished_at {}", row.outcome.finished_at);
    }
    let status = String::from_utf8(fibersweep(&["status", &merged.display().to_string()]).stdout).unwrap();
    assert!(status.contains(&format!("run 2: {}", runs[2].started)) && status.contains(&format!("on {host}")) && status.contains("not running"), "{status}");
}

/// `lyapunov = 2` in a sweep: each job's exponent and its error in its row, the same as `one --job`
/// prints; without the key they are NaN and no twin runs (the same solves as before).
#[test]
fn a_sweep_stores_each_job_s_lyapunov_exponent_on_request() {
    let dir = scratch("lyapunov");
    let text = "[fixed]\nn_beads = 5\nk_bend = 10\nperiods = 2\nintegrator = \"rk4\"\ndt = 0.02\nlyapunov = 2\n[grid]\nc0 = [inf, 0.3]\n";
    let with = run_sweep_text(&dir, "with", text);
    let without = run_sweep_text(&dir, "without", &text.replace("lyapunov = 2\n", ""));
    let (a, b) = (sorted_rows(&with), sorted_rows(&without));
    for (row, plain) in a.iter().zip(&b) {
        assert!(row.outcome.lyapunov_exponent.is_finite() && row.outcome.lyapunov_stderr > 0.0, "{:?}", row.outcome);
        assert!(plain.outcome.lyapunov_exponent.is_nan() && plain.outcome.lyapunov_stderr.is_nan());
        assert_eq!(row.outcome.steps, plain.outcome.steps, "the twin does not change the reference's steps");
        assert_eq!(row.outcome.lambda_last.to_bits(), plain.outcome.lambda_last.to_bits(), "nor its trajectory");
        let one = fibersweep(&["one", "--job", &with.display().to_string(), &row.job_id.to_string(), "--json"]);
        let v: serde_json::Value = serde_json::from_slice(&one.stdout).unwrap();
        // JSON's decimal reads back to within an ulp (serde_json's default parser).
        let printed = v["lyapunov_exponent"].as_f64().unwrap();
        assert!((printed - row.outcome.lyapunov_exponent).abs() <= 2.0 * f64::EPSILON * printed.abs(), "{printed} against {}", row.outcome.lyapunov_exponent);
        assert_eq!(v["lyapunov"], 2.0);
    }
}

/// The `/ensembles` rows of a results file.
fn stored_ensembles(path: &Path) -> Vec<EnsembleRow> {
    hdf5::File::open(path).unwrap().dataset("ensembles").unwrap().read_raw::<EnsembleRow>().unwrap()
}

/// `ensemble = K` runs K members (seeds 0 … K − 1 of a perturbed start) as jobs: distinct,
/// reproducible on any thread count, `ensemble = 1, perturb = 0` is the plain job bit for bit, the
/// table answers per cell from the members, and the error of the members' mean rate falls like
/// 1/√K (16 members against quarters of 4: about half).
#[test]
fn an_ensemble_s_members_are_reproducible_and_answer_per_cell() {
    let dir = scratch("ensemble");
    let fiber = "[fixed]\nn_beads = 15\nk_bend = 10\nc0 = 0.2\nperiods = 3\n";
    let ensemble = |k: usize| format!("[sweep]\nensemble = {k}\n{fiber}perturb = 0.02\n");
    let sixteen = run_sweep_text(&dir, "sixteen", &ensemble(16));
    let rows = sorted_rows(&sixteen);
    assert_eq!(rows.iter().map(|r| r.number("seed")).collect::<Vec<_>>(), (0..16).map(|s| s as f64).collect::<Vec<_>>());
    let mut last: Vec<u64> = rows.iter().map(|r| r.outcome.lambda_last.to_bits()).collect();
    last.dedup();
    assert_eq!(last.len(), 16, "every member a different trajectory");
    let one_thread = dir.join("one-thread.h5");
    assert!(run_sweep(&dir.join("sixteen.toml").display().to_string(), &one_thread, &["--threads", "1"]).status.success());
    assert_eq!(format!("{:?}", comparable(&sixteen)), format!("{:?}", comparable(&one_thread)), "the same members on 1 and 2 threads");
    let plain = run_sweep_text(&dir, "plain", fiber);
    let trivial = run_sweep_text(&dir, "trivial", &format!("[sweep]\nensemble = 1\n{fiber}perturb = 0\n"));
    assert_eq!(format!("{:?}", comparable(&plain)), format!("{:?}", comparable(&trivial)), "ensemble = 1, perturb = 0 is the plain job");
    let drifts: Vec<fiber_core::Drift> = rows
        .iter()
        .map(|r| fiber_core::Drift {
            arrow: r.outcome.drift.arrow(),
            rate: r.outcome.drift_rate,
            rate_stderr: r.outcome.drift_rate_stderr,
            reached: r.outcome.reached(),
        })
        .collect();
    let rule = fiber_core::DriftRule::default();
    let all = rule.over_members(&drifts);
    // The error of 4 members, averaged over the 16's four disjoint quarters (one quarter's is too
    // noisy an estimate of its own), against the 16's: 2 for 1/√K (1 for no shrinking, 4 for 1/K).
    let quarters = drifts.chunks(4).map(|q| rule.over_members(q).mean.rate_stderr).sum::<f64>() / 4.0;
    let ratio = quarters / all.mean.rate_stderr;
    assert!(ratio > 1.4 && ratio < 2.8, "the error of 4 members over that of 16: {ratio} (1/√K: 2)");
    let table = String::from_utf8(fibersweep(&["table", &sixteen.display().to_string()]).stdout).unwrap();
    let cell = format!("{} {}/16 {:+.2}±{:.2}", all.mean.arrow.symbol(), all.agreeing(), all.mean.rate, all.mean.rate_stderr);
    assert!(table.contains("Ensembles") && table.contains(&cell), "{cell} in\n{table}");
    // The file keeps the cell's answer: one /ensembles row, over all 16 members, the table's.
    let stored = stored_ensembles(&sixteen);
    assert_eq!(stored.len(), 1);
    let e = stored[0];
    assert_eq!((e.job_id, e.members, e.failed, e.drift.arrow()), (0, 16, 0, all.mean.arrow));
    assert_eq!((e.drift_up as usize, e.drift_none as usize, e.drift_down as usize), (all.up, all.none, all.down));
    assert_eq!((e.drift_rate, e.drift_rate_stderr), (all.mean.rate, all.mean.rate_stderr));
    let classes: u32 = [e.class_rigid, e.class_1, e.class_2, e.class_3a, e.class_3b, e.class_3c1, e.class_3c2].iter().sum();
    assert_eq!(classes, 16, "every member ends in a class");
    // A plain sweep has no ensembles.
    assert!(!hdf5::File::open(&plain).unwrap().link_exists("ensembles"));
}

/// With another axis (here the tolerance), `fibersweep table` says in which cells the ensemble
/// answer is the same in every group: the statistical convergence of docs/sweeps.md.
#[test]
fn an_ensemble_at_two_tolerances_says_whether_its_answer_moved() {
    let dir = scratch("ensemble-tol");
    let text = "[sweep]\nensemble = 3\n[fixed]\nn_beads = 5\nc0 = 0.1\nperiods = 3\nperturb = 0.02\n[grid]\nk_bend = [2, 100]\ntol = [1e-5, 1e-6]\n";
    let out = run_sweep_text(&dir, "tol", text);
    let table = String::from_utf8(fibersweep(&["table", &out.display().to_string()]).stdout).unwrap();
    assert!(table.contains("tol=1e-5") && table.contains("tol=1e-6"), "{table}");
    let last = table.lines().last().unwrap();
    // k(B)* = 2 drifts ↑ by about 0.5°/rotation in both; k(B)* = 100 not at all.
    assert!(last.starts_with("the same answer in every group (tol=1e-5 | tol=1e-6") && last.contains(": 2 of 2 cells"), "{last}");
    // Two tolerances are two groups of cells: 4 /ensembles rows of 3 members.
    let stored = stored_ensembles(&out);
    assert_eq!(stored.iter().map(|e| e.members).collect::<Vec<_>>(), [3; 4]);
}

/// Rows of a results file by job id, in full (wall times, offsets, run and time included).
fn rows_by_id(path: &Path) -> std::collections::BTreeMap<u64, (JobRow, Vec<u64>)> {
    let results = Results::read(path).unwrap();
    results.rows.iter().map(|r| (r.job_id, (r.clone(), results.lambda_xz_of(r).iter().map(|x| x.to_bits()).collect()))).collect()
}

/// A sweep that grows by an axis value and by a new key (at its default for the jobs done) keeps
/// its finished jobs bit for bit under their ids and runs only the new ones; the file equals a
/// fresh run of the grown sweep job by job; shrinking is refused naming the jobs, unless
/// --prune; ids are never reused; shards grow alike and merge into the single run's file; and
/// `one --job OUT.h5 ID` reruns a grown job exactly.
#[test]
fn a_sweep_that_grows_keeps_its_finished_jobs_and_runs_only_the_new_ones() {
    let dir = scratch("grow");
    let sweep = dir.join("s.toml");
    let (s, out) = (sweep.display().to_string(), dir.join("s.h5"));
    let v1 = "[fixed]\nn_beads = 4\nk_bend = 10\nperiods = 1\n[grid]\nc0 = [inf, 0.5]\n";
    let v2 = "[fixed]\nn_beads = 4\nk_bend = 10\nperiods = 1\n[grid]\nc0 = [inf, 0.5, 0.2]\nk1 = [0.1, 0.3]\n";
    std::fs::write(&sweep, v1).unwrap();
    assert!(run_sweep(&s, &out, &[]).status.success());
    let before = rows_by_id(&out);
    // Not quiet: what a resume found is said on stderr.
    let resume = |output: &Path, extra: &[&str]| {
        let out = output.display().to_string();
        let done = fibersweep(&[&["run", s.as_str(), "-o", out.as_str()], extra].concat());
        (done.status.code(), stderr_of(&done))
    };
    std::fs::write(&sweep, v2).unwrap();
    let (code, stderr) = resume(&out, &[]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains("the sweep grew (")
            && stderr.contains("now jobs = 6; grid.c0 = [inf, 0.5, 0.2]; grid.k1 = [0.1, 0.3]")
            && stderr.contains("2 done jobs kept, 4 to run; 0 dropped"),
        "{stderr}"
    );
    let (_, again) = resume(&out, &[]);
    assert!(again.contains("complete: all 6 jobs are done and the file agrees with its journal"), "{again}");
    let after = rows_by_id(&out);
    assert_eq!(after.keys().copied().collect::<Vec<_>>(), (0..6).collect::<Vec<_>>());
    for (id, row) in &before {
        assert_eq!(format!("{:?}", after[id]), format!("{row:?}"), "finished job {id} unchanged, bit for bit");
    }
    // (inf, 0.1) and (0.5, 0.1) were jobs 0 and 1; the new jobs took 2–5 in grid order.
    let point = |id: u64| (after[&id].0.number("c0"), after[&id].0.number("k1"));
    assert_eq!((0..6).map(point).collect::<Vec<_>>(), [(f64::INFINITY, 0.1), (0.5, 0.1), (f64::INFINITY, 0.3), (0.5, 0.3), (0.2, 0.1), (0.2, 0.3)]);
    let new_runs: Vec<u32> = (0..6).map(|id| after[&id].0.outcome.run_index).collect();
    assert_eq!(new_runs, [0, 0, 1, 1, 1, 1], "only the new jobs ran in the second run");
    // Job by job (by parameters: a fresh run numbers the grid afresh), a fresh run of the grown sweep.
    let fresh = run_sweep_text(&dir, "fresh", v2);
    let by_point = |path: &Path| {
        let mut rows: Vec<String> = comparable(path).into_iter().map(|(r, series)| format!("{:?} {series:?}", JobRow { job_id: 0, ..r })).collect();
        rows.sort();
        rows
    };
    assert_eq!(by_point(&out), by_point(&fresh));
    let rerun = fibersweep(&["one", "--job", &out.display().to_string(), "5", "--json"]);
    assert!(rerun.status.success(), "{}", stderr_of(&rerun));
    let v: serde_json::Value = serde_json::from_slice(&rerun.stdout).unwrap();
    let lambda: Vec<u64> = v["lambda_xz"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap().to_bits()).collect();
    assert_eq!((v["c0"].as_f64(), v["k1"].as_f64(), &lambda), (Some(0.2), Some(0.3), &after[&5].1), "one --job OUT.h5 5 is grown job 5");

    // Shrinking: refused naming the jobs it would drop; --prune drops them and keeps the rest.
    std::fs::write(&sweep, v2.replace("0.5, ", "")).unwrap();
    let (code, stderr) = resume(&out, &[]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("no longer has 2 of its finished jobs: job 1 (c0=0.5 k1=0.1), job 3 (c0=0.5 k1=0.3)") && stderr.contains("--prune"), "{stderr}");
    let (_, pruned) = resume(&out, &["--prune"]);
    assert!(pruned.contains("4 done jobs kept, 0 to run; 2 dropped"), "{pruned}");
    // A value back again is a new job: the ids 1 and 3 are not reused.
    std::fs::write(&sweep, v2).unwrap();
    let (_, back) = resume(&out, &[]);
    assert!(back.contains("4 done jobs kept, 2 to run; 0 dropped"), "{back}");
    let ids: Vec<u64> = rows_by_id(&out).keys().copied().collect();
    assert_eq!(ids, [0, 2, 4, 5, 6, 7]);

    // Shards of v1 grown to v2 and merged: the file of the single grown run, job by job and id by id.
    std::fs::write(&sweep, v1).unwrap();
    let shards: Vec<PathBuf> = (0..2).map(|i| dir.join(format!("shard-{i}.h5"))).collect();
    let single = dir.join("single.h5");
    assert!(run_sweep(&s, &single, &[]).status.success());
    for (i, shard) in shards.iter().enumerate() {
        assert!(run_sweep(&s, shard, &["--shard", &format!("{i}/2")]).status.success());
    }
    std::fs::write(&sweep, v2).unwrap();
    assert!(run_sweep(&s, &single, &[]).status.success());
    for (i, shard) in shards.iter().enumerate() {
        let (_, grown) = resume(shard, &["--shard", &format!("{i}/2")]);
        assert!(grown.contains("1 done jobs kept, 2 to run; 0 dropped"), "shard {i}: {grown}");
    }
    let merged = dir.join("merged.h5");
    let m = fibersweep(&["merge", &merged.display().to_string(), &shards[0].display().to_string(), &shards[1].display().to_string()]);
    assert!(m.status.success(), "{}", stderr_of(&m));
    assert_eq!(format!("{:?}", comparable(&merged)), format!("{:?}", comparable(&single)));
}

/// A file written before 1.5 (when the default integrator was explicit Euler) is refused on
/// resume with the change that made the difference, not with a bare "another sweep".
#[test]
fn resume_of_a_file_of_the_previous_schema_names_what_changed() {
    let dir = scratch("old-schema");
    let out = run_sweep_text(&dir, "s", "[fixed]\nn_beads = 4\nk_bend = 10\nperiods = 1\n[grid]\nc0 = [inf, 0.5]\n");
    let sweep = dir.join("s.toml");
    // What a 1.5 file of the same sweep file looks like: its schema, and an identity of its own.
    {
        let file = hdf5::File::open_rw(&out).unwrap();
        file.attr("schema_version").unwrap().write_scalar(&"1.5".parse::<hdf5::types::VarLenUnicode>().unwrap()).unwrap();
    }
    let journal = std::fs::read(fiber_journal(&out)).unwrap();
    // The header: a magic line, then the identity as a u32 length and its 16 hex digits.
    let at = journal.iter().position(|b| *b == b'\n').unwrap() + 1 + 4;
    assert!(journal[at..at + 16].iter().all(u8::is_ascii_hexdigit), "the identity where the layout puts it");
    let mut old = journal.clone();
    old[at..at + 16].copy_from_slice(b"0123456789abcdef");
    std::fs::write(fiber_journal(&out), old).unwrap();
    let again = run_sweep(&sweep.display().to_string(), &out, &[]);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("results schema 1.5") && stderr.contains(sweep_runner::SCHEMA_CHANGE), "{stderr}");
}

/// An output that is an input (the sweep file of `run`, a shard of `merge`, under any spelling of
/// its path) is refused, with `--force` too, and the input is left as it was.
#[test]
fn an_output_that_is_an_input_is_refused_even_with_force() {
    let dir = scratch("input-output");
    let sweep = dir.join("s.toml");
    let text = std::fs::read_to_string(fixture("good/tiny.toml")).unwrap();
    std::fs::write(&sweep, &text).unwrap();
    let roundabout = dir.join("..").join(dir.file_name().unwrap()).join("s.toml");
    for out in [&sweep, &roundabout] {
        let done = fibersweep(&["run", &sweep.display().to_string(), "-o", &out.display().to_string(), "--force"]);
        let stderr = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("an input of this command") && stderr.contains("not even --force"), "{stderr}");
        assert_eq!(std::fs::read_to_string(&sweep).unwrap(), text, "the sweep file is untouched");
    }
    let shard = run_sweep_text(&dir, "s", &text);
    let before = std::fs::read(&shard).unwrap();
    let merged = fibersweep(&["merge", &shard.display().to_string(), &shard.display().to_string(), "--force"]);
    assert_eq!(merged.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&merged.stderr).contains("an input of this command"));
    assert_eq!(std::fs::read(&shard).unwrap(), before, "the shard is untouched");
}

#[test]
fn failed_jobs_are_kept_on_resume_unless_retried() {
    for (name, jobs) in [("one_job_fails", 3), ("faults", 2)] {
        let dir = scratch(&format!("retry-{name}"));
        let out = dir.join("fails.h5");
        let sweep = fixture(&format!("good/{name}.toml"));
        assert!(run_sweep(&sweep, &out, &[]).status.success());
        let failed_steps = |out: &Path| sorted_rows(out).iter().filter(|r| r.outcome.status == StatusCode::Failed).map(|r| r.outcome.steps).collect::<Vec<_>>();
        assert_eq!(failed_steps(&out).len(), 1, "{name}: one job fails, the others finish");
        let message = Results::read(&out).unwrap().messages.into_iter().find(|m| !m.is_empty()).unwrap();
        assert!(message.contains("step ") && message.contains("t = "), "{name}: the reason names step and time: {message}");
        let complete = format!("complete: all {jobs} jobs are done");
        for (extra, says) in [(&[][..], complete.as_str()), (&["--retry-failed"][..], "already done, 1 to run")] {
            let out_arg = out.display().to_string();
            let again = fibersweep(&[&["run", sweep.as_str(), "-o", out_arg.as_str()][..], extra].concat());
            let stderr = String::from_utf8_lossy(&again.stderr);
            assert!(again.status.success(), "{stderr}");
            assert!(stderr.contains(says), "{name} {extra:?}: {stderr}");
            assert_eq!(sorted_rows(&out).len(), jobs, "{name} {extra:?}: no job twice");
            assert_eq!(failed_steps(&out).len(), 1);
        }
    }
}

#[test]
fn a_corrupt_results_file_is_rebuilt_from_its_journal_and_a_corrupt_journal_is_named() {
    let dir = scratch("corrupt");
    let sweep = fixture("good/tiny.toml");
    let out = dir.join("tiny.h5");
    assert!(run_sweep(&sweep, &out, &[]).status.success());
    let before = comparable(&out);
    let whole = std::fs::read(&out).unwrap();
    std::fs::write(&out, &whole[..whole.len() / 2]).unwrap();
    let table = fibersweep(&["table", &out.display().to_string()]);
    assert!(table.status.code() == Some(2) && String::from_utf8_lossy(&table.stderr).contains("cannot read"), "a truncated file");
    std::fs::write(&out, b"\x89HDF\r\n\x1a\n truncated by a crash").unwrap();
    for cmd in ["table", "status"] {
        let done = fibersweep(&[cmd, &out.display().to_string()]);
        let text = format!("{}{}", String::from_utf8_lossy(&done.stdout), String::from_utf8_lossy(&done.stderr));
        assert!(!text.contains("panicked") && text.contains("cannot read"), "{cmd}: {text}");
    }
    assert!(run_sweep(&sweep, &out, &[]).status.success());
    assert_eq!(format!("{:?}", comparable(&out)), format!("{before:?}"), "rebuilt from the journal");
    // Another schema version: named, not misread.
    {
        let file = hdf5::File::open_rw(&out).unwrap();
        file.attr("schema_version").unwrap().write_scalar(&"0.9".parse::<hdf5::types::VarLenUnicode>().unwrap()).unwrap();
    }
    let table = fibersweep(&["table", &out.display().to_string()]);
    let stderr = String::from_utf8_lossy(&table.stderr);
    assert!(table.status.code() == Some(2) && stderr.contains("results schema 0.9, this fibersweep reads"), "{stderr}");
    // A truncated journal keeps the records before the cut; the resume reruns the rest.
    let journal = std::fs::read(fiber_journal(&out)).unwrap();
    std::fs::write(fiber_journal(&out), &journal[..journal.len() * 2 / 3]).unwrap();
    assert!(run_sweep(&sweep, &out, &[]).status.success());
    assert_eq!(format!("{:?}", comparable(&out)), format!("{before:?}"), "resumed from a truncated journal");
    std::fs::write(fiber_journal(&out), b"random bytes").unwrap();
    let done = run_sweep(&sweep, &out, &[]);
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(2));
    assert!(stderr.contains("not a fibersweep journal") && !stderr.contains("panicked"), "{stderr}");
}

fn fiber_journal(results: &Path) -> PathBuf {
    sweep_runner::results::journal::path_for(results)
}

/// SIGINT (Ctrl-C), and SIGHUP (the terminal of an ssh session that dropped) alike.
#[test]
fn sigint_and_sighup_stop_after_the_write_in_progress_and_say_how_to_resume() {
    for (name, signal) in [("sigint", libc::SIGINT), ("sighup", libc::SIGHUP)] {
        let dir = scratch(name);
        let sweep = dir.join("slow.toml");
        std::fs::write(&sweep, SLOW_SWEEP).unwrap();
        let out = dir.join("slow.h5");
        let child = Command::new(env!("CARGO_BIN_EXE_fibersweep"))
            .args(["run", &sweep.display().to_string(), "-o", &out.display().to_string(), "--threads", "1", "--quiet"])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(600));
        // `status` reads the journal while the sweep appends to it.
        let status = String::from_utf8_lossy(&fibersweep(&["status", &out.display().to_string()]).stdout).to_string();
        assert!(status.contains("jobs: 12; done ") && status.contains("incomplete"), "{status}");
        // SAFETY: signalling a child process of ours.
        unsafe { libc::kill(child.id() as libc::pid_t, signal) };
        let done = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(130), "{name}: {stderr}");
        assert!(stderr.contains("interrupted: ") && stderr.contains("of 12 jobs are done") && stderr.contains("resumes"), "{name}: {stderr}");
        assert!(!dir.join("slow.h5.lock").exists(), "{name}: the lock is released");
        let kept = Results::read(&out).unwrap().rows.len();
        assert!(kept < 12, "interrupted before the end");
        assert!(run_sweep(&sweep.display().to_string(), &out, &[]).status.success());
        assert_eq!(sorted_rows(&out).len(), 12);
    }
}

/// A disk that fills up mid-sweep (a 192 KiB tmpfs mounted by the test) stops the sweep with a
/// message; what was written stays readable; with room again, the same command completes the
/// sweep, equal to an uninterrupted run. Needs root for the mount: where it is refused, the test
/// says so and checks nothing.
#[test]
fn a_full_disk_stops_the_sweep_and_a_resume_with_room_completes_it() {
    let dir = scratch("full");
    let Some(mount) = small_tmpfs(&dir, "192k") else { return };
    let unmount = || Command::new("umount").arg(&mount).status();
    let sweep = dir.join("many.toml");
    let c0s: Vec<String> = (0..400).map(|i| format!("{}", 0.1 + i as f64 / 400.0)).collect();
    std::fs::write(&sweep, format!("[fixed]\nn_beads = 3\nk_bend = 10\nperiods = 0.5\nintegrator = \"rk4\"\ndt = 0.05\n[grid]\nc0 = [{}]\n", c0s.join(", ")))
        .unwrap();
    let (out, reference) = (mount.join("many.h5"), dir.join("reference.h5"));
    let full = run_sweep(&sweep.display().to_string(), &out, &["--threads", "1"]);
    let stderr = String::from_utf8_lossy(&full.stderr).to_string();
    let status = String::from_utf8_lossy(&fibersweep(&["status", &out.display().to_string()]).stdout).to_string();
    // Room again: the tmpfs grows; the same command resumes.
    let grown = Command::new("mount").args(["-o", "remount,size=64m"]).arg(&mount).status();
    let resumed = run_sweep(&sweep.display().to_string(), &out, &["--threads", "1"]);
    let resumed_stderr = String::from_utf8_lossy(&resumed.stderr).to_string();
    let compared = resumed.status.success().then(|| {
        (comparable(&out), {
            assert!(run_sweep(&sweep.display().to_string(), &reference, &["--threads", "1"]).status.success());
            comparable(&reference)
        })
    });
    let _ = unmount();
    assert_eq!(full.status.code(), Some(2), "the full disk must stop the sweep: {stderr}");
    assert!(stderr.contains("No space left") && stderr.contains("running the same command again resumes"), "{stderr}");
    assert!(status.contains("done ") && status.contains("missing "), "readable after the failure: {status}");
    assert!(grown.is_ok_and(|g| g.success()));
    let (got, want) = compared.unwrap_or_else(|| panic!("the resume failed: {resumed_stderr}"));
    assert_eq!(got.len(), 400);
    assert_eq!(format!("{got:?}"), format!("{want:?}"));
}

#[test]
fn output_that_cannot_be_written_is_refused_before_any_job() {
    let dir = scratch("unwritable");
    let not_a_dir = dir.join("a-file");
    std::fs::write(&not_a_dir, b"").unwrap();
    for out in [not_a_dir.join("out.h5"), PathBuf::from("/proc/fibersweep/out.h5")] {
        let started = std::time::Instant::now();
        let done = run_sweep(&fixture("good/tiny.toml"), &out, &[]);
        let stderr = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(2), "{}: {stderr}", out.display());
        assert!(stderr.contains("cannot create"), "{stderr}");
        assert!(started.elapsed().as_secs_f64() < 1.0, "no job ran first");
    }
}

/// Every record of a results file by job id, with what legitimately differs between runs (wall
/// times, where a job's series sit in the file) taken out; as text, so that NaN equals NaN (f64's
/// Debug prints the shortest text that reads back to the same bits).
fn records(path: &Path) -> Vec<String> {
    let mut records: Vec<Record> = Contents::read(path).unwrap().records;
    records.sort_by_key(|r| r.row.job_id);
    records
        .into_iter()
        .map(|mut r| {
            r.row.outcome = r.row.outcome.placed_nowhere();
            format!("{r:?}")
        })
        .collect()
}

#[test]
fn shards_merge_into_what_a_single_run_writes() {
    let dir = scratch("shards");
    let sweep = fixture("good/tiny.toml");
    let whole = dir.join("whole.h5");
    assert!(run_sweep(&sweep, &whole, &[]).status.success());
    let shards: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("shard-{i}.h5"))).collect();
    for (i, shard) in shards.iter().enumerate() {
        let done = run_sweep(&sweep, shard, &["--shard", &format!("{i}/3")]);
        assert!(done.status.success(), "{}", stderr_of(&done));
    }
    // Each shard holds a share, the shares partition the jobs.
    let counts: Vec<usize> = shards.iter().map(|s| records(s).len()).collect();
    assert_eq!(counts.iter().sum::<usize>(), 8, "{counts:?}");
    assert!(counts.iter().all(|&c| c >= 2), "balanced: {counts:?}");
    let status = fibersweep(&["status", &shards[1].display().to_string()]);
    assert!(String::from_utf8_lossy(&status.stdout).contains("shard 1/3"), "{}", String::from_utf8_lossy(&status.stdout));
    let valid = Command::new("python3").arg(workspace().join("scripts/validate_results.py")).arg(&shards[1]).arg("--complete").output().unwrap();
    assert!(valid.status.success(), "a shard's file is a valid results file: {}", String::from_utf8_lossy(&valid.stdout));

    let path = |p: &Path| p.display().to_string();
    let merged = dir.join("merged.h5");
    let merge = |out: &Path, files: &[&PathBuf], extra: &[&str]| {
        let mut args = vec!["merge".to_string(), path(out)];
        args.extend(files.iter().map(|f| path(f)));
        args.extend(extra.iter().map(|s| s.to_string()));
        fibersweep(&args.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let done = merge(&merged, &[&shards[2], &shards[0], &shards[1]], &[]);
    assert!(done.status.success(), "{}", stderr_of(&done));
    assert_eq!(records(&merged), records(&whole), "the merged file equals a single run, bit for bit but wall times");
    let rows: Vec<u64> = Results::read(&merged).unwrap().rows.iter().map(|r| r.job_id).collect();
    assert_eq!(rows, (0..8).collect::<Vec<_>>(), "in job-id order");
    let valid = Command::new("python3").arg(workspace().join("scripts/validate_results.py")).arg(&merged).arg("--complete").output().unwrap();
    assert!(valid.status.success(), "{}", String::from_utf8_lossy(&valid.stdout));
    let status = fibersweep(&["status", &path(&merged)]);
    assert!(String::from_utf8_lossy(&status.stdout).contains("complete: "), "{}", String::from_utf8_lossy(&status.stdout));

    // Refused, by name: a missing shard, a duplicate, another sweep, an existing output.
    let refused = |out: std::process::Output, expected: &str| {
        assert!(!out.status.success(), "expected a refusal mentioning {expected:?}");
        assert!(stderr_of(&out).contains(expected), "expected {expected:?} in: {}", stderr_of(&out));
    };
    let missing: Vec<u64> = Contents::read(&shards[1]).unwrap().records.iter().map(|r| r.row.job_id).collect();
    let listed = missing.iter().map(|id| id.to_string()).collect::<Vec<_>>();
    let out = merge(&dir.join("m1.h5"), &[&shards[0], &shards[2]], &[]);
    refused(out, &format!("{} of 8 jobs are missing", missing.len()));
    refused(merge(&dir.join("m2.h5"), &[&shards[0], &shards[1], &shards[1]], &[]), &format!("job {} is in", missing[0]));
    let other = dir.join("other.h5");
    assert!(run_sweep(&fixture("good/defaults.toml"), &other, &[]).status.success());
    refused(merge(&dir.join("m3.h5"), &[&shards[0], &other], &[]), "only shards of one sweep merge");
    refused(merge(&merged, &[&shards[0]], &[]), "exists");

    // --partial merges what is there and lists the rest; running the sweep on it runs only those.
    let partial = dir.join("partial.h5");
    let done = merge(&partial, &[&shards[0], &shards[2]], &["--partial"]);
    assert!(done.status.success(), "{}", stderr_of(&done));
    let said = String::from_utf8_lossy(&done.stdout).into_owned();
    assert!(listed.iter().all(|id| said.contains(id.as_str())) && said.contains("missing"), "{said}");
    let resumed = fibersweep(&["run", &sweep, "-o", &path(&partial)]);
    assert!(stderr_of(&resumed).contains(&format!("{} to run", missing.len())), "{}", stderr_of(&resumed));
    assert_eq!(records(&partial), records(&whole));
}

/// The statistical convergence of a chaotic cell's answer (about 5 minutes: `--ignored`):
/// `sweeps/chaos-convergence.toml`, two ar ≈ 50 cells at tol 1e-6 and 1e-7, the k(B)* = 20 one
/// chaotic at both; each answer the same at both tolerances.
#[test]
#[ignore]
fn a_chaotic_cell_s_ensemble_answer_is_the_same_at_tol_and_a_tenth_of_it() {
    let dir = scratch("chaos-convergence");
    let out = dir.join("chaos-convergence.h5");
    let done = run_sweep(&workspace().join("sweeps/chaos-convergence.toml").display().to_string(), &out, &[]);
    assert!(done.status.success(), "{}", stderr_of(&done));
    let stored = stored_ensembles(&out);
    let rows = Results::read(&out).unwrap().rows;
    let cell = |k_bend: f64, tol: f64| {
        let at = |id: u64| rows.iter().find(|r| r.job_id == id).unwrap();
        *stored.iter().find(|e| at(e.job_id).number("k_bend") == k_bend && at(e.job_id).number("tol") == tol).unwrap()
    };
    use sweep_runner::results::ensemble::Regime;
    assert_eq!((cell(20.0, 1e-6).regime, cell(20.0, 1e-7).regime), (Regime::Chaotic, Regime::Chaotic));
    let table = String::from_utf8(fibersweep(&["table", &out.display().to_string()]).stdout).unwrap();
    assert!(table.lines().last().unwrap().ends_with(": 2 of 2 cells"), "{table}");
}

/// A cell's members may land in different shards: each shard's `/ensembles` answers for its own
/// members, and the merge answers for all of them, as the single run does.
#[test]
fn merged_shards_answer_for_every_member_of_a_cell() {
    let dir = scratch("ensemble-shards");
    let sweep = fixture("good/ensemble.toml");
    let whole = dir.join("whole.h5");
    assert!(run_sweep(&sweep, &whole, &[]).status.success());
    let shards: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("shard-{i}.h5"))).collect();
    let mut members_in_shards = 0;
    for (i, shard) in shards.iter().enumerate() {
        assert!(run_sweep(&sweep, shard, &["--shard", &format!("{i}/3")]).status.success());
        members_in_shards += stored_ensembles(shard).iter().map(|e| e.members).sum::<u32>();
    }
    assert_eq!(members_in_shards, 16, "every member answered for once, in its shard");
    let merged = dir.join("merged.h5");
    let mut args = vec!["merge".to_string(), merged.display().to_string()];
    args.extend(shards.iter().map(|s| s.display().to_string()));
    let done = fibersweep(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(done.status.success(), "{}", stderr_of(&done));
    let (single, joined) = (stored_ensembles(&whole), stored_ensembles(&merged));
    assert_eq!(single.len(), 4);
    assert_eq!(format!("{joined:?}"), format!("{single:?}"), "the merge answers as the single run");
}

#[test]
fn a_slurm_shard_comes_from_the_array_or_says_what_is_missing() {
    let dir = scratch("slurm-shard");
    let sweep = fixture("good/tiny.toml");
    let out = dir.join("shard.h5");
    let bare = Command::new(env!("CARGO_BIN_EXE_fibersweep"))
        .args(["run", &sweep, "-o", &out.display().to_string(), "--shard", "slurm"])
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert!(!bare.status.success() && stderr_of(&bare).contains("SLURM_ARRAY_TASK_ID is not set"), "{}", stderr_of(&bare));
    // Task 7 of an array 5–8 is shard 2 of 4, with the CPUs Slurm gave it.
    let task = Command::new(env!("CARGO_BIN_EXE_fibersweep"))
        .args(["run", &sweep, "-o", &out.display().to_string(), "--shard", "slurm"])
        .envs([("SLURM_ARRAY_TASK_ID", "7"), ("SLURM_ARRAY_TASK_MIN", "5"), ("SLURM_ARRAY_TASK_COUNT", "4"), ("SLURM_CPUS_PER_TASK", "1")])
        .output()
        .unwrap();
    assert!(task.status.success(), "{}", stderr_of(&task));
    let explicit = dir.join("explicit.h5");
    assert!(run_sweep(&sweep, &explicit, &["--shard", "2/4"]).status.success());
    assert_eq!(records(&out), records(&explicit));
    let status = fibersweep(&["status", &out.display().to_string()]);
    assert!(String::from_utf8_lossy(&status.stdout).contains("shard 2/4"));
    // A shard resumed as another shard is refused.
    let wrong = run_sweep(&sweep, &out, &["--shard", "1/4"]);
    assert!(!wrong.status.success() && stderr_of(&wrong).contains("shard = 1/4"), "{}", stderr_of(&wrong));
    for bad in ["4/4", "x/2", "3"] {
        let out = run_sweep(&sweep, &dir.join("bad.h5"), &["--shard", bad]);
        assert!(!out.status.success() && stderr_of(&out).contains("expected I/N"), "{bad}: {}", stderr_of(&out));
    }
}

#[test]
fn a_sweep_keeps_each_job_s_classes_and_on_request_its_last_rotation() {
    let dir = scratch("classes");
    let sweep = |extra: &str| {
        format!(
            "[sweep]\nrecord = \"last_rotation\"\n{extra}[fixed]\nn_beads = 15\nk1 = 0.1\nk2 = 0.1\nc0 = inf\nperiods = 3\nintegrator = \"bs32\"\ntol = 1e-6\nsolver = \"chain\"\n[grid]\nk_bend = [20, 70]\n"
        )
    };
    let out = run_sweep_text(&dir, "classes", &sweep(""));
    let records = Contents::read(&out).unwrap().records;
    let by_k = |k: f64| records.iter().find(|r| r.row.number("k_bend") == k).unwrap();
    let t_cross = series_index("series/t_cross");
    for (k, class) in [(20.0, Class::PureSTurn), (70.0, Class::Springy)] {
        let r = by_k(k);
        let o = &r.row.outcome;
        // Figs. 14 and 13: every half rotation in the flow-gradient plane is of the one class.
        assert_eq!(o.class_last.class(), Some(class), "k(B)* = {k}");
        assert_eq!((o.count_of(class), o.class_last_streak), (6, 6), "k(B)* = {k}: 3 rotations, 6 half rotations");
        assert_eq!(o.check_class_last, ClassCode::NONE, "not checked");
        let codes = &r.series[series_index("series/class")];
        assert_eq!(codes[0], 0.0, "the start ends no half rotation");
        assert!(codes[1..].iter().all(|c| *c == class.code() as f64));
        // The last rotation's snapshots: between its first and last crossing, every bead's x, y, z.
        let crossings = &r.series[t_cross];
        let times = &r.series[series_index("series/snapshot_t")];
        assert!(o.snapshot_count > 100 && o.xyz_count == 3 * 15 * o.snapshot_count, "{} snapshots", o.snapshot_count);
        assert!(times.iter().all(|t| (crossings[crossings.len() - 3]..=crossings[crossings.len() - 1]).contains(t)));
        let xyz = &r.series[series_index("series/snapshot_xyz")];
        // C = ∞: the fiber stays in the XY plane (to round-off, grown to under 10⁻⁷σ in three rotations).
        assert!(xyz.chunks(3).all(|p| p[2].abs() < 1e-6), "C = ∞: the fiber stays in the XY plane");
    }
    let table = fibersweep(&["table", &out.display().to_string()]);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(text.contains("Table III") && text.contains("3C2=") && text.contains("3A="), "{text}");
    // h5py reads the enum series and the snapshots: the schema, Table III and a Figs. 13–17 plot.
    for (script, args) in [("validate_results.py", vec!["--complete"]), ("table3.py", vec!["--counts"]), ("figs13_17.py", vec!["--job", "1", "-o"])] {
        let mut args: Vec<String> = args.into_iter().map(str::to_string).collect();
        if script == "figs13_17.py" {
            args.push(dir.join("job1.png").display().to_string());
        }
        let done = Command::new("python3").arg(workspace().join("scripts").join(script)).arg(&out).args(&args).output().expect("python3 runs");
        assert!(done.status.success(), "{script}: {}{}", String::from_utf8_lossy(&done.stdout), String::from_utf8_lossy(&done.stderr));
        if script == "table3.py" {
            let text = String::from_utf8_lossy(&done.stdout);
            assert!(text.contains("3C2=") && text.contains("last 3A x6"), "{text}");
        }
    }
    assert!(std::fs::metadata(dir.join("job1.png")).unwrap().len() > 1000);
    // The thresholds are the sweep's: at a turn hook of 100°, k(B)* = 70's 138° bend is an S-turn.
    let lowered = run_sweep_text(&dir, "lowered", &sweep("[classify]\nturn_hook = 100\n"));
    let rows = sorted_rows(&lowered);
    assert!(rows.iter().all(|r| r.outcome.class_last.class() == Some(Class::PureSTurn)));
    let attr: f64 = hdf5::File::open(&lowered).unwrap().attr("classify_turn_hook").unwrap().read_scalar().unwrap();
    assert_eq!(attr, 100.0);
    // An ordinary sweep keeps no snapshots.
    let plain = run_sweep_text(&dir, "plain", &sweep("").replace("record = \"last_rotation\"\n", ""));
    assert!(sorted_rows(&plain)
        .iter()
        .all(|r| r.outcome.snapshot_count == 0 && r.outcome.xyz_count == 0 && r.outcome.count_of(Class::PureSTurn) + r.outcome.count_of(Class::Springy) == 6));
}

/// `stress = "on"`: `one --json` has a stress entry per rotation aligned with `period` and one
/// per crossing, their mean; a sweep stores the same means in `/jobs` and the per-rotation values as
/// series, bit for bit; off, the columns are NaN and the series NaN per rotation.
#[test]
fn the_fiber_s_stress_is_reported_and_stored_as_one_computes_it() {
    let dir = scratch("stress");
    let text = "[fixed]\nn_beads = 8\nk1 = 0.1\nk2 = 0.1\nperiods = 3\nc0 = inf\nflow = \"simple\"\n[grid]\nk_bend = [10, 2500]\nstress = [\"off\", \"on\"]\n";
    let out = run_sweep_text(&dir, "stress", text);
    let results = Results::read(&out).unwrap();
    let reader = sweep_runner::results::reader::Reader::open(&out).unwrap();
    let eta_series = reader.series(series_index("series/eta_p")).unwrap();
    for row in &results.rows {
        let k = row.number("k_bend").to_string();
        let on = row.param("stress") == &Value::Choice("on");
        let (offset, count) = row.outcome.span(sweep_runner::results::Per::Rotation);
        let stored = &eta_series[offset as usize..(offset + count) as usize];
        if !on {
            assert!(row.outcome.eta_p_mean.is_nan() && row.outcome.stress_evaluations == 0 && stored.iter().all(|x| x.is_nan()));
            continue;
        }
        let done =
            fibersweep(&["one", "--n-beads", "8", "--k1", "0.1", "--k2", "0.1", "--periods", "3", "--c0", "inf", "--k-bend", &k, "--stress", "on", "--json"]);
        assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
        let v: serde_json::Value = serde_json::from_slice(&done.stdout).unwrap();
        let each = v["stress_each"].as_array().unwrap();
        assert_eq!(each.len(), v["period"].as_array().unwrap().len());
        assert_eq!(v["stress_crossings"].as_array().unwrap().len(), v["lambda_xz"].as_array().unwrap().len());
        let eta: Vec<f64> = each.iter().map(|e| e["eta_p"].as_f64().unwrap()).collect();
        assert_eq!(eta.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), stored.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
        // The mean of the rotations after the start-up that `stress_cut` counts (at most half).
        let mean = v["stress_mean"]["eta_p"].as_f64().unwrap();
        let cut = v["stress_cut"]["eta_p"].as_u64().unwrap() as usize;
        assert!(cut <= eta.len() / 2);
        assert!((mean - eta[cut..].iter().sum::<f64>() / (eta.len() - cut) as f64).abs() < 1e-12 * mean.abs());
        assert_eq!(mean.to_bits(), row.outcome.eta_p_mean.to_bits());
        for e in each {
            let (xx, yy, zz, xy) = (e["xx"].as_f64().unwrap(), e["yy"].as_f64().unwrap(), e["zz"].as_f64().unwrap(), e["xy"].as_f64().unwrap());
            // Simple shear: γ̇ = 1 (N1 and N2 are averaged as themselves, so to round-off of S).
            let scale = 1e-12 * (xx.abs() + yy.abs() + zz.abs() + xy.abs());
            assert_eq!(e["eta_p"].as_f64().unwrap(), xy);
            assert!((e["n1"].as_f64().unwrap() - (xx - yy)).abs() < scale && (e["n2"].as_f64().unwrap() - (yy - zz)).abs() < scale, "{e}");
        }
        assert!(v["stress_evaluations"].as_u64().unwrap() > 2 * v["steps"].as_u64().unwrap());
        assert_eq!(v["stress_evaluations"].as_u64().unwrap(), row.outcome.stress_evaluations);
    }
    // The table shows the stress beside Table II.
    let table = fibersweep(&["table", &out.display().to_string()]);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(text.contains("η_p = S_xy/γ̇") && text.contains("N1/γ̇"), "{text}");
}

/// A sweep of 10⁴ tiny jobs killed (SIGKILL) once its journal is half the uninterrupted run's,
/// then resumed: the resume rebuilds the results file from the journal a batch at a time, and the
/// file equals the uninterrupted one, every job once (the 10⁶-job version with its peak memory:
/// `python3 scripts/bench_runner.py --million`).
#[test]
fn ten_thousand_jobs_killed_half_way_resume_to_the_uninterrupted_file() {
    let dir = scratch("kill-ten-thousand");
    let sweep = dir.join("tiny.toml");
    let c0s: Vec<String> = (0..10_000).map(|i| format!("{}", 0.1 + i as f64 / 10_000.0)).collect();
    std::fs::write(&sweep, format!("[fixed]\nn_beads = 2\nk_bend = 10\nintegrator = \"euler\"\ndt = 0.01\nt_max = 0.3\n[grid]\nc0 = [{}]\n", c0s.join(", ")))
        .unwrap();
    let sweep = sweep.display().to_string();
    let (reference, out) = (dir.join("reference.h5"), dir.join("killed.h5"));
    assert!(run_sweep(&sweep, &reference, &["--threads", "2"]).status.success());
    let whole = std::fs::metadata(dir.join("reference.h5.journal")).unwrap().len();
    let journal = dir.join("killed.h5.journal");
    let mut child =
        Command::new(env!("CARGO_BIN_EXE_fibersweep")).args(["run", &sweep, "-o", &out.display().to_string(), "--threads", "2", "--quiet"]).spawn().unwrap();
    while child.try_wait().unwrap().is_none() && std::fs::metadata(&journal).map_or(0, |m| m.len()) < whole / 2 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert!(child.try_wait().unwrap().is_none(), "the sweep ended before it was half way: kill it sooner");
    child.kill().unwrap();
    child.wait().unwrap();
    let partial = sweep_runner::results::journal::index(&journal).unwrap().jobs.len();
    assert!(partial > 1000 && partial < 10_000, "killed with {partial} jobs in the journal");
    let done = run_sweep(&sweep, &out, &["--threads", "2"]);
    assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    let (a, b) = (comparable(&reference), comparable(&out));
    assert_eq!(b.len(), 10_000, "every job once");
    assert_eq!(format!("{a:?}"), format!("{b:?}"), "the resumed file differs from the uninterrupted one");
}

/// What a user reads is in the project's words: `one` states the drift verdict its rule gives; an
/// option that does nothing without `--json` is refused; the hints a mistaken sweep or point file
/// gets; the messages for a missing results file, a sweep file given as one, a fiber too large for
/// the dense solve; a sweep with interactions is not compared with the paper's free-draining cells.
#[test]
fn what_a_user_reads_names_the_verdict_the_fix_and_the_file() {
    let dir = scratch("words");
    let one = fibersweep(&["one", "--k-bend", "10", "--c0", "0.2", "--periods", "3"]);
    let text = String::from_utf8_lossy(&one.stdout);
    let json: serde_json::Value = serde_json::from_slice(&fibersweep(&["one", "--k-bend", "10", "--c0", "0.2", "--periods", "3", "--json"]).stdout).unwrap();
    let rate = json["drift_rate"].as_f64().unwrap();
    assert_eq!(json["drift"], "up");
    assert!(text.contains(&format!("drift: ↑ up, {rate:+.4} ±")) && text.contains("factorizations"), "{text}");
    assert!(json["wall_time"].as_f64().is_some_and(|w| w > 0.0));
    let samples = fibersweep(&["one", "--k-bend", "10", "--c0", "0.2", "--samples", "5"]);
    assert_eq!(samples.status.code(), Some(2));
    assert!(stderr_of(&samples).contains("--json"), "{}", stderr_of(&samples));
    let cases = [
        ("section.toml", "[fixd]\nk_bend = 1\n", "did you mean `fixed`?"),
        ("flag.toml", "[sweep]\nconverged = true\n[fixed]\nk_bend = 1\nc0 = 1\n", "did you mean `converge`?"),
        ("quoted.toml", "[fixed]\nk_bend = 1\nc0 = \"inf\"\n", "without quotes"),
    ];
    for (name, text, says) in cases {
        std::fs::write(dir.join(name), text).unwrap();
        let done = fibersweep(&["run", dir.join(name).to_str().unwrap(), "--dry-run"]);
        assert!(done.status.code() == Some(2) && stderr_of(&done).contains(says), "{name}: {}", stderr_of(&done));
    }
    // Every problem of a file is reported, each on its own line naming the file and the key.
    let many = dir.join("many.toml");
    std::fs::write(&many, "[fixd]\n[sweep]\nconverged = true\n[fixed]\nk_bnd = 1\nc0 = \"inf\"\n[grid]\nperiods = []\n").unwrap();
    let done = fibersweep(&["run", many.to_str().unwrap(), "--dry-run"]);
    let told: Vec<String> = stderr_of(&done).lines().filter(|l| l.contains("many.toml: `")).map(str::to_string).collect();
    assert_eq!(done.status.code(), Some(2));
    for says in [
        "`fixd`: unknown section",
        "`sweep.converged`: unknown key",
        "`fixed.k_bnd`: unknown key",
        "`fixed.c0`: expected a number",
        "`grid.periods`: empty axis",
    ] {
        assert!(told.iter().any(|l| l.contains(says)), "{says}: {told:?}");
    }
    assert_eq!(told.len(), 5, "{told:?}");
    // 15.0 is a count, true switches the stress on; a section in a point file is named as such.
    std::fs::write(dir.join("point.toml"), "n_beads = 5.0\nk_bend = 10\nc0 = 1\nperiods = 1\nstress = true\n").unwrap();
    let point: serde_json::Value =
        serde_json::from_slice(&fibersweep(&["one", "--sweep-point", dir.join("point.toml").to_str().unwrap(), "--json"]).stdout).unwrap();
    assert_eq!((point["n_beads"].as_u64(), point["stress"].as_str()), (Some(5), Some("on")));
    std::fs::write(dir.join("sectioned.toml"), "[fixed]\nk_bend = 10\n").unwrap();
    let sectioned = fibersweep(&["one", "--sweep-point", dir.join("sectioned.toml").to_str().unwrap()]);
    assert!(stderr_of(&sectioned).contains("without sections") && !stderr_of(&sectioned).contains("did you mean"), "{}", stderr_of(&sectioned));
    let missing = fibersweep(&["status", dir.join("nosuch.h5").to_str().unwrap()]);
    assert!(stderr_of(&missing).contains("no such results file") && !stderr_of(&missing).contains(".journal"), "{}", stderr_of(&missing));
    let toml_as_results = fibersweep(&["table", &fixture("good/tiny.toml")]);
    assert!(
        stderr_of(&toml_as_results).contains("not an HDF5 file") && stderr_of(&toml_as_results).contains("fibersweep run"),
        "{}",
        stderr_of(&toml_as_results)
    );
    let huge = fibersweep(&["one", "--n-beads", "100000", "--k-bend", "10", "--c0", "0.2", "--solver", "lu"]);
    assert!(stderr_of(&huge).contains("`solver` = \"chain\""), "{}", stderr_of(&huge));
    // The paper's fiber with interactions is not the paper's model: no agreement is claimed.
    let rpy = run_sweep_text(&dir, "rpy", "[fixed]\nperiods = 1\nhydrodynamics = \"rpy\"\n[grid]\nk_bend = [10, 100]\nc0 = [inf, 0.1]\n");
    let table = String::from_utf8_lossy(&fibersweep(&["table", rpy.to_str().unwrap()]).stdout).into_owned();
    assert!(table.contains("Not the paper's fiber and model") && !table.contains("agrees with the paper"), "{table}");
    // A simple-shear sweep's table prints no parabolic column of dashes.
    assert!(table.contains("(fitted slope; its standard error is in the file), simple shear:") && !table.contains("/-"), "{table}");
    // A different sweep into an existing output is pointed to another -o.
    let other = dir.join("other.toml");
    std::fs::write(&other, "[fixed]\nperiods = 1\nhydrodynamics = \"rpy\"\n[grid]\nk_bend = [20]\nc0 = [inf]\n").unwrap();
    let into = run_sweep(other.to_str().unwrap(), &rpy, &[]);
    assert!(stderr_of(&into).contains("another -o"), "{}", stderr_of(&into));
}

/// A long interacting fiber (N = 60: `auto` takes krylov, whose sums run on the spare threads of
/// the job's pool) and a short one: `--threads 1` and `--threads 2` write the same `/jobs` rows and
/// series, bit for bit but wall times, and the long job's row names the way it took.
#[test]
fn a_long_fiber_s_job_is_the_same_on_one_thread_and_on_two() {
    let dir = scratch("krylov-threads");
    let sweep = dir.join("long.toml");
    std::fs::write(&sweep, "[fixed]\nk_bend = 100\nc0 = inf\nhydrodynamics = \"rpy\"\nperiods = 0.5\n\n[grid]\nn_beads = [60, 12]\n").unwrap();
    let mut files = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("long-{threads}.h5"));
        let done = run_sweep(&sweep.display().to_string(), &out, &["--threads", threads]);
        assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
        // Debug prints every number to round trip, and NaN as NaN.
        files.push(format!("{:?}", comparable(&out)));
    }
    assert_eq!(files[0], files[1], "the same rows and series on 1 and 2 threads");
    let rows = Results::read(&dir.join("long-1.h5")).unwrap().rows;
    let solver = |n| rows.iter().find(|r| r.param("n_beads") == &Value::Count(n)).map(|r| r.param("solver").clone());
    assert_eq!((solver(60), solver(12)), (Some(Value::Choice("krylov")), Some(Value::Choice("lu"))));
    assert!(rows.iter().any(|r| r.outcome.krylov_iterations > 0 && r.outcome.preconditioner_factorizations > 0));
}

/// The elastoviscous number as a sweep axis: `mu_bar` sets each job's k_bend = 3 N⁴ ℓ² / μ̄ and is
/// stored as given; a sweep by k_bend stores its μ̄ (the paper's N = 15 fiber: 218 700 / k(B)*);
/// both at once, or neither, are refused naming the key.
#[test]
fn the_elastoviscous_number_is_an_axis_and_a_column() {
    let dir = scratch("mu-bar");
    let by_mu = run_sweep_text(&dir, "by-mu", "[fixed]\nperiods = 1\nc0 = inf\n[grid]\nmu_bar = [729, 2187]\n");
    for row in sorted_rows(&by_mu) {
        let mu = row.number("mu_bar");
        assert!([729.0, 2187.0].contains(&mu));
        assert!((row.number("k_bend") - 3.0 * 15f64.powi(4) * 1.44 / mu).abs() < 1e-9, "job {}: k_bend {}", row.job_id, row.number("k_bend"));
    }
    let by_k = run_sweep_text(&dir, "by-k", "[fixed]\nperiods = 1\nc0 = inf\n[grid]\nk_bend = [300]\n");
    assert!((sorted_rows(&by_k)[0].number("mu_bar") - 729.0).abs() < 1e-9);
    // μ̄ in slender-body theory's terms (ε the bead's radius over L): it is the stored
    // `mu_bar_slender`, and its k(B)* = 8 L⁴/(ℓ c μ̄), L = 18, c = ln 1296 − 1.
    let slender = run_sweep_text(&dir, "slender", "[fixed]\nperiods = 1\nc0 = inf\nmu_bar_definition = \"slender-radius\"\n[grid]\nmu_bar = [306.4]\n");
    let row = &sorted_rows(&slender)[0];
    assert!((row.outcome.mu_bar_slender - 306.4).abs() < 1e-9 && row.param("mu_bar_definition") == &Value::Choice("slender-radius"));
    assert!((row.number("k_bend") - 8.0 * 18f64.powi(4) / (1.2 * (1296f64.ln() - 1.0) * 306.4)).abs() < 1e-9);
    for (name, text, says) in [
        ("both", "[fixed]\nperiods = 1\nc0 = inf\nk_bend = 10\n[grid]\nmu_bar = [729]\n", "`mu_bar`"),
        ("neither", "[fixed]\nperiods = 1\nc0 = inf\n", "`k_bend`: missing"),
    ] {
        std::fs::write(dir.join(format!("{name}.toml")), text).unwrap();
        let done = fibersweep(&["run", dir.join(format!("{name}.toml")).to_str().unwrap(), "--dry-run"]);
        assert!(done.status.code() == Some(2) && stderr_of(&done).contains(says), "{name}: {}", stderr_of(&done));
    }
}

/// A run in extensional flow reads as one: its start on the compressional axis and its μ̄, its
/// stress over windows of 1/ε̇, no crossing table, drift or "before all rotations" (the fiber does
/// not rotate); c0 refused there.
#[test]
fn an_extensional_run_says_what_it_is() {
    let done = fibersweep(&[
        "one",
        "--flow",
        "extensional",
        "--n-beads",
        "10",
        "--mu-bar",
        "150",
        "--bend0",
        "1e-4",
        "--bend-shape",
        "s",
        "--t-max",
        "2",
        "--stress",
        "on",
    ]);
    let text = String::from_utf8_lossy(&done.stdout);
    assert!(done.status.success(), "{}", stderr_of(&done));
    assert!(text.contains("compressional axis") && text.contains("as an S") && text.contains("μ̄ = 150"), "{text}");
    assert!(text.contains("planar extensional viscosity") && text.contains("t =   1 to   2: η_E = +356.4"), "{text}");
    assert!(!text.contains("crossing") && !text.contains("drift") && !text.contains("rotations were seen"), "{text}");
    let with_c0 = fibersweep(&["one", "--flow", "extensional", "--k-bend", "100", "--c0", "0.5", "--t-max", "2"]);
    assert!(with_c0.status.code() == Some(2) && stderr_of(&with_c0).contains("`c0`"), "{}", stderr_of(&with_c0));
    // A sweep of them runs, and `table` (Tables II and III, of rotating fibers) says why it has none.
    let dir = scratch("extension");
    let out =
        run_sweep_text(&dir, "ext", "[fixed]\nflow = \"extensional\"\nn_beads = 10\nt_max = 2\nbend0 = 1e-4\nstress = \"on\"\n[grid]\nmu_bar = [100, 150]\n");
    let rows = sorted_rows(&out);
    assert!(rows.len() == 2 && rows.iter().all(|r| r.number("c0").is_nan() && r.param("flow") == &Value::Choice("extensional")));
    // Its stress over windows of 1/ε̇: still nearly straight on the compressional axis, the rigid
    // rod's (S_xx − S_yy)/ε̇ = 3 Σ y_k² = 1.44 · 10 · 99 / 4; no shear viscosity, no rotations.
    for r in &rows {
        let o = &r.outcome;
        assert!((o.n1_mean / 356.4 - 1.0).abs() < 1e-3 && o.intrinsic_viscosity.is_nan() && o.rotation_count == 0, "{o:?}");
    }
    let table = fibersweep(&["table", out.to_str().unwrap()]);
    assert!(table.status.code() == Some(2) && stderr_of(&table).contains("extensional flow"), "{}", stderr_of(&table));
    let valid = Command::new("python3").arg(workspace().join("scripts/validate_results.py")).arg(&out).arg("--complete").output().unwrap();
    assert!(valid.status.success(), "{}{}", String::from_utf8_lossy(&valid.stdout), String::from_utf8_lossy(&valid.stderr));
}

/// A fiber given in SI units: its beads, spacing and stiffnesses are the formulas' (N from the
/// aspect ratio, k(B)* = E I/(π η γ̇ ℓ d⁴), G J = E I/(1 + ν), computed here by hand), its run is its
/// dimensionless twin's bit for bit (every result but the SI columns), and its results in SI units
/// are the dimensionless ones scaled; contradictions and missing keys are refused by name.
#[test]
fn a_fiber_in_si_units_runs_as_its_dimensionless_twin() {
    use fiber_core::params::{PhysicalSpec, PARAMS};
    let dir = scratch("si-units");
    let si = "[fixed]\nfiber_length = 3.6e-4\nfiber_diameter = 3e-5\nyoungs_modulus = 1e6\nviscosity = 1\nc0 = inf\nperiods = 10\nstress = \"on\"\n[grid]\nstrain_rate = [100, 200]\n";
    let rows = sorted_rows(&run_sweep_text(&dir, "si", si));
    for (row, rate) in rows.iter().zip([100.0, 200.0]) {
        // 12 diameters long: N = 12/1.2 = 10 beads 1.2 diameters apart, k1 = k2 = 0.1.
        let bond = 3.6e-4 / 3e-5 / 10.0;
        assert_eq!(row.param("n_beads"), &Value::Count(10));
        assert!((row.number("k1") - 0.1).abs() < 1e-12 && row.number("k1") == row.number("k2"));
        let (d, e, eta) = (3e-5f64, 1e6, 1.0);
        let ei = e * std::f64::consts::PI * d.powi(4) / 64.0;
        let k_bend = ei / (std::f64::consts::PI * eta * rate * bond * d.powi(4));
        assert!((row.number("k_bend") / k_bend - 1.0).abs() < 1e-12, "k_bend {} against {k_bend}", row.number("k_bend"));
        assert!((row.number("k_twist") / (k_bend / 1.5) - 1.0).abs() < 1e-12);
        assert!((row.number("bending_rigidity") / ei - 1.0).abs() < 1e-12 && row.number("poisson_ratio") == 0.5);
        // The results in SI units: the period in 1/γ̇, η_p and N1 per fiber over its volume.
        let o = &row.outcome;
        assert!((o.period_seconds - o.period_mean_last / rate).abs() < 1e-12 * o.period_seconds);
        let volume = std::f64::consts::PI / 4.0 * 10.0 * bond;
        assert!((o.added_viscosity / (eta * std::f64::consts::PI * o.eta_p_mean / volume) - 1.0).abs() < 1e-12);
        // Each SI column from its own dimensionless one: means and errors, N1 and N2 apart.
        let scaled = |si: f64, per_fiber: f64, scale: f64| {
            assert!((si / (scale * std::f64::consts::PI * per_fiber / volume) - 1.0).abs() < 1e-12, "{si} from {per_fiber}")
        };
        scaled(o.n1_per_volume_fraction, o.n1_mean, eta * rate);
        scaled(o.n1_per_volume_fraction_stderr, o.n1_stderr, eta * rate);
        scaled(o.n2_per_volume_fraction, o.n2_mean, eta * rate);
        scaled(o.n2_per_volume_fraction_stderr, o.n2_stderr, eta * rate);
        scaled(o.added_viscosity_stderr, o.eta_p_stderr, eta);
        assert!(o.added_viscosity_stderr > 0.0 && o.n2_per_volume_fraction.is_finite(), "{o:?}");
        // The twin: the same fiber in the model's units, its numbers as the file stores them.
        let keys = ["n_beads", "k1", "k2", "k_bend", "k_twist"];
        let given: String = keys.iter().map(|k| format!("{k} = {}\n", row.param(k))).collect();
        let twin = run_sweep_text(&dir, &format!("twin-{rate}"), &format!("[fixed]\n{given}c0 = inf\nperiods = 10\nstress = \"on\"\n"));
        let (mut si_row, si_series) = comparable(&run_sweep_text(&dir, &format!("si-{rate}"), &si.replace("[100, 200]", &format!("[{rate}]")))).remove(0);
        let (twin_row, twin_series) = comparable(&twin).remove(0);
        assert_eq!(si_series, twin_series, "the λxz series, bit for bit");
        for key in PhysicalSpec::KEYS {
            si_row.params[PARAMS.iter().position(|p| p.key == key).unwrap()] = Value::Number(f64::NAN);
        }
        let so = &mut si_row.outcome;
        (so.period_seconds, so.added_viscosity, so.added_viscosity_stderr) = (f64::NAN, f64::NAN, f64::NAN);
        (so.n1_per_volume_fraction, so.n1_per_volume_fraction_stderr, so.n2_per_volume_fraction, so.n2_per_volume_fraction_stderr) =
            (f64::NAN, f64::NAN, f64::NAN, f64::NAN);
        assert_eq!(format!("{:?}", si_row.params), format!("{:?}", twin_row.params));
        assert_eq!(format!("{:?}", si_row.outcome), format!("{:?}", twin_row.outcome));
    }
    // `one` says what the SI fiber became and its results in SI units.
    let one = fibersweep(&[
        "one",
        "--fiber-length",
        "3.6e-4",
        "--fiber-diameter",
        "3e-5",
        "--youngs-modulus",
        "1e6",
        "--viscosity",
        "1",
        "--strain-rate",
        "100",
        "--c0",
        "inf",
        "--periods",
        "2",
        "--stress",
        "on",
    ]);
    let text = String::from_utf8_lossy(&one.stdout);
    assert!(text.contains("in SI units: N = 10 beads of σ = d = 3e-5 m") && text.contains("the time unit 1/γ̇ = 0.01 s"), "{text}");
    assert!(text.contains("period over the last half = 0.54") && text.contains("added viscosity η[η] ="), "{text}");
    // In extension the stress per volume fraction is the extensional one, not a viscosity.
    let si = ["--fiber-length", "3.6e-4", "--fiber-diameter", "3e-5", "--youngs-modulus", "1e6", "--viscosity", "1", "--strain-rate", "100"];
    let extension = fibersweep(&[&["one", "--flow", "extensional", "--t-max", "3", "--stress", "on"][..], &si].concat());
    let text = String::from_utf8_lossy(&extension.stdout);
    assert!(text.contains("(σ_xx − σ_yy)/φ =") && !text.contains("added viscosity"), "{text}");
    let base = "[fixed]\nfiber_length = 3.6e-4\nfiber_diameter = 3e-5\nviscosity = 1\nstrain_rate = 100\nc0 = inf\n";
    for (name, extra, says) in [
        ("no-modulus", "", "`youngs_modulus` = missing"),
        ("both-moduli", "youngs_modulus = 1e6\nbending_rigidity = 1e-14\n", "unset where `bending_rigidity` is given"),
        ("k-bend-too", "youngs_modulus = 1e6\nk_bend = 10\n", "`k_bend` = 10: expected unset for a fiber in SI units"),
        ("k1-too", "youngs_modulus = 1e6\nk1 = 0.2\n", "`k1` = 0.2"),
        ("crowded", "youngs_modulus = 1e6\nn_beads = 13\n", "`n_beads` = 13: expected at most 12"),
    ] {
        std::fs::write(dir.join(format!("{name}.toml")), format!("{base}{extra}")).unwrap();
        let done = fibersweep(&["run", dir.join(format!("{name}.toml")).to_str().unwrap(), "--dry-run"]);
        assert!(done.status.code() == Some(2) && stderr_of(&done).contains(says), "{name}: {}", stderr_of(&done));
    }
    let missing = run_sweep(&dir.join("no-modulus.toml").display().to_string(), &dir.join("no.h5"), &[]);
    assert!(!missing.status.success() && !dir.join("no.h5").exists(), "refused before any work");
}
