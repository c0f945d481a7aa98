"""Compiled C of the CasADi functions that IDAS calls, cached per model.

CasADi's integrator takes the DAE as a ``Function``; when that function is an
``external`` loaded from a shared library, CasADi looks every function it
derives from the DAE up *by name* in the same library before deriving it
itself (``External::factory``, ``External::get_forward``; read in CasADi
3.8's source and checked by tests/test_casadi_c.py).  So a library holds,
for the semi-explicit DAE ``dae(t, x, z, p, u) -> (ode, alg)`` of
:mod:`dualsteer.runtime.solvers.semi_explicit`:

* ``dae`` (the oracle: a thin wrapper around ``daeF``),
* ``daeF`` (the residual IDAS evaluates at every Newton iteration),
* ``jacF`` (d(ode, alg)/d(x, z), exact and sparse, for the iteration matrix),

the *sensitivity* libraries (built on first use of sensitivities, one per set
of parameters differentiated, see :mod:`dualsteer.runtime.solvers.casadi_fwd`) also

* ``fwd1_daeF``: the forward derivative that IDAS's sensitivity equations call
  once per direction at every residual evaluation: daeF's Jacobian (and the
  set's parameter columns), evaluated once per step (or point) and kept for the
  other directions and iterates, times the seed (seeds in t, u or on other
  parameters go through CasADi's AD, ``fwd1_daeF_ad``); CasADi's own repeats
  its AD of ``daeF`` for every direction, 3 x the cost at ten directions,
* ``daeF`` and ``jacF`` as wrappers of the object's ``daeF_raw`` and
  ``jacF_raw``: at the first point of a step ``daeF`` evaluates ``daeF_jacF``
  (both, sharing their common subexpressions) and keeps the Jacobian, and
  ``jacF`` at a kept point copies it (IDAS's iteration matrix is evaluated at
  the step's prediction too),
* ``outputs``, ``fwd1_outputs``, ``states`` and ``ds_points`` (output channels,
  their forward derivative, y and y' from (x, z); all output times and
  directions in one call) for the output sensitivities;

linked from one object file per model (everything but the set's parameter
columns, compiled once) and a small one per set (compiled in about a second;
the newest :data:`SETS_KEPT` are kept), and the *exact* library (built only
when the sensitivity corrector needs the exact Newton matrix of the augmented
system, see :mod:`dualsteer.runtime.solvers.idas_call`) ``fwd1_daeF``, ``jtimesF`` and
``fwd1_jtimesF`` (Jacobian-times-vector and its forward derivative: second
derivatives, the slowest to compile).

It is generated with CasADi's ``CodeGenerator`` and compiled with the system C
compiler once per model, CasADi version and source hash of the generated
module, into ``generated/<model>/__pycache__`` next to numba's cache (the
file name carries the hash, so a stale library is never loaded; a changed
model or CasADi builds a new one).  A freshly compiled or loaded library is
checked against the SX functions at one random point before use.  Where no C
compiler works, :func:`dae_function` returns the SX function (CasADi's virtual
machine) and says so once on stderr.
"""
from __future__ import annotations

import fcntl
import hashlib
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from functools import cache
from importlib import resources
from pathlib import Path

import numpy as np

from dualsteer import generated

from ..interrupt import raise_if_pending
from ..model import Model

CFLAGS = ("-O1", "-fno-semantic-interposition", "-fPIC", "-shared")
OBJECT_CFLAGS = ("-O1", "-fno-semantic-interposition", "-fPIC", "-c")
SET_CFLAGS = ("-O2", "-fno-semantic-interposition", "-fPIC", "-c")     # small: the set's columns and fwd1_daeF
LINK_FLAGS = ("-shared", "-Wl,-Bsymbolic")
LAYOUT = "dae-v4"          # bump when the set or signature of the compiled functions changes
KINDS = {"plain": ("dae", "daeF", "jacF"),
         "exact": ("dae", "daeF", "jacF", "fwd1_daeF", "jtimesF", "fwd1_jtimesF")}
SETS_KEPT = 16             # sensitivity libraries kept per model (one per set of parameters)
_NOTICED: set[str] = set()
_LOADED: dict[str, object] = {}


def compiler() -> str | None:
    """The C compiler (``$CC``, else cc, gcc, clang on the PATH), or None."""
    for name in filter(None, (os.environ.get("CC"), "cc", "gcc", "clang")):
        path = shutil.which(name)
        if path:
            return path
    return None


def _cache_dir(model: Model) -> Path:
    folder = Path(str(resources.files(f"{generated.__name__}.{model.name}"))) / "__pycache__"
    return folder


def library_key(model: Model) -> str:
    """Hash of everything the compiled library depends on (once per process)."""
    return _library_key(model.name)


@cache
def _library_key(name: str) -> str:
    model = Model.load(name)
    import casadi as ca
    source = resources.files(f"{generated.__name__}.{model.name}").joinpath("casadi_model.py").read_bytes()
    me = b"".join(Path(__file__).with_name(f).read_bytes() for f in ("semi_explicit.py", "casadi_fwd.py",
                                                                      "casadi_points.py"))
    text = b"|".join([source, me, LAYOUT.encode(), ca.__version__.encode(),
                      " ".join(CFLAGS + OBJECT_CFLAGS + SET_CFLAGS + LINK_FLAGS).encode(),
                      (compiler() or "").encode(), sysconfig.get_platform().encode()])
    return hashlib.sha256(text).hexdigest()[:16]


def library_path(model: Model, kind: str = "plain") -> Path:
    return _cache_dir(model) / f"casadi_{model.name}_{kind}_{library_key(model)}.so"


def _notice(model: Model, why: str) -> None:
    if model.name not in _NOTICED:
        _NOTICED.add(model.name)
        print(f"dualsteer: notice: {why}; CasADi runs model {model.name} on its virtual machine (slower)",
              file=sys.stderr)


def _compile(cc: str, args: list[str]) -> None:
    done = subprocess.run([cc, *args], capture_output=True, text=True)
    if done.returncode != 0:
        raise OSError(done.stderr.strip().splitlines()[-1] if done.stderr.strip() else f"{cc} failed")


def _generate(functions: list, folder: str, name: str, extra: str = "") -> Path:
    """C source of CasADi ``functions`` (and ``extra`` C appended) as folder/name.c."""
    import casadi as ca

    gen = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    for f in functions:
        gen.add(f)
    gen.generate(folder + os.sep)
    source = Path(folder) / f"{name}.c"
    if extra:
        with open(source, "a") as out:
            out.write(extra)
    return source


def _locked_build(path: Path, make, pattern: str | None = None, keep: int = 1) -> Path:
    """Run ``make(tmp_dir) -> file`` and move the file to ``path`` atomically,
    under a lock so that parallel processes build once; then remove the files
    matching ``pattern`` (the stale ones: other hashes) beyond the ``keep``
    newest."""
    path.parent.mkdir(parents=True, exist_ok=True)
    lock_path = path.with_suffix(".lock")
    with open(lock_path, "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            if path.exists():
                return path
            with tempfile.TemporaryDirectory(prefix="dualsteer-c-") as tmp:
                built = make(tmp)
                partial = path.with_name(f".{path.name}.{os.getpid()}")
                shutil.copyfile(built, partial)
                os.replace(partial, path)
            if pattern:
                others = sorted((f for f in path.parent.glob(pattern) if f != path),
                                key=lambda f: f.stat().st_mtime, reverse=True)
                for old in others[keep - 1:]:
                    old.unlink(missing_ok=True)
                    old.with_suffix(".lock").unlink(missing_ok=True)
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
    return path


def build_library(model: Model, functions: list, path: Path, cc: str, kind: str = "plain") -> Path:
    """Generate C for ``functions`` (CasADi Functions) and compile it to ``path``
    (atomically: a temporary file renamed into place, under a lock so that
    parallel processes compile once)."""
    def make(tmp):
        name = f"casadi_{model.name}"
        source = _generate(functions, tmp, name)
        so = Path(tmp) / f"{name}.so"
        _compile(cc, [*CFLAGS, str(source), "-o", str(so), "-lm"])
        return so

    return _locked_build(path, make, f"casadi_{model.name}_{kind}_*.so")


def object_path(model: Model, kind: str = "sensitivity") -> Path:
    return _cache_dir(model) / f"casadi_{model.name}_{kind}_{library_key(model)}.o"


def build_object(model: Model, functions: list, path: Path, cc: str, kind: str = "sensitivity",
                 extra: str = "") -> Path:
    """Like :func:`build_library`, an object file to link libraries from (``extra``: C appended)."""
    def make(tmp):
        name = f"casadi_{model.name}"
        source = _generate(functions, tmp, name, extra)
        obj = Path(tmp) / f"{name}.o"
        _compile(cc, [*OBJECT_CFLAGS, str(source), "-o", str(obj)])
        return obj

    return _locked_build(path, make, f"casadi_{model.name}_{kind}_*.o")


def _agrees(ext, ref, rng, args=None) -> bool:
    """The compiled function gives the SX function's numbers at a random point (or at ``args``)."""
    if args is None:
        args = [rng.uniform(0.2, 1.2, ref.size_in(i)) for i in range(ref.n_in())]
    a = [np.asarray(v) for v in ext.call(list(args))]
    b = [np.asarray(v) for v in ref.call(list(args))]
    return all(x.shape == y.shape and np.allclose(x, y, rtol=1e-9, atol=1e-9, equal_nan=True)
               for x, y in zip(a, b))


def _forward_agrees(ext, ref, selected, rng) -> bool:
    """The set's fwd1_daeF gives CasADi's numbers: seeds on the set's parameters
    (the Jacobian path, twice at the same point: the kept Jacobian), on every
    input (the AD path too), and at a second point."""
    ok = True
    for _point in range(2):
        nominal = [rng.uniform(0.2, 1.2, ref.size_in(i)) for i in range(7)]
        on_set = [np.zeros(ref.size1_in(i)) for i in range(7, 12)]
        on_set[1] = rng.normal(size=ref.size1_in(8))
        on_set[2] = rng.normal(size=ref.size1_in(9))
        on_set[3][list(selected)] = rng.normal(size=len(selected))
        every = [rng.normal(size=ref.size1_in(i)) for i in range(7, 12)]
        for seeds in (on_set, on_set, every):
            ok = ok and _agrees(ext, ref, rng, nominal + seeds)
    return ok


def _compiler_or_notice(model: Model, compiled: bool | None) -> str | None:
    if compiled is None:
        compiled = os.environ.get("DUALSTEER_CASADI", "c").lower() != "vm"
    if not compiled:
        return None
    cc = compiler()
    if cc is None:
        _notice(model, "no C compiler found (set CC, or install cc/gcc)")
    return cc


def dae_function(model: Model, functions: dict, compiled: bool | None = None, kind: str = "plain",
                 selected=None):
    """The DAE oracle for IDAS: an ``external`` from the compiled library, or the
    SX function ``functions["dae_sx"]`` (``compiled=False``, or no C compiler).

    ``functions``: name -> CasADi Function, the definitions of ``dae`` (MX
    wrapper of ``daeF``), ``dae_sx`` (the same in SX), ``daeF``, ``jacF`` and
    ``fwd1_daeF``, ``fwd1_daeF_ad``, ``jtimesF``, ``fwd1_jtimesF``, ``outputs``,
    ``fwd1_outputs``, ``states``; ``kind``: which library (``"plain"``,
    ``"sensitivity"`` with ``selected``, the indices of the parameters
    differentiated, or ``"exact"``).  ``compiled=None`` means: compiled if a C
    compiler exists (``DUALSTEER_CASADI=vm`` in the environment forces the
    virtual machine)."""
    if kind == "sensitivity":
        lib = sensitivity_functions(model, functions, selected, compiled)
        return (lib["dae"], True) if lib else (functions["dae_sx"], False)
    import casadi as ca

    cc = _compiler_or_notice(model, compiled)
    if cc is None:
        return functions["dae_sx"], False
    path = library_path(model, _kind(kind, functions))
    key = str(path)
    if key in _LOADED:
        return _LOADED[key], True
    try:
        if not path.exists():
            what = {"plain": "", "exact": " with second derivatives"}[kind]
            print(f"compiling the CasADi C code of model {model.name}{what} (first use only, about a "
                  f"minute) ...", file=sys.stderr)
            build_library(model, [functions[n] for n in KINDS[kind]], path, cc, _kind(kind, functions))
        ext = ca.external("dae", str(path))
        rng = np.random.default_rng(0)
        if not all(_agrees(ca.external(n, str(path)), functions[n], rng) for n in ("daeF", "jacF")):
            path.unlink(missing_ok=True)
            raise OSError(f"compiled library {path.name} disagrees with the SX functions (removed)")
    except (OSError, RuntimeError) as exc:
        raise_if_pending()                      # a Ctrl-C while building or loading is no build failure
        _notice(model, f"compiling the CasADi functions failed ({str(exc).strip().splitlines()[-1]})")
        return functions["dae_sx"], False
    _LOADED[key] = ext
    return ext, True


SENSITIVITY_FUNCTIONS = ("dae", "outputs", "fwd1_outputs", "states")


def _points_agree(path: Path, functions: dict, rng) -> bool:
    """ds_points (outputs, y and y', output sensitivities at many points) gives the SX functions' numbers."""
    from . import casadi_points

    o, f1, st = functions["outputs"], functions["fwd1_outputs"], functions["states"]
    n, k = 3, 2
    args = [rng.uniform(0.2, 1.2, (o.size1_in(i), n)) for i in range(5)]
    args[3] = args[3][:, :1]
    seeds = [rng.normal(size=(o.size1_in(i), n * k)) for i in (1, 2)] + [rng.normal(size=(o.size1_in(3), k))]
    out, dout, y, yp = casadi_points.points(path, o.size1_out(0), st.size1_out(0), *args, *seeds, k=k)
    ok = True
    for j in range(n):
        at = [a[:, min(j, a.shape[1] - 1)] for a in args]
        ok = ok and np.allclose(out[:, j], np.asarray(o(*at)).ravel(), rtol=1e-9, atol=1e-9)
        ys = [np.asarray(v).ravel() for v in st(*at)]
        ok = ok and np.allclose(y[:, j], ys[0], rtol=1e-9, atol=1e-9) and np.allclose(yp[:, j], ys[1], rtol=1e-9,
                                                                                      atol=1e-9)
        for d in range(k):
            ref = f1(*at, out[:, j], 0, seeds[0][:, j * k + d], seeds[1][:, j * k + d], seeds[2][:, d],
                     np.zeros(o.size1_in(4)))
            ok = ok and np.allclose(dout[:, j * k + d], np.asarray(ref).ravel(), rtol=1e-9, atol=1e-9)
    return bool(ok)


def _kind(kind: str, functions: dict | None) -> str:
    """The kind in library names, with the layout of the DAE's variables unless natural."""
    layout = (functions or {}).get("layout", "natural")
    return kind if layout == "natural" else f"{kind}-{layout}"


def sensitivity_library_path(model: Model, selected, functions: dict | None = None) -> Path:
    digest = hashlib.sha256(",".join(str(int(i)) for i in selected).encode()).hexdigest()[:12]
    kind = _kind("sensitivity", functions)
    return _cache_dir(model) / f"casadi_{model.name}_{kind}_{library_key(model)}_{digest}.so"


def build_sensitivity_library(model: Model, functions: dict, selected, path: Path, cc: str) -> Path:
    """The sensitivity library of the parameters ``selected``: the model's object
    file (built once) linked with the set's C (its parameter columns and the
    forward derivative of :mod:`dualsteer.runtime.solvers.casadi_fwd`)."""
    from . import casadi_fwd, casadi_points

    kind = _kind("sensitivity", functions)
    obj = object_path(model, kind)
    if not obj.exists():
        print(f"compiling the CasADi C code of model {model.name} with sensitivities (first use only, "
              "about a minute) ...", file=sys.stderr)
        build_object(model, casadi_fwd.object_functions(functions), obj, cc, kind,
                     extra=casadi_points.points_source(functions["outputs"], functions["fwd1_outputs"],
                                                    functions["states"]))
    jac_sel = casadi_fwd.selected_jacobian(functions["daeF"], selected)
    extra = casadi_fwd.forward_source(functions["daeF"], functions["jacF"], functions["fwd1_daeF_ad"], jac_sel,
                                      selected)

    def make(tmp):
        name = f"casadi_{model.name}_set"
        source = _generate([jac_sel], tmp, name, extra)
        set_obj = Path(tmp) / f"{name}.o"
        _compile(cc, [*SET_CFLAGS, str(source), "-o", str(set_obj)])
        so = Path(tmp) / f"{name}.so"
        _compile(cc, [*LINK_FLAGS, str(obj), str(set_obj), "-o", str(so), "-lm"])
        return so

    built = _locked_build(path, make, f"casadi_{model.name}_{kind}_{library_key(model)}_*.so", keep=SETS_KEPT)
    for old in path.parent.glob(f"casadi_{model.name}_{kind}_*"):
        if library_key(model) not in old.name:          # another model source, CasADi or layout
            old.unlink(missing_ok=True)
    return built


def sensitivity_functions(model: Model, functions: dict, selected, compiled: bool | None = None) -> dict | None:
    """The compiled functions of sensitivities to the parameters ``selected``
    (indices into p): name -> ``external`` for :data:`SENSITIVITY_FUNCTIONS`
    (the oracle ``dae`` finds ``daeF``, ``jacF`` and the fast ``fwd1_daeF`` in
    the same library) and ``"path"``: the library (for
    :func:`dualsteer.runtime.solvers.casadi_points.points`); None where the virtual
    machine runs instead (no C compiler, ``compiled=False``, a failed build;
    said once)."""
    import casadi as ca

    selected = tuple(sorted(int(i) for i in selected))
    cc = _compiler_or_notice(model, compiled)
    if cc is None:
        return None
    path = sensitivity_library_path(model, selected, functions)
    key = str(path)
    if key in _LOADED:
        return _LOADED[key]
    try:
        if not path.exists():
            build_sensitivity_library(model, functions, selected, path, cc)
        lib = {n: ca.external(n, str(path)) for n in SENSITIVITY_FUNCTIONS}
        rng = np.random.default_rng(0)
        ok = all(_agrees(ca.external(n, str(path)), functions[n], rng)
                 for n in ("daeF", "jacF", "outputs", "fwd1_outputs", "states"))
        ok = ok and _forward_agrees(ca.external("fwd1_daeF", str(path)), functions["fwd1_daeF"], selected, rng)
        if not (ok and _points_agree(path, functions, rng)):
            path.unlink(missing_ok=True)
            raise OSError(f"compiled library {path.name} disagrees with the SX functions (removed)")
    except (OSError, RuntimeError) as exc:
        raise_if_pending()                      # a Ctrl-C while building or loading is no build failure
        _notice(model, f"compiling the CasADi functions failed ({str(exc).strip().splitlines()[-1]})")
        return None
    lib["path"] = path
    _LOADED[key] = lib
    return lib
