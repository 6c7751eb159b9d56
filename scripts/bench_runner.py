#!/usr/bin/env python3
"""Benchmark of the sweep runner: its overhead on tiny jobs (jobs per second, and the time per job
outside the simulation), and its parallel efficiency on Table II-sized jobs (1 thread against 2).

    python3 scripts/bench_runner.py [--tiny 2000] [--sized 8]

Builds fibersweep in release mode first. Figures are ratios of runs made one after the other here,
so a busy machine moves them; run it on an otherwise idle machine.
"""
import argparse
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


def timed_run(sweep_file, out, threads):
    started = time.perf_counter()
    subprocess.run([BIN, "run", sweep_file, "-o", out, "--threads", str(threads), "--quiet"], check=True)
    wall = time.perf_counter() - started
    with h5py.File(out, "r") as f:
        jobs = f["jobs"][:]
    assert (jobs["status"] == 0).all(), "a benchmark job failed"
    return wall, jobs


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tiny", type=int, default=2000, help="number of tiny jobs")
    p.add_argument("--sized", type=int, default=8, help="number of Table II-sized jobs")
    a = p.parse_args()
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "sweep-runner"], cwd=ROOT, check=True)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        tiny = sweep(tmp / "tiny.toml",
                     {"n_beads": 3, "k1": 0.1, "k2": 0.1, "k_bend": 10, "periods": 0.5, "integrator": '"rk4"', "dt": 0.05},
                     {"c0": [round(0.1 + i / a.tiny, 6) for i in range(a.tiny)]})
        wall, jobs = timed_run(tiny, tmp / "tiny.h5", 1)
        compute = jobs["wall_time"].sum()
        print(f"tiny jobs (N = 3, half a rotation, {int(jobs['steps'].mean())} steps each), 1 thread:")
        print(f"  {len(jobs)} jobs in {wall:.2f} s: {len(jobs) / wall:.0f} jobs/s;"
              f" simulation {compute / len(jobs) * 1e3:.3f} ms/job, everything else (parse, write, flush, start-up)"
              f" {(wall - compute) / len(jobs) * 1e3:.3f} ms/job")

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


if __name__ == "__main__":
    sys.exit(main())
