"""The summary figures of a sweep (matplotlib Figures without pyplot; shown
inline in Jupyter, saved as PNG next to the results):

* ``summary``: each result against each varied parameter (complete runs as
  dots, one colour per scenario; runs that did not complete as red ticks on
  the parameter axis);
* ``surface``: a response surface of each result over two parameters (the two
  most influential): the runs' values interpolated when exactly two
  parameters vary, else a quadratic fit with the other parameters at their mean;
* ``envelopes``: each kept channel over time: the band from the smallest to
  the largest value over the complete runs, the 5-95 % band and the median.
"""
from __future__ import annotations

import numpy as np
from dualsteer.runtime.viewing import Figures
from matplotlib.figure import Figure
from matplotlib.tri import Triangulation

COLOURS = ("C0", "C1", "C2", "C3", "C4", "C5")


def _label(name: str, units: dict) -> str:
    unit = units.get(name, "")
    return f"{name} [{unit}]" if unit else name


def summary(runs, keys: list[str], results: list[str], units: dict) -> Figure | None:
    if not keys or not results:
        return None
    scenarios = sorted(set(runs["scenario"]))
    nr, nc = len(results), len(keys)
    fig = Figure(figsize=(min(3.2 * nc, 16), min(2.4 * nr, 24) + 0.6))
    axes = np.atleast_2d(fig.subplots(nr, nc, squeeze=False))
    complete = runs["status"] == "complete"
    for i, result in enumerate(results):
        for j, key in enumerate(keys):
            ax = axes[i, j]
            for s, scenario in enumerate(scenarios):
                sel = complete & (runs["scenario"] == scenario)
                ax.plot(runs.loc[sel, key], runs.loc[sel, result], ".", color=COLOURS[s % len(COLOURS)],
                        label=scenario if (i == 0 and j == 0 and len(scenarios) > 1) else None)
            bad = runs.loc[~complete, key]
            if len(bad):
                ax.plot(bad, np.zeros(len(bad)), "|", color="red", markersize=10,
                        transform=ax.get_xaxis_transform(),
                        label="not complete" if (i == 0 and j == 0) else None)
            if i == nr - 1:
                ax.set_xlabel(_label(key, units), fontsize=8)
            if j == 0:
                ax.set_ylabel(_label(result, units), fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(True, alpha=0.3)
    if axes[0, 0].get_legend_handles_labels()[0]:
        axes[0, 0].legend(fontsize=7)
    fig.suptitle("results against the varied parameters")
    fig.tight_layout()
    return fig


def _quadratic_features(X: np.ndarray) -> np.ndarray:
    cols = [np.ones(len(X))] + [X[:, i] for i in range(X.shape[1])]
    for i in range(X.shape[1]):
        for j in range(i, X.shape[1]):
            cols.append(X[:, i] * X[:, j])
    return np.column_stack(cols)


def _pick_two(keys, influence_rows, scenario) -> list[str]:
    score = dict.fromkeys(keys, 0.0)
    for r in influence_rows:
        if r["scenario"] == scenario and r["parameter"] in score:
            v = r["total"] if r["method"] == "sobol" else r["index"]
            if np.isfinite(v):
                score[r["parameter"]] += abs(v)
    return sorted(keys, key=lambda k: -score[k])[:2]


def surface(runs, keys: list[str], results: list[str], units: dict, influence_rows: list[dict]) -> Figure | None:
    if len(keys) < 2 or not results:
        return None
    scenario = sorted(set(runs["scenario"]))[0]
    sub = runs[(runs["scenario"] == scenario) & (runs["status"] == "complete")]
    a, b = _pick_two(keys, influence_rows, scenario)
    shown = results[:6]
    nc = min(3, len(shown))
    nr = -(-len(shown) // nc)
    fig = Figure(figsize=(4.2 * nc, 3.4 * nr + 0.5))
    axes = np.atleast_1d(fig.subplots(nr, nc, squeeze=False).ravel())
    X = sub[keys].to_numpy(float)
    exact = len(keys) == 2
    for ax, result in zip(axes, shown):
        y = sub[result].to_numpy(float)
        ok = np.isfinite(y)
        xa, xb = sub[a].to_numpy(float)[ok], sub[b].to_numpy(float)[ok]
        drawn = None
        if exact and ok.sum() >= 3 and np.ptp(xa) > 0 and np.ptp(xb) > 0:
            try:
                # triangulate in scaled coordinates, so that two parameters of different sizes mesh well
                tri = Triangulation((xa - xa.min()) / np.ptp(xa), (xb - xb.min()) / np.ptp(xb))
                drawn = ax.tricontourf(Triangulation(xa, xb, tri.triangles), y[ok], levels=12, cmap="viridis")
            except (ValueError, RuntimeError):
                drawn = None
        elif not exact and ok.sum() > len(_quadratic_features(X[:1])[0]):
            mu, sd = X[ok].mean(axis=0), X[ok].std(axis=0)
            sd = np.where(sd > 0, sd, 1.0)
            coef, *_ = np.linalg.lstsq(_quadratic_features((X[ok] - mu) / sd), y[ok], rcond=None)
            ga, gb = np.meshgrid(np.linspace(xa.min(), xa.max(), 40), np.linspace(xb.min(), xb.max(), 40))
            G = np.tile(mu, (ga.size, 1))
            G[:, keys.index(a)], G[:, keys.index(b)] = ga.ravel(), gb.ravel()
            z = (_quadratic_features((G - mu) / sd) @ coef).reshape(ga.shape)
            drawn = ax.contourf(ga, gb, z, levels=12, cmap="viridis")
        if drawn is not None:
            fig.colorbar(drawn, ax=ax).set_label(_label(result, units), fontsize=8)
        ax.scatter(xa, xb, c="k", s=8)
        ax.set_xlabel(_label(a, units), fontsize=8)
        ax.set_ylabel(_label(b, units), fontsize=8)
        ax.set_title(result, fontsize=9)
        ax.tick_params(labelsize=7)
    for ax in axes[len(shown):]:
        ax.set_visible(False)
    how = "interpolated between the runs" if exact else "quadratic fit, other parameters at their mean"
    fig.suptitle(f"response surfaces, {scenario} ({how})")
    fig.tight_layout()
    return fig


def envelopes(series, runs, keep: list[str], units: dict) -> Figure | None:
    """``series``: long table (scenario, run, t, channels) of the kept channels."""
    if not keep or series is None or not len(series):
        return None
    scenarios = sorted(set(series["scenario"]))
    complete = set(runs.loc[runs["status"] == "complete", "run"])
    fig = Figure(figsize=(5.0 * len(scenarios), 2.4 * len(keep) + 0.6))
    axes = np.atleast_2d(fig.subplots(len(keep), len(scenarios), squeeze=False))
    for j, scenario in enumerate(scenarios):
        sub = series[(series["scenario"] == scenario) & series["run"].isin(complete)]
        for i, channel in enumerate(keep):
            ax = axes[i, j]
            if len(sub):
                table = sub.pivot_table(index="t", columns="run", values=channel).sort_index()
                t, v = table.index.to_numpy(float), table.to_numpy(float)
                lo, hi = np.nanmin(v, axis=1), np.nanmax(v, axis=1)
                p5, p50, p95 = np.nanpercentile(v, [5, 50, 95], axis=1)
                ax.fill_between(t, lo, hi, color="C0", alpha=0.2, label="min-max")
                ax.fill_between(t, p5, p95, color="C0", alpha=0.4, label="5-95 %")
                ax.plot(t, p50, color="C0", lw=1.2, label=f"median ({v.shape[1]} runs)")
            if i == 0:
                ax.set_title(scenario, fontsize=9)
            if i == len(keep) - 1:
                ax.set_xlabel("t [s]", fontsize=8)
            ax.set_ylabel(_label(channel, units), fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(True, alpha=0.3)
            if i == 0 and ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=7)
    fig.suptitle("envelopes of the kept channels (complete runs)")
    fig.tight_layout()
    return fig


def sweep_figures(runs, series, keys, results, keep, units, influence_rows) -> Figures:
    made = Figures()
    for name, fig in (("summary", summary(runs, keys, results, units)),
                      ("surface", surface(runs, keys, results, units, influence_rows)),
                      ("envelopes", envelopes(series, runs, keep, units))):
        if fig is not None:
            made[name] = fig
    return made
