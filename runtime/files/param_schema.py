"""The schema of a parameter file, built at run time from the model manifest.

A parameter file's keys are the model family's parameter keys (``gravity``,
``bodies.V1.mass``, ``points.articulation``): every key a model of the family
declares in its manifest (name, unit, meaning, scalar or array of n).
:func:`parameter_schema` makes one msgspec Struct per model (the keys of its
family; those its own parameters need are required, the others may be left
out) with ``msgspec.defstruct``, once per manifest (a changed manifest, after
``dualsteer derive``, makes a new one).  Its fields declare what each key
takes: a finite number, > 0 or >= 0 by the last part of the key
(:data:`POSITIVE`, :data:`NON_NEGATIVE`), or a list of n finite numbers.  (A
key that names another file, ``[tyre] tir``, is replaced by that file's values
when the file is read: ``params.FILE_KEYS``.)

:func:`convert_parameters` checks the flat table of a parameter file (the
``extends`` chain merged, each key with the file that set it) against that
schema and says the first fault in one line naming the file of the chain that
holds the bad key, the key and what is allowed: an unknown key (with keys of
the same last part as a hint), else a missing key (named with the top file of
the chain, which misses it), else a bad value (the schema's declaration, see
:func:`~dualsteer.runtime.files.schema.allowed`), in the family's key order.  The checks of one key that the
declaration cannot say (the items of a list > 0, the triangle inequality of
principal moments of inertia, the terrain slope's range) follow, with the same
one-line form.
"""
from __future__ import annotations

from typing import Annotated, Any

import msgspec

from ..errors import shown
from ..model import Model, family_keys
from .schema import Finite, _plain_floats, allowed, number

# Parameters that must be > 0 or >= 0, by the last part of their key.
POSITIVE = {"mass", "bore", "rod_diameter", "stroke", "closed_length", "bulk_modulus", "density",
            "radius", "relaxation_length_x", "relaxation_length_y", "speed_floor", "contact_width",
            "contact_force_width",
            "stop_width", "friction_speed", "pressure_floor", "relief_width", "valve_width",
            "pump_volume", "line_volume", "dead_volume", "vertical_stiffness", "valve_discharge",
            "oscillation_limit", "oscillation_stop_width",
            "crank_inertia", "rated_power", "rated_speed", "peak_torque", "peak_torque_speed", "governor_droop",
            "governor_smoothing", "gearbox_ratio", "axle_ratio"}
NON_NEGATIVE = {"vertical_damping", "lateral_damping", "friction", "viscous", "stop_stiffness",
                "stop_damping", "pump_flow", "relief_pressure", "relief_gain", "valve_area",
                "pipe_resistance", "makeup_cracking", "makeup_gain", "oscillation_stop_stiffness",
                "oscillation_stop_damping", "carcass_damping_x", "carcass_damping_y", "leakage",
                "shaft_stiffness", "shaft_damping", "half_shaft_stiffness", "half_shaft_damping"}
UNIT_INTERVAL = {"lock"}         # fractions in [0, 1], by the last part of their key
MAX_SLOPE = 1.3962634015954636   # [rad] 80 deg: terrain.slope (steeper than any tractor stands on)


class Fault(Exception):
    """The first fault of a parameter table: the key (None: the file itself), what
    is allowed and got, and whether the top file of the chain is to be named."""

    def __init__(self, key: str, what: str, top: bool = False):
        super().__init__(what)
        self.key, self.what, self.top = key, what, top


def _field_type(entries: list[dict]):
    """What a key declared by these manifest entries takes."""
    first = entries[0]
    last = first["key"].split(".")[-1]
    unit, doc = first["unit"], first["doc"]
    if first["index"] is None:
        bound = {"gt": 0} if last in POSITIVE else {"ge": 0} if last in NON_NEGATIVE else {}
        return Annotated[float, number(unit=unit, doc=doc, **bound)]
    n = len(entries)
    said = {"unit": unit, "allowed": f"must be a list of {n} finite numbers"}
    return Annotated[list[Finite], msgspec.Meta(min_length=n, max_length=n, description=doc or None, extra=said)]


_SCHEMAS: dict = {}      # model name -> (the family keys it was built from, schema)


def parameter_schema(model: Model) -> type[msgspec.Struct]:
    """The msgspec Struct of a parameter file for ``model``: a field per key of its
    family (encoded as the key, e.g. ``bodies.V1.mass``), required where the
    model needs it; built once per manifest."""
    keys = family_keys(model.family)
    known = _SCHEMAS.get(model.name)
    if known is not None and known[0] is keys:
        return known[1]
    needed = model.parameter_keys
    fields: list[tuple[str, Any] | tuple[str, Any, Any]] = []
    rename = {}
    for k, (key, entries) in enumerate(keys.items()):
        rename[f"p{k}"] = key
        kind = _field_type(entries)
        fields.append((f"p{k}", kind) if key in needed else (f"p{k}", kind, msgspec.UNSET))
    schema = msgspec.defstruct(f"Parameters_{model.name}", fields, rename=rename, kw_only=True,
                               forbid_unknown_fields=True, frozen=True)
    _SCHEMAS[model.name] = (keys, schema)
    return schema


def convert_parameters(raw: dict, model: Model) -> dict[str, float]:
    """The flat table ``raw`` (key -> value) checked against the schema of
    ``model``: the values by parameter name (``points.C.x``), or raises
    :class:`Fault` for the first fault."""
    keys = family_keys(model.family)
    unknown = [k for k in raw if k not in keys]
    # unknown keys first, then the keys in the family's order: the first fault is the one named
    ordered = {k: raw[k] for k in unknown} | {k: raw[k] for k in keys if k in raw}
    schema = parameter_schema(model)
    missing = [k for k in model.parameter_keys if k not in raw]
    if missing and not unknown:     # as the schema says it, but before any bad value
        raise _explained(f"Object missing required field `{missing[0]}`", ordered, model, schema)
    try:
        tree = msgspec.convert(_plain_floats(ordered), schema, strict=True)
    except msgspec.ValidationError as exc:
        raise _explained(str(exc), ordered, model, schema) from None
    values: dict[str, float] = {}
    for info in msgspec.structs.fields(schema):
        value = getattr(tree, info.name)
        if value is msgspec.UNSET:
            continue
        key = info.encode_name
        entries = keys[key]
        items = [value] if entries[0]["index"] is None else value
        _check_key(key, items, raw[key], entries[0]["unit"])
        for entry, item in zip(entries, items):
            values[entry["name"]] = float(item)
    return values


def _explained(message: str, table: dict, model: Model, schema) -> Fault:
    """msgspec's ``message`` as a :class:`Fault` in the words of the loader."""
    keys = family_keys(model.family)
    if message.startswith("Object contains unknown field `"):
        key = message[len("Object contains unknown field `"):].split("`")[0]
        close = [k for k in keys if k.split(".")[-1] == key.split(".")[-1]][:3]
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        return Fault(key, f"unknown parameter for models of family {model.family!r}{hint}")
    if message.startswith("Object missing required field `"):
        key = message[len("Object missing required field `"):].split("`")[0]
        entry = model.parameter_keys[key][0]
        return Fault(key, f"missing (required by model {model.name}: {entry['doc']} [{entry['unit']}])", top=True)
    at = message.rsplit(" - at `$.", 1)
    key = at[1].rstrip("`").split("[")[0] if len(at) == 2 else ""
    declared = {i.encode_name: i.type for i in msgspec.structs.fields(schema)}
    if key not in declared:
        return Fault(key, message)
    return Fault(key, f"{allowed(declared[key], table.get(key))}, got {shown(table.get(key))}")


def _check_key(key: str, items: list, value, unit: str) -> None:
    """The checks of one key beyond its declared type (see the module docstring)."""
    last = key.split(".")[-1]
    if len(items) > 1 and last in POSITIVE and min(items) <= 0:
        raise Fault(key, f"must be > 0 [{unit}], got {shown(value)}")
    if len(items) > 1 and last in NON_NEGATIVE and min(items) < 0:
        raise Fault(key, f"must be >= 0 [{unit}], got {shown(value)}")
    if key == "terrain.slope" and not abs(items[0]) < MAX_SLOPE:
        raise Fault(key, f"must lie within +-{MAX_SLOPE:.4g} rad (80 deg) [{unit}], got {shown(value)}")
    if last in UNIT_INTERVAL and not 0 <= items[0] <= 1:
        raise Fault(key, f"must lie within [0, 1] [{unit}], got {shown(value)}")
    if last == "inertia":
        a, b, c = items
        if min(items) <= 0:
            raise Fault(key, f"principal moments of inertia must be > 0 [{unit}], got {shown(value)}")
        if a > b + c or b > a + c or c > a + b:
            raise Fault(key, "principal moments of inertia break the triangle inequality "
                             f"(each must be <= the sum of the other two), got {shown(value)}")


__all__ = ["parameter_schema", "convert_parameters", "Fault", "POSITIVE", "NON_NEGATIVE", "UNIT_INTERVAL", "MAX_SLOPE"]
