"""The fibersweep package against a results file the fibersweep binary writes (the 8-job tiny sweep
of tests/sweeps/good), read independently with h5py."""
import json
import os
import pathlib
import subprocess

import h5py
import numpy as np
import pytest

import fibersweep

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    binary = pathlib.Path(os.environ.get("FIBERSWEEP_BIN", ROOT / "target" / "release" / "fibersweep"))
    if not binary.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "sweep-runner"], cwd=ROOT, check=True)
    out = tmp_path_factory.mktemp("tiny") / "tiny.h5"
    subprocess.run([binary, "run", ROOT / "tests" / "sweeps" / "good" / "tiny.toml", "-o", out, "--quiet"], check=True)
    return out


def test_the_packaged_schema_is_the_checkout_s(tiny):
    assert json.loads(fibersweep.SCHEMA.read_text()) == json.loads((ROOT / "results-schema" / "schema.json").read_text())
    with h5py.File(tiny, "r") as f:
        assert f.attrs["schema_version"] == json.loads(fibersweep.SCHEMA.read_text())["schema_version"]


def test_jobs_is_one_row_per_job_with_enums_as_categories(tiny):
    df = fibersweep.jobs(tiny)
    with h5py.File(tiny, "r") as f:
        raw = f["jobs"][:]
        flow_codes = h5py.check_enum_dtype(f["jobs"].dtype["flow"])
    assert list(df.index) == sorted(raw["job_id"].tolist()) == list(range(8))
    assert list(df["flow"].cat.categories) == sorted(flow_codes, key=flow_codes.get)
    for row in raw:
        got = df.loc[int(row["job_id"])]
        assert flow_codes[got["flow"]] == row["flow"]
        assert got["k_bend"] == row["k_bend"] and got["c0"] == row["c0"]
        assert got["status"] == "Ok" and got["message"] == ""
    # Job ids are row-major over the sorted axes (c0, flow, k_bend), the last fastest.
    assert (df.loc[1, "k_bend"], df.loc[2, "flow"], df.loc[4, "c0"]) == (30.0, "Parabolic", 0.3)


def test_open_puts_every_job_at_its_grid_point(tiny):
    ds = fibersweep.open(tiny)
    df = fibersweep.jobs(tiny)
    assert list(ds.sizes) == fibersweep.axes(tiny) == ["c0", "flow", "k_bend"]
    assert dict(ds.sizes) == {"c0": 2, "flow": 2, "k_bend": 2}
    assert list(ds["flow"].values) == ["simple", "parabolic"] or list(ds["flow"].values) == ["parabolic", "simple"]
    for job_id, row in df.iterrows():
        cell = ds.sel(c0=row["c0"], flow=row["flow"].lower(), k_bend=row["k_bend"])
        assert float(cell["lambda_last"]) == row["lambda_last"]
        assert int(cell["job_id"]) == job_id


def test_series_end_where_the_row_says(tiny):
    df = fibersweep.jobs(tiny)
    for _, row in df.iterrows():
        t, lam = fibersweep.series(tiny, row, "t_cross", "lambda_xz")
        assert len(t) == len(lam) == row["crossing_count"]
        assert lam[-1] == row["lambda_last"] and lam[0] == row["lambda_first"]
        assert np.all(np.diff(t) > 0), "crossings in time order"
        period = fibersweep.series(tiny, row, "period")
        assert len(period) == row["rotations"]


def test_runs_say_who_wrote_the_file(tiny):
    runs = fibersweep.runs(tiny)
    df = fibersweep.jobs(tiny)
    assert len(runs) == 1 and (df["run_index"] == 0).all()
    assert runs[0]["host"] == os.uname().nodename
    assert " run " in runs[0]["command"] and runs[0]["finished"] >= runs[0]["started"]
