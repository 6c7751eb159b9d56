#!/usr/bin/env python3
"""Work-precision from sweep results: error of the final λxz against wall time, per integrator.

    python3 scripts/work_precision_sweep.py results/work-precision.h5 results/work-precision-adaptive.h5 -o wp-sweep.png

For each k(B)*, the reference is the finest-step RK4 job; every other completed job's error is its
final λxz minus the reference's. Prints a Markdown table and draws a log-log plot, one panel per k(B)*.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from fibersweep import load

INTEGRATORS = {0: "euler", 1: "heun", 2: "rk4", 3: "bs32", 4: "ros2", 5: "ros34pw2"}
RK4, OK = 2, 0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results", nargs="+")
    p.add_argument("-o", "--output", default="wp-sweep.png")
    a = p.parse_args()
    rows = np.concatenate([load(r) for r in a.results])
    ks = sorted(set(rows["k_bend"].tolist()))
    fig, axes = plt.subplots(1, len(ks), figsize=(5 * len(ks), 4), squeeze=False)
    print("| k(B)* | integrator | setting | error (°) | wall (s) | steps |")
    print("|---|---|---|---|---|---|")
    for ax, k in zip(axes[0], ks):
        at = rows[(rows["k_bend"] == k) & (rows["status"] == OK)]
        rk4 = at[(at["integrator"] == RK4) & np.isnan(at["tol"])]
        ref = rk4[np.argmin(rk4["dt"])]
        for code, name in INTEGRATORS.items():
            mine = at[at["integrator"] == code]
            mine = mine[mine["job_id"] != ref["job_id"]] if code == RK4 else mine
            if not len(mine):
                continue
            err = np.abs(mine["lambda_last"] - ref["lambda_last"])
            for r, e in zip(mine, err):
                setting = f"tol={r['tol']:g}" if np.isfinite(r["tol"]) else f"dt={r['dt']:g}"
                print(f"| {k:g} | {name} | {setting} | {e:.2e} | {r['wall_time']:.2f} | {r['steps']} |")
            for adaptive in (False, True):
                sel = np.isfinite(mine["tol"]) == adaptive
                if sel.any():
                    # Connect the points in order of refinement (wall times are noisy).
                    order = np.argsort(-(mine["tol"] if adaptive else mine["dt"])[sel])
                    ax.loglog(mine["wall_time"][sel][order], np.maximum(err[sel][order], 1e-14), "o--" if adaptive else "o-",
                              label=name + (" (tol)" if adaptive else " (dt)"))
        ax.set(xlabel="wall time (s)", ylabel="|λxz error| after 5 rotations (°)",
               title=f"k(B)* = {k:g} (reference: rk4 dt = {ref['dt']:g})")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.output, dpi=120)
    print(f"wrote {a.output}", file=sys.stderr)


if __name__ == "__main__":
    main()
