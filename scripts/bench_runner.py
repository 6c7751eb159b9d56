#!/usr/bin/env python3
"""Benchmark of the sweep runner: its bookkeeping on tiny jobs (jobs per second, and the whole
run against the sum of the jobs' own times), its parallel efficiency on Table II-sized jobs (1
thread against 2), and with --million a sweep of 10^6 jobs: its dry run (time, peak memory), the
sweep itself, and `status` of its journal.

    python3 scripts/bench_runner.py [--tiny 2000] [--sized 8] [--million] [--bin PATH]

Builds fibersweep in release mode first (unless --bin names another build, to compare two back to
back). Figures are ratios of runs made one after the other here, so a busy machine moves them; run
it on an otherwise idle machine. --million writes about 1.2 GB to the temporary directory.
"""
import argparse
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
BIN = ROOT / "target" / "release" / "fibersweep"


def sweep(path, fixed, grid):
    lines = ["[fixed]"] + [f"{k} = {v}" for k, v in fixed.items()] + ["[grid]"]
    lines += [f"{k} = [{', '.join(map(str, vs))}]" for k, vs in grid.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def timed(*args):
    """Wall seconds and peak memory (MB) of one fibersweep command (its output kept quiet)."""
    started = time.perf_counter()
    child = subprocess.Popen([BIN, *map(str, args)], stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(child.pid, 0)
    assert status == 0, f"fibersweep {' '.join(map(str, args))} failed"
    return time.perf_counter() - started, usage.ru_maxrss / 1024


def timed_run(sweep_file, out, threads):
    wall, _ = timed("run", sweep_file, "-o", out, "--threads", threads, "--quiet")
    with h5py.File(out, "r") as f:
        jobs = f["jobs"][:]
    assert (jobs["status"] == 0).all(), "a benchmark job failed"
    return wall, jobs


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tiny", type=int, default=2000, help="number of tiny jobs")
    p.add_argument("--sized", type=int, default=8, help="number of Table II-sized jobs")
    p.add_argument("--million", action="store_true", help="also the 10^6-job sweep, and the same killed at half way and resumed (about 3 minutes)")
    p.add_argument("--bin", type=pathlib.Path, help="the fibersweep to measure (default: build this checkout's)")
    a = p.parse_args()
    global BIN
    if a.bin:
        BIN = a.bin.resolve()
    else:
        subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "sweep-runner"], cwd=ROOT, check=True)
    tiny_fixed = {"n_beads": 2, "k1": 0.1, "k2": 0.1, "k_bend": 10, "integrator": '"euler"', "dt": 0.01, "t_max": 0.3}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        tiny = sweep(tmp / "tiny.toml", tiny_fixed, {"c0": [round(0.1 + i / a.tiny, 6) for i in range(a.tiny)]})
        wall, jobs = timed_run(tiny, tmp / "tiny.h5", 1)
        compute = jobs["wall_time"].sum()
        print(f"tiny jobs (N = 2, {int(jobs['steps'].mean())} Euler steps each), 1 thread:")
        print(f"  {len(jobs)} jobs in {wall:.2f} s: {len(jobs) / wall:.0f} jobs/s;"
              f" simulation {compute / len(jobs) * 1e3:.3f} ms/job, everything else (parse, write, flush, start-up)"
              f" {(wall - compute) / len(jobs) * 1e3:.3f} ms/job; the run {wall / compute:.2f}x its jobs' own times")
        if a.million:
            million(tmp, tiny_fixed)

        sized = sweep(tmp / "sized.toml",
                      {"n_beads": 15, "k1": 0.1, "k2": 0.1, "k_bend": 10, "periods": 6, "integrator": '"bs32"', "tol": 1e-6},
                      {"c0": [round(0.1 + 0.05 * i, 3) for i in range(a.sized)]})
        w1, j1 = timed_run(sized, tmp / "one.h5", 1)
        w2, j2 = timed_run(sized, tmp / "two.h5", 2)
        print(f"Table II-sized jobs (N = 15, k(B)* = 10, bs32 tol 1e-6, 6 rotations), {a.sized} jobs:")
        print(f"  1 thread {w1:.2f} s, 2 threads {w2:.2f} s: speed-up {w1 / w2:.2f}, parallel efficiency {w1 / (2 * w2):.0%}")
        print(f"  mean job wall time {j1['wall_time'].mean():.2f} s (1 thread), {j2['wall_time'].mean():.2f} s (2 threads):"
              f" each job runs {j2['wall_time'].mean() / j1['wall_time'].mean():.2f}x slower when both threads compute")
        print(f"  threads busy with jobs {j2['wall_time'].sum() / (2 * w2):.0%} of the 2-thread run"
              " (the rest is load imbalance at the end, start-up and writing)")


def million(tmp, fixed):
    """The 10^6-job sweep: two axes of 1000 values of the tiny job."""
    values = [round(0.1 + i * 0.001, 6) for i in range(1000)]
    big = sweep(tmp / "million.toml", {k: v for k, v in fixed.items() if k != "k_bend"}, {"k_bend": values, "c0": values})
    wall, mb = timed("run", big, "--dry-run")
    print(f"10^6 jobs: dry run (read, check and estimate every job) {wall:.2f} s, peak {mb:.0f} MB")
    out = tmp / "million.h5"
    wall, mb = timed("run", big, "-o", out, "--quiet")
    print(f"  the sweep, all threads: {wall:.1f} s ({1e6 / wall:.0f} jobs/s), peak {mb:.0f} MB")
    wall, mb = timed("status", out)
    journal = (tmp / "million.h5.journal").stat().st_size
    print(f"  status of its journal ({journal / 1e6:.0f} MB): {wall:.2f} s, peak {mb:.0f} MB")
    # Killed at about half way (SIGKILL once its journal is half the whole run's), then resumed:
    # the resume's peak memory, and every job once.
    killed = tmp / "killed.h5"
    child = subprocess.Popen([BIN, "run", big, "-o", killed, "--quiet"], stdout=subprocess.DEVNULL)
    while child.poll() is None and (not (tmp / "killed.h5.journal").exists() or (tmp / "killed.h5.journal").stat().st_size < journal / 2):
        time.sleep(0.05)
    child.kill()
    child.wait()
    # The resume's batch log (stderr, one line per job) says when its first job is written.
    started = time.perf_counter()
    child = subprocess.Popen([BIN, "run", big, "-o", killed], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    first = None
    for line in child.stderr:
        if first is None and line.startswith("job "):
            first = time.perf_counter() - started
    _, status, usage = os.wait4(child.pid, 0)
    assert status == 0, "the resume failed"
    wall, mb = time.perf_counter() - started, usage.ru_maxrss / 1024
    done = subprocess.run([BIN, "status", killed], capture_output=True, text=True, check=True).stdout.strip().splitlines()[1]
    print(f"  killed at half way and resumed: the resume {wall:.1f} s, its first job written after {first:.1f} s, peak {mb:.0f} MB; status: {done}")


if __name__ == "__main__":
    sys.exit(main())
