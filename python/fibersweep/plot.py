"""The plots a user would otherwise write, on matplotlib (an optional extra: `pip install
fibersweep[plot]`); each draws on `ax` (a new figure's when None) and returns the axes.

    import fibersweep, fibersweep.plot
    fibersweep.plot.run(fibersweep.one(k_bend=10, c0=0.2, periods=6, last_rotation=True))
    fibersweep.plot.table2("results/table2-quick.h5")            # Table II: drift rate, arrows
    fibersweep.plot.column("results/table2-stress.h5", "eta_p_mean", "k_bend")   # ± eta_p_stderr
    fibersweep.plot.members("results/table2-chaos.h5")           # an ensemble's members per cell
    fibersweep.plot.rheology(fibersweep.jobs("results/rheology-mu.h5"))  # [η], N1, N2 across μ̄
"""
import itertools

import numpy as np

from . import ARROWS, axes, ensembles, jobs


def _axes(ax, **figure):
    import matplotlib.pyplot as plt

    if ax is not None:
        return ax
    return plt.subplots(**figure)[1]


def run(result, ax=None):
    """One run (a `fibersweep.one` result): λxz at each crossing against time, and, when it kept
    snapshots, the fiber's last shape in the flow–gradient (x–y) plane beside it. Returns the axes
    (a pair when the shape is drawn)."""
    has_shape = len(result.snapshot_t) > 0
    if ax is None:
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(1, 2 if has_shape else 1, figsize=(9 if has_shape else 5, 3.5))
    left, right = (ax[0], ax[1]) if np.ndim(ax) else (ax, None)
    left.plot(result.t_cross, result.lambda_xz, "o-", ms=3)
    left.set_xlabel("t γ̇")
    left.set_ylabel("λxz (°)")
    left.set_title(f"drift {ARROWS[result.drift]} ({result.drift_rate:+.3g}°/rotation)" if result.status == "ok" else f"{result.status}: {result.message}")
    if right is not None and has_shape:
        beads = result.snapshots[-1]
        right.plot(beads[:, 0] - beads[:, 0].mean(), beads[:, 1] - beads[:, 1].mean(), "o-", ms=4)
        right.set_aspect("equal")
        right.set_xlabel("x (σ)")
        right.set_ylabel("y (σ)")
        right.set_title(f"shape at t γ̇ = {result.snapshot_t[-1]:.1f}")
        return left, right
    return left


def table2(path, flow="simple", ax=None, limit=2.0):
    """A sweep's Table II for one flow: the drift rate of λxz over (C0, k(B)*) as a heatmap (±
    `limit` °/rotation), each cell's arrow on it (? unconverged, ! failed)."""
    df = jobs(path)
    df = df[df.flow == flow]
    rate = df.pivot_table(index="c0", columns="k_bend", values="drift_rate").sort_index(ascending=False)
    mark = {"ok": None, "unconverged": "?", "failed": "!"}
    entry = df.assign(entry=[mark[s] or ARROWS[d] for s, d in zip(df.status, df.drift)]).pivot_table(index="c0", columns="k_bend", values="entry", aggfunc="first")
    entry = entry.reindex(index=rate.index, columns=rate.columns)
    ax = _axes(ax, figsize=(1.2 * len(rate.columns) + 2, 0.8 * len(rate.index) + 1.5))
    image = ax.imshow(rate.to_numpy(), cmap="coolwarm", vmin=-limit, vmax=limit)
    ax.set_xticks(range(len(rate.columns)), [f"{k:g}" for k in rate.columns])
    ax.set_yticks(range(len(rate.index)), [f"{c:g}" for c in rate.index])
    ax.set_xlabel("k(B)*")
    ax.set_ylabel("C0")
    ax.set_title(f"Table II, {flow} shear")
    for i in range(rate.shape[0]):
        for j in range(rate.shape[1]):
            if isinstance(entry.iloc[i, j], str):
                ax.text(j, i, entry.iloc[i, j], ha="center", va="center")
    ax.figure.colorbar(image, ax=ax, label="drift of λxz (°/rotation)")
    return ax


def column(path, name, axis, ax=None, **where):
    """Any `/jobs` column against a grid axis, one line per value of the sweep's other axes (or
    only the rows `where` selects, e.g. flow="simple"), with error bars from `<name>_stderr` or
    the column's `_stderr` twin (`eta_p_mean` → `eta_p_stderr`) when the file has it."""
    df = jobs(path)
    for key, value in where.items():
        df = df[df[key] == value]
    error = next((e for e in (name + "_stderr", name.removesuffix("_mean") + "_stderr") if e in df.columns), None)
    others = [a for a in axes(path) if a not in (axis, *where) and df[a].nunique() > 1]
    ax = _axes(ax, figsize=(5, 3.5))
    for key, group in df.groupby(others, observed=True) if others else [((), df)]:
        group = group.sort_values(axis)
        label = ", ".join(f"{a} = {v:g}" if isinstance(v, float) else f"{a} = {v}" for a, v in zip(others, np.atleast_1d(key))) or None
        ax.errorbar(group[axis], group[name], yerr=None if error is None else group[error], fmt="o-", ms=3, capsize=2, label=label)
    ax.set_xlabel(axis)
    ax.set_ylabel(name)
    if others:
        ax.legend(fontsize="small")
    return ax


def members(path, ax=None, flow="simple"):
    """An ensemble's members (a sweep with `ensemble = K`): each member's drift rate in its cell
    (C0, k(B)*), and the cell's mean ± its error from the members' spread, for one flow."""
    df, cells = jobs(path), ensembles(path)
    df, cells = df[df.flow == flow], cells[cells.flow == flow].reset_index(drop=True)
    ax = _axes(ax, figsize=(max(5, 0.6 * len(cells) + 2), 3.5))
    for i, cell in cells.iterrows():
        same = (df.k_bend == cell.k_bend) & (df.c0 == cell.c0)
        rates = df[same].drift_rate
        ax.plot(np.full(len(rates), i) + np.linspace(-0.15, 0.15, len(rates)), rates, ".", color="grey")
        ax.errorbar(i, cell.drift_rate, yerr=cell.drift_rate_stderr, fmt="o", color="black", capsize=3)
    ax.set_xticks(range(len(cells)), [f"{c.c0:g}\n{c.k_bend:g}" for c in cells.itertuples()])
    ax.set_xlabel("C0 / k(B)*")
    ax.set_ylabel("drift of λxz (°/rotation)")
    ax.set_title(f"members (grey) and each cell's mean ± error, {flow} shear")
    return ax


def rheology(frame, ax=None, by=("n_beads",), n2=True, marks=()):
    """A tumbling fiber's rheology against the elastoviscous number, a curve per group of `by`:
    [η] over its value at the group's least μ̄ (the rigid limit) on the left, N1 (and |N2| dotted
    with `n2`) per fiber, πησ³, on the right; `frame` has the columns mu_bar, intrinsic_viscosity,
    n1_mean, n2_mean (a sweep's jobs, or their members' means). `marks`: μ̄ values drawn on both as
    dotted lines. Returns the two axes."""
    left, right = ax if ax is not None else _axes(None, ncols=2, figsize=(11, 4))
    for (key, curve), marker in zip(frame.groupby(list(by), observed=True), itertools.cycle("osv^<>")):
        curve = curve.sort_values("mu_bar")
        name = ", ".join(f"N = {v}" if k == "n_beads" else str(v) for k, v in zip(by, key if isinstance(key, tuple) else (key,)))
        left.semilogx(curve.mu_bar, curve.intrinsic_viscosity / curve.intrinsic_viscosity.iloc[0], marker + "-", mfc="none", label=name)
        right.loglog(curve.mu_bar, curve.n1_mean.abs(), marker + "-", mfc="none", label=f"|N1|, {name}")
        if n2:
            right.loglog(curve.mu_bar, curve.n2_mean.abs(), marker + ":", mfc="none", color=right.lines[-1].get_color(), label=f"|N2|, {name}")
    for axis in (left, right):
        for x in marks:
            axis.axvline(x, color="gray", lw=0.6, ls=":")
    left.set(xlabel="μ̄ (the chain's)", ylabel="[η] / its value at the least μ̄ (rigid)")
    right.set(xlabel="μ̄ (the chain's)", ylabel="per fiber, πησ³")
    left.legend(fontsize=8)
    right.legend(fontsize=7)
    return left, right
