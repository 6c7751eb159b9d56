#!/usr/bin/env python3
"""Table III from a results file, in Python: the configurational class of each job's last half
rotation (simple shear, parabolic in parentheses) beside the paper's, as far as its text gives them.

    python3 scripts/table3.py results/table2.h5 [--counts]

The same grid as `fibersweep table`, from the file alone (h5py); the paper's cells come from
docs/paper-table3.toml; `?` where the job is unconverged or its finer run ends in another class. With --counts, each job's half rotations per class over the whole run.
Classes: rigid; 1 flexible spin; 2 flexible spin-rotation; 3A springy rotation; 3B U-turn;
3C1 S-loopturn; 3C2 pure S-turn (the rule: results-schema/README.md).
"""
import argparse

import h5py
import numpy as np

from fibersweep import load
from table2 import FAILED, OK, UNCONVERGED, show

LABELS = ("rigid", "1", "2", "3A", "3B", "3C1", "3C2")


def class_names(path):
    """Class code -> label, from the file's enum."""
    with h5py.File(path, "r") as f:
        return {code: name for name, code in h5py.check_enum_dtype(f["jobs"].dtype["class_last"]).items()}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results")
    p.add_argument("--counts", action="store_true", help="also print each job's half rotations per class")
    a = p.parse_args()
    names = class_names(a.results)

    def ours(row):
        # A class is unconverged too where the finer run (converge = true) ends in another.
        moved = row["converged"] == 1 and row["check_class_last"] != row["class_last"]
        return {OK: "?" if moved else names[int(row["class_last"])], UNCONVERGED: "?", FAILED: "!"}[int(row["status"])]

    show(a.results, "paper-table3.toml", ours, width=18)
    if a.counts:
        rows = load(a.results)
        print("\nhalf rotations per class over each run (" + ", ".join(LABELS) + "):")
        for r in rows:
            counts = " ".join(f"{int(r['count_' + c.lower()]):3d}" for c in LABELS)
            flow = "simple" if r["flow"] == 0 else "parabolic"
            c0 = "inf" if np.isinf(r["c0"]) else f"{r['c0']:g}"
            print(f"k_bend={r['k_bend']:<5g} c0={c0:<5} {flow:<9} {counts}   last {names[int(r['class_last'])]} x{int(r['class_last_streak'])}")


if __name__ == "__main__":
    main()
