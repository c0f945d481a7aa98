"""A path to drive: pieces of linear curvature (lines, arcs, clothoids), each
driven forward or in reverse, with station ``s`` [m] along it.

Every piece is a clothoid in general: its curvature [1/m] goes linearly from
``k0`` to ``k1`` over its ``length`` [m] (a line: both 0; an arc: both 1/R,
signed, + to the left of the direction the path runs).  The path runs in the
direction of travel: on a reversing piece (``direction = -1``) the vehicle
drives backwards along it, its heading the path's tangent + pi.

Positions of lines and arcs are closed forms; those of clothoids are Gauss-
Legendre quadratures of (cos, sin) of the heading (a quadratic in the
piece's own station), exact to about 1e-13 m.  Beyond its ends a path goes
on straight along its end tangents (a vehicle that drives past the end is
measured against that line).  Closest-point projection
(:meth:`Path.project`) gives the station, the signed lateral error (+: the
point is left of the path) and the heading error of a vehicle pose.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Piece", "Path", "Projection", "line", "arc", "clothoid", "wrap"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(12)
_QUADRATURE_SPAN = 0.5        # [m] longest sub-interval of one 12-point Gauss-Legendre rule
_SAMPLE_SPACING = 0.05        # [m] of the polyline the projection starts from


def wrap(angle):
    """An angle (or array) wrapped into [-pi, pi)."""
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


@dataclass(frozen=True)
class Piece:
    """A piece of linear curvature: ``length`` [m] > 0, curvature ``k0`` ->
    ``k1`` [1/m] (+: turning left along the path), ``direction`` +1 driven
    forward, -1 in reverse."""

    length: float
    k0: float = 0.0
    k1: float = 0.0
    direction: int = 1

    @property
    def kind(self) -> str:
        if self.k0 == self.k1:
            return "line" if self.k0 == 0.0 else "arc"
        return "clothoid"

    def curvature(self, sigma):
        return self.k0 + (self.k1 - self.k0) * np.asarray(sigma) / self.length

    def turn(self, sigma):
        """The heading change [rad] from the piece's start to its own station ``sigma``."""
        sigma = np.asarray(sigma, dtype=float)
        return self.k0 * sigma + 0.5 * (self.k1 - self.k0) * sigma**2 / self.length

    def offset(self, sigma, heading0: float):
        """(dx, dy) [m] from the piece's start to ``sigma`` (an array) for a start heading ``heading0``."""
        sigma = np.atleast_1d(np.asarray(sigma, dtype=float))
        if self.k0 == self.k1:
            k = self.k0
            if k == 0.0:
                return sigma * math.cos(heading0), sigma * math.sin(heading0)
            th = heading0 + k * sigma
            return (np.sin(th) - math.sin(heading0)) / k, (math.cos(heading0) - np.cos(th)) / k
        dx, dy = np.zeros_like(sigma), np.zeros_like(sigma)
        for i, end in enumerate(sigma):
            n = max(1, math.ceil(end / _QUADRATURE_SPAN))
            edges = np.linspace(0.0, end, n + 1)
            mid, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
            nodes = (mid[:, None] + half[:, None] * _GL_X[None, :]).ravel()
            weights = (half[:, None] * _GL_W[None, :]).ravel()
            th = heading0 + self.turn(nodes)
            dx[i], dy[i] = weights @ np.cos(th), weights @ np.sin(th)
        return dx, dy


def line(length: float, direction: int = 1) -> Piece:
    """A straight line of ``length`` [m]."""
    return Piece(float(length), 0.0, 0.0, direction)


def arc(radius: float, angle: float, direction: int = 1) -> Piece:
    """An arc of ``radius`` [m] > 0 through ``angle`` [rad] (+: to the left along the path)."""
    k = math.copysign(1.0 / radius, angle)
    return Piece(abs(angle) * radius, k, k, direction)


def clothoid(length: float, k0: float, k1: float, direction: int = 1) -> Piece:
    """A clothoid of ``length`` [m] from curvature ``k0`` to ``k1`` [1/m]."""
    return Piece(float(length), float(k0), float(k1), direction)


@dataclass(frozen=True)
class Projection:
    """The closest point of a path to a pose: station ``s`` [m], the path's
    point (``x``, ``y``) [m], ``heading`` [rad] of travel there (the tangent, +pi
    on a reversing piece), ``curvature`` [1/m], ``direction`` (+1/-1),
    ``lateral`` [m] (+: the pose is left of the path) and ``heading_error``
    [rad] (the pose's heading minus the path's, wrapped)."""

    s: float
    x: float
    y: float
    heading: float
    curvature: float
    direction: int
    lateral: float
    heading_error: float


class Path:
    """Pieces joined end to end from a start pose (``start`` = (x, y) [m],
    ``heading`` [rad] of the path's tangent at its start)."""

    def __init__(self, pieces, start=(0.0, 0.0), heading: float = 0.0):
        self.pieces = tuple(pieces)
        if not self.pieces:
            raise ValueError("a path needs at least one piece")
        for p in self.pieces:
            if not (p.length > 0 and math.isfinite(p.length)) or p.direction not in (1, -1):
                raise ValueError(f"a piece needs a finite length > 0 and direction +-1, got {p}")
        self.starts = np.concatenate([[0.0], np.cumsum([p.length for p in self.pieces])])
        self.length = float(self.starts[-1])
        xs, ys, hs = [float(start[0])], [float(start[1])], [float(heading)]
        for j, p in enumerate(self.pieces):
            dx, dy = p.offset([p.length], hs[-1])
            xs.append(xs[-1] + float(dx[0]))
            ys.append(ys[-1] + float(dy[0]))
            # a cusp (forward <-> reverse): the vehicle stops and the path runs back the way it faced
            nxt = self.pieces[j + 1] if j + 1 < len(self.pieces) else p
            hs.append(hs[-1] + float(p.turn(p.length)) + (math.pi if nxt.direction != p.direction else 0.0))
        self.x0, self.y0, self.h0 = np.array(xs), np.array(ys), np.array(hs)
        self._x0, self._y0, self._h0, self._starts = xs, ys, hs, [float(v) for v in self.starts]
        n = max(2, math.ceil(self.length / _SAMPLE_SPACING) + 1)
        self._s = np.unique(np.concatenate([np.linspace(0.0, self.length, n), self.starts]))
        self._x, self._y = self.position(self._s)

    # -- evaluation at stations -------------------------------------------------------------
    def piece_at(self, s):
        """Index of the piece holding each station (the last one at the end)."""
        k = np.searchsorted(self.starts, np.atleast_1d(np.asarray(s, dtype=float)), side="right") - 1
        return np.clip(k, 0, len(self.pieces) - 1)

    def _each(self, s, fn):
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        k = self.piece_at(s)
        return s, k, [fn(int(j), s[k == j] - self.starts[j]) for j in np.unique(k)]

    def position(self, s):
        """(x, y) [m] at stations ``s``; beyond the ends, on the straight
        continuations of the end tangents (s < 0 or s > length)."""
        raw = np.atleast_1d(np.asarray(s, dtype=float))
        s = np.clip(raw, 0.0, self.length)
        k = self.piece_at(s)
        x, y = np.empty_like(s), np.empty_like(s)
        for j in np.unique(k):
            sel = k == j
            dx, dy = self.pieces[j].offset(s[sel] - self.starts[j], self.h0[j])
            x[sel], y[sel] = self.x0[j] + dx, self.y0[j] + dy
        beyond = raw - s
        if np.any(beyond):
            t = self.tangent(s)
            x, y = x + beyond * np.cos(t), y + beyond * np.sin(t)
        return x, y

    def tangent(self, s):
        """The tangent's angle [rad] at ``s``: the direction the path runs."""
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        k = self.piece_at(s)
        return np.array([self.h0[j] + self.pieces[j].turn(si - self.starts[j]) for si, j in zip(s, k)])

    def direction(self, s):
        """+1 where the path is driven forward, -1 in reverse."""
        return np.array([self.pieces[j].direction for j in self.piece_at(s)], dtype=int)

    def heading(self, s):
        """The vehicle's heading [rad] when on the path at ``s``: the tangent, +pi in reverse."""
        return wrap(self.tangent(s) + np.where(self.direction(s) < 0, math.pi, 0.0))

    def curvature(self, s):
        """Curvature [1/m] at ``s`` (+: the path turns left as it runs; 0 beyond the ends)."""
        raw = np.atleast_1d(np.asarray(s, dtype=float))
        s = np.clip(raw, 0.0, self.length)
        k = self.piece_at(s)
        out = np.array([float(self.pieces[j].curvature(si - self.starts[j])) for si, j in zip(s, k)])
        return np.where(raw == s, out, 0.0)

    @property
    def end(self) -> tuple[float, float, float]:
        """(x, y, vehicle heading) at the path's end."""
        x, y = self.position(self.length)
        return float(x[0]), float(y[0]), float(self.heading(self.length)[0])

    # -- projection --------------------------------------------------------------------------
    def project(self, x: float, y: float, heading: float | None = None, near: float | None = None,
                window: float | None = None) -> Projection:
        """The closest point of the path to (x, y) [m]; ``near``, ``window``
        [m]: look only at stations within ``window`` of ``near`` (a tracker's
        last station: a path that passes a point twice, a headland turn beside
        its rows).  ``heading`` [rad]: the vehicle's, for the heading error (0 without)."""
        s_all, xs, ys = self._s, self._x, self._y
        if near is not None and window is not None:
            sel = (s_all >= near - window) & (s_all <= near + window)
            if np.count_nonzero(sel) >= 1:
                s_all, xs, ys = s_all[sel], xs[sel], ys[sel]
        i = int(np.argmin((xs - x) ** 2 + (ys - y) ** 2))
        lo = float(s_all[max(i - 1, 0)])
        hi = float(s_all[min(i + 1, len(s_all) - 1)])
        s = float(s_all[i])
        for _ in range(30):                   # Newton-like steps along the tangent, kept in [lo, hi]
            px, py, t, _k, _d = self.pose_at(s)
            step = (x - px) * math.cos(t) + (y - py) * math.sin(t)
            s_new = min(max(s + step, lo), hi)
            if abs(s_new - s) < 1e-12:
                break
            s = s_new
        px, py, t, kappa, direction = self.pose_at(s)
        along = (x - px) * math.cos(t) + (y - py) * math.sin(t)
        if (s >= self.length - 1e-12 and along > 0) or (s <= 1e-12 and along < 0):
            s += along                        # beyond an end: on the path's straight continuation
            px, py, t, kappa, direction = self.pose_at(s)
        lateral = -(x - px) * math.sin(t) + (y - py) * math.cos(t)
        travel = float(wrap(t + (math.pi if direction < 0 else 0.0)))
        error = 0.0 if heading is None else float(wrap(heading - travel))
        return Projection(float(s), px, py, travel, kappa, direction, float(lateral), error)

    def pose_at(self, s: float) -> tuple[float, float, float, float, int]:
        """(x, y, tangent, curvature, direction) at one station (scalar arithmetic; the
        straight continuations beyond the ends)."""
        sc = min(max(s, 0.0), self.length)
        j = min(max(bisect.bisect_right(self._starts, sc) - 1, 0), len(self.pieces) - 1)
        p = self.pieces[j]
        sigma = sc - self._starts[j]
        h0 = self._h0[j]
        if p.k0 == p.k1:
            k = p.k0
            t = h0 + k * sigma
            if k == 0.0:
                x, y = self._x0[j] + sigma * math.cos(h0), self._y0[j] + sigma * math.sin(h0)
            else:
                x = self._x0[j] + (math.sin(t) - math.sin(h0)) / k
                y = self._y0[j] + (math.cos(h0) - math.cos(t)) / k
            kappa = k
        else:
            dx, dy = p.offset([sigma], h0)
            x, y, t = self._x0[j] + float(dx[0]), self._y0[j] + float(dy[0]), h0 + float(p.turn(sigma))
            kappa = float(p.curvature(sigma))
        if s != sc:
            x, y, kappa = x + (s - sc) * math.cos(t), y + (s - sc) * math.sin(t), 0.0
        return x, y, t, kappa, p.direction

    def cusps(self) -> list[float]:
        """The stations [m] where the direction of travel changes."""
        return [float(self.starts[j]) for j in range(1, len(self.pieces))
                if self.pieces[j].direction != self.pieces[j - 1].direction]

    def track(self, x: float, y: float, heading: float | None, station: float, behind: float = 2.0,
              ahead: float = 4.0) -> Projection:
        """The projection of a vehicle last seen at ``station``: among the stations
        from ``behind`` [m] before it to ``ahead`` [m] after it, never across a
        change of direction (the driver steps over a cusp when it reaches it)."""
        cusps = self.cusps()
        lo = max([station - behind] + [c for c in cusps if c <= station])
        hi = min([station + ahead] + [c for c in cusps if c > station])
        return self.project(x, y, heading, near=0.5 * (lo + hi), window=0.5 * (hi - lo))

    def describe(self, j: int) -> str:
        """Words for piece ``j`` ("the arc at s = 14 m")."""
        p = self.pieces[j]
        return f"the {'reversing ' if p.direction < 0 else ''}{p.kind} at s = {self.starts[j]:.4g} m"
