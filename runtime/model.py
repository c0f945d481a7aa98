"""A generated model as the runtime sees it: its manifest (names, units, state
blocks, parameters, inputs, outputs, the vehicle) and its two backends.

The models are those of the package (``dualsteer.generated``) and those in the
folders of ``$DUALSTEER_MODELS`` (os.pathsep-separated; each holds models as
``derive.generate.derive_model`` or ``dualsteer derive --out FOLDER`` writes
them, one folder per model; docs/model.md, "The vehicle description").  A
bundled model wins over one of the same name in such a folder."""
from __future__ import annotations

import importlib
import importlib.util
import json
import os
import py_compile
import subprocess
import sys
from dataclasses import dataclass, field
from functools import cached_property
from importlib import resources
from pathlib import Path

import numpy as np

from dualsteer import generated

from .description import Description, read_description
from .errors import InputError
from .numba_cache import is_cached, load_or_compile
from .vehicle import Vehicle, vehicle_of

MODEL_PATH = "DUALSTEER_MODELS"     # folders of models generated outside the package


class ModelError(InputError):
    """Unknown model or unusable generated files (one line)."""


_LOADED: dict = {}      # model name -> (manifest stamp, Model): Model.load's cache
_PATHS: dict = {}       # model name -> its manifest file
_FOUND: dict = {}       # $DUALSTEER_MODELS -> the names of the models found in its folders


def _registry(refresh: bool = False) -> tuple[str, ...]:
    """The names of the bundled models, then of those in ``$DUALSTEER_MODELS`` (whose
    folders are put on ``dualsteer.generated``'s search path, so that their modules
    import as ``dualsteer.generated.<name>.*``, in child processes too); the folders
    are looked into once per value of the variable (again with ``refresh``)."""
    extra = os.environ.get(MODEL_PATH, "")
    if not extra.strip():
        return tuple(generated.MODELS)
    if extra in _FOUND and not refresh:
        return _FOUND[extra]
    names = list(generated.MODELS)
    for folder in (Path(p).resolve() for p in extra.split(os.pathsep) if p.strip()):
        if str(folder) not in generated.__path__:
            generated.__path__.append(str(folder))
            importlib.invalidate_caches()
        for manifest in sorted(folder.glob("*/manifest.json")):
            if manifest.parent.name not in names:
                names.append(manifest.parent.name)
    _FOUND[extra] = tuple(names)
    return _FOUND[extra]


def _stamp(path) -> tuple | None:
    """What tells a changed manifest file from the one read before (None: not a plain file)."""
    try:
        st = os.stat(path)
    except (OSError, TypeError):
        return None
    return (st.st_mtime_ns, st.st_size, st.st_ino)


@dataclass(frozen=True)
class Model:
    """A generated model: ``Model("tractor")`` (or ``Model.load("tractor")``, the same
    model read once per process); ``manifest``: its manifest, read when not given."""

    name: str
    manifest: dict = field(default_factory=dict)

    def __post_init__(self):
        if not self.manifest:
            object.__setattr__(self, "manifest", Model.load(self.name).manifest)

    def describe(self) -> Description:
        """The model's equations as derive recorded them (generated/<model>/equations.json):
        bodies, joints, loops, each force element's law in LaTeX with its parameters and
        units, the states, the iteration matrix's sparsity, operation counts; renders in
        Jupyter and as Markdown (runtime/description.py)."""
        return read_description(self.name, self.folder, self.manifest)

    @staticmethod
    def available() -> tuple[str, ...]:
        return _registry()

    @staticmethod
    def default() -> str:
        """The model a scenario that names none runs (derive/models.py's DEFAULT)."""
        return getattr(generated, "DEFAULT", generated.MODELS[0])

    @classmethod
    def load(cls, name: str) -> Model:
        """The model of that name; read once per process and again only when its
        manifest file changes (``dualsteer derive``), so that a run, a parameter set
        or a sweep's worker does not parse the manifest again each time."""
        if name not in _registry() and name not in _registry(refresh=True):
            raise ModelError(f"unknown model {name!r}: allowed {', '.join(_registry())}")
        try:
            path = _PATHS.get(name)
            if path is None:
                path = _PATHS[name] = resources.files(f"{generated.__name__}.{name}").joinpath("manifest.json")
            stamp = _stamp(path)
            known = _LOADED.get(name)
            if known is not None and stamp is not None and known[0] == stamp:
                return known[1]
            model = cls(name, json.loads(path.read_text()))
        except (FileNotFoundError, ModuleNotFoundError) as exc:
            raise ModelError(f"model {name!r} is not generated ({exc}); run `dualsteer derive`") from exc
        if stamp is not None:
            _LOADED[name] = (stamp, model)
        return model

    @property
    def family(self) -> str:
        return self.manifest["family"]

    @cached_property
    def vehicle(self) -> Vehicle:
        """What the model's vehicle is (wheels, base, articulation, steering, drawing,
        defaults): runtime/vehicle.py."""
        return vehicle_of(self.manifest)

    @property
    def folder(self) -> Path:
        """The model's generated folder (its manifest, modules and compiled caches)."""
        return Path(str(resources.files(f"{generated.__name__}.{self.name}")))

    def own_file(self, name: str | None) -> Path | None:
        """A file the model's folder holds (a default its spec names by a path
        relative to the folder), or None."""
        if not name:
            return None
        path = (self.folder / name).resolve()
        return path if path.is_file() else None

    @cached_property
    def state_names(self) -> list[str]:
        return [s["name"] for s in self.manifest["states"]]

    @cached_property
    def state_index(self) -> dict[str, int]:
        return {n: i for i, n in enumerate(self.state_names)}

    @cached_property
    def blocks(self) -> np.ndarray:
        return np.array([s["block"] for s in self.manifest["states"]])

    @cached_property
    def algebraic(self) -> np.ndarray:
        return np.array([s["algebraic"] for s in self.manifest["states"]], dtype=bool)

    @cached_property
    def scales(self) -> np.ndarray:
        return np.array([s["scale"] for s in self.manifest["states"]], dtype=float)

    @cached_property
    def atol(self) -> np.ndarray:
        """Each state's absolute tolerance [its unit] (manifest; docs/model.md, "Tolerances")."""
        return np.array([s["atol"] for s in self.manifest["states"]], dtype=float)

    @cached_property
    def row_kinds(self) -> np.ndarray:
        return np.array(self.manifest["rows"])

    @cached_property
    def parameter_names(self) -> list[str]:
        return [p["name"] for p in self.manifest["parameters"]]

    @cached_property
    def parameter_keys(self) -> dict[str, list[dict]]:
        """Parameter-file key -> its entries (one for a scalar, several for an array)."""
        keys: dict[str, list[dict]] = {}
        for p in self.manifest["parameters"]:
            keys.setdefault(p["key"], []).append(p)
        return keys

    @cached_property
    def input_names(self) -> list[str]:
        return [i["name"] for i in self.manifest["inputs"]]

    @cached_property
    def output_names(self) -> list[str]:
        return [o["name"] for o in self.manifest["outputs"]]

    @cached_property
    def output_units(self) -> dict[str, str]:
        return {o["name"]: o["unit"] for o in self.manifest["outputs"]}

    @cached_property
    def state_units(self) -> dict[str, str]:
        return {s["name"]: s["unit"] for s in self.manifest["states"]}

    @property
    def n(self) -> int:
        return len(self.state_names)

    def rows(self, kind: str) -> np.ndarray:
        return np.flatnonzero(self.row_kinds == kind)

    def states_in(self, *blocks: str) -> np.ndarray:
        return np.flatnonzero(np.isin(self.blocks, blocks))

    def numba_is_compiled(self) -> bool:
        """Whether numba's cache holds this model's compiled functions for the
        current generated source (read from numba's index files; loads nothing)."""
        return numba_cached(self._numba_module())

    def numba(self):
        """The generated numba module with its functions compiled: loaded from numba's
        cache, or compiled on first use (in two processes at once, see compile_numba)."""
        module = self._numba_module()
        compile_numba(module)
        return module

    def _numba_module(self):
        name = f"{generated.__name__}.{self.name}.numba_model"
        _write_bytecode(name)
        return importlib.import_module(name)

    def casadi(self):
        return importlib.import_module(f"{generated.__name__}.{self.name}.casadi_model")


def compile_numba(module) -> None:
    """Compile the jitted functions of a generated numba module, or load them from
    numba's cache (:func:`~dualsteer.runtime.numba_cache.load_or_compile`: without
    numba's registry refresh where all are cached).  With an empty cache and more
    than one core, the groups of ``module.COMPILE_GROUPS`` after the first are
    compiled in child processes (``python -m dualsteer.runtime.numba_compile``)
    that write numba's cache while this process compiles the first group; the
    rest then loads from the cache.  A child that fails only costs time:
    whatever is not in the cache is compiled here."""
    pairs = [(getattr(module, name), signature) for name, signature in module.SIGNATURES.items()]
    groups = getattr(module, "COMPILE_GROUPS", ())

    def in_parallel(rest: list[int]) -> None:
        if len(rest) < len(pairs) or len(groups) < 2 or (os.cpu_count() or 1) < 2:
            return                          # compiled in turn by load_or_compile
        children = [subprocess.Popen([sys.executable, "-m", "dualsteer.runtime.numba_compile",
                                      module.__name__, *group],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                    for group in groups[1:]]
        try:
            module.compile_functions(groups[0])
            for child in children:
                child.wait()
        finally:
            for child in children:
                if child.poll() is None:
                    child.kill()
                    child.wait()

    load_or_compile(pairs, in_parallel)


def numba_cached(module) -> bool:
    """Whether every jitted function of a generated numba module is compiled or in
    numba's cache for the module's current source (reads the index files only)."""
    return all(is_cached(getattr(module, name), signature) for name, signature in module.SIGNATURES.items())


def _write_bytecode(module: str) -> None:
    """Byte-compile a generated module once, next to numba's cache, even where
    PYTHONDONTWRITEBYTECODE is set: compiling the 0.5 MB source costs 0.13 s
    at every start otherwise.  A read-only installation just skips it."""
    if module in sys.modules:
        return
    spec = importlib.util.find_spec(module)
    if spec is None or not spec.origin or not spec.origin.endswith(".py"):
        return
    cached = importlib.util.cache_from_source(spec.origin)
    try:
        if os.path.getmtime(cached) >= os.path.getmtime(spec.origin):
            return
    except OSError:
        pass
    try:
        py_compile.compile(spec.origin, cfile=cached, doraise=True)
    except (OSError, py_compile.PyCompileError):
        pass


_FAMILY_KEYS: dict = {}     # family -> (the Models it was built from, keys)


def family_keys(family: str) -> dict[str, list[dict]]:
    """All parameter-file keys used by the models of a family (do not change the
    dict: it is built once and shared until a manifest changes)."""
    # the bundled models' families are in the registry; another folder's are in their manifests
    candidates = [name for name in _registry() if generated.FAMILIES.get(name, family) == family]
    models = tuple(m for m in map(Model.load, candidates) if m.family == family)
    known = _FAMILY_KEYS.get(family)
    if known is not None and len(known[0]) == len(models) and all(a is b for a, b in zip(known[0], models)):
        return known[1]
    keys: dict[str, list[dict]] = {}
    for model in models:
        for key, entries in model.parameter_keys.items():
            keys.setdefault(key, entries)
    _FAMILY_KEYS[family] = (models, keys)
    return keys
