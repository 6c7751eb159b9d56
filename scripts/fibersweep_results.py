"""Load a fibersweep results file.

    from fibersweep_results import load, series, to_xarray
    jobs = load("results/table2.h5")          # numpy structured array, sorted by job_id
    t, lam = series("results/table2.h5", jobs[0], "t_cross", "lambda_xz")
    t, xyz = snapshots("results/figs13-17.h5", jobs[0])   # xyz: (snapshots, beads, 3)
    ds = to_xarray("results/table2.h5")       # needs xarray: dims are the sweep's axes
"""
import json
import pathlib

import h5py
import numpy as np

# Which row offset and count (`<group>_offset`, `<group>_count`) select each series, from the schema.
SCHEMA = pathlib.Path(__file__).resolve().parent.parent / "results-schema" / "schema.json"
GROUP = {path.split("/", 1)[1]: d["index"] for path, d in json.loads(SCHEMA.read_text())["datasets"].items() if "index" in d}


def load(path):
    """All finished jobs, sorted by job_id, as a numpy structured array; messages as a field-free list."""
    with h5py.File(path, "r") as f:
        rows = f["jobs"][:]
    return np.sort(rows, order="job_id")


def messages(path):
    """job_id -> failure or unconverged message, for rows that have one."""
    with h5py.File(path, "r") as f:
        ids, msgs = f["jobs"]["job_id"], f["messages"].asstr()[:]
    return {int(i): m for i, m in zip(ids, msgs) if m}


def series(path, row, *names):
    """One job's series by name (per crossing, per rotation, per snapshot: GROUP says which)."""
    out = []
    with h5py.File(path, "r") as f:
        for name in names:
            key = GROUP[name]
            off, cnt = int(row[f"{key}_offset"]), int(row[f"{key}_count"])
            out.append(f["series/" + name][off:off + cnt])
    return out[0] if len(out) == 1 else out


def snapshots(path, row):
    """One job's snapshots of its last rotation: times (M,) and bead centres (M, n_beads, 3)."""
    t, xyz = series(path, row, "snapshot_t", "snapshot_xyz")
    return t, xyz.reshape(len(t), int(row["n_beads"]), 3)


def axes(path):
    with h5py.File(path, "r") as f:
        return [a for a in f.attrs["axes"].split(",") if a]


def to_xarray(path):
    """The scalar outcomes as an xarray Dataset whose dimensions are the sweep's axes."""
    import xarray as xr

    rows = load(path)
    dims = axes(path)
    with h5py.File(path, "r") as f:
        enums = {d: h5py.check_enum_dtype(f["jobs"].dtype[d]) for d in dims}
    coords = {d: np.unique(rows[d]) for d in dims}
    shape = tuple(len(coords[d]) for d in dims)
    index = tuple(np.searchsorted(coords[d], rows[d]) for d in dims)
    data = {}
    for name in rows.dtype.names:
        if name in dims or name.endswith(("_offset", "_count")):
            continue
        kind = rows.dtype[name].kind
        arr = np.full(shape, np.nan) if kind == "f" else np.full(shape, -1, dtype=np.int64)
        arr[index] = rows[name]
        data[name] = (dims, arr)
    # Enum axes (flow, integrator) get their names as coordinates.
    for d, mapping in enums.items():
        if mapping:
            names = {v: k.lower() for k, v in mapping.items()}
            coords[d] = [names[int(v)] for v in coords[d]]
    return xr.Dataset(data, coords=coords)
