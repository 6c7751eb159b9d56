#!/usr/bin/env python3
"""Whether two results files hold the same outcomes: every /jobs field, message and series of each
job, bit for bit, but the wall times, where a job's series sit in the file, and which run wrote it when.

Usage: python3 scripts/compare_results.py A.h5 B.h5   (exit 0: the same; 1: what differs)
"""
import sys

import h5py
import numpy as np

from fibersweep import GROUP

SKIP = {"wall_time", "check_wall_time", "run_index", "finished_at"} | {f"{group}_offset" for group in GROUP.values()}


def by_job(path):
    with h5py.File(path, "r") as f:
        jobs = f["jobs"][:]
        messages = f["messages"].asstr()[:]
        series = {name: f["series"][name][:] for name in GROUP}
    out = {}
    for row, message in zip(jobs, messages):
        part = {g: slice(int(row[f"{g}_offset"]), int(row[f"{g}_offset"] + row[f"{g}_count"])) for g in set(GROUP.values())}
        fields = {k: row[k] for k in jobs.dtype.names if k not in SKIP}
        parts = {name: series[name][part[group]] for name, group in GROUP.items()}
        out[int(row["job_id"])] = (fields, message, parts)
    return out


def same(x, y):
    """Bitwise for floats (NaN equals NaN), == otherwise."""
    x, y = np.asarray(x), np.asarray(y)
    if x.dtype.kind == "f":
        return x.shape == y.shape and x.tobytes() == y.tobytes()
    return bool(np.array_equal(x, y))


def main(a, b):
    ja, jb = by_job(a), by_job(b)
    problems = []
    if set(ja) != set(jb):
        problems.append(f"job ids: only in {a}: {sorted(set(ja) - set(jb))}, only in {b}: {sorted(set(jb) - set(ja))}")
    for job in sorted(set(ja) & set(jb)):
        (fa, ma, sa), (fb, mb, sb) = ja[job], jb[job]
        problems += [f"job {job}: {k} = {fa[k]!r} against {fb[k]!r}" for k in fa if not same(fa[k], fb[k])]
        if ma != mb:
            problems.append(f"job {job}: message {ma!r} against {mb!r}")
        problems += [f"job {job}: series {k} differs" for k in sa if not same(sa[k], sb[k])]
    if problems:
        print(f"{a} and {b} differ:\n  " + "\n  ".join(problems[:20]))
        return 1
    print(f"{a} and {b}: the same {len(ja)} jobs, bit for bit but wall times")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
