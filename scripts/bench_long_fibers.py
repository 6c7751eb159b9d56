"""Long fibers with interactions: the iterative solver (`solver = "krylov"`) against the dense one
(`solver = "lu"`), old and new back to back in one run, CPU seconds of `fibersweep one` (its
children's rusage). Writes docs/long_fibers.csv and docs/long_fibers.png (per-solve cost against N,
log–log) and prints the tables docs/hydrodynamics.md shows.

Run: python3 scripts/bench_long_fibers.py              (about 4 minutes on the 2-core machine)
     python3 scripts/bench_long_fibers.py --quick      (the per-solve table only, a few minutes)
     python3 scripts/bench_long_fibers.py --crossover  (where `solver = "auto"` should switch to
                                                        krylov, unbounded and above the wall; 1 min)
     python3 scripts/bench_long_fibers.py --baseline ec44e73
                                                       (issue 41's targets against the code it was
                                                        filed on: that commit built in a worktree
                                                        under target/, then each run of the issue
                                                        on both binaries, alternating, twice; 6 min)
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BINARY = ROOT / "target" / "release" / "fibersweep"
# The fiber: N beads, k(B)* = 100, along the flow, rpy, bdf at its default tol.
FIBER = ["--k-bend", "100", "--c0", "inf", "--hydrodynamics", "rpy"]
# The pole-vault scene of sweeps/polevault-rpy.toml at N = 60 (the channel wide enough to flip).
POLE_VAULT = ["--n-beads", "60", "--k1", "0", "--k2", "0.1", "--k-bend", "2500", "--c0", "inf", "--height", "150",
              "--d-cm0", "4", "--wall", "repulsion", "--hydrodynamics", "rpy-wall", "--periods", "1"]


def one(args, threads=1, binary=BINARY):
    """`fibersweep one ARGS --json`'s JSON and wall seconds."""
    command = [str(binary), "one", "--threads", str(threads), "--json", *args]
    start = time.perf_counter()
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out, err = process.communicate()
    wall = time.perf_counter() - start
    if process.returncode != 0:
        sys.exit(f"{' '.join(command)} failed: {err.decode()}")
    return json.loads(out), wall


def cpu_of(args, threads=1, binary=BINARY):
    """(CPU seconds, wall seconds, JSON) of one run, CPU from the children's rusage."""
    before = os.times()
    result, wall = one(args, threads, binary)
    after = os.times()
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    return cpu, wall, result


def crossings_agree(a, b):
    """Largest relative difference of the crossing times and of λxz (degrees) of two runs."""
    times = max((abs(x / y - 1) for x, y in zip(a["t_cross"][1:], b["t_cross"][1:])), default=math.nan)
    lambdas = max((abs(x - y) for x, y in zip(a["lambda_xz"], b["lambda_xz"])), default=math.nan)
    return times, lambdas, len(a["t_cross"]) == len(b["t_cross"])


def per_solve(sizes, t_max):
    """Seconds per solve of each way at each N over the same stretch of the first rotation: the
    run's own clock on one thread (its JSON's wall_time; rusage counts in 10 ms, too coarse for the
    shorter runs)."""
    rows = []
    for n in sizes:
        row = {"n_beads": n}
        for solver in ["lu", "krylov"]:
            if solver == "lu" and n > 240:
                continue
            result, _ = one(["--n-beads", str(n), *FIBER, "--periods", "1", "--t-max", str(t_max), "--solver", solver])
            row[f"{solver}_seconds"] = result["wall_time"]
            row[f"{solver}_solves"] = result["solves"]
            row[f"{solver}_per_solve_ms"] = 1e3 * result["wall_time"] / result["solves"]
            if solver == "krylov":
                row["iterations_per_solve"] = result["krylov_iterations"] / result["solves"]
                row["preconditioner_factorizations"] = result["preconditioner_factorizations"]
        print(row, flush=True)
        rows.append(row)
    return rows


def figure(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for solver, label in [("lu", "dense (lu)"), ("krylov", "krylov")]:
        points = [(r["n_beads"], r[f"{solver}_per_solve_ms"]) for r in rows if f"{solver}_per_solve_ms" in r]
        ax.loglog(*zip(*points), "o-", label=label)
    n = [r["n_beads"] for r in rows]
    reference = rows[1]["krylov_per_solve_ms"] if len(rows) > 1 else rows[0]["krylov_per_solve_ms"]
    ax.loglog(n, [reference * (x / n[1]) ** 2 for x in n], "k:", label="∝ N²")
    ax.set_xlabel("beads N")
    ax.set_ylabel("CPU ms per solve")
    ax.set_title("rpy, k(B)* = 100, bdf at tol 1e-8")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def crossover():
    """krylov's wall time over lu's on one thread, each twice, alternating: unbounded (k(B)* = 100,
    four rotations) and 4σ above the wall (one rotation, the pole-vault's fiber and k(B)* = 100),
    the runs `krylov::FROM_BEADS` and `FROM_BEADS_ABOVE_WALL` were chosen by."""
    scenes = [("rpy, k(B)* = 100", ["--k-bend", "100", "--c0", "inf", "--periods", "4", "--hydrodynamics", "rpy"])]
    wall = ["--c0", "inf", "--height", "150", "--d-cm0", "4", "--wall", "repulsion", "--hydrodynamics", "rpy-wall", "--periods", "1"]
    scenes += [("rpy-wall, the pole-vault's fiber", ["--k1", "0", "--k2", "0.1", "--k-bend", "2500", *wall]),
               ("rpy-wall, k(B)* = 100", ["--k-bend", "100", *wall])]
    for label, args in scenes:
        for n in [15, 20, 25, 30]:
            times = {"lu": [], "krylov": []}
            for _ in range(2):
                for solver in times:
                    result, _ = one(["--n-beads", str(n), *args, "--solver", solver])
                    times[solver].append(result["wall_time"])
            ratios = [k / l for k, l in zip(times["krylov"], times["lu"])]
            print(f"{label}, N = {n}: krylov/lu {min(ratios):.2f}–{max(ratios):.2f} (lu {min(times['lu']):.3f} s)", flush=True)


def built_at(commit):
    """The release binary of `commit`, built once in a worktree under target/."""
    tree = ROOT / "target" / f"baseline-{commit}"
    if not tree.exists():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), commit], check=True)
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "sweep-runner"], cwd=tree, check=True)
    return tree / "target" / "release" / "fibersweep"


def baseline(commit):
    """Issue 41's runs on the code it was filed on (its default solver, lu) and on this build (its
    default, auto), alternating, twice each: CPU seconds and the ratio's range."""
    old = built_at(commit)
    runs = [("N = 120, one rotation", ["--n-beads", "120", *FIBER, "--periods", "1"]),
            ("pole-vault N = 60, rpy-wall", POLE_VAULT),
            ("N = 240, the first 40 time units", ["--n-beads", "240", *FIBER, "--periods", "1", "--t-max", "40"])]
    for label, args in runs:
        cpu = {"old": [], "new": []}
        for _ in range(2):
            old_cpu, _, before = cpu_of(args, binary=old)
            new_cpu, _, after = cpu_of(args)
            cpu["old"].append(old_cpu)
            cpu["new"].append(new_cpu)
        ratios = [n / o for n, o in zip(cpu["new"], cpu["old"])]
        times, lambdas, same = crossings_agree(after, before) if len(before["t_cross"]) > 1 else (math.nan, math.nan, True)
        print(f"{label}: {commit} {' '.join(f'{c:.2f}' for c in cpu['old'])} CPU s, this build ({after['solver']})"
              f" {' '.join(f'{c:.2f}' for c in cpu['new'])}: {min(ratios):.3f}–{max(ratios):.3f};"
              f" crossings {'same count' if same else 'DIFFERENT COUNT'}, times within {times:.1e}, λxz within {lambdas:.1e}°", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="only the per-solve table, over a shorter stretch")
    parser.add_argument("--crossover", action="store_true", help="only krylov against lu at N = 15–30, for auto's bounds")
    parser.add_argument("--baseline", metavar="COMMIT", help="only the issue's runs against COMMIT's build")
    args = parser.parse_args()
    if args.crossover:
        return crossover()
    if args.baseline:
        return baseline(args.baseline)
    sizes = [60, 120, 240, 480]
    rows = per_solve(sizes, 5 if args.quick else 20)
    exponent = math.log(rows[-1]["krylov_per_solve_ms"] / rows[0]["krylov_per_solve_ms"]) / math.log(sizes[-1] / sizes[0])
    print(f"krylov per-solve cost grows as N^{exponent:.2f} from N = {sizes[0]} to {sizes[-1]}")
    if args.quick:
        return
    with open(ROOT / "docs" / "long_fibers.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=sorted({k for r in rows for k in r}, key=lambda k: (k != "n_beads", k)))
        writer.writeheader()
        writer.writerows(rows)
    figure(rows, ROOT / "docs" / "long_fibers.png")

    print("\nwhole runs, one rotation (CPU s):")
    for label, common in [("N = 60", ["--n-beads", "60", *FIBER, "--periods", "1"]),
                          ("N = 120", ["--n-beads", "120", *FIBER, "--periods", "1"]),
                          ("pole-vault N = 60, rpy-wall", POLE_VAULT)]:
        dense_cpu, _, dense = cpu_of([*common, "--solver", "lu"])
        krylov_cpu, _, krylov = cpu_of([*common, "--solver", "krylov"])
        times, lambdas, same = crossings_agree(krylov, dense)
        print(f"{label}: lu {dense_cpu:.2f}, krylov {krylov_cpu:.2f} ({krylov_cpu / dense_cpu:.3f}); crossings {len(dense['t_cross'])}"
              f" {'same count' if same else 'DIFFERENT COUNT'}, times within {times:.1e} relative, λxz within {lambdas:.1e}°;"
              f" steps {dense['steps']} / {krylov['steps']}, solves {dense['solves']} / {krylov['solves']},"
              f" Newton iterations {dense['newton_iterations']} / {krylov['newton_iterations']}", flush=True)

    print("\nN = 240, the first 40 time units: lu against krylov, and krylov on 1 and 2 threads (wall s):")
    common = ["--n-beads", "240", *FIBER, "--periods", "1", "--t-max", "40"]
    dense_cpu, _, _ = cpu_of([*common, "--solver", "lu"])
    krylov_cpu, one_wall, a = cpu_of([*common, "--solver", "krylov"], threads=1)
    _, two_wall, b = cpu_of([*common, "--solver", "krylov"], threads=2)
    same = a["t_cross"] == b["t_cross"] and a["steps"] == b["steps"] and a["krylov_iterations"] == b["krylov_iterations"]
    print(f"lu {dense_cpu:.2f} CPU s, krylov {krylov_cpu:.2f} ({krylov_cpu / dense_cpu:.3f}); "
          f"1 thread {one_wall:.2f} s, 2 threads {two_wall:.2f} s ({one_wall / two_wall:.2f}×), {'identical' if same else 'DIFFERENT'} results")


if __name__ == "__main__":
    main()
