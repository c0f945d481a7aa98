"""The live tip-over warning: the estimated normalised wheel loads (each
wheel's Fz over its static load on level ground, articulation straight:
runtime/tipping.py) with their sd, the tip-over margin (the smallest
normalised wheel load: 1 static share, 0 a lifted wheel), and the first time
the margin's lower 2-sigma bound, min over the wheels of (load - 2 sd),
falls below the threshold of ``[tipover]``."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from dualsteer.runtime.tipping import has_wheels, level_loads


@dataclass
class WheelLoads:
    """``loads`` and ``sd`` (time x wheel, normalised), the margin, its sd (that of
    the least loaded wheel), its lower 2-sigma bound, the warning time (None: no
    warning) at ``threshold``."""

    t: np.ndarray
    wheels: list[str]
    loads: np.ndarray
    sd: np.ndarray
    threshold: float

    @property
    def margin(self) -> np.ndarray:
        return self.loads.min(axis=1)

    @property
    def margin_sd(self) -> np.ndarray:
        return self.sd[np.arange(len(self.t)), self.loads.argmin(axis=1)]

    @property
    def lower(self) -> np.ndarray:
        return (self.loads - 2 * self.sd).min(axis=1)

    @property
    def warning_time(self) -> float | None:
        below = np.flatnonzero(self.lower < self.threshold)
        return float(self.t[below[0]]) if len(below) else None

    def smallest(self) -> dict:
        """The smallest estimated normalised load: value, sd, time, wheel."""
        k, j = np.unravel_index(np.argmin(self.loads), self.loads.shape)
        return {"value": float(self.loads[k, j]), "sd": float(self.sd[k, j]), "time": float(self.t[k]),
                "wheel": self.wheels[j]}


def wheel_loads(estimate) -> WheelLoads | None:
    """The :class:`WheelLoads` of an :class:`~.run.Estimate` (None for a model without
    wheels or without gravity)."""
    model = estimate.model
    if not has_wheels(model) or len(estimate.t) == 0:
        return None
    ref = level_loads(estimate.config.params)
    if not all(v > 0 for v in ref.values()):
        return None
    wheels = [w.name for w in model.vehicle.wheels]
    scale = np.array([ref[w] for w in wheels])
    fz = np.column_stack([estimate.channel(w.channel("Fz")) for w in model.vehicle.wheels])
    sd = np.column_stack([estimate.sd(w.channel("Fz")) for w in model.vehicle.wheels])
    return WheelLoads(estimate.t, wheels, fz / scale, sd / scale, estimate.config.tipover_threshold)


def truth_loads(estimate, truth) -> np.ndarray | None:
    """The truth's normalised wheel loads (time x wheel) at its own times (a run folder)."""
    model = estimate.model
    if not has_wheels(model):
        return None
    ref = level_loads(estimate.config.params)
    return np.column_stack([np.asarray(truth.channel(w.channel("Fz")), dtype=float) / ref[w.name]
                            for w in model.vehicle.wheels])
