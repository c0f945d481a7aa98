"""Symbolic parameters: every number of the vehicle is a named sympy Symbol.

A parameter is identified by its key in the parameter file (TOML), for example
``bodies.V1.mass`` or ``points.C`` (a point, three components ``points.C.x``,
``points.C.y``, ``points.C.z``).  The registry keeps the order in which the
builders ask for parameters; that order is the order of the ``p`` vector of the
generated functions.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sm

XYZ = ("x", "y", "z")
PRINCIPAL = ("xx", "yy", "zz")


@dataclass(frozen=True)
class ParameterInfo:
    name: str        # flat name, e.g. "points.C.x"
    key: str         # key in the parameter file, e.g. "points.C"
    index: int | None  # component index within the key's array, None for scalars
    unit: str
    doc: str
    kind: str        # "scalar", "point", "mass", "inertia", "vector"


class Parameters:
    """Ordered registry of symbolic parameters."""

    def __init__(self):
        self._info: dict[str, ParameterInfo] = {}
        self._symbols: dict[str, sm.Symbol] = {}
        self._keys: dict[str, tuple[str, ...]] = {}

    def _add(self, name, key, index, unit, doc, kind):
        if name in self._symbols:
            return self._symbols[name]
        symbol = sm.Symbol(name, real=True)
        self._symbols[name] = symbol
        self._info[name] = ParameterInfo(name, key, index, unit, doc, kind)
        self._keys.setdefault(key, ())
        self._keys[key] = self._keys[key] + (name,)
        return symbol

    @classmethod
    def from_infos(cls, infos: list[ParameterInfo]) -> Parameters:
        """A registry holding ``infos`` in their order (symbols equal to the originals)."""
        registry = cls()
        for i in infos:
            registry._add(i.name, i.key, i.index, i.unit, i.doc, i.kind)
        return registry

    def scalar(self, key: str, unit: str, doc: str, kind: str = "scalar") -> sm.Symbol:
        """A scalar parameter ``key`` in ``unit``."""
        return self._add(key, key, None, unit, doc, kind)

    def vector(self, key: str, unit: str, doc: str, components=XYZ,
               kind: str = "vector") -> sm.Matrix:
        """A fixed-length array parameter; returns a column Matrix of symbols."""
        return sm.Matrix([self._add(f"{key}.{c}", key, i, unit, doc, kind)
                          for i, c in enumerate(components)])

    def point(self, name: str, doc: str) -> sm.Matrix:
        """A point of the design configuration, world frame [m]."""
        return self.vector(f"points.{name}", "m", doc, kind="point")

    @property
    def symbols(self) -> list[sm.Symbol]:
        return list(self._symbols.values())

    @property
    def names(self) -> list[str]:
        return list(self._symbols)

    def info(self, name: str) -> ParameterInfo:
        return self._info[name]

    def infos(self) -> list[ParameterInfo]:
        return list(self._info.values())

    def __getitem__(self, name: str) -> sm.Symbol:
        return self._symbols[name]

    def __contains__(self, name: str) -> bool:
        return name in self._symbols

    def __len__(self):
        return len(self._symbols)
