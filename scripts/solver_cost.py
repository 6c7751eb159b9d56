#!/usr/bin/env python3
"""Cost of one evaluation of the rates against N for each solver of Z ω = t, log-log.

Reads the CSV of `cargo run --release -p fiber-core --example solver_cost -- docs/solver_cost.csv`
(the fastest of 30 alternating batches per solver and N), prints the chain's speed-up over the
dense LU and the fitted slope of log(cost) against log(N) for each solver, and draws the plot.

Usage: python3 scripts/solver_cost.py docs/solver_cost.csv docs/solver_cost.png
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def slope(points):
    """Least-squares slope of log(cost) against log(N)."""
    xs = [math.log(n) for n, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def main(src, dst):
    rows = list(csv.DictReader(open(src, encoding="utf-8")))
    data = {
        solver: [(int(r["n_beads"]), float(r[f"{solver}_seconds"])) for r in rows if r[f"{solver}_seconds"]]
        for solver in ("lu", "chain")
    }
    lu = dict(data["lu"])
    for n, t in data["chain"]:
        if n in lu:
            print(f"N = {n:4}: lu/chain = {lu[n] / t:6.1f}")
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    for solver, points in data.items():
        # The slope where the leading term dominates.
        s = slope([p for p in points if p[0] >= 30])
        print(f"{solver}: slope {s:.2f} for N ≥ 30")
        ax.loglog([n for n, _ in points], [t * 1e6 for _, t in points], "o-", label=f"{solver} (slope {s:.2f} for N ≥ 30)")
    ax.set_xlabel("beads N")
    ax.set_ylabel("one evaluation of the rates (µs)")
    ax.set_title("Z ω = t: dense LU against the chain's hinge forces")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(dst, dpi=120)
    print(f"wrote {dst}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
