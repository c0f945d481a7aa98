"""The figures of an estimate: the key channels with their 2-sigma band (and the
truth), the normalised wheel loads and the tip-over margin's lower bound
with the warning, the jointly estimated parameters with their 2-sigma band, and,
against a truth, the NEES with its 95 % band."""
from __future__ import annotations

import numpy as np

from .consistency import nees
from .gating import band
from .parameters import truth_value
from .tipover import truth_loads, wheel_loads

DEFAULT_CHANNELS = ("gamma", "gamma_dot", "FL.alpha", "FL.Fy", "FL.Fz", "V1.y", "theta", "theta_dot", "p_boom_A")


def key_channels(estimate) -> list[str]:
    model = estimate.model
    names = [c for c in DEFAULT_CHANNELS if c in model.output_names or c in model.state_index]
    return names[:6] or model.output_names[:4]


def channels_figure(estimate, truth=None, channels=None):
    from dualsteer.runtime.viewing import plots  # noqa: F401  (shows Figures inline in Jupyter)
    from matplotlib.figure import Figure
    channels = list(channels or key_channels(estimate))
    fig = Figure(figsize=(9, 2.0 * len(channels) + 0.6))
    axes = fig.subplots(len(channels), 1, sharex=True, squeeze=False)[:, 0]
    model = estimate.model
    for ax, c in zip(axes, channels):
        value, sd = estimate.channel(c), estimate.sd(c)
        ax.fill_between(estimate.t, value - 2 * sd, value + 2 * sd, alpha=0.3, label="2 sd")
        ax.plot(estimate.t, value, lw=1, label="estimate")
        if truth is not None and truth.has(c):
            ax.plot(truth.t, truth.channel(c), "k--", lw=0.8, label="truth")
        unit = model.output_units.get(c) if c in model.output_names else model.state_units.get(c, "")
        ax.set_ylabel(f"{c}\n[{unit}]", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3)
    axes[0].set_title("estimate with its 2-sigma band" + (" against the truth" if truth is not None else ""),
                      fontsize=9)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def tipover_figure(estimate, truth=None):
    from matplotlib.figure import Figure
    loads = wheel_loads(estimate)
    fig = Figure(figsize=(9, 5))
    ax_l, ax_m = fig.subplots(2, 1, sharex=True)
    for j, w in enumerate(loads.wheels):
        line, = ax_l.plot(loads.t, loads.loads[:, j], lw=1, label=w)
        ax_l.fill_between(loads.t, loads.loads[:, j] - 2 * loads.sd[:, j], loads.loads[:, j] + 2 * loads.sd[:, j],
                          color=line.get_color(), alpha=0.2)
    true = truth_loads(estimate, truth) if truth is not None else None
    if true is not None:
        ax_l.plot(truth.t, true, "k--", lw=0.6)
    ax_l.set_ylabel("normalised wheel load [1]")
    ax_l.legend(fontsize=7, ncol=4)
    ax_l.grid(True, alpha=0.3)
    ax_m.plot(loads.t, loads.margin, lw=1, label="margin (smallest normalised load)")
    ax_m.plot(loads.t, loads.lower, lw=1, label="its lower 2-sigma bound")
    ax_m.axhline(loads.threshold, color="r", lw=0.8, ls=":", label=f"threshold {loads.threshold:g}")
    if loads.warning_time is not None:
        ax_m.axvline(loads.warning_time, color="r", lw=1, label=f"warning at {loads.warning_time:.2f} s")
    ax_m.set_ylabel("tip-over margin [1]")
    ax_m.set_xlabel("t [s]")
    ax_m.legend(fontsize=7)
    ax_m.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def nees_figure(estimate, truth):
    from matplotlib.figure import Figure
    t, values = nees(estimate, truth)
    dof = int((~estimate.model.algebraic).sum())
    lo, hi = band(dof)
    fig = Figure(figsize=(9, 3))
    ax = fig.subplots()
    ax.semilogy(t, np.maximum(values, 1e-3), lw=1, label="NEES")
    ax.axhline(lo, color="k", ls=":", lw=0.8, label=f"95 % band ({dof} dof)")
    ax.axhline(hi, color="k", ls=":", lw=0.8)
    inside = float(np.mean((values >= lo) & (values <= hi))) if len(values) else 0.0
    ax.set_title(f"normalised estimation error squared: {100 * inside:.0f} % of the samples inside the band",
                 fontsize=9)
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def parameters_figure(estimate, truth=None):
    """Each jointly estimated parameter with its 2-sigma band (and the truth run's value)."""
    from matplotlib.figure import Figure
    estimated = estimate.config.parameters
    fig = Figure(figsize=(9, 2.0 * len(estimated) + 0.6))
    axes = fig.subplots(len(estimated), 1, sharex=True, squeeze=False)[:, 0]
    for j, (ax, e) in enumerate(zip(axes, estimated)):
        value, sd = estimate.parameter_values[:, j], estimate.parameter_sd[:, j]
        ax.fill_between(estimate.t, value - 2 * sd, value + 2 * sd, alpha=0.3, label="2 sd")
        ax.plot(estimate.t, value, lw=1, label="estimate")
        true = truth_value(truth, e.name) if truth is not None else None
        if true is not None:
            ax.axhline(true, color="k", ls="--", lw=0.8, label="truth")
        ax.set_ylabel(f"{e.name}\n[{e.unit}]", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3)
    axes[0].set_title("parameters estimated as random walks, with their 2-sigma band", fontsize=9)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def figures(estimate, truth=None) -> dict:
    """File name -> Figure."""
    found = {"estimate.png": channels_figure(estimate, truth)}
    if wheel_loads(estimate) is not None:
        found["tipover.png"] = tipover_figure(estimate, truth)
    if estimate.parameter_values is not None:
        found["parameters.png"] = parameters_figure(estimate, truth)
    if truth is not None:
        found["nees.png"] = nees_figure(estimate, truth)
    return found
