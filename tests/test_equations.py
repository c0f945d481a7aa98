"""generated/<model>/equations.json (derive/equations.py) against independent numbers:
each law read back from the file and evaluated gives the generated code's own output
at a state; the sparsity pattern holds every non-zero of the evaluated iteration
matrix and of a finite-difference Jacobian of the residual; every parameter a law
names is one of the model's, with a unit; CSE shrinks the residual; derive --check
checks the file."""
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import sympy as sm
from dualsteer.derive import generate, smooth
from dualsteer.derive.equations import operation_count
from dualsteer.derive.models import MODELS
from dualsteer.runtime.files.params import load_parameters
from dualsteer.runtime.model import Model
from dualsteer.runtime.solvers.backends import NumbaBackend
from helpers import smooth_namespace

ROOT = Path(__file__).resolve().parent.parent
PARAMS = {"toy": "toy.toml", "tractor": "vega85.toml", "tractor_orbitrol": "vega85.toml"}


def _equations(name):
    return json.loads((ROOT / "generated" / name / "equations.json").read_text())


def _state(model, rng):
    """A state near a working point: the tractor on its tyres, pressures of a few MPa,
    pistons inside their strokes or a little past them (the end stops engaged)."""
    y = rng.normal(0, 0.05, model.n)
    idx = model.state_index
    if "V1_z" in idx:
        y[idx["V1_z"]] = rng.uniform(-2e-2, -1e-3)
    for i, s in enumerate(model.manifest["states"]):
        if s["unit"] == "Pa":
            y[i] = rng.uniform(0, 1.8e7)
    yp = rng.normal(0, 0.3, model.n)
    u = rng.uniform(-1, 1, len(model.input_names))
    return y, yp, u


def _law_function(law):
    names = [s["symbol"] for s in law["symbols"]]
    local = {n: sm.Symbol(n, real=True) for n in names}
    local.update(smooth.registered_functions())
    local.update({"Step": smooth.Step, "FloorMax": smooth.FloorMax})
    expr = sm.sympify(law["expression"], locals=local)
    assert {s.name for s in expr.free_symbols} <= set(names), law["quantity"]
    return sm.lambdify([local[n] for n in names], expr, [smooth_namespace(), "math"])


def _value(symbol, model, p, y, yp, u, outputs):
    kind = symbol["kind"]
    if kind == "parameter":
        assert model.parameter_names[symbol["position"]] == symbol["name"]
        return p[symbol["position"]]
    if kind == "state":
        return y[symbol["position"]]
    if kind == "rate":
        return yp[symbol["position"]]
    if kind == "input":
        return u[model.input_names.index(symbol["name"])]
    if kind == "definition" and symbol.get("output"):
        return outputs[symbol["output"]]
    return None


def _output_of(law, eq):
    """The output the law's value is: its quantity; for a flow Q_<element> (an element's only
    flow), Q_<element>_leakage (its leakage), Q_<element>_<target> (its only flow into that node)."""
    q = law["quantity"]
    if "[" not in q:
        return q
    element, kind = law["element"], law["kind"]
    flows = [x for x in eq["laws"] if x["element"] == element and "[" in x["quantity"]]
    target = q.split("->")[1].rstrip("]")
    if len(flows) == 1:
        return f"Q_{element}"
    if kind == "leakage flow" and sum(x["kind"] == kind for x in flows) == 1:
        return f"Q_{element}_leakage"
    if sum(x["quantity"].endswith(f"->{target}]") for x in flows) == 1:
        return f"Q_{element}_{target}"
    return None


@pytest.mark.parametrize("name", sorted(PARAMS))
def test_each_law_from_the_file_gives_the_generated_output(name, rng):
    model = Model.load(name)
    params = load_parameters(ROOT / "params" / PARAMS[name], model)
    backend = NumbaBackend(model)
    eq = _equations(name)
    p = params.vector()
    checked = set()
    for _ in range(3):
        y, yp, u = _state(model, rng)
        outputs = dict(zip(model.output_names, backend.outputs(0.3, y, yp, p, u)))
        for law in eq["laws"]:
            target = _output_of(law, eq)
            if target not in outputs:
                continue
            values = [_value(s, model, p, y, yp, u, outputs) for s in law["symbols"]]
            if any(v is None for v in values):
                continue
            got = float(_law_function(law)(*values))
            assert got == pytest.approx(outputs[target], rel=1e-9, abs=1e-9 * (1 + abs(got))), law["quantity"]
            checked.add(law["kind"])
    expected = {"end stops", "cylinder force", "relief flow", "check flow"}
    if name == "tractor_orbitrol":
        expected |= {"leakage flow", "valve flow"}          # the pump's leakage, the priority valve's
    assert expected <= checked, checked


def test_the_tyre_laws_from_the_file_give_the_generated_tyre_forces(tractor_dae, rng):
    """The tyre laws read definitions of the model (penetration, slip rates, contact):
    their values from derive's own definitions lambdified (independent of the file)."""
    model = Model.load("tractor")
    params = load_parameters(ROOT / "params" / "vega85.toml", model)
    backend = NumbaBackend(model)
    dae = tractor_dae
    assert [s.name for s in dae.y] == model.state_names
    assert [s.name for s in dae.p] == model.parameter_names and [s.name for s in dae.inputs] == model.input_names
    base = [dae.t] + dae.y + dae.yp + dae.p + dae.inputs
    functions = []
    for _, e in dae.definitions:
        functions.append(sm.lambdify(base + [d for d, _ in dae.definitions[:len(functions)]], e,
                                     [smooth_namespace(), "math"]))
    laws = [law for law in _equations("tractor")["laws"] if law["kind"].startswith("tyre")]
    assert len(laws) == 16                          # Fz, Fx, Fy, Mz of four wheels
    p = params.vector()
    n_mech, n_p = len(dae.y), len(dae.p)
    for _ in range(2):
        y, yp, u = _state(model, rng)
        outputs = dict(zip(model.output_names, backend.outputs(0.3, y, yp, p, u)))
        values = [0.3, *y[:n_mech], *yp[:n_mech], *p[:n_p], *u[:len(dae.inputs)]]
        definitions = {}
        for (s, _), f in zip(dae.definitions, functions):
            definitions[s.name] = f(*values)
            values.append(definitions[s.name])
        for law in laws:
            args = [definitions[s["name"]] if s["kind"] == "definition" else _value(s, model, p, y, yp, u, outputs)
                    for s in law["symbols"]]
            got = float(_law_function(law)(*args))
            assert got == pytest.approx(outputs[law["quantity"]], rel=1e-9, abs=1e-6), law["quantity"]


@pytest.mark.parametrize("name", ["toy", "tractor"])
def test_the_sparsity_holds_every_non_zero_of_the_iteration_matrix(name, rng):
    model = Model.load(name)
    params = load_parameters(ROOT / "params" / PARAMS[name], model)
    backend = NumbaBackend(model)
    s = _equations(name)["sparsity"]
    pattern = np.zeros((s["rows"], s["columns"]), dtype=bool)
    for i, columns in enumerate(s["pattern"]):
        pattern[i, columns] = True
    assert pattern.sum() == s["nonzeros"] and s["rows"] == model.n
    p = params.vector()
    seen = np.zeros_like(pattern)
    for _ in range(3):
        y, yp, u = _state(model, rng)
        c = rng.uniform(10, 1000)
        J = np.asarray(backend.iteration_matrix(0.3, y, yp, p, u, c))
        nonzero = np.abs(J) > 0
        assert not (nonzero & ~pattern).any(), np.argwhere(nonzero & ~pattern)[:5]
        # finite differences of the residual (independent of the generated Jacobian)
        r0 = backend.residual(0.3, y, yp, p, u).copy()
        fd = np.zeros_like(J)
        for j in range(model.n):
            h = 1e-6 * (1 + abs(y[j]))
            dy = y.copy()
            dy[j] += h
            dyp = yp.copy()
            dyp[j] += h
            fd[:, j] = ((backend.residual(0.3, dy, yp, p, u) - r0) + c * (backend.residual(0.3, y, dyp, p, u) - r0)) / h
        assert not ((np.abs(fd) > 0) & ~pattern).any(), np.argwhere((np.abs(fd) > 0) & ~pattern)[:5]
        seen |= nonzero
    assert seen.sum() >= 0.9 * pattern.sum()      # the pattern is not padded


@pytest.mark.parametrize("name", sorted(MODELS))
def test_every_law_names_parameters_of_the_model_with_units(name):
    eq = _equations(name)
    manifest = json.loads((ROOT / "generated" / name / "manifest.json").read_text())
    parameters = {p["name"]: p for p in manifest["parameters"]}
    states = {s["name"] for s in manifest["states"]}
    inputs = {i["name"] for i in manifest["inputs"]}
    assert eq["source_hash"] == manifest["source_hash"] and eq["model"] == name
    assert eq["laws"]
    for law in eq["laws"]:
        assert law["unit"] and law["doc"]
        for s in law["symbols"]:
            if s["kind"] == "parameter":
                assert s["name"] in parameters, (law["quantity"], s["name"])
                assert s["unit"] == parameters[s["name"]]["unit"] and s["unit"]
                assert s["key"] == parameters[s["name"]]["key"]
            elif s["kind"] in ("state", "rate"):
                assert s["name"] in states
            elif s["kind"] == "input":
                assert s["name"] in inputs
            else:
                assert s["kind"] in ("definition", "time"), s
        # the LaTeX is one equation, its braces balanced, every symbol's name in it
        tex = law["latex"]
        assert tex.count("{") == tex.count("}") and tex.count(r"\left") == tex.count(r"\right")
        assert re.match(r"\\mathrm\{[^=]+\} = ", tex)
        for s in law["symbols"]:
            assert s["latex"] in tex, (law["quantity"], s["latex"])
    kinds = {law["kind"] for law in eq["laws"]}
    assert {"end stops", "cylinder force", "relief flow"} <= kinds
    if name != "toy":
        assert {"tyre vertical force", "tyre longitudinal force", "tyre lateral force"} <= kinds
    assert len(eq["bodies"]) >= 3 and eq["joints"] and eq["loops"]
    assert [s["name"] for s in eq["states"]] == [s["name"] for s in manifest["states"]]


def test_the_latex_parses_back_where_a_parser_is_installed():
    pytest.importorskip("antlr4")
    from sympy.parsing.latex import parse_latex
    for law in _equations("toy")["laws"]:
        rhs = law["latex"].split(" = ", 1)[1]
        assert parse_latex(rhs.replace(r"\mathtt", r"\mathrm")) is not None


@pytest.mark.parametrize("name", sorted(MODELS))
def test_cse_makes_the_residual_smaller(name):
    ops = _equations(name)["operations"]["residual"]
    assert 0 < ops["after_cse"] < ops["before_cse"]


def test_the_operation_count_counts_trees():
    x, y = sm.symbols("x y")
    shared, other = sm.sin(x + y), sm.cos(x + y)
    assert operation_count([x + y]) == 1 and operation_count([shared]) == 2
    assert operation_count([shared * other + shared]) == 2 + 2 * 2 + 2      # each use counted again
    assert operation_count([x * y * 3]) == 2


def test_derive_check_checks_the_equations_file(tmp_path):
    out = tmp_path / "generated"
    shutil.copytree(ROOT / "generated" / "toy", out / "toy", ignore=shutil.ignore_patterns("__pycache__"))
    assert generate.stale(out, ["toy"]) == []
    f = out / "toy" / "equations.json"
    data = json.loads(f.read_text())
    f.write_text(json.dumps({**data, "source_hash": "0" * 20}))
    assert any("equations.json" in p for p in generate.stale(out, ["toy"]))
    f.unlink()
    assert any("equations.json: missing" in p for p in generate.stale(out, ["toy"]))


def test_derive_check_checks_the_stamp_of_docs_equations_md(tmp_path):
    (tmp_path / "docs").mkdir()
    doc = tmp_path / "docs" / "equations.md"
    assert "missing" in generate.stale_equations_doc(doc)[0]
    first = (ROOT / "docs" / "equations.md").read_text()
    doc.write_text(first)
    assert generate.stale_equations_doc(doc) == []
    doc.write_text(first.replace("source-hash=", "source-hash=0", 1))
    assert "other sources" in generate.stale_equations_doc(doc)[0]
