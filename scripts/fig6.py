#!/usr/bin/env python3
"""Fig. 6 of the paper: a stiff fiber's normalised end-to-end vector over its fourth full period,
C = 0.05, 0.1 and 0.5, beside Jeffery's orbits at the fiber's equivalent aspect ratio (from its own
period), simple and parabolic shear.

    python3 scripts/fig6.py sweeps/fig6.toml docs/fig6.png

The runs are the sweep file's, in-process (fibersweep.one). Jeffery's orbit is computed here:
tan θ = C·ar_e / √(ar_e² cos²φ + sin²φ), θ from the vorticity axis Z, φ from Y toward X (Eq. 1), with
ar_e the larger root of T γ̇ = 2π (ar_e + 1/ar_e) for the fiber's fourth period. `orbits()` returns
what is plotted; python/tests holds the points to the curves.
"""
import math

import numpy as np

import fibersweep
from sphere import arguments, unit_sphere

SAMPLE_EVERY = 5


def equivalent_aspect_ratio(period):
    p = period / (2 * math.pi)
    return 0.5 * (p + math.sqrt(p * p - 4))


def jeffery_theta(c, ar, phi):
    return np.arctan2(c * ar, np.sqrt(ar**2 * np.cos(phi) ** 2 + np.sin(phi) ** 2))


def orbits(sweep):
    """Per run: its parameters, ar_e, and the fourth period's samples as unit vectors with their
    θ, φ and the Jeffery θ at each φ."""
    out = []
    for params in fibersweep.points(sweep):
        r = fibersweep.one(samples=SAMPLE_EVERY, **params)
        t0, t1 = r.t_cross[6], r.t_cross[8]  # rotation 4: crossings 6 to 8 (the start is 0)
        samples = [s for s in r.samples if t0 <= s["t"] <= t1]
        p = np.array([s["end_to_end"] for s in samples])
        p /= np.linalg.norm(p, axis=1)[:, None]
        theta, phi = np.array([s["theta"] for s in samples]), np.array([s["phi"] for s in samples])
        ar_e = equivalent_aspect_ratio(t1 - t0)
        out.append(dict(params=params, ar_e=ar_e, unit=p, theta=theta, phi=phi, jeffery=jeffery_theta(params["c0"], ar_e, phi)))
    return out


def main():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    a = arguments(__doc__)
    runs = orbits(a.sweep)
    fig = plt.figure(figsize=(11, 5.2))
    phi_line = np.linspace(0, 2 * np.pi, 400)
    for col, flow in enumerate(["simple", "parabolic"]):
        ax = unit_sphere(fig, (1, 2, col + 1), f"{flow} shear: fourth period, Jeffery's orbits (lines)")
        for run, colour in zip([r for r in runs if r["params"]["flow"] == flow], ["C0", "C1", "C2"]):
            c, ar_e = run["params"]["c0"], run["ar_e"]
            th = jeffery_theta(c, ar_e, phi_line)
            # θ from Z, φ from Y toward X: x = sin θ sin φ, y = sin θ cos φ, z = cos θ (both ends).
            for sign in (1, -1):
                ax.plot(sign * np.sin(th) * np.sin(phi_line), sign * np.sin(th) * np.cos(phi_line), sign * np.cos(th), color=colour, lw=1)
            p = run["unit"]
            ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=8, facecolors="none", edgecolors=colour, label=f"C = {c:g} (ar_e = {ar_e:.3f})")
        ax.legend(fontsize=8, loc="upper left")
        ax.view_init(elev=20, azim=35)
    fig.suptitle("Fig. 6: stiff fiber (N = 15, k(B)* = 2500), normalised end-to-end vector (open circles)")
    fig.tight_layout()
    fig.savefig(a.png, dpi=110)
    for run in runs:
        worst = np.degrees(np.max(np.abs(run["theta"] - run["jeffery"])))
        print(f"{run['params']['flow']:>9} C = {run['params']['c0']:<5g} ar_e = {run['ar_e']:.4f}: {len(run['theta'])} points, within {worst:.4f}° of Jeffery's θ(φ)")
    print(f"{a.png}")


if __name__ == "__main__":
    main()
