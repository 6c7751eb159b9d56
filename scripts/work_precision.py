#!/usr/bin/env python3
"""Log-log plots of error against cost from the work-precision CSV: against the evaluations (solves,
which repeat exactly on any machine) in the top row, against wall time in the bottom one.

Usage: python3 scripts/work_precision.py work_precision.csv work_precision.png
(the CSV comes from `cargo run --release -p fiber-core --example work_precision -- work_precision.csv`).
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main(src, dst):
    rows = list(csv.DictReader(open(src, encoding="utf-8")))
    cases = sorted({r["case"] for r in rows})
    fig, axes = plt.subplots(2, len(cases), figsize=(5 * len(cases), 8.4), squeeze=False)
    for column, case in enumerate(cases):
        series = defaultdict(list)
        for r in rows:
            if r["case"] == case and float(r["error"]) > 0:
                key = r["integrator"] + (" (adaptive)" if r["setting"].startswith("tol") and not r["integrator"].startswith("auto") else "")
                series[key].append((float(r["solves"]), float(r["wall_s"]), float(r["error"])))
        for row, (cost, label) in enumerate([(0, "evaluations (solves)"), (1, "wall time (s)")]):
            ax = axes[row][column]
            for key, pts in sorted(series.items()):
                pts.sort()
                style = "kx" if key.startswith("auto") else "o-"
                ax.loglog([p[cost] for p in pts], [p[2] for p in pts], style, label=key, markersize=9 if key.startswith("auto") else 5)
            ax.set_title(case)
            ax.set_xlabel(label)
            ax.set_ylabel("error")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(dst, dpi=110)
    print(f"wrote {dst}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "work_precision.csv", sys.argv[2] if len(sys.argv) > 2 else "work_precision.png")
