"""The settled tractor: wheel and axle loads against the closed form."""
import numpy as np
import pytest

from runtime import initial as ic
from runtime.scenario import scenario_from_table


def closed_form_loads(params, wheels=("FL", "FR", "BL", "BR"), bodies=None):
    """Rigid vehicle on four equal vertical springs (the articulation pin and the
    locked cylinders make it one rigid body vertically): F_i = k (z0 + a x_i + b y_i)
    with sum F_i = W and the moments of the weight about x and y."""
    masses, cms = [], []
    for name in bodies:
        masses.append(params.get(f"bodies.{name}.mass"))
        cms.append(params.get(f"bodies.{name}.cm"))
    masses, cms = np.array(masses), np.array(cms)
    W = params.get("gravity") * masses.sum()
    G = (masses[:, None] * cms).sum(axis=0) / masses.sum()
    body = {"FL": "VFL", "FR": "VFR", "BL": "VBL", "BR": "VBR"}
    xy = np.array([params.get(f"bodies.{body[w]}.cm")[:2] for w in wheels])
    A = np.column_stack([np.ones(4), xy])                   # F = A @ [c0, c1, c2]
    lhs = np.array([A.sum(axis=0), (A * xy[:, [0]]).sum(axis=0), (A * xy[:, [1]]).sum(axis=0)])
    coef = np.linalg.solve(lhs, np.array([W, W * G[0], W * G[1]]))
    return dict(zip(wheels, A @ coef)), W


def settled_outputs(model, backend, params, gamma=0.0):
    scen = scenario_from_table({"model": model.name, "duration": 1.0,
                                "initial": {"states": {"gamma": gamma}}})
    p = params.vector()
    y0 = ic.initial_guess(model, params, scen.initial)
    st = ic.consistent(model, backend, p, np.zeros(len(model.input_names)), 0.0, y0)
    out = backend.outputs(0.0, st.y, st.yp, p, np.zeros(len(model.input_names)))
    return dict(zip(model.output_names, out)), st


def test_static_wheel_and_axle_loads_equal_closed_form(tractor, vega85, tractor_numba):
    bodies = [b for b in ("V1", "V2", "VFL", "VFR", "VBL", "VBR", "VAL", "VAR", "BD", "P1A", "P1B",
                          "P2A", "P2B", "P3A", "P3B", "P4A", "P4B")]
    expected, W = closed_form_loads(vega85, bodies=bodies)
    out, st = settled_outputs(tractor, tractor_numba, vega85)
    for w in ("FL", "FR", "BL", "BR"):
        assert out[f"{w}.Fz"] == pytest.approx(expected[w], rel=1e-3)
    front = out["FL.Fz"] + out["FR.Fz"]
    rear = out["BL.Fz"] + out["BR.Fz"]
    assert front == pytest.approx(expected["FL"] + expected["FR"], rel=1e-3)
    assert rear == pytest.approx(expected["BL"] + expected["BR"], rel=1e-3)
    assert front + rear == pytest.approx(W, rel=1e-9)         # vertical equilibrium, exact
    # at rest: no horizontal tyre forces, loop closures to round-off
    assert max(abs(out[f"{w}.F{c}"]) for w in ("FL", "FR", "BL", "BR") for c in "xy") < 1e-6
    assert st.max_residual["position"] < 1e-12
    # tyre deflection ~ load / stiffness (0.06 mm here)
    assert out["FL.penetration"] == pytest.approx(out["FL.Fz"] / vega85.get("tyre.vertical_stiffness"), rel=1e-6)
