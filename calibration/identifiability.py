"""Identifiability before any test is driven: the Fisher information of
candidate parameters for given scenarios and a sensor set.

With sensitivities s_i = d y_i / d phi of every sample i (channel, time, test)
and its noise sigma_i, the Fisher information is F = sum_i s_i s_i^T / sigma_i^2,
in scaled parameters phi (log of a positive quantity, so relative changes;
value / |value| otherwise).  Its inverse is the covariance an unbiased fit
would reach (Cramer-Rao bound): expected 95 % intervals, correlations; its
small singular directions are the combinations of parameters the data cannot
tell apart.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .parameters import Direction

Z95 = 1.959963984540054


def scales(dirs: list[Direction]) -> np.ndarray:
    """d value / d phi at the current values: value (log scale) or max(|value|, 1e-3)."""
    return np.array([d.value if d.positive else max(abs(d.value), 1e-3) for d in dirs])


@dataclass
class Identifiability:
    directions: list[Direction]
    fisher: np.ndarray                   # in scaled parameters
    samples: int
    max_relative: float = 0.5            # a 95 % half-width above this (relative) is "not identifiable"
    singular_values: np.ndarray = field(init=False)
    vectors: np.ndarray = field(init=False)

    def __post_init__(self):
        F = 0.5 * (self.fisher + self.fisher.T)
        w, V = np.linalg.eigh(F)
        order = np.argsort(w)[::-1]
        self.singular_values = np.sqrt(np.clip(w[order], 0.0, None))
        self.vectors = V[:, order]

    @property
    def keys(self) -> list[str]:
        return [d.name for d in self.directions]

    @property
    def rank(self) -> int:
        s = self.singular_values
        if not len(s) or s[0] == 0:
            return 0
        return int(np.sum(s > s[0] * 1e-6))   # sqrt of the eigenvalues of F: round-off ~ 1e-8

    @property
    def condition(self) -> float:
        s = self.singular_values
        return float(s[0] / s[-1]) if len(s) and s[-1] > 0 else float("inf")

    def covariance_scaled(self) -> np.ndarray:
        """Inverse Fisher information, with a vanishing prior (95 % half-width 1e4 in
        scaled units) so that a direction the data do not see at all gives a huge,
        finite variance instead of spoiling the others."""
        n = len(self.directions)
        eps = (Z95 / 1e4) ** 2
        return np.linalg.inv(0.5 * (self.fisher + self.fisher.T) + eps * np.eye(n))

    def half_width_scaled(self) -> np.ndarray:
        """Expected 95 % half-widths in scaled units (relative for log-scaled ones)."""
        C = self.covariance_scaled()
        return Z95 * np.sqrt(np.abs(np.diag(C)))

    def intervals(self) -> list[tuple[float, float]]:
        """Expected 95 % intervals [SI] around the current values."""
        out = []
        for d, hw in zip(self.directions, self.half_width_scaled()):
            if d.positive:
                out.append((d.value * np.exp(-hw), d.value * np.exp(hw)) if hw < 50 else (0.0, np.inf))
            else:
                s = max(abs(d.value), 1e-3)
                out.append((d.value - hw * s, d.value + hw * s))
        return out

    def correlation(self) -> np.ndarray:
        C = self.covariance_scaled()
        sd = np.sqrt(np.abs(np.diag(C)))
        with np.errstate(invalid="ignore", divide="ignore"):
            R = C / np.outer(sd, sd)
        return np.where(np.isfinite(R), R, np.nan)

    def identifiable(self) -> np.ndarray:
        """Per direction: its expected 95 % half-width is below ``max_relative``."""
        hw = self.half_width_scaled()
        return np.isfinite(hw) & (hw < self.max_relative)

    def groups(self) -> list[dict]:
        """Parameter combinations the data cannot tell apart, from the singular
        directions whose 95 % half-width exceeds ``max_relative``."""
        out = []
        s, V = self.singular_values, self.vectors
        for k in range(len(s)):
            width = Z95 / s[k] if s[k] > 0 else np.inf
            if width < self.max_relative:
                continue
            v = V[:, k]
            v = v / v[np.argmax(np.abs(v))]
            members = [i for i in np.argsort(-np.abs(v)) if abs(v[i]) > 0.25]
            out.append({"keys": [self.keys[i] for i in members], "weights": [float(v[i]) for i in members],
                        "half_width": float(width), "text": self._words(members, v, width)})
        return out

    def _words(self, members, v, width) -> str:
        pct = "beyond any bound" if not np.isfinite(width) else f"+-{100 * width:.0f} %"
        if len(members) == 1:
            return (f"{self.keys[members[0]]} is not seen by these channels (expected 95 % interval "
                    f"{pct} along it)")
        lead = self.keys[members[0]]
        others = []
        for i in members[1:]:
            word = "raising" if v[i] > 0 else "lowering"
            others.append(f"{word} {self.keys[i]} by {abs(v[i]):.2g} %")
        return (f"{', '.join(self.keys[i] for i in members)} cannot be told apart: raising {lead} by 1 % "
                f"and {' and '.join(others)} changes the measurements by less than their noise "
                f"(expected 95 % interval {pct} along this combination)")

    def table(self) -> list[dict]:
        rows = []
        ok = self.identifiable()
        for d, (lo, hi), hw, good in zip(self.directions, self.intervals(), self.half_width_scaled(), ok):
            rows.append({"key": d.label, "value": d.value, "unit": d.unit, "low": lo, "high": hi,
                         "relative_half_width": float(hw), "identifiable": bool(good)})
        return rows

    def report(self) -> str:
        """The analysis as Markdown."""
        L = [f"Fisher information from {self.samples} samples, {len(self.directions)} parameters: "
             f"rank {self.rank}, condition number {self.condition:.3g}.", "",
             "| parameter | value | expected 95 % interval | +- | identifiable |", "|---|---|---|---|---|"]
        for r in self.table():
            pm = f"{100 * r['relative_half_width']:.3g} %" if np.isfinite(r["relative_half_width"]) else "inf"
            L.append(f"| {r['key']} | {r['value']:.6g} {r['unit']} | {r['low']:.4g} .. {r['high']:.4g} | {pm} | "
                     f"{'yes' if r['identifiable'] else '**no**'} |")
        groups = self.groups()
        L += ["", "What the data cannot tell apart:" if groups else "Every parameter is identifiable from these "
              f"data (expected 95 % intervals within +-{100 * self.max_relative:.0f} %)."]
        L += [f"- {g['text']}" for g in groups]
        R = self.correlation()
        if len(self.directions) > 1:
            L += ["", "Expected correlations:", "", "| | " + " | ".join(f"{i + 1}" for i in range(len(R))) + " |",
                  "|---" * (len(R) + 1) + "|"]
            for i, k in enumerate(self.keys):
                L.append(f"| {i + 1} {k} | " + " | ".join("" if not np.isfinite(x) else f"{x:+.2f}"
                                                           for x in R[i]) + " |")
        return "\n".join(L) + "\n"


def fisher_information(blocks) -> tuple[np.ndarray, int]:
    """F = sum J^T J over ``blocks`` of noise-normalised sensitivities (rows: samples)."""
    F, m = None, 0
    for J in blocks:
        J = np.asarray(J, dtype=float)
        J = J[np.all(np.isfinite(J), axis=1)]
        F = J.T @ J if F is None else F + J.T @ J
        m += J.shape[0]
    return F, m


def check_relative(where: str, value) -> float:
    """``max_relative``: a finite number > 0 (InputError naming ``where`` otherwise)."""
    from dualsteer.runtime.errors import InputError, finite_number, shown

    if not finite_number(value) or value <= 0:
        raise InputError(f"{where}: must be a finite number > 0 (a relative 95 % half-width), got {shown(value)}")
    return float(value)


def identifiability(scenarios, wrt, sensors=None, params=None, max_relative: float = 0.5) -> Identifiability:
    """The expected identifiability of ``wrt`` (keys, or lists of tied keys) from
    ``scenarios`` (one or several: files or bundled names) observed by
    ``sensors`` (a sensor-set file; default: the bundled logger), at the
    parameter set ``params`` (default: each scenario's)."""
    from pathlib import Path

    from dualsteer.runtime.errors import InputError, shown
    from dualsteer.runtime.files import Scenario, load_scenario
    from dualsteer.runtime.model import Model

    from .parameters import directions as make_directions
    from .sensitivities import _parameters, simulate_sensitivities
    from .sensors import load_sensors

    check_relative("max_relative", max_relative)
    if isinstance(scenarios, (str, Path, Scenario, dict)):
        scenarios = [scenarios]
    if not isinstance(scenarios, (list, tuple)) or not scenarios:
        raise InputError(f"identifiability: scenarios must be a scenario (file, bundled name, Scenario) or a "
                         f"non-empty list of them, got {shown(scenarios)}")
    blocks, dirs = [], None
    for sc in scenarios:
        sc = sc if isinstance(sc, Scenario) else load_scenario(sc)
        model = Model.load(sc.model)
        ps = _parameters(sc, params, model)
        dirs_here = make_directions(ps, wrt)
        dirs = dirs or dirs_here
        sens_set = load_sensors(sensors, model)
        sens_set.check_samples(0.0, sc.duration, f"scenario {sc.name}")
        times = np.unique(np.concatenate([s.times(0.0, sc.duration) for s in sens_set.sensors]))
        if not np.any(times > 0):
            raise InputError(f"{sens_set.path}: the sensors sample scenario {sc.name} ({sc.duration:g} s) at "
                             f"t = 0 only; raise a rate")
        sens = simulate_sensitivities(sc, ps, dirs_here, np.concatenate([[0.0], times[times > 0]]))
        scale = scales(dirs_here)
        for s in sens_set.sensors:
            st = s.times(0.0, sc.duration)
            rows = np.searchsorted(sens.t, st)
            for c in s.channels:
                if s.noise <= 0:
                    continue
                J = sens.channel(c)[rows] * scale / s.noise
                blocks.append(J)
    F, m = fisher_information(blocks)
    return Identifiability(dirs, F, m, max_relative)
