"""The derive stage: model structure -> generated/ (numba module, CasADi
module, manifest).  Deterministic: the same sources give byte-identical files.

A model is derived in two parts (derive/builder.py): its mechanics
(derive/mechanics_part.py), kept in a cache by their own source hash
(derive/mechanics_cache.py), and its circuit (derive/circuit_part.py), put
together as text (derive/compose.py).  A cold and a warm cache give the same
files: the mechanics part is always used as read back from its bytes.
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import sympy as sm

from . import sources
from .builder import StagedBuilder
from .circuit_part import derive_circuit
from .compose import compose
from .equations import equations
from .hydraulics.circuit_data import check_plots
from .mechanics_cache import MechanicsCache, decode, mechanics_key
from .mechanics_part import derive_mechanics
from .models import DEFAULT, MODELS, ModelSpec
from .sources import DERIVE_DIR, function_file, used
from .vehicle import section

FILES = ("numba_model.py", "casadi_model.py", "manifest.json", "equations.json")
JSON_FILES = ("manifest.json", "equations.json")    # stamped by a "source_hash" key, not a header line
# what `dualsteer describe tractor --out docs/equations.md` writes (by the runtime; checked here by its stamp)
EQUATIONS_DOC = DERIVE_DIR.parent / "docs" / "equations.md"
EQUATIONS_DOC_MODEL = "tractor"
MARKER = "# dualsteer-generated"


def spec_of(model: str | ModelSpec) -> ModelSpec:
    """A model's spec: given, or by name from derive/models.py."""
    return model if isinstance(model, ModelSpec) else MODELS[model]


def source_hash(model: str | ModelSpec, root: Path = DERIVE_DIR) -> str:
    """Hash of what the model's generated files are made from (derive/sources.py):
    the derive modules the derivation uses (syntax trees without docstrings), the
    circuit files it may read (parsed), the model's spec and the sympy version.
    ``root``: the derive folder (a copy of it, in the tests)."""
    spec = spec_of(model)
    h = hashlib.sha256()
    builder = spec.builder
    roots = [root / "generate.py", function_file(builder.mechanics, root), function_file(builder.circuit, root)]
    sources.digest(h, used(roots, root), root)
    circuit = spec.options.get("circuit")
    sources.digest(h, sorted(root.glob(f"circuits/*/{circuit}.toml" if circuit else "circuits/*/*.toml")), root)
    h.update(json.dumps(spec.data(), sort_keys=True).encode())
    h.update(sm.__version__.encode())
    return h.hexdigest()[:20]


def header(spec: ModelSpec, digest: str) -> str:
    return (f"{MARKER} model={spec.name} source-hash={digest} sympy={sm.__version__}\n"
            "# GENERATED FILE - do not edit. Made by derive/ from the model structure in\n"
            f"# derive/models.py ({spec.description}).\n"
            "# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`\n"
            "# fails when this file is stale.")


@dataclass
class Report:
    model: str
    timings: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    sizes: dict = field(default_factory=dict)
    mechanics: str = ""          # the mechanics cache: "hit", "miss", "off", "corrupt (...)"


def manifest(spec: ModelSpec, dae, digest: str, pattern: list[list[int]], counts: dict) -> dict:
    """The manifest of a model (``dae``: its composed layout, derive/compose.py)."""
    inputs = [s.name for s in dae.inputs]
    channels = set(dae.output_units) | {s.name for s in dae.states}
    return {
        "model": spec.name,
        "source_hash": digest,
        "sympy": sm.__version__,
        "description": spec.description,
        "family": spec.family,
        "options": dae.options,
        "states": [{"name": s.name, "block": s.block, "unit": s.unit, "doc": s.doc,
                    "algebraic": s.algebraic, "scale": s.scale, "atol": s.atol} for s in dae.states],
        "rows": dae.row_kinds,
        "parameters": [{"name": i.name, "key": i.key, "index": i.index, "unit": i.unit,
                        "doc": i.doc, "kind": i.kind} for i in dae.parameter_infos],
        "inputs": [{"name": s.name, "unit": dae.input_docs[s.name][0], "doc": dae.input_docs[s.name][1]}
                   for s in dae.inputs],
        "outputs": [{"name": k, "unit": u} for k, u in dae.output_units.items()],
        "speed_order": dae.speed_order,
        "checks": [{"kind": c.kind, "points": list(c.points), "what": c.what, "plane": c.plane}
                   for c in dae.checks],
        "cylinder_pins": dae.cylinder_pins,
        "settle": dae.settle,
        "plots": check_plots(dae.plots, channels, spec.name),
        "vehicle": section(dae.vehicle, inputs, channels, spec.parameters, spec.sensors),
        "jacobian_pattern": pattern,
        "counts": counts,
    }


class Stages:
    """``stages(name, fn, *args)`` runs a stage of the derivation, reports its name
    to ``progress`` and records its time in ``timings``; ``stages.note(name, seconds)``
    records a time measured elsewhere (indented names: part of the stage above)."""

    def __init__(self, timings: dict, progress):
        self.timings, self.progress = timings, progress

    def __call__(self, name, fn, *args):
        self.progress(name)
        tic = time.perf_counter()
        result = fn(*args)
        self.timings[name] = time.perf_counter() - tic
        return result

    def note(self, name: str, seconds: float) -> None:
        self.timings[name] = seconds


def derive_model(model: str | ModelSpec, out_root: Path, progress=None, parallel: bool = True,
                 cache: MechanicsCache | None = None) -> Report:
    """Derive ``model`` (a name of derive/models.py or a spec) and write its three
    files into ``out_root/<name>``.

    The mechanics part comes from ``cache`` (default: MechanicsCache()) or is
    derived and stored there; in its derivation, after the residual's CSE, the
    outputs and the CasADi printing are made in a forked child process
    (``parallel``; see derive.side_job).  The files are the same either way."""
    spec = spec_of(model)
    report = Report(spec.name)
    step = progress or (lambda name: None)
    timed = Stages(report.timings, step)
    builder, options = spec.builder, spec.options
    if not isinstance(builder, StagedBuilder):
        raise TypeError(f"model {spec.name}: its builder must be a derive.builder.StagedBuilder (mechanics, circuit)")
    cache = cache if cache is not None else MechanicsCache()
    key = mechanics_key(builder, options)
    step("mechanics cache")
    tic = time.perf_counter()
    mech, report.mechanics = cache.load(key)
    report.timings["mechanics from cache" if mech else "look up mechanics cache"] = time.perf_counter() - tic
    if mech is None:
        derived = derive_mechanics(builder, options, key, timed, parallel)
        # continue from the bytes a later derivation would read: the same files either way
        mech = timed("store mechanics", lambda: decode(cache.store(derived), key))
    circuit = derive_circuit(mech, builder, options, timed)
    digest = source_hash(spec)
    head = header(spec, digest)
    composed = timed("compose and emit", compose, mech, circuit, head)
    step("write")
    tic = time.perf_counter()
    report.counts = composed.counts
    texts = {
        "numba_model.py": composed.numba,
        "casadi_model.py": composed.casadi,
        "manifest.json": json.dumps(manifest(spec, composed.layout, digest, composed.pattern, report.counts),
                                    indent=1) + "\n",
        "equations.json": json.dumps(equations(spec.name, composed.layout, digest, mech, circuit, composed.pattern,
                                               report.counts), indent=1, sort_keys=True) + "\n",
    }
    out_dir = out_root / spec.name
    out_dir.mkdir(parents=True, exist_ok=True)
    for name, text in texts.items():
        tmp = out_dir / f".{name}.tmp"
        tmp.write_text(text)
        os.replace(tmp, out_dir / name)
        report.sizes[name] = len(text.encode())
    init = out_dir / "__init__.py"
    init_text = f"{head}\n\"\"\"Generated model {spec.name!r}: {spec.description}.\"\"\"\n"
    if not init.exists() or init.read_text() != init_text:
        init.write_text(init_text)
    report.timings["write"] = time.perf_counter() - tic
    return report


def write_registry(out_root: Path) -> None:
    """generated/__init__.py: the generated models, their families and descriptions
    (from derive/models.py) and the default model."""
    text = (f"{MARKER} registry\n"
            "# GENERATED FILE - do not edit; written by `dualsteer derive`.\n"
            '"""Generated models (see derive/models.py); loaded by dualsteer.runtime.model."""\n'
            f"MODELS = {tuple(MODELS)!r}\n"
            f"FAMILIES = {({n: s.family for n, s in MODELS.items()})!r}\n"
            f"DESCRIPTIONS = {({n: s.description for n, s in MODELS.items()})!r}\n"
            f"DEFAULT = {DEFAULT!r}\n")
    path = out_root / "__init__.py"
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def stale(out_root: Path, models=None) -> list[str]:
    """Problems that make generated/ stale (empty list: up to date)."""
    problems = []
    for model in models or MODELS:
        digest = source_hash(model)
        for name in FILES + ("__init__.py",):
            path = out_root / model / name
            if not path.exists():
                problems.append(f"{path}: missing")
                continue
            if name in JSON_FILES:
                made_from = json.loads(path.read_text()).get("source_hash")
            else:
                made_from = digest if f"source-hash={digest}" in path.open().readline() else None
            if made_from != digest:
                problems.append(f"{path}: made from other sources (expected hash {digest})")
    return problems


def stale_equations_doc(path: Path = EQUATIONS_DOC, model: str = EQUATIONS_DOC_MODEL) -> list[str]:
    """Problems of docs/equations.md (``dualsteer describe tractor --out docs/equations.md``
    writes it): missing, or stamped with another source hash than the model's.  Only in a
    repository checkout (a folder docs/ beside derive/); the test suite also compares it
    byte for byte with what describe writes."""
    if not path.parent.is_dir():
        return []
    if not path.exists():
        return [f"{path}: missing (run `dualsteer describe {model} --out {path}`)"]
    digest = source_hash(model)
    if f"source-hash={digest}" not in path.open().readline():
        return [f"{path}: made from other sources (expected hash {digest}); run "
                f"`dualsteer describe {model} --out {path}`"]
    return []

