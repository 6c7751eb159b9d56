#!/usr/bin/env python3
"""Log-log plot of error against wall time from the work-precision CSV.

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
    fig, axes = plt.subplots(1, len(cases), figsize=(5 * len(cases), 4.2), squeeze=False)
    for ax, case in zip(axes[0], cases):
        series = defaultdict(list)
        for r in rows:
            if r["case"] == case and float(r["error"]) > 0:
                key = r["integrator"] + (" (adaptive)" if r["setting"].startswith("tol") else "")
                series[key].append((float(r["wall_s"]), float(r["error"])))
        for key, pts in sorted(series.items()):
            pts.sort()
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=key)
        ax.set_title(case)
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("error")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(dst, dpi=110)
    print(f"wrote {dst}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "work_precision.csv", sys.argv[2] if len(sys.argv) > 2 else "work_precision.png")
