#!/usr/bin/env python3
"""Fit the cost model of crates/sweep-runner/src/sweep/cost.rs to measured runs.

    python3 scripts/calibrate_cost.py [RESULTS_DIR]      (default results/cost-model)

runs the calibration sweeps of benches/cost-model/ (one thread, so that each job's wall time is
its CPU time; 4 min here on a fast hour) into RESULTS_DIR unless their results are there already, then
fits and prints the constants cost.rs holds:

- solves per rotation of each adaptive method whose steps the tolerance sets (bdf, ros34pw2,
  ros2): ln(solves / periods) = a + b ln tol + c ln N + d ln k(B)* + e w, with w = x²/(x² + 20),
  x = C0 N (how far the orbit leaves the vorticity axis: 0 on it, 1 in the flow-gradient plane),
  fitted by least squares in the logarithm and multiplied by the mean of the residuals'
  exponentials (Duan's smearing), so that sums over many jobs, not single jobs, come out unbiased;
- bs32's steps against its stability bound (the fastest joint rate over 2.5);
- seconds per solve: a cubic in N of bdf's for each solver and hydrodynamics (the chain, the
  dense LU, interacting beads), and the factor on it of the Rosenbrock and the explicit methods.

Steps are the machine's own business only through round-off: they carry to any machine. Seconds
are this machine's; the dry run scales them by the machine speed it measures (cli/speed.rs).
"""
import pathlib
import subprocess
import sys

import h5py
import numpy as np
import scipy.optimize

ROOT = pathlib.Path(__file__).resolve().parent.parent
SWEEPS = ROOT / "benches" / "cost-model"
STEP_METHODS = ["bdf", "ros34pw2", "ros2"]
INTEGRATORS = {"euler": 0, "heun": 1, "rk4": 2, "bs32": 3, "ros2": 4, "ros34pw2": 5, "bdf": 6}
HYDRODYNAMICS = {"free-draining": 0, "rpy": 1}
FAMILIES = {"bdf": ["bdf"], "rosenbrock": ["ros2", "ros34pw2"], "explicit": ["euler", "heun", "rk4", "bs32"]}


def results(out, name):
    path = out / f"{name}.h5"
    if not path.exists():
        subprocess.run(
            ["cargo", "run", "--release", "-q", "--bin", "fibersweep", "--", "run", str(SWEEPS / f"{name}.toml"), "-o", str(path), "--threads", "1", "--quiet"],
            check=True,
            cwd=ROOT,
        )
    jobs = h5py.File(path, "r")["jobs"][:]
    return jobs[(jobs["status"] == 0) & (jobs["steps"] > 0)]


def orbit_weight(c0, n):
    x2 = np.minimum(c0 * n, 1e150) ** 2
    return x2 / (x2 + 20.0)


def fit_steps(jobs):
    per_rotation = jobs["solves"] / jobs["periods"]
    features = np.column_stack(
        [np.ones(len(jobs)), np.log(jobs["tol"]), np.log(jobs["n_beads"]), np.log(jobs["k_bend"]), orbit_weight(jobs["c0"], jobs["n_beads"])]
    )
    coef, *_ = np.linalg.lstsq(features, np.log(per_rotation), rcond=None)
    residual = np.log(per_rotation) - features @ coef
    smear = np.mean(np.exp(residual))
    return coef, smear, np.exp(residual) / smear


def fit_cubic(n, seconds):
    """Seconds per solve as p0 + p1 N + p2 N² + p3 N³ (non-negative), in relative error."""
    basis = np.column_stack([np.ones_like(n), n, n**2, n**3]) / seconds[:, None]
    coef, _ = scipy.optimize.nnls(basis, np.ones_like(n))
    return coef


def main():
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "results" / "cost-model"
    out.mkdir(parents=True, exist_ok=True)
    print("solves per rotation: exp(a + b ln tol + c ln N + d ln k + e w) × smear")
    for method in STEP_METHODS:
        jobs = results(out, method)
        coef, smear, ratio = fit_steps(jobs)
        totals = [ratio[jobs["tol"] == tol].mean() for tol in np.unique(jobs["tol"])]
        print(
            f"  {method}: [{', '.join(f'{c:.4f}' for c in coef)}], smear {smear:.3f}; "
            f"single jobs within {ratio.min():.2f}–{ratio.max():.2f}×, each tolerance's mean {min(totals):.2f}–{max(totals):.2f}×"
        )
    bs32 = results(out, "bs32")
    print("  bs32: steps over its stability bound across the rigid span (t_max/2 ρ / 2.5, ρ = 3.9 k(B)*):", end=" ")
    bound = bs32["t_max"] / 2 * 3.9 * bs32["k_bend"] / 2.5
    print(", ".join(f"tol {tol:g} {np.mean(bs32['steps'][bs32['tol'] == tol] / bound[bs32['tol'] == tol]):.2f}" for tol in np.unique(bs32["tol"])))

    print("seconds per solve of bdf, p0 + p1 N + p2 N² + p3 N³, and the other families' factors on it:")
    solves = results(out, "solves")
    chain = {m: results(out, m) for m in STEP_METHODS + ["bs32", "fixed"]}
    kinds = {
        "chain": np.concatenate([chain[m] for m in chain]),
        "lu": solves[solves["hydrodynamics"] == HYDRODYNAMICS["free-draining"]],
        "rpy": solves[solves["hydrodynamics"] == HYDRODYNAMICS["rpy"]],
    }
    for kind, jobs in kinds.items():
        bdf = jobs[jobs["integrator"] == INTEGRATORS["bdf"]]
        coef = fit_cubic(bdf["n_beads"].astype(float), bdf["wall_time"] / bdf["solves"])
        per_solve = np.polyval(coef[::-1], jobs["n_beads"].astype(float))
        factors = []
        for family, members in FAMILIES.items():
            rows = np.isin(jobs["integrator"], [INTEGRATORS[m] for m in members])
            factors.append(f"{family} {np.sum(jobs['wall_time'][rows]) / np.sum(jobs['solves'][rows] * per_solve[rows]):.3f}")
        print(f"  {kind}: [{', '.join(f'{c:.3e}' for c in coef)}]; {', '.join(factors)}")
    fixed = chain["fixed"]
    print(f"  fixed steps: steps / (t_max/2 / dt) {np.sum(fixed['steps']) / np.sum(fixed['t_max'] / 2 / fixed['dt']):.3f} (one rotation)")
    for method in STEP_METHODS + ["bs32"]:
        jobs = chain[method]
        print(f"  {method}: solves per step {np.sum(jobs['solves']) / np.sum(jobs['steps']):.3f}")

if __name__ == "__main__":
    main()
