"""The input of ``dualsteer headland``: a TOML file declared as a schema
(``dualsteer.runtime.files`` :class:`Table`: every fault one line naming the
file, the key and what is allowed), read into the study's cases
(:class:`~.headland.HeadlandCase`).  The keys are in docs/driving.md, "The
narrowest headland"."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Annotated, Literal

import msgspec
from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files import Fault, Table, integer, number, read_toml, resolve_near, text, validate

from .geometry import MODES
from .headland import HeadlandCase, Targets
from .outline import TYRE_WIDTH
from .scenario import ImplementTable
from .vineyard import TURNS

__all__ = ["HeadlandError", "HeadlandSpec", "load_headland", "headland_from_table"]


class HeadlandError(InputError):
    pass


class TargetsTable(Table):
    """``[targets]``: where a turn must end (issue 23's tolerances by default)."""
    lateral: Annotated[float, number(gt=0, le=10, unit="m", doc="off the target row's centre line")] = 0.1
    heading: Annotated[float, number(gt=0, le=90, unit="deg", doc="off the row's heading")] = 2.0
    speed: Annotated[float, number(gt=0, le=20, unit="m/s", doc="off the set speed")] = 0.1


class HeadlandTable(Table, kw_only=True):
    """A headland study (docs/driving.md)."""
    params: Annotated[str, text("must be a parameter file or a bundled set (string)",
                                "the tractor's parameter set")] = "vega85"
    backend: Annotated[Literal["numba", "casadi"], msgspec.Meta(
        description="solver backend", extra={"allowed": "must be one of numba, casadi"})] = "numba"
    spacing: Annotated[float, number(gt=0, le=100, unit="m", doc="distance between rows")]
    skip: Annotated[int, integer(ge=1, le=20, doc="turn into the row this many over")] = 1
    speed: Annotated[float, number(gt=0, le=5, unit="m/s", doc="set speed")]
    modes: Annotated[list[Literal["both", "front", "articulation"]], msgspec.Meta(
        description="steering modes", extra={"allowed": "must be a list of both, front, articulation"})] \
        = msgspec.field(default_factory=lambda: list(MODES))
    patterns: Annotated[list[Literal["U", "omega", "three_point"]], msgspec.Meta(
        description="turn patterns", extra={"allowed": "must be a list of U, omega, three_point"})] \
        = msgspec.field(default_factory=lambda: list(TURNS))
    tolerance: Annotated[float, number(ge=0.001, le=1.0, unit="m", doc="the search's final bracket of the turn "
                                                                      "radius")] = 0.05
    scan: Annotated[int, integer(ge=3, le=50, doc="radii of the first scan")] = 5
    settle: Annotated[float, number(ge=2, le=100, unit="m", doc="target row driven after the turn")] = 10.0
    tyre_width: Annotated[float, number(gt=0, le=2, unit="m", doc="width of the tyres' plan outline")] = TYRE_WIDTH
    rate: Annotated[float, number(ge=1, le=1000, unit="Hz", doc="the driver's samples per second")] = 20.0
    workers: Annotated[int, integer(ge=1, le=64, doc="Dask worker processes (1: in this process)")] = 1
    implement: ImplementTable | msgspec.UnsetType = msgspec.UNSET
    targets: TargetsTable = TargetsTable()

    def check(self, context):
        if not self.modes:
            raise Fault("modes", "must name at least one of both, front, articulation")
        if not self.patterns:
            raise Fault("patterns", "must name at least one of U, omega, three_point")
        for key in ("modes", "patterns"):
            values = getattr(self, key)
            if len(set(values)) != len(values):
                raise Fault(key, f"must not repeat a value, got {values}")


@dataclass
class HeadlandSpec:
    """A read and checked study: ``cases`` (one per mode and pattern), ``where``
    (the file), the ``files`` it read (itself and the parameter set's)."""

    cases: list
    where: str
    files: list
    workers: int
    backend: str


def load_headland(source) -> HeadlandSpec:
    """A headland study from a TOML file (or a table)."""
    if isinstance(source, dict):
        return headland_from_table(source)
    if not isinstance(source, (str, FilePath)) or not str(source).strip():
        raise HeadlandError(f"headland: a study file (TOML), got {source!r}")
    path = FilePath(source)
    return headland_from_table(read_toml(path, HeadlandError), path)


def headland_from_table(table: dict, file: FilePath | None = None) -> HeadlandSpec:
    from dualsteer.runtime.files import load_parameters
    from dualsteer.runtime.model import Model

    where = str(file) if file else "<headland>"
    spec = validate(table, HeadlandTable, where, HeadlandError)
    base = file.parent if file else FilePath.cwd()
    source = resolve_near(base, spec.params, "params")
    try:
        params = load_parameters(source, Model.load("tractor"))
    except InputError as exc:
        raise HeadlandError(f"{where}: key 'params': {exc}") from None
    implement = None if spec.implement is msgspec.UNSET else spec.implement.implement()
    targets = Targets(spec.targets.lateral, math.radians(spec.targets.heading), spec.targets.speed)
    cases = [HeadlandCase(mode, pattern, params, spec.spacing, spec.skip, spec.speed, implement, spec.tyre_width,
                          spec.settle, spec.tolerance, spec.scan, targets, spec.backend, spec.rate)
             for mode in spec.modes for pattern in spec.patterns]
    files = ([file] if file else []) + params.files()
    return HeadlandSpec(cases, where, files, spec.workers, spec.backend)
