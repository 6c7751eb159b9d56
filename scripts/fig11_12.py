#!/usr/bin/env python3
"""Figs. 11 and 12 of the paper: λxz (left) and T γ̇ (right) against rotation number, one line per
k(B)*, for the jobs of a results file at one C0 and flow.

    python3 scripts/fig11_12.py results/table2.h5 --c0 0.1 --flow simple -o fig11_12.png
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from fibersweep_results import load, series

FLOWS = {"simple": 0, "parabolic": 1}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results")
    p.add_argument("--c0", type=float, default=0.1)
    p.add_argument("--flow", choices=FLOWS, default="simple")
    p.add_argument("-o", "--output", default="fig11_12.png")
    a = p.parse_args()
    rows = load(a.results)
    rows = rows[(rows["c0"] == a.c0) & (rows["flow"] == FLOWS[a.flow]) & (rows["status"] != 1)]
    if not len(rows):
        raise SystemExit(f"{a.results}: no completed jobs at c0 = {a.c0}, flow = {a.flow}")
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    for row in np.sort(rows, order="k_bend"):
        lam, period = series(a.results, row, "lambda_xz", "period")
        label = f"k(B)* = {row['k_bend']:g}" + ("" if row["status"] == 0 else " (unconverged)")
        left.plot(np.arange(len(lam)) / 2, lam, marker=".", label=label)
        right.plot(np.arange(1, len(period) + 1), period, marker=".", label=label)
    left.set(xlabel="rotation number", ylabel="λxz (degrees)", title=f"C0 = {a.c0:g}, {a.flow} shear")
    right.set(xlabel="rotation number", ylabel="T γ̇", title="period of each rotation")
    left.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.output, dpi=120)
    print(f"wrote {a.output}", file=sys.stderr)


if __name__ == "__main__":
    main()
