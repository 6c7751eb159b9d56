#!/usr/bin/env python3
"""Figs. 4 and 5 of the paper: T γ̇ of rigid fibers against aspect ratio ar (left), and the
equivalent aspect ratio ar_e/ar (right), beside Jeffery's curve (ar_e = ar), Burgers' 0.74 for long
cylinders and the closed-form free-draining rigid chain (results-schema-independent: computed here
from N, k1, k2). Free-draining jobs are circles, jobs with bead–bead interactions (hydrodynamics =
rpy) squares; a table of ar_e/ar for both is printed.

    python3 scripts/fig4_5.py results/fig4.h5 -o fig4_5.png
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from fibersweep import labels, load

ZETA_T, ZETA_R = 3.0, 1.0  # bead translational and rotational resistance, units of πσ²η·σ^k


def jeffery_period(ar):
    return 2 * np.pi * (ar + 1 / ar)


def ar_e_from_period(t):
    x = t / (2 * np.pi)
    return (x + np.sqrt(x * x - 4)) / 2


def rigid_chain_ar_e(n, k1, k2):
    """Bretherton constant of a rigid bead chain: B = ζt S2 / (ζt S2 + N ζr), S2 = ℓ² N (N²−1)/12."""
    s2 = (1 + k1 + k2) ** 2 * n * (n * n - 1) / 12
    b = ZETA_T * s2 / (ZETA_T * s2 + n * ZETA_R)
    return np.sqrt((1 + b) / (1 - b))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results")
    p.add_argument("-o", "--output", default="fig4_5.png")
    a = p.parse_args()
    rows = load(a.results)
    rows = rows[rows["status"] == 0]
    models = labels(a.results, "hydrodynamics")
    table = {}
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    grid = np.linspace(2, 30, 200)
    left.plot(grid, jeffery_period(grid), "k-", lw=1, label="Jeffery, ar_e = ar")
    right.axhline(1.0, color="k", lw=1, label="Jeffery, ar_e = ar")
    right.axhline(0.74, color="grey", lw=1, ls=":", label="Burgers, long cylinders: 0.74")
    colours = {}
    for (k1, k2, code) in sorted(set(zip(rows["k1"].tolist(), rows["k2"].tolist(), rows["hydrodynamics"].tolist()))):
        model = models[code]
        sel = np.sort(rows[(rows["k1"] == k1) & (rows["k2"] == k2) & (rows["hydrodynamics"] == code)], order="n_beads")
        n = sel["n_beads"].astype(float)
        ar = 1 + (n - 1) * (1 + k1 + k2)
        t = sel["period_mean_last"]
        label = f"k1 = {k1:g}, k2 = {k2:g}, {model}"
        marker = "o" if model == "free-draining" else "s"
        line, = left.plot(ar, t, marker, color=colours.get((k1, k2)), label=label, mfc="none" if marker == "s" else None)
        colours[(k1, k2)] = line.get_color()
        right.plot(ar, ar_e_from_period(t) / ar, marker, color=line.get_color(), label=label, mfc="none" if marker == "s" else None)
        if model == "free-draining":
            right.plot(ar, rigid_chain_ar_e(n, k1, k2) / ar, "--", color=line.get_color(), lw=1, label=f"k1 = {k1:g}, k2 = {k2:g}: free-draining rigid chain, closed form")
        for nb, x, y in zip(sel["n_beads"].tolist(), ar.tolist(), (ar_e_from_period(t) / ar).tolist()):
            table.setdefault((k1, k2, nb, x), {})[model] = y
    left.set(xlabel="ar", ylabel="T γ̇", title="period of rigid fibers")
    right.set(xlabel="ar", ylabel="ar_e / ar", title="equivalent aspect ratio")
    left.legend(fontsize=8)
    right.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.output, dpi=120)
    names = sorted({m for v in table.values() for m in v})
    print(" k1   k2    N     ar  " + "  ".join(f"{m:>13}" for m in names) + "   (ar_e/ar)")
    for (k1, k2, nb, x), v in sorted(table.items()):
        print(f"{k1:4g} {k2:4g} {nb:4d} {x:6.2f}  " + "  ".join(f"{v.get(m, float('nan')):13.4f}" for m in names))
    print(f"wrote {a.output}", file=sys.stderr)


if __name__ == "__main__":
    main()
