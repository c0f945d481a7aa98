"""A calibration's ``fit.json``: the estimates of the fitted parameters and the
covariance of their values, the format both the calibration and the sweeps
use::

    {"parameters": {key: estimate [SI]},
     "covariance": {"keys": [key, ...], "matrix": [[...], ...]},
     "ties": {first_key: [other keys]}}          # optional

The covariance is of the parameter values in SI units (linearised at the
estimate), over the fitted keys only; a tied group appears once, under its
first key, and ``ties`` lists the keys that take the same value.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from dualsteer.runtime.errors import InputError, finite_number, quoted, shown
from dualsteer.runtime.files import read_json


MAX_KEYS = 1000            # fitted parameters of one fit.json (a 1000 x 1000 covariance)


class FitFileError(InputError):
    """A bad fit.json (one line: file, key, what is allowed)."""


@dataclass(frozen=True)
class FitFile:
    path: Path
    estimates: dict[str, float]
    keys: tuple[str, ...]                 # order of the covariance rows
    covariance: np.ndarray
    ties: dict[str, tuple[str, ...]] = field(default_factory=dict)

    @property
    def mean(self) -> np.ndarray:
        return np.array([self.estimates[k] for k in self.keys])

    def all_keys(self) -> list[str]:
        """Every parameter key the fit sets (estimates and tied keys)."""
        out = list(self.estimates)
        for others in self.ties.values():
            out += [k for k in others if k not in out]
        return out

    def changes(self, values: dict[str, float] | None = None) -> dict[str, float]:
        """Parameter changes: the estimates, with ``values`` for some keys, ties applied."""
        chosen = {**self.estimates, **(values or {})}
        for first, others in self.ties.items():
            for k in others:
                chosen[k] = chosen[first]
        return chosen


def load_fit(path: str | Path) -> FitFile:
    """Read and validate a fit.json (shape, finite numbers, a symmetric positive
    semi-definite covariance over keys that have estimates)."""
    path = Path(path)
    table = read_json(path, FitFileError)
    if not isinstance(table, dict):
        raise FitFileError(f"{path}: must be a JSON object with 'parameters' and 'covariance'")

    def fail(key, what):
        raise FitFileError(f"{path}: key {quoted(key)}: {what}")

    est = table.get("parameters")
    if not isinstance(est, dict) or not est:
        fail("parameters", "required: an object of parameter key -> estimate [SI]")
    for k, v in est.items():
        if not finite_number(v):
            fail(f"parameters.{k}", f"must be a finite number, got {shown(v)}")
    cov = table.get("covariance")
    if not isinstance(cov, dict):
        fail("covariance", "required: an object with 'keys' and 'matrix'")
    keys = cov.get("keys")
    if not isinstance(keys, list) or not keys or not all(isinstance(k, str) for k in keys):
        fail("covariance.keys", "must be a non-empty list of parameter keys")
    if len(set(keys)) != len(keys):
        fail("covariance.keys", "lists a key twice")
    for k in keys:
        if k not in est:
            fail("covariance.keys", f"{shown(k)} has no estimate in 'parameters'")
    matrix = cov.get("matrix")
    n = len(keys)
    if n > MAX_KEYS:
        fail("covariance.keys", f"{n} keys; at most {MAX_KEYS} parameters can be sampled")
    if (not isinstance(matrix, list) or len(matrix) != n
            or not all(isinstance(row, list) and len(row) == n for row in matrix)):
        fail("covariance.matrix", f"must be a {n} x {n} list of lists (one row per key)")
    if not all(finite_number(v) for row in matrix for v in row):
        fail("covariance.matrix", "must hold finite numbers only")
    C = np.array(matrix, dtype=float)
    scale = max(float(np.max(np.abs(C))), 1e-300)
    if scale > 1e150:
        fail("covariance.matrix", f"entries up to {scale:.3g}: not the covariance of values in SI units")
    if np.max(np.abs(C - C.T)) > 1e-9 * scale:
        fail("covariance.matrix", "must be symmetric")
    try:
        smallest = float(np.min(np.linalg.eigvalsh(0.5 * (C + C.T))))
    except np.linalg.LinAlgError:
        fail("covariance.matrix", "its eigenvalues cannot be computed (not a covariance)")
    if smallest < -1e-9 * scale:
        fail("covariance.matrix", "must be positive semi-definite (a covariance)")
    ties_t = table.get("ties", {})
    if not isinstance(ties_t, dict):
        fail("ties", "must be an object of first key -> list of tied keys")
    ties = {}
    for first, others in ties_t.items():
        if first not in est:
            fail(f"ties.{first}", "the first key of a tie must have an estimate in 'parameters'")
        if not isinstance(others, list) or not all(isinstance(k, str) for k in others):
            fail(f"ties.{first}", "must be a list of parameter keys")
        for k in others:
            if k in est:
                fail(f"ties.{first}", f"{shown(k)} also has its own estimate (a tied key appears once)")
        ties[first] = tuple(others)
    return FitFile(path, {k: float(v) for k, v in est.items()}, tuple(keys), 0.5 * (C + C.T), ties)
