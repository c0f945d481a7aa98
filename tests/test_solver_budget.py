"""The solver-effort budget (issue 9, case 4): a hopeless run fails in a
bounded number of steps, with the usual failure report, on both backends; a
healthy run is not affected (tests/test_simulation.py, the figure eight)."""
import json
import subprocess
import sys
import tomllib

import numpy as np
import pytest
from dualsteer.runtime.files.scenario import scenario_from_table
from dualsteer.runtime.simulation import simulate
from dualsteer.runtime.solvers import STALL_WINDOW


def scenario(root, name, **changes):
    path = root / "scenarios" / f"{name}.toml"
    table = tomllib.loads(path.read_text())
    solver = changes.pop("solver", {})
    inputs = changes.pop("inputs", {})
    table.update(changes)
    table["solver"] = {**table.get("solver", {}), **solver}
    table["inputs"] = {**table.get("inputs", {}), **inputs}
    return scenario_from_table(table, path)


def assert_failure_report(r, fragment):
    assert not r.complete
    f = r.failure
    assert fragment in f["cause"] and "solver-effort budget" in f["cause"]
    # the failure lies after the last output kept and before the end; its states are the model's
    assert r.t[-1] <= f["time"] < r.scenario.duration and f["states"]
    assert all(s["state"] in r.model.state_names and np.isfinite(s["value"]) for s in f["states"])
    assert len(r.t) == len(r.y) >= 1                  # what was computed is kept


def test_absurd_wheel_torque_fails_within_the_budget_numba(root):
    """T_FL = 1e7 N m used to take 200,000+ steps (95 s and more) before failing."""
    r = simulate(scenario(root, "figure8", duration=2.0, inputs={"T_FL": 1e7}))
    assert_failure_report(r, "steps too small")
    assert r.stats["steps"] < 20 * STALL_WINDOW
    assert r.failure["time"] < 0.5
    assert r.stats["min_step_ratio"] == r.scenario.solver.min_step_ratio


@pytest.mark.slow
def test_absurd_wheel_torque_fails_within_the_budget_casadi(root):
    r = simulate(scenario(root, "figure8", duration=2.0, inputs={"T_FL": 1e7}), backend="casadi")
    assert_failure_report(r, "steps too small")
    assert r.failure["time"] < 0.5


@pytest.mark.parametrize("backend", ["numba", "casadi"])
def test_min_step_ratio_is_the_budget(root, backend):
    """A ratio no healthy run can meet shows the budget at work on the toy."""
    r = simulate(scenario(root, "toy_lift", solver={"min_step_ratio": 0.5}), backend=backend)
    assert_failure_report(r, "steps too small")
    assert "solver.min_step_ratio 0.5" in r.failure["cause"]


@pytest.mark.parametrize("backend", ["numba", "casadi"])
def test_wall_clock_limit(root, backend):
    r = simulate(scenario(root, "toy_lift", solver={"max_wall_time": 1e-3}), backend=backend)
    assert_failure_report(r, "wall-clock limit of 0.001 s")
    assert r.stats["wall_time"] < 5.0     # generous: the run itself takes about 0.4 s


def test_wall_clock_option_of_simulate(root, tmp_path):
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "dualsteer", "simulate", "scenarios/toy_lift.toml",
                        "--quiet", "--no-plots", "--max-wall-time", "0.001", "--out", str(out)],
                       cwd=root, capture_output=True, text=True)
    assert r.returncode == 1, r.stderr
    assert "solver failed at t =" in r.stderr and "wall-clock limit of 0.001 s" in r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "incomplete" and summary["solver"]["max_wall_time"] == 0.001
    r = subprocess.run([sys.executable, "-m", "dualsteer", "simulate", "scenarios/toy_lift.toml",
                        "--min-step-ratio", "2"], cwd=root, capture_output=True, text=True)
    assert r.returncode == 2 and "--min-step-ratio" in r.stderr and "Traceback" not in r.stderr
