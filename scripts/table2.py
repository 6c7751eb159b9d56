#!/usr/bin/env python3
"""Table II from a results file, in Python: the drift arrows (simple shear, parabolic in
parentheses) beside the paper's cells, with the count of agreements.

    python3 scripts/table2.py results/table2.h5
    python3 scripts/table2.py results/table2.h5 results/table2-rpy.h5   # both, and the cells that differ
    python3 scripts/table2.py results/table2-chaos.h5   # a sweep with members: each cell's answer

The same grid as `fibersweep table`, from the file alone (h5py); the paper's cells come from
docs/paper-table2.toml. Extra axes (dt, integrator, ...) give one table per combination. For a
sweep with members (`ensemble = K`) each cell is its members' answer from `/ensembles`: the
statistical arrow with the members behind it and the regime (R regular, C chaotic, U undecided)
beside the paper's arrow, then the Lyapunov table (the members' exponent over the second half of
their runs, which the regime reads, and over the whole run).
"""
import argparse
import pathlib
import tomllib

import h5py
import numpy as np

from fibersweep import axes, ensembles, labels, load

ROOT = pathlib.Path(__file__).resolve().parent.parent
ARROW = {1: "↑", 0: "×", -1: "↓"}
SIMPLE, PARABOLIC = 0, 1
OK, FAILED, UNCONVERGED = 0, 1, 2


def paper_cells(name="paper-table2.toml"):
    """The paper's cells (of docs/NAME) by (k_bend, c0, flow), and the fiber they are for."""
    table = tomllib.loads((ROOT / "docs" / name).read_text())
    cells = {}
    for row in table["row"]:
        for k, cell in zip(table["k_bend"], row["cells"]):
            parts = [p for p in cell.replace(")", "").split("(") if p]
            if parts and parts[0] != "-":
                cells[(float(k), row["c0"], SIMPLE)] = parts[0]
            if len(parts) > 1:
                cells[(float(k), row["c0"], PARABOLIC)] = parts[1]
    return cells, table["fiber"]


def ours(row):
    return {OK: ARROW[int(row["drift"])], UNCONVERGED: "?", FAILED: "!"}[int(row["status"])]


def print_table(rows, paper, ours=ours, width=16):
    ks = sorted(set(rows["k_bend"].tolist()))
    c0s = sorted(set(rows["c0"].tolist()), reverse=True)
    agree = {SIMPLE: [0, 0], PARABOLIC: [0, 0]}
    print(f"{'C0':<8}" + "".join(f"{k:<{width}g}" for k in ks))
    for c in c0s:
        line = f"{'∞' if np.isinf(c) else f'{c:g}':<8}"
        for k in ks:
            cell = ""
            for flow in (SIMPLE, PARABOLIC):
                hit = rows[(rows["k_bend"] == k) & (rows["c0"] == c) & (rows["flow"] == flow)]
                if not len(hit):
                    continue
                mine, theirs = ours(hit[0]), paper.get((k, c, flow))
                mark = ""
                if theirs is not None and hit[0]["status"] == OK:
                    agree[flow][1] += 1
                    agree[flow][0] += mine == theirs
                    mark = "=" if mine == theirs else "≠"
                text = f"{mine}{mark}/{theirs or '-'}"
                cell += f"({text})" if flow == PARABOLIC else text
            line += f"{cell:<{width}}"
        print(line)
    for flow, name in ((SIMPLE, "simple shear"), (PARABOLIC, "parabolic")):
        if agree[flow][1]:
            print(f"{name}: {agree[flow][0]} of {agree[flow][1]} compared cells agree with the paper")


def show(path, paper_file="paper-table2.toml", ours=ours, width=16):
    """Print the table of `path` (one per combination of extra axes) beside docs/PAPER_FILE."""
    rows, (paper, fiber) = load(path), paper_cells(paper_file)
    if not all(np.all(rows[key] == value) for key, value in fiber.items()):
        print("not the paper's fiber (" + ", ".join(f"{k} = {v}" for k, v in fiber.items()) + "): nothing to compare with")
        paper = {}
    others = [x for x in axes(path) if x not in ("k_bend", "c0", "flow")]
    print("cells: ours=/≠ against the paper's, then the paper's; ? unconverged, ! failed")
    groups = sorted(set(tuple(r[x].item() for x in others) for r in rows)) if others else [()]
    names = {x: labels(path, x) for x in others}  # enum axes by name (twist_reading=axial, not =1)
    for g in groups:
        sel = np.ones(len(rows), bool)
        for x, v in zip(others, g):
            sel &= rows[x] == v
        if others:
            print("\n" + " ".join(f"{x}={names[x].get(v, v)}" for x, v in zip(others, g)))
        print_table(rows[sel], paper, ours, width)


def c0_text(c):
    return "∞" if np.isinf(c) else f"{c:g}"


def print_cells(group, entry, width):
    """The cells of an ensembles group, one table per flow, k(B)* across and C0 down: entry(cell,
    k, c0, flow) for each cell the group holds, - for the others."""
    ks, c0s = sorted(group["k_bend"].unique()), sorted(group["c0"].unique(), reverse=True)
    for flow in [f for f in ("simple", "parabolic") if (group["flow"] == f).any()]:
        print(f"{flow} shear")
        print(f"{'C0':<8}" + "".join(f"{k:<{width}g}" for k in ks))
        for c in c0s:
            line = f"{c0_text(c):<8}"
            for k in ks:
                hit = group[(group["k_bend"] == k) & (group["c0"] == c) & (group["flow"] == flow)]
                text = entry(hit.iloc[0], k, c, flow) if len(hit) else "-"
                line += f"{text:<{width}}"
            print(line)


def show_ensembles(path, width=22):
    """Each cell's ensemble answer beside the paper's arrow, then the Lyapunov table."""
    cells, (paper, fiber) = ensembles(path), paper_cells()
    if not all((cells[key] == value).all() for key, value in fiber.items()):
        print("not the paper's fiber (" + ", ".join(f"{k} = {v}" for k, v in fiber.items()) + "): nothing to compare with")
        paper = {}
    flow_code = {"simple": SIMPLE, "parabolic": PARABOLIC}
    others = [x for x in axes(path) if x not in ("k_bend", "c0", "flow", "seed")]
    groups = cells.groupby(others, observed=True) if others else [((), cells)]
    for key, group in groups:
        if others:
            print("\n" + " ".join(f"{x}={v}" for x, v in zip(others, np.atleast_1d(key))))
        tally = {}  # regime -> [agree, compared]

        def answer(e, k, c, flow):
            mine, theirs = ARROW[{"up": 1, "no-drift": 0, "down": -1}[e["drift"]]], paper.get((k, c, flow_code[flow]))
            behind = {"↑": e["drift_up"], "×": e["drift_none"], "↓": e["drift_down"]}[mine]
            regime = str(e["regime"])[0]
            mark = ""
            if theirs is not None:
                t = tally.setdefault(regime, [0, 0])
                t[0], t[1] = t[0] + (mine == theirs), t[1] + 1
                mark = "=" if mine == theirs else "≠"
            return f"{mine}{mark} {regime} {behind}/{e.members} {theirs or '-'}"

        print("Table II from ensembles: the statistical arrow (=/≠ the paper's), its regime, members drifting that way / members; then the paper's")
        print_cells(group, answer, width)
        for regime, name in (("R", "regular"), ("C", "chaotic"), ("U", "undecided")):
            if regime in tally:
                print(f"{name} cells: {tally[regime][0]} of {tally[regime][1]} agree with the paper")
        print("\nLyapunov exponents (γ̇): the members' mean over the second half of the run ± its error / over the whole run")
        print_cells(group, lambda e, *_: f"{e['lyapunov_late']:.4f}±{e['lyapunov_late_stderr']:.4f}/{e['lyapunov_exponent']:.4f}", width)


def compare(a, b):
    """The cells (k_bend, c0, flow) whose outcome differs between results files `a` and `b`."""
    paper, _ = paper_cells()
    rows = {path: {(float(r["k_bend"]), float(r["c0"]), int(r["flow"])): r for r in load(path)} for path in (a, b)}
    common = sorted(set(rows[a]) & set(rows[b]), key=lambda c: (c[2], c[0], -c[1]))
    differ = [c for c in common if ours(rows[a][c]) != ours(rows[b][c])]
    print(f"\n{len(differ)} of {len(common)} cells differ between {a} and {b}:")
    for k, c0, flow in differ:
        ra, rb = rows[a][(k, c0, flow)], rows[b][(k, c0, flow)]
        name = "simple" if flow == SIMPLE else "parabolic"
        print(
            f"  k_bend = {k:g}, C0 = {'∞' if np.isinf(c0) else f'{c0:g}'}, {name}: {ours(ra)} ({ra['drift_rate']:+.3f}°/rotation, final λxz {ra['lambda_last']:.2f}°)"
            f" against {ours(rb)} ({rb['drift_rate']:+.3f}°/rotation, final λxz {rb['lambda_last']:.2f}°); paper {paper.get((k, c0, flow), '-')}"
        )


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results")
    p.add_argument("other", nargs="?", help="a second results file of the same grid: both tables, then the cells that differ")
    a = p.parse_args()
    with h5py.File(a.results, "r") as f:
        with_members = "ensembles" in f
    if with_members:
        show_ensembles(a.results)
        return
    show(a.results)
    if a.other:
        print(f"\n{a.other}:")
        show(a.other)
        compare(a.results, a.other)


if __name__ == "__main__":
    main()
