"""The influence ranking against functions whose sensitivities are known."""
import numpy as np
import pandas as pd
import pytest
from dualsteer.studies.sweep.analysis import influence, ranking_text, src
from dualsteer.studies.sweep.design import build_design
from dualsteer.studies.sweep.spec import sweep_from_table

BORE, FLOW = "cylinders.P1.bore", "circuit.boom.pump_flow"


def _spec(vary):
    return sweep_from_table({"name": "t", "params": "toy", "scenarios": ["toy_lift"], "vary": vary,
                             "results": {"metrics": ["peak_pressure"]}}, None)


def _runs(design, y, status=None):
    table = design.table()
    frame = pd.DataFrame(table)
    frame["status"] = status if status is not None else "complete"
    frame["y"] = y
    return frame


def test_src_of_a_linear_function_are_its_scaled_coefficients(rng):
    X = rng.uniform(size=(400, 3)) * [1.0, 10.0, 0.1]
    y = 2.0 * X[:, 0] - 0.3 * X[:, 1] + 0.0 * X[:, 2]
    beta, r2 = src(X, y)
    expected = np.array([2.0, -0.3, 0.0]) * X.std(axis=0) / y.std()
    np.testing.assert_allclose(beta, expected, atol=1e-10)
    assert r2 == pytest.approx(1.0)


def test_ranking_from_a_latin_hypercube():
    """y = 3 bore' - flow' on the scaled parameters: bore first, both signs right."""
    spec = _spec({"method": "lhs", "samples": 64, "seed": 3,
                  "parameters": {BORE: {"min": 0.035, "max": 0.045}, FLOW: {"min": 5e-5, "max": 1.5e-4}}})
    d = build_design(spec)
    b, q = d.points[:, 0], d.points[:, 1]
    y = 3.0 * (b - 0.035) / 0.01 - (q - 5e-5) / 1e-4
    rows = influence(_runs(d, y), list(d.keys), ["y"])
    by = {r["parameter"]: r for r in rows}
    assert by[BORE]["rank"] == 1 and by[BORE]["index"] > 0 > by[FLOW]["index"]
    assert by[BORE]["r2"] == pytest.approx(1.0)
    assert by[BORE]["index"] == pytest.approx(3.0 * (b / 0.01).std() / y.std(), rel=1e-9)
    assert "toy_lift / y: cylinders.P1.bore +0.9" in ranking_text(rows)[0]


def test_failed_runs_are_left_out_of_the_regression():
    spec = _spec({"method": "grid", "parameters": {BORE: {"values": [0.035, 0.04, 0.045]},
                                                  FLOW: {"values": [5e-5, 1e-4, 1.5e-4]}}})
    d = build_design(spec)
    y = d.points[:, 0] * 100
    status = np.array(["complete"] * 9, dtype=object)
    y[4], status[4] = 1e9, "failed"                        # a failed run's garbage is not used
    rows = influence(_runs(d, y, status), list(d.keys), ["y"])
    assert rows[0]["parameter"] == BORE and rows[0]["runs"] == 8 and rows[0]["r2"] == pytest.approx(1.0)


def test_sobol_indices_of_an_additive_function():
    """y = a u1 + b u2 with u uniform on [0, 1]: S1 = ST = a^2 / (a^2 + b^2)."""
    spec = _spec({"method": "sobol", "samples": 256, "sobol_indices": True,
                  "parameters": {BORE: {"min": 0.035, "max": 0.045}, FLOW: {"min": 5e-5, "max": 1.5e-4}}})
    d = build_design(spec)
    assert d.saltelli == 256 and d.n_points == 256 * 4
    u1, u2 = (d.points[:, 0] - 0.035) / 0.01, (d.points[:, 1] - 5e-5) / 1e-4
    a, b = 2.0, 1.0
    rows = influence(_runs(d, a * u1 + b * u2), list(d.keys), ["y"], saltelli=d.saltelli)
    by = {r["parameter"]: r for r in rows}
    assert by[BORE]["method"] == "sobol" and by[BORE]["rank"] == 1
    assert by[BORE]["index"] == pytest.approx(0.8, abs=0.05) and by[BORE]["total"] == pytest.approx(0.8, abs=0.05)
    assert by[FLOW]["index"] == pytest.approx(0.2, abs=0.05) and by[FLOW]["total"] == pytest.approx(0.2, abs=0.05)
