"""The controls of an exploration: what a slider, a field or a menu sets.

A :class:`Control` is one number (a parameter key or one item of an array key,
a field of one of the scenario's input profiles, the duration) with its unit,
the slider's range and step, and the value it starts from.  Nothing here runs
or validates: :mod:`.controller` applies the values (and the parameter set's and
the scenario's own validation refuses a bad one).

Names: a parameter key (``bodies.V2.mass``), one item of an array key
(``points.articulation[0]``), a profile field (``inputs.T_FL``, a constant;
``inputs.valve_front.amplitude``, a table's largest value; ``inputs.X.time``
of a step ...) and ``duration``.
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass

from dualsteer.runtime.errors import InputError, quoted, shown
from dualsteer.runtime.model import Model

# the fields of each profile kind that get a control: field -> (unit: "input" for the input's, or a unit)
PROFILE_FIELDS = {
    "step": {"time": "s", "before": "input", "after": "input"},
    "ramp": {"start": "s", "end": "s", "from": "input", "to": "input"},
    "sine": {"amplitude": "input", "frequency": "Hz", "omega": "rad/s", "offset": "input", "start": "s"},
    "table": {"amplitude": "input"},
}
STEPS = 100                       # a slider's steps across its default range
_ITEM = re.compile(r"^(?P<key>[^\[\]]+)\[(?P<index>\d+)\]$")


class ExploreError(InputError):
    """A bad argument of ``ds.explore`` (one line: which argument, which name, what is allowed)."""


@dataclass(frozen=True)
class Control:
    """One number the app sets: ``name``, ``unit``, the slider's ``low``, ``high`` and
    ``step``, the ``value`` it starts from, ``kind`` (``parameter``, ``input`` or
    ``duration``) and ``doc`` (what it is)."""

    name: str
    unit: str
    low: float
    high: float
    step: float
    value: float
    kind: str
    doc: str = ""

    @property
    def label(self) -> str:
        return f"{self.name} [{self.unit}]" if self.unit else self.name


def default_range(value: float) -> tuple[float, float]:
    """A slider's range around ``value``: half to one and a half times it (-1 .. 1 about zero)."""
    if value == 0.0:
        return -1.0, 1.0
    a, b = 0.5 * value, 1.5 * value
    return (a, b) if a < b else (b, a)


def _nice_step(low: float, high: float) -> float:
    span = (high - low) / STEPS
    if not span > 0:
        return 1.0
    return 10.0 ** math.floor(math.log10(span))


def _range(name: str, value: float, spec, where: str) -> tuple[float, float, float]:
    """(low, high, step) of ``vary[name]``: None (default range), (low, high) or (low, high, step)."""
    if spec is None:
        low, high = default_range(value)
        return low, high, _nice_step(low, high)
    if not isinstance(spec, (tuple, list)) or len(spec) not in (2, 3) or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in spec):
        raise ExploreError(f"{where}: {quoted(name)}: None or (low, high) or (low, high, step) of finite numbers, "
                           f"got {shown(spec)}")
    low, high = float(spec[0]), float(spec[1])
    if not high > low:
        raise ExploreError(f"{where}: {quoted(name)}: high must be above low, got {shown(spec)}")
    step = float(spec[2]) if len(spec) == 3 else _nice_step(low, high)
    if not 0 < step <= high - low:
        raise ExploreError(f"{where}: {quoted(name)}: the step must lie in 0 < step <= high - low, "
                           f"got {shown(spec)}")
    return low, high, step


def parameter_value(params, name: str) -> float:
    """The value of a control's parameter (a scalar key, or ``key[i]`` of an array key)."""
    item = _ITEM.match(name)
    if item:
        return float(params.get(item["key"])[int(item["index"])])
    return float(params.get(name))


def parameter_change(get, name: str, value: float) -> tuple[str, object]:
    """(key, new value) that sets the control ``name`` to ``value``, ``get(key)``
    giving the values so far (the whole array for an item of an array key)."""
    item = _ITEM.match(name)
    if item:
        array = [float(x) for x in get(item["key"])]
        array[int(item["index"])] = float(value)
        return item["key"], array
    return name, float(value)


def parameter_control(model: Model, params, name: str, spec, where: str = "vary") -> Control:
    """The control of a parameter key (or an item ``key[i]`` of an array key) of ``model``."""
    item = _ITEM.match(name)
    key = item["key"] if item else name
    entries = model.parameter_keys.get(key)
    if entries is None:
        close = [k for k in model.parameter_keys if k.split(".")[-1] == key.split(".")[-1]][:3]
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise ExploreError(f"{where}: {quoted(name)}: not a parameter of model {model.name}{hint}")
    is_array = entries[0]["index"] is not None
    if is_array and not item:
        raise ExploreError(f"{where}: {quoted(name)}: an array of {len(entries)}; name one item, "
                           f"e.g. {name}[0]")
    if item and (not is_array or int(item["index"]) >= len(entries)):
        allowed = f"0..{len(entries) - 1}" if is_array else "none (a scalar key)"
        raise ExploreError(f"{where}: {quoted(name)}: no such item (allowed index: {allowed})")
    value = parameter_value(params, name)
    low, high, step = _range(name, value, spec, where)
    low, high = min(low, value), max(high, value)       # the slider starts at the set's value
    return Control(name, entries[0]["unit"], low, high, step, value, "parameter", entries[0]["doc"])


def input_controls(model: Model, table: Mapping) -> list[Control]:
    """The controls of the scenario's input profiles (those its file sets; a CSV
    profile has none) and of its duration."""
    units = {i["name"]: i["unit"] for i in model.manifest["inputs"]}
    docs = {i["name"]: i["doc"] for i in model.manifest["inputs"]}
    out = []
    for name, spec in dict(table.get("inputs", {})).items():
        unit = units.get(name, "")
        if isinstance(spec, (int, float)) and not isinstance(spec, bool):
            value = float(spec)
            low, high = (-1.0, 1.0) if value == 0 else sorted((0.0, 2.0 * value))
            out.append(Control(f"inputs.{name}", unit, low, high, _nice_step(low, high), value, "input",
                               docs.get(name, "")))
            continue
        kind = str(spec.get("kind")) if isinstance(spec, Mapping) else ""
        for field, field_unit in PROFILE_FIELDS.get(kind, {}).items():
            found = profile_field(spec, field)
            if found is None or kind == "table" and found == 0:    # a table of zeros has no amplitude to scale
                continue
            value = found
            unit_of = unit if field_unit == "input" else field_unit
            if field_unit == "s":
                low, high = 0.0, max(float(table["duration"]), value)
            elif value == 0:
                low, high = -1.0, 1.0
            else:
                low, high = sorted((0.0, 2.0 * value))
            out.append(Control(f"inputs.{name}.{field}", unit_of, low, high, _nice_step(low, high), value,
                               "input", f"{kind} profile of {name}: {field}"))
    duration = float(table["duration"])
    out.append(Control("duration", "s", min(1.0, duration), 2.0 * duration, _nice_step(0, 2 * duration), duration,
                       "duration", "simulated time"))
    return out


def profile_field(spec: Mapping, field: str) -> float | None:
    """The value of a control's field of a profile table (a table's ``amplitude``:
    its largest absolute value); None where the profile does not set it."""
    if spec.get("kind") == "table" and field == "amplitude":
        values = spec.get("value") or []
        return max((abs(float(v)) for v in values), default=0.0)
    value = spec.get(field)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return None


def with_profile_field(spec: Mapping, field: str, value: float) -> dict:
    """A copy of the profile table ``spec`` with ``field`` set (a table's
    ``amplitude`` scales its values so that the largest is ``value``)."""
    out = dict(spec)
    if spec.get("kind") == "table" and field == "amplitude":
        values = [float(v) for v in spec["value"]]
        peak = max(abs(v) for v in values)
        out["value"] = [v * value / peak if peak > 0 else value for v in values]
    else:
        out[field] = float(value)
    return out
