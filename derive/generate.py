"""The derive stage: model structure -> generated/ (numba module, CasADi
module, manifest).  Deterministic: the same sources give byte-identical files.
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import sympy as sm

from .emit.casadi_module import casadi_source
from .emit.numba_module import numba_module, numba_outputs, numba_residual
from .emit.program import Program, cse_program, sparse_jacobian, tangent_program
from .formulation import DAE, formulate
from .models import DESCRIPTIONS, FAMILIES, MODELS
from .side_job import SideJob

DERIVE_DIR = Path(__file__).resolve().parent
FILES = ("numba_model.py", "casadi_model.py", "manifest.json")
MARKER = "# dualsteer-generated"


def source_hash(model: str) -> str:
    """Hash of the derive sources (code and circuit data), the model's options and
    the sympy version."""
    h = hashlib.sha256()
    for path in sorted([*DERIVE_DIR.rglob("*.py"), *DERIVE_DIR.rglob("circuits/**/*.toml")]):
        h.update(path.relative_to(DERIVE_DIR).as_posix().encode())
        h.update(path.read_bytes())
    builder, options = MODELS[model]
    h.update(json.dumps({"model": model, "options": options}, sort_keys=True).encode())
    h.update(sm.__version__.encode())
    return h.hexdigest()[:20]


def header(model: str, digest: str) -> str:
    return (f"{MARKER} model={model} source-hash={digest} sympy={sm.__version__}\n"
            "# GENERATED FILE - do not edit. Made by derive/ from the model structure in\n"
            f"# derive/models.py ({DESCRIPTIONS[model]}).\n"
            "# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`\n"
            "# fails when this file is stale.")


@dataclass
class Report:
    model: str
    timings: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    sizes: dict = field(default_factory=dict)


def dependency_pattern(program: Program, inputs: list[sm.Symbol]) -> list[set[int]]:
    """For each result of ``program``: indices of ``inputs`` it depends on."""
    index = {s: i for i, s in enumerate(inputs)}
    deps: dict[sm.Symbol, frozenset] = {}
    for s, e in program.assignments:
        d = set()
        for a in e.free_symbols:
            if a in index:
                d.add(index[a])
            elif a in deps:
                d |= deps[a]
        deps[s] = frozenset(d)
    rows = []
    for e in program.results:
        d = set()
        for a in e.free_symbols:
            if a in index:
                d.add(index[a])
            elif a in deps:
                d |= deps[a]
        rows.append(d)
    return rows


def manifest(dae: DAE, digest: str, pattern: list[list[int]], counts: dict) -> dict:
    return {
        "model": dae.name,
        "source_hash": digest,
        "sympy": sm.__version__,
        "description": DESCRIPTIONS[dae.name],
        "family": FAMILIES[dae.name],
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
        "plots": dae.plots,
        "jacobian_pattern": pattern,
        "counts": counts,
    }


def _outputs_and_casadi(dae, residual: Program, head: str) -> dict:
    """The derivation's second half: output expressions, their CSE, the numba
    outputs function and the CasADi module (text: run in a child process)."""
    timings = {}
    tic = time.perf_counter()
    expressions = list(dae.outputs.values())
    timings["  outputs in symbols"] = time.perf_counter() - tic
    tic = time.perf_counter()
    outputs = cse_program(expressions, dae.definitions)
    timings["  CSE outputs"] = time.perf_counter() - tic
    tic = time.perf_counter()
    numba = numba_outputs(dae, outputs)
    casadi = casadi_source(dae, head, residual, outputs)
    timings["  emit outputs and CasADi module"] = time.perf_counter() - tic
    return {"numba": numba, "casadi": casadi, "operations": outputs.operation_count, "timings": timings}


def derive_model(model: str, out_root: Path, progress=None, parallel: bool = True) -> Report:
    """Derive ``model`` and write its three files into ``out_root/model``.

    After the residual's CSE, the outputs and the CasADi module are made in a
    forked child process (``parallel``; see derive.side_job) while this one forms
    the Jacobian and prints the numba residual; the files are the same either way."""
    report = Report(model)
    step = progress or (lambda name: None)

    def timed(name, fn, *args):
        step(name)
        tic = time.perf_counter()
        result = fn(*args)
        report.timings[name] = time.perf_counter() - tic
        return result

    builder, options = MODELS[model]
    asm = timed("build system", builder, options)
    dae = timed("Kane's equations", formulate, asm)
    report.timings.update({f"  {k}": v for k, v in dae.timings.items() if k != "formulate"})
    residual = timed("CSE residual", cse_program, dae.residual, dae.definitions)
    digest = source_hash(model)
    head = header(model, digest)
    side = SideJob(_outputs_and_casadi, dae, residual, head, parallel=parallel)
    active = dae.y + dae.yp
    tangent = timed("Jacobian (forward mode)", tangent_program, residual, active,
                    {s: f"seed_{i}" for i, s in enumerate(active)})
    jacobian = timed("sparse Jacobian", sparse_jacobian, tangent, dae.y, dae.yp)
    numba = timed("emit residual and Jacobian", numba_residual, dae, residual, jacobian)
    step("outputs and CasADi module")
    wait = time.perf_counter()
    second = side.result()
    report.timings["outputs and CasADi module (waited for)"] = time.perf_counter() - wait
    report.timings.update(second["timings"])
    step("write")
    tic = time.perf_counter()
    n = len(dae.y)
    rows = dependency_pattern(residual, active)
    pattern = [sorted({j % n for j in r}) for r in rows]
    columns = sorted({j for r in pattern for j in r})
    report.counts = {
        "states": n, "parameters": len(dae.p), "inputs": len(dae.inputs), "outputs": len(dae.output_units),
        "residual_operations": residual.operation_count,
        "residual_assignments": len(residual.assignments),
        "jacobian_columns": len(columns),
        "jacobian_nonzeros": sum(len(r) for r in pattern),
        "tangent_terms": sum(len(t) for _, t in tangent.steps) + sum(len(r) for r in tangent.results),
        "jacobian_terms": sum(len(t) for _, t in jacobian.steps) + sum(len(t) for _, _, t in jacobian.entries),
        "output_operations": second["operations"],
    }
    texts = {
        "numba_model.py": numba_module(dae, head, numba, second["numba"]),
        "casadi_model.py": second["casadi"],
        "manifest.json": json.dumps(manifest(dae, digest, pattern, report.counts), indent=1) + "\n",
    }
    out_dir = out_root / model
    out_dir.mkdir(parents=True, exist_ok=True)
    for name, text in texts.items():
        tmp = out_dir / f".{name}.tmp"
        tmp.write_text(text)
        os.replace(tmp, out_dir / name)
        report.sizes[name] = len(text.encode())
    init = out_dir / "__init__.py"
    init_text = f"{head}\n\"\"\"Generated model {model!r}: {DESCRIPTIONS[model]}.\"\"\"\n"
    if not init.exists() or init.read_text() != init_text:
        init.write_text(init_text)
    report.timings["write"] = time.perf_counter() - tic
    return report


def write_registry(out_root: Path) -> None:
    """generated/__init__.py: the list of generated models."""
    text = (f"{MARKER} registry\n"
            "# GENERATED FILE - do not edit; written by `dualsteer derive`.\n"
            '"""Generated models (see derive/models.py); loaded by dualsteer.runtime.model."""\n'
            f"MODELS = {tuple(MODELS)!r}\n"
            f"FAMILIES = {FAMILIES!r}\n"
            f"DESCRIPTIONS = {DESCRIPTIONS!r}\n")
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
            first = path.open().readline()
            if f"source-hash={digest}" not in first and not (name == "manifest.json"):
                problems.append(f"{path}: made from other sources (expected hash {digest})")
            if name == "manifest.json" and json.loads(path.read_text()).get("source_hash") != digest:
                problems.append(f"{path}: made from other sources (expected hash {digest})")
    return problems

