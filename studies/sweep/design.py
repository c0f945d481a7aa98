"""The runs of a sweep: design points (values of the varied parameters) x
scenarios.  Grids and lists from the given values; Latin hypercube and Sobol
samples within bounds (scipy.stats.qmc, seeded: the same file gives the same
runs); samples from a fit's covariance (quasi-random multivariate normal).

Run ``r`` is design point ``r // n_scenarios`` on scenario ``r % n_scenarios``;
its parameter set is the scenario's nominal set (the sweep's parameter set
with ``[set]`` and a fit's estimates) with the point's values.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from .spec import SweepSpec, Varied


@dataclass(frozen=True)
class Run:
    run: int
    point: int
    scenario: int                 # index into the sweep's scenarios
    changes: dict                 # parameter key -> value of the varied and tied keys


@dataclass(frozen=True)
class Design:
    keys: tuple[str, ...]                  # the independent varied parameters (columns of points)
    tied: dict[str, tuple[str, ...]]       # key -> keys that take its value
    points: np.ndarray                     # (n_points, len(keys))
    scenarios: tuple[str, ...]
    saltelli: int | None = None            # n of a Saltelli design: points are A, B, AB_1 .. AB_d

    @property
    def n_points(self) -> int:
        return len(self.points)

    @property
    def n_runs(self) -> int:
        return self.n_points * len(self.scenarios)

    @property
    def columns(self) -> list[str]:
        """Parameter columns of the result table: varied keys, then their tied keys."""
        return list(self.keys) + [t for k in self.keys for t in self.tied.get(k, ())]

    def values(self, point: int) -> dict:
        out = {}
        for k, v in zip(self.keys, self.points[point]):
            out[k] = float(v)
            for t in self.tied.get(k, ()):
                out[t] = float(v)
        return out

    def run(self, r: int) -> Run:
        point, scenario = divmod(r, len(self.scenarios))
        return Run(r, point, scenario, self.values(point))

    def table(self) -> dict:
        """The planned runs as columns: run, point, scenario and the parameter columns."""
        runs = np.arange(self.n_runs)
        point = runs // len(self.scenarios)
        out = {"run": runs, "point": point,
               "scenario": [self.scenarios[i] for i in runs % len(self.scenarios)]}
        for j, k in enumerate(self.keys):
            out[k] = self.points[point, j]
            for t in self.tied.get(k, ()):
                out[t] = self.points[point, j]
        return out


def _engine(cls, d: int, seed: int, **kw):
    try:
        return cls(d, rng=np.random.default_rng(seed), **kw)
    except TypeError:                      # scipy < 1.15
        return cls(d, seed=seed, **kw)


def _scaled(unit: np.ndarray, params: tuple[Varied, ...]) -> np.ndarray:
    """Points of the unit cube -> parameter values within bounds (log-uniform where asked)."""
    out = np.empty_like(unit)
    for j, v in enumerate(params):
        if v.log:
            lo, hi = np.log(v.low), np.log(v.high)
            out[:, j] = np.exp(lo + unit[:, j] * (hi - lo))
        else:
            out[:, j] = v.low + unit[:, j] * (v.high - v.low)
    return out


def _grid_values(v: Varied) -> np.ndarray:
    if v.values is not None:
        return np.array(v.values)
    if v.log:
        return np.geomspace(v.low, v.high, v.count)
    return np.linspace(v.low, v.high, v.count)


def build_design(spec: SweepSpec) -> Design:
    vary = spec.vary
    params = vary.parameters
    keys = tuple(v.key for v in params)
    tied = {v.key: v.tied for v in params if v.tied}
    d = len(params)
    saltelli = None
    if vary.method == "grid":
        points = np.array(list(itertools.product(*[_grid_values(v) for v in params])), dtype=float)
    elif vary.method == "list":
        points = np.column_stack([np.array(v.values) for v in params])
    elif vary.method == "lhs":
        points = _scaled(_engine(qmc.LatinHypercube, d, vary.seed).random(vary.samples), params)
    elif vary.method == "sobol" and not vary.sobol_indices:
        points = _scaled(_engine(qmc.Sobol, d, vary.seed).random(vary.samples), params)
    elif vary.method == "sobol":
        # scipy.stats.sobol_indices' layout: A and B from one 2d-dimensional sequence,
        # AB_i = A with column i taken from B.
        n = vary.samples
        both = _engine(qmc.Sobol, 2 * d, vary.seed).random(n)
        A, B = both[:, :d], both[:, d:]
        blocks = [A, B]
        for i in range(d):
            AB = A.copy()
            AB[:, i] = B[:, i]
            blocks.append(AB)
        points = _scaled(np.vstack(blocks), params)
        saltelli = n
    elif vary.method == "covariance":
        fit = vary.fit
        mvn = qmc.MultivariateNormalQMC(fit.mean, fit.covariance,
                                        engine=_engine(qmc.Sobol, len(fit.keys), vary.seed))
        # a power of two keeps the Sobol points balanced; the first `samples` are used
        m = 1 << max(1, (vary.samples - 1).bit_length())
        points = mvn.random(m)[:vary.samples]
        order = [fit.keys.index(k) for k in keys]
        points = points[:, order]
    else:                                   # the spec allows no other method
        raise ValueError(vary.method)
    return Design(keys, tied, np.asarray(points, dtype=float), tuple(e.name for e in spec.scenarios),
                  saltelli)
