"""The emitted code: agrees with SymPy, between backends, with its own
Jacobian; deterministic; `derive --check` detects staleness."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sm
from dualsteer.derive import smooth
from dualsteer.derive.formulation import formulate
from dualsteer.derive.models import MODELS
from helpers import smooth_namespace

ROOT = Path(__file__).resolve().parent.parent


class LambdifiedDAE:
    """Direct sympy.lambdify of the derived expressions (definitions in order;
    the smooth switches evaluated from their Piecewise templates)."""

    def __init__(self, dae):
        self.dae = dae
        modules = [smooth_namespace(), "math"]
        base = [dae.t] + dae.y + dae.yp + dae.p + dae.inputs
        self.defs = []
        for s, e in dae.definitions:
            self.defs.append((s, sm.lambdify(base + [d for d, _ in self.defs], e, modules, cse=True)))
        args = base + [d for d, _ in self.defs]
        self.res = sm.lambdify(args, list(dae.residual), modules, cse=True)
        self.out = sm.lambdify(args, list(dae.outputs.values()), modules, cse=True)

    def args(self, t, y, yp, p, u):
        vals = [t, *y, *yp, *p, *u]
        for _, f in self.defs:
            vals.append(f(*vals))
        return vals

    def residual(self, *a):
        return np.array(self.res(*self.args(*a)), dtype=float)

    def outputs(self, *a):
        return np.array(self.out(*self.args(*a)), dtype=float)


def random_state(model, params, rng):
    y = rng.normal(0, 0.3, model.n)
    idx = model.state_index
    if "V1_z" in idx:        # around contact (a buried tractor has meaningless tyre loads)
        y[idx["V1_z"]] = rng.uniform(-2e-4, 1e-4)
        y[idx["V1_pitch"]] = rng.normal(0, 1e-4)
        y[idx["V1_roll"]] = rng.normal(0, 1e-4)
    for i in model.states_in("x"):
        if model.manifest["states"][i]["unit"] == "Pa":
            y[i] = rng.uniform(0, 1.8e7)
    yp = rng.normal(0, 0.3, model.n)
    u = rng.uniform(-1, 1, len(model.input_names))
    return 0.7, y, yp, params.vector(), u


@pytest.fixture(scope="module")
def toy_dae():
    return formulate(MODELS["toy"].build())


def test_kane_tree_equals_sympy_kanesmethod(toy_dae):
    """derive.kane forms M and f body by body; sympy's KanesMethod is the reference."""
    import sympy.physics.mechanics as me
    from dualsteer.derive import kane
    asm = MODELS["toy"].build()
    sysm = asm.system
    q, u = list(sysm.q), list(sysm.u)
    loads = list(sysm.loads) + [load for a in sysm.actuators for load in a.to_loads()]
    plain = {s: sm.Symbol(s.name, real=True) for s in q + u}
    M, f = kane.kane_tree(asm.N, sysm.bodies, loads, u, kane.qdot_map(list(sysm.kdes), q), plain)
    km = me.KanesMethod(asm.N, q_ind=q, u_ind=u, kd_eqs=list(sysm.kdes), forcelist=loads,
                        bodies=list(sysm.bodies))
    km.kanes_equations()
    M2, f2 = km.mass_matrix.xreplace(plain), km.forcing.xreplace(plain)
    rng = np.random.default_rng(3)
    syms = sorted(M.free_symbols | f.free_symbols | M2.free_symbols | f2.free_symbols, key=str)
    for _ in range(3):
        vals = {s: rng.uniform(-1, 1) for s in syms}
        def ev(m, vals=vals):
            return np.array(smooth.expand_smooth(m.xreplace(vals)).evalf(), dtype=float)
        assert np.allclose(ev(M), ev(M2), atol=1e-12)
        assert np.allclose(ev(f), ev(f2), atol=1e-12)


def test_toy_generated_equals_lambdify(toy_dae, toy, toy_params, toy_numba, rng):
    ref = LambdifiedDAE(toy_dae)
    for _ in range(5):
        a = random_state(toy, toy_params, rng)
        np.testing.assert_allclose(toy_numba.residual(*a), ref.residual(*a), rtol=1e-11, atol=1e-9)
        np.testing.assert_allclose(toy_numba.outputs(*a), ref.outputs(*a), rtol=1e-11, atol=1e-9)


@pytest.mark.slow
def test_tractor_generated_equals_lambdify(tractor, vega85, tractor_numba, tractor_dae):
    ref = LambdifiedDAE(tractor_dae)
    rng = np.random.default_rng(11)
    for _ in range(3):
        a = random_state(tractor, vega85, rng)
        r_gen, r_ref = tractor_numba.residual(*a), ref.residual(*a)
        np.testing.assert_allclose(r_gen, r_ref, rtol=1e-9, atol=1e-9 * np.abs(r_ref).max())
        o_gen, o_ref = tractor_numba.outputs(*a), ref.outputs(*a)
        np.testing.assert_allclose(o_gen, o_ref, rtol=1e-9, atol=1e-9 * np.abs(o_ref).max())


def _python_equals_jitted(model, mod, state, c=37.0):
    """The jitted functions give bit for bit what CPython gives running their
    plain-Python bodies (the module's own straight-line lowering, end to end)."""
    from dualsteer.runtime.solvers.backends import readonly
    t, *arrays = state
    args = [t] + [readonly(a) for a in arrays]
    for name, size in (("residual", model.n), ("outputs", len(model.output_names))):
        jitted, python = np.empty(size), np.empty(size)
        getattr(mod, name)(*args, jitted)
        getattr(mod, "_" + name)(*args, python)
        np.testing.assert_array_equal(jitted, python)
    J = np.empty((model.n, model.n))
    mod.iteration_matrix(*args, c, J)
    flat, slots, k = np.zeros(model.n ** 2), np.empty(mod.N_SLOTS), 1
    while hasattr(mod, f"_iteration_matrix_{k}"):
        getattr(mod, f"_iteration_matrix_{k}")(*args, c, flat, slots)
        k += 1
    np.testing.assert_array_equal(J.ravel(), flat)


def test_toy_jitted_code_equals_its_python(toy, toy_params, toy_numba, rng):
    for _ in range(3):
        _python_equals_jitted(toy, toy_numba.module, random_state(toy, toy_params, rng))


@pytest.mark.slow
def test_tractor_jitted_code_equals_its_python(tractor, vega85, tractor_numba, rng):
    _python_equals_jitted(tractor, tractor_numba.module, random_state(tractor, vega85, rng))


def _jacobian_checks(model, params, numba_be, casadi_be, rng, states=3):
    for _ in range(states):
        t, y, yp, p, u = random_state(model, params, rng)
        c = rng.uniform(1, 1e3)
        r = numba_be.residual(t, y, yp, p, u)
        np.testing.assert_allclose(r, casadi_be.residual(t, y, yp, p, u), rtol=1e-10,
                                   atol=1e-10 * np.abs(r).max())
        J = numba_be.iteration_matrix(t, y, yp, p, u, c)
        Jc = casadi_be.iteration_matrix(t, y, yp, p, u, c)
        np.testing.assert_allclose(J, Jc, rtol=1e-9, atol=1e-9 * np.abs(J).max())
        # central differences, step scaled per state
        h = 1e-8 * np.maximum(1.0, np.abs(y))   # small: the tyre contact bends over 1e-5 m
        Jfd = np.empty_like(J)
        noise = np.zeros_like(J)          # round-off of the difference quotient
        for j in range(model.n):
            e = np.zeros(model.n)
            e[j] = h[j]
            rp = numba_be.residual(t, y + e, yp + c * e, p, u)
            rm = numba_be.residual(t, y - e, yp - c * e, p, u)
            Jfd[:, j] = (rp - rm) / (2 * h[j])
            noise[:, j] = 1e-14 * (np.abs(rp) + np.abs(rm) + np.abs(r)) / h[j]
        scale = np.abs(J).max(axis=1, keepdims=True)
        # the smooth switches are only C1: across a kink of their second derivative
        # a difference quotient is good to ~1e-5 of the row's size
        assert np.all(np.abs(J - Jfd) <= 1e-4 * scale + noise)


def test_toy_backends_and_jacobian(toy, toy_params, toy_numba, rng):
    from dualsteer.runtime.solvers.backends import CasadiBackend
    _jacobian_checks(toy, toy_params, toy_numba, CasadiBackend(toy), rng, states=5)


@pytest.mark.slow
def test_tractor_backends_and_jacobian(tractor, vega85, tractor_numba, tractor_casadi, rng):
    _jacobian_checks(tractor, vega85, tractor_numba, tractor_casadi, rng)


def test_regeneration_is_deterministic(tmp_path):
    """Two derivations in two processes give byte-identical files, equal to the committed ones."""
    for out in ("a", "b"):
        subprocess.run([sys.executable, "-m", "dualsteer", "derive", "--model", "toy",
                        "--out", str(tmp_path / out)], cwd=ROOT, check=True, capture_output=True)
    for name in ("numba_model.py", "casadi_model.py", "manifest.json", "equations.json", "__init__.py"):
        a = (tmp_path / "a" / "toy" / name).read_bytes()
        assert a == (tmp_path / "b" / "toy" / name).read_bytes(), name
        assert a == (ROOT / "generated" / "toy" / name).read_bytes(), name


def test_derivation_in_one_process_gives_the_same_files(tmp_path):
    """derive forks the outputs and the CasADi module off to a child process; without
    the child (one process) the files are the same."""
    from dualsteer.derive.generate import derive_model
    derive_model("toy", tmp_path, parallel=False)
    for name in ("numba_model.py", "casadi_model.py", "manifest.json", "equations.json"):
        assert (tmp_path / "toy" / name).read_bytes() == (ROOT / "generated" / "toy" / name).read_bytes(), name


def test_generated_files_say_what_they_are():
    first = (ROOT / "generated" / "tractor" / "numba_model.py").read_text().splitlines()[:5]
    assert first[0].startswith("# dualsteer-generated model=tractor source-hash=")
    assert any("do not edit" in line for line in first)
    assert any("dualsteer derive" in line for line in first)
    doc = (ROOT / "generated" / "tractor" / "numba_model.py").read_text()
    assert "State order" in doc and "Parameter order" in doc and "Input order" in doc


def test_derive_check_passes_and_detects_stale(tmp_path):
    ok = subprocess.run([sys.executable, "-m", "dualsteer", "derive", "--check"], cwd=ROOT,
                        capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    stale = tmp_path / "generated"
    shutil.copytree(ROOT / "generated", stale, ignore=shutil.ignore_patterns("__pycache__"))
    f = stale / "toy" / "numba_model.py"
    text = f.read_text().replace("source-hash=", "source-hash=0", 1)
    f.write_text(text)
    bad = subprocess.run([sys.executable, "-m", "dualsteer", "derive", "--check", "--out", str(stale)],
                         cwd=ROOT, capture_output=True, text=True)
    assert bad.returncode == 1
    assert "toy" in bad.stderr and "stale" in bad.stderr

