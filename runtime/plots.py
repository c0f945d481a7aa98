"""The seed's result plots (figures 58 to 61) as PNG files: trajectory, body
positions, cylinder positions, pressures.  Channels a model lacks are skipped."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

BODIES_OF_INTEREST = ("V1", "V2", "VFL", "VFR", "VBL", "VBR")


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def trajectory_plot(result, path: Path) -> Path | None:
    if not result.has("V1.x"):
        return None
    fig, ax = plt.subplots(figsize=(7, 6))
    for body, style in (("V1", "-"), ("V2", "--")):
        if result.has(f"{body}.x"):
            ax.plot(result.channel(f"{body}.x"), result.channel(f"{body}.y"), style,
                    label=f"{body} mass centre")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(f"Trajectory - {result.scenario.name}")
    return _save(fig, path)


def body_positions_plot(result, path: Path) -> Path | None:
    bodies = [b for b in BODIES_OF_INTEREST if result.has(f"{b}.x")]
    if not bodies:
        return None
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for axis, ax in zip("xyz", axes):
        for b in bodies:
            ax.plot(result.t, result.channel(f"{b}.{axis}"), label=b)
        ax.set_ylabel(f"{axis} [m]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(ncol=3, fontsize=8)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title("Rigid-body positions (mass centres)")
    return _save(fig, path)


def cylinder_plot(result, path: Path) -> Path | None:
    cyls = [c for c in ("P1", "P2", "P3", "P4") if result.has(f"cyl_{c}")]
    if not cyls:
        return None
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for c in cyls:
        line, = ax.plot(result.t, result.channel(f"cyl_{c}"), label=c)
        lo = result.params.get(f"cylinders.{c}.closed_length")
        hi = lo + result.params.get(f"cylinders.{c}.stroke")
        ax.axhline(lo, color=line.get_color(), lw=0.6, ls=":")
        ax.axhline(hi, color=line.get_color(), lw=0.6, ls=":")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("pin-to-pin length [m]")
    ax.set_title("Cylinder positions (dotted: end stops)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return _save(fig, path)


def pressure_plot(result, path: Path) -> Path | None:
    names = [n for n in result.model.output_names if n.startswith("p_") and n.endswith(("_A", "_B"))
             and n.count("_") == 2 and n[2] == "P"]
    if not names:
        return None
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for n in names:
        ax.plot(result.t, result.channel(n) / 1e5, label=n)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("pressure [bar]")
    ax.set_title("Chamber pressures")
    ax.grid(True, alpha=0.3)
    ax.legend(ncol=2, fontsize=8)
    return _save(fig, path)


def standard_plots(result, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    made = [trajectory_plot(result, out_dir / "trajectory.png"),
            body_positions_plot(result, out_dir / "body_positions.png"),
            cylinder_plot(result, out_dir / "cylinders.png"),
            pressure_plot(result, out_dir / "pressures.png")]
    return [m for m in made if m is not None]
