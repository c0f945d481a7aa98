"""The figures of a run by path: the path (and the vineyard's rows) with the
track of the rear axle's centre and the front frame, and the path error
(lateral [m], heading [deg], speed [m/s]) against time."""
from __future__ import annotations

from pathlib import Path as FilePath

import numpy as np

__all__ = ["path_figures"]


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
