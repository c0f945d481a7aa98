"""Coverage of the 95 % intervals: do they contain the truth 95 % of the time?

A parametric bootstrap of the calibration: the truth is a parameter set (by
default the fit's estimate), the synthetic data are its simulated channels at
the calibration's own fitted sample times plus white Gaussian noise of the
channels' stated levels (a new realisation per repeat, seeded), and each
repeat is the calibration's own fit from its own start values.  Per
parameter: the fraction of the repeats whose 95 % interval contains the true
value, with its 95 % binomial (Wilson) interval.  ``dualsteer calibrate
calib.toml --coverage N`` writes coverage.md and coverage.json beside the fit.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from .data import Measurement, Series
from .fit import Fit, FitNotConverged, NotTrusted, calibrate, evaluate
from .parameters import with_values
from .samples import fitted_samples
from .sensitivities import SimulationFailed
from .static import synthetic_weighings

Z95 = 1.959964


@dataclass
class Coverage:
    """Per repeat and parameter: whether its interval contained the truth (None: not identified
    in that repeat, or the repeat failed)."""

    keys: list[str]
    truth: dict
    inside: list                  # per repeat: list of True / False / None per key
    failed: list                  # per failed repeat: why
    wall: float

    @property
    def n(self) -> int:
        return len(self.inside)

    def counts(self, key: str) -> tuple[int, int]:
        """(repeats whose interval contained the truth, repeats with an interval) of ``key``."""
        j = self.keys.index(key)
        got = [row[j] for row in self.inside if row[j] is not None]
        return sum(got), len(got)

    def fraction(self, key: str) -> float:
        hit, total = self.counts(key)
        return hit / total if total else math.nan

    def band(self, key: str) -> tuple[float, float]:
        """Wilson 95 % interval of the coverage of ``key``."""
        hit, total = self.counts(key)
        if not total:
            return (math.nan, math.nan)
        p, z2 = hit / total, Z95 ** 2
        centre = (p + z2 / (2 * total)) / (1 + z2 / total)
        half = Z95 * math.sqrt(p * (1 - p) / total + z2 / (4 * total ** 2)) / (1 + z2 / total)
        return centre - half, centre + half

    def as_dict(self) -> dict:
        return {"repeats": self.n, "failed": self.failed, "wall_time": self.wall,
                "parameters": {k: {"truth": self.truth[k], "inside": self.counts(k)[0],
                                   "with_interval": self.counts(k)[1], "fraction": self.fraction(k),
                                   "band_95": list(self.band(k))} for k in self.keys}}

    def report_md(self) -> str:
        L = ["# Coverage of the 95 % intervals", "",
             f"{self.n} repeats of the fit on synthetic data (the truth's simulated channels at the fitted "
             f"sample times + white noise of the stated levels), {len(self.failed)} failed, {self.wall:.1f} s.  "
             "A correct interval contains the truth in about 95 % of the repeats.", "",
             "| parameter | truth | contained | coverage | 95 % band of the coverage |", "|---|---|---|---|---|"]
        for k in self.keys:
            hit, total = self.counts(k)
            lo, hi = self.band(k)
            L.append(f"| {k} | {self.truth[k]:.6g} | {hit} of {total} | {self.fraction(k):.1%} | "
                     f"{lo:.1%} .. {hi:.1%} |")
        if self.failed:
            L += ["", "Failed repeats:", ""] + [f"- {w}" for w in self.failed[:20]]
        return "\n".join(L) + "\n"


def synthetic(cal, values, rng) -> object:
    """The calibration with its measured data replaced by the channels simulated at ``values``
    [SI per direction] at the fitted sample times, plus noise of the channels' levels."""
    ev = evaluate(cal, cal.directions, np.asarray(values, dtype=float), np.zeros(len(cal.directions), dtype=bool))
    tests = []
    for test, rows in zip(cal.tests, ev.rows):
        channels = {}
        sampled = fitted_samples(cal, test)
        for name, t, _, _, sim in rows:
            ch = sampled[name][2]
            unit = test.measurement.channels[name].unit
            channels[name] = Series(np.array(t), np.asarray(sim) + rng.normal(0.0, ch.noise, len(t)), unit)
        tests.append(dataclasses.replace(test, measurement=Measurement(None, channels)))
    params = with_values(cal.params, cal.directions, np.asarray(values, dtype=float))
    static = [dataclasses.replace(t, weighings=synthetic_weighings(params, t.weighings, t.noise, t.noise_floor, rng))
              for t in cal.static]
    return dataclasses.replace(cal, tests=tests, static=static)


def coverage(cal, repeats: int, truth: Fit | dict | None = None, seed: int = 0, progress=None) -> Coverage:
    """The coverage of ``cal``'s intervals over ``repeats`` noise realisations.  ``truth``: a
    :class:`~.fit.Fit` (its estimates, the start values for the parameters it did not identify),
    a mapping direction name -> value, or None (the calibration's start values)."""
    dirs = cal.directions
    values = np.array([d.value for d in dirs])
    if isinstance(truth, Fit):
        values = np.array(truth.estimate, dtype=float)
    elif truth is not None:
        values = np.array([truth.get(d.name, d.value) for d in dirs], dtype=float)
    keys = [d.name for d in dirs]
    tic = time.perf_counter()
    inside, failed = [], []
    for i in range(repeats):
        rng = np.random.default_rng([seed, i])
        try:
            fit = calibrate(synthetic(cal, values, rng), progress=False)
        except (FitNotConverged, NotTrusted, SimulationFailed) as exc:
            failed.append(f"repeat {i + 1}: {str(exc)[:300]}")
            inside.append([None] * len(keys))
            continue
        row = []
        for v, iv in zip(values, fit.intervals()):
            row.append(None if iv is None else bool(iv[0] <= v <= iv[1]))
        inside.append(row)
        if progress is not None:
            progress(i + 1)
    return Coverage(keys, {k: float(v) for k, v in zip(keys, values)}, inside, failed,
                    time.perf_counter() - tic)
