#!/usr/bin/env python3
"""The morphology diagram of a fiber tumbling in simple shear (sweeps/morphology-diagram.toml,
free-draining, and sweeps/morphology-diagram-rpy.toml, with interactions):
the shape class (rigid, C, S, snake turn: docs/buckling.md, "Shape classes") of each cell's
members across μ̄ and N, free-draining and rpy; the onset each row finds; and the rheology of the
same cells, [η] (against the rigid limit) and N1 against μ̄. Prints the tables docs/buckling.md
shows and draws the figure.

    fibersweep run sweeps/morphology-diagram.toml -o results/morphology-diagram.h5
    fibersweep run sweeps/morphology-diagram-rpy.toml -o results/morphology-diagram-rpy.h5
    python3 scripts/morphology.py results/morphology-diagram.h5 results/morphology-diagram-rpy.h5 [docs/morphology.png]
"""
import sys

import numpy as np

import fibersweep
import fibersweep.plot

# The tumbling fiber's onsets measured by bisection (compression 1 %, unseeded, free-draining;
# docs/buckling.md, "In shear") and the frozen-orientation estimates.
ONSET = {20: 1608.0, 40: 1916.0, 80: 2269.0}
FROZEN = {"C": 247.0, "S": 1020.3}
SHAPES = ["rigid", "C", "S", "snake"]
COLOURS = {"rigid": "tab:gray", "C": "tab:blue", "S": "tab:orange", "snake": "tab:red"}


def cells(paths):
    """One row per (hydrodynamics, N, μ̄): its members' last shape classes and Arlov classes, and
    the members' mean [η], N1, N2."""
    import pandas as pd

    jobs = pd.concat([fibersweep.jobs(p) for p in paths])
    jobs["hydrodynamics"] = jobs.hydrodynamics.astype(str)
    rows = []
    for (hydro, n, mu), members in jobs.groupby(["hydrodynamics", "n_beads", "mu_bar"], observed=True):
        shapes = sorted(members.shape_last.astype(str))
        rows.append(dict(hydrodynamics=hydro, n_beads=n, mu_bar=mu, shapes=shapes, classes=sorted(members.class_last.astype(str)),
                         intrinsic_viscosity=members.intrinsic_viscosity.mean(), n1=members.n1_mean.mean(), n2=members.n2_mean.mean()))
    return rows


def onset(rows, hydro, n):
    """The grid's interval where the members first all buckled: (last rigid μ̄, first buckled μ̄)."""
    line = sorted((r for r in rows if r["hydrodynamics"] == hydro and r["n_beads"] == n), key=lambda r: r["mu_bar"])
    for before, after in zip(line, line[1:]):
        if all(s == "rigid" for s in before["shapes"]) and all(s != "rigid" for s in after["shapes"]):
            return before["mu_bar"], after["mu_bar"]
    return None


def label(shapes):
    return shapes[0] if len(set(shapes)) == 1 else "/".join(shapes)


def main():
    paths = [a for a in sys.argv[1:] if a.endswith(".h5")] or ["results/morphology-diagram.h5", "results/morphology-diagram-rpy.h5"]
    figure = next((a for a in sys.argv[1:] if a.endswith(".png")), None)
    rows = cells(paths)
    mus = sorted({r["mu_bar"] for r in rows})
    for hydro, kind in [("free-draining", "shapes"), ("rpy", "shapes"), ("free-draining", "classes"), ("rpy", "classes")]:
        what = "shape class" if kind == "shapes" else "Arlov's class (Table III's rule)"
        print(f"\n{hydro}: {what} of the last half rotation (members agreeing, else each)")
        print("| N | " + " | ".join(f"{m:g}" for m in mus) + (" | onset |" if kind == "shapes" else " |"))
        print("|---" * (len(mus) + (2 if kind == "shapes" else 1)) + "|")
        for n in sorted({r["n_beads"] for r in rows}):
            line = {r["mu_bar"]: r for r in rows if r["hydrodynamics"] == hydro and r["n_beads"] == n}
            found = onset(rows, hydro, n)
            text = " | ".join(label(line[m][kind]) if m in line else "—" for m in mus)
            print(f"| {n} | {text} |" + (f" {'%g–%g' % found if found else '—'} |" if kind == "shapes" else ""))
    print("\nRheology, members' means ([η]; N1 and N2 per fiber, πησ³):")
    print("| hydrodynamics | N | μ̄ | shape | [η] | [η] / at the least μ̄ | N1 | N2 |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        rigid = min((q for q in rows if q["hydrodynamics"] == r["hydrodynamics"] and q["n_beads"] == r["n_beads"]), key=lambda q: q["mu_bar"])
        print(f"| {r['hydrodynamics']} | {r['n_beads']} | {r['mu_bar']:g} | {label(r['shapes'])} | {r['intrinsic_viscosity']:.4f} | "
              f"{r['intrinsic_viscosity'] / rigid['intrinsic_viscosity']:.4f} | {r['n1']:.3g} | {r['n2']:.2g} |")
    if not figure:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    ns = sorted({r["n_beads"] for r in rows})
    for ax, hydro in zip(axes[0], ("free-draining", "rpy")):
        for r in (r for r in rows if r["hydrodynamics"] == hydro):
            y = ns.index(r["n_beads"])
            for k, s in enumerate(r["shapes"]):
                ax.scatter(r["mu_bar"], y + 0.12 * (k - 0.5), color=COLOURS[s], marker="o", s=60)
        for n in ns:
            if hydro == "free-draining":
                ax.plot(ONSET[n], ns.index(n), "k|", ms=22, mew=2)
        for name, x in FROZEN.items():
            ax.axvline(x, color="gray", ls="--", lw=1)
            ax.text(x * 1.05, len(ns) - 0.6, f"frozen {name}", color="gray", rotation=90, va="top")
        ax.set_xscale("log")
        ax.set_xlim(5, 2e5)
        ax.set_yticks(range(len(ns)), [f"N = {n}" for n in ns])
        ax.set_ylim(-0.6, len(ns) - 0.4)
        ax.set(xlabel="μ̄ (the chain's)", title=f"shape class of the last half rotation, {hydro}" + (" (| the measured onset)" if hydro == "free-draining" else ""))
    for s, c in COLOURS.items():
        axes[0][0].scatter([], [], color=c, label=s)
    axes[0][0].legend(loc="lower right")
    import pandas as pd

    means = pd.DataFrame(rows).rename(columns={"n1": "n1_mean", "n2": "n2_mean"})
    fibersweep.plot.rheology(means, ax=axes[1], by=("hydrodynamics", "n_beads"), n2=False, marks=FROZEN.values())
    axes[1][0].set_title("shear thinning across the onset")
    axes[1][1].set_title("first normal stress difference (positive where buckled)")
    fig.tight_layout()
    fig.savefig(figure, dpi=90)
    print(figure)


if __name__ == "__main__":
    main()
