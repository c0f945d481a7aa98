"""Parameter files (TOML): loading, ``extends`` variants, validation.

Every rejection is a :class:`ParameterError` with one line naming the file, the
key and what is allowed.  A check that involves two or more keys (a rod
diameter and its bore, two points that must not coincide, a cylinder's length
and its pin distance) names the key that was set last - the variant's key
before the base file's, a key changed by :meth:`ParameterSet.replace` before
both - with the file that set it, and names the other keys.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, finite_number, quoted, shown
from ..model import Model, family_keys
from .data import resolve, resolve_near
from .textfile import path_kind, read_toml

META_KEYS = ("extends", "description")

# Parameters that must be > 0 or >= 0, by the last part of their key.
POSITIVE = {"mass", "bore", "rod_diameter", "stroke", "closed_length", "bulk_modulus", "density",
            "radius", "relaxation_length_x", "relaxation_length_y", "speed_floor", "contact_width",
            "stop_width", "friction_speed", "pressure_floor", "relief_width", "valve_width",
            "pump_volume", "line_volume", "dead_volume", "vertical_stiffness", "valve_discharge",
            "oscillation_limit", "oscillation_stop_width"}
NON_NEGATIVE = {"vertical_damping", "lateral_damping", "friction", "viscous", "stop_stiffness",
                "stop_damping", "pump_flow", "relief_pressure", "relief_gain", "valve_area",
                "pipe_resistance", "makeup_cracking", "makeup_gain", "oscillation_stop_stiffness",
                "oscillation_stop_damping", "carcass_damping_x", "carcass_damping_y", "leakage"}
REPLACED = " (changed by replace)"     # the label of a layer set by ParameterSet.replace
MAX_SLOPE = 1.3962634015954636   # [rad] 80 deg: terrain.slope (steeper than any tractor stands on)
MIN_DISTANCE = 1e-3      # [m] points closer than this make a joint degenerate
MAX_HEIGHT_DIFFERENCE = 1e-6  # [m] for planar cylinder mountings


class ParameterError(InputError):
    """A bad parameter file (one line: file, key, what is allowed)."""


@dataclass
class ParameterSet:
    """Validated values of a parameter file, by flat name (``points.C.x``)."""

    model: Model
    values: dict[str, float]
    source: dict[str, str] = field(default_factory=dict)   # key -> file it came from
    path: Path | None = None
    description: str = ""
    # the files (and replace() labels) that set values, from the base to the last variant:
    # a cross-key check blames the key whose source comes last here
    layers: tuple[str, ...] = ()

    def vector(self) -> np.ndarray:
        return np.array([self.values[n] for n in self.model.parameter_names], dtype=float)

    def files(self) -> list[Path]:
        """The parameter files the values came from (the ``extends`` chain)."""
        return [Path(layer) for layer in self.layers if not layer.endswith(REPLACED)]

    def get(self, key: str):
        """Value of a scalar key, or the array of an array key."""
        entries = self.model.parameter_keys.get(key)
        if entries is None:
            raise KeyError(key)
        vals = [self.values[e["name"]] for e in entries]
        return vals[0] if entries[0]["index"] is None else np.array(vals)

    def raw(self) -> dict:
        """Key -> value (scalar or list) of every key of the family that is set."""
        out = {}
        for key, entries in family_keys(self.model.family).items():
            if all(e["name"] in self.values for e in entries):
                vals = [self.values[e["name"]] for e in entries]
                out[key] = vals[0] if entries[0]["index"] is None else vals
        return out

    def for_model(self, model: Model) -> ParameterSet:
        """The same values validated for another model of the same family."""
        if model.name == self.model.name:
            return self
        if model.family != self.model.family:
            raise ParameterError(f"{self.path}: parameters of family {self.model.family!r} do not "
                                 f"fit model {model.name} (family {model.family!r})")
        raw = self.raw()
        return _validated(model, raw, {k: self.source.get(k, str(self.path)) for k in raw},
                          self.path, self.description, self.layers)

    def replace(self, changes: dict) -> ParameterSet:
        """A new, validated set with some keys changed, e.g.
        ``{"points.articulation": [-0.7, 0, 0.573], "bodies.V2.mass": 800}``."""
        raw = self.raw()
        label = f"{self.path or '<parameters>'}{REPLACED}"
        source = {k: self.source.get(k, str(self.path)) for k in raw}
        for key, value in changes.items():
            if key not in self.model.parameter_keys:
                raise ParameterError(f"{label}: key {quoted(key)}: not a parameter of model "
                                     f"{self.model.name}")
            raw[key] = value
            source[key] = label
        return _validated(self.model, raw, source, self.path, self.description,
                          self.layers + (label,))


def _flatten(table: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in table.items():
        full = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten(value, full + "."))
        else:
            out[full] = value
    return out


def _read(path: Path, chain: tuple[Path, ...] = ()) -> tuple[dict, dict, str, tuple[str, ...]]:
    """Flat key -> value, key -> file, the description, and the files from the
    base to this one, following ``extends``."""
    try:
        path = path.resolve()
    except (OSError, ValueError) as exc:
        where = f"{chain[-1]}: key 'extends'" if chain else f"{path!r}"
        raise ParameterError(f"{where}: not a usable file name ({exc})") from None
    if path in chain:
        raise ParameterError(f"{chain[-1]}: key 'extends': circular "
                             f"({' -> '.join(p.name for p in chain + (path,))})")
    if chain and path_kind(path) != "file":
        what = {"folder": "is a folder", "missing": "not found"}.get(path_kind(path), "cannot be read")
        raise ParameterError(f"{chain[-1]}: key 'extends': file {path} {what}")
    table = read_toml(path, ParameterError)
    values, source, description, layers = {}, {}, "", ()
    base = table.pop("extends", None)
    if base is not None:
        if not isinstance(base, str) or not base.strip() or "\0" in base:
            raise ParameterError(f"{path}: key 'extends': must be a file name or the name of a "
                                 f"bundled set (string), got {shown(base)}")
        values, source, description, layers = _read(resolve_near(path.parent, base, "params"), chain + (path,))
    description = table.pop("description", description)
    if not isinstance(description, str):
        raise ParameterError(f"{path}: key 'description': must be a string, got {shown(description)}")
    for key, value in _flatten(table).items():
        values[key] = value
        source[key] = str(path)
    return values, source, description, layers + (str(path),)


def load_parameters(path: str | Path, model: Model | str | None = None) -> ParameterSet:
    """Load and validate a parameter file (a path, or a bundled set by name:
    ``"vega85"``) for ``model`` (a :class:`Model` or its name; default: the
    default model of the family whose keys the file uses)."""
    if not isinstance(path, (str, Path)) or not str(path).strip():
        raise ParameterError(f"parameters: a parameter file or the name of a bundled set (vega85, toy), "
                             f"got {shown(path)}")
    if model is not None and not isinstance(model, (Model, str)):
        raise ParameterError(f"{path}: model must be a Model or a model name, got {shown(model)}")
    path = resolve(path, "params")
    raw, source, description, layers = _read(path)
    if model is None:
        model = _model_for(raw, path)
    elif not isinstance(model, Model):
        model = Model.load(model)
    return _validated(model, raw, source, path, description, layers)


def _model_for(raw: dict, path: Path) -> Model:
    """The first model (in the order of generated/) of the family that most of
    the file's keys belong to (all of them, for a valid file; otherwise
    validation names the first key that does not)."""
    first_of = {}
    for name in Model.available():
        first_of.setdefault(Model.load(name).family, name)
    best = max(first_of, key=lambda family: len(set(raw) & set(family_keys(family))))
    return Model.load(first_of[best])


def _validated(model: Model, raw: dict, source: dict, path, description,
               layers: tuple[str, ...] = ()) -> ParameterSet:
    allowed = family_keys(model.family)
    needed = model.parameter_keys
    order = {name: k for k, name in enumerate(layers)}

    def fail(key, what):
        raise ParameterError(f"{source.get(key, path)}: key {quoted(key)}: {what}")

    def last_set(*keys):
        """The key set last (the latest file in the extends chain, or replace());
        on a tie the first one given."""
        return max(keys, key=lambda k: order.get(source.get(k), -1))

    for key in raw:
        if key not in allowed:
            close = [k for k in allowed if k.split(".")[-1] == key.split(".")[-1]][:3]
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            fail(key, f"unknown parameter for models of family {model.family!r}{hint}")
    for key in needed:
        if key not in raw:
            raise ParameterError(f"{path}: key {key!r}: missing (required by model {model.name}: "
                                 f"{needed[key][0]['doc']} [{needed[key][0]['unit']}])")
    values = {}
    for key, entries in allowed.items():
        if key not in raw:
            continue
        value = raw[key]
        unit = entries[0]["unit"]
        if entries[0]["index"] is None:
            if not finite_number(value):
                fail(key, f"must be a finite number [{unit}], got {shown(value)}")
            items = [float(value)]
        else:
            if (not isinstance(value, list) or len(value) != len(entries)
                    or not all(finite_number(v) for v in value)):
                fail(key, f"must be a list of {len(entries)} finite numbers [{unit}], "
                          f"got {shown(value)}")
            items = [float(v) for v in value]
        last = key.split(".")[-1]
        if last in POSITIVE and min(items) <= 0:
            fail(key, f"must be > 0 [{unit}], got {shown(value)}")
        if last in NON_NEGATIVE and min(items) < 0:
            fail(key, f"must be >= 0 [{unit}], got {shown(value)}")
        if key == "terrain.slope" and not abs(items[0]) < MAX_SLOPE:
            fail(key, f"must lie within +-{MAX_SLOPE:.4g} rad (80 deg) [{unit}], got {shown(value)}")
        if last == "inertia":
            a, b, c = items
            if min(items) <= 0:
                fail(key, f"principal moments of inertia must be > 0 [{unit}], got {shown(value)}")
            if a > b + c or b > a + c or c > a + b:
                fail(key, f"principal moments of inertia break the triangle inequality "
                          f"(each must be <= the sum of the other two), got {shown(value)}")
        for e, v in zip(entries, items):
            values[e["name"]] = v

    with np.errstate(over="ignore", invalid="ignore"):     # distances of points near 1e308
        _check_geometry(model, raw, values, source, path, needed, allowed, fail, last_set)
    return ParameterSet(model, values, dict(source), Path(path) if path else None, description,
                        tuple(layers))


def _check_geometry(model, raw, values, source, path, needed, allowed, fail, last_set) -> None:
    """The checks between keys: rod and bore, distinct points, planar mountings,
    cylinder lengths against their pin distances."""
    def point(key):
        return np.array([values[f"{key}.{c}"] for c in "xyz"])

    def value_of(key) -> str:
        """Another key with its value and the file that set it."""
        return f"{key} ({shown(raw[key])} {allowed[key][0]['unit']}, set in {source.get(key, path)})"

    for key in needed:
        if key.endswith(".rod_diameter"):
            rod, bore = key, key.replace("rod_diameter", "bore")
            if values[rod] >= values[bore]:
                if last_set(rod, bore) == rod:
                    fail(rod, f"must be smaller than {value_of(bore)}, got {values[rod]}")
                fail(bore, f"must be larger than {value_of(rod)}, got {values[bore]}")
    for check in model.manifest["checks"]:
        a, b = check["points"]
        pa, pb = point(a), point(b)
        blamed = last_set(b, a)
        fixed = a if blamed == b else b
        if check["kind"] == "distinct":
            d = pa - pb
            if check["plane"] == "xy":
                d = d[:2]
            if np.linalg.norm(d) < MIN_DISTANCE:
                where = " in the x-y plane" if check["plane"] == "xy" else ""
                fail(blamed, f"coincides with {value_of(fixed)}{where} (closer than {MIN_DISTANCE} m): "
                             f"{check['what']} would be degenerate, got {shown(raw[blamed])}")
        elif check["kind"].startswith("same_"):
            c = check["kind"][-1]
            axis = "xyz".index(c)
            if abs(pa[axis] - pb[axis]) > MAX_HEIGHT_DIFFERENCE:
                mine = pb if blamed == b else pa
                fail(blamed, f"{c} must equal that of {value_of(fixed)} for {check['what']}, "
                             f"got {c} = {mine[axis]} m")
    for key in needed:
        if key.endswith(".closed_length"):
            cyl = key.split(".")[1]
            pins = model.manifest.get("cylinder_pins", {}).get(cyl)
            if pins:
                stroke = key.replace("closed_length", "stroke")
                length = float(np.linalg.norm(point(pins[1]) - point(pins[0])))
                lo, hi = values[key], values[key] + values[stroke]
                if not lo <= length <= hi:
                    blamed = last_set(key, stroke, pins[0], pins[1])
                    others = ", ".join(value_of(k) for k in (key, stroke, *pins) if k != blamed)
                    fail(blamed, f"the design pin distance {length:.4g} m of cylinder {cyl} "
                                 f"(|{pins[1]} - {pins[0]}|) must lie within closed_length.."
                                 f"closed_length+stroke = {lo:.4g}..{hi:.4g} m; the other keys: "
                                 f"{others}")
