"""figure8 on both backends (wall time, steps, evaluations, real-time factor),
a warm ``dualsteer simulate`` process, and the baseline a user would try
first: scipy's solve_ivp (BDF, Radau) on the same equations as an explicit
ODE (the algebraic states solved by Newton inside every right-hand side)."""
from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from .common import ROOT

FIGURE8 = ROOT / "scenarios" / "figure8.toml"
HEADLAND = ROOT / "scenarios" / "headland_turn.toml"


def scenario_timing(path, backend: str, repeats: int = 5) -> dict:
    from dualsteer.runtime.simulation import simulate
    runs = []
    for _ in range(repeats):
        tic = time.perf_counter()
        r = simulate(path, backend=backend)
        runs.append((time.perf_counter() - tic, r))
    runs.sort(key=lambda x: x[0])
    wall, r = runs[len(runs) // 2]
    s = r.stats
    return {"wall_total": wall, "integration": s["wall_time"], "steps": s["steps"],
            "residual_evaluations": s.get("residual_evaluations"),
            "jacobian_evaluations": s.get("jacobian_evaluations"),
            "real_time_factor": r.t[-1] / s["wall_time"], "simulated": float(r.t[-1]),
            "repeats": repeats, "integration_all": sorted(x[1].stats["wall_time"] for x in runs)}


CLI_REPEATS = 5


def cli_processes(repeats: int = CLI_REPEATS) -> dict:
    """Wall times of whole processes, interleaved round by round (a busy machine
    slows them alike): ``dualsteer simulate`` of figure8 with its plots, the same
    with ``--no-plots``, and a bare ``python -c "import dualsteer"``."""
    commands = {"cli_with_plots": ["-m", "dualsteer", "simulate", str(FIGURE8), "--quiet"],
                "cli_no_plots": ["-m", "dualsteer", "simulate", str(FIGURE8), "--quiet", "--no-plots"],
                "import_dualsteer": ["-c", "import dualsteer"]}
    walls: dict[str, list[float]] = {name: [] for name in commands}
    with tempfile.TemporaryDirectory() as out:
        for _ in range(repeats):
            for name, args in commands.items():
                cmd = [sys.executable, *args] + (["--out", out] if "simulate" in args else [])
                tic = time.perf_counter()
                subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
                walls[name].append(time.perf_counter() - tic)
    return {name: {"wall": statistics.median(w), "wall_all": w, "repeats": repeats} for name, w in walls.items()}


class _OutOfTime(Exception):
    pass


def solve_ivp_baseline(method: str, horizon: float = 2.0, budget: float = 60.0) -> dict:
    """solve_ivp on x' = f(t, x, z(t, x)) over the first ``horizon`` seconds of
    figure8, stopped after ``budget`` seconds of wall time."""
    import casadi as ca
    from dualsteer.runtime.files import load_parameters, load_scenario
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.solvers import prepare, with_profiles
    from scipy.integrate import solve_ivp

    scen = load_scenario(FIGURE8)
    model = Model.load(scen.model)
    problem = prepare(model, load_parameters(scen.params, model), scen)
    p = problem.p
    dae, pack, _ = with_profiles(model, list(problem.profiles))
    x0, z0 = pack(problem.y0, problem.yp0)
    par = ca.vertcat(dae["t"], dae["x"], dae["p"])
    g = ca.Function("g", [dae["z"], par], [dae["alg"]])
    solve_z = ca.rootfinder("solve_z", "newton", g, {"abstol": 1e-9, "max_iter": 50, "error_on_fail": False})
    ode = ca.Function("ode", [dae["t"], dae["x"], dae["z"], dae["p"]], [dae["ode"]])
    state = {"z": np.asarray(z0, float), "calls": 0}
    tic = time.perf_counter()

    def rhs(t, x):
        if time.perf_counter() - tic > budget:
            raise _OutOfTime(t)
        z = np.asarray(solve_z(state["z"], np.concatenate([[t], x, p]))).ravel()
        state["z"], state["calls"] = z, state["calls"] + 1
        return np.asarray(ode(t, x, z, p)).ravel()

    reached, finished = 0.0, False
    try:
        sol = solve_ivp(rhs, (0.0, horizon), np.asarray(x0, float), method=method, rtol=scen.solver.rtol,
                        atol=scen.solver.atol, max_step=scen.solver.max_step)
        reached, finished = float(sol.t[-1]), bool(sol.success)
    except _OutOfTime as exc:
        reached = float(exc.args[0])
    wall = time.perf_counter() - tic
    return {"method": method, "horizon": horizon, "budget": budget, "reached": reached,
            "finished": finished, "wall": wall, "rhs_calls": state["calls"],
            "real_time_factor": reached / wall if wall > 0 else None}


def run() -> dict:
    return {"numba": scenario_timing(FIGURE8, "numba"), "casadi": scenario_timing(FIGURE8, "casadi"),
            "headland_numba": scenario_timing(HEADLAND, "numba"),
            "headland_casadi": scenario_timing(HEADLAND, "casadi"),
            **cli_processes(),
            "solve_ivp_BDF": solve_ivp_baseline("BDF"), "solve_ivp_Radau": solve_ivp_baseline("Radau")}
