"""Free parameters named by their keys in the parameter file.

A *direction* is one unknown: a scalar key (``bodies.V2.mass``), an element of
an array key (``bodies.V1.cm[0]``: x of the mass centre; ``points.imu[2]``),
or several keys tied to one value (``cylinders.P1.friction`` and
``cylinders.P2.friction``).  Each direction knows which entries of the model's
parameter vector it moves, its value, unit, and whether it is a positive
quantity (fitted on a log scale).
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
from dualsteer.runtime.errors import InputError, quoted, reason, shown
from dualsteer.runtime.files import NON_NEGATIVE, POSITIVE, ParameterSet

_ELEMENT = re.compile(r"^(?P<key>[A-Za-z0-9_.]+)\[(?P<index>\d+)\]$")


class ParameterKeyError(InputError):
    """A free parameter that the model does not have (one line)."""


@dataclass(frozen=True)
class Direction:
    name: str                    # the first key (as given), e.g. "cylinders.P1.friction"
    keys: tuple[str, ...]        # every key tied to this value
    entries: tuple[int, ...]     # indices into the model's parameter vector
    value: float                 # current value [SI]
    unit: str
    positive: bool               # > 0 by nature: fitted as log(value)
    doc: str

    @property
    def label(self) -> str:
        return self.name if len(self.keys) == 1 else f"{self.name} (= {', '.join(self.keys[1:])})"

    def seed(self, n_params: int) -> np.ndarray:
        """d p / d value: 1 on every tied entry."""
        v = np.zeros(n_params)
        v[list(self.entries)] = 1.0
        return v


def _entry(params: ParameterSet, key: str, where: str):
    model = params.model
    m = _ELEMENT.match(key)
    base, index = (m["key"], int(m["index"])) if m else (key, None)
    entries = model.parameter_keys.get(base)
    if entries is None:
        close = [k for k in model.parameter_keys if k.split(".")[-1] == base.split(".")[-1]][:3]
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise ParameterKeyError(f"{where}: key {quoted(key)}: not a parameter of model {model.name}{hint}")
    if entries[0]["index"] is None:
        if index is not None:
            raise ParameterKeyError(f"{where}: key {quoted(key)}: {base} is a scalar; name it without [index]")
        entry = entries[0]
    else:
        if index is None or index >= len(entries):
            raise ParameterKeyError(f"{where}: key {quoted(key)}: {base} is an array of {len(entries)}; name one "
                                    f"element, {base}[0] .. {base}[{len(entries) - 1}]")
        entry = entries[index]
    names = model.parameter_names
    last = base.split(".")[-1]
    positive = (last in POSITIVE or last in NON_NEGATIVE or last == "inertia") \
        and params.values[entry["name"]] > 0
    return names.index(entry["name"]), entry, positive


def directions(params: ParameterSet, free, where: str = "--wrt") -> list[Direction]:
    """Directions for ``free``: a key, or a list whose items are a key or a list
    of tied keys (keys of one unit)."""
    if isinstance(free, str):
        free = [free]
    if not isinstance(free, (list, tuple)) or not free:
        raise ParameterKeyError(f"{where}: must be a parameter key or a list of keys (and lists of "
                                f"tied keys), got {shown(free)}")
    out, seen = [], set()
    for item in free:
        keys = [item] if isinstance(item, str) else list(item) if isinstance(item, (list, tuple)) else None
        if keys is None or not all(isinstance(k, str) for k in keys):
            raise ParameterKeyError(f"{where}: a parameter key (string) or a list of tied keys, got "
                                    f"{shown(item)}")
        if not keys:
            raise ParameterKeyError(f"{where}: an empty tie")
        found = [_entry(params, k, where) for k in keys]
        units = [f[1]["unit"] for f in found]
        if len(set(units)) > 1:
            raise ParameterKeyError(f"{where}: keys {', '.join(keys)}: tied keys must have one unit, got "
                                    f"{', '.join(f'{k} [{u}]' for k, u in zip(keys, units))}")
        idx = [f[0] for f in found]
        for k, i in zip(keys, idx):
            if i in seen:
                raise ParameterKeyError(f"{where}: key {quoted(k)}: named twice")
            seen.add(i)
        vector = params.vector()
        values = [vector[i] for i in idx]
        if any(abs(v - values[0]) > 1e-12 * max(1.0, abs(values[0])) for v in values):
            raise ParameterKeyError(f"{where}: keys {', '.join(keys)}: tied keys must have equal values in the "
                                    f"parameter set, got {', '.join(f'{v:g}' for v in values)}")
        unit = found[0][1]["unit"]
        positive = all(f[2] for f in found) and values[0] > 0
        out.append(Direction(keys[0], tuple(keys), tuple(idx), float(values[0]), unit, positive,
                             found[0][1]["doc"]))
    return out


def parse_wrt(items: list[str]) -> list:
    """Command-line form: ``KEY`` or ``KEY+KEY2+...`` (a tie)."""
    return [it.split("+") if "+" in it else it for it in items]


def checked_values(params: ParameterSet, dirs: list[Direction], values, where: str) -> ParameterSet:
    """:func:`with_values`, with a rejected value said under ``where`` (one line)."""
    try:
        return with_values(params, dirs, values)
    except InputError as exc:
        shown_values = ", ".join(f"{d.name} = {float(v):g}" for d, v in zip(dirs, values))
        raise ParameterKeyError(f"{where}: {shown_values} is not allowed: {reason(exc)}") from None


def with_values(params: ParameterSet, dirs: list[Direction], values) -> ParameterSet:
    """A copy of ``params`` with each direction set to its value (every tied key),
    validated like a parameter file."""
    changes = {}
    vector = params.vector().copy()
    for d, v in zip(dirs, values):
        for i in d.entries:
            vector[i] = float(v)
    names = params.model.parameter_names
    touched = {names[i] for d in dirs for i in d.entries}
    for key, entries in params.model.parameter_keys.items():
        if any(e["name"] in touched for e in entries):
            vals = [vector[names.index(e["name"])] for e in entries]
            changes[key] = vals[0] if entries[0]["index"] is None else vals
    return params.replace(changes)
