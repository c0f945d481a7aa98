"""Whole runs: the toy on both backends, solver failures, the figure eight."""
import json

import numpy as np
import pytest
from dualsteer.runtime.files.scenario import load_scenario
from dualsteer.runtime.simulation import simulate


@pytest.fixture(scope="module")
def toy_runs(root):
    return {b: simulate(root / "scenarios" / "toy_lift.toml", backend=b) for b in ("numba", "casadi")}


def test_toy_backends_agree(toy_runs):
    a, b = toy_runs["numba"], toy_runs["casadi"]
    assert a.complete and b.complete
    assert np.array_equal(a.t, b.t)
    assert np.max(np.abs(a.channel("theta") - b.channel("theta"))) < 1e-6
    assert np.max(np.abs(a.channel("V2.z") - b.channel("V2.z"))) < 1e-6
    for r in toy_runs.values():
        assert r.constraint_residual["position_m"] < 1e-8


def test_toy_lifts_and_holds(toy_runs):
    r = toy_runs["numba"]
    t = r.t
    z = r.channel("V2.z")                                      # height of the arm's mass centre
    assert np.ptp(z[t < 0.5]) < 1e-4                           # settled: at rest until the valve opens
    assert z[(t > 1.6) & (t < 2.5)].mean() > z[0] + 0.01      # lifted and held
    assert np.ptp(z[(t > 1.8) & (t < 2.5)]) < 2e-3             # holds while the valve is closed
    assert z[-1] < z[(t > 1.6) & (t < 2.5)].mean()             # lowered


def test_solver_failure_keeps_results_and_says_why(root, tmp_path):
    scen = load_scenario(root / "scenarios" / "toy_lift.toml")
    scen.solver.max_steps = 20
    r = simulate(scen)
    assert not r.complete
    f = r.failure
    # the failure lies after the last output kept and before the end; its states are the model's
    assert r.t[-1] <= f["time"] < scen.duration and f["cause"] and len(f["states"]) > 0
    assert all(s["state"] in r.model.state_names and np.isfinite(s["value"]) for s in f["states"])
    out = r.write(tmp_path / "run")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "incomplete" and summary["failure"]["cause"] == f["cause"]
    rows = np.genfromtxt(out / "trajectory.csv", delimiter=",", names=True)
    assert np.atleast_1d(rows["t"])[-1] == pytest.approx(r.t[-1]) and r.t[-1] < scen.duration


@pytest.mark.slow
def test_figure8_backends_agree_and_constraints_hold(figure8_runs):
    a, b = figure8_runs["numba"], figure8_runs["casadi"]
    assert a.complete and b.complete
    bodies = [n[:-2] for n in a.model.output_names if n.endswith(".x")]
    worst = max(np.max(np.abs(a.channel(f"{body}.{c}") - b.channel(f"{body}.{c}")))
                for body in bodies for c in "xyz")
    assert worst < 1e-3
    for r in (a, b):      # held to Newton tolerance: below the dependent states' absolute tolerances
        assert r.constraint_residual["position_m"] < 1e-5
        assert r.constraint_residual["velocity"] < 1e-3


def _crosses_itself(x, y):
    p = np.column_stack([x, y])
    seg = [(p[i], p[i + 1]) for i in range(len(p) - 1)]

    def cross(a, b, c, d):
        def orient(p, q, r):
            return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))
        return orient(a, b, c) != orient(a, b, d) and orient(c, d, a) != orient(c, d, b)
    for i in range(0, len(seg), 2):
        for j in range(i + 4, len(seg), 2):
            if cross(*seg[i], *seg[j]):
                return True
    return False


@pytest.mark.slow
def test_figure8_draws_a_crossing_path_with_stops(figure8_runs):
    r = figure8_runs["numba"]
    t = r.t
    x, y = r.channel("V1.x"), r.channel("V1.y")
    assert _crosses_itself(x, y)
    gamma = r.channel("gamma")
    # the articulation follows the valve's sign once the cylinders have crossed over
    # (sin(0.5 t) changes sign every 2 pi s; the crossing takes about 2 s)
    for start, sign in ((3.0, 1), (9.3, -1), (15.6, 1), (21.9, -1)):
        window = (t > start) & (t < start + 3.0)
        assert np.all(sign * gamma[window] > 0.3), start
    # while the valve holds one way, the retracting central cylinder sits on its end stop
    # (within the 0.5 mm the stops allow); the extending one ends its stroke at a larger
    # angle, so it stays 1.8 mm short of it (validation/stops.py)
    lo = r.params.get("cylinders.P1.closed_length")
    hi = lo + r.params.get("cylinders.P1.stroke")
    held = (t > 3) & (t < 6)
    assert np.all(r.channel("cyl_P2")[held] < lo) and np.all(r.channel("cyl_P2")[held] > lo - 5e-4)
    assert np.all(r.channel("stop_P2")[held] > 0)
    assert np.all(r.channel("cyl_P1")[held] > hi - 3e-3) and np.all(r.channel("cyl_P1")[held] < hi)
    # and the pressure is at the relief setting
    assert np.all(r.channel("p_P1_A")[held] > r.params.get("circuit.central.relief_pressure"))
    # the tractor accelerates overall
    assert r.channel("speed")[t > 20].mean() > r.channel("speed")[(t > 2) & (t < 6)].mean()
