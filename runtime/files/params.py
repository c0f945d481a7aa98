"""Parameter files (TOML): loading, ``extends`` variants, validation.

Every rejection is a :class:`ParameterError` with one line naming the file, the
key and what is allowed.  A check that involves two or more keys (a rod
diameter and its bore, two points that must not coincide, a cylinder's length
and its pin distance) names the key that was set last - the variant's key
before the base file's, a key changed by :meth:`ParameterSet.replace` before
both - with the file that set it, and names the other keys.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, quoted, shown
from ..model import Model, family_keys
from .data import bundled, resolve, resolve_near
from .param_schema import Fault, convert_parameters
from .textfile import path_kind, read_toml

META_KEYS = ("extends", "description")

REPLACED = " (changed by replace)"     # the label of a layer set by ParameterSet.replace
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
    flat = _flatten(table)
    for key, value in flat.items():
        values[key] = value
        source[key] = str(path)
    for key in [k for k in flat if k in FILE_KEYS]:
        linked, linked_values = _file_values(path, key, values.pop(key))
        for name, value in linked_values.items():      # at this layer: the file's own keys lose, later files win
            values[name] = value
            source[name] = str(linked)
    return values, source, description, layers + (str(path),)


@dataclass(frozen=True)
class FileKey:
    """A parameter-file key whose value names another file that sets parameters
    (relative to the parameter file, or a bundled file of params/): its values
    take the place of the key, with that file as their source."""
    what: str                              # what the value must name (for the one-line error)
    read: Callable[[Path], dict]           # the file -> the parameters it sets (raises InputError)


def _tir_parameters(path: Path) -> dict:
    from .tir import load_tir
    return load_tir(path).parameters()


# the file keys of every family (docs/tyres.md for [tyre] tir)
FILE_KEYS: dict[str, FileKey] = {"tyre.tir": FileKey("an MF 6.1 property file (.tir)", _tir_parameters)}


def _file_values(path: Path, key: str, name) -> tuple[Path, dict]:
    """The file that the file key ``key`` of parameter file ``path`` names and the parameters it sets."""
    spec = FILE_KEYS[key]
    if not isinstance(name, str) or not name.strip() or "\0" in name:
        raise ParameterError(f"{path}: key {quoted(key)}: must be the name of {spec.what}, got {shown(name)}")
    linked = path.parent / name
    if path_kind(linked) == "missing" and Path(name).parent == Path("."):     # a bundled file (params/)
        bundled_file = next(iter(bundled("params").values())).parent / name
        linked = bundled_file if bundled_file.is_file() else linked
    try:
        return linked, spec.read(linked)
    except InputError as exc:
        raise ParameterError(f"{path}: key {quoted(key)}: {exc}") from None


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
    fitting = _models_with_tyres(best, raw["tyre.model"]) if "tyre.model" in raw else []
    return Model.load(fitting[0] if fitting else first_of[best])   # with tyres asked for: the first (pure slip)


def _models_with_tyres(family: str, tyre) -> list[str]:
    """The models of ``family`` whose ``tyre`` option is ``tyre``, in the registry's order."""
    return [n for n in Model.available() if Model.load(n).family == family
            and Model.load(n).manifest.get("options", {}).get("tyre") == tyre]


def _validated(model: Model, raw: dict, source: dict, path, description,
               layers: tuple[str, ...] = ()) -> ParameterSet:
    """``raw`` checked against the model's parameter-file schema
    (:mod:`.param_schema`), then the checks between keys."""
    allowed = family_keys(model.family)
    needed = model.parameter_keys
    order = {name: k for k, name in enumerate(layers)}

    def fail(key, what):
        raise ParameterError(f"{source.get(key, path)}: key {quoted(key)}: {what}")

    def last_set(*keys):
        """The key set last (the latest file in the extends chain, or replace());
        on a tie the first one given."""
        return max(keys, key=lambda k: order.get(source.get(k), -1))

    _check_tyre_model(model, raw, source, path)
    try:
        values = convert_parameters(raw, model)
    except Fault as fault:
        if fault.top:
            raise ParameterError(f"{path}: key {fault.key!r}: {fault.what}") from None
        fail(fault.key, fault.what)
    with np.errstate(over="ignore", invalid="ignore"):     # distances of points near 1e308
        _check_geometry(model, raw, values, source, path, needed, allowed, fail, last_set)
    _check_engine(values, fail, last_set)
    return ParameterSet(model, values, dict(source), Path(path) if path else None, description,
                        tuple(layers))


def _check_engine(values: dict, fail, last_set) -> None:
    """The engine's full-load curve (derive/driveline.py) has its peak torque below
    the rated speed and its rated torque (power / speed) at most the peak torque."""
    keys = ("engine.peak_torque_speed", "engine.rated_speed")
    if not all(k in values for k in keys + ("engine.peak_torque", "engine.rated_power")):
        return
    if not values["engine.peak_torque_speed"] < values["engine.rated_speed"]:
        key = last_set(*keys)
        fail(key, f"the peak torque's speed ({values['engine.peak_torque_speed']:g} rad/s) must be below "
                  f"the rated speed ({values['engine.rated_speed']:g} rad/s)")
    rated_torque = values["engine.rated_power"] / values["engine.rated_speed"]
    if rated_torque > values["engine.peak_torque"]:
        key = last_set("engine.peak_torque", "engine.rated_power", "engine.rated_speed")
        fail(key, f"the rated torque (rated power / rated speed = {rated_torque:g} N m) must be at most the "
                  f"peak torque ({values['engine.peak_torque']:g} N m)")


def _check_tyre_model(model: Model, raw: dict, source: dict, path) -> None:
    """``[tyre] model``: the tyre model the parameter set is for (``"mf61"``,
    ``"pacejka87"``, ``"seed"``) must be the model's (its ``tyre`` option)."""
    if "tyre.model" not in raw:
        return
    wanted, have = raw.pop("tyre.model"), model.manifest.get("options", {}).get("tyre")
    if wanted != have:
        fitting = _models_with_tyres(model.family, wanted)
        hint = f"; models with {wanted!r} tyres: {', '.join(fitting)}" if fitting else \
            " (allowed: the tyre option of a model of the family: pacejka87, seed, mf61)"
        raise ParameterError(f"{source.get('tyre.model', path)}: key 'tyre.model': {shown(wanted)}, but model "
                             f"{model.name} has {have!r} tyres{hint}")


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
