"""The engine in-process (fibersweep.one, run, params; crates/fibersweep-py) against the fibersweep
binary: the same answers field by field, the same results file, the same messages, and what only
an in-process engine must do (release the GIL, stop on Ctrl-C, install as a wheel)."""
import json
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import fibersweep

ROOT = pathlib.Path(__file__).resolve().parents[2]
BINARY = pathlib.Path(os.environ.get("FIBERSWEEP_BIN", ROOT / "target" / "release" / "fibersweep"))


def cli_one(params):
    """`fibersweep one --json` of the same point, parsed."""
    args = [str(BINARY), "one", "--json"]
    for key, value in params.items():
        args += ["--" + key.replace("_", "-"), str(value)]
    return json.loads(subprocess.run(args, capture_output=True, text=True, check=True).stdout)


POINTS = {
    "table2": dict(n_beads=15, k1=0.1, k2=0.1, k_bend=50, c0=0.2, flow="parabolic", periods=2),
    "wall": dict(n_beads=15, k1=0.0, k2=0.1, k_bend=2500, c0="inf", height=50, d_cm0=4, wall="repulsion", periods=1),
    "rpy": dict(n_beads=6, k_bend=30, c0=0.5, hydrodynamics="rpy", periods=2),
    "member": dict(n_beads=15, k_bend=10, c0=0.2, perturb=0.01, seed=3, periods=2, stress="on"),
    # A fiber in SI units (docs/units.md): 12 diameters, so 10 beads, k(B)* = E/(64 η γ̇ ℓ) = 130.2.
    "si": dict(fiber_length=3.6e-4, fiber_diameter=3e-5, youngs_modulus=1e6, viscosity=1, strain_rate=100, c0=0.5, periods=2, stress="on"),
}


@pytest.mark.parametrize("name", POINTS)
def test_one_is_the_command_line_s_answer_bit_for_bit(name):
    params = POINTS[name]
    cli = cli_one(params)
    py = fibersweep.one(**{k: float(v) if v == "inf" else v for k, v in params.items()})
    a, b = dict(cli), dict(py.fields)
    assert a.pop("wall_time") > 0 and b.pop("wall_time") > 0
    assert a.keys() == b.keys()
    different = [k for k in a if a[k] != b[k]]
    assert not different, f"{name}: {different}"
    # Series as numpy arrays, equal to the JSON's to the bit.
    assert py.lambda_xz.dtype == np.float64 and list(py.lambda_xz) == cli["lambda_xz"]
    assert len(py.period) == len(cli["period"]) and py.status == "ok"
    assert list(py.classes) == [h["class"] for h in cli["half_rotations"]]
    ds = py.to_xarray()
    assert ds.sizes["crossing"] == len(cli["lambda_xz"]) and ds.sizes["rotation"] == len(cli["period"])


def test_snapshots_are_an_array_of_bead_centres():
    r = fibersweep.one(n_beads=8, k_bend=20, c0=0.5, periods=1, snapshots=50)
    assert r.snapshots.shape == (len(r.snapshot_t), 8, 3) and len(r.snapshot_t) > 3
    # Neighbouring beads are a bond apart (1 + k1 + k2 = 1.2) up to the joint's bend.
    bonds = np.linalg.norm(np.diff(r.snapshots, axis=1), axis=2)
    assert np.all(bonds > 1.0) and np.all(bonds <= 1.2 + 1e-12)


def test_bad_input_raises_the_command_line_s_message_before_any_step():
    cli = subprocess.run([str(BINARY), "one", "--k-bend", "-1", "--c0", "0.2"], capture_output=True, text=True)
    assert cli.returncode == 2
    with pytest.raises(ValueError) as e:
        fibersweep.one(k_bend=-1, c0=0.2)
    assert cli.stderr.strip() == "error: " + str(e.value)
    with pytest.raises(ValueError, match=r"`k_bnd`: unknown key: did you mean `k_bend`\?"):
        fibersweep.one(k_bnd=10, c0=0.2)
    with pytest.raises(ValueError, match=r"`c0`: missing"):
        fibersweep.one(k_bend=10)
    with pytest.raises(ValueError, match=r"`flow`: expected one of simple, parabolic, quiescent, extensional"):
        fibersweep.one(k_bend=10, c0=0.2, flow="couette")


def test_a_failed_run_returns_its_partial_result():
    # Explicit Euler 2000× above its stability limit: the command line exits 1 with what it saw.
    params = dict(k_bend=100, c0=0.5, integrator="euler", dt=1.0, periods=1)
    r = fibersweep.one(**params)
    assert r.status == "failed" and "unstable" in r.message
    assert r.message == cli_one_failed(params)["message"]


def cli_one_failed(params):
    args = [str(BINARY), "one", "--json"] + [a for k, v in params.items() for a in ("--" + k.replace("_", "-"), str(v))]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 1
    return json.loads(done.stdout)


def test_the_gil_is_released_while_the_engine_computes():
    count, stop = [0], threading.Event()

    def counting():
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=counting)
    t.start()
    started = time.perf_counter()
    fibersweep.one(n_beads=30, k_bend=10, c0=0.2, periods=8, hydrodynamics="rpy")
    seconds = time.perf_counter() - started
    stop.set()
    t.join()
    # The other thread ran all along: at least 10⁵ increments a second (a held GIL would let it
    # run only in the interpreter's switch intervals between bytecodes of this thread: none).
    assert seconds > 0.3, f"the job is long enough to see: {seconds:.2f} s"
    assert count[0] > 1e5 * seconds, f"{count[0]} increments in {seconds:.2f} s"


def interrupt_after(seconds):
    """SIGINT to this process after `seconds`, as a Ctrl-C at the terminal or Jupyter's stop."""
    timer = threading.Timer(seconds, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_stops_one_within_a_second():
    interrupt_after(0.5)
    started = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        fibersweep.one(n_beads=40, k_bend=10, c0=0.2, periods=200, hydrodynamics="rpy")
    assert time.perf_counter() - started < 1.5


# 12 jobs of about 0.5 s each here (rpy, N = 10, 48 rotations): 3 s on 2 threads.
SLOW = {
    "fixed": {"n_beads": 10, "k1": 0.1, "k2": 0.1, "periods": 48, "c0": 0.2, "hydrodynamics": "rpy"},
    "grid": {"k_bend": [10, 15, 20, 30, 50, 70], "flow": ["simple", "parabolic"]},
}


def test_a_sweep_from_python_is_the_command_line_s_and_survives_ctrl_c(tmp_path):
    sweep = tmp_path / "slow.toml"
    sweep.write_text("[fixed]\n" + "".join(f"{k} = {json.dumps(v)}\n" for k, v in SLOW["fixed"].items()) + "[grid]\n" + "".join(f"{k} = {json.dumps(v)}\n" for k, v in SLOW["grid"].items()))
    cli = tmp_path / "cli.h5"
    started = time.perf_counter()
    subprocess.run([str(BINARY), "run", sweep, "-o", cli, "--quiet", "--threads", "2"], check=True)
    whole = time.perf_counter() - started
    # Interrupted half way (in the time the command line took, whatever this machine's speed
    # today), then run again: it resumes and completes.
    interrupted = tmp_path / "py.h5"
    timer = interrupt_after(whole / 2)
    started = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        fibersweep.run(sweep, interrupted, threads=2, progress=False)
    assert time.perf_counter() - started < whole / 2 + 1.5
    timer.cancel()
    partial = fibersweep.jobs(interrupted)
    assert 0 < len(partial) < 12, len(partial)
    done = fibersweep.run(sweep, interrupted, threads=2, progress=False)
    assert len(done) == 12 and done.index.is_unique
    same = subprocess.run([sys.executable, ROOT / "scripts" / "compare_results.py", cli, interrupted], capture_output=True, text=True)
    assert same.returncode == 0, same.stdout + same.stderr
    runs = fibersweep.runs(interrupted)
    assert len(runs) == 2 and all(r["command"].startswith("python (") and "fibersweep.run(" in r["command"] for r in runs)
    # The same sweep given as a dict gives the same outcomes.
    from_dict = tmp_path / "dict.h5"
    fibersweep.run(SLOW, from_dict, threads=2, progress=False)
    same = subprocess.run([sys.executable, ROOT / "scripts" / "compare_results.py", cli, from_dict], capture_output=True, text=True)
    assert same.returncode == 0, same.stdout + same.stderr


def test_params_is_the_vocabulary():
    df = fibersweep.params()
    listed = subprocess.run([str(BINARY), "params"], capture_output=True, text=True, check=True).stdout
    keys = [line.split("`")[1] for line in listed.splitlines() if line.startswith("| `")]
    assert list(df.index) == keys
    assert df.loc["c0", "default"] == "required" and df.loc["height", "unit"] == "σ"
    assert df.loc["stress", "values"] == "`off`, `on`" and df.loc["stress", "default"] == "off"


def test_the_wheel_installs_and_runs_without_rust(tmp_path):
    """maturin's abi3 wheel in a fresh virtual environment whose PATH has no cargo."""
    wheels = tmp_path / "wheels"
    # maturin 1.16 bundles libhdf5 by patching the extension in place, and its staged copy is a hard
    # link to cargo's own output: removed after (and before, after a crash), cargo links it anew
    # (3 s) instead of handing the next build, or `pip install -e`, a library naming the bundled copy.
    patched = [ROOT / "target" / "maturin" / "lib_engine.so", ROOT / "target" / "release" / "deps" / "lib_engine.so"]
    for path in patched:
        path.unlink(missing_ok=True)
    try:
        subprocess.run([sys.executable, "-m", "maturin", "build", "--release", "--quiet", "-o", wheels], cwd=ROOT / "python", check=True)
    finally:
        for path in patched:
            path.unlink(missing_ok=True)
    (wheel,) = wheels.glob("fibersweep-*-cp39-abi3-*.whl")
    venv = tmp_path / "venv"
    # The dependencies (numpy, h5py, pandas, xarray) from this interpreter; the package from the wheel.
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", venv], check=True)
    python = venv / "bin" / "python"
    subprocess.run([python, "-m", "pip", "install", "--quiet", "--no-deps", wheel], check=True)
    env = {"PATH": f"{venv / 'bin'}:/usr/bin:/bin", "HOME": str(tmp_path)}
    assert subprocess.run(["sh", "-c", "command -v cargo rustc"], env=env, capture_output=True).returncode != 0
    code = "import fibersweep, json; r = fibersweep.one(k_bend=10, c0=0.2, periods=1); print(json.dumps([fibersweep.__file__, r.status, len(r.lambda_xz)]))"
    out = subprocess.run([python, "-c", code], env=env, cwd=tmp_path, capture_output=True, text=True, check=True).stdout
    where, status, crossings = json.loads(out)
    assert where.startswith(str(venv)) and status == "ok" and crossings == 3


def test_estimate_is_the_dry_run_s(tmp_path, monkeypatch):
    """`estimate` says what `fibersweep run --dry-run` says, on the machine speed the dry run
    measured (its cache, shared by both), job for job; a dict gives the same; bad input the CLI's error."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    sweep = ROOT / "sweeps" / "table2-quick.toml"
    plan = fibersweep.estimate(sweep)
    assert plan.attrs["speed_measured_now"] and (tmp_path / "cache" / "fibersweep" / "speed").exists()
    dry = subprocess.run([str(BINARY), "run", sweep, "--dry-run", "-o", tmp_path / "x.h5"], capture_output=True, text=True, check=True).stdout
    assert "(measured 0 min ago;" in dry, dry
    line = next(l for l in dry.splitlines() if l.startswith("estimated cost"))
    assert f"{plan.attrs['cpu_seconds']:.1f} CPU-s" in line, (line, plan.attrs)
    assert f"jobs: {len(plan)}" in dry and list(plan.index) == [0, 1, 2, 3]
    assert plan.loc[0, "label"] == "c0=0.5 k_bend=10" and (plan["cpu_seconds"] > 0).all(), plan
    import tomllib

    again = fibersweep.estimate(tomllib.loads(sweep.read_text()))
    assert not again.attrs["speed_measured_now"] and again["cpu_seconds"].equals(plan["cpu_seconds"])
    with pytest.raises(ValueError, match="`fixed.k_bnd`: unknown key: did you mean `k_bend`"):
        fibersweep.estimate({"fixed": {"k_bnd": 10, "c0": 0.5}})


def test_the_engine_takes_python_s_and_numpy_s_values_and_names_what_it_does_not(tmp_path):
    """Parameters by name (a positional one is refused saying so); numpy numbers and arrays as
    numbers and lists; True for a switch; inf read back as a float; a per-joint list refused with
    what to give; the engine's functions listed by dir(fibersweep); a series by job id, and an
    unknown series' name refused with the names there are."""
    with pytest.raises(TypeError, match="by name"):
        fibersweep.one(10, 0.2)
    r = fibersweep.one(n_beads=5, k_bend=np.float64(10), c0=np.inf, periods=np.int64(1), stress=True)
    assert r.status == "ok" and r.c0 == float("inf") and r.stress == "on" and r.k_bend == 10.0
    assert "T = " in repr(r) and len(repr(r).split("T = ")[1]) < 12, repr(r)
    with pytest.raises(ValueError, match="one value, the same at every joint"):
        fibersweep.one(k_bend=[10] * 14, c0=0.2)
    assert {"one", "run", "estimate", "params", "jobs", "labels"} <= set(dir(fibersweep))
    out = tmp_path / "axis.h5"
    df = fibersweep.run({"fixed": {"n_beads": 3, "c0": 0.3, "periods": 1}, "grid": {"k_bend": np.array([10.0, 20.0])}}, out, progress=False)
    assert sorted(df.k_bend) == [10.0, 20.0]
    lam = fibersweep.series(out, 1, "lambda_xz")
    assert np.array_equal(lam, fibersweep.series(out, df.loc[1], "lambda_xz")) and len(lam) == 3
    with pytest.raises(KeyError, match="expected one of t_cross"):
        fibersweep.series(out, 1, "lambda")
