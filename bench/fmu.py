"""figure8 through the exported FMU in FMPy (10 ms communication steps, the
scenario's inputs given with their slopes, dualsteer.export.fmpy_run) against
the native run (numba + IDA) in the same process, alternating, median of the
repeats: wall time of the stepping loop and of the integration, real-time
factors, their ratio, the FMU's solver counts and the largest differences of
positions and angles; and the export itself (model C from its cache)."""
from __future__ import annotations

import statistics
import tempfile
import time

import numpy as np

from .common import ROOT

FIGURE8 = ROOT / "scenarios" / "figure8.toml"
POSITIONS = ("V1.x", "V1.y", "V2.x", "V2.y")
ANGLES = ("V1.yaw", "V2.yaw", "gamma", "delta_FL", "delta_FR")


def _counts(messages) -> dict:
    """steps, residual evaluations, iteration matrices from the FMU's last log line."""
    import re
    text = next((m for _, m in reversed(messages) if m.startswith("terminated at")), "")
    found = re.findall(r"(\d+) (steps|residual evaluations|iteration matrices)", text)
    return {what: int(n) for n, what in found}


def run(quick: bool = False) -> dict:
    from dualsteer.export.fmpy_run import run_with_fmpy

    import dualsteer as ds

    repeats = 1 if quick else 5
    scenario = ds.load_scenario(FIGURE8)
    with tempfile.TemporaryDirectory(prefix="bench-fmu-") as tmp:
        tic = time.perf_counter()
        exported = ds.export_fmu("tractor", out=f"{tmp}/tractor.fmu")
        export_wall = time.perf_counter() - tic
        ds.simulate(scenario)                                  # numba compiled / loaded
        run_with_fmpy(exported.path, scenario, step=0.01)      # FMPy and the library loaded once
        fmu_walls, fmu_totals, native_walls, native_totals = [], [], [], []
        for _ in range(repeats):
            tic = time.perf_counter()
            native = ds.simulate(scenario)
            native_totals.append(time.perf_counter() - tic)
            native_walls.append(native.stats["wall_time"])
            tic = time.perf_counter()
            fmu = run_with_fmpy(exported.path, scenario, step=0.01, logging=True)
            fmu_totals.append(time.perf_counter() - tic)
            fmu_walls.append(fmu.wall_time)
    assert fmu.complete, fmu.messages
    simulated = float(fmu.t[-1])
    diff = {name: float(np.max(np.abs(np.interp(native.t, fmu.t, fmu.channel(name)) - native.channel(name))))
            for name in POSITIONS + ANGLES}
    fmu_wall, native_wall = statistics.median(fmu_walls), statistics.median(native_walls)
    return {"repeats": repeats, "simulated": simulated, "communication_step": 0.01,
            "export_wall": export_wall, "fmu": {"wall": fmu_wall, "wall_all": fmu_walls,
                                                "whole": statistics.median(fmu_totals),
                                                "real_time_factor": simulated / fmu_wall, **_counts(fmu.messages)},
            "native": {"wall": native_wall, "wall_all": native_walls, "whole": statistics.median(native_totals),
                       "real_time_factor": simulated / native_wall, "steps": native.stats["steps"],
                       "residual evaluations": native.stats["residual_evaluations"],
                       "iteration matrices": native.stats["jacobian_evaluations"]},
            "ratio": native_wall / fmu_wall,
            "largest_position_difference": max(diff[n] for n in POSITIONS),
            "largest_angle_difference": max(diff[n] for n in ANGLES)}


def render(r: dict) -> list[str]:
    f, n = r["fmu"], r["native"]
    L = ["", "## The exported FMU (figure8 in FMPy)", "",
         f"`ds.export_fmu(\"tractor\")` ({r['export_wall']:.1f} s with the model's C object from its cache) run in "
         f"FMPy at {1e3 * r['communication_step']:g} ms communication steps, the scenario's inputs with their "
         "slopes (dualsteer.export.fmpy_run), against `ds.simulate` (numba + IDA) in the same process, "
         f"alternating, median of {r['repeats']} (docs/fmu.md).", "",
         "| run | wall [s] | whole call [s] | real-time factor | steps | residual evaluations | iteration matrices |",
         "|---|---|---|---|---|---|---|",
         f"| FMU in FMPy (stepping loop: FMPy's calls and the FMU's C) | {f['wall']:.3f} | {f['whole']:.3f} | "
         f"{f['real_time_factor']:.0f} x | {f.get('steps', 0):,} | {f.get('residual evaluations', 0):,} | "
         f"{f.get('iteration matrices', 0):,} |",
         f"| native, numba + IDA (integration) | {n['wall']:.3f} | {n['whole']:.3f} | {n['real_time_factor']:.0f} x "
         f"| {n['steps']:,} | {n['residual evaluations']:,} | {n['iteration matrices']:,} |", "",
         f"The FMU runs at {r['ratio']:.2f} x the native integration's speed; largest differences from the native "
         f"run: {1e3 * r['largest_position_difference']:.2f} mm (positions), "
         f"{1e3 * r['largest_angle_difference']:.2f} mrad (yaw, articulation, steer angles)."]
    return L
