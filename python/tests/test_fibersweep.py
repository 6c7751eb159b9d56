"""The fibersweep package against a results file the fibersweep binary writes (the 8-job tiny sweep
of tests/sweeps/good), read independently with h5py."""
import json
import os
import pathlib
import subprocess

import h5py
import numpy as np
import pandas as pd
import pytest

import fibersweep

ROOT = pathlib.Path(__file__).resolve().parents[2]


def run_sweep(tmp_path_factory, sweep):
    """The results file of a sweep file the fibersweep binary runs."""
    binary = pathlib.Path(os.environ.get("FIBERSWEEP_BIN", ROOT / "target" / "release" / "fibersweep"))
    if not binary.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "sweep-runner"], cwd=ROOT, check=True)
    out = tmp_path_factory.mktemp(sweep.stem) / f"{sweep.stem}.h5"
    subprocess.run([binary, "run", sweep, "-o", out, "--quiet"], check=True)
    return out


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    return run_sweep(tmp_path_factory, ROOT / "tests" / "sweeps" / "good" / "tiny.toml")


@pytest.fixture(scope="session")
def members(tmp_path_factory):
    return run_sweep(tmp_path_factory, ROOT / "tests" / "sweeps" / "good" / "ensemble.toml")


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
        assert got["status"] == "ok" and got["message"] == ""
    # Job ids are row-major over the sorted axes (c0, flow, k_bend), the last fastest.
    assert (df.loc[1, "k_bend"], df.loc[2, "flow"], df.loc[4, "c0"]) == (30.0, "parabolic", 0.3)


def test_open_puts_every_job_at_its_grid_point(tiny):
    ds = fibersweep.open(tiny)
    df = fibersweep.jobs(tiny)
    assert list(ds.sizes) == fibersweep.axes(tiny) == ["c0", "flow", "k_bend"]
    assert dict(ds.sizes) == {"c0": 2, "flow": 2, "k_bend": 2}
    assert list(ds["flow"].values) == ["simple", "parabolic"] or list(ds["flow"].values) == ["parabolic", "simple"]
    for job_id, row in df.iterrows():
        cell = ds.sel(c0=row["c0"], flow=row["flow"], k_bend=row["k_bend"])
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


def test_ensembles_are_what_the_members_rows_say(members):
    """Each /ensembles row recomputed here from the members' /jobs rows, with pandas."""
    cells = fibersweep.ensembles(members)
    df = fibersweep.jobs(members)
    with h5py.File(members, "r") as f:
        min_rate, z = f.attrs["drift_min_rate"], f.attrs["drift_z"]
    params = [c for c in df.columns[: df.columns.get_loc("status")] if c != "seed"]
    groups = list(df.groupby(params, observed=True, dropna=False))  # NaN parameters (skip, tol unset) are values here
    assert len(cells) == len(groups) == 4
    for key, g in groups:
        want = pd.Series(dict(zip(params, key)))
        cell = cells[((cells[params] == want) | (cells[params].isna() & want.isna())).all(axis=1)]
        assert len(cell) == 1, key
        cell = cell.iloc[0]
        k = len(g)
        assert cell["job_id"] == g.index[g["seed"].argmin()] and cell["members"] == k == 4
        for arrow, column in [("up", "drift_up"), ("no-drift", "drift_none"), ("down", "drift_down")]:
            assert cell[column] == (g["drift"] == arrow).sum()
        for label in ["rigid", "1", "2", "3A", "3B", "3C1", "3C2"]:
            assert cell[f"class_{label.lower()}"] == (g["class_last"] == label).sum()
        for column in ["drift_rate", "lambda_mean", "orbit_constant_mean", "lyapunov_exponent", "lyapunov_late"]:
            error = "lyapunov_stderr" if column == "lyapunov_exponent" else column.replace("_mean", "") + ("_mean_stderr" if column == "lambda_mean" else "_stderr")
            assert cell[column] == pytest.approx(g[column].mean(), rel=1e-12), column
            assert cell[error] == pytest.approx(g[column].std(ddof=1) / np.sqrt(k), rel=1e-9), error
        mean, se = cell["drift_rate"], cell["drift_rate_stderr"]
        significant = abs(mean) >= min_rate and abs(mean) >= z * se
        assert cell["drift"] == ("no-drift" if not significant else "up" if mean > 0 else "down")
        neutral = 2 * 2 * np.log(2) / g["t_end"].mean()
        late, late_se = cell["lyapunov_late"], cell["lyapunov_late_stderr"]
        if late > z * late_se and late > neutral:
            assert cell["regime"] == "chaotic"
        elif ((g["drift"] == cell["drift"]).all() or (abs(g["drift_rate"] - mean) <= np.maximum(z * g["drift_rate_stderr"], min_rate)).all()) and (g["status"] == "ok").all():
            assert cell["regime"] == "regular"
        else:
            assert cell["regime"] == "undecided"


@pytest.fixture(scope="session")
def stress(tmp_path_factory):
    return run_sweep(tmp_path_factory, ROOT / "tests" / "sweeps" / "good" / "stress.toml")


def mser_cut(x):
    """MSER as docs/stress.md defines it, written again here: the smallest d ≤ n/2 whose
    Σ_{i≥d}(x_i − x̄_d)²/(n − d)² is within twice the least over d."""
    stats = [((x[d:] - x[d:].mean()) ** 2).sum() / (len(x) - d) ** 2 for d in range(len(x) // 2 + 1)]
    return next(d for d, s in enumerate(stats) if s <= 2 * min(stats))


def test_the_stress_columns_are_their_series_means(stress):
    """Each stress column is the mean of its per-rotation series after the start-up (MSER's cut);
    three rotations are too few for an error."""
    df = fibersweep.jobs(stress)
    with h5py.File(stress, "r") as f:
        rows = f["jobs"][:]
        for q in ["eta_p", "n1", "n2"]:
            for row in rows:
                per_rotation = f["series/" + q][row["rotation_offset"]:][:row["rotation_count"]]
                assert len(per_rotation) == row["rotations"] == 3
                kept = per_rotation[mser_cut(per_rotation):]
                assert kept.mean() == pytest.approx(row[q + "_mean"], rel=1e-12, abs=1e-15)
                assert np.isnan(row[q + "_stderr"])
    eta, n1 = fibersweep.series(stress, df.loc[0], "eta_p", "n1")
    assert len(eta) == len(n1) == 3
    # The flexible fiber (k(B)* = 10) buckles: N1 > 0 and a lower viscosity than the stiff one's,
    # whose N1 averages to zero (docs/stress.md).
    flexible, stiff = df[df.k_bend == 10].iloc[0], df[df.k_bend == 2500].iloc[0]
    assert flexible.n1_mean > 0.05 * flexible.eta_p_mean
    assert abs(stiff.n1_mean) < 1e-3 * stiff.eta_p_mean
    assert flexible.eta_p_mean < stiff.eta_p_mean
    assert (df.stress_evaluations > 2 * df.steps).all()


def batch_means(x, per_rotation=1):
    """Six batches of equal length, the remainder dropped at the front (docs/stress.md), written
    again here: the mean's error from their spread, the trend per rotation from their least-squares
    line, with its error from the residuals (four degrees of freedom)."""
    size = len(x) // 6
    batches = x[len(x) - 6 * size:].reshape(6, size).mean(axis=1)
    centre = np.arange(6) - 2.5
    slope = (centre * (batches - batches.mean())).sum() / (centre**2).sum()
    residuals = batches - batches.mean() - slope * centre
    slope_error = np.sqrt((residuals**2).sum() / 4 / (centre**2).sum())
    return batches.std(ddof=1) / np.sqrt(6), slope * per_rotation / size, slope_error * per_rotation / size


def test_the_time_averages_errors_trends_and_field_numbers_are_their_definitions(tmp_path_factory):
    """Each stress column's error and trend, the intrinsic viscosity and both elastoviscous
    numbers, as docs/stress.md and docs/buckling.md define them, from the stored series and the
    fiber's parameters (8 beads, ℓ = 1.2, k(B)* = 10)."""
    out = run_sweep(tmp_path_factory, ROOT / "tests" / "sweeps" / "good" / "stress-long.toml")
    with h5py.File(out, "r") as f:
        (row,) = f["jobs"][:]
        for q in ["eta_p", "n1", "n2"]:
            per_rotation = f["series/" + q][row["rotation_offset"]:][:row["rotation_count"]]
            kept = per_rotation[mser_cut(per_rotation):]
            assert len(kept) >= 6
            error, trend, trend_error = batch_means(kept)
            assert row[q + "_stderr"] == pytest.approx(error, rel=1e-9)
            assert row[q + "_trend"] == pytest.approx(trend, rel=1e-9, abs=1e-15)
            assert row[q + "_trend_stderr"] == pytest.approx(trend_error, rel=1e-9, abs=1e-15)
    length, k = 8 * 1.2, 10.0
    # φ by the cylinder π σ² L / 4: [η] = η_p π σ³ / (π L / 4).
    assert row["intrinsic_viscosity"] == pytest.approx(4 * row["eta_p_mean"] / length, rel=1e-12)
    assert row["intrinsic_viscosity_stderr"] == pytest.approx(4 * row["eta_p_stderr"] / length, rel=1e-12)
    assert row["mu_bar"] == pytest.approx((3 / 1.2) * length**4 / (k * 1.2), rel=1e-12)
    c = -np.log((0.5 / length) ** 2 * np.e)
    assert row["mu_bar_slender"] == pytest.approx(8 * length**4 / (k * 1.2 * c), rel=1e-12)


def test_readers_poll_a_file_being_written_without_error(tmp_path):
    """fibersweep.load, messages and jobs read a file while a sweep appends to it: rows up to the
    last complete one, every column of the same length, each row's message its own (before, 9 of
    23 calls of jobs raised: /messages had grown past /jobs)."""
    binary = pathlib.Path(os.environ.get("FIBERSWEEP_BIN", ROOT / "target" / "release" / "fibersweep"))
    sweep = tmp_path / "many.toml"
    c0 = ", ".join(str(0.1 + i / 8000) for i in range(8000))
    # The dense solver: jobs slow enough for 50 polls while it writes.
    sweep.write_text(f'[fixed]\nn_beads = 3\nk_bend = 10\nperiods = 0.5\nintegrator = "rk4"\ndt = 0.05\nsolver = "lu"\n[grid]\nc0 = [{c0}]\n')
    out = tmp_path / "many.h5"
    writer = subprocess.Popen([binary, "run", sweep, "-o", out, "--quiet", "--threads", "1"])
    polls, seen = 0, set()
    try:
        while polls < 200 and writer.poll() is None:
            if not out.exists():
                continue
            rows = fibersweep.load(out)
            assert (rows["finished_at"] > 0).all() and len(np.unique(rows["job_id"])) == len(rows)
            assert set(fibersweep.messages(out)) <= set(rows["job_id"].tolist())
            if polls % 10 == 0:
                df = fibersweep.jobs(out)
                assert (df["finished_at"] > pd.Timestamp("2026-01-01", tz="UTC")).all() and df.index.is_unique and (df["message"] == "").all()
            polls += 1
            seen.add(len(rows))
    finally:
        writer.wait()
    assert writer.returncode == 0
    assert polls == 200 or polls >= 50, (polls, sorted(seen))
    assert len(seen) > 5, sorted(seen)
    assert len(fibersweep.jobs(out)) == 8000


def test_every_reader_spells_a_value_as_the_sweep_file_does(tiny, members):
    """One spelling: h5py's enum members, jobs' categories, open's labels and ensembles' are the
    sweep file's (`simple`, `rk4`, `ok`), and a filter on that spelling selects the rows."""
    with h5py.File(tiny, "r") as f:
        assert h5py.check_enum_dtype(f["jobs"].dtype["flow"]) == {"simple": 0, "parabolic": 1, "quiescent": 2, "extensional": 3}
        assert h5py.check_enum_dtype(f["jobs"].dtype["drift"]) == {"down": -1, "no-drift": 0, "up": 1}
        raw = f["jobs"][:]
    df = fibersweep.jobs(tiny)
    assert len(df[df.flow == "simple"]) == (raw["flow"] == 0).sum() == 4
    assert set(df.integrator) == {"rk4"} and set(df.status) == {"ok"} and set(df.drift) <= {"up", "no-drift", "down"}
    ds = fibersweep.open(tiny)
    for job_id, row in df.iterrows():
        cell = ds.sel(c0=row["c0"], flow=row["flow"], k_bend=row["k_bend"])
        assert cell["drift"].item() == row["drift"] and cell["status"].item() == "ok" and cell["integrator"].item() == "rk4"
    assert fibersweep.labels(tiny, "status") == {0: "ok", 1: "failed", 2: "unconverged"}
    cells = fibersweep.ensembles(members)
    assert set(cells.drift) <= {"up", "no-drift", "down"} and set(cells.regime) <= {"regular", "chaotic", "undecided"}
    assert set(cells.flow) <= {"simple", "parabolic"}


def test_a_file_of_schema_1_11_reads_in_today_s_spelling(tmp_path):
    """Before 1.12 the members were capitalised (`Simple`, `Ok`) and no drift was `None`: the
    readers give today's labels, and the classes (always the paper's labels) unchanged."""
    old = tmp_path / "old.h5"
    flow = h5py.enum_dtype({"Simple": 0, "Parabolic": 1, "Quiescent": 2}, basetype="u1")
    status = h5py.enum_dtype({"Ok": 0, "Failed": 1, "Unconverged": 2}, basetype="i1")
    drift = h5py.enum_dtype({"Down": -1, "None": 0, "Up": 1}, basetype="i1")
    klass = h5py.enum_dtype({"none": 0, "rigid": 1, "1": 2, "2": 3, "3A": 4, "3B": 5, "3C1": 6, "3C2": 7}, basetype="u1")
    dtype = np.dtype([("job_id", "u8"), ("flow", flow), ("status", status), ("drift", drift), ("class_last", klass), ("finished_at", "f8")])
    rows = np.array([(0, 0, 0, 0, 4, 1.0), (1, 1, 1, 1, 0, 2.0), (2, 0, 0, -1, 1, 3.0)], dtype=dtype)
    with h5py.File(old, "w") as f:
        f.attrs["schema_version"] = "1.11"
        f.attrs["axes"] = "flow"
        f["jobs"] = rows
        f["messages"] = np.array(["", "unstable", ""], dtype=h5py.string_dtype())
    df = fibersweep.jobs(old)
    assert list(df.flow) == ["simple", "parabolic", "simple"] and list(df.status) == ["ok", "failed", "ok"]
    assert list(df.drift) == ["no-drift", "up", "down"] and list(df.class_last) == ["3A", "none", "rigid"]
    assert len(df[df.drift == "no-drift"]) == 1 and not df.drift.isna().any()


def test_the_plots_draw_what_the_file_holds(tiny, members, stress):
    """fibersweep.plot: Table II's heatmap carries each cell's arrow (the jobs' drift labels as
    ARROWS), a column against an axis has one error bar per row, the members' plot one mean per
    cell, and a run's plot its crossings and last shape."""
    import matplotlib

    matplotlib.use("Agg")
    df = fibersweep.jobs(tiny)
    simple = df[df.flow == "simple"]
    ax = fibersweep.plot.table2(tiny)
    assert sorted(t.get_text() for t in ax.texts) == sorted(fibersweep.ARROWS[d] for d in simple.drift)
    assert ax.images[0].get_array().shape == (simple.c0.nunique(), simple.k_bend.nunique())
    ax = fibersweep.plot.column(stress, "eta_p_mean", "k_bend")
    points = sum(len(line.get_xdata()) for line in ax.get_lines() if line.get_marker() == "o")
    assert points == len(fibersweep.jobs(stress))
    ax = fibersweep.plot.members(members)
    cells = fibersweep.ensembles(members)
    assert len(ax.containers) == (cells.flow == "simple").sum()
    r = fibersweep.one(n_beads=5, k_bend=10, c0=0.3, periods=1, last_rotation=True)
    left, right = fibersweep.plot.run(r)
    assert np.array_equal(left.get_lines()[0].get_ydata(), r.lambda_xz) and len(right.get_lines()[0].get_xdata()) == 5


def test_the_rheology_plot_draws_each_curve_against_its_rigid_limit():
    """fibersweep.plot.rheology: per group, [η] over its value at the group's least μ̄ (rows given
    out of order), |N1| and |N2|, and the marks on both axes."""
    import matplotlib
    import pandas as pd

    matplotlib.use("Agg")
    frame = pd.DataFrame(dict(n_beads=[20, 20, 20, 40, 40], mu_bar=[1e3, 10.0, 1e5, 10.0, 1e5],
                              intrinsic_viscosity=[3.0, 4.0, 1.0, 8.0, 2.0], n1_mean=[-0.5, 0.01, 100.0, 0.02, 300.0],
                              n2_mean=[0.1, -0.001, -2.0, 0.0, -5.0]))
    left, right = fibersweep.plot.rheology(frame, marks=[247.0])
    curves = [line for line in left.get_lines() if line.get_marker() != "None"]
    assert [list(c.get_ydata()) for c in curves] == [[1.0, 0.75, 0.25], [1.0, 0.25]]
    assert [list(c.get_xdata()) for c in curves] == [[10.0, 1e3, 1e5], [10.0, 1e5]]
    n1_20, n2_20 = [line for line in right.get_lines() if line.get_marker() != "None"][:2]
    assert list(n1_20.get_ydata()) == [0.01, 0.5, 100.0] and list(n2_20.get_ydata()) == [0.001, 0.1, 2.0]
    assert [line.get_xdata()[0] for ax in (left, right) for line in ax.get_lines() if line.get_marker() == "None"] == [247.0, 247.0]
    # More groups than markers: every group still drawn.
    many = pd.DataFrame(dict(n_beads=list(range(8)) * 2, mu_bar=[10.0] * 8 + [100.0] * 8, intrinsic_viscosity=1.0, n1_mean=1.0, n2_mean=1.0))
    left, _ = fibersweep.plot.rheology(many)
    assert len(left.get_lines()) == 8
