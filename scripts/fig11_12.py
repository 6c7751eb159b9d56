#!/usr/bin/env python3
"""Figs. 11 and 12 of the paper: λxz (left) and T γ̇ (right) against rotation number, one line per
k(B)*, for the jobs of a results file at one C0 and flow. With --by KEY (a further axis of the
sweep, for example twist_reading), one row of panels per value of KEY.

    python3 scripts/fig11_12.py results/table2.h5 --c0 0.1 --flow simple -o fig11_12.png
    python3 scripts/fig11_12.py results/table2-readings.h5 --c0 0.1 --by twist_reading -o readings.png
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from fibersweep import labels, load, series

FLOWS = {"simple": 0, "parabolic": 1}


def values_of(path, rows, key):
    """(code, name) of each value of `key` among `rows` (an enum's member names, or the numbers)."""
    names = labels(path, key)
    return [(v, names.get(int(v), f"{v:g}") if names else f"{v:g}") for v in np.unique(rows[key])]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results")
    p.add_argument("--c0", type=float, default=0.1)
    p.add_argument("--flow", choices=FLOWS, default="simple")
    p.add_argument("--by", help="one row of panels per value of this parameter")
    p.add_argument("-o", "--output", default="fig11_12.png")
    a = p.parse_args()
    rows = load(a.results)
    rows = rows[(rows["c0"] == a.c0) & (rows["flow"] == FLOWS[a.flow]) & (rows["status"] != 1)]
    if not len(rows):
        raise SystemExit(f"{a.results}: no completed jobs at c0 = {a.c0}, flow = {a.flow}")
    if a.by and a.by not in rows.dtype.names:
        raise SystemExit(f"{a.results}: --by {a.by}: not a parameter of the file")
    groups = values_of(a.results, rows, a.by) if a.by else [(None, "")]
    fig, axes = plt.subplots(len(groups), 2, figsize=(10, 3.6 * len(groups)), squeeze=False)
    for (code, name), (left, right) in zip(groups, axes):
        chosen = rows if code is None else rows[rows[a.by] == code]
        for row in np.sort(chosen, order="k_bend"):
            lam, period = series(a.results, row, "lambda_xz", "period")
            label = f"k(B)* = {row['k_bend']:g}" + ("" if row["status"] == 0 else " (unconverged)")
            left.plot(np.arange(len(lam)) / 2, lam, marker=".", label=label)
            right.plot(np.arange(1, len(period) + 1), period, marker=".", label=label)
        title = f"C0 = {a.c0:g}, {a.flow} shear" + (f", {a.by} = {name}" if a.by else "")
        left.set(xlabel="rotation number", ylabel="λxz (degrees)", title=title)
        right.set(xlabel="rotation number", ylabel="T γ̇", title="period of each rotation")
        left.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.output, dpi=110)
    print(f"wrote {a.output}", file=sys.stderr)


if __name__ == "__main__":
    main()
