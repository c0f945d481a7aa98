"""One row of the validation table, the registry of check functions and the
shared context (model, parameter set, backend, where figures go)."""
from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@dataclass
class Check:
    group: str
    name: str
    reference: str         # citation or derivation of the independent number
    tolerance: str
    measured: str
    passed: bool
    note: str = ""         # explanation, where the numbers need one
    figure: str | None = None   # path relative to docs/


@dataclass(frozen=True)
class Registered:
    function: Callable
    group: str
    slow: bool


REGISTRY: list[Registered] = []


def check(group: str, slow: bool = False):
    """Register a check function ``f(ctx) -> list[Check]``."""
    def wrap(function):
        REGISTRY.append(Registered(function, group, slow))
        return function
    return wrap


class Context:
    """What the checks share: the tractor model and its default parameter set,
    the numba backend, and the folder figures are written to (None: no figures)."""

    def __init__(self, figure_dir: Path | None = None):
        self.figure_dir = figure_dir
        if figure_dir is not None:
            figure_dir.mkdir(parents=True, exist_ok=True)
        self._runs: dict = {}

    @cached_property
    def model(self):
        from dualsteer.runtime.model import Model
        return Model.load("tractor")

    @cached_property
    def params(self):
        from dualsteer.runtime.files import load_parameters
        return load_parameters(ROOT / "params" / "vega85.toml", self.model)

    @cached_property
    def numba(self):
        from dualsteer.runtime.solvers import NumbaBackend
        return NumbaBackend(self.model)

    def run(self, key: str, make: Callable):
        """A simulation computed once per context (several checks share runs)."""
        if key not in self._runs:
            self._runs[key] = make()
        return self._runs[key]

    def figure(self, fig, name: str) -> str | None:
        """Save a figure; returns its path relative to docs/ (for the report)."""
        if self.figure_dir is None:
            return None
        path = self.figure_dir / f"{name}.png"
        fig.savefig(path, dpi=90, bbox_inches="tight")
        return os.path.relpath(path, ROOT / "docs")


def fmt(x: float, digits: int = 3) -> str:
    return f"{x:.{digits}g}"
