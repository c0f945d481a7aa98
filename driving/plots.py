"""The figures of a run by path: the path (and the vineyard's rows) with the
track of the rear axle's centre and the front frame, and the path error
(lateral [m], heading [deg], speed [m/s]) against time."""
from __future__ import annotations

from pathlib import Path as FilePath

import numpy as np

__all__ = ["path_figures"]


def _swept(ax, run) -> None:
    """The tyres' swept outline (their plan rectangles every 0.25 s) and, in a
    vineyard, the headland's edge and the outline's furthest point beyond the rows."""
    from .outline import beyond_rows, run_outline

    outline = run_outline(run, run.driven.implement if run.driven is not None else None)
    every = max(1, int(round(0.25 / max(float(np.median(np.diff(run.t))), 1e-9)))) if len(run.t) > 1 else 1
    first = True
    for corners in outline.parts.values():
        closed = np.concatenate([corners[::every], corners[::every, :1]], axis=1)
        for c in closed:
            ax.plot(c[:, 0], c[:, 1], color="C2", lw=0.3, alpha=0.4, label="swept outline" if first else None)
            first = False
    if run.vineyard is not None:
        v = run.vineyard
        reach = beyond_rows(outline, v)
        ax.axvline(v.length + v.headland, color="C3", lw=0.8, ls=":", label=f"headland's edge ({v.headland:g} m)")
        ax.axvline(v.length + reach["far_end_m"], color="C2", lw=0.8, ls="--",
                   label=f"outline {reach['far_end_m']:.2f} m beyond the rows")
        if reach["near_end_m"] is not None:
            ax.axvline(-v.headland, color="C3", lw=0.8, ls=":")
            ax.axvline(-reach["near_end_m"], color="C2", lw=0.8, ls="--")


def path_figures(run, folder: FilePath) -> list[FilePath]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    fig, ax = plt.subplots(figsize=(7, 6))
    if run.vineyard is not None:
        for (x0, y0), (x1, y1) in run.vineyard.row_lines():
            ax.plot([x0, x1], [y0, y1], color="0.6", lw=6, alpha=0.35, solid_capstyle="butt")
    s = np.linspace(0.0, run.path.length, max(200, int(run.path.length / 0.05)))
    px, py = run.path.position(s)
    ax.plot(px, py, "k--", lw=1, label="path")
    ax.plot(run.channel("rear_x"), run.channel("rear_y"), "C0", lw=1.5, label="rear axle centre (followed)")
    ax.plot(run.channel("V1.x"), run.channel("V1.y"), "C1", lw=1, label="front frame reference (front axle)")
    _swept(ax, run)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"{run.scenario.name}: path and rows")
    fig.tight_layout()
    written.append(folder / "path.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    t = run.t
    axes[0].plot(t, run.channel("path_lateral_error"))
    axes[0].set_ylabel("lateral error [m]")
    axes[1].plot(t, np.degrees(run.channel("path_heading_error")))
    axes[1].set_ylabel("heading error [deg]")
    axes[2].plot(t, run.channel("speed_error"))
    axes[2].set_ylabel("speed error [m/s]")
    axes[2].set_xlabel("t [s]")
    for a in axes:
        a.grid(True, alpha=0.3)
    axes[0].set_title(f"{run.scenario.name}: path error (rear axle centre)")
    fig.tight_layout()
    written.append(folder / "path_error.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)
    return written
