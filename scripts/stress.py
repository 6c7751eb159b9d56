#!/usr/bin/env python3
"""The fiber's stress over the Table II grid: η_p (its share of the shear viscosity) and N1 against
k(B)*, a line for each C0 and flow, free-draining beside rpy.

    fibersweep run sweeps/table2-stress.toml
    python3 scripts/stress.py results/table2-stress.h5 docs/stress.png

Each point is a job's mean over its rotations (`eta_p_mean`, `n1_mean`, πησ³ per fiber) with its
batch-means error as a bar; the numbers plotted are printed as a table too (docs/stress.md).
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import fibersweep  # noqa: E402

C0S = [float("inf"), 0.5, 0.2, 0.1]
QUANTITIES = [("eta_p", "η_p = S_xy/γ̇  (πησ³ per fiber)"), ("n1", "N1/γ̇ = (S_xx − S_yy)/γ̇  (πησ³)")]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results")
    ap.add_argument("png")
    a = ap.parse_args()
    df = fibersweep.jobs(a.results)
    df = df[(df["status"] == "ok") & (df["stress"] == "on")]
    hydros = [h for h in ["free-draining", "rpy"] if h in set(df["hydrodynamics"])]
    fig, axes = plt.subplots(len(QUANTITIES), len(hydros), figsize=(5.5 * len(hydros), 8), squeeze=False, sharex=True)
    for col, hydro in enumerate(hydros):
        for row, (q, label) in enumerate(QUANTITIES):
            # One line per (C0, flow), each job's mean with its batch-means error (fibersweep.plot).
            ax = fibersweep.plot.column(a.results, q + "_mean", "k_bend", ax=axes[row][col], status="ok", stress="on", hydrodynamics=hydro)
            ax.set_xscale("log")
            ax.set_ylabel(label)
            ax.axhline(0.0, color="grey", lw=0.5)
            if row == 0:
                ax.set_title(hydro)
            ax.set_xlabel("k(B)*" if row == len(QUANTITIES) - 1 else "")
    fig.suptitle("The fiber's stress over the Table II grid (N = 15, ar ≈ 18, 24 rotations)")
    fig.tight_layout()
    fig.savefig(a.png, dpi=110)
    print(f"{a.png}: {len(df)} jobs")
    for hydro in hydros:
        for q, label in QUANTITIES:
            print(f"\n{hydro}, {label}, simple / parabolic")
            ks = sorted(set(df["k_bend"]))
            print("C0\\k(B)*  " + "".join(f"{k:<16g}" for k in ks))
            for c0 in C0S:
                cells = []
                for k in ks:
                    pair = []
                    for flow in ["simple", "parabolic"]:
                        sel = df[(df["hydrodynamics"] == hydro) & (df["flow"] == flow) & (df["c0"] == c0) & (df["k_bend"] == k)]
                        pair.append(f"{sel[q + '_mean'].iloc[0]:.3f}" if len(sel) else "-")
                    cells.append("/".join(pair))
                print(f"{c0:<10g}" + "".join(f"{c:<16}" for c in cells))


if __name__ == "__main__":
    main()
