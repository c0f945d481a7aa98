"""Mechanics part + circuit part = the model: the composed residual, outputs and
iteration matrix equal those of the whole assembly formulated at once (sympy,
lambdified) and central differences, also for a circuit with more states,
its own definitions and one that reads a definition of the mechanics."""
import importlib.util

import numpy as np
import pytest
import sympy as sm
import sympy.physics.mechanics as me
from dualsteer.derive import toy
from dualsteer.derive.assembly import StateEquation
from dualsteer.derive.builder import StagedBuilder
from dualsteer.derive.formulation import formulate
from dualsteer.derive.generate import derive_model
from dualsteer.derive.mechanics_cache import MechanicsCache
from dualsteer.derive.models import ModelSpec
from helpers import smooth_namespace

OPTIONS = {"circuit": "simple"}


def mechanics_with_a_definition(options=None):
    asm = toy.toy_mechanics(options)
    gain = asm.params.scalar("test.gain", "1", "gain of the test definition")
    asm.define("arm_sine", gain * sm.sin(me.dynamicsymbols("theta")))
    return asm


def circuit_with_more(asm):
    """The toy's circuit, plus a state, a definition of its own that reads one of
    the mechanics, a share in the cylinder force, an output and stored energy."""
    toy.connect_circuit(asm)
    t = me.dynamicsymbols._t
    arm = sm.Symbol("def_arm_sine", real=True)
    x = me.dynamicsymbols("test_x")
    k = asm.params.scalar("test.k", "1", "gain of the test state")
    lagged = asm.define("lagged", x**2 + arm * me.dynamicsymbols("P1_stroke"))
    asm.add_state(StateEquation(x, x.diff(t) - k * (arm - x) - lagged / 10, "1", "test state", atol=1e-6))
    asm.cylinder_forces = {n: f + k * lagged for n, f in asm.cylinder_forces.items()}
    asm.add_output("test_output", x * arm, "1")
    asm.potential_energy.append(k * x**2)


def _module(path):
    spec = importlib.util.spec_from_file_location(path.stem + "_under_test", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def derived(tmp_path_factory):
    folder = tmp_path_factory.mktemp("compose")
    builder = StagedBuilder(mechanics_with_a_definition, circuit_with_more)
    spec = ModelSpec("toy_more", builder, OPTIONS, "toy", "the toy with a larger circuit (test)", "toy.toml",
                     "toy_sensors.toml")
    cache = MechanicsCache(folder / "cache")
    cold = derive_model(spec, folder / "cold", parallel=False, cache=cache)
    warm = derive_model(spec, folder / "warm", cache=cache)
    assert (cold.mechanics, warm.mechanics) == ("miss", "hit")
    for name in ("numba_model.py", "casadi_model.py", "manifest.json"):
        assert (folder / "cold" / "toy_more" / name).read_bytes() == (folder / "warm" / "toy_more" / name).read_bytes()
    return folder / "warm" / "toy_more", formulate(builder(OPTIONS))


def test_the_composed_model_has_the_whole_models_layout(derived):
    out, dae = derived
    mod = _module(out / "numba_model.py")
    assert list(mod.STATE_NAMES) == [s.name for s in dae.states]
    assert list(mod.PARAMETER_NAMES) == [i.name for i in dae.parameter_infos]
    assert list(mod.INPUT_NAMES) == [s.name for s in dae.inputs]
    assert list(mod.OUTPUT_NAMES) == list(dae.output_units)
    assert "test_x" in mod.STATE_NAMES and "def_lagged" in (out / "numba_model.py").read_text()


def _points(dae, rng, count=4):
    n = len(dae.y)
    for _ in range(count):
        yield (0.3, rng.normal(0, 0.3, n), rng.normal(0, 0.3, n), rng.uniform(0.5, 2.0, len(dae.p)),
               rng.uniform(-1, 1, len(dae.inputs)))


def _reference(dae):
    modules = [smooth_namespace(), "math"]
    base = [dae.t] + dae.y + dae.yp + dae.p + dae.inputs
    defs = []
    for _s, e in dae.definitions:
        defs.append(sm.lambdify(base + [d for d, _ in dae.definitions[:len(defs)]], e, modules))
    args = base + [d for d, _ in dae.definitions]
    res = sm.lambdify(args, list(dae.residual), modules, cse=True)
    out = sm.lambdify(args, list(dae.outputs.values()), modules, cse=True)

    def values(t, y, yp, p, u):
        v = [t, *y, *yp, *p, *u]
        for f in defs:
            v.append(f(*v))
        return v
    return (lambda *a: np.array(res(*values(*a)), dtype=float)), (lambda *a: np.array(out(*values(*a)), dtype=float))


def test_composed_residual_outputs_and_jacobian_equal_the_whole_formulation(derived):
    out, dae = derived
    mod = _module(out / "numba_model.py")
    residual, outputs = _reference(dae)
    n = len(dae.y)
    for t, y, yp, p, u in _points(dae, np.random.default_rng(5)):
        r = np.empty(n)
        mod._residual(t, y, yp, p, u, r)
        np.testing.assert_allclose(r, residual(t, y, yp, p, u), rtol=1e-11, atol=1e-10 * np.abs(r).max())
        o = np.empty(len(dae.output_units))
        mod._outputs(t, y, yp, p, u, o)
        ref = outputs(t, y, yp, p, u)
        np.testing.assert_allclose(o, ref, rtol=1e-11, atol=1e-10 * np.abs(ref).max())
        c = 17.0
        flat, slots, k = np.zeros(n * n), np.empty(mod.N_SLOTS), 1
        while hasattr(mod, f"_iteration_matrix_{k}"):
            getattr(mod, f"_iteration_matrix_{k}")(t, y, yp, p, u, c, flat, slots)
            k += 1
        J = flat.reshape(n, n)
        h = 1e-6
        fd = np.empty((n, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = h
            fd[:, j] = (residual(t, y + e, yp + c * e, p, u) - residual(t, y - e, yp - c * e, p, u)) / (2 * h)
        scale = np.abs(J).max(axis=1, keepdims=True) + 1e-300
        assert np.all(np.abs(J - fd) <= 1e-5 * scale), np.abs(J - fd).max()


def test_composed_casadi_module_agrees(derived):
    out, dae = derived
    ca_mod = _module(out / "casadi_model.py")
    functions = ca_mod.build()
    residual, outputs = _reference(dae)
    mod = _module(out / "numba_model.py")
    n = len(dae.y)
    for t, y, yp, p, u in _points(dae, np.random.default_rng(6), count=2):
        r = np.array(functions["residual"](t, y, yp, p, u)).ravel()
        np.testing.assert_allclose(r, residual(t, y, yp, p, u), rtol=1e-10, atol=1e-10 * np.abs(r).max())
        o = np.array(functions["outputs"](t, y, yp, p, u)).ravel()
        ref = outputs(t, y, yp, p, u)
        np.testing.assert_allclose(o, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())
        flat, slots, k = np.zeros(n * n), np.empty(mod.N_SLOTS), 1
        while hasattr(mod, f"_iteration_matrix_{k}"):
            getattr(mod, f"_iteration_matrix_{k}")(t, y, yp, p, u, 3.0, flat, slots)
            k += 1
        Jc = np.array(functions["iteration_matrix"](t, y, yp, p, u, 3.0))
        np.testing.assert_allclose(flat.reshape(n, n), Jc, rtol=1e-9, atol=1e-9 * np.abs(Jc).max())


def test_a_circuit_may_not_change_the_mechanics(tmp_path):
    def circuit_with_a_spring(asm):
        toy.connect_circuit(asm)
        asm.add_load((asm.N, asm.N.z))         # a torque on a frame: mechanics, not a circuit

    def circuit_without_forces(asm):
        toy.connect_circuit(asm)
        asm.cylinder_forces = {}

    cache = MechanicsCache(tmp_path / "cache")
    for circuit, why in ((circuit_with_a_spring, "changed the mechanics"),
                         (circuit_without_forces, "must return the force of each cylinder")):
        spec = ModelSpec("toy_bad", StagedBuilder(toy.toy_mechanics, circuit), OPTIONS, "toy",
                         "a circuit that breaks the rules (test)")
        with pytest.raises(ValueError, match=why):
            derive_model(spec, tmp_path / "out", parallel=False, cache=cache)
