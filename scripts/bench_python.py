#!/usr/bin/env python3
"""The in-process engine's cost against the command line's (issue: fibersweep in Python).

    python3 scripts/bench_python.py

(1) A Table II job (N = 15, k(B)* = 10, C0 = 0.2, 24 rotations, the chain, bdf at 1e-8): CPU time of
`fibersweep.one` against `fibersweep one --json` in a subprocess, alternating, the best of 5 each.
(2) A trivial job (N = 2, a few steps): time per `fibersweep.one` call over 10 000 calls, against a
subprocess call of the binary (the best of 20).
"""
import os
import pathlib
import resource
import subprocess
import time

import fibersweep

ROOT = pathlib.Path(__file__).resolve().parent.parent
BINARY = pathlib.Path(os.environ.get("FIBERSWEEP_BIN", ROOT / "target" / "release" / "fibersweep"))
TABLE2 = dict(n_beads=15, k1=0.1, k2=0.1, k_bend=10, c0=0.2, periods=24, solver="chain", tol=1e-8)
TRIVIAL = dict(n_beads=2, k_bend=10, c0=0.5, periods=0.01, t_max=0.05)


def args_of(params):
    return [str(BINARY), "one", "--json"] + [a for k, v in params.items() for a in ("--" + k.replace("_", "-"), str(v))]


def cli_cpu(params):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(args_of(params), check=True, capture_output=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def python_cpu(params):
    before = time.process_time()
    fibersweep.one(**params)
    return time.process_time() - before


def main():
    cli, py = [], []
    for _ in range(5):
        cli.append(cli_cpu(TABLE2))
        py.append(python_cpu(TABLE2))
    print(f"Table II job: fibersweep.one {min(py):.3f} CPU-s, fibersweep one {min(cli):.3f} CPU-s: ratio {min(py) / min(cli):.3f}")
    n = 10_000
    started = time.perf_counter()
    for _ in range(n):
        fibersweep.one(**TRIVIAL)
    per_call = (time.perf_counter() - started) / n
    subprocess_call = min(timed(lambda: subprocess.run(args_of(TRIVIAL), check=True, capture_output=True)) for _ in range(20))
    print(f"trivial job: {per_call * 1e6:.1f} µs per fibersweep.one call ({n} calls); a subprocess call {subprocess_call * 1e3:.2f} ms")


def timed(f):
    started = time.perf_counter()
    f()
    return time.perf_counter() - started


if __name__ == "__main__":
    main()
