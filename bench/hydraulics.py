"""The realistic circuit (model tractor_orbitrol) on its three scenarios and
both backends: wall time, steps, residual and Jacobian evaluations, real-time
factor (warm: the first run of each backend compiles and is not counted); and
the simple circuit's figure8 in the same run, as the baseline."""
from __future__ import annotations

from .common import ROOT
from .simulation import scenario_timing

SCENARIOS = ("headland_turn_orbitrol", "step_steer", "circle")


def run(quick: bool = False) -> dict:
    from dualsteer.runtime.simulation import simulate
    repeats = 1 if quick else 3
    res = {"scenarios": {}}
    for backend in ("numba", "casadi"):
        simulate(ROOT / "scenarios" / "step_steer.toml", backend=backend)      # compile / load once
        for name in SCENARIOS:
            res["scenarios"].setdefault(name, {})[backend] = \
                scenario_timing(ROOT / "scenarios" / f"{name}.toml", backend, repeats)
    res["figure8_simple"] = scenario_timing(ROOT / "scenarios" / "figure8.toml", "numba", repeats)
    return res


def slowest_numba(r: dict) -> float:
    return min(s["numba"]["real_time_factor"] for s in r["scenarios"].values())


def render(r: dict) -> list[str]:
    L = ["", "## The realistic circuit (model tractor_orbitrol)", "",
         "Each scenario warm, median of the repeats; the simple circuit's figure8 (model tractor) in the same "
         "run as the baseline.  docs/hydraulics.md describes the circuit.", "",
         "| scenario | backend | simulated [s] | integration [s] | real-time factor | steps | "
         "residual evaluations | Jacobian evaluations |", "|---|---|---|---|---|---|---|---|"]
    rows = [(name, backend, s) for name, per in r["scenarios"].items() for backend, s in per.items()]
    rows.append(("figure8 (simple circuit)", "numba", r["figure8_simple"]))
    for name, backend, s in rows:
        L.append(f"| {name} | {backend} | {s['simulated']:.0f} | {s['integration']:.2f} | "
                 f"{s['real_time_factor']:.1f} x | {s['steps']:,} | {s['residual_evaluations']:,} | "
                 f"{s['jacobian_evaluations']:,} |")
    return L
