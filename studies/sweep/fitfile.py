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
from typing import Annotated

import msgspec
import numpy as np
from dualsteer.runtime.errors import InputError, quoted, shown
from dualsteer.runtime.files import Fault, Finite, Table, read_json, validate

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


class CovarianceTable(Table):
    """``covariance``: of the fitted values [SI], one row per key."""
    what = "required: an object with 'keys' and 'matrix'"
    keys: Annotated[list[str], msgspec.Meta(min_length=1, description="the fitted keys, the order of the rows",
                                            extra={"allowed": "must be a non-empty list of parameter keys"})]
    matrix: Annotated[list[list[Finite]], msgspec.Meta(
        description="the covariance [SI units of the keys, squared]",
        extra={"allowed": "must be a list of lists of finite numbers (one row per key)"})]

    def check(self, context):
        n = len(self.keys)
        if len(set(self.keys)) != n:
            raise Fault("keys", "lists a key twice")
        if n > MAX_KEYS:
            raise Fault("keys", f"{n} keys; at most {MAX_KEYS} parameters can be sampled")
        if len(self.matrix) != n or not all(len(row) == n for row in self.matrix):
            raise Fault("matrix", f"must be a {n} x {n} list of lists (one row per key)")


class FitJsonTable(Table, forbid_unknown_fields=False):
    """A fit.json (other keys, e.g. the report's, are left alone)."""
    what = "must be a JSON object with 'parameters' and 'covariance'"
    parameters: Annotated[dict[str, Finite], msgspec.Meta(
        min_length=1, description="parameter key -> estimate [SI]",
        extra={"allowed": "required: an object of parameter key -> estimate [SI]"})]
    covariance: CovarianceTable
    ties: Annotated[dict[str, list[str]], msgspec.Meta(
        description="first key -> the keys that take its value",
        extra={"allowed": "must be an object of first key -> list of tied keys"})] = {}

    def check(self, context):
        for k in self.covariance.keys:
            if k not in self.parameters:
                raise Fault("covariance.keys", f"{shown(k)} has no estimate in 'parameters'")
        for first, others in self.ties.items():
            if first not in self.parameters:
                raise Fault(f"ties.{first}", "the first key of a tie must have an estimate in 'parameters'")
            for k in others:
                if k in self.parameters:
                    raise Fault(f"ties.{first}", f"{shown(k)} also has its own estimate (a tied key appears once)")


def load_fit(path: str | Path) -> FitFile:
    """Read and validate a fit.json (shape, finite numbers, a symmetric positive
    semi-definite covariance over keys that have estimates)."""
    path = Path(path)
    fit = validate(read_json(path, FitFileError), FitJsonTable, str(path), FitFileError)

    def fail(key, what):
        raise FitFileError(f"{path}: key {quoted(key)}: {what}")

    C = np.array(fit.covariance.matrix, dtype=float).reshape(len(fit.covariance.keys), -1)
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
    return FitFile(path, dict(fit.parameters), tuple(fit.covariance.keys), 0.5 * (C + C.T),
                   {first: tuple(others) for first, others in fit.ties.items()})
