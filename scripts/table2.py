#!/usr/bin/env python3
"""Table II from a results file, in Python: the drift arrows (simple shear, parabolic in
parentheses) beside the paper's cells, with the count of agreements.

    python3 scripts/table2.py results/table2.h5
    python3 scripts/table2.py results/table2.h5 results/table2-rpy.h5   # both, and the cells that differ

The same grid as `fibersweep table`, from the file alone (h5py); the paper's cells come from
docs/paper-table2.toml. Extra axes (dt, integrator, ...) give one table per combination.
"""
import argparse
import pathlib
import tomllib

import h5py
import numpy as np

from fibersweep import axes, load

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
    with h5py.File(path, "r") as f:  # enum axes by name (twist_reading=axial, not =1)
        mappings = {x: h5py.check_enum_dtype(f["jobs"].dtype[x]) or {} for x in others}
    names = {x: {code: name.lower() for name, code in m.items()} for x, m in mappings.items()}
    for g in groups:
        sel = np.ones(len(rows), bool)
        for x, v in zip(others, g):
            sel &= rows[x] == v
        if others:
            print("\n" + " ".join(f"{x}={names[x].get(v, v)}" for x, v in zip(others, g)))
        print_table(rows[sel], paper, ours, width)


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
    show(a.results)
    if a.other:
        print(f"\n{a.other}:")
        show(a.other)
        compare(a.results, a.other)


if __name__ == "__main__":
    main()
