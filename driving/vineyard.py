"""A vineyard block as a path: parallel rows and the headland turns between them.

Rows run along x from x = 0 to x = ``length`` [m], row i on y = i ``spacing``
[m] (the block grows to the left of the first row).  The path drives row 0
forward (+x), turns in the headland beyond its end into row ``skip`` (the
next but ``skip - 1``), drives it back (-x), turns at the other end, and so on
for ``rows`` rows.  The turn patterns, for a turn of width w = skip x spacing
and a radius R:

* ``"U"``: quarter arc of R, the straight w - 2R between them, quarter arc
  (needs w >= 2R; R defaults to w / 2: a half circle of radius spacing / 2).
* ``"omega"`` (loop): a swing away by an arc of R, a loop of R the other way
  through pi + 2 beta, a swing back (needs w <= 2R): for rows narrower than
  the turning circle.
* ``"three_point"``: a quarter arc of R forward, straight back (reversing)
  2R - w, a quarter arc forward into the row (needs w <= 2R).

Each turn must stay inside the headland (``headland`` [m] beyond the rows'
ends): its furthest point, R for U and three-point turns, x_c + R for an omega.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .path import Path, Piece, arc, line

__all__ = ["TURNS", "Vineyard", "turn_pieces", "turn_reach"]

TURNS = ("U", "omega", "three_point")


def _omega(w: float, radius: float) -> tuple[float, float]:
    """(beta [rad], x_c [m]) of an omega turn of width w: the swing's angle and
    the loop centre's distance beyond the row's end."""
    half = (w + 2 * radius) / 2
    xc = math.sqrt(max(4 * radius**2 - half**2, 0.0))
    # the swing ends where the swing's circle (centre (0, -R)) touches the loop's (xc, w/2)
    phi = math.atan2((w / 2 + radius) / 2, xc / 2)     # angle of the touching point seen from (0, -R)
    return math.pi / 2 - phi, xc


def turn_pieces(pattern: str, width: float, radius: float, left: bool = True) -> list[Piece]:
    """The pieces of a headland turn ``width`` [m] to the side (``left`` of the
    direction of travel, else right), ending on the new row heading back."""
    sign = 1.0 if left else -1.0
    if pattern == "U":
        if width < 2 * radius - 1e-12:
            raise ValueError(f"a U turn of radius {radius:.4g} m needs rows at least {2 * radius:.4g} m apart, "
                             f"got {width:.4g} m")
        pieces = [arc(radius, sign * math.pi / 2)]
        if width - 2 * radius > 1e-9:
            pieces.append(line(width - 2 * radius))
        return pieces + [arc(radius, sign * math.pi / 2)]
    if pattern == "omega":
        if width > 2 * radius + 1e-12:
            raise ValueError(f"an omega turn of radius {radius:.4g} m fits rows at most {2 * radius:.4g} m apart, "
                             f"got {width:.4g} m (a U turn fits)")
        beta, _ = _omega(width, radius)
        pieces = [arc(radius, -sign * beta), arc(radius, sign * (math.pi + 2 * beta)), arc(radius, -sign * beta)]
        return [p for p in pieces if p.length > 1e-9]
    if pattern == "three_point":
        if width > 2 * radius + 1e-12:
            raise ValueError(f"a three-point turn of radius {radius:.4g} m fits rows at most {2 * radius:.4g} m "
                             f"apart, got {width:.4g} m (a U turn fits)")
        pieces = [arc(radius, sign * math.pi / 2)]
        if 2 * radius - width > 1e-9:
            pieces.append(line(2 * radius - width, direction=-1))
        return pieces + [arc(radius, sign * math.pi / 2)]
    raise ValueError(f"turn pattern {pattern!r}: allowed {', '.join(TURNS)}")


def turn_reach(pattern: str, width: float, radius: float) -> float:
    """How far [m] beyond the row's end the turn's path goes."""
    if pattern == "omega":
        _, xc = _omega(width, radius)
        return xc + radius
    return radius


@dataclass(frozen=True)
class Vineyard:
    """A block of ``rows`` rows ``spacing`` [m] apart and ``length`` [m] long, a
    ``headland`` [m] beyond each end, turns of ``pattern`` with ``radius`` [m]
    (default for a U turn: skip x spacing / 2) into the row ``skip`` over."""

    spacing: float
    length: float
    rows: int = 2
    headland: float = 6.0
    pattern: str = "U"
    radius: float | None = None
    skip: int = 1

    @property
    def width(self) -> float:
        """The width [m] of one turn: skip x spacing."""
        return self.skip * self.spacing

    @property
    def turn_radius(self) -> float:
        return self.width / 2 if self.radius is None else self.radius

    def row_lines(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """The rows' centre lines as ((x0, y0), (x1, y1)) [m], including the rows the turns skip."""
        n = (self.rows - 1) * self.skip + 1
        return [((0.0, i * self.spacing), (self.length, i * self.spacing)) for i in range(n)]

    def path(self) -> Path:
        """The path through the block: row 0 forward from x = 0, then each turn and row."""
        if self.rows < 1 or self.skip < 1:
            raise ValueError("rows and skip must be >= 1")
        reach = turn_reach(self.pattern, self.width, self.turn_radius) if self.rows > 1 else 0.0
        if reach > self.headland + 1e-9:
            raise ValueError(f"the {self.pattern} turn of radius {self.turn_radius:.4g} m reaches {reach:.4g} m "
                             f"beyond the rows; the headland is {self.headland:.4g} m wide")
        pieces: list[Piece] = []
        for i in range(self.rows):
            pieces.append(line(self.length))
            if i + 1 < self.rows:
                # row i runs +x for even i (a left turn at its end grows the block to +y), -x for odd i
                pieces.extend(turn_pieces(self.pattern, self.width, self.turn_radius, left=(i % 2 == 0)))
        return Path(pieces, (0.0, 0.0), 0.0)

    def row_end(self, i: int) -> tuple[float, float, float]:
        """(x, y, heading) where the path leaves row i's far end."""
        y = i * self.skip * self.spacing
        return (self.length, y, 0.0) if i % 2 == 0 else (0.0, y, math.pi)


def row_positions(vineyard: Vineyard) -> np.ndarray:
    """The y [m] of every row's centre line."""
    return np.array([line[0][1] for line in vineyard.row_lines()])
