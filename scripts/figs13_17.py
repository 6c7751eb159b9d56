#!/usr/bin/env python3
"""Figs. 13–17 of the paper: the fiber through its last half rotation, projected on the YZ, XZ and
XY planes (rows), time increasing from left to right, each panel centred on the fiber's centre.
The panels are at equal steps of the end-to-end vector's angle in the XY view, not of time: the
flip through the gradient direction takes a small part of the half rotation.

    python3 scripts/figs13_17.py results/figs13-17.h5 -o docs/      # the five figures
    python3 scripts/figs13_17.py results/figs13-17.h5 --job 3 -o job3.png

Reads the snapshots a sweep with `record = "last_rotation"` keeps (sweeps/figs13-17.toml); the
title gives the case and the class the run gives that half rotation, beside the paper's.
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from fibersweep import load, series, snapshots
from table3 import class_names

# (figure, k(B)*, C0, flow code, the paper's class, caption)
FIGURES = [
    (13, 70, np.inf, 0, "3A", "springy rotation, C = ∞"),
    (14, 20, 0.5, 1, "3C2", "pure S-turn, parabolic, drifted to C = ∞"),
    (15, 10, 0.5, 0, "3C1", "S-loopturn, drifting toward C = ∞"),
    (16, 50, 0.5, 0, "3B", "U-turn, drifting toward C = ∞"),
    (17, 70, 0.5, 0, "2", "flexible spin-rotation, intermediate orbit"),
]
PANELS = 8
VIEWS = (("YZ", 2, 1), ("XZ", 0, 2), ("XY", 0, 1))  # (name, horizontal axis, vertical axis)
AXIS = "XYZ"


def draw(path, row, title, out):
    t, xyz = snapshots(path, row)
    if not len(t):
        raise SystemExit(f"{path}: job {row['job_id']} kept no snapshots: run its sweep with [sweep] record = \"last_rotation\"")
    t_cross = series(path, row, "t_cross")
    half = np.flatnonzero((t >= t_cross[-2]) & (t <= t_cross[-1]))  # the last half rotation
    ends = xyz[half, -1] - xyz[half, 0]
    angle = np.unwrap(np.arctan2(ends[:, 1], ends[:, 0]))
    targets = np.linspace(angle[0], angle[-1], PANELS)
    picks = [int(half[np.argmin(np.abs(angle - a))]) for a in targets]
    reach = 0.5 * np.max(np.linalg.norm(xyz[:, -1] - xyz[:, 0], axis=1)) + 1.0
    fig, axes = plt.subplots(3, PANELS, figsize=(1.6 * PANELS, 5.2), squeeze=False)
    for col, k in enumerate(picks):
        beads = xyz[k] - xyz[k].mean(axis=0)
        for r, (name, h, v) in enumerate(VIEWS):
            ax = axes[r, col]
            ax.plot(beads[:, h], beads[:, v], "-", color="0.6", lw=0.8)
            ax.scatter(beads[:, h], beads[:, v], s=12, c=np.arange(len(beads)), cmap="viridis", zorder=3)
            ax.set_xlim(-reach, reach)
            ax.set_ylim(-reach, reach)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            if col == 0:
                ax.set_ylabel(f"{name}\n{AXIS[v]} ↑, {AXIS[h]} →", fontsize=8)
            if r == 0:
                ax.set_title(f"γ̇t = {t[k]:.0f}", fontsize=8)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    print(f"wrote {out}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results")
    p.add_argument("--job", type=int, help="draw this job only")
    p.add_argument("-o", "--out", default=".", help="a directory (the five figures) or, with --job, a PNG")
    a = p.parse_args()
    rows = load(a.results)
    names = class_names(a.results)
    if a.job is not None:
        row = rows[rows["job_id"] == a.job]
        if not len(row):
            raise SystemExit(f"{a.results}: no job {a.job}")
        row = row[0]
        draw(a.results, row, f"job {a.job}: k(B)* = {row['k_bend']:g}, C0 = {row['c0']:g}; class {names[int(row['class_last'])]}", a.out)
        return
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    for fig, k, c0, flow, paper, caption in FIGURES:
        hit = rows[(rows["k_bend"] == k) & (rows["c0"] == c0) & (rows["flow"] == flow)]
        if not len(hit):
            raise SystemExit(f"{a.results}: no job with k_bend = {k}, c0 = {c0}, flow = {flow} (Fig. {fig}): run sweeps/figs13-17.toml")
        row = hit[0]
        ours = names[int(row["class_last"])]
        flow_name = "simple" if flow == 0 else "parabolic"
        title = (f"Fig. {fig}: k(B)* = {k}, C0 = {'∞' if np.isinf(c0) else c0:}, {flow_name} shear, last half rotation; "
                 f"paper: {paper} ({caption}); this model: {ours}")
        draw(a.results, row, title, out / f"fig{fig}.png")


if __name__ == "__main__":
    main()
