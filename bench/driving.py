"""The closed-loop headland turn (issue 23): the driver at 20 Hz through the
solver layer, each way of sampling it (numba: IDA stepped with the inputs
written at each sample, or restarted at each sample; CasADi: restarted), on
both circuits; the open-loop headland_turn of the same model in the same run
as the baseline (its real-time factor).  The restart overhead per sample is
the restarted run's wall time less the stepped one's, over its restarts."""
from __future__ import annotations

import time

from .common import ROOT
from .simulation import scenario_timing

SIMPLE = ROOT / "scenarios" / "headland_closed_loop.toml"
ORBITROL = ROOT / "scenarios" / "headland_closed_loop_orbitrol.toml"


def _driven(path, backend: str, method: str, repeats: int) -> dict:
    from dualsteer.driving.run import simulate_driven
    from dualsteer.driving.scenario import load_driven_scenario
    runs = []
    for _ in range(repeats):
        driven = load_driven_scenario(path)
        driven.method = method
        tic = time.perf_counter()
        r = simulate_driven(driven, backend=backend)
        runs.append((time.perf_counter() - tic, r))
    runs.sort(key=lambda x: x[1].stats["wall_time"])
    wall, r = runs[len(runs) // 2]
    s, d = r.stats, r.driving
    return {"wall_total": wall, "loop": s["wall_time"], "steps": s["steps"], "restarts": d["restarts"],
            "simulated": float(r.t[-1] - r.t[0]), "real_time_factor": float((r.t[-1] - r.t[0]) / s["wall_time"]),
            "final": d["final"], "max_abs_lateral_error_m": d["max_abs_lateral_error_m"], "repeats": repeats,
            "loop_all": sorted(x[1].stats["wall_time"] for x in runs)}


def run(quick: bool = False) -> dict:
    repeats = 1 if quick else 3
    _driven(SIMPLE, "numba", "stepping", 1)                  # compile / load once
    _driven(SIMPLE, "casadi", "restart", 1)
    res = {"baseline_open_loop": scenario_timing(ROOT / "scenarios" / "headland_turn.toml", "numba", repeats)}
    res["simple"] = {"numba_stepping": _driven(SIMPLE, "numba", "stepping", repeats),
                     "numba_restart": _driven(SIMPLE, "numba", "restart", repeats),
                     "casadi_restart": _driven(SIMPLE, "casadi", "restart", repeats)}
    _driven(ORBITROL, "numba", "stepping", 1)
    res["orbitrol"] = {"numba_stepping": _driven(ORBITROL, "numba", "stepping", repeats)}
    s = res["simple"]
    res["restart_overhead_per_sample"] = ((s["numba_restart"]["loop"] - s["numba_stepping"]["loop"])
                                          / s["numba_restart"]["restarts"])
    return res


def render(r: dict) -> list[str]:
    base = r["baseline_open_loop"]
    L = ["", "## The closed-loop headland turn (driving/, docs/driving.md)", "",
         "`scenarios/headland_closed_loop.toml` (simple circuit) and `headland_closed_loop_orbitrol.toml` "
         "(orbitrol): 18 s, the driver at 20 Hz; warm, the median of the repeats.  Baseline in the same run: "
         f"the open-loop `headland_turn` (10 s, model tractor, numba): {base['real_time_factor']:.1f} x real time, "
         f"{base['steps']:,} steps.", "",
         "| circuit | backend, sampling | loop [s] | real-time factor | vs open loop | steps | restarts | "
         "final lateral [m] | final heading [rad] |", "|---|---|---|---|---|---|---|---|---|"]
    rows = [("simple", k, v) for k, v in r["simple"].items()] + [("orbitrol", k, v) for k, v in r["orbitrol"].items()]
    for circuit, key, v in rows:
        f = v["final"]
        L.append(f"| {circuit} | {key.replace('_', ', ')} | {v['loop']:.2f} | {v['real_time_factor']:.1f} x | "
                 f"{v['real_time_factor'] / base['real_time_factor']:.2f} | {v['steps']:,} | {v['restarts']} | "
                 f"{f['lateral_error_m']:+.3f} | {f['heading_error_rad']:+.4f} |")
    L += ["", f"Restarting the integrator at each sample costs {1e3 * r['restart_overhead_per_sample']:.1f} ms a "
          "sample on numba over stepping it (the first steps of a fresh IDA are short and of low order); hence "
          "stepping is the numba default and restarts the CasADi way (IDAS steps inside CasADi)."]
    return L
