#!/usr/bin/env python3
"""The rheology of a fiber tumbling in simple shear across the elastoviscous number: runs
sweeps/rheology-mu.toml in-process (fibersweep.run) and draws the intrinsic viscosity [η] and the
normal stress differences N1, N2 (per fiber, πησ³) against μ̄, the buckling onsets of
docs/buckling.md marked; prints the table docs/stress.md shows.

    python3 scripts/rheology_mu.py [results/rheology-mu.h5] [docs/rheology_mu.png]
"""
import pathlib
import sys

import fibersweep
import fibersweep.plot
from morphology import FROZEN
from morphology import ONSET as MORPHOLOGY_ONSET

ROOT = pathlib.Path(__file__).resolve().parents[1]
# The tumbling fiber's onsets and the frozen-orientation estimates (docs/buckling.md, "In shear").
ONSET = {n: MORPHOLOGY_ONSET[n] for n in (20, 40)}


def main():
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "results" / "rheology-mu.h5"
    figure = sys.argv[2] if len(sys.argv) > 2 else None
    out.parent.mkdir(parents=True, exist_ok=True)
    jobs = fibersweep.run(ROOT / "sweeps" / "rheology-mu.toml", out, force=True, progress=False).sort_values(["n_beads", "mu_bar"])
    print("| N | μ̄ | [η] | η_p | N1 (πησ³) | N2 (πησ³) | N1/η_p |")
    print("|---|---|---|---|---|---|---|")
    for _, r in jobs.iterrows():
        print(f"| {r.n_beads} | {r.mu_bar:g} | {r.intrinsic_viscosity:.4f} | {r.eta_p_mean:.3f} | {r.n1_mean:.3g} | {r.n2_mean:.2g} | {r.n1_mean / r.eta_p_mean:.2g} |")
    if figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
        fibersweep.plot.rheology(jobs, ax=(left, right), marks=FROZEN.values())
        for x in ONSET.values():
            for ax in (left, right):
                ax.axvline(x, color="k", lw=0.8, ls="--")
        left.set_title("Shear thinning by buckling (c0 = ∞)")
        right.set_title("N1, |N2| (dashed: onsets; dotted: frozen C, S)")
        fig.tight_layout()
        fig.savefig(figure, dpi=100)
        print(figure)

if __name__ == "__main__":
    main()
