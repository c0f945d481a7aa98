"""Measurements that need a fresh interpreter (cold caches, clean imports):
``python -m bench.worker NAME [ARGS]`` prints one JSON line."""
from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

PRINT_BUDGET = 30.0      # [s] printing the un-CSE'd residual stops here (the rest extrapolated)


def derive(model: str = "tractor", cache: str = "") -> dict:
    """`dualsteer derive --model MODEL` into a temporary folder, per stage, with the
    mechanics cache in folder ``cache`` (default: a new, empty one: the full derivation)."""
    tic = time.perf_counter()
    from dualsteer.derive import generate
    from dualsteer.derive.mechanics_cache import MechanicsCache
    with tempfile.TemporaryDirectory() as out, tempfile.TemporaryDirectory() as empty:
        report = generate.derive_model(model, Path(out), cache=MechanicsCache(cache or empty))
    return {"wall": time.perf_counter() - tic, "timings": report.timings, "counts": report.counts,
            "sizes": report.sizes, "mechanics": report.mechanics}


def derive_naive(model: str = "tractor") -> dict:
    """The baseline: the same equations without CSE.  Definitions substituted
    into the residual (the expression tree a plain derivation prints), its
    size, and the time to print it as Python (what lambdify without cse does)."""
    import sympy as sm
    from dualsteer.derive.formulation import formulate
    from dualsteer.derive.models import MODELS

    from .common import flat_residual
    tic = time.perf_counter()
    dae = formulate(MODELS[model].build())
    t_formulate = time.perf_counter() - tic
    tic = time.perf_counter()
    flat = flat_residual(dae)
    t_subs = time.perf_counter() - tic
    tic = time.perf_counter()
    ops = int(sum(sm.count_ops(r) for r in flat))
    t_count = time.perf_counter() - tic
    from sympy.printing.pycode import PythonCodePrinter
    printer = PythonCodePrinter({"strict": False})
    tic = time.perf_counter()
    printed, size = 0, 0
    for r in flat:                       # stop after PRINT_BUDGET s and extrapolate
        size += len(printer.doprint(r))
        printed += 1
        if time.perf_counter() - tic > PRINT_BUDGET:
            break
    t_print = time.perf_counter() - tic
    scale = len(flat) / printed
    return {"wall": t_formulate + t_subs + t_print * scale, "formulate": t_formulate, "substitute": t_subs,
            "print": t_print * scale, "print_extrapolated": printed < len(flat), "rows_printed": printed,
            "rows": len(flat), "count_time": t_count, "tree_operations": ops,
            "printed_bytes": int(size * scale)}

def numba_import(model: str = "tractor") -> dict:
    """Loading the generated numba module the way the runtime does
    (``Model.numba()``; NUMBA_CACHE_DIR set by the caller: an empty folder gives
    the cold compile, a filled one the cache-warm start)."""
    tic = time.perf_counter()
    import numba  # noqa: F401
    t_numba = time.perf_counter() - tic
    from dualsteer.runtime.model import Model
    tic = time.perf_counter()
    Model.load(model).numba()
    t_module = time.perf_counter() - tic
    return {"wall": t_numba + t_module, "import_numba": t_numba, "module": t_module}


def casadi_build(model: str = "tractor") -> dict:
    """CasADi: import of the generated module and construction of the residual
    Function and its Jacobian Function."""
    tic = time.perf_counter()
    import casadi  # noqa: F401
    t_import = time.perf_counter() - tic
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.solvers import CasadiBackend
    tic = time.perf_counter()
    CasadiBackend(Model.load(model))
    construct = time.perf_counter() - tic
    return {"wall": t_import + construct, "import_casadi": t_import, "construct": construct}


def casadi_c(model: str, folder: str) -> dict:
    """CasADi C code generation of residual and iteration matrix, gcc -O1."""
    import subprocess

    import casadi as ca
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.solvers import CasadiBackend
    be = CasadiBackend(Model.load(model))
    folder = Path(folder)
    tic = time.perf_counter()
    gen = ca.CodeGenerator(f"{model}_c.c")
    gen.add(be.functions["residual"])
    gen.add(be.functions["iteration_matrix"])
    gen.generate(str(folder) + "/")
    t_gen = time.perf_counter() - tic
    src = folder / f"{model}_c.c"
    lib = folder / f"{model}_c.so"
    tic = time.perf_counter()
    subprocess.run(["gcc", "-O1", "-shared", "-fPIC", str(src), "-o", str(lib), "-lm"], check=True)
    t_cc = time.perf_counter() - tic
    return {"wall": t_gen + t_cc, "generate": t_gen, "compile": t_cc, "c_bytes": src.stat().st_size,
            "library": str(lib)}


def chain(units: str) -> dict:
    """Derive a chain of ``units`` articulated units (derive/chain.py) through
    CSE, the forward-mode Jacobian and both emitters; then the CasADi residual's
    evaluation time."""
    import importlib.util

    import numpy as np
    from dualsteer.derive.chain import build_chain
    from dualsteer.derive.emit.casadi_module import casadi_source
    from dualsteer.derive.emit.numba_module import numba_source
    from dualsteer.derive.emit.program import cse_program, sparse_jacobian, tangent_program
    from dualsteer.derive.formulation import formulate
    t0 = time.perf_counter()
    asm = build_chain({"units": int(units)})
    t1 = time.perf_counter()
    dae = formulate(asm)
    t2 = time.perf_counter()
    residual = cse_program(dae.residual, dae.definitions)
    t3 = time.perf_counter()
    active = dae.y + dae.yp
    tangent = tangent_program(residual, active, {s: f"seed_{i}" for i, s in enumerate(active)})
    outputs = cse_program(list(dae.outputs.values()), dae.definitions)
    t4 = time.perf_counter()
    jacobian = sparse_jacobian(tangent, dae.y, dae.yp)
    head = "# benchmark chain model"
    numba_text = numba_source(dae, head, residual, jacobian, outputs)
    casadi_text = casadi_source(dae, head, residual, outputs)
    t5 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "chain_casadi.py"
        path.write_text(casadi_text)
        spec = importlib.util.spec_from_file_location("chain_casadi", path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        f = mod.build()["residual"]
    n = len(dae.y)
    rng = np.random.default_rng(0)
    args = (0.1, rng.normal(0, 0.1, n), rng.normal(0, 0.1, n), np.ones(len(dae.p)), np.zeros(len(dae.inputs)))
    f(*args)
    reps = 200
    tic = time.perf_counter()
    for _ in range(reps):
        f(*args)
    t_eval = (time.perf_counter() - tic) / reps
    return {"units": int(units), "bodies": len(asm.bodies) if hasattr(asm, "bodies") else None,
            "states": n, "parameters": len(dae.p), "build": t1 - t0, "kane_and_dae": t2 - t1,
            "cse": t3 - t2, "jacobian_and_outputs": t4 - t3, "emit": t5 - t4, "wall": t5 - t0,
            "residual_operations": residual.operation_count, "numba_bytes": len(numba_text),
            "casadi_residual_eval": t_eval}


def main(argv) -> int:
    result = globals()[argv[0]](*argv[1:])
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
