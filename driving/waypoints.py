"""Waypoints from a CSV file, smoothed into lines and arcs.

The file has a header row naming the columns ``x`` and ``y`` [m] (others are
ignored) and one waypoint a row.  Each inner corner of the polyline gets an
arc of ``corner_radius`` [m] tangent to both its legs (a fillet), so the path
has continuous heading; a corner whose fillet does not fit between the
neighbouring corners' fillets is refused naming its line of the file.
"""
from __future__ import annotations

import math
from pathlib import Path as FilePath

from dualsteer.runtime.files import read_csv

from .path import Path, arc, line

__all__ = ["read_waypoints", "fillet_path"]


def read_waypoints(file: FilePath, error) -> list[tuple[float, float]]:
    """The (x, y) [m] of each row of ``file``; ``error`` (an InputError class) with one line."""
    rows = [r for r in read_csv(file, error, "waypoint file") if any(c.strip() for c in r)]
    if not rows:
        raise error(f"{file}: empty; allowed: a header row with columns x and y [m], then one waypoint a row")
    header = [c.strip() for c in rows[0]]
    if "x" not in header or "y" not in header:
        raise error(f"{file}: line 1: the header must name columns x and y [m], got {', '.join(header)}")
    ix, iy = header.index("x"), header.index("y")
    points = []
    for n, r in enumerate(rows[1:], start=2):
        try:
            x, y = float(r[ix]), float(r[iy])
        except (ValueError, IndexError):
            raise error(f"{file}: line {n}: x and y must be numbers [m], got {','.join(r)}") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise error(f"{file}: line {n}: x and y must be finite numbers [m], got {','.join(r)}")
        if points and math.hypot(x - points[-1][0], y - points[-1][1]) < 1e-6:
            raise error(f"{file}: line {n}: the same point as the line before; allowed: distinct waypoints")
        points.append((x, y))
    if len(points) < 2:
        raise error(f"{file}: {len(points)} waypoint; allowed: at least 2")
    return points


def fillet_path(points, corner_radius: float) -> tuple[Path, list[int]]:
    """The path through ``points`` with each corner rounded by an arc of
    ``corner_radius``; raises ValueError(index of the corner's point) when a fillet does not fit."""
    legs = [(b[0] - a[0], b[1] - a[1]) for a, b in zip(points, points[1:])]
    lengths = [math.hypot(*v) for v in legs]
    headings = [math.atan2(v[1], v[0]) for v in legs]
    turns = [math.remainder(h1 - h0, 2 * math.pi) for h0, h1 in zip(headings, headings[1:])]
    cut = [corner_radius * math.tan(abs(t) / 2) for t in turns]       # each fillet's tangent length
    pieces = []
    for i, length in enumerate(lengths):
        before = cut[i - 1] if i > 0 else 0.0
        after = cut[i] if i < len(cut) else 0.0
        straight = length - before - after
        if straight < -1e-9:
            raise ValueError(i + 1 if after > before else i)
        if straight > 1e-9:
            pieces.append(line(straight))
        if i < len(turns) and abs(turns[i]) > 1e-12:
            pieces.append(arc(corner_radius, turns[i]))
    return Path(pieces, points[0], headings[0]), []
