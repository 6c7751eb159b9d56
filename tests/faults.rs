//! Faults a long night brings, each reproduced and its handling asserted: a reader holding the
//! file open across a resume, a sweep file named like one of the output's files, a full disk as
//! the journal is created, a damaged journal or lock, a grid too large to read, a value changed
//! inside the results file, an output that is a directory or a device.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;
use sweep_runner::results::reader::Reader;
use sweep_runner::results::row::read_rows;

/// A sweep of `jobs` tiny jobs (3 beads, half a rotation of rk4: milliseconds each).
fn tiny_jobs(dir: &Path, jobs: usize, padding: usize) -> PathBuf {
    let sweep = dir.join("many.toml");
    let c0s: Vec<String> = (0..jobs).map(|i| format!("{}", 0.1 + i as f64 / jobs as f64)).collect();
    let comment = format!("# {}\n", "x".repeat(padding));
    let text = format!("{comment}[fixed]\nn_beads = 3\nk_bend = 10\nperiods = 0.5\nintegrator = \"rk4\"\ndt = 0.05\n[grid]\nc0 = [{}]\n", c0s.join(", "));
    std::fs::write(&sweep, text).unwrap();
    sweep
}

/// The journal of a results file.
fn journal_of(out: &Path) -> PathBuf {
    sweep_runner::results::journal::path_for(out)
}

/// A reader that opened the results file before a resume (a notebook holding it) reads, after
/// the resume, exactly what it read before: the resume built its new file beside the old one and
/// renamed it into place, so the old handle's inode never changed. A new reader sees every job.
#[test]
fn a_reader_holding_the_file_across_a_resume_reads_what_it_read_before() {
    let dir = scratch("held-reader");
    let sweep = tiny_jobs(&dir, 600, 0);
    let out = dir.join("many.h5");
    assert!(run_sweep(&sweep.display().to_string(), &out, &["--threads", "1"]).status.success());
    // A journal cut to a third: the resume rebuilds the file from the jobs left and runs the rest.
    let journal = std::fs::read(journal_of(&out)).unwrap();
    std::fs::write(journal_of(&out), &journal[..journal.len() / 3]).unwrap();
    let held = Reader::open(&out).unwrap();
    let before = held.rows().unwrap();
    assert_eq!(before.len(), 600);
    let resumed = run_sweep(&sweep.display().to_string(), &out, &["--threads", "1"]);
    assert!(resumed.status.success(), "{}", stderr_of(&resumed));
    let after = held.rows().unwrap();
    assert_eq!(format!("{after:?}"), format!("{before:?}"), "the held handle reads the file it opened, unchanged");
    let fresh = comparable(&out);
    assert_eq!(fresh.len(), 600);
    assert!(fresh.iter().enumerate().all(|(i, (row, _))| row.job_id == i as u64));
}

/// A sweep file whose name is one of the files a run on the output writes or removes (its lock,
/// journal, or the new files of a rebuild) is refused before anything is opened, and kept.
#[test]
fn a_sweep_file_named_like_the_output_s_files_is_refused_and_kept() {
    let dir = scratch("named-like");
    let text = std::fs::read(fixture("good/tiny.toml")).unwrap();
    for suffix in [".lock", ".journal", ".new", ".journal.new"] {
        let sweep = dir.join(format!("q.h5{suffix}"));
        std::fs::write(&sweep, &text).unwrap();
        let done = run_sweep(&sweep.display().to_string(), &dir.join("q.h5"), &[]);
        let stderr = stderr_of(&done);
        assert_eq!(done.status.code(), Some(2), "{suffix}: {stderr}");
        assert!(stderr.contains("an input of this command") && stderr.contains(&format!("q.h5{suffix}")), "{suffix}: {stderr}");
        assert_eq!(std::fs::read(&sweep).unwrap(), text, "{suffix}: the sweep file is intact");
        assert!(!dir.join("q.h5").exists());
        std::fs::remove_file(&sweep).unwrap();
    }
}

/// A disk too small for the journal's header (a 16 KiB tmpfs; the header holds the sweep file,
/// padded here to 24 KB): the run fails naming the full disk and leaves nothing behind, again
/// when rerun while still full; with room, the same command runs every job once. Needs root for
/// the mount: where it is refused, the test says so and checks nothing.
#[test]
fn a_full_disk_as_the_journal_is_created_leaves_nothing_behind_and_a_rerun_with_room_completes() {
    let dir = scratch("full-header");
    let Some(mount) = small_tmpfs(&dir, "16k") else { return };
    let sweep = tiny_jobs(&dir, 20, 24_000);
    let out = mount.join("many.h5");
    let first = run_sweep(&sweep.display().to_string(), &out, &[]);
    let listed = || std::fs::read_dir(&mount).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect::<Vec<_>>();
    let after_first = listed();
    let second = run_sweep(&sweep.display().to_string(), &out, &[]);
    let after_second = listed();
    let grown = Command::new("mount").args(["-o", "remount,size=64m"]).arg(&mount).status();
    let third = run_sweep(&sweep.display().to_string(), &out, &[]);
    let rows = third.status.success().then(|| comparable(&out));
    let _ = Command::new("umount").arg("-l").arg(&mount).status();
    for (run, files) in [(&first, &after_first), (&second, &after_second)] {
        assert_eq!(run.status.code(), Some(2), "{}", stderr_of(run));
        assert!(stderr_of(run).contains("No space left"), "{}", stderr_of(run));
        assert!(files.is_empty(), "nothing left behind: {files:?}");
    }
    assert!(grown.is_ok_and(|g| g.success()));
    let rows = rows.unwrap_or_else(|| panic!("the run with room failed: {}", stderr_of(&third)));
    assert_eq!(rows.iter().map(|(r, _)| r.job_id).collect::<Vec<_>>(), (0..20).collect::<Vec<_>>(), "every job once");
}

/// A journal whose header was cut short (as an older fibersweep left one on a full disk) records
/// no job: with no results file beside it, the run starts afresh and says so; beside a results
/// file holding rows, it is refused saying what to run.
#[test]
fn a_journal_cut_in_its_header_is_recovered_or_refused_saying_what_to_run() {
    let dir = scratch("cut-header");
    let sweep = tiny_jobs(&dir, 20, 0);
    let out = dir.join("many.h5");
    assert!(run_sweep(&sweep.display().to_string(), &out, &[]).status.success());
    let journal = std::fs::read(journal_of(&out)).unwrap();
    let cut = &journal[..40];
    std::fs::write(journal_of(&out), cut).unwrap();
    let refused = run_sweep(&sweep.display().to_string(), &out, &[]);
    let stderr = stderr_of(&refused);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("cut short") && stderr.contains("holds 20 rows") && stderr.contains("aside") && stderr.contains("--force"), "{stderr}");
    std::fs::remove_file(&out).unwrap();
    let status = fibersweep(&["status", &out.display().to_string()]);
    assert!(stderr_of(&status).contains("cut short"), "{}", stderr_of(&status));
    let recovered = fibersweep(&["run", &sweep.display().to_string(), "-o", &out.display().to_string()]);
    assert!(recovered.status.success(), "{}", stderr_of(&recovered));
    assert!(stderr_of(&recovered).contains("started afresh"), "{}", stderr_of(&recovered));
    assert_eq!(comparable(&out).len(), 20);
}

/// Lengths read from a damaged journal are checked against what the file has left: a record
/// claiming 4 GB, or a tail of random bytes, costs `status` and the resume no more memory than a
/// whole journal does (before: 4.2 GB and 1.0 GB).
#[test]
fn a_damaged_journal_costs_no_more_memory_than_its_size() {
    let dir = scratch("huge-length");
    let sweep = tiny_jobs(&dir, 50, 0);
    let out = dir.join("many.h5");
    assert!(run_sweep(&sweep.display().to_string(), &out, &[]).status.success());
    let whole = std::fs::read(journal_of(&out)).unwrap();
    let (baseline, code, _) = peak_memory(&["status", &out.display().to_string()]);
    assert_eq!(code, Some(0));
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let random: Vec<u8> = (0..1000)
        .map(|_| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed as u8
        })
        .collect();
    for tail in [vec![0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0, 0, 0, 0, 0], random] {
        std::fs::write(journal_of(&out), [&whole[..], &tail[..]].concat()).unwrap();
        let (status_peak, code, stderr) = peak_memory(&["status", &out.display().to_string()]);
        assert_eq!(code, Some(0), "{stderr}");
        let (resume_peak, code, stderr) = peak_memory(&["run", &sweep.display().to_string(), "-o", &out.display().to_string(), "--quiet"]);
        assert_eq!(code, Some(0), "{stderr}");
        for peak in [status_peak, resume_peak] {
            assert!(peak < baseline + (64 << 20), "peak {} MB against {} MB for the undamaged journal", peak >> 20, baseline >> 20);
        }
        assert_eq!(comparable(&out).len(), 50, "every job kept");
    }
}

/// A grid of 10¹² jobs is refused, naming its axes and their product, before anything is
/// allocated (before: an 80 TB allocation's abort, even with --dry-run).
#[test]
fn a_grid_too_large_to_read_is_refused_naming_its_axes() {
    let dir = scratch("huge-grid");
    let axis = (0..1000).map(|i| i.to_string()).collect::<Vec<_>>().join(", ");
    let sweep = dir.join("huge.toml");
    std::fs::write(&sweep, format!("[fixed]\nk_bend = 10\nc0 = 0.1\n[grid]\nseed = [{axis}]\nk1 = [{axis}]\nk2 = [{axis}]\nf0 = [{axis}]\n")).unwrap();
    for extra in [&[][..], &["--dry-run"][..]] {
        let mut args = vec!["run", sweep.to_str().unwrap(), "-o", "/nonexistent/x.h5"];
        args.extend_from_slice(extra);
        let (peak, code, stderr) = peak_memory(&args);
        assert_eq!(code, Some(2), "{stderr}");
        assert!(stderr.contains("f0 (1000) × k1 (1000) × k2 (1000) × seed (1000) = 1000000000000 jobs") && stderr.contains("expected a grid"), "{stderr}");
        assert!(peak < 256 << 20, "peak {} MB", peak >> 20);
    }
}

/// Messages quote a short excerpt of an offending value or key, not the whole of it; the key
/// blamed is the one the user set (periods = 1e308: `periods`, not `t_max`; a k_bend so large its
/// default step is 0: `k_bend`, not `dt`).
#[test]
fn messages_quote_an_excerpt_and_blame_the_key_set() {
    let dir = scratch("excerpts");
    let huge = "x".repeat(20_000_000);
    for (name, text) in [
        ("value", format!("[fixed]\nk_bend = 10\nc0 = 0.1\nflow = \"{huge}\"\n")),
        ("key", format!("[fixed]\nk_bend = 10\nc0 = 0.1\n{huge} = 3\n")),
        ("unclosed", format!("[fixed]\nk_bend = 10\nc0 = 0.1\nflow = \"{huge}\n")),
    ] {
        let sweep = dir.join(format!("{name}.toml"));
        std::fs::write(&sweep, text).unwrap();
        let done = run_sweep(&sweep.display().to_string(), &dir.join("x.h5"), &[]);
        let stderr = stderr_of(&done);
        assert_eq!(done.status.code(), Some(2), "{name}");
        assert!(stderr.len() < 2000 && stderr.contains(&format!("{name}.toml")), "{name}: {} bytes: {}", stderr.len(), &stderr[..stderr.len().min(300)]);
    }
    for (args, key) in [
        (vec!["one", "--k-bend", "10", "--c0", "inf", "--periods", "1e308"], "periods"),
        (vec!["one", "--k-bend", "1e308", "--c0", "inf", "--periods", "1", "--integrator", "rk4"], "k_bend"),
    ] {
        let done = fibersweep(&args);
        let stderr = stderr_of(&done);
        assert_eq!(done.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(&format!("`{key}` = 1e308")), "{args:?}: {stderr}");
    }
}

/// `fibersweep verify` finds one value changed inside the results file (`lambda_last` of one
/// row), naming its row, job and column; the next run rebuilds the file from the journal; and a
/// complete sweep that agrees with its journal is not rewritten by a rerun (the same inode and
/// bytes), where before a rerun rewrote the whole file.
#[test]
fn verify_names_a_changed_value_and_a_rerun_repairs_it_without_rewriting_a_sound_file() {
    let dir = scratch("verify");
    let sweep = fixture("good/tiny.toml");
    let out = dir.join("tiny.h5");
    assert!(run_sweep(&sweep, &out, &[]).status.success());
    let verified = fibersweep(&["verify", out.to_str().unwrap()]);
    assert_eq!(verified.status.code(), Some(0), "{}", String::from_utf8_lossy(&verified.stdout));
    let sound = std::fs::read(&out).unwrap();
    let inode = |p: &Path| std::os::unix::fs::MetadataExt::ino(&std::fs::metadata(p).unwrap());
    let before = inode(&out);
    let rerun = fibersweep(&["run", &sweep, "-o", out.to_str().unwrap()]);
    assert!(stderr_of(&rerun).contains("complete: all 8 jobs are done"), "{}", stderr_of(&rerun));
    assert_eq!((inode(&out), std::fs::read(&out).unwrap() == sound), (before, true), "a sound, complete file is left as it is");
    // One value changed in place, as a stray write or a bad disk block would.
    {
        let file = hdf5::File::open_rw(&out).unwrap();
        let jobs = file.dataset("jobs").unwrap();
        let mut rows = read_rows(&jobs).unwrap();
        rows[5].outcome.lambda_last = 45.0;
        jobs.write_slice(&[rows[5].encode()], 5..6).unwrap();
    }
    let found = fibersweep(&["verify", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&found.stdout);
    assert_eq!(found.status.code(), Some(1), "{stdout}");
    let id = Reader::open(&out).unwrap().rows().unwrap()[5].job_id;
    assert!(stdout.contains(&format!("row 5 (job {id}): `lambda_last`")) && stdout.contains("1 row differs"), "{stdout}");
    let repaired = fibersweep(&["run", &sweep, "-o", out.to_str().unwrap()]);
    assert!(stderr_of(&repaired).contains("rebuilt from the journal"), "{}", stderr_of(&repaired));
    assert_eq!(fibersweep(&["verify", out.to_str().unwrap()]).status.code(), Some(0));
    assert!(Reader::open(&out).unwrap().rows().unwrap().iter().all(|r| r.outcome.lambda_last != 45.0));
}

/// A lock file of random bytes (damage) is not a permanent block: taken over as stale once it has
/// not changed for the heartbeat window, saying so; refused, saying when, while it is fresh.
#[test]
fn a_lock_of_random_bytes_is_stale_after_the_heartbeat_window() {
    let dir = scratch("random-lock");
    let sweep = fixture("good/tiny.toml");
    let out = dir.join("tiny.h5");
    let lock = sweep_runner::results::lock::path_for(&out);
    std::fs::write(&lock, [0xde, 0xad, 0xbe, 0xef, 0xff, 0x00, 0x80, 0x7f]).unwrap();
    let fresh = run_sweep(&sweep, &out, &[]);
    assert_eq!(fresh.status.code(), Some(2));
    assert!(stderr_of(&fresh).contains("cannot be read") && stderr_of(&fresh).contains("120 s"), "{}", stderr_of(&fresh));
    assert!(Command::new("touch").args(["-d", "10 minutes ago"]).arg(&lock).status().unwrap().success());
    let stale = fibersweep(&["run", &sweep, "-o", out.to_str().unwrap()]);
    assert!(stale.status.success(), "{}", stderr_of(&stale));
    assert!(stderr_of(&stale).contains("took over a lock that could not be read"), "{}", stderr_of(&stale));
    assert!(!lock.exists());
}

/// An output that is a directory, names one, or is a link to a device is refused before anything
/// is written; a link to a results file's path is written through (the link stays a link).
#[test]
fn an_output_that_is_not_a_file_is_refused_and_a_link_is_followed() {
    let dir = scratch("not-a-file");
    let sweep = fixture("good/tiny.toml");
    let (isdir, null) = (dir.join("isdir.h5"), dir.join("null.h5"));
    std::fs::create_dir(&isdir).unwrap();
    std::os::unix::fs::symlink("/dev/null", &null).unwrap();
    let trailing = format!("{}/", dir.join("outdir").display());
    for (out, says) in [(isdir.display().to_string(), "is a directory"), (trailing, "names a directory"), (null.display().to_string(), "not a regular file")] {
        for extra in [&[][..], &["--force"][..]] {
            let done = run_sweep(&sweep, Path::new(&out), extra);
            assert_eq!(done.status.code(), Some(2), "{out} {extra:?}");
            assert!(stderr_of(&done).contains(says), "{out}: {}", stderr_of(&done));
        }
    }
    assert!(!dir.join("isdir.h5.journal").exists() && std::fs::read_dir(&isdir).unwrap().next().is_none(), "nothing written");
    let (target, link) = (dir.join("target.h5"), dir.join("link.h5"));
    std::os::unix::fs::symlink(&target, &link).unwrap();
    std::fs::write(&target, b"").unwrap();
    assert!(run_sweep(&sweep, &link, &["--force"]).status.success());
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link stays");
    assert_eq!(comparable(&target).len(), 8);
    // status and verify through the link find the journal beside the file it names.
    assert!(String::from_utf8_lossy(&fibersweep(&["status", link.to_str().unwrap()]).stdout).contains("complete"));
    assert_eq!(fibersweep(&["verify", link.to_str().unwrap()]).status.code(), Some(0));
}

/// `status` names the jobs in flight within a couple of seconds of the run's start (before, the
/// first heartbeat that named them came after 5 s). Its jobs (the dense solver, 400 rotations) run
/// for tens of seconds: the child is killed once it is seen.
#[test]
fn status_names_the_jobs_in_flight_soon_after_the_start() {
    let dir = scratch("in-flight");
    let sweep = dir.join("slow.toml");
    std::fs::write(&sweep, "[fixed]\nn_beads = 15\nc0 = 0.5\nperiods = 400\nintegrator = \"bs32\"\nsolver = \"lu\"\n[grid]\nk_bend = [10, 11]\n").unwrap();
    let out = dir.join("slow.h5");
    let mut child = Command::new(env!("CARGO_BIN_EXE_fibersweep"))
        .args(["run", sweep.to_str().unwrap(), "-o", out.to_str().unwrap(), "--threads", "1", "--quiet"])
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    let mut seen = String::new();
    while started.elapsed().as_secs_f64() < 3.5 && !seen.contains("in flight: jobs") {
        std::thread::sleep(std::time::Duration::from_millis(200));
        seen = String::from_utf8_lossy(&fibersweep(&["status", out.to_str().unwrap()]).stdout).into_owned();
    }
    let _ = child.kill();
    child.wait().unwrap();
    assert!(seen.contains("in flight: jobs "), "{seen}");
}

/// Twenty kill -9s of a sweep of 6000 tiny jobs, each followed by a resume that rebuilds the file
/// from a growing journal: every other kill at a seeded random moment, 3–8 % of the uninterrupted
/// run's time after the start (so that the kills land while the sweep runs on a machine of any
/// speed: fixed delays of 20–420 ms outlasted the sweep where it took a second), the others a
/// seeded few milliseconds after the rebuild's new file (OUT.h5.new) appears, so that some land in
/// a rebuild (its new file still there at the kill). The file the last resume completes equals an
/// uninterrupted run, every job once.
#[test]
fn twenty_kills_some_during_the_rebuild_resume_to_the_uninterrupted_file() {
    let dir = scratch("kill-rebuild");
    let sweep = tiny_jobs(&dir, 6000, 0);
    let (reference, out) = (dir.join("reference.h5"), dir.join("killed.h5"));
    let started = std::time::Instant::now();
    assert!(run_sweep(&sweep.display().to_string(), &reference, &["--threads", "2"]).status.success());
    let whole = started.elapsed().as_millis() as u64;
    let staged = sweep_runner::results::output::Files::of(&out).results_new;
    let (mut seed, mut in_rebuild, mut running) = (0x5eed_f00du64, 0, 0);
    for cycle in 0..20 {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let mut child = Command::new(env!("CARGO_BIN_EXE_fibersweep"))
            .args(["run", sweep.to_str().unwrap(), "-o", out.to_str().unwrap(), "--threads", "2", "--quiet"])
            .spawn()
            .unwrap();
        let delay = if cycle % 2 == 0 {
            whole * (3 + (seed >> 33) % 6) / 100
        } else {
            let started = std::time::Instant::now();
            while !staged.exists() && child.try_wait().unwrap().is_none() && started.elapsed().as_secs() < 5 {
                std::thread::sleep(std::time::Duration::from_micros(200));
            }
            (seed >> 33) % 8
        };
        std::thread::sleep(std::time::Duration::from_millis(delay));
        if child.try_wait().unwrap().is_none() {
            running += 1;
            in_rebuild += usize::from(staged.exists());
        }
        let _ = child.kill();
        child.wait().unwrap();
    }
    eprintln!("20 kills: {running} while the sweep ran, {in_rebuild} of them in a rebuild");
    assert!(running >= 15 && in_rebuild >= 3 && running - in_rebuild >= 3, "{running} kills while running, {in_rebuild} in a rebuild");
    let done = run_sweep(&sweep.display().to_string(), &out, &["--threads", "2"]);
    assert!(done.status.success(), "{}", stderr_of(&done));
    assert!(!staged.exists(), "no new file left behind");
    let (a, b) = (comparable(&reference), comparable(&out));
    assert_eq!(b.len(), 6000, "every job once");
    assert_eq!(format!("{a:?}"), format!("{b:?}"), "the resumed file differs from the uninterrupted one");
}
